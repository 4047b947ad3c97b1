"""Simulation: the run loop.

* Clock in float64 on the host; the step is shortened so that every time-based output lands
  exactly on its time.
* Schedules: state snapshots and frames every Δt of simulated time, diagnostics and guards
  every N steps, checkpoints every Δt simulated and every Δt of wall time.
* Stops at ``run.end_time``, ``run.max_steps`` or ``run.wall_limit``.
* Kernel compilation (warm-up) is timed apart from the run.
* Guards (NaN/Inf, overlap, runaway speed, stone out of the domain) stop the run with a message
  saying where and when; the results file then keeps everything written so far, with
  status "failed" and the message, and the last state is saved.
"""
from __future__ import annotations

import math
import sys
import time as _time
from dataclasses import dataclass, field
from pathlib import Path

from .io.checkpoint import load_checkpoint, save_checkpoint
from .io.provenance import provenance
from .io.results import ResultsWriter
from .scene import Scene
from .schedule import EverySteps, EveryTime, EveryWall


class SimulationError(RuntimeError):
    """A run stopped by a guard or an error; the message says where and when."""


@dataclass
class RunSummary:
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

    def throughput(self, n_items: int) -> float:
        """Item-steps per second of the run phase (e.g. stone-steps/s)."""
        return n_items * self.steps / self.wall_run if self.wall_run > 0 else math.nan


def _default_log(msg: str):
    print(f"[tisim] {msg}", file=sys.stderr, flush=True)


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

    def update(self, t: float, step: int, extra: str = ""):
        if self.mode == "bar":
            self.bar.update(t - self.shown)
            self.shown = t
            if extra:
                self.bar.set_postfix_str(extra, refresh=False)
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


class Simulation:
    """Runs a :class:`~tisim.scene.Scene` and writes its results.

    Parameters
    ----------
    scene : Scene (built, or it is built here)
    out_dir : folder for ``result.h5``, ``frames/``, ``checkpoint.h5`` (None: write nothing)
    log : callable taking one message string (default: stderr with a ``[tisim]`` prefix)
    command_line : recorded in the provenance (default ``sys.argv``)

    ``run()`` runs to the end; ``step()`` advances one step for interactive use.
    """

    def __init__(self, scene: Scene, out_dir=None, *, log=None, command_line: str | None = None):
        self.scene = scene
        self.case = scene.case
        self.options = scene.options
        self.out_dir = Path(out_dir) if out_dir is not None else None
        self.log = log or _default_log
        self.command_line = command_line
        if not scene.models:
            scene.build()
        self.model = scene.primary
        self._prepared = False
        self._restarted = False
        self.writer: ResultsWriter | None = None
        self.frames: list[Path] = []
        self.frame_index = 0
        self.wall_compile = 0.0
        self.wall_prepare = 0.0
        self.wall_run = 0.0
        self._initial_pos = None
        self._view = None
        self._view_restart = None
        self._started = False
        self._last_diag = -1
        self._last_snap = -1
        o = self.options.output
        self.sched = {
            "snapshot": EveryTime(o.state_every) if o.state_every > 0 else None,
            "frame": EveryTime(o.frames_every) if o.frames_every > 0 else None,
            "checkpoint": EveryTime(o.checkpoint_every) if o.checkpoint_every > 0 else None,
            "checkpoint_wall": EveryWall(o.checkpoint_wall_every) if o.checkpoint_wall_every > 0 else None,
            "diagnostics": EverySteps(o.diagnostics_every),
            "guards": EverySteps(self.options.guards.check_every),
            "probes": None,
        }
        every = getattr(getattr(self.model, "options", None), "probe_every", 0.0)
        if every and every > 0:
            self.sched["probes"] = EveryTime(every)

    # ------------------------------------------------------------------ properties
    @property
    def time(self) -> float:
        return self.model.time

    @property
    def steps(self) -> int:
        return self.model.step_count

    @property
    def result_path(self) -> Path | None:
        return None if self.out_dir is None else self.out_dir / "result.h5"

    @property
    def checkpoint_path(self) -> Path | None:
        return None if self.out_dir is None else self.out_dir / "checkpoint.h5"

    # ------------------------------------------------------------------ set-up
    def _adapter(self):
        from .flume.model import FlumeModel

        if isinstance(self.model, FlumeModel):
            from .flume import output
        else:
            from .dem import output
        return output

    def prepare(self):
        """Gravity deposition and the checks made before t = 0 (idempotent)."""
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
        previous = self.result_path if (self._restarted and self.result_path is not None
                                        and self.result_path.exists()) else None
        self._initial_pos = self._adapter().initial_reference(self.model, previous)
        self._view = self._view_restart or self._adapter().frame_view(self.model, self.options.output)
        self._prepared = True

    def _open_writer(self):
        if self.out_dir is None or self.writer is not None:
            return
        self.out_dir.mkdir(parents=True, exist_ok=True)
        ad = self._adapter()
        if self._restarted and self.result_path.exists():
            self.writer = ResultsWriter(self.result_path, mode="a")
            self.writer.truncate_after(self.time)
            self.writer.set_attrs("/", status="running")
            self.writer.set_attrs("restarts", **{f"at_{self.steps}": self.time})
        else:
            self.writer = ResultsWriter(self.result_path, mode="w")
            self.writer.set_attrs("provenance", **provenance(self.case, self.command_line))
            self.writer.set_attrs("/", time_units="s", length_units="m",
                                  coordinates="x horizontal toward the shore, z up from SWL; per metre width")
            ad.write_static(self.writer, self.model)
            if hasattr(ad, "static_frames"):
                ad.static_frames(self.out_dir, self.model, self.options.output, self.options.run.name)

    # ------------------------------------------------------------------ stepping
    def _warmup(self):
        """Compile the kernels before the timed run (a zero-length step changes no state)."""
        t0 = _time.perf_counter()
        self.model.warmup()
        self.wall_compile = _time.perf_counter() - t0

    def _fire(self, force_all: bool = False, final: bool = False):
        """Run the outputs due now."""
        ad = self._adapter()
        t, n = self.time, self.steps
        probes = getattr(self.model, "probes", None)
        if probes is not None and probes.n:
            sch = self.sched["probes"]
            if sch is None:  # every step
                if n != getattr(self, "_last_probe", -1):
                    probes.sample(self.model)
                    self._last_probe = n
            else:
                # the steps do not land on probe times: the values at each probe time passed
                # since the last step are interpolated linearly in time (uniform records)
                now = (t, probes.read(self.model))
                tol = 1e-9 * max(1.0, abs(t)) + 1e-12
                times = []
                while sch.next_time() <= t + tol:
                    times.append(sch.next_time())
                    sch.k += 1
                probes.record_between(getattr(self, "_probe_prev", None), now, times)
                self._probe_prev = now
            if force_all or len(probes.buffer) >= 500:
                probes.flush(self.writer)
        wall = _time.perf_counter() - self._wall0
        s = self.sched
        diag = None
        if force_all or s["guards"].due(t, n, wall):
            diag = self.model.check(self.options.guards)
        if self.writer is not None and (s["diagnostics"].due(t, n, wall) or force_all) and n != self._last_diag:
            diag = diag or self.model.diagnostics()
            ad.write_diagnostics(self.writer, self.model, diag)
            self._last_diag = n
        snap = s["snapshot"]
        if self.writer is not None and ((snap and snap.due(t, n, wall)) or force_all) and n != self._last_snap:
            ad.write_snapshot(self.writer, self.model)
            self._last_snap = n
        fr = s["frame"]
        if self.out_dir is not None and fr and (fr.due(t, n, wall) or (final and not self.frames)):
            path = self.out_dir / "frames" / f"frame_{self.frame_index:05d}.png"
            ad.render_frame(path, self.model, self.options.output, self._view, self._initial_pos,
                            title=self.options.run.name)
            self.frames.append(path)
            self.frame_index += 1
        if self.out_dir is not None:
            ck, ckw = s["checkpoint"], s["checkpoint_wall"]
            due_sim = bool(ck is not None and ck.due(t, n, wall))
            due_wall = bool(ckw is not None and ckw.due(t, n, wall))
            if (due_sim or due_wall) and not force_all:
                self.checkpoint()
        return diag

    def _next_event(self, t_end: float) -> float:
        # probes are interpolated between steps (see _fire), so they do not shorten the step
        times = [s.next_time() for k, s in self.sched.items() if s is not None and k != "probes"]
        return min([t_end] + times)

    def step(self):
        """One step of the primary model (shortened to land on the next output time), then the outputs due."""
        if not self._started:
            self.start()
        self._advance(max_steps=1)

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
        for s in self.sched.values():
            if isinstance(s, EverySteps):
                n = min(n, s.every - self.steps % s.every)
        r = self.options.run
        if r.max_steps:
            n = min(n, r.max_steps - self.steps)
        n = min(n, max_steps)
        if n >= 1:
            self.model.advance(n)
        elif t_evt - t > 1e-12 * dt:
            self.model.step(t_evt - t)  # the short step onto an output time
        self._fire()

    def start(self, end_time: float | None = None):
        """Prepare, open the results file, compile, write the t = 0 outputs (called by ``run``)."""
        self._t_end = self.options.run.end_time if end_time is None else float(end_time)
        if self._started:
            return
        self._started = True
        self.prepare()
        self._open_writer()
        self._warmup()
        self._wall0 = _time.perf_counter()
        if not self._restarted:
            self._fire(force_all=True)

    def run(self, end_time: float | None = None) -> RunSummary:
        """Run to ``end_time`` (default ``run.end_time``); returns a :class:`RunSummary`."""
        r = self.options.run
        status, message = "finished", ""
        try:
            self.start(end_time)
            self.log(f"{self.options.run.name}: {self._describe()}; compile/warm-up {self.wall_compile:.2f} s"
                     + (f", preparation {self.wall_prepare:.1f} s" if self.wall_prepare > 0.05 else ""))
            prog = _Progress(r.progress, self.time, self._t_end, r.progress_interval, self.log)
            t_run0 = _time.perf_counter()
            try:
                while True:
                    if self.time >= self._t_end - 1e-9 * max(1.0, self._t_end):
                        break
                    if r.max_steps and self.steps >= r.max_steps:
                        message = f"stopped at run.max_steps = {r.max_steps}"
                        break
                    wall = _time.perf_counter() - t_run0
                    if r.wall_limit and wall >= r.wall_limit:
                        message = f"stopped at run.wall_limit = {r.wall_limit:g} s of wall time"
                        break
                    self._advance()
                    prog.update(self.time, self.steps)
            finally:
                self.wall_run = _time.perf_counter() - t_run0
                prog.close()
            self._fire(force_all=True, final=True)
            self.checkpoint()
        except Exception as exc:  # noqa: BLE001 - every failure is recorded, then re-raised
            status, message = "failed", str(exc)
            self._record_failure(exc)
            if isinstance(exc, (SimulationError,)):
                raise
            from .dem.model import StoneError
            from .flume.model import FlumeError

            if isinstance(exc, (StoneError, FlumeError)):
                raise SimulationError(message) from exc
            raise
        finally:
            anim = self._finish(status, message)
        self.log(f"{status} at t = {self.time:.6g} s after {self.steps} steps: run {self.wall_run:.2f} s wall, "
                 f"compile {self.wall_compile:.2f} s" + (f" ({message})" if message else ""))
        return RunSummary(status, self.time, self.steps, self.wall_run, self.wall_compile, self.wall_prepare,
                          self.out_dir, self.result_path, list(self.frames), anim, message)

    def _describe(self) -> str:
        return self.model.describe()

    def _record_failure(self, exc):
        if self.writer is None:
            return
        try:
            probes = getattr(self.model, "probes", None)
            if probes is not None:
                probes.flush(self.writer)
            self._adapter().write_snapshot(self.writer, self.model)
            self.writer.set_attrs("/", failed_time=self.time, failed_step=self.steps)
        except Exception:  # noqa: BLE001 - a broken state must not hide the original error
            pass

    def _finish(self, status, message):
        anim = None
        if self.writer is not None:
            self.writer.set_attrs("run", steps=self.steps, time=self.time, wall_run=self.wall_run,
                                  wall_compile=self.wall_compile, wall_prepare=self.wall_prepare,
                                  frames=len(self.frames))
            self.writer.close(status, message)
            self.writer = None
        ad = self._adapter()
        if self.out_dir is not None and self.result_path.exists() and hasattr(ad, "final_outputs"):
            try:
                ad.final_outputs(self.out_dir, self.result_path, self.options.run.name)
            except Exception as exc:  # noqa: BLE001 - a plot must not lose the run
                self.log(f"plots not written: {exc}")
        kind = self.options.output.animation
        if self.out_dir is not None and kind != "none" and len(self.frames) > 1:
            from .render.animation import write_animation

            try:
                anim = write_animation(self.frames, self.out_dir / f"animation.{kind}")
            except Exception as exc:  # noqa: BLE001 - an encoder problem must not lose the run
                self.log(f"animation not written: {exc}")
        return anim

    # ------------------------------------------------------------------ checkpoint
    def _sim_state(self) -> dict:
        return dict(frame_index=self.frame_index, quick=self.case.quick, case_name=self.case.name,
                    view=list(self._view) if self._view is not None else None,
                    schedules={k: (v.state() if v is not None else None) for k, v in self.sched.items()},
                    last_snapshot_step=self._last_snap, last_diagnostics_step=self._last_diag,
                    frames=[str(p) for p in self.frames])

    def checkpoint(self, path=None) -> Path | None:
        """Save the full state (models, clock, RNG, schedules) for :meth:`restart`."""
        path = path or self.checkpoint_path
        if path is None:
            return None
        models = {name: m.state_dict() for name, m in self.scene.models.items()}
        return save_checkpoint(path, models, self._sim_state(), self.case.text)

    @classmethod
    def restart(cls, checkpoint, out_dir=None, *, log=None, command_line=None) -> "Simulation":
        """Continue a run from a checkpoint; results are appended to ``out_dir/result.h5`` if present."""
        ck = load_checkpoint(checkpoint)
        st = ck["simulation"]
        scene = Scene.from_case(ck["case_text"], quick=st.get("quick", False))
        scene.build(place=False)
        for name, model in scene.models.items():
            model.load_state_dict(ck["models"][name])
        sim = cls(scene, out_dir, log=log, command_line=command_line)
        sim._restarted = True
        for k, v in st["schedules"].items():
            if v is not None and sim.sched.get(k) is not None:
                sim.sched[k].load(v)
        sim.frame_index = st["frame_index"]
        sim._last_snap = st.get("last_snapshot_step", -1)
        sim._last_diag = st.get("last_diagnostics_step", -1)
        sim._view_restart = tuple(st["view"]) if st.get("view") else None
        sim.frames = [Path(p) for p in st.get("frames", []) if Path(p).exists()]
        if sim.sched.get("checkpoint_wall") is not None:
            sim.sched["checkpoint_wall"].last = 0.0
        return sim
