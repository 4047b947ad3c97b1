"""Second-order bound waves of an irregular sea (Hasselmann 1962; Sharma & Dean 1981), 2D.

A linear sea eta1 = sum a_n cos th_n, th_n = k_n x - w_n t + phi_n, phi1 = sum (g a_n / w_n)
cosh k_n (z + h) / cosh k_n h sin th_n, forces at second order, for every pair (n, m), the
sum and difference terms in th_n +- th_m.  With the first-order fields' complex amplitudes at z = 0
(factor e^{i th}): phi1_x: U = k b, phi1_z: W = -i a w, eta1: a, phi1_tz: T = -a w^2,
(phi1_tt + g phi1_z)_z: P = i a (w^3 - g^2 k^2 / w), b = g a / w, and the product of two real
signals Re(X e^{i th_n}) Re(Y e^{i th_m}) = (X Y e^{i(th_n + th_m)} + X Y* e^{i(th_n - th_m)}) / 2,
the combined free-surface condition and the dynamic condition at z = 0,

    phi2_tt + g phi2_z = -d/dt (phi1_x^2 + phi1_z^2) - eta1 d/dz (phi1_tt + g phi1_z)
    eta2 = -(1/g) (phi2_t + (phi1_x^2 + phi1_z^2) / 2 + eta1 phi1_tz),

give for each term (frequency w+- = w_n +- w_m, wavenumber k+- = k_n +- k_m) the potential
phi2 = Re(Phi cosh k(z + h) / cosh k h e^{i th+-}) with Phi = R / (g k tanh k h - w^2), R the
forcing's coefficient, and eta2 = Re(E e^{i th+-}).  For one component this is Stokes' second
order (eta22 = k a^2 B22 of Fenton's table, phi22 = 3/8 a^2 w cosh 2k(z+h) / sinh^4 kh: tested).
The difference term of a component with itself (the mean) is left out: the mean level and the
mean current are the flume's (the maker adds the return current of the Stokes transport).

Kinematics above the still level are the consistent second-order ones: the first order
continued by its Taylor series to first order in z, the second order taken at z = 0.
"""
from __future__ import annotations

import numpy as np


def _profiles(k, zeta, h):
    """cosh k(zeta + h) / cosh k h and k sinh k(zeta + h) / cosh k h for zeta <= 0, any sign of k,
    without overflow (rows: terms, columns: levels)."""
    q = np.abs(k)[:, None]
    z = np.asarray(zeta, float)[None, :]
    den = 1.0 + np.exp(-2.0 * q * h)
    c = (np.exp(q * z) + np.exp(-q * (z + 2.0 * h))) / den
    s = np.abs(k)[:, None] * (np.exp(q * z) - np.exp(-q * (z + 2.0 * h))) / den
    return c, s


class SecondOrder:
    """The bound second-order terms of the components (a [m], omega [rad/s], k [1/m], phase
    [rad]) in depth h [m].  ``eta(x, t)`` and ``velocity(x, z, t)`` give the second-order part
    alone (added to the linear sea by IrregularWave with order = 2); ``scaled(c)``: the terms of
    the sea with amplitudes c a (c^2 times these); ``mean_current``: the uniform return current
    -M/h [m/s] that cancels the first order's Stokes transport M = sum a^2 w coth(k h) / 2."""

    def __init__(self, a, omega, k, phase, depth: float, g: float = 9.81):
        a, w, k, ph = (np.asarray(v, float) for v in (a, omega, k, phase))
        h = float(depth)
        self.depth, self.g = h, g
        b = g * a / w
        U, W, T = k * b, -1j * a * w, -a * w * w
        P = 1j * a * (w ** 3 - g * g * k * k / w)
        n, m = np.meshgrid(np.arange(len(a)), np.arange(len(a)), indexing="ij")
        terms = []
        for sign in (1, -1):
            # every ordered pair (n, m): sum terms with X_n Y_m, difference terms with X_n conj(Y_m)
            cj = (lambda v: v) if sign > 0 else np.conj
            Q = 0.5 * (U[n] * cj(U[m]) + W[n] * cj(W[m]))          # (phi_x^2 + phi_z^2): its coefficient
            S = 0.5 * a[n] * cj(T[m])                               # eta1 phi1_tz
            R = 1j * (w[n] + sign * w[m]) * Q - 0.5 * a[n] * cj(P[m])
            ws, ks = w[n] + sign * w[m], k[n] + sign * k[m]
            den = g * np.abs(ks) * np.tanh(np.abs(ks) * h) - ws * ws
            keep = (n >= 0) if sign > 0 else (n != m)  # every sum pair; no difference of a term with itself
            Phi = np.where(keep, R / np.where(keep, den, 1.0), 0.0)
            E = np.where(keep, -(-1j * ws * Phi + 0.5 * Q + S) / g, 0.0)
            if sign > 0:  # (n, m) and (m, n) share th_n + th_m: one term each
                Phi = np.where(n > m, Phi + Phi.T, Phi)
                E = np.where(n > m, E + E.T, E)
                sel = n >= m
            else:  # th_m - th_n = -(th_n - th_m): fold (m, n) onto (n, m) as its conjugate
                Phi = Phi + np.conj(Phi.T)
                E = E + np.conj(E.T)
                sel = w[n] > w[m]
            terms.append((ws[sel], ks[sel], (ph[n] + sign * ph[m])[sel], Phi[sel], E[sel]))
        self.omega = np.concatenate([t[0] for t in terms])
        self.k = np.concatenate([t[1] for t in terms])
        self.phase = np.concatenate([t[2] for t in terms])
        self.Phi = np.concatenate([t[3] for t in terms])
        self.E = np.concatenate([t[4] for t in terms])
        kh = np.minimum(k * h, 50.0)
        self.mean_current = -float(np.sum(0.5 * a * a * w / np.tanh(kh))) / h

    def scaled(self, c: float) -> "SecondOrder":
        out = SecondOrder.__new__(SecondOrder)
        out.__dict__.update(self.__dict__)
        out.Phi, out.E, out.mean_current = self.Phi * c * c, self.E * c * c, self.mean_current * c * c
        return out

    def _phasor(self, x, t):
        x = np.asarray(x, float)[..., None]
        t = np.asarray(t, float)[..., None]
        return np.exp(1j * (self.k * x - self.omega * t + self.phase))

    def eta(self, x, t):
        """The second-order surface [m] at x [m], t [s] (broadcast)."""
        x, t = np.broadcast_arrays(np.asarray(x, float), np.asarray(t, float))
        xf, tf = x.ravel(), t.ravel()
        out = np.empty(len(xf))
        for s0 in range(0, len(xf), 256):  # 256 points x the terms at a time (memory)
            sl = slice(s0, s0 + 256)
            # einsum, not @: numpy's complex BLAS calls took ms here on a busy machine (threads)
            out[sl] = np.real(np.einsum("np,p->n", self._phasor(xf[sl], tf[sl]), self.E))
        return out.reshape(x.shape) if x.ndim else float(out[0])

    def velocity(self, x, z, t, chunk: int = 256):
        """The second-order (u, w) [m/s] at x, z [m], t [s] (broadcast), taken at min(z, 0); the
        mean current not included.  Points go ``chunk`` at a time (points x terms per pass)."""
        x, z, t = np.broadcast_arrays(np.asarray(x, float), np.asarray(z, float), np.asarray(t, float))
        shape = x.shape
        xf, zf, tf = x.ravel(), np.minimum(z.ravel(), 0.0), t.ravel()
        u = np.empty(len(xf))
        w = np.empty(len(xf))
        for s0 in range(0, len(xf), chunk):
            sl = slice(s0, s0 + chunk)
            c, sh = _profiles(self.k, zf[sl], self.depth)   # [terms, points]
            e = self.Phi * np.exp(1j * (self.k * xf[sl, None] - self.omega * tf[sl, None] + self.phase))
            u[sl] = np.real(np.sum(1j * self.k * c.T * e, axis=1))
            w[sl] = np.real(np.sum(sh.T * e, axis=1))
        return u.reshape(shape), w.reshape(shape)

    def boundary_tables(self, x: float, z_u, z_w):
        """For a wave maker at x [m] with fixed levels z_u (its u) and z_w (its w) [m]: the
        terms merged by frequency, (omega, Cu, Cw, Ce) with u(t) = Re(sum_p e^{-i omega_p t} Cu[p]) etc.
        (Ce: the surface at x).  Terms of one frequency but other wavenumbers add at a fixed
        point, so a periodic sea's N^2 pairs fall to about 2 N frequencies."""
        zu = np.minimum(np.asarray(z_u, float), 0.0)
        zw = np.minimum(np.asarray(z_w, float), 0.0)
        e0 = np.exp(1j * (self.k * x + self.phase))
        cu, _ = _profiles(self.k, zu, self.depth)
        _, sw = _profiles(self.k, zw, self.depth)
        Au = (1j * self.k * self.Phi * e0)[:, None] * cu
        Aw = (self.Phi * e0)[:, None] * sw
        Ae = self.E * e0
        key = np.round(self.omega / max(float(np.abs(self.omega).max()), 1e-30), 10)
        uniq, inv = np.unique(key, return_inverse=True)
        om = np.zeros(len(uniq))
        om[inv] = self.omega
        Cu = np.zeros((len(uniq), len(zu)), complex)
        Cw = np.zeros((len(uniq), len(zw)), complex)
        Ce = np.zeros(len(uniq), complex)
        np.add.at(Cu, inv, Au)
        np.add.at(Cw, inv, Aw)
        np.add.at(Ce, inv, Ae)
        return om, Cu, Cw, Ce
