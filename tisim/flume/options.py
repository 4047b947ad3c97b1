"""Options of the porous-body VOF flume (the ``[flume]`` section of a case file)."""
from __future__ import annotations

import math

from dataclasses import dataclass
from typing import Optional

import numpy as np

from ..options import REQUIRED, Point, Polyline, opt, section


@dataclass(frozen=True, kw_only=True)
class WaterOptions:
    """Initial water: below a level, and/or inside polygons."""

    level: Optional[float] = opt(None, unit="m", doc="fill every open cell below this z")
    regions: tuple[Polyline, ...] = opt((), unit="m", doc="polygons [[x, z], ...] filled with water")

    def check(self):
        if self.level is None and not self.regions:
            yield "level: give a water level or regions (the flume starts empty otherwise)"


@dataclass(frozen=True, kw_only=True)
class ObstacleOptions:
    """An impermeable body (seabed, a caisson, the fixed lower mound if impermeable)."""

    polygon: Polyline = opt(REQUIRED, unit="m", min_length=3, doc="polygon [[x, z], ...]")
    name: str = opt("obstacle", doc="label")


@dataclass(frozen=True, kw_only=True)
class PorousOptions:
    """A porous zone: rubble with porosity, inertia and drag coefficients."""

    polygon: Polyline = opt(REQUIRED, unit="m", min_length=3, doc="polygon [[x, z], ...]")
    name: str = opt("porous", doc="label")
    porosity: float = opt(0.45, gt=0.0, le=1.0, doc="void ratio of the material (CADMAS V1)")
    inertia_coefficient: float = opt(1.2, ge=0.0, doc="C_M of lambda = gamma + (1 - gamma) C_M")
    resistance: str = opt("sakakiyama", choices=("sakakiyama", "van_gent"),
                          doc="sakakiyama: R = C_D/(2 dx) (1 - gamma) u|u| (CADMAS); van_gent: a U + b |U| U on the Darcy velocity")
    drag_coefficient: float = opt(1.0, ge=0.0, doc="C_D of the Sakakiyama-Kajima law")
    alpha: float = opt(200.0, ge=0.0, doc="van Gent alpha (laminar), a = alpha (1-n)^2/n^3 nu/D^2")
    beta: float = opt(1.1, ge=0.0, doc="van Gent beta (turbulent), b = beta (1-n)/n^3 /D")
    d50: float = opt(0.02, unit="m", gt=0.0, doc="median grain size for the van Gent law")


@dataclass(frozen=True, kw_only=True)
class FlumeTimeOptions:
    """Time step: fixed, or automatic from the flux Courant number and the viscous limit (CADMAS TIME AUTO)."""

    dt: float = opt(0.0, unit="s", ge=0.0, doc="fixed step (0: automatic)")
    # 0.4 and 0.1 s since the VOF redistribution (vof.py) stopped the larger step gaining water:
    # the calibration flume's height at 3L -0.2 % at 8.5 s per period (0.2 and 0.05 s: -2.1 %, 12.6 s)
    safety: float = opt(0.4, gt=0.0, le=1.0, doc="automatic step = safety x min(flux-Courant limit, viscous limit)")
    dt_max: float = opt(0.1, unit="s", gt=0.0, doc="largest automatic step")
    dt_min: float = opt(1.0e-6, unit="s", gt=0.0, doc="smallest automatic step; below it the run stops")
    growth: float = opt(1.2, ge=1.0, doc="largest ratio of one automatic step to the previous")
    dt_initial: float = opt(1.0e-3, unit="s", gt=0.0, doc="first automatic step")


@dataclass(frozen=True, kw_only=True)
class SolverOptions:
    """Pressure Poisson solve: preconditioned conjugate gradients."""

    tolerance: float = opt(1.0e-7, gt=0.0, lt=1.0, doc="relative residual to stop at (of the right-hand side)")
    max_iterations: int = opt(300, ge=1, doc="iterations before the run stops with a message")
    preconditioner: str = opt("multigrid", choices=("multigrid", "jacobi"),
                              doc="multigrid: z-line Gauss-Seidel V-cycle with x-semicoarsening; jacobi: diagonal")


@dataclass(frozen=True, kw_only=True)
class ProbeOptions:
    """A probe: surface elevation eta at x, and u, w, p at (x, z)."""

    name: str = opt(REQUIRED, doc="label in the results file")
    x: float = opt(REQUIRED, unit="m", doc="x of the probe")
    z: float = opt(0.0, unit="m", doc="z of the point probe (u, w, p)")

    def check(self):
        if "/" in self.name or not self.name.strip():
            yield (f"name: got {self.name!r}; a probe name must be non-empty and may not contain '/' "
                   f"(it names a group in the results file)")


MAX_SECOND_ORDER_COMPONENTS = 1500  # N^2 pairs held as complex arrays: 1500 -> 2.25e6 pairs, ~36 MB each


@dataclass(frozen=True, kw_only=True)
class WaveMakerOptions:
    """The wave-making boundary at the left (offshore) end, as CADMAS-SURF's (cadmas.md section 6)."""

    theory: str = opt("stokes5", choices=("stokes5", "linear", "stream", "irregular"),
                      doc="wave theory (irregular: a seeded sea of the spectrum below, height = Hs, period = Tp)")
    height: float = opt(REQUIRED, unit="m", gt=0.0, doc="wave height H (irregular: significant height Hs = 4 sqrt(m0))")
    period: float = opt(REQUIRED, unit="s", gt=0.0, doc="wave period T (irregular: peak period Tp)")
    depth: float = opt(0.0, unit="m", ge=0.0, doc="still-water depth at the wave maker (0: water.level - z_min)")
    definition: int = opt(2, ge=1, le=2, doc="Stokes' celerity definition: 1 zero Eulerian current, 2 zero mass transport")
    ramp_periods: float = opt(2.0, ge=0.0, doc="smooth start over this many periods (CADMAS AMPL)")
    stream_order: int = opt(20, ge=2, le=60, doc="order of the stream-function wave")
    spectrum: str = opt("jonswap", choices=("jonswap", "pierson_moskowitz", "bretschneider_mitsuyasu"),
                        doc="irregular: the spectrum (tisim.waves.IrregularWave)")
    gamma: float = opt(3.3, gt=0.0, doc="irregular: JONSWAP peak enhancement")
    components: int = opt(200, ge=1, le=5000, doc="irregular: number of random-phase components")
    seed: int = opt(0, ge=0, doc="irregular: seed of the components' frequencies and phases")
    f_range: Point = opt((0.0, 0.0), unit="Hz", doc="irregular: frequencies generated (0, 0: 0.5 to 3 / Tp)")
    order: int = opt(1, ge=1, le=2, doc="irregular: 1 linear (Wheeler-stretched kinematics); 2 with the second-order "
                                        "bound waves of every pair of components (sum and difference terms: the bound "
                                        "long waves; Sharma & Dean 1981), second-order kinematics above the still level "
                                        "and the return current of the Stokes transport (tisim.flume.second_order)")
    repeat: float = opt(0.0, unit="s", ge=0.0, doc="irregular: 0 random frequencies in `components` bins; > 0 the "
                                                   "harmonics n / repeat in f_range instead (`components` unused): the "
                                                   "sea repeats after `repeat` s and a record that long holds exactly Hs")
    absorption: str = opt("none", choices=("none", "shallow_water", "piston", "progressive"),
                          doc="active absorption at the maker: the boundary velocity corrected by -G (eta - eta_target), "
                              "G = sqrt(g/h) (shallow_water) or omega/F(kh) with Biesel's piston transfer function F "
                              "(piston), uniform over the depth, or the incoming wave's own linear profile omega "
                              "cosh k(z+h)/sinh kh (progressive), at the (peak) period")
    steps: tuple[float, ...] = opt((), unit="m", doc="irregular: significant heights of successive steps (a model test's stepwise "
                                   "sea): the sea of `height` scaled to steps[k] in step k, passing to it over one peak period; () "
                                   "one height")
    step_duration: float = opt(0.0, unit="s", ge=0.0, doc="irregular with steps: the length of each step")
    step_start: float = opt(0.0, unit="s", ge=0.0, doc="irregular with steps: when the first step's duration starts (the first "
                                                      "height also holds before it: a coupled run's spin-up)")
    drive_f: tuple[float, ...] = opt((), unit="Hz", doc="irregular: frequencies of the maker's drive correction (a laboratory's "
                                     "wave calibration: tisim.diagnostics.spectral.drive_gain), increasing; () none")
    drive_gain: tuple[float, ...] = opt((), doc="irregular: the drive's amplitude gain at each drive_f (0.5 to 2, linear in between, the "
                                        "end values beyond): the maker makes the components a_i gain(f_i); the target sea, its "
                                        "spectrum and Hs stay the uncorrected ones")
    drive_heights: tuple[float, ...] = opt((), unit="m", doc="irregular: significant heights at which the rows of drive_gains were "
                                           "measured, increasing (a stepped sea's drive: the loss grows with the height)")
    drive_gains: tuple[tuple[float, ...], ...] = opt((), doc="irregular: one row of gains at drive_f per drive_heights entry (instead "
                                                     "of drive_gain): the maker's gain at Hs is interpolated linearly between "
                                                     "the rows (the end rows beyond), step by step for a stepped sea")

    def check(self):
        yield from self._drive_problems()
        if self.order != 1 and self.theory != "irregular":
            yield (f"order: got {self.order} with theory = {self.theory!r}; order is for theory = \"irregular\" (a "
                   "regular wave's order is its theory's: stokes5, stream)")
        elif self.order == 2:
            lo, hi = self.f_range if self.f_range[1] > 0.0 else (0.5 / self.period, 3.0 / self.period)
            n = int((hi - lo) * self.repeat) + 1 if self.repeat > 0.0 else self.components
            if n > MAX_SECOND_ORDER_COMPONENTS:
                yield (f"order: 2 pairs every two of the sea's {n} components ({n * n:.3g} pairs); at most "
                       f"{MAX_SECOND_ORDER_COMPONENTS} components at order 2: fewer components, a shorter repeat "
                       "or a narrower f_range")
        if self.repeat > 0.0 and self.theory != "irregular":
            yield (f"repeat: got {self.repeat:g} s with theory = {self.theory!r}; a repeat period is for theory = "
                   "\"irregular\" (a regular wave repeats after its period)")
        if not self.steps:
            if self.step_duration > 0.0:
                yield "step_duration: given without steps; add steps = [Hs, ...] (m) or leave it out"
            return
        if self.theory != "irregular":
            yield (f"steps: got {list(self.steps)} with theory = {self.theory!r}; stepped heights need theory = "
                   "\"irregular\" (a linear sea is scaled exactly; a nonlinear regular wave is not)")
        if min(self.steps) <= 0.0:
            yield f"steps: got {list(self.steps)}; every height must be > 0 (unit: m)"
        if self.step_duration <= 0.0:
            yield "step_duration: 0 with steps given; give each step's length (unit: s)"
        elif self.step_duration < self.period:
            yield (f"step_duration: got {self.step_duration:g} s, under one peak period ({self.period:g} s): the "
                   "passage from one height to the next takes a period")

    def _drive_problems(self):
        if not (self.drive_f or self.drive_gain or self.drive_gains or self.drive_heights):
            return
        if self.theory != "irregular":
            yield f"drive_gain: given with theory = {self.theory!r}; a drive correction is for theory = \"irregular\""
            return
        if self.drive_gain and (self.drive_gains or self.drive_heights):
            yield "drive_gains: given with drive_gain; give one row (drive_gain) or a row per height (drive_heights, drive_gains)"
            return
        if self.drive_gains or self.drive_heights:
            rows, heights = self.drive_gains, self.drive_heights
            if len(rows) != len(heights) or len(heights) < 2:
                yield (f"drive_gains: {len(rows)} rows for {len(heights)} drive_heights; give a row per height, at least 2 "
                       "(one height: drive_gain)")
                return
            if heights[0] <= 0.0 or any(b <= a for a, b in zip(heights, heights[1:])):
                yield f"drive_heights: got {list(heights)}; the heights must be positive and increasing (unit: m)"
                return
        else:
            rows = (self.drive_gain,)
        if any(len(r) != len(self.drive_f) for r in rows) or len(self.drive_f) < 2:
            key = "drive_gain" if self.drive_gain else "drive_gains"
            yield (f"{key}: {'/'.join(str(len(r)) for r in rows)} gains for {len(self.drive_f)} frequencies drive_f; "
                   "give both, of the same length, at least 2")
        elif any(b <= a for a, b in zip(self.drive_f, self.drive_f[1:])) or self.drive_f[0] <= 0.0:
            yield f"drive_f: got {list(self.drive_f)}; the frequencies must be positive and increasing (unit: Hz)"
        else:
            for r in rows:
                if not all(0.5 <= v <= 2.0 for v in r):
                    key = "drive_gain" if self.drive_gain else "drive_gains"
                    yield (f"{key}: got {list(r)}; every gain must lie in 0.5 to 2 (a larger correction says the grid "
                           "does not carry the sea: refine it)")
                    break

    def drive_row(self, height: float):
        """(drive_f, gains) of the maker's drive correction at significant height ``height`` [m]:
        drive_gain as it is, or drive_gains interpolated linearly between drive_heights (the end
        rows beyond); None without a correction."""
        if self.drive_gain:
            return tuple(self.drive_f), tuple(self.drive_gain)
        if self.drive_gains:
            cols = zip(*self.drive_gains)
            return tuple(self.drive_f), tuple(float(np.interp(height, self.drive_heights, c)) for c in cols)
        return None

    def make(self, depth: float, g: float, drive: bool = False):
        """The wave this section describes, for a maker in ``depth`` [m]; ``drive``: the sea the
        maker makes, with ``drive_gain`` applied (the target sea without it)."""
        from .irregular import IrregularWave
        from .waves import make_wave

        if self.theory == "irregular":
            from .irregular import SteppedSea

            sea = IrregularWave(self.spectrum, self.height, self.period, depth, self.gamma, self.components, self.seed,
                                self.f_range if self.f_range[1] > 0.0 else None, g,
                                self.repeat if self.repeat > 0.0 else None, order=self.order)
            corrected = drive and bool(self.drive_gain or self.drive_gains)
            if self.steps:
                return SteppedSea(sea, self.steps, self.step_start, self.step_duration,
                                  drive=self.drive_row if corrected else None)
            return sea.with_drive_gain(*self.drive_row(self.height)) if corrected else sea
        return make_wave(self.theory, self.height, self.period, depth, g, self.definition, self.stream_order)


@dataclass(frozen=True, kw_only=True)
class DampingOptions:
    """Energy damping zone of Cruz et al. (1993): D = theta (N+1) sqrt(g/h) ((x - x0)/l)^N, implicit."""

    x_start: float = opt(REQUIRED, unit="m", doc="x0, where the zone begins")
    width: float = opt(REQUIRED, unit="m", gt=0.0, doc="l, the zone width (CADMAS: 2 wavelengths for theta = 0.6)")
    theta: float = opt(0.6, ge=0.0, doc="theta (CADMAS default 0.6)")
    degree: int = opt(2, ge=1, le=6, doc="N (CADMAS recommends 2)")
    depth: float = opt(0.0, unit="m", ge=0.0, doc="h of sqrt(g/h) (0: the wave maker's depth)")


@dataclass(frozen=True, kw_only=True)
class FlumeOptions:
    """The porous-body VOF flume: 2D x-z, per metre width (CADMAS-SURF family)."""

    x: Point = opt(REQUIRED, unit="m", doc="x_min, x_max of the flume")
    z: Point = opt(REQUIRED, unit="m", doc="z_min, z_max of the flume")
    dx: float = opt(REQUIRED, unit="m", gt=0.0, doc="cell width")
    dz: float = opt(REQUIRED, unit="m", gt=0.0, doc="cell height")
    density: float = opt(1000.0, unit="kg/m^3", gt=0.0, doc="water density")
    viscosity: float = opt(1.0e-6, unit="m^2/s", ge=0.0, doc="kinematic molecular viscosity")
    gravity: float = opt(9.81, unit="m/s^2", ge=0.0, doc="gravitational acceleration")
    advection_blend: Optional[float] = opt(None, ge=0.0, le=1.0,
                                           doc="alpha of the momentum advection's donor scheme: 1 upwind, 0 central "
                                               "(default: 0.2 with momentum_time = euler, CADMAS VP-DONOR; 0.02 with "
                                               "adams_bashforth; docs/flume.md)")
    momentum_time: str = opt("euler", choices=("euler", "adams_bashforth"),
                             doc="time scheme of the momentum advection: euler: forward Euler (CADMAS-SURF; its "
                                 "upwind blend 0.2 also keeps it stable); adams_bashforth: second order (variable-step "
                                 "AB2), stable with blend 0.02: 9x less numerical dissipation; the regular wave 1.7 % "
                                 "high at 3L (docs/flume.md)")
    vof_parallel_flux: str = opt("van_leer", choices=("upwind", "van_leer", "fromm"),
                                 doc="VOF flux along an interface (F of the donor in CADMAS: upwind; van_leer: limited "
                                     "second order; fromm: unlimited second order, clamped to [0, 1]: it keeps crests "
                                     "the limiter flattens each step, docs/waves.md)")
    surface_momentum: str = opt("advective", choices=("advective", "advective_u", "conservative"),
                                doc="momentum advection on faces beside a cell that is not liquid (F < 1/2): advective: "
                                    "u.grad u (the flux form less the velocity times the face volume's divergence); "
                                    "advective_u: on u-faces only; conservative: the flux form everywhere (before "
                                    "2026-12-20; it runs away on steep crests at flux Courant 0.4, docs/waves.md)")
    vof_redistribute: bool = opt(True, doc="move a cell's over- or under-fill (F > 1 or F < 0 after the fluxes) to its emptier or fuller neighbour along the interface normal before the cut (CADMAS-SURF vf_fmod1); false: clip only")
    eddy_viscosity: str = opt("none", choices=("none", "smagorinsky"), doc="eddy viscosity model")
    smagorinsky_constant: float = opt(0.1, ge=0.0, doc="C_s of nu_t = (C_s sqrt(dx dz))^2 |S|")
    wall_slip: str = opt("slip", choices=("slip", "no_slip"), doc="tangential condition on walls")
    left: str = opt("wall", choices=("wall", "open", "inflow", "wave"), doc="left boundary (wave: the [flume.waves] wave maker)")
    right: str = opt("wall", choices=("wall", "open", "inflow", "sommerfeld"),
                     doc="right boundary (sommerfeld: radiation at the linear celerity of the waves)")
    top: str = opt("open", choices=("open", "wall"), doc="top boundary (open: atmosphere)")
    inflow_velocity: float = opt(0.0, unit="m/s", doc="normal velocity (toward +x) on inflow boundaries")
    inflow_top: float = opt(1.0e9, unit="m", doc="inflow only below this z")
    water: WaterOptions = opt(REQUIRED, doc="initial water")
    obstacles: tuple[ObstacleOptions, ...] = opt((), doc="impermeable bodies")
    porous: tuple[PorousOptions, ...] = opt((), doc="porous zones")
    time: FlumeTimeOptions = section(FlumeTimeOptions)
    solver: SolverOptions = section(SolverOptions)
    waves: Optional[WaveMakerOptions] = opt(None, doc="wave maker on the left boundary")
    damping: Optional[DampingOptions] = opt(None, doc="energy damping zone")
    probes: tuple[ProbeOptions, ...] = opt((), doc="probes")
    probe_every: float = opt(0.0, unit="s", ge=0.0, doc="probe sampling interval (0: every step)")
    max_volume_drift: float = opt(0.01, gt=0.0, doc="stop when the water volume has changed by more than this fraction")

    def blend(self) -> float:
        """The donor blend alpha in use: advection_blend, or the default of momentum_time."""
        if self.advection_blend is not None:
            return self.advection_blend
        return 0.02 if self.momentum_time == "adams_bashforth" else 0.2

    def wave_depth(self) -> float:
        """Still-water depth at the wave maker [m]."""
        if self.waves is not None and self.waves.depth > 0:
            return self.waves.depth
        level = self.water.level if self.water.level is not None else max(z for r in self.water.regions for _, z in r)
        return level - self.z[0]

    def check(self):
        if (self.left == "wave") != (self.waves is not None):
            yield ("left: a wave maker needs left = \"wave\" and a [flume.waves] section, together"
                   if self.left == "wave" else "waves: [flume.waves] needs left = \"wave\"")
        if self.right == "sommerfeld" and self.waves is None:
            yield "right: the Sommerfeld boundary takes its celerity from [flume.waves]; add that section"
        if self.damping is not None and self.waves is None and self.damping.depth <= 0:
            yield "damping.depth: give the depth h of the damping zone (no [flume.waves] to take it from)"
        low = min((self.waves.height,) + tuple(self.waves.steps)) if self.waves is not None else 0.0
        if self.waves is not None and low < 2.0 * self.dz:
            # measured (docs/waves.md): H = 0.4 dz travels 10 % too fast; H = 2 dz is within 0.3 %
            key = "height" if low == self.waves.height else "steps"
            yield (f"waves.{key}: got {low:g} m, less than two cells (dz = {self.dz:g} m); a wave "
                   f"this small is not resolved (measured: H = 0.4 dz travels 10 % too fast); use dz <= H/2")
        if self.waves is not None and self.waves.theory == "irregular" and self.wave_depth() > 0:
            from ..errors import InputError

            try:
                self.waves.make(self.wave_depth(), self.gravity).check_grid(self.dx, self.dz)
            except InputError as exc:
                yield f"waves: {exc}"
        if self.waves is not None and self.waves.period > 0 and self.wave_depth() > 0:
            from .waves import linear_wavenumber

            L = 2.0 * math.pi / linear_wavenumber(self.waves.period, self.wave_depth(), self.gravity)
            if L < 20.0 * self.dx:
                yield (f"dx: got {self.dx:g} m, more than 1/20 of the wavelength {L:.3g} m; the wave is not "
                       f"resolved (the paper uses L/80); use dx <= {L / 20:.3g} m")
        if self.x[0] >= self.x[1]:
            yield f"x: got {list(self.x)}; expected x_min < x_max (unit: m)"
        if self.z[0] >= self.z[1]:
            yield f"z: got {list(self.z)}; expected z_min < z_max (unit: m)"
        nx = (self.x[1] - self.x[0]) / self.dx
        nz = (self.z[1] - self.z[0]) / self.dz
        if abs(nx - round(nx)) > 1e-6 * max(nx, 1) or abs(nz - round(nz)) > 1e-6 * max(nz, 1):
            yield (f"dx, dz: the flume ({self.x[1] - self.x[0]:g} x {self.z[1] - self.z[0]:g} m) is not a whole "
                   f"number of cells of {self.dx:g} x {self.dz:g} m")
        elif round(nx) < 3 or round(nz) < 3:
            yield f"dx, dz: the flume needs at least 3 x 3 cells, got {round(nx)} x {round(nz)}"
        elif round(nx) * round(nz) > 20_000_000:
            yield f"dx, dz: {round(nx)} x {round(nz)} cells is more than 2e7"
        tops = [z for r in self.water.regions for _, z in r] + ([self.water.level] if self.water.level is not None else [])
        # a closed flume filled to the lid is allowed: water above the lid is simply not there
        filled_to_lid = self.top == "wall" and self.water.level is not None and self.water.level > self.z[1]
        if not filled_to_lid and tops and max(tops) > self.z[1] + 1e-9:
            yield (f"water: the water reaches z = {max(tops):g} m, above the top of the flume (z_max = {self.z[1]:g} m); "
                   f"raise flume.z or lower the water")
        yield from self._geometry_problems()

    def _geometry_problems(self):
        """Probes, names, the wave maker's depth, the damping zone and the polygons, against the
        flume box (issue 12): every problem, before anything is allocated."""
        import shapely

        from .. import geometry_checks as gc

        (x0, x1), (z0, z1) = self.x, self.z
        if x0 >= x1 or z0 >= z1:
            return  # reported above
        where = gc.box_text(self.x, self.z)
        for k, p in enumerate(self.probes):
            if not x0 < p.x < x1:
                yield (f"probes[{k}].x: got {gc.num(p.x)} m (probe {p.name!r}); a probe must lie inside the "
                       f"flume, {gc.num(x0)} < x < {gc.num(x1)} m")
            if not z0 <= p.z <= z1:
                yield (f"probes[{k}].z: got {gc.num(p.z)} m (probe {p.name!r}); a probe must lie inside the "
                       f"flume, {gc.num(z0)} <= z <= {gc.num(z1)} m")
        for i, j in gc.duplicates([p.name for p in self.probes]):
            yield (f"probes[{j}].name: got {self.probes[j].name!r}, the name of probes[{i}] too; probe names "
                   f"must differ (each names a group in the results file)")
        for i, j in gc.duplicates([z.name for z in self.porous]):
            yield (f"porous[{j}].name: got {self.porous[j].name!r}, the name of porous[{i}] too; porous zone "
                   f"names must differ ([coupling].porous_zone picks a zone by its name)")

        # polygons: simple, with an area, overlapping the flume
        flume_box = shapely.box(x0, z0, x1, z1)
        polys = {}
        for kind, what, items in (("obstacles", "obstacle", self.obstacles), ("porous", "porous zone", self.porous)):
            for k, item in enumerate(items):
                poly, why = gc.polygon(item.polygon)
                if why:
                    yield f"{kind}[{k}].polygon: got {gc.points_text(item.polygon)}; {why}"
                elif poly.intersection(flume_box).area <= 0:
                    yield (f"{kind}[{k}].polygon: got {gc.points_text(item.polygon)}; the {what} {item.name!r} "
                           f"lies wholly outside the flume ({where}); it must overlap the flume")
                polys[kind, k] = poly
        regions = []
        for k, r in enumerate(self.water.regions):
            poly, why = gc.polygon(r)
            if why:
                yield f"water.regions[{k}]: got {gc.points_text(r)}; {why}"
            regions.append(poly)
        valid_obstacles = [p for (kind, _), p in polys.items() if kind == "obstacles" and p is not None]
        obstacles = shapely.unary_union(valid_obstacles) if valid_obstacles else None

        # the wave maker's depth: the still water over the bed in the first column
        w = self.waves
        if w is not None and w.depth > 0 and w.depth > z1 - z0 + 1e-9:
            yield (f"waves.depth: got {gc.num(w.depth)} m, deeper than the flume (z {gc.num(z0)}..{gc.num(z1)} m, "
                   f"{gc.num(z1 - z0)} m); give the still-water depth at the wave maker, or 0 (water.level - z_min)")
        elif w is not None and self.water.level is not None:
            bed = gc.bottom_under(obstacles, x0 + 0.5 * self.dx, z0, z1)
            still = self.water.level - bed
            bed_text = (f"z_min = {gc.num(z0)} m" if bed == z0 else
                        f"the bed at the wave maker, the top of the obstacles there, z = {gc.num(bed)} m")
            if still <= 0:
                yield (f"water.level: got {gc.num(self.water.level)} m, not above {bed_text}; the wave maker needs "
                       f"water in front of it")
            elif w.depth == 0 and bed != z0:
                yield (f"waves.depth: got 0 (the default: water.level - z_min = {gc.num(self.water.level - z0)} m); "
                       f"the still water at the wave maker is {gc.num(still)} m deep (water.level "
                       f"{gc.num(self.water.level)} m above {bed_text}); give {gc.num(still)} m")
            elif w.depth > 0 and abs(w.depth - still) > 1e-6:
                hint = f"give {gc.num(still)} m" + (" or 0 (the default takes it)" if bed == z0 else "")
                yield (f"waves.depth: got {gc.num(w.depth)} m; the still water at the wave maker is "
                       f"{gc.num(still)} m deep (water.level {gc.num(self.water.level)} m above {bed_text}); {hint}")

        # the damping zone: it must begin inside the flume and cover at least one cell
        d = self.damping
        if d is not None:
            last = x1 - 0.5 * self.dx
            if not x0 < d.x_start < last:
                yield (f"damping.x_start: got {gc.num(d.x_start)} m; the damping zone must begin inside the flume "
                       f"and cover at least one cell centre: {gc.num(x0)} < x_start < {gc.num(last)} m "
                       f"(x_max - dx/2)")
            if d.width < self.dx:
                yield (f"damping.width: got {gc.num(d.width)} m, less than one cell (dx = {gc.num(self.dx)} m); the "
                       f"damping rises over the zone's width, which needs at least one cell")

        # the initial water, less the obstacles, must not be empty
        if all(p is not None for p in polys.values()) and all(r is not None for r in regions):
            parts = list(regions)
            if self.water.level is not None and self.water.level > z0:
                parts.append(shapely.box(x0, z0, x1, min(self.water.level, z1)))
            water = shapely.unary_union(parts).intersection(flume_box) if parts else None
            tiny = 1e-12 * flume_box.area
            if water is None or water.area <= tiny:
                level = "no level" if self.water.level is None else f"level {gc.num(self.water.level)} m"
                n = len(self.water.regions)
                yield (f"water: got {level} and {n or 'no'} region{'s' if n != 1 else ''}; none of this water lies "
                       f"inside the flume ({where}), which would start empty")
            elif obstacles is not None and water.difference(obstacles).area <= tiny:
                n = len(self.obstacles)
                who = "the obstacle covers" if n == 1 else f"the {n} obstacles cover"
                yield (f"obstacles: {who} all the initial water "
                       f"({water.area:.4g} m^2 below water.level and in water.regions); no water is left to move "
                       f"(0 m^2 after the obstacles)")
