"""Schedules of a run: every N steps, every dt of simulated time (hit exactly), every wall-clock
interval, or at given times.  Each keeps its own state so it can be checkpointed."""
from __future__ import annotations

import math
from abc import ABC, abstractmethod


class Schedule(ABC):
    """Base: ``next_time()`` (simulated time of the next event, inf if not time-based) and ``due()``."""

    def next_time(self) -> float:
        return math.inf

    @abstractmethod
    def due(self, time: float, step: int, wall: float) -> bool:
        """True when the event falls at this time/step/wall time (and move to the next one)."""

    def state(self) -> dict:
        return dict(self.__dict__, kind=type(self).__name__)

    def load(self, state: dict, time: float = 0.0):
        """Continue from a saved state.  The interval is this schedule's own (a continued run may
        write at other times); the counters are taken over where the interval is the saved one,
        and worked out from ``time`` [s] otherwise."""
        self.__dict__.update({k: v for k, v in state.items() if k in self._counters})

    _counters: tuple = ()


class EveryTime(Schedule):
    """Every ``interval`` seconds of simulated time from ``start``; the run loop shortens the step
    before each event so that it lands on it (k * interval, no accumulated drift)."""

    def __init__(self, interval: float, start: float = 0.0):
        self.interval = float(interval)
        self.start = float(start)
        self.k = 0

    def next_time(self) -> float:
        return self.start + self.k * self.interval

    def load(self, state, time=0.0):
        if state.get("interval") == self.interval and state.get("start") == self.start:
            self.k = int(state["k"])
        else:  # the first event after ``time``
            tol = 1e-9 * max(1.0, abs(time)) + 1e-12
            self.k = max(0, math.floor((time + tol - self.start) / self.interval) + 1)

    def due(self, time, step, wall):
        tol = 1e-9 * max(1.0, abs(time)) + 1e-12
        if time + tol >= self.next_time():
            while self.next_time() <= time + tol:
                self.k += 1
            return True
        return False


class EverySteps(Schedule):
    def __init__(self, every: int):
        self.every = int(every)

    def due(self, time, step, wall):
        return step % self.every == 0


class EveryWall(Schedule):
    """Every ``interval`` seconds of wall-clock time."""

    def __init__(self, interval: float):
        self.interval = float(interval)
        self.last = 0.0

    def load(self, state, time=0.0):
        self.last = 0.0  # wall time counts from the continued run's start

    def due(self, time, step, wall):
        if wall - self.last >= self.interval:
            self.last = wall
            return True
        return False


class AtTimes(Schedule):
    """At the given simulated times (each hit exactly)."""

    def __init__(self, times):
        self.times = sorted(float(t) for t in times)
        self.k = 0

    def load(self, state, time=0.0):
        tol = 1e-9 * max(1.0, abs(time)) + 1e-12
        self.k = sum(1 for t in self.times if t <= time + tol)

    def next_time(self):
        return self.times[self.k] if self.k < len(self.times) else math.inf

    def due(self, time, step, wall):
        tol = 1e-9 * max(1.0, abs(time)) + 1e-12
        hit = False
        while self.k < len(self.times) and self.times[self.k] <= time + tol:
            self.k += 1
            hit = True
        return hit
