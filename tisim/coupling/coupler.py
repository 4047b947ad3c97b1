"""The paper's staggered coupling (Araki et al., paper.md "Procedure"): a model with phases.

    sim = Simulation(Scene(load_case("revetment")).build(), "runs/revetment")
    sim.run()              # every phase, results, checkpoints, figures (the one run loop)

or one phase at a time, with or without a Simulation around it:

    c = StaggeredCoupler(load_case("revetment"))
    c.prepare()            # stones packed by gravity; the initial section
    c.flow_period()        # flume on the current section until steady; one period recorded
    while not c.waves_settled():
        c.dem_wave()       # the record applied to the stones for one period; x_e
    c.update_section()     # the stones' profile -> the porous zone of the next flume run
    ...                    # c.next_phase() names what comes next (None: the section stands)

Between calls the state is readable: ``c.stones.state()``, ``c.record``, ``c.profile()``,
``c.history`` (one dict per DEM wave), ``c.stage``, ``c.wave``.

Coordinates: the stones and every x of ``[coupling]`` are *section* coordinates (x = 0 at the
toe of the deformable rubble, z = 0 at SWL); the flume's x is the section's plus ``x_toe``.
The record is shifted into section coordinates when it is handed to the stones.

Results (``out/result.h5``, all SI): ``/section`` (profile grid, initial profile and stones),
``/stages/<k>/`` with ``gauge`` (the steadiness gauge, every flume step), ``record`` (the
FlowRecord, section x), ``porous_polygon`` (flume x), ``profile_before``/``profile_after``,
``waves`` (one row per DEM wave: x_e, eroded and deposited areas, stones moved > D, ...) and
``states`` (stone positions and velocities ``states_per_wave`` times per wave); they are
written through ``self.writer`` (attached by the Simulation; None: nothing written).  The
Simulation checkpoints after every phase (``out/checkpoint.h5``: everything to continue bit for
bit, with :meth:`model_states`, :meth:`own_state`, :meth:`restore`) and keeps a copy at the start
of each stage (``checkpoint_stage<k>.h5``).  A stop asked for inside a phase (``should_stop``)
raises :class:`~tisim.errors.RunInterrupted`; the phase's partial work is dropped and the last
phase's checkpoint continues the run.
"""
from __future__ import annotations

import dataclasses
import json
import math
import sys
import time as _time

import h5py
import numpy as np

from .. import runtime
from ..errors import InputFileError, RunInterrupted
from ..flume.options import ProbeOptions
from .exchange import PeakForce
from .record import FlowRecord
from .section import (bed_level, change_areas, count_outside, moved_more_than, porous_polygon, profile, swl_crossing,
                      x_e)

FORCE_SAMPLES = 100  # samples of the peak force on stones near SWL per wave period


class CouplingError(RuntimeError):
    """A coupled run went wrong (the message says where and when)."""


def _log_stderr(msg: str):
    print(f"[tisim] {msg}", file=sys.stderr, flush=True)


class StaggeredCoupler:
    """Flume period -> DEM waves until x_e settles -> section back to the flume, repeated.

    Parameters
    ----------
    case : tisim.case.Case with [flume], [stones] and [coupling]
    log : callable(str) for progress lines (default: stderr)
    """

    kind = "staggered_coupling"
    phased = True
    PHASES = ("flow_period", "dem_wave", "update_section")

    def __init__(self, case, *, log=None):
        o = case.options
        if o.coupling is None:
            raise ValueError("StaggeredCoupler needs a case with a [coupling] section")
        self.case, self.o, self.c = case, o, o.coupling
        self.log = log or _log_stderr
        self.writer = None                      # results writer attached by the Simulation
        self.should_stop = lambda: False        # set by the Simulation: a signal asked the run to stop
        self.warnings: list[str] = []           # wave-theory warnings of the flume stages
        self.phases_done = 0
        self.period = o.flume.waves.period
        self.D = o.stones.diameter
        self.swl = o.stones.forces.swl
        self.stones = None
        self.flume = None       # kept between stages for the warm start
        self.record = None
        self.stage = 0          # stages begun (a stage begins with flow_period)
        self.wave = 0           # DEM waves done in the current stage
        self.history: list[dict] = []
        self.stage_log: list[dict] = []
        self.timings = dict(prepare=0.0, flume=0.0, stones=0.0, output=0.0)
        c = self.c
        self.x_grid = np.arange(o.stones.domain.x[0], o.stones.domain.x[1] + 0.5 * c.profile_dx, c.profile_dx)
        self.profile0 = None
        self.bed = None
        self.pos0 = None
        self.stage_pos0 = None
        self.stage_profile0 = None
        self.writer = None
        self._t_record = 0.0    # stone-model time of the record's phase 0
        self.peak = PeakForce(o.stones.forces.swl, o.stones.diameter)   # the force on stones at SWL

    # ------------------------------------------------------------------ the Simulation's protocol
    @property
    def time(self) -> float:
        """The stones' time [s] (0 before packing)."""
        return self.stones.time if self.stones is not None else 0.0

    @property
    def step_count(self) -> int:
        """Phases done."""
        return self.phases_done

    def describe(self) -> str:
        n = self.stones.n if self.stones is not None else 0
        return (f"staggered coupling of the flume and {n} stones (D = {self.D:g} m), at most "
                f"{self.c.stages.max_stages} stages of {self.c.waves.min_waves}-{self.c.waves.max_waves} DEM waves")

    def stage_ended(self) -> bool:
        return bool(self.stage_log) and "section" in self.stage_log[-1]

    def next_phase(self) -> str | None:
        """The phase that comes next: flow_period, dem_wave, update_section, or None (done:
        the section stands or ``stages.max_stages`` were run)."""
        if self.stones is None:
            return "prepare"
        if self.record is None or self.stage_ended():
            if self.stage >= self.c.stages.max_stages or self.section_stands():
                return None
            return "flow_period"
        if not self.waves_settled():
            return "dem_wave"
        return "update_section"

    def run_phase(self, name: str):
        if name not in self.PHASES + ("prepare",):
            raise ValueError(f"unknown phase {name!r}; phases: {', '.join(self.PHASES)}")
        out = getattr(self, name)()
        self.phases_done += 1
        return out

    def checkpoint_copy_name(self, phase: str) -> str | None:
        """A stage's start is kept as its own checkpoint (``checkpoint_stage<k>.h5``)."""
        return f"checkpoint_stage{self.stage}.h5" if phase == "flow_period" else None

    def end_run(self):
        """The run is over: the flume's fields are freed (the stones stay readable)."""
        if self.flume is not None:
            self.flume.release()
            self.flume = None

    def _poll_stop(self, where: str):
        if self.should_stop():
            raise RunInterrupted(where)

    # ------------------------------------------------------------------ set-up
    def prepare(self, log=None) -> "StaggeredCoupler":
        """Build and pack the stones (gravity deposition); the initial section."""
        from ..dem.model import StoneModel

        runtime.ensure_init()
        t0 = _time.perf_counter()
        self.stones = StoneModel(self.o.stones, seed=self.o.run.seed)
        self.stones.build()
        self.stones.prepare(log=self.log)
        s = self.stones.state()
        self.pos0 = self._stone_pos(s)
        self.bed = bed_level(self.stones.active_walls, self.x_grid)
        self.profile0 = self.profile(s)
        self.timings["prepare"] += _time.perf_counter() - t0
        kind = f"clumps ({self.stones.n} discs)" if self.stones.n_bodies else "stones"
        self.log(f"section packed: {self.stones.n_bodies or self.stones.n} {kind}, SWL crossing at x = "
                 f"{self.swl_x(self.profile0):.3f} m ({self.timings['prepare']:.1f} s)")
        return self

    def _stone_pos(self, state) -> np.ndarray:
        """The stones' positions for counting moved stones [N, 2] m: the discs, or the clumps'
        centroids (a moved clump counts once, not once per disc)."""
        return self.stones.bodies()["pos"] if self.stones.n_bodies else state["pos"].copy()

    def profile(self, state=None) -> np.ndarray:
        """Upper envelope of the stones on ``x_grid`` [m], the fixed bed where there is no stone."""
        s = state if state is not None else self.stones.state()
        return profile(s["pos"][:, 0], s["pos"][:, 1], s["radius"], self.x_grid, floor=self.bed)

    def swl_x(self, prof) -> float:
        return swl_crossing(self.x_grid, prof, self.swl)

    def x_e(self, prof=None) -> float:
        """x_e [m] of ``prof`` (default: now) from the initial section; > 0 recession."""
        prof = self.profile() if prof is None else prof
        return x_e(self.x_grid, prof, self.profile0, self.swl)

    # ------------------------------------------------------------------ flume stage
    def flume_options(self):
        """The case's flume with the porous zone ``coupling.porous_zone`` replaced by the rubble
        under the current profile (flume x), clipped to the zone's x range on the shore side."""
        fo = self.o.flume
        zones = list(fo.porous)
        k = next(j for j, z in enumerate(zones) if z.name == self.c.porous_zone)
        zone = zones[k]
        base = min(z for _, z in zone.polygon)
        x_max = max(x for x, _ in zone.polygon) - self.c.x_toe
        prof = self.profile()
        rubble = np.nonzero((prof > base + 1e-9) & (self.x_grid <= x_max + 1e-9))[0]
        keep = slice(max(rubble[0] - 1, 0), rubble[-1] + 1)   # where the rubble stands above the zone's base
        pts = porous_polygon(self.x_grid[keep], prof[keep], base)
        poly = tuple((x + self.c.x_toe, z) for x, z in pts)
        zones[k] = dataclasses.replace(zone, polygon=tuple(poly))
        gauge = ProbeOptions(name="steadiness gauge", x=self.c.steady.gauge_x + self.c.x_toe)
        return dataclasses.replace(fo, porous=tuple(zones), probes=(gauge,))

    def restored_flume_options(self):
        """The flume a checkpoint's water and clock are loaded into: the case's (the geometry
        comes per stage)."""
        return self.o.flume

    def flow_period(self) -> FlowRecord:
        """Run the flume on the current section until the waves at the gauge are steady, then
        record one period over ``record_region``; the record (section x) is kept in
        ``self.record`` and written.  Starts a new stage.  The first stage starts from rest;
        later ones keep the previous stage's water and waves (``steady.warm_start``)."""
        from ..flume.model import FlumeModel, FlumeError

        if self.stones is None:
            self.prepare()
        t0 = _time.perf_counter()
        self.stage += 1
        self.wave = 0
        fo = self.flume_options()
        st = self.c.steady
        flume = FlumeModel(fo)
        self.warnings.extend(w for w in flume.warnings if w not in self.warnings)
        warm = self.flume is not None and st.warm_start
        hot = not warm and st.hot_start
        if warm:
            flume.continue_from(self.flume)
        elif hot:
            x_hot = flume.hot_start()
        if self.flume is not None:
            self.flume.release()
        self.flume = flume
        min_periods = st.warm_min_periods if warm else (st.hot_min_periods if hot else st.min_periods)
        max_periods = min_periods + st.max_periods - st.min_periods
        T = self.period
        k0 = int(round(flume.time / T))
        heights, means, steady, k = [], [], False, 0
        gauge_t, gauge_eta = [], []
        try:
            while True:
                k += 1
                t_end = (k0 + k) * T
                eta = []
                while flume.time < t_end - 1e-9 * T:
                    self._poll_stop(f"in stage {self.stage}'s flume run (period {k}, t = {flume.time:.2f} s)")
                    flume.step(min(flume.dt, t_end - flume.time))
                    e = float(flume.probes.read(flume)[0, 0])
                    eta.append(e)
                    gauge_t.append(flume.time)
                    gauge_eta.append(e)
                    if flume.step_count % self.o.guards.check_every == 0:
                        flume.check(self.o.guards)
                flume.check(self.o.guards)
                heights.append(max(eta) - min(eta))
                means.append(float(np.mean(eta)))
                el = _time.perf_counter() - t0
                self.log(f"stage {self.stage} flume: period {k} (t = {flume.time:.1f} s), H at the gauge "
                         f"{heights[-1]:.3f} m, {el / k:.1f} s per period, at most ~{(max_periods - k + 1) * el / k / 60:.1f} "
                         f"min to the record")
                if k >= min_periods and len(heights) >= 2:
                    h1, h0 = heights[-1], heights[-2]
                    if abs(h1 - h0) < st.tolerance * h1 and abs(means[-1] - means[-2]) < st.tolerance * h1:
                        steady = True
                if steady or k >= max_periods:
                    break
            if not steady:
                self.log(f"stage {self.stage}: waves at x = {st.gauge_x:g} m not steady after {k} periods "
                         f"(heights {heights[-2]:.3f}, {heights[-1]:.3f} m); recording anyway")
            r = self.c.record_region
            region = (r[0] + self.c.x_toe, r[1] + self.c.x_toe, r[2], r[3])
            rec = FlowRecord.capture(flume, region, samples=self.c.record_samples, period=T)
            d = flume.check(self.o.guards)
        except FlumeError as exc:
            raise CouplingError(f"stage {self.stage}, flume: {exc}") from exc
        wall = _time.perf_counter() - t0
        self.timings["flume"] += wall
        info = dict(stage=self.stage, periods=k, steady=steady, warm_start=warm, hot_start=hot, heights=heights,
                    mean_levels=means, hot_start_to=x_hot - self.c.x_toe if hot else float("nan"),
                    volume_error=float(d["volume_error"]), flume_time=float(flume.time), steps=int(flume.step_count),
                    wall_s=wall, cells=int(flume.grid.cells), record_t0=float(rec.t0))
        # to section coordinates, phase 0 at the stones' current time
        self._t_record = self.stones.time
        self.record = FlowRecord(rec.x - self.c.x_toe, rec.z, rec.period, self._t_record, rec.u, rec.w, rec.F, rec.eta)
        s = self.stones.state()
        self.stage_pos0 = self._stone_pos(s)
        self.stage_profile0 = self.profile(s)
        self.stage_log.append(info)
        start_text = " (warm start)" if warm else (f" (hot start to section x = {info['hot_start_to']:.0f} m)" if hot else "")
        self.log(f"stage {self.stage}: flume {k} periods{start_text} ({'steady' if steady else 'NOT steady'}: H at gauge "
                 f"{heights[-1]:.3f} m), record {rec.u.shape[0]} x {rec.u.shape[1]} x {rec.u.shape[2]}, volume error "
                 f"{info['volume_error']:.2e}, {wall:.1f} s")
        self._write_stage_start(info, fo, np.array(gauge_t), np.array(gauge_eta))
        return self.record

    # ------------------------------------------------------------------ DEM stage
    def _wave_steps(self) -> tuple[int, float]:
        """Steps per DEM wave and the step: a whole number per state interval, <= the stones' step."""
        q = self.c.waves.states_per_wave
        per_q = math.ceil(self.period / q / self.stones.dt * (1 - 1e-12))
        return per_q, self.period / q / per_q

    def dem_wave(self) -> dict:
        """Apply the record to the stones for one period; returns (and keeps) the wave's numbers."""
        if self.record is None:
            raise RuntimeError("dem_wave() needs a record: call flow_period() first")
        t0 = _time.perf_counter()
        m = self.stones
        m.flow = self.record
        per_q, dt = self._wave_steps()
        q = self.c.waves.states_per_wave
        states = []
        outside = 0
        from ..dem.model import StoneError

        for j in range(q):
            self._poll_stop(f"in stage {self.stage}'s DEM wave {self.wave + 1}")
            try:
                # in chunks, the peak force near SWL sampled after each (FORCE_SAMPLES a period).  The
                # same steps as one advance, but a chunk starts from the host's sum of its steps'
                # dt, so the record is read at times a few ulp apart and a seed's (chaotic) x_e
                # differs from the unchunked code's; over 8 seeds they agree (docs/coupling.md)
                k = FORCE_SAMPLES // q
                for c in range(k):
                    m.advance(per_q * (c + 1) // k - per_q * c // k, dt)
                    self.peak.sample(m)
                m.check(self.o.guards)
            except StoneError as exc:
                raise CouplingError(f"stage {self.stage}, DEM wave {self.wave + 1}: {exc}") from exc
            s = m.state()
            states.append(s)
            outside = max(outside, count_outside(s["pos"], self.record.bounds))
        self.wave += 1
        wall = _time.perf_counter() - t0
        self.timings["stones"] += wall
        s = states[-1]
        prof = self.profile(s)
        areas = change_areas(self.x_grid, prof, self.profile0)
        now = self._stone_pos(s)   # the stones (or clumps' centroids) now, for the moved counts
        row = dict(stage=self.stage, wave=self.wave, t_over_T=(m.time - self._t_record) / self.period,
                   x_e=self.x_e(prof), eroded=areas["eroded"], deposited=areas["deposited"],
                   moved=moved_more_than(self.pos0, now, self.D),
                   moved_in_stage=moved_more_than(self.stage_pos0, now, self.D),
                   max_speed=float(np.hypot(*s["vel"].T).max()), outside_record=outside,
                   steps=per_q * q, dt=dt, wall_s=wall, **self.peak.take())
        self.history.append(row)
        self.log(f"stage {self.stage} wave {self.wave}: x_e/D = {row['x_e'] / self.D:+.2f}, eroded "
                 f"{row['eroded']:.2f} m2, deposited {row['deposited']:.2f} m2, moved > D {row['moved']}, "
                 f"{wall:.1f} s ({per_q * q * m.n / wall:.3g} particle-steps/s){self._eta_text()}")
        if outside:
            self.log(f"  {outside} stones outside the record region {list(self.record.bounds)} m: they see "
                     f"the record's edge values")
        self._write_wave(row, states)
        return row

    def stage_waves(self) -> list[dict]:
        return [h for h in self.history if h["stage"] == self.stage]

    def waves_settled(self) -> bool:
        """x_e has settled in this stage (``coupling.waves``), or the stage has its maximum."""
        w = self.c.waves
        xs = [h["x_e"] for h in self.stage_waves()]
        if len(xs) >= w.max_waves:
            return True
        if len(xs) < max(w.min_waves, w.window):
            return False
        last = xs[-w.window:]
        return (max(last) - min(last)) <= w.tolerance * self.D

    def update_section(self) -> dict:
        """End the stage: the section after it, its change, whether it stands (``coupling.stages``)."""
        t0 = _time.perf_counter()
        s = self.stones.state()
        prof = self.profile(s)
        xs = self.x_e(prof)
        xs0 = self.x_e(self.stage_profile0)
        moved = moved_more_than(self.stage_pos0, self._stone_pos(s), self.D)
        st = self.c.stages
        unchanged = abs(xs - xs0) < st.tolerance * self.D and moved <= st.max_moved
        areas = change_areas(self.x_grid, prof, self.profile0)
        info = dict(stage=self.stage, waves=self.wave, x_e=xs, x_e_change=xs - xs0, moved_in_stage=moved,
                    moved=moved_more_than(self.pos0, self._stone_pos(s), self.D), unchanged=bool(unchanged), **areas)
        self.stage_log[-1].update(section=info)
        self.log(f"stage {self.stage} done: x_e/D = {xs / self.D:+.2f} (change {info['x_e_change'] / self.D:+.2f}), "
                 f"{moved} stones moved > D in the stage; eroded {areas['eroded']:.2f} m2, deposited "
                 f"{areas['deposited']:.2f} m2{' -> the section stands' if unchanged else ''}")
        if self.writer is not None:
            g = f"stages/{self.stage}"
            self.writer.write_array(f"{g}/profile_after", prof, units="m", dims=("section_x",),
                                    long_name="section profile after the stage")
            self.writer.set_attrs(g, **{f"after_{k}": v for k, v in info.items()})
        self.timings["output"] += _time.perf_counter() - t0
        return info

    def section_stands(self) -> bool:
        st = self.c.stages
        if not self.stage_log or "section" not in self.stage_log[-1]:
            return False
        return self.stage >= st.min_stages and self.stage_log[-1]["section"]["unchanged"]

    # ------------------------------------------------------------------ summary
    def summary(self) -> dict:
        first = [h for h in self.history if h["stage"] == 1]
        last = self.history[-1] if self.history else None
        return dict(stages=self.stage, waves=len(self.history), stones=self.stones.n_bodies or self.stones.n,
                    x_e_first_stage=first[-1]["x_e"] if first else float("nan"),
                    x_e_final=last["x_e"] if last else float("nan"),
                    eroded=last["eroded"] if last else 0.0, deposited=last["deposited"] if last else 0.0,
                    moved=last["moved"] if last else 0, stands=self.section_stands(),
                    volume_errors=[s["volume_error"] for s in self.stage_log], timings=dict(self.timings),
                    diameter=self.D)

    def _eta_text(self) -> str:
        """Rough time left: the remaining waves of this stage at this stage's mean, plus the
        remaining stages at the mean flume + DEM cost so far."""
        w = self.c.waves
        done = self.stage_waves()
        per_wave = np.mean([h["wall_s"] for h in done]) if done else 0.0
        left = max(w.max_waves - len(done), 0) * per_wave
        stages_left = self.c.stages.max_stages - self.stage
        if stages_left > 0 and self.stage_log:
            per_flume = self.timings["flume"] / len(self.stage_log)
            left += stages_left * (per_flume + w.max_waves * per_wave)
        return f"; at most ~{left / 60:.1f} min left" if left > 0 else ""

    # ------------------------------------------------------------------ results and checkpoints
    def write_static(self, w):
        """The section at the start (grid, profile, bed, stones, walls) into a new result."""
        w.coordinate("section/x", self.x_grid, "m", "section_x", "section x (0 at the rubble toe)")
        w.write_array("section/initial_profile", self.profile0, units="m", dims=("section_x",),
                      long_name="initial section profile")
        w.write_array("section/bed", self.bed, units="m", dims=("section_x",), long_name="fixed bed",
                      note="the fixed bed where no stone lies")
        s = self.stones.state()
        w.write_array("section/initial_pos", s["pos"], units="m", dims=("stone", "xz"),
                      long_name="initial stone position (x, z)")
        w.write_array("section/radius", s["radius"], units="m", dims=("stone",), long_name="stone radius")
        w.write_array("section/walls", self.stones.active_walls, units="m", dims=("wall", "end_xz"),
                      long_name="wall segments", columns="x0, z0, x1, z1")
        w.set_attrs("section", diameter=self.D, swl=self.swl, x_toe=self.c.x_toe, period=self.period,
                    stone_density=self.o.stones.density, water_density=self.o.stones.forces.water_density,
                    x_e_sign="positive = recession (shoreward)")

    def _write_stage_start(self, info, fo, gauge_t, gauge_eta):
        t0 = _time.perf_counter()
        if self.writer is not None:
            g = f"stages/{self.stage}"
            w = self.writer
            if g in w.f:
                del w.f[g]
            self.record.to_hdf5(w.f.require_group(f"{g}/record"))
            zone = next(z for z in fo.porous if z.name == self.c.porous_zone)
            w.write_array(f"{g}/porous_polygon", np.array(zone.polygon), units="m", dims=("vertex", "xz"),
                          long_name="the section's porous zone in the flume", note="flume x")
            w.write_array(f"{g}/gauge/time", gauge_t, units="s", dims=("gauge_time",), long_name="time")
            w.write_array(f"{g}/gauge/eta", gauge_eta, units="m", dims=("gauge_time",), long_name="surface elevation",
                          x=self.c.steady.gauge_x)
            w.write_array(f"{g}/profile_before", self.stage_profile0, units="m", dims=("section_x",),
                          long_name="section profile before the stage")
            w.set_attrs(g, **{k: (json.dumps(v) if isinstance(v, list) else v) for k, v in info.items()},
                        record_phase0_stone_time=self._t_record)
        self.timings["output"] += _time.perf_counter() - t0

    def _write_wave(self, row, states):
        t0 = _time.perf_counter()
        if self.writer is not None:
            g = f"stages/{self.stage}"
            self.writer.append(f"{g}/waves", row["t_over_T"], units={"x_e": "m", "eroded": "m^2/m",
                                                                       "deposited": "m^2/m", "max_speed": "m/s",
                                                                       "wall_s": "s", "dt": "s", "drag_on_stones_x": "N/m",
                                                                       "resistance_on_water_x": "N/m", "peak_force_swl": "N/m",
                                                                       "median_peak_force_swl": "N/m", "peak_drag_swl": "N/m",
                                                                       "peak_inertia_swl": "N/m", "drag_of_peak_swl": "N/m"},
                               time_units="1", time_long_name="wave periods of stone time since the stage's flow record began, (t - t_record)/T",
                               **{k: v for k, v in row.items() if k != "t_over_T"})
            q = len(states)
            for j, s in enumerate(states):
                tq = (self.wave - 1) + (j + 1) / q
                self.writer.append(f"{g}/states", tq, units={"pos": "m", "vel": "m/s", "omega": "rad/s"},
                                   dims={"pos": ("stone", "xz"), "vel": ("stone", "xz"), "omega": ("stone",)},
                                   time_units="1", time_long_name="wave periods since the stage's first DEM wave",
                                   pos=s["pos"], vel=s["vel"], omega=s["omega"], wave=self.wave)
        self.timings["output"] += _time.perf_counter() - t0

    def own_state(self) -> dict:
        """The coupler's own state for a checkpoint (JSON)."""
        return dict(stage=self.stage, wave=self.wave, history=self.history, stage_log=self.stage_log,
                    t_record=self._t_record, timings=self.timings, has_record=self.record is not None,
                    phases_done=self.phases_done, warnings=self.warnings)

    def model_states(self) -> dict:
        """The stones (with the initial and stage-start positions) and the flume's water that
        the next stage's warm start continues."""
        sd = self.stones.state_dict()
        sd["arrays"] = dict(sd["arrays"], coupler_pos0=self.pos0, coupler_stage_pos0=self.stage_pos0
                            if self.stage_pos0 is not None else self.pos0)
        models = {"stones": sd}
        if self.flume is not None:
            models["flume"] = self.flume.state_dict()
        return models

    def restore(self, models: dict, own: dict, result_path=None):
        """Continue from a checkpoint (see :meth:`model_states`, :meth:`own_state`); the section
        and the current stage's record are read from ``result_path`` (the run's result.h5)."""
        from ..dem.model import StoneModel

        if result_path is None:
            raise InputFileError("result.h5", "a coupled run continues from its checkpoint and its result.h5 "
                                 "(the section and the stage's flow record); the result beside the checkpoint "
                                 "is missing")
        runtime.ensure_init()
        self.stones = StoneModel(self.o.stones, seed=self.o.run.seed)
        sd = dict(models["stones"], arrays=dict(models["stones"]["arrays"]))
        self.pos0 = np.asarray(sd["arrays"].pop("coupler_pos0"))
        self.stage_pos0 = np.asarray(sd["arrays"].pop("coupler_stage_pos0"))
        self.stones.build()
        self.stones.load_state_dict(sd)
        if "flume" in models:
            from ..flume.model import FlumeModel

            self.flume = FlumeModel(self.restored_flume_options())
            self.flume.load_state_dict(models["flume"])
        self.stage, self.wave = int(own["stage"]), int(own["wave"])
        self.history, self.stage_log = list(own["history"]), list(own["stage_log"])
        self._t_record = float(own["t_record"])
        self.timings = dict(own["timings"])
        self.phases_done = int(own.get("phases_done", 0))
        self.warnings = list(own.get("warnings", []))
        with h5py.File(result_path, "r") as f:
            self.profile0 = f["section/initial_profile"][...]
            self.bed = f["section/bed"][...]
            if own["has_record"] and self.stage > 0:
                if f"stages/{self.stage}" not in f:
                    raise InputFileError(result_path, f"holds no stage {self.stage}, which the checkpoint continues "
                                         "(its rows were dropped by a later restart from an earlier stage); "
                                         "continue from that restart's checkpoint.h5")
                g = f[f"stages/{self.stage}"]
                self.record = FlowRecord.from_hdf5(g["record"])
                self.stage_profile0 = g["profile_before"][...]
        self.log(f"continuing: stage {self.stage}, {self.wave} DEM waves done, t = {self.stones.time:.3f} s")

    def truncate_results(self, writer):
        """Drop the rows a continued run writes again: waves and states after the checkpoint,
        and later stages."""
        f = writer.f
        if self.stage > 0 and f"stages/{self.stage}" in f:
            g = f[f"stages/{self.stage}"]
            for name, rows in (("waves", self.wave), ("states", self.wave * self.c.waves.states_per_wave)):
                if name in g:
                    self._truncate(g[name], rows)
            if not self.stage_ended():
                for name in ("profile_after",):
                    if name in g:
                        del g[name]
        for k in list(f["stages"].keys()) if "stages" in f else []:
            if int(k) > self.stage:
                del f[f"stages/{k}"]
        f.flush()

    @staticmethod
    def _truncate(group, rows: int):
        for name, d in group.items():
            if isinstance(d, h5py.Dataset) and d.shape and d.shape[0] > rows and d.maxshape[0] is None:
                d.resize(rows, axis=0)

    def release(self):
        if self.flume is not None:
            self.flume.release()
            self.flume = None
        if self.stones is not None:
            self.stones.release()
            self.stones = None
