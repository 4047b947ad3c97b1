"""Output writers: each is an object with its schedule, attached to a :class:`~tisim.simulation.Simulation`.

A writer says when it is next due in simulated time (``next_time``: the run loop shortens the
step to land on it), whether it is due now (``due``) and what it writes (``write``).  Its
schedule state goes into checkpoints, so a continued run writes what the uninterrupted one
would.  The models say what they can write (``tisim.flume.output``, ``tisim.dem.output``:
names, arrays, units, grid locations); frames are drawn by ``tisim.render.model_frames``.
"""
from __future__ import annotations

import math
from abc import ABC, abstractmethod
from pathlib import Path

from .schedule import EverySteps, EveryTime, EveryWall


class Writer(ABC):
    """Base: ``schedules`` (simulated-time, step or wall-clock), ``write(sim)``."""

    name = "writer"
    time_based = True   # shortens the step to land on its times

    def __init__(self, *schedules):
        self.schedules = [s for s in schedules if s is not None]

    def next_time(self) -> float:
        return min([s.next_time() for s in self.schedules] + [math.inf]) if self.time_based else math.inf

    def due(self, t: float, n: int, wall: float) -> bool:
        hit = False
        for s in self.schedules:
            hit = s.due(t, n, wall) or hit  # every schedule moves on past this time
        return hit

    def steps_to_next(self, n: int) -> int:
        """Steps until the next step-based event (a large number if none)."""
        out = 1 << 40
        for s in self.schedules:
            if isinstance(s, EverySteps):
                out = min(out, s.every - n % s.every)
        return out

    @abstractmethod
    def write(self, sim, final: bool = False):
        """Write this output now (``final``: at the end of the run)."""

    def state(self) -> list:
        return [s.state() for s in self.schedules]

    def load(self, state: list, time: float = 0.0):
        """Counters from a checkpoint onto this writer's own schedules (built from the continued
        case's options: a schedule of another kind or interval starts from ``time``)."""
        saved = {st.get("kind"): st for st in (state or [])}
        for s in self.schedules:
            s.load(saved.get(type(s).__name__, {}), time)


class _OncePerStep(Writer):
    """A writer that writes at most once per step (``last_step`` goes into checkpoints)."""

    def __init__(self, *schedules):
        super().__init__(*schedules)
        self.last_step = -1

    def state(self):
        return dict(schedules=super().state(), last_step=self.last_step)

    def load(self, state, time=0.0):
        super().load(state["schedules"], time)
        self.last_step = state["last_step"]


def model_output(model):
    """The module that says what ``model`` writes into result.h5 (tisim.flume.output or tisim.dem.output)."""
    if model.kind == "flume":
        from .flume import output
    else:
        from .dem import output
    return output


class SnapshotWriter(_OncePerStep):
    """The model's state (stone positions, flume fields) into ``result.h5`` every
    ``output.state_every`` s, and at the start and the end."""

    name = "snapshots"

    def __init__(self, every: float):
        super().__init__(EveryTime(every) if every > 0 else None)

    def write(self, sim, final=False):
        if sim.writer is None or sim.steps == self.last_step:
            return
        model_output(sim.model).write_snapshot(sim.writer, sim.model)
        self.last_step = sim.steps


class DiagnosticsWriter(_OncePerStep):
    """Energies, overlaps, volume, Courant number ... every ``output.diagnostics_every`` steps."""

    name = "diagnostics"
    time_based = False

    def __init__(self, every_steps: int):
        super().__init__(EverySteps(every_steps))

    def write(self, sim, final=False, diagnostics=None):
        if sim.writer is None or sim.steps == self.last_step:
            return
        d = diagnostics or sim.model.diagnostics()
        model_output(sim.model).write_diagnostics(sim.writer, sim.model, d)
        self.last_step = sim.steps


class ProbeWriter(_OncePerStep):
    """The flume's probes: every step, or every ``flume.probe_every`` s interpolated linearly in
    time between the steps around each probe time (uniform records; the step is not shortened)."""

    name = "probes"
    time_based = False

    def __init__(self, probes, every: float):
        self.sched = EveryTime(every) if every and every > 0 else None
        super().__init__(self.sched)
        self.probes = probes
        self.previous = None

    def due(self, t, n, wall):
        return True  # sampled after every step

    def write(self, sim, final=False):
        p, t, n = self.probes, sim.time, sim.steps
        if self.sched is None:
            if n != self.last_step:
                p.sample(sim.model)
                self.last_step = n
        else:
            now = (t, p.read(sim.model))
            tol = 1e-9 * max(1.0, abs(t)) + 1e-12
            times = []
            while self.sched.next_time() <= t + tol:
                times.append(self.sched.next_time())
                self.sched.k += 1
            p.record_between(self.previous, now, times)
            self.previous = now
        if final or len(p.buffer) >= 500:
            self.flush(sim)

    def flush(self, sim):
        if sim.writer is not None:
            self.probes.flush(sim.writer)

    def load(self, state, time=0.0):
        super().load(state, time)
        self.previous = None  # set by the simulation from the restored state (see Simulation.start)


class FrameWriter(Writer):
    """A PNG frame every ``output.frames_every`` s into ``out/frames/`` (and one at the end if
    none was drawn); the animation is made from them at the end of the run."""

    name = "frames"

    def __init__(self, every: float, out_dir: Path | None):
        super().__init__(EveryTime(every) if every > 0 and out_dir is not None else None)
        self.out_dir = out_dir
        self.frames: list[Path] = []
        self.index = 0
        self.view = None

    def due(self, t, n, wall):
        return bool(self.schedules) and super().due(t, n, wall)

    def write(self, sim, final=False):
        if self.out_dir is None or not self.schedules:
            return
        from .render.model_frames import frame_view, render_frame

        if self.view is None:
            self.view = frame_view(sim.model, sim.options.output)
        path = self.out_dir / "frames" / f"frame_{self.index:05d}.png"
        render_frame(path, sim.model, sim.options.output, self.view, sim.initial_reference, title=sim.options.run.name)
        self.frames.append(path)
        self.index += 1

    def state(self):
        return dict(schedules=super().state(), index=self.index, frames=[str(p) for p in self.frames],
                    view=list(self.view) if self.view is not None else None)

    def load(self, state, time=0.0):
        super().load(state["schedules"], time)
        self.index = state["index"]
        self.frames = [Path(p) for p in state["frames"] if Path(p).exists()]
        self.view = tuple(state["view"]) if state.get("view") else None


class CheckpointWriter(Writer):
    """``out/checkpoint.h5`` every ``output.checkpoint_every`` s simulated and every
    ``output.checkpoint_wall_every`` s of wall time (always at the end and on an interrupt)."""

    name = "checkpoints"

    def __init__(self, every: float, wall_every: float):
        self.wall = EveryWall(wall_every) if wall_every > 0 else None
        super().__init__(EveryTime(every) if every > 0 else None, self.wall)

    def write(self, sim, final=False):
        sim.checkpoint()

def default_writers(sim) -> dict:
    """The writers a case's ``[output]`` (and the flume's probes) ask for."""
    o = sim.options.output
    w = {"snapshots": SnapshotWriter(o.state_every), "diagnostics": DiagnosticsWriter(o.diagnostics_every),
         "frames": FrameWriter(o.frames_every, sim.out_dir),
         "checkpoints": CheckpointWriter(o.checkpoint_every, o.checkpoint_wall_every)}
    probes = getattr(sim.model, "probes", None)
    if probes is not None and probes.n:
        w["probes"] = ProbeWriter(probes, getattr(sim.model.options, "probe_every", 0.0))
    return w
