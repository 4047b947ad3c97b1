"""The stones' own solid fractions on the flume grid (issue 14, part 1): the area of the discs in
every cell and the length of every face that the discs cover, exact for discs, and optionally
smoothed over a length (a stone diameter) so that a field sampled by the flume does not change
by a cell's worth when a stone crosses a face.

Exact areas.  For a disc of radius r centred at the origin, the area of its part with
u <= X and v <= Z is

    W(X, Z) = S(X') + pi r^2 / 4
              + sgn(Z) [S(min(X', -a)) + pi r^2 / 4 + S(max(X', a)) - S(a)]
              + Z (clamp(X', -a, a) + a),

with X' = clamp(X, -r, r), a = sqrt(max(r^2 - Z^2, 0)) and S(u) = (u sqrt(r^2 - u^2)
+ r^2 asin(u / r)) / 2 the integral of the half chord sqrt(r^2 - t^2) from 0 to u.  (The
chord's length below Z at abscissa u is clamp(Z, -s, s) + s, s = sqrt(r^2 - u^2); it is
Z + s for |u| <= a and 2s or 0 outside, as Z > 0 or Z < 0.)  A cell [x0, x1] x [z0, z1] holds
W(x1, z1) - W(x0, z1) - W(x1, z0) + W(x0, z0) of it.  A face at x = X covers the chord
[z_c - s, z_c + s] intersected with the face; a face at z = Z the same with x and z swapped.

Sums.  The stones are binned by counting sort (the stone model's :mod:`spatial_hash`, bins of a
stone diameter over the flume) and every cell and face gathers the discs of the bins it
overlaps, in bin and stone order: no atomics, the same sums on every backend and every run.
The gather runs on the cells the discs reach, the smoothing on those widened by a cell per
diffusion step, all in one kernel launch.  Overlapping discs are counted twice (the stone
model's overlaps are ~1e-3 of a diameter).

Clumps (issue 17).  The discs of a rigid clump overlap by design (a third of a disc and more),
so each disc's area and covers are weighted by w_k = a_k / (pi r_k^2), its share a_k of the
union's area (tisim/dem/clumps.py area_shares): the weighted areas of a clump add up to its
union's area exactly (where no three discs meet), and the covers of a face by the clump to
within the lens's part of it; where the clump straddles a cell boundary the area is put on
each side by its discs' weighted areas, a local error that the smoothing over half a stone
diameter spreads over the neighbouring cells (the total is kept).

Smoothing.  Explicit conservative diffusion of each field (cells, x-faces, z-faces on their
own lattices, no flux through the array's ends) for a time tau = sigma^2 / 2, which spreads a
point into a Gaussian of standard deviation sigma per direction; the sum over the array is kept
to round-off.
"""

import math

import numpy as np
import taichi as ti

from .. import runtime
from ..dem import spatial_hash as sh
from ..grid import Grid

ND = ti.types.ndarray()
P_X0, P_Z0, P_DX, P_DZ, P_RMAX = 0, 1, 2, 3, 4
NPAR = 28  # the hash grid's slots are spatial_hash.H_* (23-27)


@ti.func
def _half_chord_integral(u, r):
    """S(u) = integral of sqrt(r^2 - t^2) from 0 to u, for |u| <= r."""
    return 0.5 * (u * ti.sqrt(ti.max(r * r - u * u, 0.0)) + r * r * ti.asin(ti.math.clamp(u / r, -1.0, 1.0)))


@ti.func
def _corner_area(X, Z, r):
    """W(X, Z): area of the disc of radius r at the origin with u <= X and v <= Z."""
    xp = ti.math.clamp(X, -r, r)
    a = ti.sqrt(ti.max(r * r - Z * Z, 0.0))
    quarter = 0.25 * math.pi * r * r
    sgn = 1.0 if Z > 0.0 else (-1.0 if Z < 0.0 else 0.0)
    side = (_half_chord_integral(ti.min(xp, -a), r) + quarter + _half_chord_integral(ti.max(xp, a), r)
            - _half_chord_integral(a, r))
    return _half_chord_integral(xp, r) + quarter + sgn * side + Z * (ti.math.clamp(xp, -a, a) + a)


@ti.func
def disc_rectangle_area(cx, cz, r, x0, x1, z0, z1):
    """Area of the disc (cx, cz, r) inside the rectangle [x0, x1] x [z0, z1] [m^2]."""
    area = 0.0
    if x0 < cx + r and x1 > cx - r and z0 < cz + r and z1 > cz - r:
        ax0, ax1, az0, az1 = x0 - cx, x1 - cx, z0 - cz, z1 - cz
        area = (_corner_area(ax1, az1, r) - _corner_area(ax0, az1, r) - _corner_area(ax1, az0, r)
                + _corner_area(ax0, az0, r))
    return ti.max(area, 0.0)


@ti.func
def disc_segment_cover(c_along, c_across, r, line, lo, hi):
    """Length of the segment [lo, hi] of the line {across = line} inside the disc whose centre is
    at (c_along, c_across) [m]."""
    d = line - c_across
    s2 = r * r - d * d
    out = 0.0
    if s2 > 0.0:
        s = ti.sqrt(s2)
        out = ti.max(ti.min(hi, c_along + s) - ti.max(lo, c_along - s), 0.0)
    return out


@ti.func
def _bins(par: ti.template(), x0, x1, z0, z1):
    """The hash bins a box [x0, x1] x [z0, z1] widened by the largest radius overlaps."""
    r = par[P_RMAX]
    ia, ka = sh.cell_coords(par, ti.Vector([x0 - r, z0 - r]))
    ib, kb = sh.cell_coords(par, ti.Vector([x1 + r, z1 + r]))
    return ia, ib, ka, kb, ti.cast(par[sh.H_NCX], ti.i32)


@ti.func
def _gather(st: ti.template(), rad: ti.template(), wt: ti.template(), par: ti.template(), cells: ti.template(),
            items: ti.template(), xa, xb, za, zb, kind: ti.template()):
    """Sum over the discs of the bins near [xa, xb] x [za, zb] of (kind 0) their area inside it,
    (1) their cover of the x-face segment x = xa, za <= z <= zb, (2) of the z-face segment z = za,
    each times the disc's weight wt (1 for a disc alone; a clump's disc its area share / pi r^2)."""
    ia, ib, ka, kb, ncx = _bins(par, xa, xb, za, zb)
    s = 0.0
    for bz in range(ka, kb + 1):
        for bx in range(ia, ib + 1):
            c = bx + bz * ncx
            for q in range(cells[1, c], cells[1, c + 1]):
                j = items[0, q]
                if ti.static(kind == 0):
                    s += wt[j] * disc_rectangle_area(st[j][0], st[j][1], rad[j], xa, xb, za, zb)
                elif ti.static(kind == 1):
                    s += wt[j] * disc_segment_cover(st[j][1], st[j][0], rad[j], xa, za, zb)
                else:
                    s += wt[j] * disc_segment_cover(st[j][0], st[j][1], rad[j], za, xa, xb)
    return s


@ti.func
def _zero_box(a: ti.template(), i0, i1, k0, k1, serial: ti.template()):
    ti.loop_config(serialize=serial)
    for i, k in ti.ndrange((i0, i1), (k0, k1)):
        a[i, k] = 0.0


@ti.func
def _diffuse(a: ti.template(), tmp: ti.template(), cx, cz, i0, i1, k0, k1, serial: ti.template()):
    """One explicit conservative diffusion step of a[i, k] (cx = dtau / dx^2, cz = dtau / dz^2 on
    the array's own lattice), no flux through its ends; tmp is scratch of the same shape.  Only
    the box i0 <= i < i1, k0 <= k < k1 is updated: the caller keeps the field zero outside it."""
    n, m = a.shape[0], a.shape[1]
    ti.loop_config(serialize=serial)
    for i, k in ti.ndrange((i0, i1), (k0, k1)):
        v = a[i, k]
        f = 0.0
        if i > 0:
            f += cx * (a[i - 1, k] - v)
        if i + 1 < n:
            f += cx * (a[i + 1, k] - v)
        if k > 0:
            f += cz * (a[i, k - 1] - v)
        if k + 1 < m:
            f += cz * (a[i, k + 1] - v)
        tmp[i, k] = v + f
    ti.loop_config(serialize=serial)
    for i, k in ti.ndrange((i0, i1), (k0, k1)):
        a[i, k] = tmp[i, k]


@ti.kernel
def update_fields(st: ND, rad: ND, wt: ND, par: ND, cells: ND, items: ND, A: ND, LX: ND, LZ: ND, TA: ND, TX: ND, TZ: ND,
                  box: ND, cx: float, cz: float, steps: ti.template(), parallel: ti.template(),
                  serial: ti.template()):
    """The whole update in one launch (a launch costs ~100 us on the CPU here, more than the work
    on a section's few thousand cells).  box (i32 [12]): the cells the last update wrote (0-3),
    the cells the discs reach (4-7) and those widened by a cell per diffusion step (8-11), each
    (i0, i1, k0, k1) of cells; the faces take one more column (x) or row (z).

    Zero the old box; bin the stones; gather A[i, k] = disc area in cell (i, k) [m^2], LX[i, k]
    = covered length of x-face (i, k), LZ[i, k] of z-face (i, k) [m] (grid.py's index
    convention); then ``steps`` diffusion steps of each on the widened box.  ``serial``: the
    loops in one thread (the CPU: on the 2-core VM two threads did not speed up even the
    gathers, ~0.25 us a cell: 3.3 against 2.7 ms for 1500 discs)."""
    _zero_box(A, box[0], box[1], box[2], box[3], serial)
    _zero_box(LX, box[0], box[1] + 1, box[2], box[3], serial)
    _zero_box(LZ, box[0], box[1], box[2], box[3] + 1, serial)
    sh.hash_build(st, par, cells, items, parallel)
    x0, z0, dx, dz = par[P_X0], par[P_Z0], par[P_DX], par[P_DZ]
    ti.loop_config(serialize=serial)
    for i, k in ti.ndrange((box[4], box[5]), (box[6], box[7])):
        A[i, k] = _gather(st, rad, wt, par, cells, items, x0 + i * dx, x0 + (i + 1) * dx, z0 + k * dz,
                          z0 + (k + 1) * dz, 0)
    ti.loop_config(serialize=serial)
    for i, k in ti.ndrange((box[4], box[5] + 1), (box[6], box[7])):
        x = x0 + i * dx
        LX[i, k] = _gather(st, rad, wt, par, cells, items, x, x, z0 + k * dz, z0 + (k + 1) * dz, 1)
    ti.loop_config(serialize=serial)
    for i, k in ti.ndrange((box[4], box[5]), (box[6], box[7] + 1)):
        z = z0 + k * dz
        LZ[i, k] = _gather(st, rad, wt, par, cells, items, x0 + i * dx, x0 + (i + 1) * dx, z, z, 2)
    for _ in ti.static(range(steps)):
        _diffuse(A, TA, cx, cz, box[8], box[9], box[10], box[11], serial)
        _diffuse(LX, TX, cx, cz, box[8], box[9] + 1, box[10], box[11], serial)
        _diffuse(LZ, TZ, cx, cz, box[8], box[9], box[10], box[11] + 1, serial)


def diffusion_steps(sigma: float, dx: float, dz: float) -> tuple[int, float, float]:
    """(steps, dtau/dx^2, dtau/dz^2) of explicit diffusion spreading a point into a Gaussian of
    standard deviation ``sigma`` [m] (tau = sigma^2 / 2), each step at most 0.9 of the stability
    limit dtau <= 1 / (2 (1/dx^2 + 1/dz^2))."""
    if sigma <= 0.0:
        return 0, 0.0, 0.0
    tau = 0.5 * sigma * sigma
    limit = 0.9 / (2.0 * (1.0 / dx ** 2 + 1.0 / dz ** 2))
    steps = max(1, int(math.ceil(tau / limit)))
    dtau = tau / steps
    return steps, dtau / dx ** 2, dtau / dz ** 2


class StonePorosity:
    """Solid fractions of a set of discs on a flume grid (see the module's docstring).

    grid: the flume's :class:`~tisim.grid.Grid`; capacity: the most stones [count];
    max_radius: the largest disc radius [m]; smoothing: sigma of the Gaussian the fields are
    smoothed with [m] (default 0: exact, unsmoothed).  :meth:`update` takes positions [n, 2] and
    radii [n] (numpy, m); weights: for clumps each disc's weight [capacity] (its area share /
    pi r^2, fixed in the body: :func:`clump_weights`; default None, 1 each: discs alone); the
    fractions are then in :attr:`cell_fraction` [nx, nz] (disc area / cell area), :attr:`x_face_fraction` [nx + 1, nz] (covered length / dz) and
    :attr:`z_face_fraction` [nx, nz + 1] (covered length / dx).
    """

    def __init__(self, grid: Grid, capacity: int, max_radius: float, smoothing: float = 0.0, weights=None):
        if capacity < 1:
            raise ValueError(f"StonePorosity: capacity = {capacity!r}; allowed: at least 1 stone")
        if not max_radius > 0.0:
            raise ValueError(f"StonePorosity: max_radius = {max_radius!r} m; allowed: > 0")
        if not smoothing >= 0.0:
            raise ValueError(f"StonePorosity: smoothing = {smoothing!r} m; allowed: >= 0")
        if weights is not None:
            weights = np.asarray(weights, float).reshape(-1)
            bad = ~(np.isfinite(weights) & (weights >= 0.0) & (weights <= 1.0 + 1e-12))
            if weights.size != capacity or bad.any():
                at = int(np.flatnonzero(bad)[0]) if bad.any() else -1
                raise ValueError(f"StonePorosity: weights of {weights.size} stones (capacity {capacity})"
                                 + (f", stone {at}'s {float(weights[at])!r}" if at >= 0 else "")
                                 + "; allowed: one per stone, 0 to 1 (a disc's share of its clump's area / its own)")
        self.weights = weights
        runtime.ensure_init()
        self.grid, self.capacity, self.max_radius, self.smoothing = grid, int(capacity), float(max_radius), float(smoothing)
        g = grid
        nd = lambda dtype, *shape: runtime.ndarray("stone_porosity", dtype, shape)  # noqa: E731
        hx0, hz0, h, ncx, ncz = sh.grid_geometry((g.x0, g.x1), (g.z0, g.z1), 2.0 * self.max_radius)
        self.par = nd("f", NPAR)
        p = np.zeros(NPAR)
        p[[P_X0, P_Z0, P_DX, P_DZ, P_RMAX]] = g.x0, g.z0, g.dx, g.dz, self.max_radius
        p[[sh.H_X0, sh.H_Z0, sh.H_CELL, sh.H_NCX, sh.H_NCZ]] = hx0, hz0, h, ncx, ncz
        self.par.from_numpy(p.astype(runtime.np_real()))
        # hash_build bins every entry: the slots past the stones given hold radius-0 discs beyond
        # the grid's corner (binned into the corner bin, they add nothing to any sum)
        self._spare = (hx0 - 10.0 * h, hz0 - 10.0 * h)
        self.st = nd(ti.types.vector(2, runtime.real()), self.capacity)
        self.rad = nd("f", self.capacity)
        # the weights are fixed in the bodies: on the device once (a spare slot's radius-0 disc
        # adds nothing whatever its weight)
        self.wt = nd("f", self.capacity)
        self.wt.from_numpy((np.ones(self.capacity) if weights is None else weights).astype(runtime.np_real()))
        self.items = nd("i", 2, self.capacity)
        self.cells = nd("i", 3, ncx * ncz + 1)
        self._cap = (sh.launch_cap(self.capacity), sh.launch_cap(ncx * ncz + 1))
        self.A = nd("f", g.nx, g.nz)
        self.LX = nd("f", g.nx + 1, g.nz)
        self.LZ = nd("f", g.nx, g.nz + 1)
        self._tmp = [nd("f", g.nx, g.nz), nd("f", g.nx + 1, g.nz), nd("f", g.nx, g.nz + 1)]
        self._steps = diffusion_steps(self.smoothing, g.dx, g.dz)
        self.parallel = runtime.parallel_algorithms()
        self.serial = bool(runtime.is_cpu() and not self.parallel)
        self._box = (0, g.nx, 0, g.nz)  # (i0, i1, k0, k1): the cells the last update wrote (all, at first)
        self._boxes = nd("i", 12)

    def update(self, positions, radii) -> None:
        """Recompute the fractions for discs at ``positions`` [n, 2] (x, z) with ``radii`` [n] [m]
        (each disc's area and covers times its weight, if the set has weights)."""
        pos = np.asarray(positions, float).reshape(-1, 2)
        rad = np.broadcast_to(np.asarray(radii, float), (pos.shape[0],))
        n = pos.shape[0]
        if self.weights is not None and n != self.weights.size:
            raise ValueError(f"StonePorosity.update: {n} stones; the weights are for {self.weights.size}")
        if n > self.capacity:
            raise ValueError(f"StonePorosity.update: {n} stones; allowed: at most capacity = {self.capacity}")
        ok = np.isfinite(pos).all(axis=1) & np.isfinite(rad) & (rad > 0.0)
        if n and not ok.all():
            bad = int(np.flatnonzero(~ok)[0])
            raise ValueError(f"StonePorosity.update: stone {bad} at {pos[bad].tolist()} with radius {rad[bad]!r}; "
                             "allowed: finite positions and radii > 0")
        if n and rad.max() > self.max_radius * (1 + 1e-12):
            raise ValueError(f"StonePorosity.update: a radius of {rad.max()!r} m; allowed: at most max_radius = {self.max_radius!r} m")
        if n == 0:
            for a in (self.A, self.LX, self.LZ):
                a.fill(0.0)
            self._box = (0, 0, 0, 0)
            return
        f = runtime.np_real()
        st = np.empty((self.capacity, 2), dtype=f)
        st[:n], st[n:] = pos, self._spare
        r = np.zeros(self.capacity, dtype=f)
        r[:n] = rad
        self.st.from_numpy(st)
        self.rad.from_numpy(r)
        cap = self._cap if self.parallel else 0
        # the cells the discs reach (a section covers a few % of a flume): the gather runs there
        # only, and the smoothing on that box widened by a cell per diffusion step (the field
        # spreads one cell per step, so it stays zero outside: the same sums as on the whole grid)
        g = self.grid
        steps, cx, cz = self._steps
        lo = pos.min(axis=0) - self.max_radius
        hi = pos.max(axis=0) + self.max_radius
        i0 = int(np.clip(np.floor((lo[0] - g.x0) / g.dx), 0, g.nx))
        i1 = int(np.clip(np.floor((hi[0] - g.x0) / g.dx) + 1, i0, g.nx))
        k0 = int(np.clip(np.floor((lo[1] - g.z0) / g.dz), 0, g.nz))
        k1 = int(np.clip(np.floor((hi[1] - g.z0) / g.dz) + 1, k0, g.nz))
        box = (max(i0 - steps, 0), min(i1 + steps, g.nx), max(k0 - steps, 0), min(k1 + steps, g.nz))
        self._boxes.from_numpy(np.asarray(self._box + (i0, i1, k0, k1) + box, dtype=np.int32))
        update_fields(self.st, self.rad, self.wt, self.par, self.cells, self.items, self.A, self.LX, self.LZ, *self._tmp,
                      self._boxes, cx, cz, steps, cap, self.serial)
        self._box = box

    @property
    def cell_area(self) -> np.ndarray:
        """Disc area in each cell [m^2], [nx, nz]."""
        return self.A.to_numpy().astype(float)

    @property
    def cell_fraction(self) -> np.ndarray:
        """Disc area / cell area, [nx, nz]."""
        return self.cell_area / (self.grid.dx * self.grid.dz)

    @property
    def x_face_fraction(self) -> np.ndarray:
        """Covered length / dz of each x-face, [nx + 1, nz]."""
        return self.LX.to_numpy().astype(float) / self.grid.dz

    @property
    def z_face_fraction(self) -> np.ndarray:
        """Covered length / dx of each z-face, [nx, nz + 1]."""
        return self.LZ.to_numpy().astype(float) / self.grid.dx


def clump_weights(stones) -> np.ndarray | None:
    """Each disc's weight for :class:`StonePorosity` (``weights``) [n]: its share of its clump's area /
    pi r^2 (tisim/dem/clumps.py area_shares); None where the stones are discs alone."""
    if not stones.n_bodies:
        return None
    r = stones.state()["radius"]
    return np.clip(stones.disc_areas() / (np.pi * r * r), 0.0, 1.0)
