"""Wave theories and wave-record analysis."""
import math
import warnings

import numpy as np
import pytest

from tisim.diagnostics.waves import goda_suzuki, least_squares_three_gauges, zero_crossing
from tisim.waves import LinearWave, StreamFunctionWave, Stokes5, WaveValidityWarning, linear_wavenumber

raschii = pytest.importorskip("raschii")


def test_stokes5_definition1_matches_raschii_at_the_papers_wave():
    """Independent implementation of Fenton (1985): raschii 2.0 StokesWave (zero Eulerian current)."""
    w = Stokes5(3.0, 7.0, 22.1, definition=1)
    r = raschii.StokesWave(height=3.0, depth=22.1, length=w.wavelength, N=5, g=9.81)
    assert r.period == pytest.approx(7.0, rel=1e-12), "same wavelength -> same period (the dispersion relation)"
    x = np.linspace(0.0, w.wavelength, 17)
    z = np.linspace(-22.0, -0.2, 17)
    assert np.allclose(w.eta(x, 0.3), r.surface_elevation(x, 0.3) - 22.1, rtol=0, atol=1e-6 * 1.5)
    v = r.velocity(x, z + 22.1, 0.3, all_points_wet=True)
    u, ww = w.velocity(x, z, 0.3)
    amp = np.abs(v).max()
    assert np.abs(u - v[:, 0]).max() < 1e-6 * amp and np.abs(ww - v[:, 1]).max() < 1e-6 * amp
    crest, trough = w.crest_trough()
    assert crest - trough == pytest.approx(3.0, rel=1e-12), "H = eta(0) - eta(pi) identically (cadmas.md 8.1)"


def test_stokes5_definition2_matches_raschii_shifted_by_its_mean_current():
    """The surface and the field of a Stokes wave of given k, H, d do not depend on the current
    criterion; only the frame does (Fenton 1985, section 2).  So definition 2 is raschii's wave of
    the same length seen from a frame moving with -u1, u1 = L/T - L/T_raschii, with the phase
    kx - 2 pi t / T: eta, u - u1 and w then agree to 1e-6 of their amplitudes."""
    w = Stokes5(3.0, 7.0, 22.1, definition=2)
    r = raschii.StokesWave(height=3.0, depth=22.1, length=w.wavelength, N=5, g=9.81)
    u1 = w.wavelength / 7.0 - w.wavelength / r.period
    assert w.mean_current == pytest.approx(u1, rel=1e-6), "Eulerian mean current of definition 2"
    x = np.linspace(0.0, w.wavelength, 17)
    z = np.linspace(-22.0, -0.2, 17)
    t, t_r = 0.3, 0.3 * r.period / 7.0  # same phase
    assert np.allclose(w.eta(x, t), r.surface_elevation(x, t_r) - 22.1, rtol=0, atol=1e-6 * 1.5)
    v = r.velocity(x, z + 22.1, t_r, all_points_wet=True)
    u, ww = w.velocity(x, z, t)
    amp = np.abs(v).max()
    assert np.abs(u - u1 - v[:, 0]).max() < 1e-6 * amp, "horizontal velocity in the frame of zero Eulerian current"
    assert np.abs(ww - v[:, 1]).max() < 1e-6 * amp


def test_stokes5_definition2_has_zero_mean_mass_transport():
    """Definition 2: the period-mean volume flux through a vertical section vanishes to the
    order of the theory (the fifth-order series is exact to O(eps^6); measured 3e-5 of the flux
    amplitude with eps = 0.128, eps^6 = 4.4e-6), with the return current u1 < 0."""
    w = Stokes5(3.0, 7.0, 22.1, definition=2)
    assert w.mean_current < 0.0
    t = np.linspace(0.0, w.period, 400, endpoint=False)
    flux = []
    for tt in t:
        eta = float(w.eta(0.0, tt))
        z = np.linspace(-w.depth, eta, 4001)
        u, _ = w.velocity(np.zeros_like(z), z, tt)
        flux.append(np.trapezoid(u, z))
    flux = np.array(flux)
    assert abs(flux.mean()) < 10 * w.eps ** 6 * np.abs(flux).max(), f"mean mass transport {flux.mean():.3e} m^2/s"
    w1 = Stokes5(3.0, 7.0, 22.1, definition=1)
    flux1 = np.mean([np.trapezoid(w1.velocity(np.zeros(2001), np.linspace(-22.1, float(w1.eta(0, tt)), 2001), tt)[0],
                                  np.linspace(-22.1, float(w1.eta(0, tt)), 2001)) for tt in t[::8]])
    assert flux1 > 100 * abs(flux.mean()), "definition 1 carries a mean mass flux (the Stokes drift); 2 cancels it"
    w1 = Stokes5(3.0, 7.0, 22.1, definition=1)
    assert w.wavelength == pytest.approx(73.72, abs=0.01) and w1.wavelength == pytest.approx(74.27, abs=0.01)
    assert w.celerity * w.period == pytest.approx(w.wavelength, rel=1e-12)


def test_validity_warnings():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        Stokes5(3.0, 7.0, 22.1)  # the paper's wave at the maker: no warning
    with pytest.warns(WaveValidityWarning, match="Ursell number"):
        Stokes5(3.0, 14.0, 7.6)
    with pytest.warns(WaveValidityWarning, match="breaking limit"):
        Stokes5(9.0, 7.0, 10.0)


def test_stream_function_wave_agrees_with_stokes5_where_both_hold():
    s = Stokes5(1.0, 7.0, 22.1, definition=2)
    f = StreamFunctionWave(1.0, 7.0, 22.1, definition=2, order=20)
    assert f.wavelength == pytest.approx(s.wavelength, rel=2e-3)
    assert f.mean_current == pytest.approx(s.mean_current, rel=0.05)
    x = np.linspace(0, s.wavelength, 9)
    assert np.allclose(f.eta(x, 0.0), s.eta(x, 0.0), atol=0.01)


def test_linear_wave_dispersion():
    k = linear_wavenumber(7.0, 22.1)
    assert 2 * math.pi / k == pytest.approx(73.146, abs=0.01), "validation.md section 0"
    w = LinearWave(0.1, 7.0, 22.1)
    assert (2 * math.pi / 7.0) ** 2 == pytest.approx(9.81 * w.k * math.tanh(w.k * 22.1), rel=1e-12)


def synthetic(aI, aR, k, T, xs, t):
    w = 2 * np.pi / T
    return [aI * np.cos(k * x - w * t + 0.3) + aR * np.cos(k * x + w * t + 1.1) for x in xs]


def test_goda_suzuki_and_three_gauges_recover_synthetic_amplitudes():
    T, L = 7.0, 73.15
    k = 2 * np.pi / L
    t = np.arange(0.0, 20 * T, 0.05)
    for dl in (0.1 * L, 0.25 * L, 0.4 * L):
        e1, e2 = synthetic(1.5, 0.15, k, T, [10.0, 10.0 + dl], t)
        r = goda_suzuki(t, e1, e2, dl, k, T)
        assert r["incident"] == pytest.approx(1.5, rel=1e-3) and r["reflected"] == pytest.approx(0.15, rel=1e-2)
    xs = [0.0, 0.13 * L, 0.31 * L]
    r3 = least_squares_three_gauges(t, synthetic(1.5, 0.15, k, T, xs, t), xs, k, T)
    assert r3["Kr"] == pytest.approx(0.1, rel=1e-2)


def test_zero_crossing_height_and_period():
    t = np.arange(0.0, 100.0, 0.01)
    e = 1.2 * np.cos(2 * np.pi * t / 7.0) + 0.3 * np.cos(4 * np.pi * t / 7.0 + 0.5) + 0.05
    zc = zero_crossing(t, e, 10.0, 90.0)
    assert zc["T"] == pytest.approx(7.0, rel=1e-3)
    assert zc["mean_level"] == pytest.approx(0.05, abs=2e-3)
    assert zc["H"] == pytest.approx(e[(t > 10) & (t < 90)].max() - e[(t > 10) & (t < 90)].min(), rel=2e-3)
