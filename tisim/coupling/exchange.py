"""The two sides of the water-stone momentum exchange in the concurrent coupler, cell by cell.

``coupling.concurrent.exchange = "porous"`` (the default) keeps the porous model's resistance
in the water (CADMAS-SURF's Sakakiyama-Kajima or van Gent law on the rubble's local fraction,
section_porosity.py) and Morison's forces on the stones (tisim.dem.forcing).  They are not one
term, so their mismatch is measured here (docs/coupling.md) instead of being assumed away.
``exchange = "drag"`` makes them one (:class:`DragExchange`, as unresolved CFD-DEM does): the
stones' zone adds no resistance R, and the water of each face takes minus the drag impulse the
stones received over a flume step (the step kernel sums it per stone), spread to the faces
beside each stone's centre, in the next flume step (``FlumeModel.set_face_forces``).  The
porous model's C_M (added mass in lambda) and gamma stay: the inertia and buoyancy on the stones
are the pressure field's, which the water's equation holds through gamma.

The mismatch of the porous exchange:

    water, per cell (the flume's momentum equation, cadmas.md eq. 2, lambda du/dt = ... - R u,
    times rho and the cell's volume; the x-faces' R u averaged to the cell, the z-faces' too):
        F_w = -rho dx dz ( (R u)_left + (R u)_right ) / 2,   R = r1 + r2 |V|
    stones whose centre is in the cell (the drag only: the porous model's counterpart of
    Morison's inertia is the added mass in lambda, not R):
        F_s = sum phi 1/2 rho C_D D |u - v| (u - v)

Newton's third law asks F_w = -F_s in every cell; :func:`exchange` returns the totals, and
``mismatch`` = |sum (F_w + F_s)| / |sum F_s| and the per-cell relative RMS
sqrt(sum |F_w + F_s|^2 / sum |F_s|^2) over the cells where either is not zero.  R here is the
resistance the stones add: the flume's less its static geometry's (the fixed lower mound).
"""
from __future__ import annotations

import numpy as np

from ..dem.forcing import submerged_fraction_numpy
from ..flume.layout import F_R1, F_R2, F_U


def _drag(rho: float, drag_coefficient: float, width, rel):
    """Morison's drag 1/2 rho C_D W |u - v| (u - v) [N/m, n x 2] (tisim/dem/forcing.py), W the
    disc's drag width [m] (its diameter; a clump's disc its share of the clump's projected width,
    ``StoneModel.drag_widths``)."""
    return 0.5 * rho * drag_coefficient * np.asarray(width, float)[:, None] * np.hypot(*rel.T)[:, None] * rel


def porous_force(flume, rho: float):
    """(F_x, F_z) [N per m width, nx x nz]: the force on each cell's water of the resistance the
    stones add (the flume's R less its static geometry's)."""
    X, Z = flume.X.to_numpy().astype(float), flume.Z.to_numpy().astype(float)
    g = flume.grid
    u, w = X[F_U], Z[F_U]
    # |V| at the faces as the predictor takes it: the other component averaged from its 4 faces
    wbar = np.zeros_like(u)
    wc = 0.5 * (w[:, :-1] + w[:, 1:])                      # w at the cell centres [nx, nz]
    wbar[1:-1] = 0.5 * (wc[:-1] + wc[1:])
    ubar = np.zeros_like(w)
    uc = 0.5 * (u[:-1] + u[1:])                            # u at the cell centres [nx, nz]
    ubar[:, 1:-1] = 0.5 * (uc[:, :-1] + uc[:, 1:])
    s = flume.porosity  # the static geometry's resistance (the fixed mound) is not the stones'
    rx = ((X[F_R1] - s.r1x) + (X[F_R2] - s.r2x) * np.hypot(u, wbar)) * u
    rz = ((Z[F_R1] - s.r1z) + (Z[F_R2] - s.r2z) * np.hypot(ubar, w)) * w
    area = g.dx * g.dz
    return -rho * area * 0.5 * (rx[:-1] + rx[1:]), -rho * area * 0.5 * (rz[:, :-1] + rz[:, 1:])


def stone_drag(state, live, grid, x_shift: float, rho: float, drag_coefficient: float, widths=None):
    """(F_x, F_z) [N/m, nx x nz]: Morison's drag on the stones, summed over the cells holding
    their centres, with the flow the stones read now (``live.sample_now``) and the submerged
    fraction under the window's water level.  ``widths``: a callable giving each disc's drag
    width for the relative flows (``StoneModel.drag_widths``; None: the diameters)."""
    pos, vel, r = state["pos"], state["vel"], state["radius"]
    u, w = live.sample_now(pos[:, 0], pos[:, 1])
    eta_cols = live.now[3]
    eta = np.interp(pos[:, 0], live.x, eta_cols)
    phi = submerged_fraction_numpy(pos[:, 1], r, eta)
    rel = np.stack([u, w], axis=1) - vel
    f = _drag(rho, drag_coefficient, 2.0 * r if widths is None else widths(rel), rel) * phi[:, None]
    i = np.floor((pos[:, 0] + x_shift - grid.x0) / grid.dx).astype(int)
    k = np.floor((pos[:, 1] - grid.z0) / grid.dz).astype(int)
    ok = (i >= 0) & (i < grid.nx) & (k >= 0) & (k < grid.nz)
    Fx, Fz = np.zeros((grid.nx, grid.nz)), np.zeros((grid.nx, grid.nz))
    np.add.at(Fx, (i[ok], k[ok]), f[ok, 0])
    np.add.at(Fz, (i[ok], k[ok]), f[ok, 1])
    return Fx, Fz


def exchange(flume, stones, live, x_shift: float, drag_exchange=None) -> dict:
    """Both sides of the exchange now (see the module docstring): totals [N/m] over the flume,
    the relative mismatch of the totals and the per-cell relative RMS (over the cells where
    either side is not zero).  With a :class:`DragExchange` the water's side is the force its
    next step takes (the held impulse over the last flume step)."""
    fo = stones.options.forces
    sx, sz = stone_drag(stones.state(), live, flume.grid, x_shift, fo.water_density, fo.drag_coefficient,
                        widths=stones.drag_widths)
    if drag_exchange is not None:
        dt = flume.last_dt
        return dict(stones_x=float(sx.sum()), stones_z=float(sz.sum()), water_x=-float(drag_exchange.jx.sum()) / dt,
                    water_z=-float(drag_exchange.jz.sum()) / dt)
    wx, wz = porous_force(flume, flume.options.density)
    held = (sx != 0.0) | (sz != 0.0) | (wx != 0.0) | (wz != 0.0)
    total_w = np.array([wx.sum(), wz.sum()])
    total_s = np.array([sx.sum(), sz.sum()])
    dx, dz = (wx + sx)[held], (wz + sz)[held]
    norm_s = float(np.sqrt(np.sum(sx ** 2 + sz ** 2)))
    return dict(water_x=float(total_w[0]), water_z=float(total_w[1]), stones_x=float(total_s[0]),
                stones_z=float(total_s[1]), cells=int(held.sum()),
                mismatch=float(np.hypot(*(total_w + total_s)) / max(np.hypot(*total_s), 1e-300)),
                cell_rms=float(np.sqrt(np.sum(dx ** 2 + dz ** 2)) / max(norm_s, 1e-300)))


class DragExchange:
    """The water's side of the one exchange term (``exchange = "drag"``; module docstring).

    grid: the flume grid; x_shift: the flume x of the stones' x = 0 [m].  After each of the
    stones' steps call :meth:`take` with their state and the model's ``aux`` (columns 7, 8: the
    drag impulse received since the start, N s/m); before the flume's next step :meth:`forces`
    gives the face forces for ``set_face_forces``.  Each stone's impulse goes to the two x-faces
    of its centre's cell row (linear in x between them) and the two z-faces of its column (linear
    in z): sum over faces = sum over stones, to round-off.  ``given`` [N s/m, x and z] totals the
    stones' impulse, ``offered`` the part handed to the water so far (all but the impulse held
    for its next step) and ``applied`` minus the part the water kept (faces with a momentum
    equation; an impulse on a face beside cells that are not liquid goes down its column to the
    nearest face that has one, :meth:`forces`)."""

    def __init__(self, grid, x_shift: float = 0.0):
        self.grid = grid
        self.shift = float(x_shift)
        self.last = None     # [n, 2] the cumulative impulse at the last take
        self.before = None   # the same at the take before it (a checkpoint keeps it)
        self.jx = np.zeros((grid.nx + 1, grid.nz))
        self.jz = np.zeros((grid.nx, grid.nz + 1))
        self.given = np.zeros(2)
        self.offered = np.zeros(2)
        self.applied = np.zeros(2)

    def start(self, aux):
        """Count the stones' impulse from now on (``aux``: the model's, columns 7, 8 the totals so far)."""
        self.last = np.asarray(aux, float)[:, 7:9].copy()

    def take(self, state, aux):
        """The impulse the stones received since the last call, spread to the faces (held until
        :meth:`forces`)."""
        total = np.asarray(aux, float)[:, 7:9]
        self.before = self.last if self.last is not None else np.zeros_like(total)
        j = total - self.before
        self.last = total.copy()
        self.given += j.sum(axis=0)
        i, k, wx, wz = self.faces(state["pos"])
        for d in (0, 1):   # the second face of each pair takes the weight, the first the rest
            np.add.at(self.jx, (i + d, k), (wx if d else 1.0 - wx) * j[:, 0])
            np.add.at(self.jz, (i, k + d), (wz if d else 1.0 - wz) * j[:, 1])

    def faces(self, pos):
        """Per stone (stones' x, z [m]): its cell (i, k), whose x-faces are i, i + 1 and z-faces
        k, k + 1, and the weights of faces i + 1 and k + 1 (the centre's place in the cell)."""
        g = self.grid
        x = (np.asarray(pos)[:, 0] + self.shift - g.x0) / g.dx
        z = (np.asarray(pos)[:, 1] - g.z0) / g.dz
        i = np.clip(np.floor(x).astype(int), 0, g.nx - 1)
        k = np.clip(np.floor(z).astype(int), 0, g.nz - 1)
        return i, k, np.clip(x - i, 0.0, 1.0), np.clip(z - k, 0.0, 1.0)

    def forces(self, flume, dt: float, F=None, i0: int = 0):
        """(fx, fz) [N/m] on the faces' water for a flume step whose momentum advances over
        ``dt`` [s] (``FlumeModel.momentum_step``): minus the impulses held, over dt (``F``,
        ``i0``: the fill fraction of the columns from i0 the caller has read,
        ``FlumeModel.face_force_applied``: faces outside those columns' interior then keep
        nothing).  An impulse held on a face without a momentum equation (beside cells that are
        not liquid: a stone at the surface) goes to the nearest face below it in its column
        that has one; only a column with none below loses it (counted).  The held impulses are
        cleared."""
        mx, mz = flume.face_force_applied(F, i0)
        jx = np.where(mx, _down_to_kept(self.jx, mx), 0.0)   # the rest the predictor would drop
        jz = np.where(mz, _down_to_kept(self.jz, mz), 0.0)
        self.offered += np.array([self.jx.sum(), self.jz.sum()])
        self.applied -= np.array([jx.sum(), jz.sum()])
        self.jx = np.zeros_like(self.jx)
        self.jz = np.zeros_like(self.jz)
        return -jx / dt, -jz / dt

    @property
    def held(self) -> bool:
        return bool(self.jx.any() or self.jz.any())


def _down_to_kept(j, kept):
    """``j`` [columns, rows] with each entry on a row where ``kept`` is False moved to the nearest
    kept row below it in its column (unchanged where none is)."""
    rows = np.arange(j.shape[1])
    below = np.maximum.accumulate(np.where(kept, rows[None, :], -1), axis=1)   # nearest kept row <= k
    move = (~kept) & (j != 0.0) & (below >= 0)
    if not move.any():
        return j
    out = np.where(move, 0.0, j)
    i, k = np.nonzero(move)
    np.add.at(out, (i, below[i, k]), j[i, k])
    return out


def stone_fluid_forces(stones, parts: bool = False):
    """The water's Morison force on each stone now [N/m, n x 2]: phi (rho C_M V Du/Dt + 1/2 rho
    C_D D |u - v| (u - v)) with the flow sample each stone holds (the stone model's ``aux``
    array, tisim/dem/model.py; the step kernel's expression, buoyancy and added mass aside);
    zeros without Morison forces or a flow.  ``parts``: (inertia, drag), each n x 2."""
    n = stones.n
    if not stones.options.forces.morison or stones.flow is None:
        return (np.zeros((n, 2)), np.zeros((n, 2))) if parts else np.zeros((n, 2))
    fo = stones.options.forces
    s = stones.state()
    aux = stones._a.aux.to_numpy().astype(float)
    r, v = s["radius"], s["vel"]
    phi = submerged_fraction_numpy(s["pos"][:, 1], r, aux[:, 6])
    rel = aux[:, 2:4] - v
    vol = stones.disc_areas()     # pi r^2; a clump's disc: its share of the union's area
    inertia = phi[:, None] * fo.water_density * fo.inertia_coefficient * vol[:, None] * aux[:, 4:6]
    drag = phi[:, None] * _drag(fo.water_density, fo.drag_coefficient, stones.drag_widths(rel), rel)
    return (inertia, drag) if parts else inertia + drag


class PeakForce:
    """The largest Morison force on a stone near SWL (centre within ``band`` [m] of ``swl``),
    sampled ``per_period`` times a wave period: the peak force under the breaking run-up (the
    paper's second next step).  ``sample(stones)`` after each interval; ``take()`` returns the
    period's largest [N/m], the median of the samples' largest, the largest drag and inertia
    parts alone (each over any stone in the band) and the drag part of the largest force, and
    starts again."""

    def __init__(self, swl: float, band: float):
        self.swl, self.band = float(swl), float(band)
        self.samples: list[tuple[float, float, float, float]] = []

    def sample(self, stones):
        z = stones.state()["pos"][:, 1]
        near = np.abs(z - self.swl) <= self.band
        if not near.any():
            self.samples.append((0.0, 0.0, 0.0, 0.0))
            return
        fi, fd = (p[near] for p in stone_fluid_forces(stones, parts=True))
        inertia, drag, total = np.hypot(*fi.T), np.hypot(*fd.T), np.hypot(*(fi + fd).T)
        j = int(np.argmax(total))
        self.samples.append((float(total[j]), float(drag.max()), float(inertia.max()), float(drag[j])))

    def take(self) -> dict:
        s = np.asarray(self.samples) if self.samples else np.zeros((1, 4))
        self.samples = []
        j = int(np.argmax(s[:, 0]))
        return dict(peak_force_swl=float(s[:, 0].max()), median_peak_force_swl=float(np.median(s[:, 0])),
                    force_samples=int(s.shape[0]), peak_drag_swl=float(s[:, 1].max()),
                    peak_inertia_swl=float(s[:, 2].max()), drag_of_peak_swl=float(s[j, 3]))
