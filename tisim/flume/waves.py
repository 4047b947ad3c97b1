"""Wave theories for the wave maker: Stokes 5th order (Fenton 1985), linear, stream function.

Conventions (the public contract, design.md): z up from the still water level, x toward the
shore, waves travel toward +x, the crest is at x = 0 when t = 0, numpy arrays in and out.

Stokes 5th (cadmas.md section 8): k eta = eps cos th + eps^2 B22 cos 2th + ..., th = k x - w t,
eps = k H/2; u = u1 + C0 sqrt(g/k^3) sum eps^i A_ij j k cosh(j k Y) cos(j th), Y = z + d.
The wavenumber solves k c(k) T = 2 pi with
  definition 1: c = u_bar = sqrt(g/k) (C0 + eps^2 C2 + eps^4 C4), zero mean Eulerian current (u1 = 0);
  definition 2: c = Q/d (zero mean mass transport, CADMAS-SURF's), u1 = sqrt(g/k)(eps^2 D2 + eps^4 D4)/(k d) < 0,
the return current that keeps a closed flume's mean level from drifting.
"""
from __future__ import annotations

import math
import warnings

import numpy as np


class WaveValidityWarning(UserWarning):
    """The wave lies outside the range where its theory is accurate."""


def linear_wavenumber(period: float, depth: float, g: float = 9.81) -> float:
    """k of omega^2 = g k tanh(k d) (Newton from the deep-water guess)."""
    w = 2.0 * math.pi / period
    k = max(w * w / g, w / math.sqrt(g * depth))
    for _ in range(100):
        th = math.tanh(k * depth)
        f = g * k * th - w * w
        dk = f / (g * th + g * k * depth * (1.0 - th * th))
        k -= dk
        if abs(dk) < 1e-15 * k:
            break
    return k


def group_velocity(f: float, depth: float, g: float = 9.81) -> float:
    """Linear group velocity c_g = c (1 + 2kh / sinh 2kh) / 2 [m/s] at frequency f [Hz] in depth [m]."""
    k = linear_wavenumber(1.0 / f, depth, g)
    kh = k * depth
    c = 2.0 * math.pi * f / k
    return 0.5 * c * (1.0 + (2.0 * kh / math.sinh(2.0 * kh) if kh < 20.0 else 0.0))


def _coefficients(kd: float) -> dict:
    """Fenton (1985) Table 1 (as written out in cadmas.md section 8.2)."""
    kd = min(kd, 50.0 * math.pi)
    S = 1.0 / math.cosh(2.0 * kd)
    sh = math.sinh(kd)
    th = math.tanh(kd)
    cth = 1.0 / th
    c = {}
    c["A11"] = 1.0 / sh
    c["A22"] = 3 * S ** 2 / (2 * (1 - S) ** 2)
    c["A31"] = (-4 - 20 * S + 10 * S ** 2 - 13 * S ** 3) / (8 * sh * (1 - S) ** 3)
    c["A33"] = (-2 * S ** 2 + 11 * S ** 3) / (8 * sh * (1 - S) ** 3)
    c["A42"] = (12 * S - 14 * S ** 2 - 264 * S ** 3 - 45 * S ** 4 - 13 * S ** 5) / (24 * (1 - S) ** 5)
    c["A44"] = (10 * S ** 3 - 174 * S ** 4 + 291 * S ** 5 + 278 * S ** 6) / (48 * (3 + 2 * S) * (1 - S) ** 5)
    c["A51"] = (-1184 + 32 * S + 13232 * S ** 2 + 21712 * S ** 3 + 20940 * S ** 4 + 12554 * S ** 5 - 500 * S ** 6
                - 3341 * S ** 7 - 670 * S ** 8) / (64 * sh * (3 + 2 * S) * (4 + S) * (1 - S) ** 6)
    c["A53"] = (4 * S + 105 * S ** 2 + 198 * S ** 3 - 1376 * S ** 4 - 1302 * S ** 5 - 117 * S ** 6 + 58 * S ** 7) / (
        32 * sh * (3 + 2 * S) * (1 - S) ** 6)
    c["A55"] = (-6 * S ** 3 + 272 * S ** 4 - 1552 * S ** 5 + 852 * S ** 6 + 2029 * S ** 7 + 430 * S ** 8) / (
        64 * sh * (3 + 2 * S) * (4 + S) * (1 - S) ** 6)
    c["B22"] = cth * (1 + 2 * S) / (2 * (1 - S))
    c["B31"] = -3 * (1 + 3 * S + 3 * S ** 2 + 2 * S ** 3) / (8 * (1 - S) ** 3)
    c["B42"] = cth * (6 - 26 * S - 182 * S ** 2 - 204 * S ** 3 - 25 * S ** 4 + 26 * S ** 5) / (6 * (3 + 2 * S) * (1 - S) ** 4)
    c["B44"] = cth * (24 + 92 * S + 122 * S ** 2 + 66 * S ** 3 + 67 * S ** 4 + 34 * S ** 5) / (24 * (3 + 2 * S) * (1 - S) ** 4)
    c["B53"] = 9 * (132 + 17 * S - 2216 * S ** 2 - 5897 * S ** 3 - 6292 * S ** 4 - 2687 * S ** 5 + 194 * S ** 6
                    + 467 * S ** 7 + 82 * S ** 8) / (128 * (3 + 2 * S) * (4 + S) * (1 - S) ** 6)
    c["B55"] = 5 * (300 + 1579 * S + 3176 * S ** 2 + 2949 * S ** 3 + 1188 * S ** 4 + 675 * S ** 5 + 1326 * S ** 6
                    + 827 * S ** 7 + 130 * S ** 8) / (384 * (3 + 2 * S) * (4 + S) * (1 - S) ** 6)
    c["C0"] = math.sqrt(th)
    c["C2"] = math.sqrt(th) * (2 + 7 * S ** 2) / (4 * (1 - S) ** 2)
    c["C4"] = math.sqrt(th) * (4 + 32 * S - 116 * S ** 2 - 400 * S ** 3 - 71 * S ** 4 + 146 * S ** 5) / (32 * (1 - S) ** 5)
    c["D2"] = -math.sqrt(cth) / 2
    c["D4"] = math.sqrt(cth) * (2 + 4 * S + S ** 2 + 2 * S ** 3) / (8 * (1 - S) ** 3)
    c["E2"] = th * (2 + 2 * S + 5 * S ** 2) / (4 * (1 - S) ** 2)
    c["E4"] = th * (8 + 12 * S - 152 * S ** 2 - 308 * S ** 3 - 42 * S ** 4 + 77 * S ** 5) / (32 * (1 - S) ** 5)
    return c


_A_TERMS = ((1, 1), (2, 2), (3, 1), (3, 3), (4, 2), (4, 4), (5, 1), (5, 3), (5, 5))


class Stokes5:
    """Fenton's (1985) fifth-order Stokes wave of height H [m] and period T [s] in depth d [m].

    ``definition``: 1 zero mean Eulerian current, 2 zero mean mass transport (CADMAS-SURF's).
    Attributes: ``k`` [1/m], ``wavelength`` [m], ``celerity`` [m/s], ``mean_current`` u1 [m/s]
    (the Eulerian return current, 0 for definition 1), ``eps`` = k H/2.  Warns
    (:class:`WaveValidityWarning`) beyond the breaking limit or where the Ursell number
    H L^2/d^3 exceeds 40 (a stream-function wave is then the better choice).
    """

    def __init__(self, height: float, period: float, depth: float, g: float = 9.81, definition: int = 2):
        if definition not in (1, 2):
            raise ValueError(f"Stokes5: definition={definition!r}; use 1 (zero Eulerian current) or 2 (zero mass transport)")
        if height <= 0 or period <= 0 or depth <= 0:
            raise ValueError(f"Stokes5: height, period and depth must be positive, got {height}, {period}, {depth}")
        self.height, self.period, self.depth, self.g, self.definition = float(height), float(period), float(depth), g, definition
        self.k = self._solve_k()
        self.eps = 0.5 * self.k * self.height
        c = self.coef = _coefficients(self.k * self.depth)
        e2, e4 = self.eps ** 2, self.eps ** 4
        self.u_bar = math.sqrt(g / self.k) * (c["C0"] + e2 * c["C2"] + e4 * c["C4"])
        self.mean_current = (math.sqrt(g / self.k) * (e2 * c["D2"] + e4 * c["D4"]) / (self.k * self.depth)
                             if definition == 2 else 0.0)
        self.celerity = self.u_bar + self.mean_current
        self.wavelength = 2.0 * math.pi / self.k
        self.omega = 2.0 * math.pi / self.period
        self._check_validity()

    def _celerity_error(self, k):
        g, d = self.g, self.depth
        c = _coefficients(k * d)
        eps = 0.5 * k * self.height
        cel = math.sqrt(g / k) * (c["C0"] + eps ** 2 * c["C2"] + eps ** 4 * c["C4"])
        if self.definition == 2:
            cel += math.sqrt(g / k) * (eps ** 2 * c["D2"] + eps ** 4 * c["D4"]) / (k * d)
        return k * cel * self.period - 2.0 * math.pi

    def _solve_k(self) -> float:
        """k c(k) T = 2 pi by the secant method from the linear wavenumber (tolerance 1e-14)."""
        k0 = linear_wavenumber(self.period, self.depth, self.g)
        k1 = 0.98 * k0
        f0, f1 = self._celerity_error(k0), self._celerity_error(k1)
        for _ in range(100):
            if f1 == f0:
                break
            k2 = k1 - f1 * (k1 - k0) / (f1 - f0)
            k0, f0 = k1, f1
            k1, f1 = k2, self._celerity_error(k2)
            if abs(k1 - k0) < 1e-14 * k1:
                break
        return k1

    def _check_validity(self):
        L, d, H = self.wavelength, self.depth, self.height
        ursell = H * L * L / d ** 3
        self.ursell = ursell
        limit = 0.142 * L * math.tanh(self.k * d)  # Miche's breaking limit
        self.breaking_height = limit
        self.validity_warnings = []  # kept, so that a run can write them into its results
        if H > limit:
            self.validity_warnings.append(f"Stokes5: H = {H:g} m exceeds the breaking limit 0.142 L tanh(kd) = "
                                          f"{limit:.3g} m (L = {L:.4g} m, d = {d:g} m)")
        if ursell > 40.0:
            self.validity_warnings.append(f"Stokes5: Ursell number H L^2/d^3 = {ursell:.3g} > 40: Stokes theory is "
                                          f"inaccurate in this shallow water; use a stream-function wave")
        for message in self.validity_warnings:
            warnings.warn(message, WaveValidityWarning, stacklevel=3)

    def _phase(self, x, t):
        return self.k * np.asarray(x, float) - self.omega * np.asarray(t, float)

    def eta(self, x, t):
        """Surface elevation above SWL [m] at x [m], time t [s] (arrays broadcast)."""
        th = self._phase(x, t)
        c, e = self.coef, self.eps
        cos = np.cos
        keta = (e * cos(th) + e ** 2 * c["B22"] * cos(2 * th) + e ** 3 * c["B31"] * (cos(th) - cos(3 * th))
                + e ** 4 * (c["B42"] * cos(2 * th) + c["B44"] * cos(4 * th))
                + e ** 5 * (-(c["B53"] + c["B55"]) * cos(th) + c["B53"] * cos(3 * th) + c["B55"] * cos(5 * th)))
        return keta / self.k

    def velocity(self, x, z, t):
        """(u, w) [m/s] at (x, z) [m, z up from SWL], time t [s]; includes the mean current u1."""
        th = self._phase(x, t)
        Y = np.asarray(z, float) + self.depth
        k, c, e = self.k, self.coef, self.eps
        scale = c["C0"] * math.sqrt(self.g / k ** 3)
        u = np.zeros(np.broadcast(th, Y).shape)
        w = np.zeros_like(u)
        for i, j in _A_TERMS:
            a = e ** i * c[f"A{i}{j}"] * j * k * scale
            u = u + a * np.cosh(j * k * Y) * np.cos(j * th)
            w = w + a * np.sinh(j * k * Y) * np.sin(j * th)
        return u + self.mean_current, w

    def crest_trough(self) -> tuple[float, float]:
        """(crest elevation, trough elevation) [m] relative to SWL."""
        return float(self.eta(0.0, 0.0)), float(self.eta(0.5 * self.wavelength, 0.0))


class LinearWave:
    """Airy wave: eta = H/2 cos(k x - w t), same conventions and methods as :class:`Stokes5`."""

    definition = 1
    mean_current = 0.0

    def __init__(self, height: float, period: float, depth: float, g: float = 9.81):
        self.height, self.period, self.depth, self.g = float(height), float(period), float(depth), g
        self.k = linear_wavenumber(period, depth, g)
        self.wavelength = 2 * math.pi / self.k
        self.omega = 2 * math.pi / period
        self.celerity = self.wavelength / period
        self.ursell = height * self.wavelength ** 2 / depth ** 3

    def eta(self, x, t):
        return 0.5 * self.height * np.cos(self.k * np.asarray(x, float) - self.omega * np.asarray(t, float))

    def velocity(self, x, z, t):
        th = self.k * np.asarray(x, float) - self.omega * np.asarray(t, float)
        Y = np.asarray(z, float) + self.depth
        a = 0.5 * self.height * self.omega / math.sinh(self.k * self.depth)
        return a * np.cosh(self.k * Y) * np.cos(th), a * np.sinh(self.k * Y) * np.sin(th)


class StreamFunctionWave:
    """Fenton's Fourier (stream-function) wave of order N for steep or shallow waves, computed by
    the raschii library (T. Landet; Fenton 1988), zero mean Eulerian current, SWL-referenced.
    For definition 2 the wave maker adds the return current -Q_mass/d measured on the wave."""

    def __init__(self, height: float, period: float, depth: float, g: float = 9.81, order: int = 20,
                 definition: int = 2):
        import raschii

        self.height, self.period, self.depth, self.g, self.definition = float(height), float(period), float(depth), g, definition
        self._w = raschii.FentonWave(height=height, depth=depth, period=period, N=order, g=g)
        self.k = float(self._w.k)
        self.wavelength = float(self._w.length)
        self.omega = 2 * math.pi / self.period
        self.celerity = float(self._w.c)
        self.ursell = height * self.wavelength ** 2 / depth ** 3
        self.mean_current = 0.0
        if definition == 2:  # cancel the mean mass flux (Stokes drift) with a uniform return current
            t = np.linspace(0.0, self.period, 64, endpoint=False)
            flux = [self._flux(float(tt)) for tt in t]
            self.mean_current = -float(np.mean(flux)) / self.depth

    def _flux(self, t, n=200):
        eta = float(self.eta(0.0, t))
        z = np.linspace(-self.depth, eta, n)
        u, _ = self._raw_velocity(np.zeros(n), z, t)
        return float(np.trapezoid(u, z))

    def eta(self, x, t):
        x, t = np.broadcast_arrays(np.asarray(x, float), np.asarray(t, float))
        out = np.empty(x.shape)
        for idx in np.ndindex(x.shape):
            out[idx] = float(np.atleast_1d(self._w.surface_elevation(x[idx], t[idx]))[0]) - self.depth
        return out

    def _raw_velocity(self, x, z, t):
        x, z = np.broadcast_arrays(np.asarray(x, float), np.asarray(z, float))
        v = self._w.velocity(x.ravel(), z.ravel() + self.depth, t, all_points_wet=True)
        v = np.asarray(v).reshape(-1, 2)
        return v[:, 0].reshape(x.shape), v[:, 1].reshape(x.shape)

    def velocity(self, x, z, t):
        u, w = self._raw_velocity(x, z, t)
        return u + self.mean_current, w


def make_wave(kind: str, height: float, period: float, depth: float, g: float = 9.81, definition: int = 2,
              order: int = 20):
    """The wave of a case file: kind "stokes5" | "linear" | "stream"."""
    if kind == "stokes5":
        return Stokes5(height, period, depth, g, definition)
    if kind == "linear":
        return LinearWave(height, period, depth, g)
    if kind == "stream":
        return StreamFunctionWave(height, period, depth, g, order, definition)
    raise ValueError(f"unknown wave kind {kind!r}: stokes5, linear or stream")
