"""Porosity that changes in time: the porous body moves (the stones of the concurrent coupler).

With gamma_v a function of time the continuity and VOF equations (cadmas.md eqs. 1, 4) keep
their time derivative of the pore volume:

    d(gamma_v)/dt + d(gamma_x u)/dx + d(gamma_z w)/dz = 0                      (continuity)
    d(gamma_v F)/dt + d(gamma_x u F)/dx + d(gamma_z w F)/dz = 0                 (VOF)

A step from t^n to t^{n+1} takes the new porosity gamma^{n+1} (cells and faces) given before it:
the faces' gamma, lambda, resistance and means are the new ones for the whole step; in every
liquid cell the pressure equation's right-hand side gains the pore volume the cell loses,

    div(gamma u^{n+1}) dx dz = -(gamma_v^{n+1} - gamma_v^n) dx dz / dt,

and the VOF update is gamma_v^{n+1} F^{n+1} = gamma_v^n F^n - dt div(gamma u F) (``vof.advect``
with ``moving``), so a full cell stays full and the water volume sum(gamma_v F) dx dz changes
only by what crosses the boundary.  The host side (:func:`face_fields`) derives the faces'
means from the cells as the static flume does at its start.

Pending arrays (written by ``FlumeModel.set_porous_fields``, read by the next step):

    Pc [1, nx, nz]          gamma_v^{n+1}
    Px [NP, nx + 1, nz]     the x-faces' new G, L, R1, R2, GVF, LVF (channels below)
    Pz [NP, nx, nz + 1]     the same on the z-faces
"""
import numpy as np
import taichi as ti

from .layout import C_GV, C_LIQ, C_RHS, F_G, F_GVF, F_L, F_LVF, F_R1, F_R2, P_DX, P_DZ, grid_dims

ND = ti.types.ndarray()
# pending face channels and the flume face channels they replace
M_G, M_L, M_R1, M_R2, M_GVF, M_LVF = range(6)
NP = 6
FACE_CHANNELS = (F_G, F_L, F_R1, F_R2, F_GVF, F_LVF)


def face_means(a, axis):
    """Face means of a cell field [nx, nz] along ``axis`` (mean of the two cells; the one cell at
    a boundary): [nx + 1, nz] for axis 0, [nx, nz + 1] for axis 1."""
    pad = np.concatenate([a.take([0], axis=axis), a, a.take([-1], axis=axis)], axis=axis)
    lo = pad.take(range(0, pad.shape[axis] - 1), axis=axis)
    hi = pad.take(range(1, pad.shape[axis]), axis=axis)
    return 0.5 * (lo + hi)


def face_fields(gv, gx, gz, cm, r1x, r2x, r1z, r2z):
    """The faces' channels of the flume from cell porosity gamma_v and inertia C_M [nx, nz], face
    permeabilities gamma_x [nx+1, nz], gamma_z [nx, nz+1] and resistances r1 [1/s], r2 [1/m]:
    returns (Px, Pz), each [NP, ...] in the order of the channels M_*.  lambda_v = gamma_v + (1 -
    gamma_v) C_M per cell; a face's lambda = gamma_f + (1 - gamma_f) C_M,f (cadmas.md eq. 2)."""
    lv = gv + (1.0 - gv) * cm
    out = []
    for axis, g, r1, r2 in ((0, gx, r1x, r2x), (1, gz, r1z, r2z)):
        P = np.zeros((NP,) + g.shape)
        P[M_G], P[M_R1], P[M_R2] = g, r1, r2
        P[M_GVF], P[M_LVF] = face_means(gv, axis), face_means(lv, axis)
        P[M_L] = g + (1.0 - g) * face_means(cm, axis)
        out.append(P)
    return out[0], out[1]


def rectangle_porosity(grid, centre, size, solid: float) -> dict:
    """Porous fields of an axis-aligned rectangle of solid fraction ``solid`` (0..1) centred at
    ``centre`` = (x, z) [m] with ``size`` = (width, height) [m], in water elsewhere: the exact
    area fraction on every cell and the length fraction on every face, no resistance, C_M 0.
    The keyword arguments of ``FlumeModel.set_porous_fields`` (a moving porous body for tests
    and demonstrations)."""
    def overlap(a0, a1, b0, b1):
        return np.clip(np.minimum(a1, b1) - np.maximum(a0, b0), 0.0, None)

    xf, zf = grid.xf(), grid.zf()
    (xc, zc), (w, h) = centre, size
    ox = overlap(xf[:-1], xf[1:], xc - w / 2, xc + w / 2) / grid.dx    # per column
    oz = overlap(zf[:-1], zf[1:], zc - h / 2, zc + h / 2) / grid.dz    # per row
    inx = ((xf >= xc - w / 2) & (xf <= xc + w / 2)).astype(float)      # x-faces inside in x
    inz = ((zf >= zc - h / 2) & (zf <= zc + h / 2)).astype(float)
    gv = 1.0 - solid * ox[:, None] * oz[None, :]
    gx = 1.0 - solid * inx[:, None] * oz[None, :]
    gz = 1.0 - solid * ox[:, None] * inz[None, :]
    zx, zz = np.zeros_like(gx), np.zeros_like(gz)
    return dict(gv=gv, gx=gx, gz=gz, cm=np.zeros_like(gv), r1x=zx, r2x=zx, r1z=zz, r2z=zz)


def sink_block(flume, size=(1.0, 0.6), solid=0.5, x=5.0, z_start=2.6, z_end=1.0, speed=0.2, rest=2.0) -> dict:
    """Lower a rectangle of solid fraction ``solid`` at ``speed`` [m/s] from z_start to z_end
    [m] in ``flume`` (every step given its new porosity), then ``rest`` [s] more.  Returns the
    volume change (relative, the VOF cut included), the balance less the counted cut, the
    largest 1 - F seen in cells under z = 1.75 m and the mean column height [m] (the still tank's
    test, tests/test_moving_porosity.py, and benchmarks/gpu_check.py's)."""
    flume.set_porous_fields(**rectangle_porosity(flume.grid, (x, z_start), size, solid))
    flume.step(1e-3)  # the block above the water: no water moves
    v0, d0 = flume.volume(), flume.diagnostics()
    worst_full = 0.0
    deep = flume.grid.zc() < 1.75
    while flume.time < (z_start - z_end) / speed + rest:
        dt = flume.dt
        zc = max(z_start - speed * (flume.time + dt), z_end)
        flume.set_porous_fields(**rectangle_porosity(flume.grid, (x, zc), size, solid))
        flume.step(dt)
        worst_full = max(worst_full, float(np.abs(1.0 - flume.fields()["F"][:, deep]).max()))
    d = flume.diagnostics()
    cut = (d["cut_gain"] - d0["cut_gain"]) - (d["cut_loss"] - d0["cut_loss"])
    f = flume.fields()
    return dict(change=(flume.volume() - v0) / v0, balance=(flume.volume() - v0 - cut) / v0, worst_full=worst_full,
                mean_height=float(flume.grid.z0 + f["F"].sum(axis=1).mean() * flume.grid.dz),
                max_speed=float(d["max_speed"]), steps=flume.step_count)


@ti.kernel
def apply_faces(X: ND, Z: ND, Px: ND, Pz: ND, serial: ti.template(), dims: ti.template()):
    """The pending faces' channels into the flume's X and Z (the step's porosity gamma^{n+1})."""
    nx, nz = grid_dims(Pz, dims)
    ti.loop_config(serialize=serial)
    for i, k in ti.ndrange(nx + 1, nz):
        for m in ti.static(range(NP)):
            X[FACE_CHANNELS[m], i, k] = Px[m, i, k]
    ti.loop_config(serialize=serial)
    for i, k in ti.ndrange(nx, nz + 1):
        for m in ti.static(range(NP)):
            Z[FACE_CHANNELS[m], i, k] = Pz[m, i, k]


@ti.kernel
def continuity_source(C: ND, Pc: ND, par: ND, dt: float, serial: ti.template(), dims: ti.template()):
    """The pore volume a liquid cell loses over the step leaves through its faces: the pressure
    equation's right-hand side (minus the predicted outflow, m^2/s) gains -d(gamma_v) dx dz / dt."""
    nx, nz = grid_dims(C, dims)
    area = par[P_DX] * par[P_DZ]
    ti.loop_config(serialize=serial)
    for i, k in ti.ndrange(nx, nz):
        if C[C_LIQ, i, k] > 0.5:
            C[C_RHS, i, k] -= (Pc[0, i, k] - C[C_GV, i, k]) * area / dt
