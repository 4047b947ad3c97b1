"""Concurrent two-way coupling (issue 14): the flume and the stones advance together.

    c = ConcurrentCoupler(load_case("revetment_concurrent"))
    c.prepare()                 # the stones packed by gravity, as the staggered coupler packs them
    c.advance(duration=7.0)     # or steps=...: the flume step by step, the stones inside each
    c.stones.state(), c.flume.fields(), c.time, c.history   # readable between calls

One loop step (flume step dt_f, ~0.03-0.1 s; the stones' step ~1e-4 s):

1. the stones' discs on the flume grid (:class:`StonePorosity`, smoothed over
   ``coupling.concurrent.smoothing`` stone diameters) -> the zone's porous fields
   (:class:`SectionPorosity`: the packed section is the zone's rubble of porosity n) -> the
   flume's porosity at the end of its next step (``FlumeModel.set_porous_fields``: continuity
   and VOF with d(gamma_v)/dt, so the water volume is kept while the rubble moves);
2. the flume step t -> t + dt_f;
3. the window's u, w at both ends of the step (:class:`LiveFlow`) -> the stones, stepped over
   the same interval in ceil(dt_f / dt_stones) equal steps, with Morison forces from the flow
   interpolated in time and space.

The porosity handed to the flume in step 1 is that of the stones at t (they move ~1e-3 of a
stone diameter per flume step), so the two sides are one flume step apart, as in the usual
explicit unresolved CFD-DEM.  The water feels the rubble through the porous model's resistance
(the zone's law with the local fraction), the stones feel the water through Morison's drag and
inertia and the buoyancy: the two are not the same term (docs/coupling.md reports the mismatch);
``coupling.concurrent.exchange = "drag"`` makes them one (exchange.DragExchange: the water takes
minus the stones' drag impulse in its next step).  With ``overlap`` (default on a CPU with 2+
cores) the stones step in a second process (stone_process.py) while the flume makes its next
step, and the porosity the flume sees is one more step behind.

Phases for the Simulation: ``prepare``, ``spin_up`` (the flume alone for
``coupling.concurrent.spin_up_periods``, the stones held), then ``wave_period`` (one wave period
together; a checkpoint after each) until ``coupling.concurrent.periods``.  Results: the
staggered layout with one stage (``stages/1/waves``: a row per period, with the volume error,
the stones outside the flume's window, the exchange figures and the peak force at SWL;
``stages/1/states``: ``states_per_wave`` per period; ``profile_before``, ``profile_after``) plus
``stages/1/water`` (the flume's u, w, F, eta over the window with every state).
"""
from __future__ import annotations

import dataclasses
import math
import time as _time

import h5py
import numpy as np

from .coupler import FORCE_SAMPLES, CouplingError, StaggeredCoupler
from .exchange import exchange
from .section import change_areas, count_outside, moved_more_than


# section x [m] of the gauges a stepwise run reads from the flume's window every flume step: three
# on the 1:10 seabed before the lower mound (depth 14.6-15.6 m; spacings 5 and 10 m, L/13 and
# L/6.5 at Tp = 7 s there: Mansard & Funke's ranges) for the incident/reflected separation, and
# the steadiness gauge's x = -10 m (on the lower mound's slope) for the total height at the structure
SEPARATION_GAUGES = (-25.0, -20.0, -15.0)
FRONT_GAUGE = -10.0


def travel_to_gauges(flume, x_toe: float) -> float:
    """Seconds [s] a stepwise sea takes from the maker to the SEPARATION_GAUGES (flume options
    ``flume``, the structure's toe at flume x ``x_toe``): their mean distance over the peak's (Tp's)
    linear group velocity in the maker's depth."""
    from ..flume.waves import group_velocity

    x = float(np.mean(SEPARATION_GAUGES)) + x_toe - flume.x[0]
    return x / group_velocity(1.0 / flume.waves.period, flume.wave_depth(), flume.gravity)


def target_at_gauges(flume, x_toe: float, t0: float, t1: float, height) -> float:
    """Hm0 [m] over the sea's band of the target sea (linear, uncorrected, in the maker's depth:
    no shoaling) at the SEPARATION_GAUGES between t0 and t1, the mean of the three, with the
    significant height ``height(t)`` [m] at the samples t (T/50 apart; a constant for one
    step's own waves); NaN for a window under two periods.  The reference for the incident Hm0
    there over the same record: a record of ~15 waves holds its own sea's Hs only within ~15 %
    (+18 % measured)."""
    from ..diagnostics.spectral import band_moments, periodogram

    period = flume.waves.period
    if t1 - t0 < 2.0 * period:
        return float("nan")
    wave = flume.waves.make(flume.wave_depth(), flume.gravity).wave     # drive=False: the target
    t = np.arange(t0, t1, period / 50.0)
    scale = np.asarray(height(t), float) / wave.hs
    xs = np.asarray(SEPARATION_GAUGES) + x_toe - flume.x[0]
    m0 = [band_moments(*periodogram(t, wave.eta(x, t) * scale), wave.f_range)[0] for x in xs]
    return 4.0 * math.sqrt(float(np.mean(m0)))


class ConcurrentCoupler(StaggeredCoupler):
    """The flume and the stones in one loop (see the module docstring); ``case`` has [flume],
    [stones] and [coupling] with ``mode = "concurrent"``."""

    kind = "concurrent_coupling"
    phased = True
    PHASES = ("spin_up", "wave_period")

    def __init__(self, case, *, log=None):
        super().__init__(case, log=log)
        self.cc = self.c.concurrent
        self.porosity = None    # StonePorosity
        self.section = None     # SectionPorosity
        self.live = None        # LiveFlow
        self.loop = None        # FlumeStoneLoop
        self.periods = 0        # wave periods done together
        self.spun_up = False    # the flume's spin-up (stones held) is done
        self.t_start = 0.0      # stones' time when the flume started
        self._outside0 = self._substeps0 = 0   # counts carried over a restart
        self.sea_steps = []     # a stepwise sea: the section at the end of each step (dicts)
        self.gauge_t, self.gauge_eta = [], []   # a stepwise sea: the window's gauges at every flume step
        self.timings["porosity"] = 0.0
        self.drag_exchange = None   # exchange = "drag": the water's side of the one exchange term
        self._exchange_before = None  # a checkpoint's DragExchange.before (restore)

    # ------------------------------------------------------------------ the Simulation's protocol
    def describe(self) -> str:
        n = self.stones.n if self.stones is not None else 0
        return (f"concurrent coupling of the flume and {n} stones (D = {self.D:g} m) for {self.cc.periods} "
                f"wave periods")

    def next_phase(self) -> str | None:
        if self.stones is None:
            return "prepare"
        if not self.spun_up:
            return "spin_up"
        return "wave_period" if self.periods < self.cc.periods else None

    def checkpoint_copy_name(self, phase: str) -> str | None:
        """The end of the spin-up is kept as its own checkpoint (``checkpoint_spun_up.h5``): a
        run with other coupled settings can start from it without the flume's spin-up."""
        return "checkpoint_spun_up.h5" if phase == "spin_up" else None

    def stage_ended(self) -> bool:
        return self.periods >= self.cc.periods

    def restored_flume_options(self):
        """A checkpoint's flume is this coupler's: without the stones' zone (its water and porosity
        are the checkpoint's)."""
        return self.flume_options()

    # ------------------------------------------------------------------ set-up
    def flume_options(self):
        """The case's flume without the stones' zone (the stones supply it), with the gauge."""
        from ..flume.options import ProbeOptions

        fo = self.o.flume
        zones = tuple(z for z in fo.porous if z.name != self.c.porous_zone)
        gauge = ProbeOptions(name="steadiness gauge", x=self.c.steady.gauge_x + self.c.x_toe)
        return dataclasses.replace(fo, porous=zones, probes=(gauge,))

    def start_flume(self):
        """The flume with the packed stones' porosity (at once: no water is displaced), the
        incident wave put in up to the foot of the structure (``steady.hot_start``)."""
        from ..flume.model import FlumeModel

        if self.stones is None:
            self.prepare()
        flume = FlumeModel(self.flume_options())
        self.warnings.extend(w for w in flume.warnings if w not in self.warnings)
        self._porous_parts(flume)
        flume.set_porous_fields(**porous_fields(self.porosity, self.section), at_once=True)
        if self.c.steady.hot_start:
            flume.hot_start()
        self._start_loop(flume)
        self.t_start = self.stones.time
        s = self.stones.state()
        self.stage, self.stage_pos0, self.stage_profile0 = 1, self._stone_pos(s), self.profile(s)
        self.stage_log = [dict(stage=1, packed_fraction=list(self.section.packed), hot_start=self.c.steady.hot_start)]
        self.log(f"concurrent: {flume.describe()}; packed disc fractions (cells, x-, z-faces) "
                 + ", ".join(f"{p:.3f}" for p in self.section.packed))
        self._write_start()

    def _porous_parts(self, flume, packed=None):
        """The stones' fractions on ``flume``'s grid and their map to its porous fields (the
        packed fractions measured now, or ``packed`` as a checkpoint kept them)."""
        from .section_porosity import SectionPorosity
        from .stone_porosity import StonePorosity, clump_weights

        zone = next(z for z in self.o.flume.porous if z.name == self.c.porous_zone)
        s = self.stones.state()
        self.porosity = StonePorosity(flume.grid, self.stones.n, float(s["radius"].max()),
                                      smoothing=self.cc.smoothing * self.D,
                                      weights=clump_weights(self.stones))   # clumps: each disc's share of its union
        self.porosity.update(self._flume_positions(s), s["radius"])
        if packed is None:
            self.section = SectionPorosity.measure(flume.porosity, zone, flume.grid, flume.options.viscosity,
                                                   self.porosity)
        else:
            self.section = SectionPorosity(flume.porosity, zone, flume.grid, flume.options.viscosity, packed)
        self.section.resistance = self.cc.exchange == "porous"   # "drag": the stones' drag is the water's

    def _start_loop(self, flume):
        """The stones' window on ``flume`` and the loop that steps them together."""
        from .live_flow import LiveFlow

        r = self.c.record_region
        self.live = LiveFlow(flume.grid, (r[0] + self.c.x_toe, r[1] + self.c.x_toe, r[2], r[3]), self.c.x_toe)
        self.live.start(flume)
        self.flume = flume
        from .stone_process import overlap_wanted

        if self.loop is not None:
            self.loop.close()
        self.loop = FlumeStoneLoop(flume, self.stones, self.live, self.porosity, self.section, self.c.x_toe,
                                   self.o.guards, self.cc.porosity_every, overlap=overlap_wanted(self.cc.overlap))
        if self.cc.exchange == "drag":
            from .exchange import DragExchange

            de = DragExchange(flume.grid, self.c.x_toe)
            self.stones.track_drag_impulse()
            aux = self.stones._a.aux.to_numpy().astype(float)
            if self._exchange_before is not None:   # a restart: the impulse held at the checkpoint again
                de.last = np.asarray(self._exchange_before, float)
                de.take(self.stones.state(), aux)
                de.given[:] = 0.0     # counted before the checkpoint
                self._exchange_before = None
            else:
                de.start(aux)
            self.drag_exchange = self.loop.drag_exchange = de

    def _flume_positions(self, s):
        return s["pos"] + np.array([self.c.x_toe, 0.0])

    # ------------------------------------------------------------------ stepping
    def step(self, dt: float | None = None):
        """One flume step (of ``dt`` [s], default the flume's automatic step) with the stones
        sub-stepped inside it."""
        if self.flume is None:
            self.start_flume()
        self.loop.step(dt)

    def advance(self, duration: float | None = None, steps: int | None = None):
        """Advance by ``duration`` [s] of flume time (the last step shortened to land on it) or
        by ``steps`` flume steps; the state is readable after the call.  For the case's procedure
        call it after the spin-up (``spin_up()``, or the Simulation's first ``step()``): before
        it the waves have not reached the slope."""
        if self.flume is None:
            self.start_flume()
        self.loop.advance(duration, steps)

    @property
    def substeps(self) -> int:
        return self.loop.substeps if self.loop is not None else self._substeps0

    @property
    def outside(self) -> int:
        return self.loop.outside if self.loop is not None else self._outside0

    def spin_up(self):
        """The flume alone for ``spin_up_periods`` periods with the stones held (their porosity
        stands): the waves reach the structure; then the stones' clock starts."""
        t0 = _time.perf_counter()
        if self.flume is None:
            self.start_flume()
        T = self.period
        for k in range(self.cc.spin_up_periods):
            self._poll_stop(f"in the concurrent run's spin-up (period {k + 1})")
            self.loop.advance(duration=T, stones=False)
        self.spun_up = True
        self.t_start = self.stones.time
        d = self.flume.check(self.o.guards)
        wall = _time.perf_counter() - t0
        self._take_timings()
        self.stage_log[-1].update(spin_up_periods=self.cc.spin_up_periods, spin_up_wall_s=wall,
                                  spin_up_volume_error=float(d["volume_error"]), flume_time_at_start=self.flume.time)
        if self.writer is not None:
            self.writer.set_attrs("stages/1", spin_up_periods=self.cc.spin_up_periods, flume_time_at_start=self.flume.time,
                                  record_phase0_stone_time=self.t_start)
        self.log(f"spin-up: {self.cc.spin_up_periods} periods of the flume with the stones held (t = "
                 f"{self.flume.time:.1f} s), volume error {d['volume_error']:.1e}, {wall:.1f} s")

    def wave_period(self) -> dict:
        """One wave period of the concurrent run: ``states_per_wave`` stone states and a row."""
        from ..dem.model import StoneError

        t0 = _time.perf_counter()
        if self.flume is None:
            self.start_flume()
        T, q = self.period, self.c.waves.states_per_wave
        states, exchanges, waters = [], [], []
        flume_t0 = self.flume.time
        # the peak force near SWL after the first flume step past each T / FORCE_SAMPLES (the
        # staggered coupler's sampling; the flume's steps are not shortened for it)
        marks = iter(flume_t0 + (k + 1) * T / FORCE_SAMPLES for k in range(FORCE_SAMPLES))
        mark = [next(marks)]

        cols = self._gauge_columns() if self.sea is not None else None
        de = self.drag_exchange
        given0 = (de.given.copy(), de.offered.copy(), de.applied.copy()) if de is not None else None
        n_gauge0 = len(self.gauge_t)

        def sample(loop):
            while mark[0] is not None and loop.flume.time >= mark[0] - 1e-9:
                self.peak.sample(loop.stones)
                mark[0] = next(marks, None)
            if cols is not None:
                self.gauge_t.append(loop.flume.time)
                self.gauge_eta.append(self.live.now[3][cols])
        self.loop.on_step = sample
        for j in range(q):
            self._poll_stop(f"in the concurrent run's period {self.periods + 1}")
            self.advance(duration=flume_t0 + (j + 1) * T / q - self.flume.time)
            try:
                self.stones.check(self.o.guards)
            except StoneError as exc:
                raise CouplingError(f"concurrent run, period {self.periods + 1}: {exc}") from exc
            states.append(self.stones.state())
            waters.append(tuple(np.array(a) for a in self.live.now))
            exchanges.append(exchange(self.flume, self.stones, self.live, self.c.x_toe, de))
        self.loop.on_step = None
        self.periods += 1
        self.wave = self.periods
        d = self.flume.check(self.o.guards)
        s = states[-1]
        prof = self.profile(s)
        areas = change_areas(self.x_grid, prof, self.profile0)
        wall = _time.perf_counter() - t0
        now = self._stone_pos(s)   # the stones (or clumps' centroids) now, for the moved counts
        sea = self.sea
        k_sea = sea.step_at(flume_t0 + 0.5 * T) if sea is not None else 0   # the step of the period's middle
        row = dict(stage=1, wave=self.periods, t_over_T=(self.stones.time - self.t_start) / T, x_e=self.x_e(prof),
                   eroded=areas["eroded"], deposited=areas["deposited"], moved=moved_more_than(self.pos0, now, self.D),
                   moved_in_stage=moved_more_than(self.stage_pos0, now, self.D),
                   max_speed=float(np.hypot(*s["vel"].T).max()), outside_record=self.outside,
                   volume_error=float(d["volume_error"]), flume_steps=int(self.flume.step_count),
                   steps=int(self.substeps), dt=float(self.stones.dt), wall_s=wall, **self.peak.take(),
                   **self._exchange_row(exchanges, given0))
        if sea is not None:
            row.update(sea_step=k_sea + 1, hs=sea.heights[k_sea])
        self.history.append(row)
        self._take_timings()
        self.log(f"period {self.periods}/{self.cc.periods}: x_e/D = {row['x_e'] / self.D:+.2f}, eroded "
                 f"{row['eroded']:.2f} m2, deposited {row['deposited']:.2f} m2, moved > D {row['moved']}, volume error "
                 f"{row['volume_error']:.1e}, {wall:.1f} s")
        self._write_wave(row, states)
        self._write_water(waters)
        if cols is not None and self.writer is not None:
            if "stages/1/gauge_x" not in self.writer.f:
                self.writer.write_array("stages/1/gauge_x", self.live.x[cols], units="m", dims=("gauge",),
                                        long_name="section x of the gauges (window cell centres)",
                                        note="the first three: the incident/reflected separation; the last: the front "
                                             "of the structure")
            self.writer.append_many("stages/1/gauges", np.asarray(self.gauge_t[n_gauge0:]), units={"eta": "m"},
                                    dims={"eta": ("gauge",)}, eta=np.asarray(self.gauge_eta[n_gauge0:]))
        last = self.periods >= self.cc.periods
        if sea is not None and (last or sea.step_at(self.flume.time + 0.5 * T) != k_sea):
            self._write_sea_step(row, prof)
        if last:
            self._write_end(prof)
        return row

    def _exchange_row(self, exchanges, start) -> dict:
        """The row's exchange figures.  ``porous``: the porous resistance on the water against
        Morison's drag on the stones (exchange.py) at the period's quarter points, the median of
        each.  ``drag`` (one term): the same medians of the stones' drag and of the force the
        water takes in its next step, the mismatch over the period |kept + offered| / |offered|
        of the impulse handed to the water (lost at faces without a momentum equation: beside
        dry cells or closed) and no per-cell figure (NaN).  ``start``: the exchange's totals at
        the period's start."""
        rows = dict(drag_on_stones_x=float(np.median([abs(e["stones_x"]) for e in exchanges])),
                    resistance_on_water_x=float(np.median([abs(e["water_x"]) for e in exchanges])))
        de = self.drag_exchange
        if de is None:
            return dict(rows, exchange_mismatch=float(np.median([e["mismatch"] for e in exchanges])),
                        exchange_cell_rms=float(np.median([e["cell_rms"] for e in exchanges])))
        offered, kept = de.offered - start[1], de.applied - start[2]
        return dict(rows, exchange_mismatch=float(np.hypot(*(offered + kept)) / max(np.hypot(*offered), 1e-300)),
                    exchange_cell_rms=float("nan"))

    def model_states(self) -> dict:
        """As the staggered coupler's, and the drag exchange's impulse taken before the last one
        (so that a restart holds the same impulse for the water's next step)."""
        models = super().model_states()
        if self.drag_exchange is not None and self.drag_exchange.before is not None:
            models["stones"]["arrays"]["coupler_exchange_before"] = self.drag_exchange.before
        return models

    @property
    def sea(self):
        """The maker's :class:`~tisim.flume.irregular.SteppedSea` (a stepwise run), or None."""
        maker = self.flume.wave_maker if self.flume is not None else None
        return maker.wave if maker is not None and hasattr(maker.wave, "step_at") else None

    def _gauge_columns(self):
        """The window's columns nearest SEPARATION_GAUGES and FRONT_GAUGE (section x)."""
        return np.array([int(np.argmin(np.abs(self.live.x - x))) for x in SEPARATION_GAUGES + (FRONT_GAUGE,)])

    def sea_at_structure(self, t0: float, t1: float) -> dict:
        """The waves the structure got between flume times t0 and t1 [s]: Hm0 (4 sqrt(m0)) of the
        total surface at FRONT_GAUGE and the incident and reflected Hm0 separated at the three
        SEPARATION_GAUGES (Mansard & Funke, over the sea's f_range), from the gauges read at
        every flume step, interpolated to T/50."""
        from ..diagnostics.spectral import separate_irregular

        t = np.asarray(self.gauge_t)
        sel = (t >= t0) & (t <= t1)
        nan = dict(hm0_front=float("nan"), hm0_incident=float("nan"), hm0_reflected=float("nan"), kr=float("nan"))
        if sel.sum() < 16:
            return nan
        t, eta = t[sel], np.asarray(self.gauge_eta)[sel]
        tu = np.arange(t[0], t[-1], self.period / 50.0)
        e = np.stack([np.interp(tu, t, eta[:, j]) for j in range(eta.shape[1])])
        e -= e.mean(axis=1, keepdims=True)
        x = np.asarray(self.live.x[self._gauge_columns()][:3]) + self.c.x_toe
        depth = float(np.mean([self.flume.options.water.level - self._bed_z(xi) for xi in x]))
        try:
            sep = separate_irregular(tu, e[:3], x, depth, f_range=self.sea.f_range)
        except ValueError:  # too short a record: no frequency of the band resolved; the total height only
            return dict(nan, hm0_front=4.0 * float(e[3].std()))
        return dict(hm0_front=4.0 * float(e[3].std()), hm0_incident=float(sep["Hm0_incident"]),
                    hm0_reflected=float(sep["Hm0_reflected"]), kr=float(sep["Kr"]))

    def _bed_z(self, x_flume: float) -> float:
        """z [m] of the flume's bed (its lowest wet face) at flume x."""
        g = self.flume.grid
        i = int(np.clip(np.searchsorted(g.xf(), x_flume) - 1, 0, g.nx - 1))
        solid = self.flume.porosity.solid[i]
        wet = np.nonzero(~solid)[0]
        return float(g.zf()[wet[0]]) if wet.size else float(g.z0)

    def _write_sea_step(self, row, prof):
        """The section at the end of one of the sea's steps: a row of ``stages/1/sea_steps`` (its
        Hs, x_e, areas, stones moved, damage number S = eroded / Dn50^2 with Dn50 of a sphere of
        the stones' D, the periods it ran, the sea's Tm02 and the waves that makes) and its
        profile; the log says it."""
        from ..diagnostics.damage import SPHERE_DN_OVER_D

        k = row["sea_step"]
        periods = sum(1 for h in self.history if h.get("sea_step") == k)
        dn50 = SPHERE_DN_OVER_D * self.D
        tm = self.sea.tm02
        t1 = self.flume.time
        # the step's own waves at the structure: after its passage from the last height (one Tp) at
        # the maker and the travel from there to the gauges (before that they hold the last height's)
        travel = travel_to_gauges(self.o.flume, self.c.x_toe) if k > 1 else 0.0
        t0 = t1 - periods * self.period + (self.sea.transition + travel if k > 1 else 0.0)
        waves_in = self.sea_at_structure(t0, t1)
        step = dict(hs=row["hs"], x_e=row["x_e"], eroded=row["eroded"], deposited=row["deposited"], moved=row["moved"],
                    damage=row["eroded"] / dn50 ** 2, periods=periods, flume_time=t1, tm02=tm,
                    waves=periods * self.period / tm, dn50=dn50, window_start=t0, **waves_in,
                    hm0_target=target_at_gauges(self.o.flume, self.c.x_toe, t0, t1, lambda t: row["hs"]))
        self.sea_steps.append(dict(step=k, **step))
        self.log(f"sea step {k} (Hs = {row['hs']:g} m, {periods} periods) done: x_e/D = {row['x_e'] / self.D:+.2f}, "
                 f"eroded {row['eroded']:.2f} m2 (S = {step['damage']:.1f}), deposited {row['deposited']:.2f} m2; at "
                 f"the structure over {t0:.0f}-{t1:.0f} s Hm0 incident {step['hm0_incident']:.2f} m against the target "
                 f"sea's {step['hm0_target']:.2f} m there (Kr {step['kr']:.2f}), total at x = {FRONT_GAUGE:g} m "
                 f"{step['hm0_front']:.2f} m")
        if self.writer is not None:
            self.writer.append("stages/1/sea_steps", float(k), units=dict(hs="m", x_e="m", eroded="m^2/m", deposited="m^2/m",
                               moved="1", damage="1", periods="1", flume_time="s", profile="m", tm02="s", waves="1",
                               dn50="m", window_start="s", hm0_front="m", hm0_incident="m", hm0_reflected="m", kr="1",
                               hm0_target="m"),
                               dims=dict(profile=("section_x",)), time_units="1", time_long_name="step of the sea",
                               profile=prof, **{n: np.asarray(v) for n, v in step.items()})

    def _take_timings(self):
        """The loop's seconds per part into ``timings`` (flume, stones, porosity)."""
        for k, v in self.loop.wall.items():
            self.timings[k] = self.timings.get(k, 0.0) + v
            self.loop.wall[k] = 0.0

    # ------------------------------------------------------------------ results
    def _write_start(self):
        if self.writer is None:
            return
        g = "stages/1"
        w = self.writer
        if g in w.f:
            del w.f[g]
        w.write_array(f"{g}/profile_before", self.stage_profile0, units="m", dims=("section_x",),
                      long_name="section profile before the run")
        w.coordinate(f"{g}/water_x", self.live.x, "m", "water_x", "section x of the flume window's cell centres")
        w.coordinate(f"{g}/water_z", self.live.z, "m", "water_z", "z of the flume window's cell centres")
        w.set_attrs(g, mode="concurrent", packed_fraction_cells=self.section.packed[0],
                    packed_fraction_x_faces=self.section.packed[1], packed_fraction_z_faces=self.section.packed[2],
                    record_phase0_stone_time=self.t_start)

    def _write_water(self, waters):
        """The flume's water over the window at the states' times (the Fig. 5 panels and the
        animation's water), float32."""
        if self.writer is None:
            return
        q = len(waters)
        for j, (u, w, F, eta) in enumerate(waters):
            self.writer.append("stages/1/water", (self.periods - 1) + (j + 1) / q,
                               units={"u": "m/s", "w": "m/s", "F": "1", "eta": "m"},
                               dims={"u": ("water_x", "water_z"), "w": ("water_x", "water_z"),
                                     "F": ("water_x", "water_z"), "eta": ("water_x",)},
                               time_units="1", time_long_name="wave periods since the coupled run began",
                               u=u.astype(np.float32), w=w.astype(np.float32), F=F.astype(np.float32),
                               eta=eta.astype(np.float32))

    def truncate_results(self, writer):
        """As the staggered coupler's, and the water and sea-step rows."""
        super().truncate_results(writer)
        for name, rows in (("water", self.periods * self.c.waves.states_per_wave), ("sea_steps", len(self.sea_steps)),
                           ("gauges", len(self.gauge_t))):
            g = writer.f.get(f"stages/1/{name}")
            if g is not None:
                self._truncate(g, rows)
        writer.f.flush()

    def _write_end(self, prof):
        s = self.stones.state()
        info = dict(stage=1, waves=self.periods, x_e=self.x_e(prof), moved=moved_more_than(self.pos0, self._stone_pos(s), self.D),
                    **change_areas(self.x_grid, prof, self.profile0))
        self.stage_log[-1].update(section=info)
        if self.writer is not None:
            self.writer.write_array("stages/1/profile_after", prof, units="m", dims=("section_x",),
                                    long_name="section profile at the end of the run")
            self.writer.set_attrs("stages/1", **{f"after_{k}": v for k, v in info.items()})

    def section_stands(self) -> bool:
        return False

    def summary(self) -> dict:
        last = self.history[-1] if self.history else None
        nan = float("nan")
        return dict(mode="concurrent", periods=self.periods, stones=self.stones.n_bodies or self.stones.n,
                    x_e_final=last["x_e"] if last else nan, eroded=last["eroded"] if last else 0.0,
                    deposited=last["deposited"] if last else 0.0, moved=last["moved"] if last else 0,
                    stones_outside_window=self.outside, volume_errors=[h["volume_error"] for h in self.history],
                    x_e_by_period=[h["x_e"] for h in self.history],
                    eroded_by_period=[h["eroded"] for h in self.history], sea_steps=list(self.sea_steps),
                    timings=dict(self.timings), diameter=self.D)

    # ------------------------------------------------------------------ checkpoints
    def own_state(self) -> dict:
        d = super().own_state()
        d.update(periods=self.periods, spun_up=self.spun_up, t_start=self.t_start, outside=self.outside, substeps=self.substeps,
                 packed=list(self.section.packed) if self.section else None, sea_steps=self.sea_steps,
                 gauge_rows=len(self.gauge_t))
        return d

    def restore(self, models: dict, own: dict, result_path=None):
        arrays = models["stones"]["arrays"]
        if "coupler_exchange_before" in arrays:
            models = dict(models, stones=dict(models["stones"], arrays=dict(arrays)))
            self._exchange_before = np.asarray(models["stones"]["arrays"].pop("coupler_exchange_before"))
        super().restore(models, own, result_path)
        self.periods, self.t_start = int(own["periods"]), float(own["t_start"])
        self.spun_up = bool(own["spun_up"])
        self._outside0, self._substeps0 = int(own["outside"]), int(own["substeps"])
        self.sea_steps = list(own.get("sea_steps", []))
        rows = int(own.get("gauge_rows", 0))
        with h5py.File(result_path, "r") as f:
            g = f.get("stages/1/gauges")
            if rows and g is not None:   # the gauges of the steps begun before the checkpoint
                self.gauge_t, self.gauge_eta = list(g["time"][:rows]), list(g["eta"][:rows])
            if "stages/1/profile_before" in f:
                self.stage_profile0 = f["stages/1/profile_before"][...]
        if own.get("packed") is not None and self.flume is not None:
            self._porous_parts(self.flume, own["packed"])
            self._start_loop(self.flume)
            self.loop.substeps, self.loop.outside = self._substeps0, self._outside0

    def release(self):
        if self.loop is not None:
            self.loop.close()
        if self.live is not None:
            self.live.release()
            self.live = None
        super().release()


def porous_fields(stone_porosity, section) -> dict:
    """``FlumeModel.set_porous_fields``'s arguments from the discs' fractions now."""
    p = stone_porosity
    return section.fields(p.cell_fraction, p.x_face_fraction, p.z_face_fraction)


class FlumeStoneLoop:
    """One flume step, then the stones over the same interval (the module docstring's loop).

    flume: a FlumeModel; stones: a StoneModel; live: the :class:`LiveFlow` the stones read
    (started on the flume's fields); porosity, section: the :class:`StonePorosity` and
    :class:`SectionPorosity` that hand the stones' porous zone to the flume before each step
    (None: the stones do not act on the water, a one-way coupling); x_shift: the flume x of the
    stones' x = 0 [m]; guards: the case's ``[guards]`` (checks every ``check_every`` steps);
    overlap: :meth:`advance` runs the stones in a second process (:mod:`.stone_process`) while
    the flume makes its next step; the stones' state is the parent's again when it returns.
    """

    def __init__(self, flume, stones, live, porosity=None, section=None, x_shift: float = 0.0, guards=None,
                 porosity_every: int = 1, overlap: bool = False):
        self.flume, self.stones, self.live = flume, stones, live
        self.porosity_every = int(porosity_every)   # flume steps between porosity hand-overs
        self.porosity, self.section = porosity, section
        self.shift = np.array([float(x_shift), 0.0])
        self.guards = guards
        self.substeps = 0
        self.outside = 0    # the most stones seen outside the flow window at once
        # seconds spent in each part (overlapped: "stones" is the parent's wait for the child,
        # "stones_process" the child's own stepping, most of it hidden behind the flume)
        self.wall = dict(flume=0.0, stones=0.0, porosity=0.0)
        self.on_step = None  # called with the loop after each step where the stones moved
        self.overlap = bool(overlap)
        self.process = None  # the StoneProcess, started by the first overlapped advance
        self.drag_exchange = None  # exchange.DragExchange: the stones' drag into the water (one term)
        stones.flow = live

    def _flume_step(self, dt, t_stones: float, stones: bool) -> float:
        """The porosity hand-over (if the stones move), the flume step of ``dt`` (None: the
        flume's own), the window's flow for the stones' step from ``t_stones``; returns dt."""
        from ..flume.model import FlumeError

        f = self.flume
        clock = _time.perf_counter
        w0 = clock()
        try:
            if self.porosity is not None and stones and f.step_count % self.porosity_every == 0:
                f.set_porous_fields(**porous_fields(self.porosity, self.section))
            dt = f.dt if dt is None else float(dt)
            de = self.drag_exchange
            if de is not None and de.held:
                f.set_face_forces(*de.forces(f, f.momentum_step(dt), self.live.columns_F, int(self.live.ii[0])))
            w1 = clock()
            f.step(dt)
            if self.guards is not None and f.step_count % self.guards.check_every == 0:
                f.check(self.guards)
        except FlumeError as exc:
            raise CouplingError(f"concurrent run, flume: {exc}") from exc
        self.live.advance(f, t_stones, dt)
        self.wall["porosity"] += w1 - w0
        self.wall["flume"] += clock() - w1
        return dt

    def _stones_moved(self, aux=None):
        """After the stones' step: their porosity for the flume's next hand-over, their drag
        impulse for the water's next step (``aux``: the model's, if the caller has it), the
        callback, the count outside the window."""
        w = _time.perf_counter()
        s = self.stones.state()
        if self.porosity is not None and (self.flume.step_count % self.porosity_every == 0):
            self.porosity.update(s["pos"] + self.shift, s["radius"])
        if self.drag_exchange is not None:
            self.drag_exchange.take(s, aux if aux is not None else self.stones._a.aux.to_numpy())
        self.wall["porosity"] += _time.perf_counter() - w
        if self.on_step is not None:
            self.on_step(self)
        self.outside = max(self.outside, count_outside(s["pos"], self.live.bounds))

    def _substeps(self, dt: float) -> int:
        return max(math.ceil(dt / self.stones.dt * (1 - 1e-12)), 1)

    def step(self, dt: float | None = None, stones: bool = True):
        """One flume step (``dt`` [s], default the flume's own); ``stones=False``: the stones
        are held (not stepped; their porosity stands) and the flume runs alone."""
        from ..dem.model import StoneError

        m = self.stones
        t0 = m.time
        dt = self._flume_step(dt, t0, stones)
        if not stones:
            return
        w = _time.perf_counter()
        n = self._substeps(dt)
        try:
            m.advance(n, dt / n)
        except StoneError as exc:
            raise CouplingError(f"concurrent run, stones: {exc}") from exc
        m.time = t0 + dt  # the stones' clock is the flume step's end (no drift from n additions)
        self.substeps += n
        self.wall["stones"] += _time.perf_counter() - w
        self._stones_moved()

    def advance(self, duration: float | None = None, steps: int | None = None, stones: bool = True):
        """``duration`` [s] of flume time (the last step shortened to land on it) or ``steps`` steps."""
        if (duration is None) == (steps is None):
            raise ValueError("advance: give duration (s) or steps, not both")
        if stones and self.overlap:
            return self._advance_overlapped(duration, steps)
        if steps is not None:
            for _ in range(int(steps)):
                self.step(stones=stones)
            return
        t_end = self.flume.time + float(duration)
        while self.flume.time < t_end - 1e-9:
            self.step(min(self.flume.dt, t_end - self.flume.time), stones=stones)

    def _advance_overlapped(self, duration, steps):
        """:meth:`advance` with the stones in the child process: flume step k runs while the
        child steps the stones through flume step k - 1, so the porosity handed over before step
        k is that of the stones at the start of step k - 1 (one step more than :meth:`step`'s
        lag); the stones' flow is the same.  On return the child's model is copied back."""
        from ..dem.model import StoneError
        from .stone_process import StoneProcess

        f, m = self.flume, self.stones
        clock = _time.perf_counter
        if self.process is None:
            self.process = StoneProcess(m, self.live.size)
        p = self.process
        p.load(m)
        t_end = None if duration is None else f.time + float(duration)
        left = None if steps is None else int(steps)
        t_stones = m.time     # the stones' clock at the start of the flume step being made
        pending = 0           # sub-steps of the child's current job (0: none)
        try:
            while (left > 0) if left is not None else (f.time < t_end - 1e-9):
                dt = self._flume_step(None if left is not None else min(f.dt, t_end - f.time), t_stones, True)
                done = self._collect(pending) if pending else None
                pending = self._substeps(dt)
                p.submit(self.live.flat, pending, dt, t_stones)   # the child starts at once ...
                t_stones += dt
                if done is not None:
                    self._take(*done)                             # ... while the host reads its last job
                if left is not None:
                    left -= 1
            if pending:
                done, pending = self._collect(pending), 0
                self._take(*done)
            w = clock()
            m._restore(p.state_dict())   # lists, contact history, both buffers: the parent's again
            self.wall["stones"] += clock() - w
        except StoneError as exc:
            raise CouplingError(f"concurrent run, stones (second process): {exc}") from exc
        finally:
            if pending:
                p.drain()

    def _collect(self, n: int):
        """Wait for the child's job of ``n`` sub-steps: (its result, n)."""
        w = _time.perf_counter()
        result = self.process.collect()
        self.wall["stones"] += _time.perf_counter() - w
        return result, n

    def _take(self, result, n: int):
        """A job's result (the child's current state block, its clumps' bodies and flow samples:
        what reading the stones needs) into the parent's model, then as after a step."""
        w = _time.perf_counter()
        m = self.stones
        st, aux, t, count, child_s, bodies = result
        a = m._a
        a.st[m._cur].from_numpy(st)
        a.aux.from_numpy(aux)
        if bodies is not None:      # clumps: the rigid bodies' state too
            a.bst.from_numpy(bodies)
        m.time, m.step_count = t, count
        self.substeps += n
        self.wall["stones"] += _time.perf_counter() - w
        self.wall["stones_process"] = self.wall.get("stones_process", 0.0) + child_s
        self._stones_moved(aux)

    def close(self):
        """Stop the stones' process (if one was started)."""
        if self.process is not None:
            self.process.close()
            self.process = None
