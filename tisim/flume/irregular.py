"""Irregular waves: a linear superposition of random-phase components drawn from a spectrum.

Spectra (frequency f [Hz], S(f) [m^2/Hz]), each normalised numerically so that 4 sqrt(m0) = hs:

* ``jonswap``: Goda's form (Goda 2000, eq. 2.12), S = beta_J hs^2 tp^-4 f^-5 exp(-1.25 (tp f)^-4)
  gamma^exp(-(tp f - 1)^2 / (2 sigma^2)), sigma = 0.07 (f <= fp), 0.09 (f > fp); Goda's beta_J
  is an approximation (about 1 %), so the spectrum is rescaled to the exact m0;
* ``pierson_moskowitz``: S = 5/16 hs^2 fp^4 f^-5 exp(-5/4 (fp/f)^4) (JONSWAP with gamma = 1);
* ``bretschneider_mitsuyasu``: Goda's modified form S = 0.257 hs^2 T13^-4 f^-5
  exp(-1.03 (T13 f)^-4) in the significant period T13, whose peak lies at tp = 1.05 T13 (the
  relation this module uses: T13 = tp / 1.05, Goda 2000, eq. 2.10).

The components: ``components`` equal frequency bins over ``f_range`` (default 0.5 to 3 fp), the
frequency of each drawn uniformly inside its bin (a record does not repeat after 1/df), or with
``repeat`` = T_R [s] the harmonics n / T_R inside ``f_range`` (a periodic sea: it repeats after
T_R, and a record of length T_R holds exactly the generated m0, where the random frequencies of
a record of ~100 waves fall 4-7 % short in Hm0 or exceed it by sampling alone), each with its
amplitude a_i = sqrt(2 S(f_i) df) rescaled so that sum a_i^2 / 2 = hs^2 / 16 (the tails outside
``f_range`` are folded in rather than lost), its phase uniform in [0, 2 pi); both draws from
numpy's generator seeded with ``seed``: the same seed gives the same sea.  Kinematics are linear
(Airy per component), with Wheeler stretching of z to the local surface above the still level.
"""
from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

from ..errors import InputError, InputFileError
from .waves import linear_wavenumber

SPECTRA = ("jonswap", "pierson_moskowitz", "bretschneider_mitsuyasu")
BM_TP_OVER_T13 = 1.05  # Goda (2000): the peak period of the Bretschneider-Mitsuyasu spectrum


def _shape(spectrum: str, f, tp: float, gamma: float):
    """Unnormalised spectral shape (hs = 1) at frequencies f > 0."""
    f = np.asarray(f, float)
    out = np.zeros_like(f)
    pos = f > 0.0
    fp = 1.0 / tp
    x = f[pos]
    if spectrum == "bretschneider_mitsuyasu":
        t13 = tp / BM_TP_OVER_T13
        out[pos] = 0.257 * t13 ** -4 * x ** -5 * np.exp(-1.03 * (t13 * x) ** -4)
    elif spectrum in ("jonswap", "pierson_moskowitz"):
        g = 1.0 if spectrum == "pierson_moskowitz" else gamma
        base = 5.0 / 16.0 * fp ** 4 * x ** -5 * np.exp(-1.25 * (fp / x) ** 4)
        sigma = np.where(x <= fp, 0.07, 0.09)
        out[pos] = base * g ** np.exp(-((x / fp - 1.0) ** 2) / (2.0 * sigma ** 2))
    else:
        raise InputError(f"spectrum = {spectrum!r}: allowed {', '.join(SPECTRA)}")
    return out


def _m0_of_shape(spectrum: str, tp: float, gamma: float) -> float:
    """m0 of the unnormalised shape over (0, 20 fp] (trapezoids on 200,000 points; the f^-5 tail
    beyond holds < 1e-7 of it)."""
    f = np.linspace(1e-4 / tp, 20.0 / tp, 200_001)
    return float(np.trapezoid(_shape(spectrum, f, tp, gamma), f))


class IrregularWave:
    """A seeded irregular sea: linear superposition of random-phase components.

    Parameters
    ----------
    spectrum : "jonswap" | "pierson_moskowitz" | "bretschneider_mitsuyasu"
    hs : float
        Significant (spectral) height 4 sqrt(m0) [m].
    tp : float
        Peak period [s].
    depth : float
        Still-water depth [m].
    gamma : float
        JONSWAP peak enhancement (default 3.3; ignored by the others).
    components : int
        Number of components (default 200).
    seed : int
        Seed of the frequencies inside their bins and of the phases (default 0).
    f_range : (float, float) or None
        Frequencies generated [Hz] (default 0.5 / tp to 3 / tp).
    repeat : float or None
        T_R [s]: the components are the harmonics n / T_R in ``f_range`` (``components`` is then
        their number) and the sea repeats after T_R; None (default): random frequencies.
    g : float
        Gravity [m/s^2].
    order : int
        1 (default): linear, Wheeler-stretched above the still level; 2: with the second-order
        bound waves of every pair of components (tisim.flume.second_order: Hasselmann 1962,
        Sharma & Dean 1981; sum and difference terms, the bound long waves among them), the
        kinematics consistent at second order above the still level, and the uniform return
        current of the Stokes transport.

    ``eta(x, t)`` [m] and ``velocity(x, z, t)`` (u, w) [m/s] follow the conventions of the
    regular theories: z up from the still water level, waves toward +x; ``height``, ``period``
    and ``wavelength`` are hs, tp and the linear wavelength at tp.
    """

    def __init__(self, spectrum: str, hs: float, tp: float, depth: float, gamma: float = 3.3,
                 components: int = 200, seed: int = 0, f_range=None, g: float = 9.81, repeat: float | None = None,
                 order: int = 1):
        self.order = _check_order(order)
        if spectrum not in SPECTRA:
            raise InputError(f"spectrum = {spectrum!r}: allowed {', '.join(SPECTRA)}")
        for key, v in (("hs", hs), ("tp", tp), ("depth", depth), ("gamma", gamma)):
            if not (v > 0.0 and math.isfinite(v)):
                raise InputError(f"{key} = {v!r}: must be a positive number")
        if int(components) < 1:
            raise InputError(f"components = {components!r}: at least 1")
        fp = 1.0 / tp
        lo, hi = f_range if f_range is not None else (0.5 * fp, 3.0 * fp)
        if not (0.0 < lo < hi):
            raise InputError(f"f_range = ({lo!r}, {hi!r}): needs 0 < f_min < f_max [Hz]")
        self.spectrum_name, self.hs, self.tp, self.depth = spectrum, float(hs), float(tp), float(depth)
        self.gamma, self.g, self.seed, self.f_range = float(gamma), g, int(seed), (float(lo), float(hi))
        self._scale = (hs / 4.0) ** 2 / _m0_of_shape(spectrum, tp, gamma)  # m0 = hs^2 / 16
        rng = np.random.default_rng(seed)
        if repeat is not None:
            if not (repeat > 0.0 and math.isfinite(repeat)):
                raise InputError(f"repeat = {repeat!r}: must be a positive number of seconds")
            df = 1.0 / float(repeat)
            f = np.arange(math.ceil(lo / df - 1e-9), math.floor(hi / df + 1e-9) + 1) * df
            if len(f) < 10:
                raise InputError(f"repeat = {repeat:g} s gives {len(f)} harmonics (spacing {df:.4g} Hz) in f_range "
                                 f"{lo:g}-{hi:g} Hz: at least 10 are needed; lengthen repeat")
        else:
            n = int(components)
            df = (hi - lo) / n
            f = lo + df * (np.arange(n) + rng.uniform(0.0, 1.0, n))
        self.repeat = float(repeat) if repeat is not None else None
        a = np.sqrt(2.0 * self.spectrum(f) * df)
        a *= (hs / 4.0) / math.sqrt(0.5 * float(np.sum(a * a)))
        self._set_components(f, a, rng.uniform(0.0, 2.0 * math.pi, len(f)))

    @classmethod
    def from_series(cls, t, eta, depth: float, f_range=None, g: float = 9.81, order: int = 1) -> "IrregularWave":
        """The components of a measured or designed surface record eta(t) at the maker (x = 0),
        uniformly sampled: its discrete Fourier series, so that ``eta(0, t)`` reproduces the
        record at its samples (and repeats with its length).  ``f_range`` [Hz] keeps only those
        frequencies (default: all but the mean)."""
        t = np.asarray(t, float)
        e = np.asarray(eta, float)
        if t.ndim != 1 or t.shape != e.shape or len(t) < 8:
            raise InputError(f"a surface record needs matching 1D t and eta of at least 8 samples (got {t.shape}, {e.shape})")
        dt = np.diff(t)
        if not np.all(dt > 0) or np.ptp(dt) > 1e-6 * dt.mean():
            raise InputError("the surface record must be sampled at uniform, increasing times "
                             f"(steps {dt.min():.6g} to {dt.max():.6g} s)")
        n = len(t)
        X = np.fft.rfft(e - e.mean())
        f = np.fft.rfftfreq(n, dt.mean())
        a = np.abs(X) * 2.0 / n
        if n % 2 == 0:
            a[-1] *= 0.5  # the Nyquist term is not doubled
        # eta = sum a cos(w (t - t0) + arg X) = sum a cos(k 0 - w t + phi) with phi = w t0 - arg X
        phase = 2.0 * np.pi * f * t[0] - np.angle(X)
        lo, hi = f_range if f_range is not None else (0.0, np.inf)
        keep = (f > 0.0) & (f >= lo) & (f <= hi) & (a > 1e-12 * a.max())  # round-off terms dropped
        if not keep.any():
            raise InputError(f"f_range = {f_range!r} keeps no frequency of the record")
        self = cls.__new__(cls)
        self.order = _check_order(order)
        m0 = 0.5 * float(np.sum(a[keep] ** 2))
        fk = f[keep]
        self.spectrum_name, self.hs, self.depth, self.g = "series", 4.0 * math.sqrt(m0), float(depth), g
        self.tp = 1.0 / float(fk[np.argmax(a[keep])])
        self.gamma, self.seed, self.f_range = float("nan"), None, (float(fk.min()), float(fk.max()))
        self.repeat = float(n * dt.mean())
        self._scale = float("nan")
        self._set_components(fk, a[keep], phase[keep])
        return self

    @classmethod
    def from_csv(cls, path, depth: float, f_range=None, g: float = 9.81, order: int = 1) -> "IrregularWave":
        """``from_series`` of a CSV file of two columns, time [s] and surface [m] at the maker
        (a header line is skipped), as CADMAS-SURF's matrix input gives the maker's record."""
        path = Path(path)
        try:
            rows = list(csv.reader(path.read_text().splitlines()))
        except OSError as exc:
            raise InputFileError(path, f"cannot be read ({exc.strerror})") from None
        vals = []
        for i, r in enumerate(rows):
            if not r or not "".join(r).strip():
                continue
            try:
                vals.append((float(r[0]), float(r[1])))
            except (ValueError, IndexError):
                if i == 0:
                    continue  # header
                raise InputFileError(path, f"line {i + 1}: {','.join(r)!r} is not two numbers (t [s], eta [m])") from None
        if len(vals) < 8:
            raise InputFileError(path, f"{len(vals)} samples: a surface record needs at least 8")
        v = np.array(vals)
        return cls.from_series(v[:, 0], v[:, 1], depth, f_range, g, order)

    def _set_components(self, f, a, phase):
        # the names the regular theories share (the maker, the hot start, the flow record use them)
        self.height, self.period = self.hs, self.tp
        self.wavelength = 2.0 * math.pi / linear_wavenumber(self.tp, self.depth, self.g)
        self.f = np.asarray(f, float)
        self.a = np.asarray(a, float)
        self.phase = np.asarray(phase, float)
        self.omega = 2.0 * np.pi * self.f
        self.k = np.array([linear_wavenumber(1.0 / fi, self.depth, self.g) for fi in self.f])
        self._second = None

    def with_drive_gain(self, f, gain) -> "IrregularWave":
        """The sea a wave maker is driven with to make this one where it lost height on the way:
        each component's amplitude times gain(f_i) (linear between the points (f [Hz], gain),
        the end values beyond), the phases kept.  ``hs``, ``height`` and ``spectrum`` stay this
        sea's (the target's), so a stepped sea scales the drive by the target's heights.  The
        gain comes from a calibration run (tisim.diagnostics.spectral.drive_gain), as a
        laboratory calibrates its paddle signal in the empty flume."""
        f = np.asarray(f, float)
        gain = np.asarray(gain, float)
        if f.ndim != 1 or f.shape != gain.shape or len(f) < 2 or np.any(np.diff(f) <= 0.0):
            raise InputError(f"a drive gain needs matching increasing frequencies and gains (got {f.shape}, {gain.shape})")
        out = IrregularWave.__new__(IrregularWave)
        out.__dict__.update(self.__dict__)
        out.a = self.a * np.interp(self.f, f, gain)
        out._second = None
        return out

    @property
    def second_order(self):
        """The bound second-order terms (tisim.flume.second_order.SecondOrder) of order 2, else None."""
        if self.order < 2:
            return None
        if self._second is None:
            from .second_order import SecondOrder

            self._second = SecondOrder(self.a, self.omega, self.k, self.phase, self.depth, self.g)
        return self._second

    def sea_at(self, t: float) -> "IrregularWave":
        """The sea in force at time t [s]: this one (a stepped sea's is its step's)."""
        return self

    @property
    def components(self) -> np.ndarray:
        """The components as a structured array of (f [Hz], a [m], phase [rad])."""
        out = np.zeros(len(self.f), dtype=[("f", float), ("a", float), ("phase", float)])
        out["f"], out["a"], out["phase"] = self.f, self.a, self.phase
        return out

    @property
    def tm02(self) -> float:
        """The mean period sqrt(m0 / m2) of the generated components [s] (Van der Meer's Tm)."""
        e = self.a * self.a
        return math.sqrt(float(np.sum(e)) / float(np.sum(e * self.f * self.f)))

    def spectrum(self, f):
        """The target spectrum S(f) [m^2/Hz], normalised so that 4 sqrt(m0) = hs."""
        if self.spectrum_name == "series":
            raise InputError("a wave made from a surface record has no analytic spectrum: analyse its record instead")
        return self._scale * _shape(self.spectrum_name, f, self.tp, self.gamma)

    def _theta(self, x, t):
        x = np.asarray(x, float)[..., None]
        t = np.asarray(t, float)[..., None]
        return self.k * x - self.omega * t + self.phase

    def linear_eta(self, x, t):
        """The first-order surface [m] at x [m], t [s] (broadcast): sum a cos th."""
        return np.sum(self.a * np.cos(self._theta(x, t)), axis=-1)

    def eta(self, x, t):
        """Surface elevation [m] at x [m], t [s] (broadcast); with order 2 the bound terms added."""
        out = self.linear_eta(x, t)
        return out + self.second_order.eta(x, t) if self.order >= 2 else out

    def linear_velocity(self, x, z, t):
        """The first-order (u, w) [m/s] at x, z [m], t [s].  Order 1: Airy per component, z
        stretched to the local surface (Wheeler 1970: z' = h (z + h) / (h + eta) - h), so that
        the kinematics above the still level stay bounded.  Order 2: Airy below the still level
        and its first-order Taylor continuation above, u(0) + z du/dz(0) (consistent at second
        order; Wheeler's stretching is not)."""
        x, z, t = np.broadcast_arrays(np.asarray(x, float), np.asarray(z, float), np.asarray(t, float))
        h = self.depth
        th = self._theta(x, t)
        if self.order >= 2:
            Y = (np.minimum(z, 0.0) + h)[..., None]
            above = np.maximum(z, 0.0)[..., None]
        else:
            zs = h * (z + h) / (h + self.linear_eta(x, t)) - h
            Y = (zs + h)[..., None]
            above = 0.0
        # cosh(kY)/sinh(kh) and sinh(kY)/sinh(kh) without overflow in deep water (Y <= h)
        common = self.a * self.omega * np.exp(self.k * (Y - h)) / (1.0 - np.exp(-2.0 * self.k * h))
        decay = np.exp(-2.0 * self.k * Y)
        ch, sh = common * (1.0 + decay), common * (1.0 - decay)
        # above the still level (order 2): d/dz of the cosh profile is k sinh, of the sinh k cosh
        ch, sh = ch + above * self.k * sh, sh + above * self.k * ch
        return np.sum(ch * np.cos(th), axis=-1), np.sum(sh * np.sin(th), axis=-1)

    def velocity(self, x, z, t):
        """(u, w) [m/s] at x, z [m] (z up from the still level), t [s]: ``linear_velocity``; with
        order 2 also the bound terms (taken at min(z, 0)) and the return current."""
        u, w = self.linear_velocity(x, z, t)
        if self.order < 2:
            return u, w
        s = self.second_order
        u2, w2 = s.velocity(x, z, t)
        return u + u2 + s.mean_current, w + w2

    def check_grid(self, dx: float, dz: float, points_per_wavelength: float = 20.0, cells_per_height: float = 2.0):
        """Refuse a sea the flume grid cannot carry: a component shorter than
        ``points_per_wavelength`` dx, or hs under ``cells_per_height`` dz (InputError with the numbers)."""
        shortest = float(2.0 * np.pi / self.k.max())
        if shortest < points_per_wavelength * dx:
            k_ok = 2.0 * np.pi / (points_per_wavelength * dx)  # the wave just long enough, by dispersion
            f_ok = math.sqrt(self.g * k_ok * math.tanh(k_ok * self.depth)) / (2.0 * np.pi)
            raise InputError(f"the shortest component ({shortest:.3g} m at {self.f.max():.4g} Hz) is under "
                             f"{points_per_wavelength:g} dx = {points_per_wavelength * dx:.3g} m; keep f <= "
                             f"{f_ok:.4g} Hz (f_range), or refine dx")
        if self.hs < cells_per_height * dz:
            raise InputError(f"hs = {self.hs:.3g} m is under {cells_per_height:g} dz = {cells_per_height * dz:.3g} m: "
                             "refine dz")


def _check_order(order) -> int:
    if order not in (1, 2):
        raise InputError(f"order = {order!r}: 1 (linear) or 2 (with the bound second-order waves)")
    return int(order)


class SteppedSea:
    """An irregular sea whose significant height is changed in steps, as a model test raises it
    (Aikawa et al. 2001: Hs from 1.0 to 3.0 m): the components of ``wave`` (drawn for its
    ``hs``) scaled by ``heights[k] / wave.hs`` in step k (and, for a maker, by ``drive(H)``'s
    gain at the height H in force: height [m] -> (f [Hz], gain), WaveMakerOptions.drive_row).  Step k (0-based) holds for
    t in [start + k duration, start + (k + 1) duration) [s]; the first also before ``start``,
    the last after its end.  At each step's start the factor passes from the old to the new
    height along a half cosine over ``transition`` [s] (default: one peak period), so the maker
    is never given a jump.  The sea is linear: a scaled sea is the same sea of another height.
    Every other attribute is ``wave``'s (``period`` is its tp, ``height`` its hs)."""

    def __init__(self, wave: IrregularWave, heights, start: float, duration: float, transition: float | None = None,
                 drive=None):
        heights = [float(h) for h in heights]
        if not heights or min(heights) <= 0.0 or not all(math.isfinite(h) for h in heights):
            raise InputError(f"steps = {heights!r}: give one or more positive heights [m]")
        if not (duration > 0.0 and math.isfinite(duration)):
            raise InputError(f"step_duration = {duration!r}: must be a positive number of seconds")
        self.wave, self.heights = wave, heights
        self.start, self.duration = float(start), float(duration)
        self.transition = float(wave.tp if transition is None else transition)
        self.drive = drive  # height [m] -> (f, gain) of the drive correction (WaveMakerOptions.drive_row), or None
        self._scaled_cache = {}

    def __getattr__(self, name):
        if name == "wave":   # not yet set (copy/pickle): no recursion
            raise AttributeError(name)
        return getattr(self.wave, name)

    def step_at(self, t: float) -> int:
        """The step (0-based) in force at time t [s]."""
        k = math.floor((float(t) - self.start) / self.duration) if t >= self.start else 0
        return int(min(max(k, 0), len(self.heights) - 1))

    def step_end(self, k: int) -> float:
        """The time [s] step k (0-based) ends (the next one's start)."""
        return self.start + (k + 1) * self.duration

    def factor(self, t: float) -> float:
        """heights[k] / hs at time t, the half-cosine passage from the previous step included."""
        k = self.step_at(t)
        new = self.heights[k] / self.wave.hs
        if k == 0 or self.transition <= 0.0:
            return new
        s = (float(t) - (self.start + k * self.duration)) / self.transition
        if s >= 1.0:
            return new
        old = self.heights[k - 1] / self.wave.hs
        return old + (new - old) * 0.5 * (1.0 - math.cos(math.pi * max(s, 0.0)))

    def _scaled(self, c: float) -> IrregularWave:
        w = self._scaled_cache.get(c)
        if w is None:
            w = IrregularWave.__new__(IrregularWave)
            w.__dict__.update(self.wave.__dict__)
            w.a = self.wave.a * c
            w.hs = w.height = self.wave.hs * c
            w._second = None if self.wave._second is None else self.wave._second.scaled(c)
            if self.drive is not None:   # the drive's gain at this height (a maker: the loss grows with it)
                w = w.with_drive_gain(*self.drive(w.hs))
            if len(self._scaled_cache) > 64:
                self._scaled_cache.clear()
            self._scaled_cache[c] = w
        return w

    def sea_at(self, t: float) -> IrregularWave:
        """The scaled sea (IrregularWave) in force at time t [s]."""
        return self._scaled(self.factor(float(t)))

    def _one_time(self, t):
        t = np.asarray(t, float)
        if t.ndim and np.ptp(t) > 0.0:
            raise InputError("a stepped sea is evaluated at one time per call")
        return float(t.flat[0]) if t.ndim else float(t)

    def eta(self, x, t):
        """Surface elevation [m] at x [m] and one time t [s]."""
        return self._scaled(self.factor(self._one_time(t))).eta(x, t)

    def velocity(self, x, z, t):
        """(u, w) [m/s] of the sea at time t's height (IrregularWave.velocity, Wheeler-stretched)."""
        return self._scaled(self.factor(self._one_time(t))).velocity(x, z, t)

    def check_grid(self, dx: float, dz: float, points_per_wavelength: float = 20.0, cells_per_height: float = 2.0):
        """IrregularWave.check_grid at the smallest step's height."""
        self._scaled(min(self.heights) / self.wave.hs).check_grid(dx, dz, points_per_wavelength, cells_per_height)
