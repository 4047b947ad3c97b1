"""Irregular waves (issue 15, parts 1 and 3): spectra, the seeded component sea, its kinematics,
and the analysis of records, each against a closed form or a synthetic record whose answer is
known.  Pure numpy: no flume."""
import math

import numpy as np
import pytest

from tisim.diagnostics.spectral import separate_irregular, spectral_parameters, spectrum, wave_statistics
from tisim.errors import InputError
from tisim.waves import IrregularWave, LinearWave

DEPTH = 22.1


@pytest.mark.parametrize("name, gamma", [("jonswap", 1.0), ("jonswap", 3.3), ("jonswap", 7.0),
                                         ("pierson_moskowitz", 3.3), ("bretschneider_mitsuyasu", 3.3)])
def test_spectrum_is_normalised_to_hs_and_peaks_at_tp(name, gamma):
    """4 sqrt(m0) = hs to 1e-5 (the issue asks 1e-3; measured 3.5e-6, integrated independently on
    a finer grid than the normaliser's) and the peak of S(f) at 1/tp within 0.2 % (Goda's B-M
    form peaks at 1.0496 T1/3, taken as 1.05: measured 0.04 %)."""
    w = IrregularWave(name, 3.0, 9.0, DEPTH, gamma=gamma)
    f = np.linspace(1e-5, 4.0, 800_001)
    S = w.spectrum(f)
    hm0 = 4.0 * math.sqrt(np.trapezoid(S, f))
    assert abs(hm0 / 3.0 - 1) < 1e-5, f"{name}: 4 sqrt(m0) = {hm0:.5f} m, hs = 3 m"
    fp = f[np.argmax(S)]
    assert abs(fp * 9.0 - 1) < 2e-3, f"{name}: peak at {1 / fp:.3f} s, tp = 9 s"


def test_jonswap_with_gamma_one_is_pierson_moskowitz():
    f = np.linspace(0.02, 1.0, 2000)
    a = IrregularWave("jonswap", 2.0, 8.0, DEPTH, gamma=1.0).spectrum(f)
    b = IrregularWave("pierson_moskowitz", 2.0, 8.0, DEPTH).spectrum(f)
    assert np.max(np.abs(a - b)) < 1e-12 * b.max()


def test_components_carry_the_variance_and_a_seed_reproduces_the_sea():
    """sum a^2/2 = hs^2/16 exactly; the same seed gives the same components and surface, another
    seed another sea; frequencies lie in f_range."""
    w1 = IrregularWave("jonswap", 3.0, 9.0, DEPTH, seed=5)
    w2 = IrregularWave("jonswap", 3.0, 9.0, DEPTH, seed=5)
    w3 = IrregularWave("jonswap", 3.0, 9.0, DEPTH, seed=6)
    c = w1.components
    assert abs(0.5 * np.sum(c["a"] ** 2) - 9.0 / 16.0) < 1e-12
    assert np.array_equal(c, w2.components)
    t = np.linspace(0, 600, 3001)
    assert np.array_equal(w1.eta(0.0, t), w2.eta(0.0, t))
    assert np.abs(w1.eta(0.0, t) - w3.eta(0.0, t)).max() > 0.5
    assert c["f"].min() >= 0.5 / 9.0 and c["f"].max() <= 3.0 / 9.0


def test_long_record_gives_back_hs_tp_and_the_spectrum():
    """A 1000-wave record of the sea at x = 0 (dt = tp/20): the analysed Hm0 within 1.5 % of hs
    (the issue asks 3 %; seeds 1-3 measured +0.2, +0.2, -0.3 %: a finite record's sampling
    scatter), Tp (S^4-weighted) within 2 % (-0.9 %), the Welch energy over 0.8-1.5 fp within 5 %
    of the target's (+1.5 %), H1/3 / Hm0 in [0.94, 0.99] (0.966; Goda: ~0.95 for a broad
    deep-water sea, Rayleigh's narrow-band 1.0)."""
    w = IrregularWave("jonswap", 3.0, 9.0, DEPTH, seed=1, components=400)
    t = np.arange(0.0, 9000.0, 0.45)
    eta = w.eta(0.0, t)
    f, S = spectrum(t, eta, segments=16)
    p = spectral_parameters(f, S)
    assert abs(p["Hm0"] / 3.0 - 1) < 0.015, f"Hm0 {p['Hm0']:.3f} m for hs = 3 m"
    assert abs(p["Tp_w"] / 9.0 - 1) < 0.02, f"Tp {p['Tp_w']:.2f} s for tp = 9 s"
    band = (f > 0.8 / 9) & (f < 1.5 / 9)
    ratio = np.trapezoid(S[band], f[band]) / np.trapezoid(w.spectrum(f[band]), f[band])
    assert abs(ratio - 1) < 0.05, f"energy near the peak {ratio:.3f} of the target's"
    st = wave_statistics(t, eta)
    assert 0.94 < st["H13"] / p["Hm0"] < 0.99, f"H1/3 / Hm0 = {st['H13'] / p['Hm0']:.3f}"
    assert st["Hmax"] > st["H110"] > st["H13"] > st["Hmean"]


def test_analysis_of_a_sinusoid_has_the_closed_form_answers():
    """eta = a cos(2 pi t / T): Hm0 = 4 sqrt(a^2/2), Tp = Tm01 = Tm02 = Tm-1,0 = T, H1/3 = Hmax = 2a,
    T1/3 = T (the Welch estimate's leakage leaves Tm02 and Tm-1,0 5e-5 off)."""
    a, T = 1.3, 8.0
    t = np.arange(0.0, 200 * T, T / 40)
    eta = a * np.cos(2 * np.pi * t / T)
    f, S = spectrum(t, eta, segments=4)
    p = spectral_parameters(f, S)
    assert abs(p["Hm0"] / (4 * math.sqrt(a * a / 2)) - 1) < 1e-6
    for key in ("Tp", "Tp_w", "Tm01", "Tm02", "Tm_10"):
        assert abs(p[key] / T - 1) < 5e-4, f"{key} = {p[key]:.3f} s for T = {T} s"
    st = wave_statistics(t, eta)
    assert abs(st["H13"] / (2 * a) - 1) < 1e-3 and abs(st["Hmax"] / (2 * a) - 1) < 1e-3
    assert abs(st["T13"] / T - 1) < 1e-6


def test_one_component_sea_is_the_airy_wave():
    """A sea of one component (a record that is one sinusoid) moves as LinearWave: surface and
    (u, w) below the still level to 1e-9."""
    lw = LinearWave(2.0, 10.0, DEPTH)
    t = np.arange(0.0, 100.0, 0.5)  # 10 periods: the Fourier series holds one frequency
    w = IrregularWave.from_series(t, lw.eta(0.0, t), DEPTH)
    assert len(w.components) == 1 and abs(w.f[0] - 0.1) < 1e-12
    x, z, tt = np.meshgrid([0.0, 13.0, 40.0], [-20.0, -5.0, -0.5], [3.0, 7.7])
    # Wheeler's stretching maps z to zs = h (z + h)/(h + eta) - h before the Airy profile
    assert np.abs(w.eta(x, tt) - lw.eta(x, tt)).max() < 1e-9
    u, ww = w.velocity(x, z, tt)
    zs = DEPTH * (z + DEPTH) / (DEPTH + lw.eta(x, tt)) - DEPTH
    ul, wl = lw.velocity(x, zs, tt)
    assert np.abs(u - ul).max() < 1e-9 and np.abs(ww - wl).max() < 1e-9


def test_surface_record_is_reproduced_from_its_series_and_csv(tmp_path):
    """A sea made from a record reproduces the record at its samples (its discrete Fourier series),
    from arrays and from a CSV with a header; a malformed CSV is refused with the line."""
    t = np.arange(0.0, 300.0, 0.25)
    eta = IrregularWave("jonswap", 2.0, 8.0, DEPTH, seed=3).eta(0.0, t)
    w = IrregularWave.from_series(t + 50.0, eta, DEPTH)
    assert np.abs(w.eta(0.0, t + 50.0) - (eta - eta.mean())).max() < 1e-9
    p = tmp_path / "maker.csv"
    p.write_text("t,eta\n" + "\n".join(f"{a:.17g},{b:.17g}" for a, b in zip(t, eta)))
    wc = IrregularWave.from_csv(p, DEPTH)
    assert np.abs(wc.eta(0.0, t) - (eta - eta.mean())).max() < 1e-9
    bad = tmp_path / "bad.csv"
    bad.write_text("t,eta\n0,0\n0.25,x\n")
    with pytest.raises(InputError, match="line 3"):
        IrregularWave.from_csv(bad, DEPTH)


def test_separation_recovers_a_known_reflection():
    """Incident JONSWAP sea plus a reflected one of 0.3 its height (independent phases) at three
    gauges 0, 5.5, 13 m: K_r within 3 % of 0.3, incident Hm0 within 3 % of the record's
    (measured +1.4 % and +1.1 %; seeds 1-4 +0.2 … +0.8 %: the components' leakage between the
    record's frequencies), under 10 % of the frequencies interpolated (5.4 %)."""
    inc = IrregularWave("jonswap", 2.0, 8.0, DEPTH, seed=11, components=300)
    ref = IrregularWave("jonswap", 0.6, 8.0, DEPTH, seed=12, components=300)
    t = np.arange(0.0, 4000.0, 0.4)
    xs = [0.0, 5.5, 13.0]
    # the reflected sea travels toward -x: eta_R(x, t) = its eta(-x, t)
    etas = [inc.eta(x, t) + ref.eta(-x, t) for x in xs]
    s = separate_irregular(t, etas, xs, DEPTH, f_range=(0.5 / 8, 3.0 / 8))
    assert abs(s["Kr"] / 0.3 - 1) < 0.03, f"K_r = {s['Kr']:.4f}, built with 0.3"
    h_inc = 4 * math.sqrt(0.5 * np.sum(inc.a ** 2))
    assert abs(s["Hm0_incident"] / h_inc - 1) < 0.03
    assert s["interpolated"] < 0.1


def test_a_sea_the_grid_cannot_carry_is_refused_with_the_numbers():
    w = IrregularWave("jonswap", 3.0, 9.0, DEPTH)
    w.check_grid(0.5, 0.25)  # the shortest component (3 fp, 3 s) is 14 m long: 28 cells
    with pytest.raises(InputError, match=r"under 20 dx = 20 m; keep f <= "):  # the paper's dx = 1 m: narrow f_range
        w.check_grid(1.0, 0.25)
    with pytest.raises(InputError, match=r"under 20 dx = 40 m"):
        w.check_grid(2.0, 0.25)
    with pytest.raises(InputError, match=r"hs = 3 m is under 2 dz = 4 m"):
        w.check_grid(0.1, 2.0)
    with pytest.raises(InputError, match="spectrum = 'tma'"):
        IrregularWave("tma", 3.0, 9.0, DEPTH)
    with pytest.raises(InputError, match="hs = -1"):
        IrregularWave("jonswap", -1.0, 9.0, DEPTH)


def test_sea_state_splits_the_band_from_the_long_waves():
    """sea_state on a record of known parts: two waves in the band (a = 0.5 m at 0.14 Hz, 0.3 m
    at 0.17 Hz) and a long wave (0.1 m at 0.02 Hz) below it, 1 h at 10 Hz: Hm0 over the band
    4 sqrt((0.5^2 + 0.3^2)/2) = 1.649 m and the long-wave Hm0 4 sqrt(0.1^2/2) = 0.283 m.  The
    frequencies lie on the 800 s segments' bins, so both come out exact to rounding (measured
    1e-16): asserted to 1e-9."""
    from tisim.diagnostics.spectral import sea_state

    t = np.arange(0.0, 3600.0, 0.1)
    eta = 0.5 * np.cos(2 * np.pi * 0.14 * t) + 0.3 * np.cos(2 * np.pi * 0.17 * t + 1.0) \
        + 0.1 * np.cos(2 * np.pi * 0.02 * t + 2.0)
    s = sea_state(t, eta, 0.0, band=(0.07, 0.3), segments=8)
    assert s["Hm0"] == pytest.approx(4 * np.sqrt((0.25 + 0.09) / 2), rel=1e-9), s["Hm0"]
    assert s["Hm0_long"] == pytest.approx(4 * np.sqrt(0.01 / 2), rel=1e-9), s["Hm0_long"]
    assert s["n"] > 400 and s["Hmax"] > s["H13"] > 0


def test_a_periodic_sea_repeats_and_a_record_of_its_period_holds_hs():
    """``repeat`` = T_R: the components are the harmonics n / T_R in f_range, the surface repeats
    after T_R (to 1e-9 m), and sea_state over one repeat period gives Hm0 = hs to 1e-9 at every x
    (the periodogram's bins are the components'), where the random-frequency sea's Welch Hm0 over
    the same window falls 4-7 % short at the calibration case's gauges (measured 2.87, 2.81, 2.79 m
    of 3 m: its record samples the groups).  Fewer than 10 harmonics in the band are refused."""
    from tisim.diagnostics.spectral import sea_state

    w = IrregularWave("jonswap", 3.0, 7.0, DEPTH, seed=1, f_range=(0.07, 0.275), repeat=600.0)
    n = w.f * 600.0
    assert np.allclose(n, np.round(n), atol=1e-9) and len(w.f) == 124, "harmonics of 1/600 s from 0.07 to 0.275 Hz"
    assert abs(0.5 * np.sum(w.a ** 2) - 9.0 / 16.0) < 1e-12
    t = 100.0 + 0.1 * np.arange(6000)          # 100 .. 699.9 s: one repeat period
    for x in (0.0, 73.15, 219.44):
        assert np.abs(w.eta(x, t + 600.0) - w.eta(x, t)).max() < 1e-9, "the sea repeats after T_R"
        s = sea_state(t, w.eta(x, t), 100.0, band=(0.07, 0.275))
        assert abs(s["Hm0"] / 3.0 - 1.0) < 1e-9, f"x = {x} m: Hm0 {s['Hm0']:.6f} m over one repeat period, hs 3 m"
    r = IrregularWave("jonswap", 3.0, 7.0, DEPTH, seed=1, f_range=(0.07, 0.275))
    welch = [sea_state(t, r.eta(x, t), 100.0, band=(0.07, 0.275))["Hm0_welch"] for x in (73.15, 146.29, 219.44)]
    assert max(welch) < 0.97 * 3.0, f"the random-frequency sea's record: Welch Hm0 {welch} (sampling)"
    with pytest.raises(InputError, match="harmonics"):
        IrregularWave("jonswap", 3.0, 7.0, DEPTH, f_range=(0.1, 0.2), repeat=50.0)


def test_the_periodogram_carries_the_records_variance():
    """Parseval: the untapered periodogram integrates to the record's variance to 1e-12 (odd
    and even lengths), and a band's moment is the variance of that band's harmonics."""
    from tisim.diagnostics.spectral import band_moments, periodogram

    rng = np.random.default_rng(3)
    for n in (4000, 4001):
        t = 0.25 * np.arange(n)
        e = rng.normal(0.0, 0.7, n) + 0.4 * np.cos(2 * np.pi * 40 / (n * 0.25) * t)
        f, S = periodogram(t, e)
        assert abs(band_moments(f, S)[0] / np.var(e) - 1) < 1e-12
    t = 0.1 * np.arange(6000)
    e = 0.5 * np.cos(2 * np.pi * 0.05 * t) + 0.2 * np.sin(2 * np.pi * 0.2 * t)
    f, S = periodogram(t, e)
    assert abs(band_moments(f, S, (0.1, 0.3))[0] - 0.02) < 1e-12, "the band holds 0.2^2 / 2"


def test_stepped_sea_has_each_steps_height_and_no_jump():
    """SteppedSea (revetment_stepwise's maker): inside step k the surface and the velocities are
    the hs sea's times heights[k] / hs exactly (a linear sea); the passages are continuous (a
    half cosine over one tp); Hm0 of each step's long synthetic record is its height within 3 %."""
    from tisim.flume.irregular import SteppedSea

    base = IrregularWave("jonswap", 3.0, 7.0, DEPTH, components=200, seed=1, f_range=(0.07, 0.275))
    heights = [1.0, 2.0, 3.0]
    sea = SteppedSea(base, heights, start=20.0, duration=600.0)
    for t, k in ((5.0, 0), (300.0, 0), (640.0, 1), (1300.0, 2), (5000.0, 2)):
        assert sea.step_at(t) == k
        c = heights[k] / 3.0
        assert sea.eta(12.0, t) == pytest.approx(c * base.eta(12.0, t), rel=1e-12, abs=1e-15)
        u, w = sea.velocity(0.0, -3.0, t)
        ref = IrregularWave("jonswap", heights[k], 7.0, DEPTH, components=200, seed=1, f_range=(0.07, 0.275))
        ur, wr = ref.velocity(0.0, -3.0, t)
        assert (u, w) == (pytest.approx(float(ur), rel=1e-9, abs=1e-12), pytest.approx(float(wr), rel=1e-9, abs=1e-12)), \
            "the scaled sea's velocity is the same sea generated at that height (Wheeler stretching included)"
    # the passage into step 1 at t = 620 s: continuous, monotone factor over one tp
    ts = np.linspace(619.0, 628.0, 901)
    fac = np.array([sea.factor(t) for t in ts])
    assert np.all(np.diff(fac) >= -1e-15) and fac[0] == pytest.approx(1 / 3) and fac[-1] == pytest.approx(2 / 3)
    assert np.max(np.abs(np.diff(fac))) < 2.0 * (1 / 3) * (math.pi / 2) * (ts[1] - ts[0]) / 7.0, "a jump in the factor"
    for k, (a, b) in enumerate(((20.0, 620.0), (627.0, 1220.0), (1227.0, 1820.0))):
        t = np.arange(a, b, 0.25)
        eta = np.array([sea.eta(0.0, ti) for ti in t])
        hm0 = 4.0 * eta.std()
        assert abs(hm0 / heights[k] - 1) < 0.03, f"step {k}: Hm0 = {hm0:.3f} m, height {heights[k]} m"
    with pytest.raises(InputError, match="one time per call"):
        sea.eta(0.0, np.array([1.0, 700.0]))
    with pytest.raises(InputError, match="2 dz"):
        SteppedSea(base, [0.4, 3.0], 0.0, 100.0).check_grid(1.0, 0.25)


def test_drive_gain_recovers_a_known_loss_and_iterates():
    """The wave maker's drive correction (a laboratory's paddle calibration): a measured spectrum
    that lost a known amplitude fraction per bin gives that fraction's inverse back exactly
    (sqrt of the bins' energy ratio, three gauges pooled), and a run already driven with a gain
    returns the product (the next iteration)."""
    from tisim.diagnostics.spectral import drive_gain

    f = np.linspace(0.0, 0.35, 351)
    target = IrregularWave("jonswap", 3.0, 7.0, DEPTH).spectrum(f)
    edges = np.array([0.07, 0.12, 0.17, 0.22, 0.275])
    loss = np.array([0.99, 0.96, 0.90, 0.80])            # amplitude kept in each bin
    kept = np.ones_like(f)
    for j in range(4):   # a frequency on an edge belongs to the bin above it, the band's top to the last bin
        top = (f <= edges[j + 1] + 1e-9) if j == 3 else (f < edges[j + 1] - 1e-9)
        kept[(f >= edges[j] - 1e-9) & top] = loss[j]
    gauges = [target * kept ** 2 * s for s in (0.97, 1.0, 1.03)]   # pooled: the gauges' spread cancels
    centres, gain = drive_gain(f, gauges, [target * s for s in (0.97, 1.0, 1.03)], edges)
    np.testing.assert_allclose(centres, 0.5 * (edges[:-1] + edges[1:]))
    np.testing.assert_allclose(gain, 1.0 / loss, rtol=1e-12, err_msg="the gain must undo the amplitude lost per bin")
    _, again = drive_gain(f, gauges, [target] * 3, edges, previous=(centres, np.full(4, 1.1)))
    np.testing.assert_allclose(again, 1.1 * np.sqrt(3.0 / sum((0.97, 1.0, 1.03))) / loss, rtol=1e-12)
    with pytest.raises(ValueError, match="no measured energy in the bin 0.3-0.35 Hz"):
        drive_gain(f, [np.where(f < 0.3, target, 0.0)], [target], [0.07, 0.3, 0.35])


def test_a_drive_gain_scales_the_made_sea_and_leaves_the_target():
    """with_drive_gain: each component's amplitude times gain(f_i) (linear between the points,
    end values beyond), the phases and frequencies kept; hs, height and the target spectrum stay
    the uncorrected sea's (a stepped sea scales the drive by the target's heights).  Through the
    case options: the maker's wave (make(drive=True)) carries the gain, the analysis's target
    (make()) does not."""
    from tisim.case import load_case

    sea = IrregularWave("jonswap", 3.0, 7.0, DEPTH, seed=1, f_range=(0.07, 0.275), repeat=600.0)
    pts, gains = (0.1, 0.2), (1.0, 1.5)
    drive = sea.with_drive_gain(pts, gains)
    want = np.interp(sea.f, pts, gains)
    np.testing.assert_allclose(drive.a / sea.a, want, rtol=1e-12)
    assert want.min() == 1.0 and want.max() == 1.5, "the end values hold beyond the points"
    np.testing.assert_array_equal(drive.phase, sea.phase)
    np.testing.assert_array_equal(drive.f, sea.f)
    assert (drive.hs, drive.height) == (sea.hs, sea.height)
    np.testing.assert_array_equal(drive.spectrum(sea.f), sea.spectrum(sea.f))
    over = {"flume": {"waves": {"drive_f": list(pts), "drive_gain": list(gains)}}}
    w = load_case("irregular_calibration", quick=True, overrides=over).options.flume.waves
    made, target = w.make(DEPTH, 9.81, drive=True), w.make(DEPTH, 9.81)
    np.testing.assert_allclose(made.a / target.a, np.interp(target.f, pts, gains), rtol=1e-12)
    with pytest.raises(InputError, match="matching increasing"):
        sea.with_drive_gain((0.2, 0.1), (1.0, 1.0))


@pytest.mark.parametrize("waves, message", [
    ({"drive_f": [0.1, 0.2], "drive_gain": [1.0]}, "drive_gain: 1 gains for 2 frequencies drive_f"),
    ({"drive_f": [0.2, 0.1], "drive_gain": [1.0, 1.1]}, r"drive_f: got \[0.2, 0.1\]; the frequencies must be positive and increasing"),
    ({"drive_f": [0.1, 0.2], "drive_gain": [1.0, 2.5]}, r"drive_gain: got \[1.0, 2.5\]; every gain must lie in 0.5 to 2"),
])
def test_a_bad_drive_correction_is_refused_with_the_key(waves, message):
    from tisim.case import load_case
    from tisim.options import CaseError

    with pytest.raises(CaseError, match=message):
        load_case("irregular_calibration", quick=True, overrides={"flume": {"waves": waves}})


def test_a_drive_correction_on_a_regular_wave_is_refused():
    from tisim.case import load_case
    from tisim.options import CaseError

    with pytest.raises(CaseError, match="drive_gain: given with theory = 'stokes5'"):
        load_case("wave_calibration", overrides={"flume": {"waves": {"drive_f": [0.1, 0.2], "drive_gain": [1.0, 1.1]}}})


def test_a_drive_table_gives_each_step_of_a_stepped_sea_its_heights_gain():
    """drive_heights / drive_gains (a stepped sea's drive: the flume's loss grows with the
    height): the maker's components in step k are the target's times heights[k] / hs times the
    gain row interpolated linearly in height at heights[k] (the end rows beyond), and at the
    sea's own Hs for a sea without steps; the target sea stays uncorrected."""
    from tisim.case import load_case

    f_pts, heights, rows = [0.1, 0.2], [1.0, 3.0], [[1.0, 1.1], [1.1, 1.5]]
    waves = {"drive_f": f_pts, "drive_heights": heights, "drive_gains": rows}
    w = load_case("revetment_stepwise", overrides={"flume": {"waves": waves}}).options.flume.waves
    stepped, target = w.make(DEPTH, 9.81, drive=True), w.make(DEPTH, 9.81)
    base = target.wave
    for k, h in enumerate(w.steps):   # 1.0 ... 3.0 m
        t = w.step_start + (k + 0.5) * w.step_duration
        made = stepped._scaled(stepped.factor(t))
        row = [np.interp(h, heights, [r[j] for r in rows]) for j in range(2)]
        want = base.a * (h / base.hs) * np.interp(base.f, f_pts, row)
        np.testing.assert_allclose(made.a, want, rtol=1e-12, err_msg=f"step {k} (Hs {h} m)")
        np.testing.assert_allclose(target._scaled(target.factor(t)).a, base.a * h / base.hs, rtol=1e-12)
    one = load_case("irregular_calibration", quick=True, overrides={"flume": {"waves": waves}}).options.flume.waves
    made, plain = one.make(DEPTH, 9.81, drive=True), one.make(DEPTH, 9.81)
    np.testing.assert_allclose(made.a / plain.a, np.interp(plain.f, f_pts, [1.1, 1.5]), rtol=1e-12,
                               err_msg="Hs = 3 m takes the 3 m row")
    fr, row = one.drive_row(2.0)
    assert fr == tuple(f_pts) and row == pytest.approx((1.05, 1.3), rel=1e-12), "half-way between the rows"


@pytest.mark.parametrize("waves, message", [
    ({"drive_f": [0.1, 0.2], "drive_heights": [1.0, 2.0], "drive_gains": [[1.0, 1.1]]},
     "drive_gains: 1 rows for 2 drive_heights"),
    ({"drive_f": [0.1, 0.2], "drive_heights": [2.0, 1.0], "drive_gains": [[1.0, 1.1], [1.0, 1.2]]},
     r"drive_heights: got \[2.0, 1.0\]; the heights must be positive and increasing"),
    ({"drive_f": [0.1, 0.2], "drive_gain": [1.0, 1.1], "drive_heights": [1.0, 2.0], "drive_gains": [[1.0, 1.1], [1.0, 1.2]]},
     "drive_gains: given with drive_gain"),
    ({"drive_f": [0.1, 0.2], "drive_heights": [1.0, 2.0], "drive_gains": [[1.0, 1.1], [1.0]]},
     "drive_gains: 2/1 gains for 2 frequencies drive_f"),
])
def test_a_bad_drive_table_is_refused_with_the_key(waves, message):
    from tisim.case import load_case
    from tisim.options import CaseError

    with pytest.raises(CaseError, match=message):
        load_case("irregular_calibration", quick=True, overrides={"flume": {"waves": waves}})
