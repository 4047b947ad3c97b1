"""The staggered coupler on the paper's case (quick mode): the loop, its results, its restart,
and the refusal of coupled cases that cannot work."""
import json

import h5py
import numpy as np
import pytest

from tisim.case import load_case
from tisim.options import CaseError

SHORT = {"coupling": {"stages": {"max_stages": 2, "min_stages": 2}, "waves": {"min_waves": 1, "max_waves": 1}}}


def refused(overrides) -> str:
    with pytest.raises(CaseError) as exc:
        load_case("revetment", overrides=overrides)
    return str(exc.value)


def test_section_outside_the_flume_is_refused():
    msg = refused({"coupling": {"x_toe": 390.0}})
    assert "coupling.x_toe" in msg and "outside the flume" in msg and "flume x 390..415.47 m" in msg, msg


def test_record_region_not_covering_the_stones_is_refused():
    msg = refused({"coupling": {"record_region": [0.0, 20.0, -16.0, 8.0]}})
    assert "coupling.record_region: got [0.0, 20.0, -16.0, 8.0] m" in msg and "cover the stones" in msg, msg


def test_unresolved_wave_is_refused():
    msg = refused({"flume": {"dz": 2.0, "z": [-22.1, 9.9]}})
    assert "waves.height: got 3 m, less than two cells (dz = 2 m)" in msg, msg


def test_other_coupled_mistakes_are_refused_together():
    msg = refused({"coupling": {"porous_zone": "armour", "stages": {"max_stage": 3}},
                   "stones": {"forces": {"water_density": 1000.0}}})
    assert "coupling.stages.max_stage: unknown key; did you mean 'coupling.stages.max_stages'?" in msg, msg
    msg = refused({"coupling": {"porous_zone": "armour"}, "stones": {"forces": {"water_density": 1000.0}}})
    assert "coupling.porous_zone: got 'armour'" in msg and "'upper rubble'" in msg, msg
    assert "stones.forces.water_density: got 1000 kg/m^3; expected the flume's density 1025" in msg, msg


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    """The quick case, two stages of one DEM wave each (the second flume stage warm-started)."""
    import tisim
    from tisim.coupling.coupler import StaggeredCoupler

    tisim.init()
    out = tmp_path_factory.mktemp("coupled")
    c = StaggeredCoupler(load_case("revetment", quick=True, overrides=SHORT), out, log=lambda m: None)
    summary = c.run()
    final = c.stones.state()
    yield dict(out=out, summary=summary, final=final, coupler=c)
    c.release()


def test_the_loop_runs_its_stages_and_keeps_water_and_stones(run):
    s, c = run["summary"], run["coupler"]
    assert s["stages"] == 2 and s["waves"] == 2, f"two stages of one DEM wave expected, got {s}"
    for k, info in enumerate(c.stage_log, 1):
        assert abs(info["volume_error"]) < 1e-3, (
            f"stage {k}: the flume's water volume changed by {info['volume_error']:.2e} (limit 0.1 %)")
    assert c.stage_log[1]["warm_start"] and c.stage_log[1]["periods"] < c.stage_log[0]["periods"], (
        "the second stage continues the first's waves and needs fewer periods")
    pos = run["final"]["pos"]
    dom = c.o.stones.domain
    assert np.all((pos[:, 0] > dom.x[0]) & (pos[:, 0] < dom.x[1]) & (pos[:, 1] > -7.6 - 7.0)), (
        "every stone stays in the domain and above the seabed")
    assert np.all(pos[:, 0] < 25.47), "no stone passed through the back wall (x = 25.47 m)"
    assert all(h["outside_record"] == 0 for h in c.history), "every stone stays inside the flow record"


def test_results_hold_every_stage(run):
    with h5py.File(run["out"] / "result.h5", "r") as f:
        assert f.attrs["status"] == "finished" and f.attrs["kind"] == "staggered_coupling"
        assert "revetment" in f["provenance"].attrs["case_text"]
        for k in ("1", "2"):
            g = f[f"stages/{k}"]
            rec = g["record"]
            assert rec["u"].shape[0] == 250 and rec.attrs["period"] == 7.0, "one period of 250 samples"
            assert g["waves/x_e"].shape == (1,) and g["states/pos"].shape[0] == 4, "x_e per wave, 4 states per wave"
            assert np.isfinite(g["profile_after"][...]).sum() > 500
            assert g["gauge/eta"].shape[0] > 100, "the steadiness gauge is kept"
            pp = g["porous_polygon"][...]
            assert pp[:, 0].min() >= 330.2 - 25 and pp[:, 0].max() <= 355.67 + 1e-9, "the porous zone is the section's"
        summary = dict(f["summary"].attrs)
        assert json.loads(summary["timings"])["flume"] > 0
    for name in ("fig5_stage1.png", "fig5_stage2.png", "profiles.png", "x_e.png", "evolution.gif"):
        assert (run["out"] / name).stat().st_size > 5000, f"{name} written"


def test_the_section_changes_by_erosion_type(run):
    """Erosion at SWL, eroded and deposited areas about equal (stones move, none vanish)."""
    h = run["coupler"].history[-1]
    assert h["moved"] > 0, "the waves move stones"
    assert h["eroded"] > 0.1 and abs(h["eroded"] - h["deposited"]) <= 0.35 * max(h["eroded"], h["deposited"]), (
        f"eroded {h['eroded']:.2f} m2 and deposited {h['deposited']:.2f} m2 should balance (mass)")


def test_restart_from_a_checkpoint_gives_the_same_section(run, tmp_path):
    """Stage 2 restarted from its starting checkpoint (record read back from the results, the
    flume's water from the checkpoint) reproduces the uninterrupted run bit for bit."""
    from tisim.coupling.coupler import StaggeredCoupler

    c = StaggeredCoupler.restart(run["out"] / "checkpoint_stage2.h5", tmp_path, log=lambda m: None)
    assert c.stage == 2 and c.wave == 0
    c.dem_wave()
    c.update_section()
    pos = c.stones.state()["pos"]
    c.release()
    assert np.array_equal(pos, run["final"]["pos"]), (
        f"restarted section differs by {np.abs(pos - run['final']['pos']).max():.3g} m")


@pytest.mark.slow
def test_paper_case_full(tmp_path):
    """The full default case (about 12 min): the paper's erosion type and its central claim."""
    import tisim
    from tisim.coupling.coupler import StaggeredCoupler

    tisim.init()
    c = StaggeredCoupler(load_case("revetment"), tmp_path, log=lambda m: None)
    s = c.run()
    D = s["diameter"]
    first = [h for h in c.history if h["stage"] == 1][-1]
    assert s["x_e_final"] > first["x_e"] > 0.5 * D, (
        f"recession at SWL, larger after the iterated stages than after one pass: "
        f"x_e/D {first['x_e'] / D:.2f} after stage 1, {s['x_e_final'] / D:.2f} at the end")
    assert s["eroded"] > first["eroded"], "the eroded area grows over the stages"
    assert abs(s["eroded"] - s["deposited"]) <= 0.1 * s["eroded"], (
        f"eroded {s['eroded']:.2f} and deposited {s['deposited']:.2f} m2/m balance within 10 %")
    x = c.x_grid
    d = c.profile() - c.profile0
    swl_band = (x > 8.0) & (x < 15.0)
    toe_band = (x > -2.0) & (x < 6.0)
    assert np.nanmean(d[swl_band]) < -0.2 and np.nanmean(d[toe_band]) > 0.2, (
        "erosion at and above SWL, deposition from the toe to below SWL (an S-shaped profile)")
    assert max(abs(v) for v in s["volume_errors"]) < 1e-3, "water volume conserved to 0.1 % in each flume stage"
    c.release()
