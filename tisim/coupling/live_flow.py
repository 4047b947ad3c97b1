"""The flume's flow during one flume step, for the stones that sub-step inside it.

The concurrent coupler steps the flume from t to t + dt, then the stones over the same interval
in many small steps.  :class:`LiveFlow` holds the window's u, w at both ends of the flume step
and the water level there, in the layout of a :class:`~tisim.coupling.record.FlowRecord`
with two samples and a "period" of 2 dt (``forcing.sample_record``: linear in time between the
samples, bilinear in space), so the stone kernel reads it as it reads a record: no new kernel.
The material acceleration is the step's

    Du/Dt = (u^{n+1} - u^n)/dt + (u . grad) u        (u at the step's middle, central differences)

the same in both samples.  Times are the stones' clock (the caller gives the step's start).
"""
from __future__ import annotations

import numpy as np

from .. import runtime
from ..dem.forcing import FLOW_RECORD, RECORD_HEADER
from .record import window_cells, window_values


class LiveFlow:
    """The flume's flow over a window for the stones (see the module docstring).

    grid: the flume's grid; region: (x_min, x_max, z_min, z_max) of the window in flume x [m];
    x_shift: the flume x of the stones' x = 0 (the section's toe) [m].
    """

    code = FLOW_RECORD

    def __init__(self, grid, region, x_shift: float = 0.0):
        self.grid = grid
        self.ii, self.kk = window_cells(grid, region, "LiveFlow")
        self.x = grid.xc()[self.ii] - float(x_shift)
        self.z = grid.zc()[self.kk]
        self.dx, self.dz = grid.dx, grid.dz
        nx, nz = self.ii.size, self.kk.size
        self.size = RECORD_HEADER + 4 * 2 * nx * nz + 2 * nx
        self._data = runtime.ndarray("coupling", "f", (self.size,))
        self.now = None   # (u, w, F, eta) of the window at the flume's current time
        self.flat = None  # the last step's record as written to the kernel's array (numpy)
        self.columns_F = None  # F of the window's columns, every row [nx, nz of the grid], now

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """(x_min, x_max, z_min, z_max) of the window's cells, stones' x [m]."""
        return (self.x[0] - 0.5 * self.dx, self.x[-1] + 0.5 * self.dx,
                self.z[0] - 0.5 * self.dz, self.z[-1] + 0.5 * self.dz)

    def _read(self, flume):
        f = flume.window_fields(int(self.ii[0]), self.ii.size)  # the window's columns only
        self.columns_F = f["F"]
        return window_values(f, self.grid, self.ii - self.ii[0], self.kk)

    def start(self, flume):
        """The window of ``flume`` (a FlumeModel) at its current time, before its first step."""
        self.now = self._read(flume)

    def advance(self, flume, t0: float, dt: float):
        """``flume`` made a step of ``dt`` [s]; the stones' step starts at ``t0`` [s, stones'
        clock].  Reads its window and writes the two samples for the kernel."""
        u0, w0, _, eta0 = self.now
        self.now = u1, w1, _, eta1 = self._read(flume)
        um, wm = 0.5 * (u0 + u1), 0.5 * (w0 + w1)
        acc = []
        for q0, q1, qm in ((u0, u1, um), (w0, w1, wm)):
            acc.append((q1 - q0) / dt + um * np.gradient(qm, self.dx, axis=0) + wm * np.gradient(qm, self.dz, axis=1))
        nx, nz = u0.shape
        head = np.array([nx, nz, 2, self.x[0], self.z[0], self.dx, self.dz, 2.0 * dt, t0])
        flat = np.concatenate([head, u0.ravel(), u1.ravel(), w0.ravel(), w1.ravel(), acc[0].ravel(), acc[0].ravel(),
                               acc[1].ravel(), acc[1].ravel(), eta0, eta1])
        self.flat = flat
        self._data.from_numpy(flat.astype(runtime.np_real()))

    def sample_now(self, x, z):
        """(u, w) [m/s] at points x (stones' x), z [m] at the flume's current time, bilinear
        between the window's cell centres and clamped at its edges, as the stone kernel reads it."""
        u, w, _, _ = self.now
        fi = np.clip((np.asarray(x, float) - self.x[0]) / self.dx, 0.0, self.x.size - 1.0)
        fk = np.clip((np.asarray(z, float) - self.z[0]) / self.dz, 0.0, self.z.size - 1.0)
        i0 = np.minimum(np.floor(fi).astype(int), self.x.size - 2)
        k0 = np.minimum(np.floor(fk).astype(int), self.z.size - 2)
        bx, bz = fi - i0, fk - k0

        def at(q):
            return ((1 - bx) * (1 - bz) * q[i0, k0] + bx * (1 - bz) * q[i0 + 1, k0]
                    + (1 - bx) * bz * q[i0, k0 + 1] + bx * bz * q[i0 + 1, k0 + 1])
        return at(u), at(w)

    def parameters(self) -> dict:
        return {}

    def data(self):
        return self._data

    def release(self):
        runtime.release_ndarrays("coupling", 1)
