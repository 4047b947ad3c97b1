"""FlumeModel: the 2D porous-body VOF flume (CADMAS-SURF family), one SMAC step as a recipe of
named kernels:

    predictor  ->  assemble (liquid cells, ghost surface, couplings, divergence)
               ->  pressure solve (CG + multigrid V-cycle)  ->  correct  ->  extend to dry faces
               ->  VOF advection (donor-acceptor, redistribute, cut and count)  ->  next time step

Units SI, per metre width.  The grid convention is in ``tisim/grid.py``; the array layout in
``layout.py``.  All fields are Taichi ndarrays allocated in the constructor, never while stepping.
"""
import math

import numpy as np
import taichi as ti

from .. import runtime
from ..grid import Grid
from . import momentum, moving_porosity, pressure, vof
from .geometry import build_porosity, initial_water
from .layout import (BOUNDARY_CODES, B_OPEN, B_WALL, P_SOMMERFELD_C, C_CM, C_DAMP, C_F, C_GV, C_LIQ, C_LV, C_P, C_SOLID, F_G,
                     F_U, F_ADV, NO_HISTORY, NC, NF, NPAR, P_ALPHA, P_DX, P_DZ, P_G, P_INFLOW_TOP,
                     P_INFLOW_U, P_NU, P_NUT_CS, P_RHO, P_THETA_MIN, P_VOF_REDIST, P_VOF_TVD, P_X0, P_Z0)

SERIAL_BELOW = 60000   # cells: below this one thread beats two (parallel dispatch ~100 us per loop here)
PARALLEL_LEVEL = 40000  # multigrid levels with at least this many cells run in parallel
THETA_MIN = 0.1        # smallest ghost-fluid distance (fraction of a cell)


class FlumeError(RuntimeError):
    """A flume run that went wrong: NaN, volume drift, solver failure, unstable step."""


@ti.kernel
def _window(C: ti.types.ndarray(), X: ti.types.ndarray(), Z: ti.types.ndarray(), out: ti.types.ndarray(), i0: ti.i32):
    """Columns i0 .. i0 + n - 1 of the flume into out [4, n + 1, nz + 1]: u on their x-faces
    (n + 1), w on their z-faces, F and the solid flag of their cells (FlumeModel.window_fields)."""
    n = out.shape[1] - 1
    nz = C.shape[2]
    for j, k in ti.ndrange(n + 1, nz + 1):
        i = i0 + j
        u = 0.0
        w = 0.0
        f = 0.0
        solid = 0.0
        if k < nz:
            u = X[F_U, i, k]
        if j < n:
            w = Z[F_U, i, k]
            if k < nz:
                f = C[C_F, i, k]
                solid = C[C_SOLID, i, k]
        out[0, j, k] = u
        out[1, j, k] = w
        out[2, j, k] = f
        out[3, j, k] = solid


@ti.kernel
def _first_column_level(C: ti.types.ndarray(), par: ti.types.ndarray()) -> float:
    return pressure.column_level(C, par, 0, C.shape[2])


def piston_transfer(kh: float) -> float:
    """Biesel's piston transfer function H/S = 2 (cosh 2kh - 1) / (sinh 2kh + 2kh): the height of
    the progressive wave a piston of stroke S makes (Dean & Dalrymple 1991, eq. 6.19); kh in
    shallow water, 2 in deep water."""
    if kh > 20.0:
        return 2.0
    return 2.0 * (math.cosh(2.0 * kh) - 1.0) / (math.sinh(2.0 * kh) + 2.0 * kh)


def absorption_gain(kind: str, period: float, depth: float, g: float, z=None):
    """G of the absorbing correction u = -G eta_R at the maker [1/s]: 0 (none), sqrt(g/h)
    (shallow water: c/h with c = sqrt(g h)), omega / F(kh) (piston: the uniform velocity that
    makes, and so cancels, a progressive wave of amplitude eta_R at the period's kh), or per
    face at heights ``z`` [m above the still level] the incoming wave's own velocity per unit of
    its surface, omega cosh k(z + h) / sinh kh, held at its still-level value above it
    (progressive)."""
    if kind == "none":
        return 0.0
    if kind == "shallow_water":
        return math.sqrt(g / depth)
    from .waves import linear_wavenumber

    k = linear_wavenumber(period, depth, g)
    omega = 2.0 * math.pi / period
    if kind == "progressive":
        y = np.clip(np.minimum(np.asarray(z, float), 0.0) + depth, 0.0, None)
        return omega * np.cosh(k * y) / math.sinh(k * depth)
    return omega / piston_transfer(k * depth)


class WaveMaker:
    """The wave-making boundary of CADMAS-SURF (cadmas.md section 6) on the left faces.

    u, w of the wave theory at the boundary, stretched to the computed water level eta_s of
    the first column so that the flux is the theory's for its own level eta_0:
    VWS = (eta_0 + h)/(eta_s + h), z* = VWS (z + h) - h, u = AW VWS U(z*), w = AW VWS W(z*),
    with the ramp AW = 1/2 + 1/2 sin(pi (t/(A T) - 1/2)) for t < A T (eta_0 not ramped, as in
    CADMAS).  The phase starts at a zero down-crossing, so the trough comes first (an irregular
    sea at its own t = 0).  Faces above eta_s get nothing; F enters with the first column's value
    (zero gradient).  With ``absorption``, every wet face also gets -G (eta_s - AW eta_c): eta_c
    is the wave being made at the first column's centre at the time eta_s is read (the step's
    start); what the column holds beyond it is a wave coming back, and the boundary yields to it
    (``absorption_gain``).
    """

    def __init__(self, options, grid):
        w = options.waves
        self.h = options.wave_depth()
        self.wave = w.make(self.h, options.gravity, drive=True)  # drive_gain applied, if any
        self.ramp = w.ramp_periods * w.period
        self.x_b = grid.x0
        self.zc = grid.zc()
        self.zf = grid.zf()
        # a regular wave starts at a zero down-crossing; an irregular sea at its own t = 0
        self.t0 = 0.0 if w.theory == "irregular" else self._down_crossing()
        self.gain = absorption_gain(w.absorption, w.period, self.h, options.gravity, self.zc)
        self.absorbing = w.absorption != "none"
        self.x_c = grid.x0 + 0.5 * grid.dx  # the first column's centre, where eta_s is
        self._buf = np.zeros((4, grid.nz + 1))
        self._tables = {}  # a second-order sea's boundary tables

    def _down_crossing(self) -> float:
        """Time offset at which eta(x_b) = 0 and falls (bisection between crest and trough)."""
        T = self.wave.period
        lo, hi = 0.0, 0.5 * T  # eta(x_b = crest phase) > 0 at lo, < 0 at hi when x_b is taken as the crest
        f = lambda t: float(self.wave.eta(0.0, t))  # noqa: E731
        for _ in range(100):
            mid = 0.5 * (lo + hi)
            if f(mid) > 0.0:
                lo = mid
            else:
                hi = mid
        return 0.5 * (lo + hi)

    def ramp_factor(self, t: float) -> float:
        if self.ramp <= 0 or t >= self.ramp:
            return 1.0
        return 0.5 + 0.5 * math.sin(math.pi * (t / self.ramp - 0.5))

    def eta0(self, t: float) -> float:
        return float(self.wave.eta(0.0, t + self.t0))

    def _second_order_at(self, second, t: float):
        """The bound terms' u at the cell centres, w at the faces and the surface of the boundary
        at the sea's time t, from tables merged by frequency (SecondOrder.boundary_tables), kept
        per sea (broadcast sums: numpy's complex BLAS took ms a call on a busy machine)."""
        tab = self._tables.get(id(second))
        if tab is None or tab[0] is not second:
            om, Cu, Cw, Ce = second.boundary_tables(0.0, self.zc, self.zf)
            if len(self._tables) > 64:
                self._tables.clear()
            tab = self._tables[id(second)] = (second, om, Cu, Cw, Ce)
        e = np.exp(-1j * tab[1] * t)
        return ((e[:, None] * tab[2]).sum(axis=0).real, (e[:, None] * tab[3]).sum(axis=0).real,
                float(np.sum(e * tab[4]).real))

    def fill(self, model, t: float):
        """Boundary velocities at time t (FlumeModel.step passes the middle of its step)."""
        eta_s = float(_first_column_level(model.C, model.par))
        tw = t + self.t0
        h = self.h
        sea = self.wave.sea_at(tw) if hasattr(self.wave, "sea_at") else self.wave
        second = getattr(sea, "second_order", None)  # None for order 1 and the regular theories
        if second is not None:
            u2, w2, eta2 = self._second_order_at(second, tw)
            eta0 = float(sea.linear_eta(0.0, tw)) + eta2
        else:
            eta0 = self.eta0(t)
        vws = (eta0 + h) / max(eta_s + h, 1e-9)
        aw = self.ramp_factor(t)
        # active absorption: what the first column holds beyond the wave being made travels
        # toward the maker; the boundary yields to it with the velocity -G eta_R over the depth.
        # eta_R compares like with like: the column's level now with the wave being made at the
        # column's centre now (not at x = 0 at the step's middle, whose difference, a phase of
        # k dx/2 + omega dt/2, fed the made wave back with a step-dependent part: docs/waves.md)
        u_abs = 0.0
        if self.absorbing:
            now = model.time
            eta_R = eta_s - self.ramp_factor(now) * float(self.wave.eta(self.x_c - self.x_b, now + self.t0))
            u_abs = -self.gain * eta_R  # a number, or per face (progressive)
        b = self._buf
        b[:] = 0.0
        # every face with water gets u, the partly filled one at the level eta_s (its water's top)
        zs = vws * (np.minimum(self.zc, eta_s) + h) - h
        zs_f = vws * (self.zf + h) - h
        if second is not None:
            # a second-order sea: its linear part at the stretched levels, its bound terms (small:
            # their stretching is of third order) at the faces' fixed levels from tables
            u, _ = sea.linear_velocity(np.zeros_like(zs), zs, tw)
            _, w = sea.linear_velocity(np.zeros_like(zs_f), zs_f, tw)
            u = u + u2 + second.mean_current
            w = w + w2
        else:
            u, _ = self.wave.velocity(np.zeros_like(zs), zs, tw)
            _, w = self.wave.velocity(np.zeros_like(zs_f), zs_f, tw)
        b[0, :-1] = np.where(self.zf[:-1] < eta_s, aw * vws * u + u_abs, 0.0)
        b[1] = np.where(self.zf < eta_s, aw * vws * w, 0.0)
        model.bc.from_numpy(b.astype(runtime.np_real()))


class FlumeModel:
    """The porous-body VOF flume of a case.

    Parameters
    ----------
    options : tisim.flume.options.FlumeOptions

    ``time`` [s] and ``step_count`` are kept on the host in float64; ``dt`` is the step the
    next ``step()`` takes (fixed, or automatic from the flux Courant number).
    """

    kind = "flume"
    variable_dt = True

    def __init__(self, options):
        runtime.ensure_init()
        self.options = o = options
        self.grid = g = Grid.covering(o.x, o.z, o.dx, o.dz)
        nx, nz = g.nx, g.nz
        self.left, self.right = BOUNDARY_CODES[o.left], BOUNDARY_CODES[o.right]
        self.top = B_OPEN if o.top == "open" else B_WALL
        # a GPU backend (or a test forcing its algorithms on the CPU) runs no one-invocation loop
        self.gpu = runtime.parallel_algorithms()
        self.serial = bool(runtime.is_cpu() and not self.gpu and g.cells < SERIAL_BELOW)
        # grid size as compile-time constants on a GPU (constant loop ranges: each loop launches
        # just its threads, not Vulkan's 65536 for a run-time range); 0: one kernel for all grids
        self.dims = (nx, nz) if self.gpu else 0
        self.no_slip = 1 if o.wall_slip == "no_slip" else 0
        self.smagorinsky = o.eddy_viscosity == "smagorinsky"
        # which faces beside a non-liquid cell take the advective form (bit 1: u, bit 2: w)
        self.advective = {"advective_u": 1, "advective": 3, "conservative": 0}[o.surface_momentum]
        f = runtime.np_real()
        nd = lambda dtype, *shape: runtime.ndarray("flume", dtype, shape)  # noqa: E731
        self.C = nd("f", NC, nx, nz)
        self.X = nd("f", NF, nx + 1, nz)
        self.Z = nd("f", NF, nx, nz + 1)
        self.par = nd("f", NPAR)
        rows, size = pressure.level_table(nx, nz)
        self.nlev = len(rows)
        # a GPU runs every level in parallel: a one-thread V-cycle is slow there, and on
        # Vulkan/llvmpipe its loops stop after 65535 iterations in all (the dam break's first
        # solve did not converge; benchmarks/vulkan_repro.py)
        if self.gpu:
            self.npar = self.nlev
        else:
            self.npar = 0 if self.serial else sum(1 for r in rows if r[0] * nz >= PARALLEL_LEVEL)
        self.levels = pressure.LevelTable(tuple(int(v) for v in r) for r in rows)
        self.lv = nd("i", self.nlev, pressure.NLV)
        self.lv.from_numpy(np.asarray(rows, dtype=np.int32))
        self.mg = nd("f", size)
        self.mg.fill(0.0)  # level 0's diagonal couplings (WM, WP) stay zero: assemble writes only CX, CZ
        self.cg = nd("f", 5, nx, nz)
        self.sc = nd("f", 8)
        self.stats = nd("f", 4)
        self.dtinfo = nd("f", 4)
        self._n_arrays = 11
        self.jacobi = o.solver.preconditioner == "jacobi"
        # float32 cannot reach residuals far below its epsilon (1.2e-7 times the rhs norm)
        self.tolerance = max(o.solver.tolerance, 2e-6) if runtime.info().precision == "32" else o.solver.tolerance
        # geometry and initial water (numpy)
        por = build_porosity(g, o)
        self.porosity = por
        F0 = initial_water(g, o)
        F0[por.solid] = 0.0
        lv_cell = por.gv + (1.0 - por.gv) * por.cm
        C = np.zeros((NC, nx, nz), f)
        C[C_F] = F0
        C[C_GV] = por.gv
        C[C_LV] = lv_cell
        C[C_SOLID] = por.solid
        C[C_CM] = por.cm
        X = np.zeros((NF, nx + 1, nz), f)
        Z = np.zeros((NF, nx, nz + 1), f)
        Px, Pz = moving_porosity.face_fields(por.gv, por.gx, por.gz, por.cm, por.r1x, por.r2x, por.r1z, por.r2z)
        for m, channel in enumerate(moving_porosity.FACE_CHANNELS):
            X[channel], Z[channel] = Px[m], Pz[m]
        self.C.from_numpy(C)
        self.X.from_numpy(X)
        self.Z.from_numpy(Z)
        par = np.zeros(NPAR)
        par[[P_RHO, P_NU, P_G, P_ALPHA, P_DX, P_DZ, P_X0, P_Z0, P_INFLOW_U, P_INFLOW_TOP, P_THETA_MIN,
             P_NUT_CS, P_VOF_TVD, P_VOF_REDIST]] = [
                 o.density, o.viscosity, o.gravity, o.blend(), g.dx, g.dz, g.x0, g.z0, o.inflow_velocity,
                 o.inflow_top, THETA_MIN, o.smagorinsky_constant, 0.0 if o.vof_parallel_flux == "upwind" else 1.0,
                 1.0 if o.vof_redistribute else 0.0]
        self.par.from_numpy(par.astype(f))
        self.stats.from_numpy(np.zeros(4, f))
        self.time = 0.0
        self.step_count = 0
        self.fixed_dt = o.time.dt > 0
        self.dt = o.time.dt if self.fixed_dt else o.time.dt_initial
        self.last_dt = self.dt
        self.last_dt_u = 0.0  # the velocities' last step (momentum_step): Adams-Bashforth's step ratio
        self.adams_bashforth = o.momentum_time == "adams_bashforth"
        # Fromm's slope is compile-time (vof.advect), so the default kernel stays as it was; the
        # second-order parallel flux itself (van Leer or Fromm) is par[P_VOF_TVD] = 1
        self.fromm = o.vof_parallel_flux == "fromm"
        self.iterations = 0
        self.residual = 0.0
        self.total_iterations = 0
        self.volume0 = float(np.sum(F0 * por.gv) * g.dx * g.dz)
        self._dtinfo = np.zeros(4)
        self.bc = nd("f", 4, nz + 1)
        self._n_arrays += 1
        self.wave_maker = WaveMaker(o, g) if o.waves is not None else None
        # wave-theory validity warnings, written into the results by the run
        self.warnings = list(getattr(self.wave_maker.wave, "validity_warnings", [])) if self.wave_maker else []
        damp = np.zeros((nx, nz))
        if o.damping is not None:
            d = o.damping
            h = d.depth if d.depth > 0 else o.wave_depth()
            s_ = np.clip((g.xc() - d.x_start) / d.width, 0.0, None)
            prof = np.where(s_ <= 1.0, s_ ** d.degree, 1.0)
            damp[:] = (d.theta * (d.degree + 1) * np.sqrt(o.gravity / h) * prof * (g.xc() >= d.x_start))[:, None]
        C = self.C.to_numpy()
        C[C_DAMP] = damp
        self.C.from_numpy(C)
        if o.right == "sommerfeld":
            from .waves import linear_wavenumber

            k = linear_wavenumber(o.waves.period, o.wave_depth(), o.gravity)
            p = self.par.to_numpy()
            p[P_SOMMERFELD_C] = 2 * math.pi / k / o.waves.period
            self.par.from_numpy(p)
        self.Pc = self.Px = self.Pz = None  # pending porosity (set_porous_fields), allocated on first use
        self.S = None                        # face forces of the next step (set_face_forces), allocated on first use
        self._open_faces = None              # (x, z) faces open next step (face_force_applied), read once
        self.source_pending = False
        self._windows = {}  # window_fields' buffers by width
        self.porosity_pending = False
        from .probes import Probes

        self.probes = Probes(o)
        self._n_arrays += 2

    # ------------------------------------------------------------------ forces from outside
    def set_face_forces(self, fx, fz):
        """Forces on the water [N per metre width] of each x-face [nx+1, nz] and z-face [nx, nz+1]
        (positive along +x, +z), held over the next ``step()`` only: the momentum predictor adds
        them where the face has its momentum equation (a face touching a liquid cell, not closed),
        ``lambda u~ = lambda u + dt_u (... + f / (rho dx dz)) - dt_u R u~`` with dt_u =
        ``momentum_step(dt)``: the impulse the water gets is f dt_u.  Elsewhere they are
        dropped (``face_force_applied`` says where they are kept)."""
        g = self.grid
        fx, fz = np.asarray(fx, float), np.asarray(fz, float)
        if fx.shape != (g.nx + 1, g.nz) or fz.shape != (g.nx, g.nz + 1):
            raise ValueError(f"set_face_forces: fx {fx.shape}, fz {fz.shape}; expected {(g.nx + 1, g.nz)}, "
                             f"{(g.nx, g.nz + 1)} (the flume grid)")
        if not (np.all(np.isfinite(fx)) and np.all(np.isfinite(fz))):
            raise ValueError("set_face_forces: a force is NaN or Inf")
        if self.S is None:
            self.S = runtime.ndarray("flume", "f", (2, g.nx + 1, g.nz + 1))
            self._n_arrays += 1
        S = np.zeros((2, g.nx + 1, g.nz + 1))
        scale = 1.0 / (self.options.density * g.dx * g.dz)
        S[0, :, : g.nz] = fx * scale
        S[1, : g.nx, :] = fz * scale
        self.S.from_numpy(S.astype(runtime.np_real()))
        self.source_pending = True

    def face_force_applied(self, F=None, i0: int = 0):
        """(x-faces, z-faces) boolean masks of the faces whose force the next step keeps: interior,
        open (F_G > 0) and beside a cell with F >= 1/2, as the predictor tests (momentum.py).
        ``F``: the cells' fill fraction [n, nz] of columns i0 .. i0 + n - 1 as the caller already
        read it (``window_fields``), to spare reading the grid; the masks are then False outside
        the faces between those cells.  The open faces are kept on the host (the static geometry's,
        or the last ``set_porous_fields``'), not read each call."""
        g = self.grid
        if self._open_faces is None:
            self._open_faces = (self.X.to_numpy()[F_G] > 0.0, self.Z.to_numpy()[F_G] > 0.0)
        ox, oz = self._open_faces
        if F is None:
            F, i0 = self.C.to_numpy()[C_F], 0
        wet = np.asarray(F) >= 0.5
        n = wet.shape[0]
        mx = np.zeros((g.nx + 1, g.nz), bool)
        mz = np.zeros((g.nx, g.nz + 1), bool)
        mx[i0 + 1: i0 + n] = ox[i0 + 1: i0 + n] & (wet[:-1] | wet[1:])
        mz[i0: i0 + n, 1:-1] = oz[i0: i0 + n, 1:-1] & (wet[:, :-1] | wet[:, 1:])
        return mx, mz

    # ------------------------------------------------------------------ moving porosity
    def set_porous_fields(self, gv, gx, gz, cm, r1x, r2x, r1z, r2z, at_once: bool = False):
        """The porosity the flume reaches at the end of its next step (a porous body that moves:
        the stones of the concurrent coupler; ``moving_porosity.py`` gives the equations).

        gv, cm [nx, nz]: cell porosity gamma_v (0 < gv <= 1) and inertia coefficient C_M;
        gx, r1x, r2x [nx+1, nz] and gz, r1z, r2z [nx, nz+1]: face permeability (0..1) and the
        resistance R = r1 u + r2 |V| u [1/s, 1/m].  The obstacles stay: their cells and the faces
        they close keep the static geometry's values, and gamma_v is floored at 1e-4 as there.
        The next ``step()`` takes the faces' values for its whole step and the change of gamma_v
        in its continuity and VOF equations; water volume is conserved through it.  With
        ``at_once`` the porosity is the flume's now, with no water moved (F, the filled fraction
        of the pores, is kept; the volume budget starts again from the water it then holds)."""
        from .geometry import POROSITY_FLOOR

        g, por = self.grid, self.porosity
        shapes = dict(gv=(g.nx, g.nz), cm=(g.nx, g.nz), gx=(g.nx + 1, g.nz), r1x=(g.nx + 1, g.nz),
                      r2x=(g.nx + 1, g.nz), gz=(g.nx, g.nz + 1), r1z=(g.nx, g.nz + 1), r2z=(g.nx, g.nz + 1))
        given = dict(gv=gv, gx=gx, gz=gz, cm=cm, r1x=r1x, r2x=r2x, r1z=r1z, r2z=r2z)
        a = {}
        for name, shape in shapes.items():
            v = np.asarray(given[name], float)
            if v.shape != shape:
                raise ValueError(f"set_porous_fields: {name} has shape {v.shape}; expected {shape} (the flume grid)")
            if not np.all(np.isfinite(v)):
                raise ValueError(f"set_porous_fields: {name} holds a NaN or Inf")
            a[name] = v
        for name, lo, hi in (("gv", 0.0, 1.0), ("gx", 0.0, 1.0), ("gz", 0.0, 1.0)):
            bad = (a[name] < lo) | (a[name] > hi) | ((a[name] <= 0.0) if name == "gv" else False)
            if bad.any():
                idx = tuple(int(j) for j in np.argwhere(bad)[0])
                raise ValueError(f"set_porous_fields: {name}{list(idx)} = {a[name][idx]:g}; expected "
                                 f"{'0 < gv <= 1' if name == 'gv' else '0 <= ' + name + ' <= 1'}")
        for name in ("r1x", "r2x", "r1z", "r2z"):
            if (a[name] < 0.0).any():
                raise ValueError(f"set_porous_fields: {name} has a negative resistance ({a[name].min():g})")
        gv_new = np.where(por.solid, por.gv, np.maximum(a["gv"], POROSITY_FLOOR))
        gx_new = np.where(por.gx > 0.0, a["gx"], 0.0)
        gz_new = np.where(por.gz > 0.0, a["gz"], 0.0)
        self._open_faces = (gx_new > 0.0, gz_new > 0.0)   # F_G of the next step (and on)
        Px, Pz = moving_porosity.face_fields(gv_new, gx_new, gz_new, a["cm"], a["r1x"], a["r2x"], a["r1z"], a["r2z"])
        f = runtime.np_real()
        if at_once:
            C, X, Z = self.C.to_numpy(), self.X.to_numpy(), self.Z.to_numpy()
            C[C_GV], C[C_CM] = gv_new, a["cm"]
            C[C_LV] = gv_new + (1.0 - gv_new) * a["cm"]
            for m, channel in enumerate(moving_porosity.FACE_CHANNELS):
                X[channel], Z[channel] = Px[m], Pz[m]
            self.C.from_numpy(C.astype(f))
            self.X.from_numpy(X.astype(f))
            self.Z.from_numpy(Z.astype(f))
            self.volume0 = float(np.sum(C[C_F] * gv_new) * g.dx * g.dz)
            st = np.zeros(4)
            st[vof.S_VOLUME] = self.volume0
            self.stats.from_numpy(st.astype(f))
            self.porosity_pending = False
            return
        if self.Pc is None:
            nd = lambda *shape: runtime.ndarray("flume", "f", shape)  # noqa: E731
            self.Pc, self.Px, self.Pz = nd(1, g.nx, g.nz), nd(*Px.shape), nd(*Pz.shape)
            self._n_arrays += 3
        self.Pc.from_numpy(gv_new[None].astype(f))
        self.Px.from_numpy(Px.astype(f))
        self.Pz.from_numpy(Pz.astype(f))
        self.porosity_pending = True

    # ------------------------------------------------------------------ stepping
    def critical_dt(self) -> float:
        """The automatic step the flow allows now (flux Courant number 1 x safety, viscous limit) [s]."""
        vof.stable_dt(self.C, self.X, self.Z, self.par, self.dtinfo, self.serial, self.gpu,
                      self.dims)
        self._dtinfo = self.dtinfo.to_numpy().astype(float)
        return min(self._dtinfo[0], self._dtinfo[1])

    def momentum_step(self, dt: float) -> float:
        """The interval [s] the velocities advance over in a step of ``dt``: (last dt + dt) / 2,
        dt / 2 in the first step.

        The velocities live at the steps' middles and the surface (F) at their ends: the wave
        maker's velocity is the one at t + dt/2, and the VOF step moves F over dt with the new
        velocities.  The velocities' own step is then the time between two middles, (dt_n-1 +
        dt_n) / 2: the variable-step leapfrog (Stormer-Verlet) in time.  With dt for both, the
        scheme is a symplectic Euler step whose length the Courant limit sets from the state; a
        standing wave then swings the step at twice its frequency and lost 48 % of its height in
        20 periods (docs/flume.md, 52 % kept; 93 % with this step).  At a fixed step the two are
        the same after the first step, which takes the velocities from the start (t = 0, where
        the initial state gives them) to the first middle, dt/2."""
        return 0.5 * (self.last_dt + dt) if self.step_count > 0 else 0.5 * dt

    def step(self, dt: float | None = None):
        """One SMAC step of ``dt`` [s] (default: the model's current step): the momentum
        predictor, pressure solve and correction over ``momentum_step(dt)``, the VOF over dt."""
        dt = float(self.dt if dt is None else dt)
        s = self.serial
        L, R, T = self.left, self.right, self.top
        if self.wave_maker is not None:
            # the boundary velocity at the step's middle: the water it lets in over the step is then the
            # time-centred q(t + dt/2) dt (at t + dt the height one cell from the maker fell with the
            # step, -0.8 % at dt = 0.1 s on the 2 m grid; at the middle -0.2 %)
            self.wave_maker.fill(self, self.time + 0.5 * dt)
        moving = self.porosity_pending
        if moving:
            moving_porosity.apply_faces(self.X, self.Z, self.Px, self.Pz, s, self.dims)
        source = self.source_pending
        dt_u = self.momentum_step(dt)
        ab = 0.5 * dt_u / self.last_dt_u if self.adams_bashforth and self.step_count > 0 and self.last_dt_u > 0 else 0.0
        momentum.predictor(self.C, self.X, self.Z, self.par, self.bc, self.S if source else self.X, dt_u, ab, self.no_slip,
                           L, R, T, self.smagorinsky, self.advective, source, s, self.dims)
        self.source_pending = False
        pressure.assemble(self.C, self.X, self.Z, self.par, self.mg, self.lv, dt_u, L, R, T, s, self.dims)
        if moving:
            moving_porosity.continuity_source(self.C, self.Pc, self.par, dt, s, self.dims)
        if not self.jacobi:
            if self.gpu:
                for lev in range(self.nlev - 1):
                    pressure.coarsen_gpu(self.mg, self.lv, lev, self.grid.nz, self.grid.nx)
                for lev in range(self.nlev):
                    pressure.factor_gpu(self.mg, self.lv, lev, self.grid.nz, self.grid.nx)
            elif self.npar > 0:
                pressure.build_levels_parallel(self.mg, self.lv, self.grid.nz, self.nlev, self.npar)
            else:
                pressure.build_levels(self.mg, self.lv, self.grid.nz, self.nlev)
        self._solve(dt_u)
        momentum.correct(self.C, self.X, self.Z, self.par, dt_u, L, R, T, s, self.dims)
        momentum.extend(self.X, self.Z, self.gpu, self.dims)
        vof.advect(self.C, self.X, self.Z, self.par, self.stats, self.Pc if moving else self.C, dt, L, R, T, s,
                   self.dims, moving, self.fromm)
        self.porosity_pending = False
        self.time += dt
        self.step_count += 1
        self.last_dt = dt
        self.last_dt_u = dt_u
        self._next_dt(dt)

    def _solve(self, dt):
        o = self.options.solver
        s = self.serial
        pressure.set_guess(self.C, self.cg, self.par, dt, s, self.dims)
        if s:
            it = pressure.pcg_solve_serial(self.C, self.mg, self.lv, self.cg, self.sc, self.nlev,
                                           self.tolerance ** 2, o.max_iterations, self.jacobi)
            sc = self.sc.to_numpy()
            rr, bb = float(sc[3]), float(sc[4])
            if bb > 0.0 and (not rr <= self.tolerance ** 2 * bb):
                raise self._not_converged(it, rr, bb)
            bb = bb if bb > 0 else 0.0
        else:
            it, rr, bb = self._solve_parallel(dt, o)
        self.iterations = it
        self.total_iterations += it
        self.residual = math.sqrt(rr / bb) if bb > 0 else 0.0
        pressure.pcg_finish(self.C, self.cg, self.par, dt, s, self.dims)

    def _solve_parallel(self, dt, o):
        s = self.serial
        bb = pressure.pcg_start(self.C, self.mg, self.lv, self.cg, self.sc, s, self.dims)
        it, rr = 0, 0.0
        if bb > 0.0:
            tol2 = (self.tolerance ** 2) * bb
            nz = self.grid.nz
            while True:
                pressure.precondition_in(self.mg, self.lv, self.cg, self.jacobi, s, self.dims)
                if not self.jacobi:
                    if self.gpu:
                        pressure.vcycle_gpu(self.mg, self.levels, nz, self.nlev)
                    elif self.npar > 0:
                        pressure.vcycle_parallel(self.mg, self.lv, nz, self.nlev, self.npar)
                    else:
                        pressure.vcycle_serial(self.mg, self.lv, nz, self.nlev)
                pressure.pcg_direction(self.mg, self.lv, self.cg, self.sc, 1 if it == 0 else 0, self.jacobi, s,
                                       self.dims)
                rr = pressure.pcg_step(self.mg, self.lv, self.cg, self.sc, s, self.dims)
                it += 1
                if rr <= tol2:
                    break
                if it >= o.max_iterations or not math.isfinite(rr):
                    raise self._not_converged(it, rr, bb)
        return it, rr, bb

    def _not_converged(self, it, rr, bb) -> "FlumeError":
        o = self.options.solver
        rel = math.sqrt(rr / bb) if math.isfinite(rr) else rr
        return FlumeError(f"pressure solve did not converge at t = {self.time:.6g} s (step {self.step_count}): "
                          f"relative residual {rel:.3g} after {it} iterations (flume.solver.tolerance = "
                          f"{self.tolerance:g}, max_iterations = {o.max_iterations})")

    def _next_dt(self, dt):
        t = self.options.time
        limit = self.critical_dt()  # also refreshes max speed and the NaN check
        courant = dt / self._dtinfo[0] if self._dtinfo[0] < 1e29 else 0.0
        self.courant = courant
        if self.fixed_dt:
            if courant > 1.0:
                raise FlumeError(
                    f"flume.time.dt = {t.dt:g} s is above the stability limit: the flux Courant number reached "
                    f"{courant:.3g} > 1 at t = {self.time:.6g} s (step {self.step_count}); use dt <= "
                    f"{self._dtinfo[0]:.3g} s or the automatic step (dt = 0)")
            return
        # growth is limited against the last automatic step, not a step shortened to hit an output
        new = min(t.safety * limit, t.growth * self.dt, t.dt_max)
        if new < t.dt_min:
            raise FlumeError(f"automatic time step {new:.3g} s fell below flume.time.dt_min = {t.dt_min:g} s at "
                             f"t = {self.time:.6g} s (step {self.step_count}): max speed {self._dtinfo[2]:.3g} m/s")
        self.dt = new

    def advance(self, n_steps: int, dt: float | None = None):
        for _ in range(int(n_steps)):
            self.step(dt)

    # ------------------------------------------------------------------ reading
    def fields(self) -> dict:
        """F, p [nx, nz]; u [nx+1, nz]; w [nx, nz+1]; liquid and solid masks; porosity gamma_v (numpy, SI)."""
        C = self.C.to_numpy()
        X = self.X.to_numpy()
        Z = self.Z.to_numpy()
        return dict(F=C[C_F].astype(float), p=C[C_P].astype(float), u=X[F_U].astype(float),
                    w=Z[F_U].astype(float), liquid=C[C_LIQ] > 0.5, solid=C[C_SOLID] > 0.5,
                    gv=C[C_GV].astype(float))

    def window_fields(self, i0: int, n: int) -> dict:
        """What :meth:`fields` gives for the columns i0 .. i0 + n - 1 only (u [n+1, nz], w [n, nz+1],
        F, solid [n, nz]), through one small transfer: the concurrent coupler reads its window
        every step, and ``fields()`` copies the whole grid's 40 channels (~30 ms a step at the paper's grid)."""
        g = self.grid
        if not (0 <= i0 and n >= 1 and i0 + n <= g.nx):
            raise ValueError(f"window_fields: columns {i0} .. {i0 + n - 1}; the flume has 0 .. {g.nx - 1}")
        buf = self._windows.get(n)
        if buf is None:
            buf = self._windows[n] = runtime.ndarray("flume", "f", (4, n + 1, g.nz + 1))
            self._n_arrays += 1
        _window(self.C, self.X, self.Z, buf, int(i0))
        a = buf.to_numpy().astype(float)
        return dict(u=a[0, :, :-1], w=a[1, :-1, :], F=a[2, :-1, :-1], solid=a[3, :-1, :-1] > 0.5)

    def volume(self) -> float:
        """Water volume sum F gamma_v dx dz [m^3 per m]."""
        return float(self.stats.to_numpy()[vof.S_VOLUME]) if self.step_count else self.volume0

    def diagnostics(self) -> dict:
        st = self.stats.to_numpy().astype(float)
        vol = st[vof.S_VOLUME] if self.step_count else self.volume0
        expected = self.volume0 + st[vof.S_BOUNDARY_IN]
        return dict(time=self.time, dt=self.last_dt, volume=vol, volume0=self.volume0,
                    boundary_inflow=st[vof.S_BOUNDARY_IN], cut_loss=st[vof.S_CUT_LOSS], cut_gain=st[vof.S_CUT_GAIN],
                    volume_error=(vol - expected) / self.volume0 if self.volume0 > 0 else 0.0,
                    max_speed=float(self._dtinfo[2]), courant=getattr(self, "courant", 0.0),
                    iterations=self.iterations, residual=self.residual, bad_cell=int(self._dtinfo[3]))

    def check(self, guards) -> dict:
        """Diagnostics; raises :class:`FlumeError` saying where and when if something went wrong."""
        d = self.diagnostics()
        where = f"at t = {self.time:.6g} s (step {self.step_count})"
        if d["bad_cell"] >= 0:
            i, k = divmod(d["bad_cell"], self.grid.nz)
            raise FlumeError(f"NaN or Inf in the flume at cell ({i}, {k}) = "
                             f"({self.grid.xc()[i]:.4g}, {self.grid.zc()[k]:.4g}) m {where}")
        if abs(d["volume_error"]) > self.options.max_volume_drift:
            raise FlumeError(f"water volume drifted by {100 * d['volume_error']:.3g} % {where} (beyond "
                             f"flume.max_volume_drift = {self.options.max_volume_drift:g}): cut {d['cut_loss']:.3g} m^2, "
                             f"added {d['cut_gain']:.3g} m^2")
        if d["max_speed"] > guards.max_speed:
            hint = ""
            if not self.fixed_dt and self.options.time.safety > 0.2:
                hint = (f"; a smaller step than flume.time.safety = {self.options.time.safety:g} may hold it: "
                        "try 0.2 (docs/waves.md)")
            raise FlumeError(f"runaway flow: speed {d['max_speed']:.4g} m/s {where}, {self._fastest_face()}, above "
                             f"guards.max_speed = {guards.max_speed:g} m/s{hint}")
        return d

    def _fastest_face(self) -> str:
        """Where the fastest face velocity is (for the runaway message): 'u = ... m/s at the x-face
        (x, z) m' (numpy; only when a guard fails)."""
        f, g = self.fields(), self.grid
        iu = np.unravel_index(np.argmax(np.abs(f["u"])), f["u"].shape)
        iw = np.unravel_index(np.argmax(np.abs(f["w"])), f["w"].shape)
        if abs(f["u"][iu]) >= abs(f["w"][iw]):
            return f"u = {f['u'][iu]:.4g} m/s at the x-face ({g.xf()[iu[0]]:.4g}, {g.zc()[iu[1]]:.4g}) m"
        return f"w = {f['w'][iw]:.4g} m/s at the z-face ({g.xc()[iw[0]]:.4g}, {g.zf()[iw[1]]:.4g}) m"

    # ------------------------------------------------------------------ checkpoint
    def state_dict(self) -> dict:
        arrays = dict(C=self.C.to_numpy(), X=self.X.to_numpy(), Z=self.Z.to_numpy(), stats=self.stats.to_numpy())
        if self.porosity_pending:  # a porosity given for the next step (set_porous_fields)
            arrays.update(Pc=self.Pc.to_numpy(), Px=self.Px.to_numpy(), Pz=self.Pz.to_numpy())
        scalars = dict(time=self.time, step_count=self.step_count, dt=self.dt, last_dt=self.last_dt, last_dt_u=self.last_dt_u,
                       total_iterations=self.total_iterations, volume0=self.volume0)
        return dict(arrays=arrays, scalars=scalars, rng=None)

    def load_state_dict(self, sd: dict):
        a, s = sd["arrays"], sd["scalars"]
        for name in ("C", "X", "Z", "stats"):
            v = np.asarray(a[name])
            if name in ("X", "Z") and v.shape[0] == NF - 1:  # written before the Adams-Bashforth channel
                v = np.concatenate([v, np.full((1,) + v.shape[1:], NO_HISTORY, v.dtype)])
            getattr(self, name).from_numpy(v)
        self._open_faces = None
        self.porosity_pending = "Pc" in a
        if self.porosity_pending:
            if self.Pc is None:
                nd = lambda v: runtime.ndarray("flume", "f", np.shape(v))  # noqa: E731
                self.Pc, self.Px, self.Pz = nd(a["Pc"]), nd(a["Px"]), nd(a["Pz"])
                self._n_arrays += 3
            for name in ("Pc", "Px", "Pz"):
                getattr(self, name).from_numpy(np.asarray(a[name]))
        self.time, self.step_count = float(s["time"]), int(s["step_count"])
        self.dt, self.last_dt = float(s["dt"]), float(s["last_dt"])
        self.last_dt_u = float(s.get("last_dt_u", 0.0))  # 0: an older checkpoint, Euler for one step
        self.total_iterations, self.volume0 = int(s["total_iterations"]), float(s["volume0"])
        self.critical_dt()

    def continue_from(self, other: "FlumeModel"):
        """Take the water (F, p, u, w, liquid flags) and the clock of ``other``, a flume on the same
        grid whose porous zones differ (the coupler's next stage: the waves are already there).
        The water volume is re-based on this flume's porosity: where rubble came or went, the
        same F holds a different volume, so the volume budget starts again here."""
        g, h = self.grid, other.grid
        if (g.nx, g.nz, g.dx, g.dz, g.x0, g.z0) != (h.nx, h.nz, h.dx, h.dz, h.x0, h.z0):
            raise ValueError("continue_from: the flumes' grids differ")
        C, Co = self.C.to_numpy(), other.C.to_numpy()
        X, Xo = self.X.to_numpy(), other.X.to_numpy()
        Z, Zo = self.Z.to_numpy(), other.Z.to_numpy()
        free = C[C_SOLID] < 0.5
        C[C_F] = np.where(free, Co[C_F], 0.0)
        C[C_P] = Co[C_P]
        C[C_LIQ] = np.where(free, Co[C_LIQ], 0.0)
        X[F_U] = np.where(X[F_G] > 0.0, Xo[F_U], 0.0)
        Z[F_U] = np.where(Z[F_G] > 0.0, Zo[F_U], 0.0)
        X[F_ADV], Z[F_ADV] = Xo[F_ADV], Zo[F_ADV]  # the advection's history goes on with the water
        self.C.from_numpy(C)
        self.X.from_numpy(X)
        self.Z.from_numpy(Z)
        self.volume0 = float(np.sum(C[C_F] * C[C_GV]) * g.dx * g.dz)
        st = np.zeros(4)
        st[vof.S_VOLUME] = self.volume0
        self.stats.from_numpy(st.astype(runtime.np_real()))
        self.time, self.step_count = other.time, other.step_count
        self.dt, self.last_dt, self.last_dt_u = other.dt, other.last_dt, other.last_dt_u

    def hot_start(self, x_end: float | None = None) -> float:
        """Start from the wave maker's incident wave instead of still water (issue 13).

        At t = 0 the flume holds the wave the maker's theory gives at the phase it starts with
        (eta, u, w of the maker's own wave at x - x0, the maker's phase offset: with
        ``waves.drive_gain`` the driven sea, as the boundary makes it), from the maker up to
        ``x_end`` [m] (default and at most: the first column where the still water meets an
        obstacle or a porous zone, e.g. the foot of a slope: the theory is that of the maker's
        depth), faded out over the last wavelength before it by a cosine taper; the maker's ramp
        is skipped.  The water volume budget starts from the new water.  Returns the x_end used."""
        if self.wave_maker is None:
            raise ValueError("hot_start needs a wave maker ([flume.waves])")
        if self.step_count or self.time:
            raise ValueError("hot_start is for a flume at t = 0")
        o, g, wm = self.options, self.grid, self.wave_maker
        if o.water.level is None:
            raise ValueError("hot_start needs a still water level (flume.water.level)")
        level, wave, por = o.water.level, wm.wave, self.porosity
        xc, zc, xf, zf = g.xc(), g.zc(), g.xf(), g.zf()
        blocked = (por.solid | (por.gv < 1.0 - 1e-9)) & (zc[None, :] < level)
        cols = np.nonzero(blocked.any(axis=1))[0]
        x_free = float(xf[cols[0]]) if len(cols) else g.x1
        x_end = x_free if x_end is None else min(float(x_end), x_free)
        L = wave.wavelength

        def taper(x):  # 1 up to x_end - L, cosine down to 0 at x_end
            r = np.clip((np.asarray(x, float) - (x_end - L)) / L, 0.0, 1.0)
            return 0.5 * (1.0 + np.cos(np.pi * r))

        t = wm.t0  # the maker's phase at t = 0
        eta_c = taper(xc) * wave.eta(xc - wm.x_b, t)
        eta_f = taper(xf) * wave.eta(xf - wm.x_b, t)
        C, X, Z = self.C.to_numpy(), self.X.to_numpy(), self.Z.to_numpy()
        hot = (taper(xc) > 0.0)[:, None] & (C[C_SOLID] < 0.5)
        F = np.clip((level + eta_c[:, None] - zf[None, :-1]) / g.dz, 0.0, 1.0)
        C[C_F] = np.where(hot, F, C[C_F])
        u, _ = wave.velocity((xf - wm.x_b)[:, None], zc[None, :], t)
        wet_u = zc[None, :] < level + eta_f[:, None]
        X[F_U] = np.where((taper(xf)[:, None] > 0.0) & (X[F_G] > 0.0), taper(xf)[:, None] * u * wet_u, X[F_U])
        _, w = wave.velocity((xc - wm.x_b)[:, None], zf[None, :], t)
        wet_w = zf[None, :] < level + eta_c[:, None]
        Z[F_U] = np.where((taper(xc)[:, None] > 0.0) & (Z[F_G] > 0.0), taper(xc)[:, None] * w * wet_w, Z[F_U])
        self.C.from_numpy(C.astype(C.dtype))
        self.X.from_numpy(X.astype(X.dtype))
        self.Z.from_numpy(Z.astype(Z.dtype))
        self.volume0 = float(np.sum(C[C_F] * C[C_GV]) * g.dx * g.dz)
        wm.ramp = 0.0
        self.hot_started_to = x_end
        return x_end

    def warmup(self):
        """Compile every kernel of a step without changing the state (a step, then undo)."""
        sd = self.state_dict()
        self.step()
        self.load_state_dict(sd)

    def describe(self) -> str:
        g = self.grid
        mode = "fixed" if self.fixed_dt else "automatic"
        return (f"flume {g.nx} x {g.nz} cells ({g.dx:g} x {g.dz:g} m), {mode} step {self.dt:.4g} s, "
                f"{'1 thread' if self.serial else 'parallel'}, {self.nlev} multigrid levels")

    def release(self):
        runtime.release_ndarrays("flume", self._n_arrays)
