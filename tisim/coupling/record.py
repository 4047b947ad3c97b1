"""One period of the flume's flow over a region: the paper's hand-over from the flume to the stones.

A :class:`FlowRecord` holds, at ``nt`` equally spaced times of one wave period T, on the cell
centres of a rectangular window of the flume grid:

    u, w     [nt, nx, nz]  velocity [m/s], the mean of the two faces of each cell
    ax, az   [nt, nx, nz]  material acceleration Du/Dt = du/dt + u du/dx + w du/dz [m/s^2],
                           du/dt by periodic central differences in time, the gradients by
                           central differences in space (one-sided at the window's edges)
    F        [nt, nx, nz]  volume of fluid
    eta      [nt, nx]      water level of each column [m]: the top of its highest wet cell
                           (F >= 1/2, or solid), plus F dz of the cell above it; the stones'
                           wetted fraction is taken under it.  Not the column sum of F: a
                           run-up sheet over unsaturated rubble (F ~ 0 in its pores) would
                           count only its own thickness and leave the stones under it dry.

The record is periodic: sampled at time t it is read at phase ((t - t0)/T) mod 1, linear in
time and bilinear in space between cell centres (clamped at the window's edges).  The stone
model evaluates it in its step kernel through :func:`tisim.dem.forcing.sample_record` (the ``sample`` interface
of :mod:`tisim.dem.forcing`, flow kind ``FLOW_RECORD``); :meth:`FlowRecord.sample_numpy` is
the same interpolation in numpy.  ``to_hdf5``/``from_hdf5`` save and load it.
"""
from __future__ import annotations

import math

import numpy as np
from .. import runtime
from ..dem.forcing import FLOW_RECORD, RECORD_HEADER


def wet_level(F, solid, z0: float, dz: float) -> np.ndarray:
    """Water level [m] of each column of F [nx, nz]: the top of the highest cell with F >= 1/2
    (or solid), plus F dz of the cell above it; z0 where no cell is wet."""
    nx, nz = F.shape
    wet = (F >= 0.5) | solid
    any_wet = wet.any(axis=1)
    top = np.where(any_wet, nz - 1 - np.argmax(wet[:, ::-1], axis=1), -1)
    above = np.minimum(top + 1, nz - 1)
    part = np.where(top + 1 < nz, F[np.arange(nx), above], 0.0)
    return z0 + (top + 1) * dz + part * dz


def window_cells(grid, region, who: str):
    """Indices (ii, kk) of the cells whose centres lie in region = (x_min, x_max, z_min, z_max) [m]."""
    xc, zc = grid.xc(), grid.zc()
    ii = np.nonzero((xc >= region[0]) & (xc <= region[1]))[0]
    kk = np.nonzero((zc >= region[2]) & (zc <= region[3]))[0]
    if ii.size < 2 or kk.size < 2:
        raise ValueError(f"{who}: region {tuple(region)} m holds fewer than 2 x 2 cells of the flume grid "
                         f"(x {grid.x0:g}..{grid.x0 + grid.nx * grid.dx:g} m, z {grid.z0:g}..{grid.z0 + grid.nz * grid.dz:g} m)")
    return ii, kk


def window_values(fields, grid, ii, kk):
    """(u, w, F) at the window's cell centres [len(ii), len(kk)] (face velocities averaged to the
    centres) and the water level eta [len(ii)] of its columns, from ``FlumeModel.fields()``."""
    f = fields
    u = 0.5 * (f["u"][ii] + f["u"][ii + 1])[:, kk]
    w = 0.5 * (f["w"][:, kk] + f["w"][:, kk + 1])[ii]
    return u, w, f["F"][np.ix_(ii, kk)], wet_level(f["F"][ii], f["solid"][ii], grid.z0, grid.dz)


class FlowRecord:
    """One wave period of the flow on a window of cell centres (see the module docstring).

    Parameters
    ----------
    x, z : 1-d arrays [m]
        Cell-centre coordinates of the window (uniform spacing).
    period : float [s]
        Length of the record; sample j is at time t0 + j period / nt.
    t0 : float [s]
        Flume time of the first sample.
    u, w, F : arrays [nt, nx, nz];  eta : array [nt, nx]
    """

    code = FLOW_RECORD

    def __init__(self, x, z, period, t0, u, w, F, eta):
        self.x = np.asarray(x, float)
        self.z = np.asarray(z, float)
        self.period = float(period)
        self.t0 = float(t0)
        self.u, self.w, self.F = (np.asarray(a, float) for a in (u, w, F))
        self.eta = np.asarray(eta, float)
        nt, nx, nz = self.u.shape
        if self.x.size != nx or self.z.size != nz or self.eta.shape != (nt, nx) or nt < 3:
            raise ValueError(f"FlowRecord: shapes u {self.u.shape}, x {self.x.size}, z {self.z.size}, "
                             f"eta {self.eta.shape} do not agree (nt >= 3 needed)")
        self.dx = float(self.x[1] - self.x[0]) if nx > 1 else 1.0
        self.dz = float(self.z[1] - self.z[0]) if nz > 1 else 1.0
        self.ax, self.az = self._material_acceleration()
        self._data = None

    @property
    def nt(self) -> int:
        return self.u.shape[0]

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """(x_min, x_max, z_min, z_max) of the window's cells [m]."""
        return (self.x[0] - 0.5 * self.dx, self.x[-1] + 0.5 * self.dx,
                self.z[0] - 0.5 * self.dz, self.z[-1] + 0.5 * self.dz)

    def _material_acceleration(self):
        dt = self.period / self.nt
        out = []
        for q in (self.u, self.w):
            dqdt = (np.roll(q, -1, axis=0) - np.roll(q, 1, axis=0)) / (2.0 * dt)
            dqdx = np.gradient(q, self.dx, axis=1) if q.shape[1] > 1 else 0.0 * q
            dqdz = np.gradient(q, self.dz, axis=2) if q.shape[2] > 1 else 0.0 * q
            out.append(dqdt + self.u * dqdx + self.w * dqdz)
        return out

    # ------------------------------------------------------------------ capture
    @classmethod
    def capture(cls, flume, region, samples: int = 250, period: float | None = None, on_sample=None):
        """Run ``flume`` for one period from its current time and record the window ``region``.

        region = (x_min, x_max, z_min, z_max) [m]: every cell whose centre lies inside.
        samples: records per period (the flume's step is shortened to land on each one).
        period: default the wave maker's period.  ``on_sample(flume)`` is called after each.
        """
        if period is None:
            if flume.wave_maker is None:
                raise ValueError("FlowRecord.capture: the flume has no wave maker; give the period")
            period = flume.wave_maker.wave.period
        g = flume.grid
        xc, zc = g.xc(), g.zc()
        ii, kk = window_cells(g, region, "FlowRecord.capture")
        n = int(samples)
        shape = (n, ii.size, kk.size)
        u, w, F = np.zeros(shape), np.zeros(shape), np.zeros(shape)
        eta = np.zeros((n, ii.size))
        t0 = flume.time
        for j in range(n):
            target = t0 + j * period / n
            while flume.time < target - 1e-9 * period:
                flume.step(min(flume.dt, target - flume.time))
            # the window's columns only (fields() copies the whole grid)
            u[j], w[j], F[j], eta[j] = window_values(flume.window_fields(int(ii[0]), ii.size), g, ii - ii[0], kk)
            if on_sample is not None:
                on_sample(flume)
        # finish the period so that the flume stands at t0 + T
        while flume.time < t0 + period - 1e-9 * period:
            flume.step(min(flume.dt, t0 + period - flume.time))
        return cls(xc[ii], zc[kk], period, t0, u, w, F, eta)

    # ------------------------------------------------------------------ sampling
    def sample_numpy(self, x, z, t):
        """(u, w, a_x, a_z, eta) at points x, z [m] and time t [s], as the kernel computes them."""
        x = np.asarray(x, float)
        z = np.asarray(z, float)
        s = ((t - self.t0) / self.period) % 1.0 * self.nt
        j0 = int(math.floor(s)) % self.nt
        j1 = (j0 + 1) % self.nt
        a = s - math.floor(s)
        fi = np.clip((x - self.x[0]) / self.dx, 0.0, self.x.size - 1.0)
        fk = np.clip((z - self.z[0]) / self.dz, 0.0, self.z.size - 1.0)
        i0 = np.minimum(np.floor(fi).astype(int), self.x.size - 2)
        k0 = np.minimum(np.floor(fk).astype(int), self.z.size - 2)
        bx, bz = fi - i0, fk - k0

        def at(q):
            out = 0.0
            for j, wt in ((j0, 1.0 - a), (j1, a)):
                qq = q[j]
                out = out + wt * ((1 - bx) * (1 - bz) * qq[i0, k0] + bx * (1 - bz) * qq[i0 + 1, k0]
                                  + (1 - bx) * bz * qq[i0, k0 + 1] + bx * bz * qq[i0 + 1, k0 + 1])
            return out

        eta = (1 - a) * ((1 - bx) * self.eta[j0, i0] + bx * self.eta[j0, i0 + 1]) \
            + a * ((1 - bx) * self.eta[j1, i0] + bx * self.eta[j1, i0 + 1])
        return at(self.u), at(self.w), at(self.ax), at(self.az), eta

    def parameters(self) -> dict:
        """Flow slots of the stone model's parameter array (none: the record is in its data)."""
        return {}

    def data(self):
        """The flat array the stone kernel reads: header, then u, w, ax, az [nt, nx, nz], eta [nt, nx]."""
        if self._data is None:
            nt, nx, nz = self.u.shape
            head = np.array([nx, nz, nt, self.x[0], self.z[0], self.dx, self.dz, self.period, self.t0])
            assert head.size == RECORD_HEADER
            flat = np.concatenate([head] + [q.ravel() for q in (self.u, self.w, self.ax, self.az)]
                                  + [self.eta.ravel()])
            self._data = runtime.ndarray("coupling", "f", (flat.size,))
            self._data.from_numpy(flat.astype(runtime.np_real()))
        return self._data

    # ------------------------------------------------------------------ files
    def to_hdf5(self, group):
        """Write into an open h5py group (datasets and attributes, SI units)."""
        import json

        for name in ("x", "z", "u", "w", "F", "eta"):
            if name in group:
                del group[name]
        # the window's own axes: x and z are its coordinates (dimension scales), a sample's phase
        # is j / nt of the period from t0
        meta = {"x": ("m", ["record_x"], "x of the window's cell centres (section x)"),
                "z": ("m", ["record_z"], "z of the window's cell centres"),
                "u": ("m/s", ["record_sample", "record_x", "record_z"], "horizontal velocity"),
                "w": ("m/s", ["record_sample", "record_x", "record_z"], "vertical velocity"),
                "F": ("1", ["record_sample", "record_x", "record_z"], "VOF fraction of water"),
                "eta": ("m", ["record_sample", "record_x"], "surface elevation")}
        for name, (units, dims, long_name) in meta.items():
            d = group.create_dataset(name, data=getattr(self, name), compression="gzip")
            d.attrs.update(units=units, dims=json.dumps(dims), long_name=long_name)
        for name in ("x", "z"):
            group[name].attrs["dimension"] = f"record_{name}"
            group[name].make_scale(f"record_{name}")
        for name in ("u", "w", "F", "eta"):
            for k, dim in enumerate(json.loads(group[name].attrs["dims"])[1:], start=1):
                group[name].dims[k].attach_scale(group[dim.split("_")[1]])
        group.attrs.update(period=self.period, t0=self.t0, kind="FlowRecord",
                           units="x, z: m; u, w: m/s; eta: m; period, t0: s; F: 1",
                           samples=f"sample j at t0 + j period / {self.u.shape[0]}")

    @classmethod
    def from_hdf5(cls, group) -> "FlowRecord":
        return cls(group["x"][...], group["z"][...], group.attrs["period"], group.attrs["t0"],
                   group["u"][...], group["w"][...], group["F"][...], group["eta"][...])
