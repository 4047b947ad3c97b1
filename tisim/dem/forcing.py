"""Forces of the water on the stones, and the flows that supply them.

Per metre width, a disc of diameter D has volume V = pi D^2/4 and projected height D.
With phi the submerged fraction (the disc area under the flow's local water level), u the
water velocity and a = Du/Dt its acceleration at the stone centre:

    buoyancy      +rho V g phi (up), or +rho V g [z_c < SWL] by the paper's SWL rule
    Morison       phi [ rho C_M V a  +  1/2 rho C_D D |u - v| (u - v) ]
    added mass    m' = rho C_a V phi,  C_a = C_M - 1, on the left-hand side (eqs. 5-6)

The inertia term is split as Froude-Krylov rho V a plus added mass rho C_a V (a - dv/dt);
moving -rho C_a V dv/dt to the left gives (m + m') dv/dt = ... + rho C_M V a + drag.  So in still
water a stone released from rest starts at a0 = (s - 1) g/(s + C_a), s = rho_s/rho
(validation.md section 0).  The added moment of inertia I' = c_I (rho/rho_s) I phi (eq. 7) is
zero by default: a circle rotating in potential flow displaces no fluid.

A *flow* is any object with a Taichi function ``sample(x, t) -> (u, a, eta)`` (velocity,
acceleration Du/Dt, water level z at x) and a numpy twin ``sample_numpy``.  The analytic flows
below serve stone-only cases and tests; the coupler's one-period flume record implements the
same interface.
"""

import math

import numpy as np
import taichi as ti



@ti.func
def submerged_fraction(zc, r, eta):
    """Fraction of a disc (centre height zc, radius r) below the water level eta."""
    h = ti.math.clamp(eta - (zc - r), 0.0, 2.0 * r)
    c = ti.math.clamp((r - h) / r, -1.0, 1.0)
    area = r * r * ti.acos(c) - (r - h) * ti.sqrt(ti.max(2.0 * r * h - h * h, 0.0))
    return area / (math.pi * r * r)


def submerged_fraction_numpy(zc, r, eta):
    h = np.clip(eta - (zc - r), 0.0, 2.0 * r)
    c = np.clip((r - h) / r, -1.0, 1.0)
    area = r * r * np.arccos(c) - (r - h) * np.sqrt(np.maximum(2.0 * r * h - h * h, 0.0))
    return area / (np.pi * r * r)


def linear_wavenumber(period: float, depth: float, g: float = 9.81) -> float:
    """k solving omega^2 = g k tanh(k h) (Newton from the deep-water guess)."""
    w = 2.0 * math.pi / period
    k = max(w * w / g, w / math.sqrt(g * depth))
    for _ in range(100):
        f = g * k * math.tanh(k * depth) - w * w
        df = g * math.tanh(k * depth) + g * k * depth / math.cosh(k * depth) ** 2
        dk = f / df
        k -= dk
        if abs(dk) < 1e-15 * k:
            break
    return k


# flow kinds (compile-time switch of the step kernel) and their parameter slots
FLOW_NONE, FLOW_STILL, FLOW_UNIFORM, FLOW_LINEAR_WAVE, FLOW_RECORD = 0, 1, 2, 3, 4
FLOW_KINDS = {"still": FLOW_STILL, "uniform": FLOW_UNIFORM, "linear_wave": FLOW_LINEAR_WAVE}
F_U, F_W, F_AMP, F_OMEGA, F_K, F_DEPTH = 17, 18, 19, 20, 21, 22
B_SWL = 15  # still water level slot (model.py)


RECORD_HEADER = 9  # nx, nz, nt, x0, z0, dx, dz, T, t0 (sample_record)


@ti.func
def sample_record(d: ti.template(), x, t):
    """(u, Du/Dt, water level) at x, t from a periodic gridded flow in the flat array ``d``:
    header [nx, nz, nt, x0, z0, dx, dz, T, t0], then u, w, a_x, a_z [nt, nx, nz] and eta [nt, nx]
    (the layout of :meth:`tisim.coupling.record.FlowRecord.data`); linear in time, bilinear in
    space between the points x0 + i dx, z0 + k dz, clamped at the edges."""
    nx = ti.cast(d[0], ti.i32)
    nz = ti.cast(d[1], ti.i32)
    nt = ti.cast(d[2], ti.i32)
    s = (t - d[8]) / d[7]
    s = (s - ti.floor(s)) * nt
    j0 = ti.min(ti.cast(ti.floor(s), ti.i32), nt - 1)
    j1 = (j0 + 1) % nt
    a = s - j0
    fi = ti.math.clamp((x[0] - d[3]) / d[5], 0.0, nx - 1.0)
    fk = ti.math.clamp((x[1] - d[4]) / d[6], 0.0, nz - 1.0)
    i0 = ti.min(ti.cast(ti.floor(fi), ti.i32), nx - 2)
    k0 = ti.min(ti.cast(ti.floor(fk), ti.i32), nz - 2)
    bx = fi - i0
    bz = fk - k0
    n3 = nt * nx * nz
    vals = ti.Vector([0.0, 0.0, 0.0, 0.0])
    for q in ti.static(range(4)):
        acc = 0.0
        for jj in ti.static(range(2)):
            j = j0 if jj == 0 else j1
            wt = (1.0 - a) if jj == 0 else a
            base = RECORD_HEADER + q * n3 + j * nx * nz
            acc += wt * ((1 - bx) * (1 - bz) * d[base + i0 * nz + k0] + bx * (1 - bz) * d[base + (i0 + 1) * nz + k0]
                         + (1 - bx) * bz * d[base + i0 * nz + k0 + 1] + bx * bz * d[base + (i0 + 1) * nz + k0 + 1])
        vals[q] = acc
    be = RECORD_HEADER + 4 * n3
    eta = (1 - a) * ((1 - bx) * d[be + j0 * nx + i0] + bx * d[be + j0 * nx + i0 + 1]) \
        + a * ((1 - bx) * d[be + j1 * nx + i0] + bx * d[be + j1 * nx + i0 + 1])
    return ti.Vector([vals[0], vals[1]]), ti.Vector([vals[2], vals[3]]), eta


@ti.func
def sample_flow(kind: ti.template(), par: ti.template(), fdata: ti.template(), x, t):
    """(u, Du/Dt, water level) at x, time t, for the flow ``kind`` (a compile-time constant).
    Du/Dt is the material acceleration du/dt + (u . grad) u."""
    u = ti.Vector([0.0, 0.0])
    acc = ti.Vector([0.0, 0.0])
    eta = par[B_SWL]
    if ti.static(kind == FLOW_UNIFORM):
        u = ti.Vector([par[F_U], par[F_W]])
    if ti.static(kind == FLOW_LINEAR_WAVE):
        a, w, k, h, swl = par[F_AMP], par[F_OMEGA], par[F_K], par[F_DEPTH], par[B_SWL]
        th = k * x[0] - w * t
        eta = swl + a * ti.cos(th)
        zr = ti.min(x[1] - swl, eta - swl) + h  # height above the bed, clamped at the surface
        # cosh, sinh from exp (Taichi has tanh but no cosh/sinh); k*zr <= k*h stays small enough
        e1, e2, eh = ti.exp(k * zr), ti.exp(-k * zr), ti.exp(k * h)
        snh = 0.5 * (eh - 1.0 / eh)
        ch = 0.5 * (e1 + e2) / snh
        sh = 0.5 * (e1 - e2) / snh
        u = ti.Vector([a * w * ch * ti.cos(th), a * w * sh * ti.sin(th)])
        # Du/Dt = du/dt + (u . grad) u  (the material acceleration of the Morison inertia term)
        ux, uz = -a * w * k * ch * ti.sin(th), a * w * k * sh * ti.cos(th)
        wx, wz = a * w * k * sh * ti.cos(th), a * w * k * ch * ti.sin(th)
        acc = ti.Vector([a * w * w * ch * ti.sin(th) + u[0] * ux + u[1] * uz,
                         -a * w * w * sh * ti.cos(th) + u[0] * wx + u[1] * wz])
    if ti.static(kind == FLOW_RECORD):
        u, acc, eta = sample_record(fdata, x, t)
    return u, acc, eta


class AnalyticFlow:
    """Still water, a uniform current or a linear (Airy) wave, with the level at ``swl``.

    kind: "still" | "uniform" | "linear_wave"; velocity (u, w) [m/s] for "uniform"; for the
    wave: height H [m], period T [s], depth h [m] (bed at swl - h), crest at x = 0 when t = 0,
    travelling toward +x.  The stone model evaluates it inside its step kernel
    (:func:`sample_flow`); :meth:`sample_numpy` is the same field in numpy.
    """

    def __init__(self, kind="still", velocity=(0.0, 0.0), height=1.0, period=7.0, depth=10.0,
                 swl=0.0, g=9.81):
        self.kind = kind
        self.code = FLOW_KINDS[kind]
        self.swl = swl
        self.velocity = tuple(velocity)
        self.a = 0.5 * height
        self.omega = 2.0 * math.pi / period
        self.depth = depth
        self.k = linear_wavenumber(period, depth, g) if kind == "linear_wave" else 0.0

    @classmethod
    def from_options(cls, flow, swl, g):
        return cls(flow.kind, flow.velocity, flow.height, flow.period, flow.depth, swl=swl, g=g)

    def parameters(self) -> dict:
        """Values for the flow slots of the stone model's parameter array."""
        return {F_U: self.velocity[0], F_W: self.velocity[1], F_AMP: self.a, F_OMEGA: self.omega,
                F_K: self.k, F_DEPTH: self.depth}

    def data(self):
        """Extra flow data for the kernel (none for analytic flows)."""
        return None

    def sample_numpy(self, x, z, t):
        """(u, w, a_x, a_z, eta) at points (numpy arrays), same formulas as :func:`sample_flow`."""
        x = np.asarray(x, float)
        z = np.asarray(z, float)
        zeros = np.zeros_like(x)
        if self.kind == "still":
            return zeros, zeros, zeros, zeros, zeros + self.swl
        if self.kind == "uniform":
            return zeros + self.velocity[0], zeros + self.velocity[1], zeros, zeros, zeros + self.swl
        a, w, k, h = self.a, self.omega, self.k, self.depth
        th = k * x - w * t
        eta = self.swl + a * np.cos(th)
        zr = np.minimum(z - self.swl, eta - self.swl) + h
        ch = np.cosh(k * zr) / np.sinh(k * h)
        sh = np.sinh(k * zr) / np.sinh(k * h)
        u, wv = a * w * ch * np.cos(th), a * w * sh * np.sin(th)
        ux, uz = -a * w * k * ch * np.sin(th), a * w * k * sh * np.cos(th)
        wx, wz = a * w * k * sh * np.cos(th), a * w * k * ch * np.sin(th)
        return (u, wv, a * w * w * ch * np.sin(th) + u * ux + wv * uz,
                -a * w * w * sh * np.cos(th) + u * wx + wv * wz, eta)
