"""Simulation: the one run loop, for every case.

It drives the primary model of a :class:`~tisim.scene.Scene` through one small protocol:

* a *time-stepped* model (the flume, the stones): ``time``, ``step_count``, ``dt``,
  ``variable_dt``, ``step(dt)``, ``advance(n)``, ``warmup()``, ``check(guards)``,
  ``diagnostics()``, ``describe()``, ``state_dict()`` / ``load_state_dict()``;
* a *phased* model (``phased = True``: the staggered coupler): ``next_phase()`` names the next
  phase (None: done), ``run_phase(name)`` runs it; ``write_static(writer)``, ``summary()``.

What lives here once, for both:

* clock in float64 on the host; the step is shortened so that every time-based output lands
  exactly on its time; kernel compilation (warm-up) timed apart from the run;
* output writers with their schedules (:mod:`tisim.writers`), the results file and its status;
* stop criteria: ``run.end_time`` (or the last phase), ``run.max_steps``, ``run.wall_limit``,
  SIGINT / SIGTERM (the current step is finished, a checkpoint written, the result marked
  ``interrupted`` with the command that continues it);
* guards (NaN/Inf, overlap, runaway speed, stone out of the domain) that stop the run with a
  message saying where and when; the results file keeps every row written so far, with
  status ``failed`` and the message;
* checkpoints (verified on load) and :meth:`Simulation.restart`, which refuses a checkpoint of
  another case; a result folder belongs to one run of one case (``overwrite`` to replace it).

Status of ``result.h5``: ``running``, ``finished`` (end reached), ``stopped`` (``max_steps`` or
``wall_limit``), ``interrupted`` (a signal), ``failed`` (a guard or an error).
"""
from __future__ import annotations

import logging
import math
import shutil
import signal
import traceback
import uuid
import sys
import threading
import time as _time
from dataclasses import dataclass, field
from pathlib import Path

from .errors import InputError, RunInterrupted
from .io.checkpoint import load_checkpoint, save_checkpoint
from .io.folders import check_writable, claim_output_folder, clear_previous_run
from .io.provenance import provenance
from .io.results import ResultsWriter
from .options import to_toml
from .scene import Scene
from .writers import default_writers, model_output


class SimulationError(RuntimeError):
    """A run stopped by a guard or an error; the message says where and when."""


@dataclass
class RunSummary:
    """What a run did.  ``status``: finished | stopped | interrupted | failed; ``details``: the
    model's own summary (a coupled run's stages, x_e, timings)."""

    status: str
    time: float
    steps: int
    wall_run: float
    wall_compile: float
    wall_prepare: float
    out_dir: Path | None
    result: Path | None
    frames: list = field(default_factory=list)
    animation: Path | None = None
    message: str = ""
    signal: int | None = None
    details: dict = field(default_factory=dict)
    continue_command: str = ""

    def throughput(self, n_items: int) -> float:
        """Item-steps per second of the run phase (e.g. stone-steps/s)."""
        return n_items * self.steps / self.wall_run if self.wall_run > 0 else math.nan


LOGGER = logging.getLogger("tisim")
_BAR = {"active": 0}  # progress bars on the terminal now (log lines then go through tqdm.write)


class LogHandler(logging.StreamHandler):
    """tisim's console handler: ``[tisim] message`` on stderr; while a progress bar is on the
    terminal the line is written through ``tqdm.write`` so the bar is redrawn below it."""

    def __init__(self):
        super().__init__(sys.stderr)
        self.setFormatter(logging.Formatter("[tisim] %(message)s"))

    def emit(self, record):
        self.stream = sys.stderr  # the current one (a test's capture, a redirected stderr)
        if _BAR["active"]:
            from tqdm import tqdm

            try:
                tqdm.write(self.format(record), file=sys.stderr)
            except Exception:  # noqa: BLE001 - logging must not raise
                self.handleError(record)
        else:
            super().emit(record)


def configure_logging(level: str = "INFO") -> logging.Logger:
    """The ``tisim`` logger at ``level`` with tisim's console handler (the CLI's ``--log-level``);
    it then does not propagate to the root logger, so a line is printed once."""
    if not any(isinstance(h, LogHandler) for h in LOGGER.handlers):
        LOGGER.addHandler(LogHandler())
    LOGGER.setLevel(getattr(logging, str(level).upper()))
    LOGGER.propagate = False
    return LOGGER


def _default_log(msg: str):
    """A run's log line on the ``tisim`` logger (INFO).  With no handler configured anywhere
    (a script that never set up logging) tisim's console handler is added, so the line shows."""
    if not LOGGER.handlers and not logging.getLogger().handlers:
        configure_logging("INFO")
    LOGGER.info(msg)


class _Progress:
    """A tqdm bar on a terminal, log lines every ``interval`` wall seconds otherwise."""

    def __init__(self, mode: str, t0: float, t_end: float, interval: float, log):
        if mode == "auto":
            mode = "bar" if sys.stderr.isatty() else "log"
        self.mode, self.t0, self.t_end, self.interval, self.log = mode, t0, t_end, interval, log
        self.bar = None
        self.last = _time.perf_counter()
        self.start = self.last
        if mode == "bar":
            from tqdm import tqdm

            self.bar = tqdm(total=max(t_end - t0, 0.0), unit="s", unit_scale=False, desc="simulated",
                            bar_format="{l_bar}{bar}| {n:.3f}/{total:.3f} s [{elapsed}<{remaining}]")
            self.shown = t0
            _BAR["active"] += 1

    def update(self, t: float, step: int, extra: str = ""):
        if self.mode == "bar":
            self.bar.update(t - self.shown)
            self.shown = t
        elif self.mode == "log":
            now = _time.perf_counter()
            if now - self.last >= self.interval:
                self.last = now
                done = (t - self.t0) / max(self.t_end - self.t0, 1e-300)
                el = now - self.start
                eta = el * (1 - done) / done if done > 0 else math.inf
                self.log(f"t = {t:.4g}/{self.t_end:.4g} s ({100 * done:.1f}%), step {step}, "
                         f"elapsed {el:.1f} s, ETA {eta:.0f} s {extra}")

    def close(self):
        if self.bar is not None:
            self.bar.close()
            self.bar = None
            _BAR["active"] = max(_BAR["active"] - 1, 0)


class _StopOnSignal:
    """SIGINT / SIGTERM set a flag that the loop reads after each step; a second signal stops
    at once (KeyboardInterrupt).  Installed only in the main thread; restored on exit."""

    SIGNALS = (signal.SIGINT, signal.SIGTERM)

    def __init__(self, log):
        self.log = log
        self.received: int | None = None
        self.previous = {}

    def __enter__(self):
        if threading.current_thread() is threading.main_thread():
            for s in self.SIGNALS:
                self.previous[s] = signal.signal(s, self._handle)
        return self

    def _handle(self, signum, frame):
        if self.received is not None:
            raise KeyboardInterrupt(f"second signal {signal.Signals(signum).name}")
        self.received = signum
        self.log(f"{signal.Signals(signum).name} received: finishing the current step, then a checkpoint "
                 "(send it again to stop at once, without one)")

    def __exit__(self, *exc):
        for s, h in self.previous.items():
            signal.signal(s, h)
        return False


class Simulation:
    """Runs a :class:`~tisim.scene.Scene` and writes its results.

    Parameters
    ----------
    scene : Scene (built, or it is built here)
    out_dir : folder for ``result.h5``, ``frames/``, ``checkpoint.h5`` (None: write nothing).
        A folder that already holds a result is refused (:class:`~tisim.errors.InputError`)
        unless ``overwrite=True``, which removes that run's files when the new one starts.
    log : callable taking one message string (default: stderr with a ``[tisim]`` prefix)
    command_line : recorded in the provenance (default ``sys.argv``)

    ``run()`` runs to the end; ``step()`` advances one step (one phase of a coupled case) for
    interactive use; ``run()`` after some ``step()`` calls goes on from there.
    """

    def __init__(self, scene: Scene, out_dir=None, *, log=None, command_line: str | None = None,
                 overwrite: bool = False, _restart: bool = False):
        self.out_dir = Path(out_dir) if out_dir is not None else None
        if self.out_dir is not None and not _restart:
            claim_output_folder(self.out_dir, overwrite=overwrite)
        self.overwrite = overwrite
        self.scene = scene
        self.case = scene.case
        self.options = scene.options
        self._user_log = log or _default_log
        self._log_buffer: list[tuple[float, str]] = []  # lines before result.h5 is open
        self.command_line = command_line
        if not scene.models:
            scene.build()
        self.model = scene.primary
        self.phased = bool(getattr(self.model, "phased", False))
        if self.phased:
            self.model.log = self.log
        self._restarted = _restart
        self._prepared = False
        self._started = False
        self.writer: ResultsWriter | None = None
        self.wall_compile = self.wall_prepare = self.wall_run = 0.0
        self.initial_reference = None
        self.writers = {} if self.phased else default_writers(self)
        self._t_end = self.options.run.end_time
        self._stopper = None
        self.run_id = uuid.uuid4().hex[:16]   # one run: kept by its continuations, written into result and checkpoints
        self._checkpoint_written = False
        self._continued_from: Path | None = None
        self._wall0 = _time.perf_counter()

    # ------------------------------------------------------------------ log
    def log(self, msg: str):
        """A log line: to the run's log callable (default: the ``tisim`` logger) and into the
        result's ``/log`` record (simulated time, message), buffered until result.h5 is open."""
        self._user_log(msg)
        t = float(getattr(getattr(self, "model", None), "time", 0.0) or 0.0)
        if getattr(self, "writer", None) is not None:
            self.writer.append_log(t, msg)
        else:
            self._log_buffer.append((t, msg))

    def _flush_log_after_close(self):
        """The lines said after result.h5 was closed (the run's last line, figure messages) into
        its log, the file reopened for that only (its status is not touched)."""
        if self._log_buffer and self.writer is None and self.result_path is not None and self.result_path.exists():
            try:
                w = ResultsWriter(self.result_path, mode="a")
            except OSError:  # noqa: BLE001 - a log line must not fail a finished run
                return
            try:
                for t, msg in self._log_buffer:
                    w.append_log(t, msg)
                self._log_buffer.clear()
            finally:
                w.close()

    def _flush_log(self):
        if self.writer is not None:
            for t, msg in self._log_buffer:
                self.writer.append_log(t, msg)
            self._log_buffer.clear()

    # ------------------------------------------------------------------ properties
    @property
    def time(self) -> float:
        return self.model.time

    @property
    def steps(self) -> int:
        return self.model.step_count

    @property
    def frames(self) -> list:
        fw = self.writers.get("frames")
        return list(fw.frames) if fw is not None else []

    @property
    def result_path(self) -> Path | None:
        return None if self.out_dir is None else self.out_dir / "result.h5"

    @property
    def checkpoint_path(self) -> Path | None:
        return None if self.out_dir is None else self.out_dir / "checkpoint.h5"

    def continue_command(self) -> str:
        return "" if self.checkpoint_path is None else f"tisim run --restart {self.checkpoint_path}"

    # ------------------------------------------------------------------ set-up
    def prepare(self):
        """Gravity deposition (stones; the coupled section) and the checks made before t = 0."""
        if self._prepared:
            return
        t0 = _time.perf_counter()
        if not self._restarted:
            self.scene.prepare(log=self.log)
            check = getattr(self.model, "pre_run_problems", None)
            problems = check(self.options.guards) if check else []
            if problems:
                raise SimulationError("; ".join(problems))
        self.wall_prepare = _time.perf_counter() - t0
        if not self.phased:
            previous = self.result_path if (self._restarted and self.result_path is not None
                                            and self.result_path.exists()) else None
            self.initial_reference = model_output(self.model).initial_reference(self.model, previous)
        self._prepared = True

    def _open_writer(self):
        if self.out_dir is None or self.writer is not None:
            return
        self.out_dir.mkdir(parents=True, exist_ok=True)
        if self._restarted and self.result_path.exists():
            self.writer = ResultsWriter(self.result_path, mode="a")
            if self.phased:
                self.model.truncate_results(self.writer)
                for p in self.out_dir.glob("checkpoint_stage*.h5"):  # copies of stages dropped above
                    k = p.stem.removeprefix("checkpoint_stage")
                    if k.isdigit() and int(k) > self.model.stage:
                        p.unlink()
            else:
                self.writer.truncate_after(self.time)
            self.writer.set_attrs("/", status="running", message="", steps_reached=self.steps)
            for stale in ("failed_time", "failed_step"):
                if stale in self.writer.f.attrs:
                    del self.writer.f.attrs[stale]
            self.writer.set_attrs("restarts", **{f"at_{self.steps}": self.time})
        else:
            if self.overwrite:
                clear_previous_run(self.out_dir)
            self.writer = ResultsWriter(self.result_path, mode="w")
            self.writer.set_attrs("provenance", **provenance(self.case, self.command_line))
            self.writer.set_attrs("/", time_units="s", length_units="m", kind=self.model.kind,
                                  name=self.options.run.name, case_fingerprint=self.case.fingerprint(),
                                  run_id=self.run_id,
                                  coordinates="x horizontal toward the shore, z up from SWL; per metre width")
            if self.phased:
                self.model.write_static(self.writer)
            else:
                model_output(self.model).write_static(self.writer, self.model)
                if self.writers["frames"].schedules:
                    from .render.model_frames import static_frames

                    static_frames(self.out_dir, self.model, self.options.output, self.options.run.name)
        if self.phased:
            self.model.writer = self.writer
        self._flush_log()

    def _warmup(self):
        """Compile the kernels before the timed run (a zero-length step changes no state)."""
        t0 = _time.perf_counter()
        if not self.phased:
            self.model.warmup()
        self.wall_compile = _time.perf_counter() - t0

    # ------------------------------------------------------------------ outputs
    def _fire(self, force_all: bool = False, final: bool = False):
        """Run the writers due now (all of them with ``force_all``, except checkpoints)."""
        t, n = self.time, self.steps
        wall = _time.perf_counter() - self._wall0
        w = self.writers
        if "probes" in w:
            w["probes"].write(self, final=force_all)
        diag = None
        if force_all or self._guards.due(t, n, wall):
            diag = self.model.check(self.options.guards)
        if w["diagnostics"].due(t, n, wall) or force_all:
            w["diagnostics"].write(self, diagnostics=diag)
        if w["snapshots"].due(t, n, wall) or force_all:
            w["snapshots"].write(self)
        fr = w["frames"]
        if fr.due(t, n, wall) or (final and fr.schedules and not fr.frames):
            fr.write(self)
        if w["checkpoints"].due(t, n, wall) and not force_all:
            w["checkpoints"].write(self)
        return diag

    def _next_event(self, t_end: float) -> float:
        return min([t_end] + [wr.next_time() for wr in self.writers.values()])

    # ------------------------------------------------------------------ stepping
    def step(self):
        """One step of the primary model (shortened to land on the next output time), then the
        outputs due; for a coupled case, one phase.  Returns the phase's name (coupled) or None."""
        if not self._started:
            self.start()
        if self.phased:
            return self._run_phase()
        self._advance(max_steps=1)
        return None

    def _run_phase(self):
        name = self.model.next_phase()
        if name is None:
            return None
        self.model.run_phase(name)
        if self.out_dir is not None:
            self.checkpoint(copy_as=self.model.checkpoint_copy_name(name))
        return name

    def _advance(self, max_steps: int = 5000):
        """Up to ``max_steps`` steps, stopping at the next output event; then fire what is due."""
        t, dt = self.time, self.model.dt
        t_evt = self._next_event(self._t_end)
        if self.model.variable_dt:  # one step, stretched or split so that it lands on the event
            rem = t_evt - t
            if rem <= dt * (1.0 + 1e-9):
                dt = rem
            elif rem < 2.0 * dt:
                dt = 0.5 * rem
            if dt > 1e-12 * max(self.model.dt, 1e-300):
                self.model.step(dt)
            self._fire()
            return
        n = int(math.floor((t_evt - t) / dt * (1.0 + 1e-12)))
        n = min([n, max_steps, self._guards.every - self.steps % self._guards.every]
                + [wr.steps_to_next(self.steps) for wr in self.writers.values()])
        r = self.options.run
        if r.max_steps:
            n = min(n, r.max_steps - self.steps)
        if n >= 1:
            self.model.advance(n)
        elif t_evt - t > 1e-12 * dt:
            self.model.step(t_evt - t)  # the short step onto an output time
        self._fire()

    def start(self, end_time: float | None = None):
        """Prepare, open the results file, compile, write the t = 0 outputs (called by ``run``)."""
        if end_time is not None:
            self._t_end = float(end_time)
        if self._started:
            return
        from .schedule import EverySteps

        self._guards = EverySteps(self.options.guards.check_every)
        self._t_begin = _time.perf_counter()
        self.prepare()
        self._open_writer()
        self._warmup()
        self._wall0 = _time.perf_counter()
        self._started = True
        if self.phased:
            if self.out_dir is not None:
                self.checkpoint()   # a phase boundary (the packed section, or the state continued from)
        elif not self._restarted:
            self._fire(force_all=True)
        elif "probes" in self.writers:  # the first probe time after the restart is interpolated as before
            self.writers["probes"].previous = (self.time, self.writers["probes"].probes.read(self.model))

    def _done(self) -> bool:
        if self.phased:
            return self.model.next_phase() is None
        return self.time >= self._t_end - 1e-9 * max(1.0, self._t_end)

    def _stop_reason(self, t_run0: float) -> tuple[str, str] | None:
        """Why the loop stops now: (status, message), or None to go on."""
        r = self.options.run
        if self._stopper is not None and self._stopper.received is not None:
            name = signal.Signals(self._stopper.received).name
            return "interrupted", f"interrupted by {name} at t = {self.time:.6g} s (step {self.steps})"
        if self._done():
            return "finished", ""
        if r.max_steps and not self.phased and self.steps >= r.max_steps:
            return "stopped", (f"stopped at run.max_steps = {r.max_steps} (t = {self.time:.6g} s); to go on, raise "
                               "run.max_steps (it counts every step of the run) and continue with "
                               "`tisim run CASE --restart CHECKPOINT`")
        if r.wall_limit and _time.perf_counter() - t_run0 >= r.wall_limit:
            return "stopped", f"stopped at run.wall_limit = {r.wall_limit:g} s of wall time (t = {self.time:.6g} s)"
        return None

    def run(self, end_time: float | None = None) -> RunSummary:
        """Run to ``end_time`` (default ``run.end_time``; a coupled case: its last phase).

        Returns a :class:`RunSummary`; raises :class:`SimulationError` when a guard stops the
        run (the results keep what was written, marked ``failed``).  SIGINT / SIGTERM end it
        with status ``interrupted`` and a checkpoint to continue from (not an exception)."""
        r = self.options.run
        status, message = "running", ""
        self.wall_run = 0.0
        with _StopOnSignal(self.log) as stopper:
            self._stopper = stopper
            if self.phased:
                self.model.should_stop = lambda: stopper.received is not None
            try:
                self.start(end_time)
                self.log(f"{r.name}: {self.model.describe()}; compile/warm-up {self.wall_compile:.2f} s"
                         + (f", preparation {self.wall_prepare:.1f} s" if self.wall_prepare > 0.05 else ""))
                prog = None if self.phased else _Progress(r.progress, self.time, self._t_end,
                                                          r.progress_interval, self.log)
                t_run0 = _time.perf_counter()
                try:
                    while True:
                        reason = self._stop_reason(t_run0)
                        if reason is not None:
                            status, message = reason
                            break
                        if self.phased:
                            self._run_phase()
                        else:
                            self._advance()
                            prog.update(self.time, self.steps)
                finally:
                    self.wall_run = _time.perf_counter() - t_run0
                    if prog is not None:
                        prog.close()
                if not self.phased:
                    self._fire(force_all=True, final=True)
                    self.checkpoint()
            except RunInterrupted as exc:  # a phased model stopped inside a phase: the last phase's checkpoint stands
                status, message = "interrupted", (f"interrupted by {signal.Signals(self._stopper.received).name} "
                                                  f"{exc}; the checkpoint of the last phase continues it")
            except KeyboardInterrupt as exc:
                status, message = "interrupted", (f"stopped at once ({exc or 'KeyboardInterrupt'}) at t = "
                                                  f"{self.time:.6g} s; no checkpoint written for this point")
                self._record_failure()
            except Exception as exc:  # noqa: BLE001 - every failure is recorded, then re-raised
                status, message = "failed", str(exc)
                self._record_failure()
                self._finish(status, message)
                from .dem.model import StoneError
                from .flume.model import FlumeError
                from .coupling.coupler import CouplingError

                if isinstance(exc, (StoneError, FlumeError, CouplingError)):
                    raise SimulationError(message) from exc
                raise
            finally:
                self._stopper = None
                if self.phased:
                    self.model.should_stop = lambda: False
            # still under the handler: a signal now leaves the status written and skips nothing
            summary = self._finish(status, message, stopper.received)
        self.log(f"{status} at t = {self.time:.6g} s after {self.steps} {'phases' if self.phased else 'steps'}: "
                 f"run {self.wall_run:.2f} s wall, compile {self.wall_compile:.2f} s"
                 + (f" ({message})" if message else "")
                 + (f"; continue with: {summary.continue_command}" if status in ("interrupted", "stopped")
                    and summary.continue_command else ""))
        self._flush_log_after_close()
        return summary

    def _record_failure(self):
        """Keep the last state in the results (a failed or hard-stopped run)."""
        if self.writer is None or self.phased:
            return
        try:
            if "probes" in self.writers:
                self.writers["probes"].flush(self)
            self.writers["snapshots"].write(self)
            self.writer.set_attrs("/", failed_time=self.time, failed_step=self.steps)
        except Exception:  # noqa: BLE001 - a broken state must not hide the original error
            pass

    def _model_warnings(self) -> list[str]:
        out = []
        for m in self.scene.models.values():
            out.extend(getattr(m, "warnings", []) or [])
        return list(dict.fromkeys(out))

    def _finish(self, status, message, signum=None) -> RunSummary:
        """Close the results with the status; draw the figures and the animation (a figure that
        fails is logged and leaves the results intact)."""
        anim = None
        details = self.model.summary() if (self.phased and status != "failed") else {}
        if details:
            details["wall_s"] = _time.perf_counter() - self._t_begin
        if self.phased and status == "finished":
            self.model.end_run()
        command = self.continue_command() if status in ("interrupted", "stopped") else ""
        if "run.max_steps" in message:
            command = ""
        elif command and not self._checkpoint_written:
            if self._continued_from is not None:
                command = f"tisim run --restart {self._continued_from}"
            else:
                command, message = "", (message + "; no checkpoint was written before the stop: run the case again "
                                        "(with --overwrite into this folder)")
        if self.writer is not None:
            self.writer.set_attrs("run", steps=self.steps, time=self.time, wall_run=self.wall_run,
                                  wall_compile=self.wall_compile, wall_prepare=self.wall_prepare,
                                  frames=len(self.frames))
            self.writer.set_attrs("/", time_reached=self.time, steps_reached=self.steps, continue_command=command,
                                  warnings=self._model_warnings())
            if details:
                self.writer.set_attrs("summary", **details)
            self.writer.close(status, message)
            self.writer = None
            if self.phased:
                self.model.writer = None
        if self.out_dir is not None and self.result_path.exists():
            t0 = _time.perf_counter()
            from .render.model_frames import final_outputs

            try:
                final_outputs(self.model.kind, self.out_dir, self.result_path, self.options.run.name)
            except Exception as exc:  # noqa: BLE001 - a plot must not lose the run
                self.log(f"figures not written: {exc} (a bug in tisim; its traceback follows)\n"
                         + traceback.format_exc())
            if details:
                details["timings"]["output"] += _time.perf_counter() - t0
                import json

                import h5py

                with h5py.File(self.result_path, "a") as f:
                    f["summary"].attrs["timings"] = json.dumps(details["timings"])
        kind = self.options.output.animation
        if self.out_dir is not None and kind != "none" and len(self.frames) > 1:
            from .render.animation import write_animation

            try:
                anim = write_animation(self.frames, self.out_dir / f"animation.{kind}")
            except Exception as exc:  # noqa: BLE001 - an encoder problem must not lose the run
                self.log(f"animation not written: {exc}\n" + traceback.format_exc())
        return RunSummary(status, self.time, self.steps, self.wall_run, self.wall_compile, self.wall_prepare,
                          self.out_dir, self.result_path, self.frames, anim, message, signum, details, command)

    # ------------------------------------------------------------------ checkpoint
    def _sim_state(self) -> dict:
        from . import runtime

        return dict(kind=self.model.kind, fingerprint=self.case.fingerprint(), case_name=self.options.run.name,
                    run_id=self.run_id, steps=self.steps, time=self.time, precision=runtime.info().precision,
                    arch=runtime.info().arch,
                    writers={k: w.state() for k, w in self.writers.items()})

    def checkpoint(self, path=None, copy_as: str | None = None) -> Path | None:
        """Save the full state (models, clock, RNG, writers' schedules) for :meth:`restart`;
        ``copy_as``: also keep a copy under that name beside it."""
        path = path or self.checkpoint_path
        if path is None:
            return None
        if "probes" in self.writers and self.writer is not None:
            self.writers["probes"].flush(self)  # every sample up to the checkpoint is on disk with it
        models, own = self.scene.state_dicts()
        state = self._sim_state()
        state["model"] = own
        # the resolved options (quick and overrides applied), so that a restart runs the same case
        path = save_checkpoint(path, models, state, to_toml(self.options))
        if copy_as:
            shutil.copyfile(path, Path(path).with_name(copy_as))
        if self.writer is not None:  # how far the result's rows go, for a later restart's check
            self.writer.set_attrs("/", checkpoint_steps=self.steps, checkpoint_time=self.time)
        if Path(path) == self.checkpoint_path:
            self._checkpoint_written = True
        return path

    @classmethod
    def restart(cls, checkpoint, out_dir=None, *, case=None, log=None, command_line=None,
                overwrite: bool = False) -> "Simulation":
        """Continue a run from a checkpoint (verified first).

        ``out_dir`` (default: the checkpoint's folder) receives the continued results: its
        ``result.h5`` is appended to, and must belong to the same case; an empty folder gets a
        copy of the result beside the checkpoint.  ``case`` (a :class:`~tisim.case.Case`,
        optional) replaces the checkpoint's run and output settings (e.g. a later
        ``run.end_time``); its model sections and seed must be the checkpoint's
        (:meth:`~tisim.case.Case.fingerprint`), else :class:`~tisim.errors.InputError`.  A result
        of another run, or one that went further than the checkpoint (a later stage, later rows),
        is refused unless ``overwrite=True`` (its later rows are then dropped)."""
        from .case import load_case

        checkpoint = Path(checkpoint)
        ck = load_checkpoint(checkpoint)
        st = ck["simulation"]
        fp = st.get("fingerprint")
        if fp is None or "writers" not in st:
            raise InputError(f"--restart {checkpoint}: written by an older tisim (no case fingerprint); rerun the case")
        saved = load_case(ck["case_text"])
        if case is not None and case.fingerprint() != fp:
            raise InputError(f"--restart {checkpoint}: the checkpoint is of case {st.get('case_name', '?')!r} "
                             f"(fingerprint {fp}); {case.name} (case {case.options.run.name!r}) computes something "
                             f"else (fingerprint {case.fingerprint()}: its model sections or seed differ)")
        case = case or saved
        from . import runtime

        prec = runtime.ensure_init().precision
        if st.get("precision", prec) != prec:
            raise InputError(f"--restart {checkpoint}: written in float{st['precision']}; this run is float{prec} "
                             f"(continue with --precision {st['precision']}: another precision is another computation)")
        out_dir = Path(out_dir) if out_dir is not None else checkpoint.parent
        check_writable(out_dir)
        result, source = out_dir / "result.h5", checkpoint.parent / "result.h5"
        copy_from, fresh_because = None, ""
        if result.exists():
            _check_result_continues(result, st, checkpoint, overwrite)
        elif source.exists() and source.resolve() != result.resolve():
            try:
                _check_result_continues(source, st, checkpoint, overwrite=True)
                copy_from = source
            except InputError as exc:  # not this run's result: the continued run starts one of its own
                fresh_because = f"{source} is not this run's result ({exc})"
        scene = Scene(case).build(place=False)
        reading = result if result.exists() else copy_from
        scene.load_state_dicts(ck["models"], st.get("model"), reading)
        if copy_from is not None:
            shutil.copyfile(copy_from, result)
        sim = cls(scene, out_dir, log=log, command_line=command_line, _restart=True)
        sim.run_id = st.get("run_id", sim.run_id)
        sim._continued_from = checkpoint
        if fresh_because:
            sim.log(f"{fresh_because}; the continued run writes a new {result}")
        for k, v in st["writers"].items():
            if k in sim.writers:
                sim.writers[k].load(v, sim.time)
        return sim


def _check_result_continues(result: Path, st: dict, checkpoint: Path, overwrite: bool):
    """Refuse to continue the run of checkpoint state ``st`` into ``result`` when the result is
    damaged, of another case or another run, or (without ``overwrite``) holds later progress."""
    from .io.results import open_results

    with open_results(result) as res:  # damaged, locked or foreign files: InputFileError
        a = res.attrs()
    fp, rfp = st.get("fingerprint"), a.get("case_fingerprint")
    rfp = None if rfp is None else str(rfp)
    if rfp != fp:
        raise InputError(f"--out {result.parent}: its result.h5 belongs to another case (fingerprint {rfp}), not to "
                         f"the checkpoint's (fingerprint {fp}); continue into the checkpoint's folder or an empty one")
    rid = a.get("run_id")
    if rid is not None and st.get("run_id") is not None and str(rid) != st["run_id"]:
        raise InputError(f"--out {result.parent}: its result.h5 is another run of the same case (run {rid}, the "
                         f"checkpoint's is {st['run_id']}); its rows would not join up: continue into the "
                         "checkpoint's folder or an empty one")
    # how far the result went; a failed run's rows after its last checkpoint are the failure's
    # and are dropped by the restart as usual
    marks = ("checkpoint_steps",) if str(a.get("status")) == "failed" else ("steps_reached", "checkpoint_steps")
    done = max([int(a[k]) for k in marks if k in a] + [0])
    if done > int(st.get("steps", 0)) and not overwrite:
        raise InputError(f"--restart {checkpoint}: {result} went further (step {done}) than the checkpoint "
                         f"(step {st.get('steps', 0)}, t = {float(st.get('time', 0.0)):.6g} s); continuing would drop "
                         "the later rows: continue into an empty --out to branch off, or give --overwrite to drop them")
