"""Probes: surface elevation eta(x) and u, w, p at points, sampled in one small kernel.

eta at x: z0 + sum_k F_k dz over the column holding x (solid cells count as full), the water
level CADMAS uses (cadmas.md section 6).  u, w, p: bilinear interpolation from their own
staggered positions (u on x-faces, w on z-faces, p at centres).
"""
import numpy as np
import taichi as ti

from .. import runtime
from .layout import C_F, C_P, C_SOLID, F_U, P_DX, P_DZ, P_X0, P_Z0

ND = ti.types.ndarray()


@ti.func
def _bilinear(A: ti.template(), ch: ti.template(), fx, fz, ni, nk):
    """A[ch] at fractional index (fx, fz), clamped to the array."""
    x = ti.math.clamp(fx, 0.0, ni - 1.0)
    z = ti.math.clamp(fz, 0.0, nk - 1.0)
    i0 = ti.min(ti.cast(ti.floor(x), ti.i32), ni - 2) if ni > 1 else 0
    k0 = ti.min(ti.cast(ti.floor(z), ti.i32), nk - 2) if nk > 1 else 0
    tx = x - i0
    tz = z - k0
    i1 = ti.min(i0 + 1, ni - 1)
    k1 = ti.min(k0 + 1, nk - 1)
    return ((1 - tx) * (1 - tz) * A[ch, i0, k0] + tx * (1 - tz) * A[ch, i1, k0]
            + (1 - tx) * tz * A[ch, i0, k1] + tx * tz * A[ch, i1, k1])


@ti.kernel
def sample(C: ND, X: ND, Z: ND, par: ND, pts: ND, out: ND):
    """out[p] = (eta, u, w, p) at probe p located at pts[p] = (x, z)."""
    nx = C.shape[1]
    nz = C.shape[2]
    dx = par[P_DX]
    dz = par[P_DZ]
    for p in range(pts.shape[0]):
        x = pts[p, 0]
        z = pts[p, 1]
        i = ti.math.clamp(ti.cast(ti.floor((x - par[P_X0]) / dx), ti.i32), 0, nx - 1)
        eta = par[P_Z0]
        for k in range(nz):
            eta += (1.0 if C[C_SOLID, i, k] > 0.5 else C[C_F, i, k]) * dz
        fx_c = (x - par[P_X0]) / dx - 0.5
        fz_c = (z - par[P_Z0]) / dz - 0.5
        out[p, 0] = eta
        out[p, 1] = _bilinear(X, F_U, fx_c + 0.5, fz_c, nx + 1, nz)
        out[p, 2] = _bilinear(Z, F_U, fx_c, fz_c + 0.5, nx, nz + 1)
        out[p, 3] = _bilinear(C, C_P, fx_c, fz_c, nx, nz)


class Probes:
    """The probes of a flume: positions, a sample kernel, a buffer flushed to the results file."""

    def __init__(self, options):
        self.names = [p.name for p in options.probes]
        self.points = [(p.x, p.z) for p in options.probes]
        self._attrs_written = False
        pts = np.array([[p.x, p.z] for p in options.probes], dtype=float).reshape(-1, 2)
        self.n = len(self.names)
        self.pts = runtime.ndarray("flume", "f", (max(self.n, 1), 2))
        self.out = runtime.ndarray("flume", "f", (max(self.n, 1), 4))
        if self.n:
            self.pts.from_numpy(pts.astype(runtime.np_real()))
        self.buffer: list[tuple[float, np.ndarray]] = []

    def read(self, model) -> np.ndarray:
        """The probes' values now [n, 4] (eta, u, w, p), not buffered."""
        sample(model.C, model.X, model.Z, model.par, self.pts, self.out)
        return self.out.to_numpy()[: self.n].astype(float)

    def sample(self, model) -> np.ndarray | None:
        """Read and buffer the values at the model's time."""
        if not self.n:
            return None
        values = self.read(model)
        self.buffer.append((model.time, values))
        return values

    def record_between(self, before, now, times):
        """Buffer values at ``times`` by linear interpolation between the samples ``before`` and
        ``now`` ((time, values) pairs; ``before`` None: the current values)."""
        t1, v1 = now
        for t in times:
            if before is None or t1 - before[0] <= 0.0:
                self.buffer.append((t, v1.copy()))
            else:
                t0, v0 = before
                a = min(max((t - t0) / (t1 - t0), 0.0), 1.0)
                self.buffer.append((t, v0 + a * (v1 - v0)))

    def flush(self, writer):
        """Append the buffered samples to /flume/probes/<name> (eta m, u m/s, w m/s, p Pa)."""
        if writer is None or not self.buffer:
            self.buffer.clear()
            return
        times = np.array([t for t, _ in self.buffer])
        vals = np.stack([v for _, v in self.buffer])  # [T, probes, 4]
        for j, name in enumerate(self.names):
            writer.append_many(f"flume/probes/{name}", times,
                               units={"eta": "m", "u": "m/s", "w": "m/s", "p": "Pa"},
                               eta=vals[:, j, 0], u=vals[:, j, 1], w=vals[:, j, 2], p=vals[:, j, 3])
        if not self._attrs_written:
            for name, (x, z) in zip(self.names, self.points):
                # z = 0 (the default): a gauge of eta; otherwise a point probe of u, w, p
                writer.set_attrs(f"flume/probes/{name}", x=x, z=z, units_xz="m", kind="gauge" if z == 0.0 else "point")
            self._attrs_written = True
        self.buffer.clear()
