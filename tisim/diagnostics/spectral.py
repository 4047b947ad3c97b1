"""Analysis of irregular-wave gauge records: spectrum, spectral and zero-crossing parameters,
incident/reflected separation.

* :func:`spectrum` - one-sided variance density S(f) [m^2/Hz] by Welch's method (scipy).
* :func:`periodogram` - the same of the whole record, untapered: its integral over a band is
  the band's variance in the record exactly (Parseval), where Welch's tapered, overlapping
  segments weight the record unevenly (over a record of ~100 waves its Hm0 moved by up to 5 %
  with where the groups fell).
* :func:`spectral_parameters` - Hm0 = 4 sqrt(m0), Tp, Tm01 = m0/m1, Tm02 = sqrt(m0/m2),
  Tm-1,0 = m-1/m0 (m_n = integral of f^n S df).
* :func:`wave_statistics` - zero up-crossing H1/3, T1/3 (mean height and period of the highest
  third), H1/10, Hmax, mean height and period.
* :func:`separate_irregular` - Mansard & Funke (1980) per frequency of the record's Fourier
  series over three or more gauges: incident and reflected spectra, Hm0 of each, K_r.
* :func:`sea_state` - all of a gauge's figures over a window, with the long-wave part below
  the generated band.

A record sampled at uneven times (the flume's automatic step) is first interpolated linearly
onto a uniform one at its median step.
"""
from __future__ import annotations

import math

import numpy as np

from .waves import incident_reflected_fit, zero_crossing


def uniform(t, eta):
    """(t, eta) on uniform times at the record's median step (linear interpolation), unchanged
    when already uniform."""
    t = np.asarray(t, float)
    eta = np.asarray(eta, float)
    dt = np.diff(t)
    if len(t) < 8 or not np.all(dt > 0):
        raise ValueError("a record needs at least 8 samples at increasing times")
    if np.ptp(dt) <= 1e-9 * dt.mean():
        return t, eta
    step = float(np.median(dt))
    tu = t[0] + step * np.arange(int(np.floor((t[-1] - t[0]) / step)) + 1)
    return tu, np.interp(tu, t, eta)


def spectrum(t, eta, segments: int = 8, overlap: float = 0.5):
    """Welch estimate (Hann window, ``segments`` segments of equal length overlapping by
    ``overlap``, mean removed) of the one-sided variance density: (f [Hz], S [m^2/Hz]).
    Its integral is the variance of eta; more segments: smoother, coarser in f."""
    from scipy.signal import welch

    t, eta = uniform(t, eta)
    n = len(t)
    nper = int(n / (1 + (segments - 1) * (1 - overlap)))
    f, S = welch(eta, fs=1.0 / (t[1] - t[0]), window="hann", nperseg=nper, noverlap=int(overlap * nper),
                 detrend="constant", scaling="density")
    return f, S


def periodogram(t, eta):
    """The untapered periodogram of the whole record (mean removed): (f [Hz], S [m^2/Hz]) with
    sum(S) df = the record's variance (Parseval); the frequencies are the harmonics of the
    record's length, so a periodic sea analysed over its repeat period is exact."""
    t, eta = uniform(t, eta)
    n = len(t)
    e = eta - eta.mean()
    X = np.fft.rfft(e)
    f = np.fft.rfftfreq(n, t[1] - t[0])
    df = f[1] - f[0]
    power = np.abs(X) ** 2 * 2.0 / (n * n)   # the variance of each harmonic, a^2 / 2
    power[0] = 0.0
    if n % 2 == 0:
        power[-1] *= 0.5                    # the Nyquist term is not doubled
    return f, power / df


def band_moments(f, S, f_range=None) -> dict:
    """Spectral moments m_n = sum f^n S df (n = -1, 0, 1, 2) of a periodogram over ``f_range``
    [Hz] (rectangle rule: exact for a periodogram, whose bins are its harmonics)."""
    f = np.asarray(f, float)
    S = np.asarray(S, float)
    df = f[1] - f[0]
    lo, hi = f_range if f_range is not None else (0.0, np.inf)
    eps = 1e-6 * df   # a band edge on a harmonic keeps it despite round-off
    sel = (f > 0.0) & (f >= lo - eps) & (f <= hi + eps)
    return {n: float(np.sum(S[sel] * f[sel] ** n) * df) for n in (-1, 0, 1, 2)}


def spectral_parameters(f, S, f_range=None) -> dict:
    """Hm0 [m], Tp [s] (peak of S, and the S^4-weighted peak period Tp_w, less sensitive to the
    estimate's noise), Tm01, Tm02, Tm-1,0 [s] of S(f) over ``f_range`` [Hz] (default: f > 0)."""
    f = np.asarray(f, float)
    S = np.asarray(S, float)
    lo, hi = f_range if f_range is not None else (0.0, np.inf)
    sel = (f > 0.0) & (f >= lo) & (f <= hi)
    f, S = f[sel], S[sel]
    m = {n: float(np.trapezoid(S * f ** n, f)) for n in (-1, 0, 1, 2)}
    fp = float(f[np.argmax(S)])
    fw = float(np.trapezoid(f * S ** 4, f) / np.trapezoid(S ** 4, f))
    return dict(Hm0=4.0 * np.sqrt(m[0]), Tp=1.0 / fp, Tp_w=1.0 / fw, Tm01=m[0] / m[1], Tm02=np.sqrt(m[0] / m[2]),
                Tm_10=m[-1] / m[0], m0=m[0])


def wave_statistics(t, eta, t_start: float = -np.inf, t_end: float = np.inf) -> dict:
    """Zero up-crossing statistics of the record in [t_start, t_end]: H1/3 and T1/3 (the mean
    height and mean period of the highest third of the waves), H1/10, Hmax [m], Hmean, Tmean [s],
    the number of waves."""
    zc = zero_crossing(t, eta, t_start, t_end)
    H, T = zc["heights"], zc["periods"]
    if len(H) < 3:
        raise ValueError(f"{len(H)} waves in the record: wave statistics need at least 3")
    order = np.argsort(H)[::-1]
    third, tenth = order[:max(1, len(H) // 3)], order[:max(1, len(H) // 10)]
    return dict(H13=float(H[third].mean()), T13=float(T[third].mean()), H110=float(H[tenth].mean()),
                Hmax=float(H.max()), Hmean=float(H.mean()), Tmean=float(T.mean()), n=len(H))


def separate_irregular(t, etas, positions, depth: float, f_range=None, g: float = 9.81,
                       max_condition: float = 5.0) -> dict:
    """Incident and reflected waves from gauges at ``positions`` [m] along +x (Mansard & Funke
    1980): for each frequency of the records' Fourier series the two complex amplitudes that fit
    every gauge best, X_j = Z_I exp(-i k x_j) + Z_R exp(+i k x_j), k from linear dispersion.
    Frequencies at which the gauges cannot tell the two apart (condition number of the fit above
    ``max_condition``: spacings near half-wavelength multiples) take the spectra interpolated
    from their neighbours.  Returns f [Hz], S_incident, S_reflected [m^2/Hz] (raw periodograms),
    Hm0_incident, Hm0_reflected [m], Kr = Hm0_R / Hm0_I, the fraction of frequencies
    interpolated, and the complex amplitudes Z_incident, Z_reflected [m] of each frequency's
    harmonic at the record's first time (NaN where interpolated)."""
    from ..flume.waves import linear_wavenumber

    x = np.asarray(positions, float)
    if len(x) < 3:
        raise ValueError(f"{len(x)} gauges: the separation needs three or more")
    recs = [uniform(t, e) for e in etas]
    n = min(len(r[0]) for r in recs)
    tt = recs[0][0][:n]
    E = np.array([r[1][:n] - r[1][:n].mean() for r in recs])
    dt = tt[1] - tt[0]
    X = np.fft.rfft(E, axis=1) * 2.0 / n
    f = np.fft.rfftfreq(n, dt)
    df = f[1] - f[0]
    lo, hi = f_range if f_range is not None else (df, f[-1])
    use = (f > 0) & (f >= lo) & (f <= hi)
    SI, SR = np.full(len(f), np.nan), np.full(len(f), np.nan)
    ZI, ZR = np.full(len(f), np.nan, complex), np.full(len(f), np.nan, complex)
    for j in np.nonzero(use)[0]:
        Z = incident_reflected_fit(X[:, j], x, linear_wavenumber(1.0 / f[j], depth, g), max_condition)
        if Z is None:
            continue
        ZI[j], ZR[j] = Z
        SI[j], SR[j] = abs(Z[0]) ** 2 / (2.0 * df), abs(Z[1]) ** 2 / (2.0 * df)
    good = use & np.isfinite(SI)
    if not good.any():
        raise ValueError("no frequency in f_range is resolved by these gauge spacings")
    for S in (SI, SR):
        S[use & ~good] = np.interp(f[use & ~good], f[good], S[good])
    hI = 4.0 * np.sqrt(np.sum(SI[use]) * df)
    hR = 4.0 * np.sqrt(np.sum(SR[use]) * df)
    return dict(f=f[use], S_incident=SI[use], S_reflected=SR[use], Hm0_incident=float(hI), Hm0_reflected=float(hR),
                Kr=float(hR / hI), interpolated=float(1.0 - good.sum() / use.sum()), Z_incident=ZI[use],
                Z_reflected=ZR[use])


def sea_state(t, eta, t_start: float, t_end: float = np.inf, band=None, segments: int = 8) -> dict:
    """A gauge record's sea state over [t_start, t_end]: Hm0 = 4 sqrt(m0), Tm01, Tm02, Tm-1,0
    over ``band`` (f_lo, f_hi) [Hz] (the generated band; default all f) from the moments of the
    whole record's :func:`periodogram` (m0 the band's variance in the record), Tp and Tp_w from
    the Welch :func:`spectrum` of ``segments`` segments (a peak needs the smoothing), the
    zero-crossing statistics of :func:`wave_statistics`, and ``Hm0_long`` = 4 sqrt(m0) below f_lo
    (long waves the maker did not ask for: free or bound subharmonics).  Also the Welch spectrum
    itself (``f``, ``S``) and ``Hm0_welch``, the Hm0 of its integral."""
    t = np.asarray(t, float)
    eta = np.asarray(eta, float)
    sel = (t >= t_start) & (t <= t_end)
    f, S = spectrum(t[sel], eta[sel], segments=segments)
    out = spectral_parameters(f, S, band)
    out["Hm0_welch"] = out["Hm0"]
    fr, Sr = periodogram(t[sel], eta[sel])
    m = band_moments(fr, Sr, band)
    out.update(Hm0=4.0 * np.sqrt(m[0]), Tm01=m[0] / m[1], Tm02=np.sqrt(m[0] / m[2]), Tm_10=m[-1] / m[0], m0=m[0])
    out.update(wave_statistics(t, eta, t_start, t_end))
    lo = band[0] if band is not None else 0.0
    df = fr[1] - fr[0]
    out["Hm0_long"] = float(4.0 * np.sqrt(band_moments(fr, Sr, (0.0, lo - 0.5 * df))[0])) if lo > df else 0.0
    out["f"], out["S"] = f, S
    return out


def drive_gain(f, spectra, targets, edges, previous=None):
    """The wave maker's drive correction from a calibration run in the empty flume, as a
    laboratory calibrates its paddle signal: in each frequency bin [edges[j], edges[j + 1]) [Hz]
    the amplitude gain sqrt(sum S_target / sum S) of the measured spectra ``spectra`` against the
    target sea's ``targets`` at the same gauges, over the same window and estimator (lists, one
    per gauge, on the frequencies ``f``: the gauges are pooled), times the gain the run was
    already driven with, ``previous`` = (f, gain) (an iteration).  Returns (bin centres [Hz],
    gains), for ``flume.waves.drive_f`` and ``drive_gain``.  The correction holds for the grid,
    step, height and period it was measured at: the flume's loss grows with the height."""
    f = np.asarray(f, float)
    edges = np.asarray(edges, float)
    if edges.ndim != 1 or len(edges) < 3 or np.any(np.diff(edges) <= 0.0):
        raise ValueError(f"drive_gain: edges must be at least 3 increasing frequencies (got {edges!r})")
    S = np.sum([np.asarray(s, float) for s in spectra], axis=0)
    St = np.sum([np.asarray(s, float) for s in targets], axis=0)
    if S.shape != f.shape or St.shape != f.shape:
        raise ValueError(f"drive_gain: spectra of shape {S.shape} and targets {St.shape} on {f.shape} frequencies")
    centres, gains = [], []
    # a harmonic on an edge goes to the bin above it, the band's top one into the last bin (no
    # round-off decides: the tolerance band_moments uses)
    eps = 1e-6 * (f[1] - f[0]) if len(f) > 1 else 0.0
    for j, (lo, hi) in enumerate(zip(edges[:-1], edges[1:])):
        sel = (f >= lo - eps) & ((f <= hi + eps) if j == len(edges) - 2 else (f < hi - eps))
        if not sel.any() or S[sel].sum() <= 0.0:
            raise ValueError(f"drive_gain: no measured energy in the bin {lo:g}-{hi:g} Hz; widen it")
        centres.append(0.5 * (lo + hi))
        gains.append(math.sqrt(St[sel].sum() / S[sel].sum()))
    centres, gains = np.array(centres), np.array(gains)
    if previous is not None:
        gains = gains * np.interp(centres, np.asarray(previous[0], float), np.asarray(previous[1], float))
    return centres, gains
