"""Waves in the flume: the wave maker, absorption, gauges (issue 4).  The long runs are `slow`."""
import math

import numpy as np
import pytest

from tisim.case import load_case
from tisim.diagnostics.waves import goda_suzuki, zero_crossing
from tisim.flume.model import FlumeModel
from tisim.waves import Stokes5


# The flume revetment_stepwise runs and its drive table was measured in: the irregular
# calibration case as it was until 2026-12-22, the linear maker and the flume's default schemes
# (the case itself now generates at second order with Adams-Bashforth and Fromm, docs/waves.md)
STEPWISE_FLUME = {"momentum_time": "euler", "vof_parallel_flux": "van_leer", "waves": {"order": 1}}


def run_gauges(overrides, t_end, every=2):
    case = load_case("wave_calibration", overrides=overrides)
    m = FlumeModel(case.options.flume)
    ts, vals = [], []
    while m.time < t_end:
        m.step()
        if m.step_count % every == 0:
            ts.append(m.time)
            vals.append(m.probes.sample(m)[:, 0].copy())
    return m, np.array(ts), np.array(vals)


def test_wave_maker_generates_the_theoretical_height_and_keeps_the_volume(record_property):
    """Coarse flume (2 m x 0.5 m cells), Stokes 5th H = 3 m, T = 7 s, the default step (flux Courant
    0.4, dt <= 0.1 s: 0.095 s here): the height one cell from the maker is the theory's within 1 %
    (measured -0.62 %; -0.29 % and -0.18 % at 3 and 5 m.  With the flux form of the surface
    momentum before 2026-12-20 it was -0.28 % there and the tolerance 0.5 %: the advective form
    that keeps steep crests stable costs ~0.3 % here, docs/waves.md; at fixed steps of
    0.0125 ... 0.1 s the flux form spanned +0.23 % ... -0.24 %),
    the period within 0.5 %, and with definition 2 the water volume does not creep (within 2e-4
    after 6 periods; measured 3e-8 with the VOF redistribution)."""
    over = {"flume": {"dx": 2.0, "dz": 0.5, "probes": [{"name": "maker", "x": 1.0}]}}
    m, ts, vals = run_gauges(over, 42.0)
    zc = zero_crossing(ts, vals[:, 0], 21.0, 42.0)
    record_property("height one cell from the maker (m)", f"{zc['H']:.5f}")
    record_property("period (s)", f"{zc['T']:.5f}")
    record_property("volume error", f"{m.diagnostics()['volume_error']:.1e}")
    assert zc["H"] == pytest.approx(3.0, rel=0.01), f"generated height {zc['H']:.5f} m"
    assert zc["T"] == pytest.approx(7.0, rel=0.005), f"period {zc['T']:.4f} s"
    assert abs(m.diagnostics()["volume_error"]) < 2e-4, f"volume error {m.diagnostics()['volume_error']:.2e}"


def test_waves_the_grid_cannot_resolve_are_refused_before_the_run():
    from tisim.options import CaseError

    with pytest.raises(CaseError, match=r"waves.height: got 0.1 m, less than two cells \(dz = 0.25 m\)"):
        load_case("wave_calibration", overrides={"flume": {"waves": {"height": 0.1}}})
    with pytest.raises(CaseError, match=r"dx: got 5 m, more than 1/20 of the wavelength 73.1 m"):
        load_case("wave_calibration", overrides={"flume": {"dx": 5.0}})


def test_an_irregular_sea_the_grid_cannot_carry_is_refused_before_the_run():
    """JONSWAP Hs 3 m, Tp 9 s on the calibration flume's 1 m cells: the default band reaches 3 fp,
    a 14 m wave, under 20 dx: refused, with the frequency that would fit."""
    from tisim.options import CaseError

    over = {"flume": {"waves": {"theory": "irregular", "height": 3.0, "period": 9.0}}}
    with pytest.raises(CaseError, match=r"waves: the shortest component \(14\.\d m at 0\.33\d* Hz\) is under 20 dx = "
                                        r"20 m; keep f <= 0\.279\d Hz"):
        load_case("wave_calibration", overrides=over)
    over["flume"]["waves"]["f_range"] = [0.05, 0.25]
    assert load_case("wave_calibration", overrides=over).options.flume.waves.theory == "irregular"
    with pytest.raises(CaseError, match=r"the staggered coupler drives the stones with one recorded wave period"):
        load_case("revetment", overrides=over)


@pytest.mark.slow
def test_the_flume_makes_the_target_irregular_sea(record_property):
    """JONSWAP (gamma 3.3) Hs = 0.05 m, peak at kh = 1.9 in 1 m of water (Tp 1.49 s), 0.7-1.6 fp,
    seed 4; L_p/50 x 0.01 m cells, a damping zone of two peak wavelengths at the far end.  At a
    gauge one peak wavelength from the maker, over 30 peak periods after 8 of ramp and travel:
    the record's Hm0 within 5 % of the linear sea's at that point over the same window (the
    issue's tolerance; measured -1.8 %, 0.0490 against 0.0499 m), and the two records correlate
    above 0.98 (measured 0.995: the maker makes this sea, not just its statistics)."""
    from tisim.diagnostics.spectral import spectral_parameters, spectrum
    from tisim.flume.options import FlumeOptions
    from tisim.options import parse

    kh, depth = 1.9, 1.0
    Tp = 2 * math.pi / math.sqrt(9.81 * kh * math.tanh(kh))
    Lp = 2 * math.pi / kh
    dx = Lp / 50
    nx = round(4 * Lp / dx)
    waves = {"theory": "irregular", "height": 0.05, "period": Tp, "spectrum": "jonswap", "seed": 4,
             "f_range": [0.7 / Tp, 1.6 / Tp], "components": 150, "ramp_periods": 2.0}
    opts = parse(FlumeOptions, dict(x=[0.0, nx * dx], z=[-depth, 0.15], dx=dx, dz=0.01, left="wave", right="wall",
                                    water={"level": 0.0}, time={"dt_max": Tp / 40}, waves=waves,
                                    damping={"x_start": 2 * Lp, "width": 2 * Lp},
                                    probes=[{"name": "1Lp", "x": (50 + 0.5) * dx}]))
    m = FlumeModel(opts)
    ts, e = [], []
    while m.time < 38 * Tp:
        m.step()
        if m.time >= 8 * Tp:
            ts.append(m.time)
            e.append(m.probes.read(m)[0, 0])
    ts, e = np.array(ts), np.array(e)
    target = m.wave_maker.wave.eta((50 + 0.5) * dx, ts)
    got = spectral_parameters(*spectrum(ts, e, segments=4))["Hm0"]
    want = spectral_parameters(*spectrum(ts, target, segments=4))["Hm0"]
    corr = float(np.corrcoef(e - e.mean(), target)[0, 1])
    record_property("Hm0 at 1 Lp: flume / linear sea (m)", f"{got:.4f} / {want:.4f}")
    record_property("correlation with the linear sea", round(corr, 3))
    assert abs(got / want - 1) < 0.05, f"Hm0 {got:.4f} m in the flume, {want:.4f} m in the target sea"
    assert corr > 0.98, f"the flume's record correlates {corr:.3f} with the target sea"


@pytest.mark.slow
def test_irregular_calibration_case_makes_its_sea_at_every_gauge(tmp_path, record_property):
    """The packaged irregular calibration flume (`irregular_calibration --quick`: the paper's flume
    at 2 m x 0.5 m, JONSWAP Hs = 3 m, Tp = 7 s, 40 peak periods, the second-order maker with
    Adams-Bashforth and Fromm's surface flux) run as `tisim run` runs it.  At 1, 2 and 3
    peak wavelengths, over the window after 80 s (~30 waves), Hm0 over the generated band must be
    within the issue's 5 % of the target sea's at the same gauge over the same window.  Measured
    2026-12-22: 2.919 / 2.951 / 2.959 m against 3.000 m (-2.7 / -1.6 / -1.4 %); with the linear
    maker and the flume's defaults -7.0 / -7.7 / -9.3 % (docs/waves.md).  The long waves below
    the band, which a linear maker leaves free, stay under 0.07 Hs (measured 0.11-0.14 m at
    second order, 0.19 m with the linear maker)."""
    from tisim.diagnostics.spectral import sea_state
    from tisim.io.results import open_results
    from tisim.scene import Scene
    from tisim.simulation import Simulation

    case = load_case("irregular_calibration", quick=True)
    o = case.options.flume
    w = o.waves
    assert w.order == 2 and o.momentum_time == "adams_bashforth" and o.vof_parallel_flux == "fromm"
    sea = w.make(o.wave_depth(), o.gravity)
    band = tuple(w.f_range)
    Simulation(Scene(case).build(), tmp_path / "run", log=lambda m: None).run()
    with open_results(tmp_path / "run" / "result.h5") as r:
        for g in ("1Lp", "2Lp", "3Lp"):
            d = r.series(f"flume/probes/{g}")
            x = float(r.attrs(f"flume/probes/{g}")["x"])
            s = sea_state(d["time"], d["eta"], 80.0, band=band)
            want = sea_state(d["time"], sea.eta(x, d["time"]), 80.0, band=band)["Hm0"]
            err = s["Hm0"] / want - 1
            record_property(f"Hm0 at {g}: flume / target sea (m)", f"{s['Hm0']:.3f} / {want:.3f} ({err:+.1%})")
            record_property(f"long-wave Hm0 at {g} (m)", round(s["Hm0_long"], 3))
            assert abs(err) < 0.05, \
                f"Hm0 at {g} is {s['Hm0']:.3f} m, the target sea there {want:.3f} m ({err:+.1%}; {s['n']} waves after 80 s)"
            assert s["Hm0_long"] < 0.07 * w.height, f"long waves below the band at {g}: Hm0 {s['Hm0_long']:.3f} m"


@pytest.mark.slow
def test_second_order_generation_keeps_the_sea_near_the_maker(tmp_path, record_property):
    """The quick irregular calibration flume at the flume's default schemes (STEPWISE_FLUME),
    with the linear maker (order 1) and the second-order one (order 2), a gauge 21 m from the
    maker: Hm0 over the band against the target sea there (the same window, 80-280 s).  The
    linear maker's deficit is made within these 21 m, at every frequency (docs/waves.md,
    "Second-order generation"): measured 2026-12-22, 0.944 of the target at order 1 and 0.967 at
    order 2 (0.907 and 0.921 at 3 Lp); the free long waves below the band at 3 Lp 0.167 m at
    order 1 and 0.094 m at order 2.  Asserted: order 2 is nearer the target at 21 m by more than
    a point and within 5 % of it, and leaves under 3/4 of order 1's long waves."""
    from tisim.diagnostics.spectral import sea_state
    from tisim.io.results import open_results
    from tisim.scene import Scene
    from tisim.simulation import Simulation

    got = {}
    for order in (1, 2):
        flume = {**STEPWISE_FLUME, "waves": {"order": order},
                 "probes": [{"name": "x21", "x": 21.0}, {"name": "3Lp", "x": 219.44}]}
        case = load_case("irregular_calibration", quick=True, overrides={"flume": flume})
        o = case.options.flume
        sea = o.waves.make(o.wave_depth(), o.gravity)
        band = tuple(o.waves.f_range)
        t0, t1 = 80.0, 80.0 + o.waves.repeat - 0.5 * o.probe_every
        Simulation(Scene(case).build(), tmp_path / f"order{order}", log=lambda m: None).run()
        with open_results(tmp_path / f"order{order}" / "result.h5") as r:
            rows = {}
            for g in ("x21", "3Lp"):
                d = r.series(f"flume/probes/{g}")
                x = float(r.attrs(f"flume/probes/{g}")["x"]) - o.x[0]
                s = sea_state(d["time"], d["eta"], t0, t1, band=band, segments=4)
                want = sea_state(d["time"], sea.eta(x, d["time"]), t0, t1, band=band, segments=4)["Hm0"]
                rows[g] = (s["Hm0"] / want, s["Hm0_long"])
        got[order] = rows
        record_property(f"order {order}: Hm0 / target at 21 m, at 3 Lp", f"{rows['x21'][0]:.3f}, {rows['3Lp'][0]:.3f}")
        record_property(f"order {order}: long-wave Hm0 at 3 Lp (m)", round(rows["3Lp"][1], 3))
    assert got[2]["x21"][0] > got[1]["x21"][0] + 0.01, \
        f"Hm0 / target 21 m from the maker: order 2 {got[2]['x21'][0]:.3f}, order 1 {got[1]['x21'][0]:.3f}"
    assert abs(got[2]["x21"][0] - 1.0) < 0.05, f"order 2 makes {got[2]['x21'][0]:.3f} of the target at 21 m"
    assert got[2]["3Lp"][1] < 0.75 * got[1]["3Lp"][1], \
        f"free long waves at 3 Lp: order 2 {got[2]['3Lp'][1]:.3f} m, order 1 {got[1]['3Lp'][1]:.3f} m"


def _quick_sea_states(tmp_path, name, waves):
    """The quick irregular calibration run with ``waves`` overrides: per gauge (1, 2, 3 Lp) the
    Welch spectrum and Hm0 over the band, and the same of the target (uncorrected) sea, over the
    sea's one repeat period after 80 s (the record then holds exactly the target's Hs)."""
    from tisim.diagnostics.spectral import sea_state
    from tisim.io.results import open_results
    from tisim.scene import Scene
    from tisim.simulation import Simulation

    flume = {**STEPWISE_FLUME, "waves": {**STEPWISE_FLUME["waves"], **waves}}
    case = load_case("irregular_calibration", quick=True, overrides={"flume": flume})
    o = case.options.flume
    w = o.waves
    sea = w.make(o.wave_depth(), o.gravity)
    band = tuple(w.f_range)
    t0, t1 = 80.0, 80.0 + w.repeat - 0.5 * o.probe_every
    Simulation(Scene(case).build(), tmp_path / name, log=lambda m: None).run()
    out = {}
    with open_results(tmp_path / name / "result.h5") as r:
        for g in ("1Lp", "2Lp", "3Lp"):
            d = r.series(f"flume/probes/{g}")
            x = float(r.attrs(f"flume/probes/{g}")["x"]) - o.x[0]   # the sea's x is from the maker
            out[g] = (sea_state(d["time"], d["eta"], t0, t1, band=band, segments=4),
                      sea_state(d["time"], sea.eta(x, d["time"]), t0, t1, band=band, segments=4))
    return out, band


@pytest.mark.slow
def test_a_drive_calibrated_in_the_empty_flume_makes_another_seeds_sea(tmp_path, record_property):
    """The laboratory's wave calibration (docs/waves.md): the quick irregular calibration flume,
    with the linear maker and the default schemes the stepwise case runs (STEPWISE_FLUME), run
    with seed 1 loses height on its way (Hm0 -7 … -9 % at 1-3 Lp on this 2 m x 0.5 m grid,
    the loss growing with f); the drive correction its spectra call for
    (tisim.diagnostics.spectral.drive_gain, bins of 0.025 Hz) then drives a sea of another seed
    (2: other phases, the same spectrum), whose Hm0 must be within the issue's 5 % of the
    target at every gauge.  The correction is not fitted to the sea it is checked on.  Measured
    2026-12-21: seed 2 corrected +3.0 / +1.1 / -0.3 % (uncorrected -7.0 / -7.7 / -9.3 %)."""
    from tisim.diagnostics.spectral import drive_gain

    raw, band = _quick_sea_states(tmp_path, "seed1", {"seed": 1})
    edges = np.linspace(band[0], band[1], round((band[1] - band[0]) / 0.025) + 1)
    f = raw["1Lp"][0]["f"]
    fc, gain = drive_gain(f, [raw[g][0]["S"] for g in raw], [raw[g][1]["S"] for g in raw], edges)
    record_property("drive gain (f Hz: gain)", ", ".join(f"{a:.3f}: {b:.3f}" for a, b in zip(fc, gain)))
    assert gain.max() > 1.05 and gain[-1] > gain[1], "the flume loses most at the highest frequencies"
    fixed, _ = _quick_sea_states(tmp_path, "seed2", {"seed": 2, "drive_f": fc.tolist(), "drive_gain": gain.tolist()})
    for g, (s, t) in fixed.items():
        err = s["Hm0"] / t["Hm0"] - 1
        record_property(f"Hm0 at {g}, seed 2 with the seed-1 drive gain / target", f"{s['Hm0']:.3f} / {t['Hm0']:.3f} ({err:+.1%})")
        assert abs(err) < 0.05, f"Hm0 at {g}: {s['Hm0']:.3f} m against the target's {t['Hm0']:.3f} m ({err:+.1%})"
        r = raw[g][0]["Hm0"] / raw[g][1]["Hm0"] - 1
        assert abs(err) < abs(r), f"the correction must bring {g} nearer the target (uncorrected seed 1: {r:+.1%})"


@pytest.mark.slow
@pytest.mark.parametrize("height", [1.0, 3.0])
def test_the_stepwise_cases_drive_table_makes_its_sea_in_the_empty_quick_flume(tmp_path, height, record_property):
    """revetment_stepwise's quick drive table (drive_heights / drive_gains, from `tisim calibrate
    irregular_calibration --quick --heights 1,1.5,2,2.5,3` with seed 1, on the case as it was
    until 2026-12-22: STEPWISE_FLUME, the flume the stepwise case runs) drives that empty quick
    flume with a sea of another seed (2: other phases) at the first and the last step's Hs: Hm0
    over the band at 3, 3.125 and 3.25 Lp (the gauges it was fitted to, before the seabed slope)
    must be within 5 % of the target sea's there.  Uncorrected that flume loses 3.7-4.2 % at
    Hs = 1 m and 9.3-9.5 % at 3 m.  A table gone stale (a flume scheme changed) fails here:
    rerun the calibration and paste its lines into the case."""
    from tisim.flume import calibration
    from tisim.scene import Scene
    from tisim.simulation import Simulation

    table = load_case("revetment_stepwise", quick=True).options.flume.waves
    waves = {"height": height, "seed": 2, "drive_f": list(table.drive_f), "drive_heights": list(table.drive_heights),
             "drive_gains": [list(r) for r in table.drive_gains]}
    flume = {**STEPWISE_FLUME, "waves": {**STEPWISE_FLUME["waves"], **waves}}
    case = load_case("irregular_calibration", quick=True, overrides={"flume": flume})
    p = calibration.plan(case, ["3Lp", "3Lp+0.125Lp", "3Lp+0.25Lp"])
    summary = Simulation(Scene(case).build(), tmp_path / "run", log=lambda m: None).run()
    result = calibration.analyse(summary.result, case, p)
    for g, r in result["gauges"].items():
        err = r["Hm0"] / r["Hm0_target"] - 1
        record_property(f"Hs {height:g} m: Hm0 at {g} / target", f"{r['Hm0']:.3f} / {r['Hm0_target']:.3f} ({err:+.1%})")
        assert abs(err) < 0.05, (f"Hs {height:g} m, seed 2, the case's drive table: Hm0 at {g} {r['Hm0']:.3f} m against "
                                 f"the target sea's {r['Hm0_target']:.3f} m ({err:+.1%}); the table is stale?")


def test_probe_names_that_would_nest_groups_in_the_results_are_refused():
    from tisim.options import CaseError

    with pytest.raises(CaseError, match=r"flume.probes\[0\].name: got 'a/b'; a probe name must be non-empty"):
        load_case("wave_calibration", overrides={"flume": {"probes": [{"name": "a/b", "x": 1.0}]}})


@pytest.fixture(scope="module")
def calibration():
    """The paper's flume (dx = 1 m, dz = 0.25 m), 25 periods; analysis over periods 7-25."""
    m, ts, vals = run_gauges({}, 175.0)
    names = [p.name for p in m.options.probes]
    zc = {n: zero_crossing(ts, vals[:, j], 49.0, 175.0) for j, n in enumerate(names[:5])}
    print({n: round(z["H"], 3) for n, z in zc.items()})
    return m, ts, vals, zc


@pytest.mark.slow
def test_calibration_flume_period_and_reflection(calibration, record_property):
    """The paper's flume, 25 periods: period at 3L within 0.5 % of 7 s, the damping zone's
    reflection K_r below 5 % (Goda & Suzuki between 3L and 3L + L/4), the water volume within
    1e-3 (measured 2026-12-20: 6.996 s, 1.9 %, 3e-8)."""
    m, ts, vals, zc = calibration
    w = Stokes5(3.0, 7.0, 22.1)
    sel = ts >= 49.0
    kr = goda_suzuki(ts[sel], vals[sel, 2], vals[sel, 4], 239.59 - 221.16, w.k, 7.0)["Kr"]
    record_property("period at 3L (s)", round(zc["3L"]["T"], 4))
    record_property("K_r", round(kr, 4))
    record_property("volume error", f"{m.diagnostics()['volume_error']:.1e}")
    assert zc["3L"]["T"] == pytest.approx(7.0, rel=0.005), f"period at 3L {zc['3L']['T']:.3f} s (within 0.5 %)"
    assert kr < 0.05, f"reflection from the damping zone Kr = {kr:.3f} (below 5 %)"
    assert abs(m.diagnostics()["volume_error"]) < 1e-3, "water volume kept by the definition-2 return current"


@pytest.mark.slow
def test_calibration_flume_mean_level_is_steady(calibration, record_property):
    """The mean level at 3L steady within 1 % of H over periods 11-25 (the period means once the
    front has passed, at about 50 s).  Measured 2026-12-20 with the Galerkin multigrid 0.027 m;
    with the aggregation multigrid at the same tolerance 0.0302 m (an xfail until then), with the
    flux-form surface momentum 0.023 m: the slow fall of the mean level depends on the pressure
    solve's error within its tolerance, so this test sits near its threshold (docs/waves.md)."""
    _, ts, vals, _ = calibration
    means = [vals[(ts >= a) & (ts < a + 7), 2].mean() for a in np.arange(70.0, 168.0 + 1e-9, 7.0)]
    drift = max(means) - min(means)
    record_property("mean-level drift at 3L (m)", round(drift, 4))
    assert drift < 0.01 * 3.0, f"mean level at 3L moves {drift:.3f} m over 15 periods (less than 1 % of H)"


@pytest.mark.slow
def test_calibration_flume_height_at_three_wavelengths(calibration, record_property):
    """The paper's flume at the default settings, 25 periods: the mean zero-crossing height at 3L
    within 1 % of 3.0 m (issue 18's target; measured 2026-12-20 -0.78 %, 2.977 m, with the
    advective surface momentum; -0.2 % with the flux form before it, which ran away on steep
    crests; -2.1 % with the earlier default step, flux Courant 0.2 and dt <= 0.05 s)."""
    _, _, _, zc = calibration
    for name in ("1L", "2L", "3L"):
        record_property(f"H at {name} (m)", round(zc[name]["H"], 3))
    assert zc["3L"]["H"] == pytest.approx(3.0, rel=0.01), f"height at 3L {zc['3L']['H']:.3f} m (target within 1 %)"


@pytest.mark.slow
def test_linear_dispersion_at_the_papers_resolution(record_property):
    """H = 0.5 m linear wave (H/L = 0.007, two cells high): wavelength from the phase lag between
    gauges 1L and 2L within 1 % (measured -0.3 % from 36 gauges, docs/waves.md)."""
    over = {"flume": {"waves": {"theory": "linear", "height": 0.5, "period": 7.0}}}
    m, ts, vals = run_gauges(over, 70.0)
    sel = ts >= 42.0
    w = 2 * math.pi / 7.0
    ph = [np.angle(np.sum((vals[sel, j] - vals[sel, j].mean()) * np.exp(-1j * w * ts[sel]))) for j in (0, 1)]
    dphi = (ph[0] - ph[1]) % (2 * math.pi)
    L = 2 * math.pi * (147.44 - 73.72) / (dphi + 2 * math.pi * round((147.44 - 73.72) / 73.15 - dphi / (2 * math.pi)))
    want = 73.146  # linear dispersion, T = 7 s in 22.1 m (validation.md section 0; test_waves checks LinearWave to it)
    record_property("wavelength error", f"{100 * (L / want - 1):+.2f} %")
    assert L == pytest.approx(want, rel=0.01), f"measured L = {L:.2f} m, linear theory {want:.2f} m"


@pytest.mark.slow
@pytest.mark.parametrize("height, period", [(5.0, 7.0), (3.0, 14.0)])
def test_extreme_waves_run_stably(height, period, record_property):
    """H = 5 m, T = 7 s (steep) and H = 3 m, T = 14 s (long, Ursell number past Stokes theory) in
    the calibration flume for 4 periods: volume within 1e-3, the gauges finite and within 2 H."""
    over = {"flume": {"waves": {"height": height, "period": period}}}
    m, ts, vals = run_gauges(over, 4 * period)
    d = m.diagnostics()
    record_property("volume error", f"{d['volume_error']:.1e}")
    record_property("largest |eta| / H", round(float(np.abs(vals).max()) / height, 3))
    assert abs(d["volume_error"]) < 1e-3
    assert np.isfinite(vals).all() and np.abs(vals).max() < 2 * height


def _gauge_run(over, periods, hot):
    m = FlumeModel(load_case("wave_calibration", overrides=over).options.flume)
    if hot:
        m.hot_start()
    ts, vals = [], []
    while m.time < periods * 7.0 - 1e-9:
        m.step(min(m.dt, periods * 7.0 - m.time))
        ts.append(m.time)
        vals.append(m.probes.read(m)[:, 0].copy())
    return m, np.array(ts), np.array(vals)


@pytest.mark.slow
def test_hot_start_puts_the_makers_wave_in_the_flume_at_once(record_property):
    """Coarse flume (2 m x 0.5 m cells): FlumeModel.hot_start fills the flume with the maker's
    Stokes 5th wave at its starting phase and skips the ramp.  In its second period the surface
    at 1L and 2L is what the flume started from rest gives in its eighth, once its front has
    passed (it reaches 2L in period 6-7): the same height within 3 % (measured 0.3 %, 1.4 %) and
    the same surface within an RMS of 3 % of H at the best time shift (measured 1.1 %, 0.6 %; the
    shift, -0.05 s and -0.09 s, is the phase the wave from rest lost to the grid's dispersion
    on its way from the maker); the water volume stays within 5e-4."""
    over = {"flume": {"dx": 2.0, "dz": 0.5, "probes": [{"name": "1L", "x": 73.72}, {"name": "2L", "x": 147.44}]}}
    hot, th, vh = _gauge_run(over, 2, hot=True)
    assert hot.wave_maker.ramp == 0.0, "the maker's ramp is skipped (the wave is already there)"
    assert hot.hot_started_to == pytest.approx(400.0), "no structure: the wave fills the whole flume"
    rest, tr, vr = _gauge_run(over, 8, hot=False)
    T = 7.0
    a, b = th > T, tr > 7 * T
    for j, x in enumerate((73.72, 147.44)):
        Hh = float(vh[a, j].max() - vh[a, j].min())
        Hr = float(vr[b, j].max() - vr[b, j].min())
        # the maker's clock is the flume's, so period 2 and period 8 line up, but for the phase the
        # wave from rest lost to the grid's dispersion on its way from the maker (the hot start's
        # is the theory's): compared at the best shift, which is recorded
        shifts = np.linspace(-0.1 * T, 0.1 * T, 81)
        errs = [np.sqrt(np.mean((vh[a, j] - np.interp(th[a] + 6 * T + d, tr, vr[:, j])) ** 2)) for d in shifts]
        k = int(np.argmin(errs))
        rms, lag = float(errs[k]), float(shifts[k])
        record_property(f"{j + 1}L: height hot (period 2), from rest (period 8) (m); RMS / H at the best shift; shift (s)",
                        f"{Hh:.3f}, {Hr:.3f}; {rms / Hr:.4f}; {lag:+.3f}")
        assert Hh == pytest.approx(Hr, rel=0.03), f"at {x} m: height {Hh:.3f} m hot, {Hr:.3f} m from rest"
        assert rms < 0.03 * Hr, f"at {x} m the hot-started surface departs from the one from rest by RMS {rms:.3f} m"
        assert abs(lag) < 0.05 * T, f"at {x} m the phases differ by {lag:+.3f} s"
    vol = hot.diagnostics()["volume_error"]
    record_property("volume error after two periods", f"{vol:.1e}")
    assert abs(vol) < 5e-4, f"volume error {vol:.2e} after two periods from the hot start"
