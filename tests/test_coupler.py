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
    from tisim.scene import Scene
    from tisim.simulation import Simulation

    tisim.init()
    out = tmp_path_factory.mktemp("coupled")
    sim = Simulation(Scene(load_case("revetment", quick=True, overrides=SHORT)).build(), out, log=lambda m: None)
    summary = sim.run().details
    c = sim.model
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


def test_every_group_of_the_coupled_result_opens_in_xarray(run):
    """Issue 16, part 1: each group of the coupled result is an xarray Dataset with named axes
    and units; the section profiles share the section's x coordinate; a stage's wave record is
    over wave periods, and says so (units "1", not s)."""
    xr = pytest.importorskip("xarray")  # noqa: F841
    from test_results_xarray import check_every_group
    from tisim.io.results import open_results

    path = run["out"] / "result.h5"
    check_every_group(path, ["section", "stages/1", "stages/1/waves", "stages/1/states", "stages/1/gauge"])
    with open_results(path) as r:
        sec = r.to_xarray("section")
        st = r.to_xarray("stages/1")
        waves = r.to_xarray("stages/1/waves")
    assert sec["initial_profile"].dims == ("section_x",) and "section_x" in st.coords
    assert st["profile_after"].dims == ("section_x",) and st.sizes["section_x"] == sec.sizes["section_x"]
    assert waves["time"].attrs["units"] == "1" and waves["x_e"].attrs["units"] == "m"


def test_the_coupled_result_exports_its_stones_for_paraview(run, tmp_path):
    """Issue 16, part 2: a coupled result's stone states (per stage and wave) export as one XDMF
    time series, time = stage - 1 + waves into the stage; meshio reads the last state back."""
    meshio = pytest.importorskip("meshio")
    from tisim.io.export import export_xdmf

    got = export_xdmf(run["out"] / "result.h5", tmp_path / "c")
    with h5py.File(run["out"] / "result.h5", "r") as f:
        n_states = sum(f[f"stages/{k}/states/time"].shape[0] for k in f["stages"])
        last = f[f"stages/{max(f['stages'], key=int)}/states/pos"][-1]
    assert got["stone_times"] == n_states and "flume_times" not in got
    with meshio.xdmf.TimeSeriesReader(tmp_path / "c_stones.xdmf") as r:
        r.read_points_cells()
        times = [r.read_data(k)[0] for k in range(r.num_steps)]
        _, pd, _ = r.read_data(r.num_steps - 1)
    assert np.all(np.diff(times) > 0), "one monotone time axis over the stages"
    assert np.array_equal(pd["position"][:, :2], last)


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


def test_the_section_changes_by_erosion_type(run, record_property):
    """One seed, two stages of one DEM wave: the waves move stones (more than D, from the start),
    the change has a real eroded area (> 0.1 m^2/m), and the cut and the fill match within 35 %
    of the larger (stones move, none vanish).  Wide because one run's balance is chaotic and
    the deposit is looser than the packing: over four seeds of the quick case the fill exceeds
    the cut by 15-62 % of it (docs/coupling_seeds.md); the median is asserted in
    test_coupled_claims_over_seeds, with the erosion type, not here."""
    h = run["coupler"].history[-1]
    record_property("moved > D", h["moved"])
    record_property("eroded, deposited (m2/m)", f"{h['eroded']:.2f}, {h['deposited']:.2f}")
    assert h["moved"] > 0, "the waves move stones"
    assert h["eroded"] > 0.1 and abs(h["eroded"] - h["deposited"]) <= 0.35 * max(h["eroded"], h["deposited"]), (
        f"eroded {h['eroded']:.2f} m2 and deposited {h['deposited']:.2f} m2 should balance (mass)")


def test_restart_from_a_checkpoint_gives_the_same_section(run, tmp_path):
    """Stage 2 restarted from its starting checkpoint (record read back from the results, the
    flume's water from the checkpoint) reproduces the uninterrupted run bit for bit."""
    from tisim.simulation import Simulation

    c = Simulation.restart(run["out"] / "checkpoint_stage2.h5", tmp_path, log=lambda m: None).model
    assert c.stage == 2 and c.wave == 0
    c.dem_wave()
    c.update_section()
    pos = c.stones.state()["pos"]
    c.release()
    assert np.array_equal(pos, run["final"]["pos"]), (
        f"restarted section differs by {np.abs(pos - run['final']['pos']).max():.3g} m")


@pytest.fixture(scope="module")
def quick_seeds():
    """The quick case (coarse flume, 2 stages x 2 DEM waves) with eight packing seeds, two runs
    at a time on one thread each (about 20 min on 2 cores).  Four seeds did not decide the
    ordering of x_e between stages: their medians swapped under a change of rounding."""
    from tisim.coupling.ensemble import seed_ensemble

    return seed_ensemble("revetment", seeds=tuple(range(1, 9)), quick=True, jobs=2, threads=1)


@pytest.mark.slow
def test_coupled_claims_over_seeds(quick_seeds, record_property):
    """The paper's claims on the quick case over eight packing seeds (one run's x_e carries several
    D of chaos; the flume hot-started).  Measured 2026-12-15 with the flux form of the flume's
    surface momentum (seeds 1-8, 898 s on 2 cores; the figures below); passed again 2026-12-20 on
    the advective form (872 s on that session's 2-core AMD VM, TISIM_CACHE=off):

    * iterated stages erode more than one pass: the eroded area grows from stage 1 to the end in
      every seed (asserted > 0; the least growth rounded to +0.00 m^2/m: in two seeds the section
      hardly moved in stage 2), and x_e recedes further: the median over seeds of each
      seed's change from stage 1 to the end is positive (measured +0.13 D, quartiles -0.04 …
      +0.46; per seed +0.36->+0.61, +1.03->-0.31, +1.59->+2.17, +0.04->+0.04, +1.99->+6.25,
      +0.06->-0.08, +0.42->+0.84, +1.72->+1.72) and the final median is a recession (+0.72 D).
      The medians of the two stages over seeds (+0.73 and +0.72) do not tell them apart: each
      seed is its own control.  A thin margin at the quick settings (2 stages x 2 DEM waves);
    * erosion type: the median profile change is a cut over the SWL band (x = 8-15 m; measured
      -0.42 m) and a fill over the toe band (x = -2..6 m; +0.79 m);
    * cut and fill: the deposit is looser than the packing, so deposited exceeds eroded; the
      median excess lies in (0, 50 %) of the eroded area (measured 24 %, quartiles 13-34 %);
    * water volume within 1e-3 in every flume stage of every run."""
    from tisim.coupling.ensemble import spread

    rows = quick_seeds
    first = spread(r["x_e_D"][0] for r in rows)
    final = spread(r["x_e_D"][-1] for r in rows)
    # each seed is its own control: stage 1 and the end share the packing
    gain = spread(r["x_e_D"][-1] - r["x_e_D"][0] for r in rows)
    record_property("x_e/D stage 1 -> final per seed",
                    ", ".join(f"{r['x_e_D'][0]:+.2f}->{r['x_e_D'][-1]:+.2f}" for r in rows))
    record_property("x_e/D gain over the stages: median (quartiles)",
                    f"{gain['median']:+.2f} ({gain['q1']:+.2f}, {gain['q3']:+.2f})")
    swl, toe = spread(r["swl_band"] for r in rows), spread(r["toe_band"] for r in rows)
    excess = spread((r["deposited"][-1] - r["eroded"][-1]) / r["eroded"][-1] for r in rows)
    growth = [r["eroded"][-1] - r["eroded"][0] for r in rows]
    record_property("x_e/D stage 1: median (quartiles)", f"{first['median']:+.2f} ({first['q1']:+.2f}, {first['q3']:+.2f})")
    record_property("x_e/D final: median (quartiles)", f"{final['median']:+.2f} ({final['q1']:+.2f}, {final['q3']:+.2f})")
    record_property("eroded growth over the stages, least (m2/m)", f"{min(growth):+.2f}")
    record_property("SWL band, toe band median (m)", f"{swl['median']:+.2f}, {toe['median']:+.2f}")
    record_property("(deposited - eroded) / eroded median (quartiles)",
                    f"{excess['median']:.2f} ({excess['q1']:.2f}, {excess['q3']:.2f})")
    assert min(growth) > 0.0, f"the eroded area should grow over the stages in every seed: {growth}"
    assert gain["median"] > 0.0 and final["median"] > 0.0, (
        f"x_e/D gains a median {gain['median']:+.2f} over the stages (per seed, the end minus stage 1), and "
        f"ends at a median {final['median']:+.2f}: the iterated stages should recede further than one pass")
    assert swl["median"] < 0.0 < toe["median"], (
        f"median change {swl['median']:+.2f} m at SWL, {toe['median']:+.2f} m at the toe: erosion type expected")
    assert 0.0 < excess["median"] < 0.5, f"median (deposited - eroded) / eroded = {excess['median']:.2f}"
    worst = max(abs(v) for r in rows for v in r["volume_errors"])
    assert worst < 1e-3, f"water volume changed by {worst:.2e} in a flume stage"


@pytest.mark.slow
def test_paper_case_full(tmp_path, record_property):
    """The full default case, one seed (about 7 min, the packing cached or not): it runs its stages
    to the end, keeps the water (volume within 1e-3 per flume stage), keeps every stone in the
    domain and inside the flow record, and ends with x_e inside a band around what packing seeds
    give (asserted -3 D < x_e < 10 D: seeds 1-4 end at -0.07 … +6.83 D, docs/coupling_seeds.md).
    One run's x_e is one draw of a chaotic output: this seed, 2002, ended at +2.36 D and at
    -1.05 D under two roundings of the same contact law (2026-12-15; +2.27 D with the earlier law
    and the hot start, +3.72 D from rest), so the recession itself, with the orderings and
    balances, is asserted over seeds (test_coupled_claims_over_seeds)."""
    import tisim
    from tisim.scene import Scene
    from tisim.simulation import Simulation

    tisim.init()
    sim = Simulation(Scene(load_case("revetment")).build(), tmp_path, log=lambda m: None)
    s = sim.run().details
    c = sim.model
    D = s["diameter"]
    record_property("x_e/D per stage", ", ".join(f"{st['section']['x_e'] / D:+.2f}" for st in c.stage_log))
    record_property("eroded, deposited (m2/m)", f"{s['eroded']:.2f}, {s['deposited']:.2f}")
    record_property("worst volume error", f"{max(abs(v) for v in s['volume_errors']):.1e}")
    record_property("wall time (s)", round(s["wall_s"]))
    assert s["stages"] >= c.c.stages.min_stages, f"{s['stages']} stages run"
    assert max(abs(v) for v in s["volume_errors"]) < 1e-3, "water volume conserved to 0.1 % in each flume stage"
    assert all(h["outside_record"] == 0 for h in c.history), "every stone stays inside the flow record"
    assert -3.0 * D < s["x_e_final"] < 10.0 * D, \
        f"x_e/D = {s['x_e_final'] / D:+.2f} at the end, outside the band packing seeds give (-0.07 … +6.83) by > 3 D"
    c.release()


def _coupled_child(case_file, args, cwd):
    import os
    import subprocess
    import sys
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    env = dict(os.environ, PYTHONPATH=str(root) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    return subprocess.Popen([sys.executable, "-m", "tisim.cli", "run", *([str(case_file)] if case_file else []), *args],
                            cwd=cwd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _interrupt_when(p, marker: str, lines: list) -> int:
    """Read the child's log until ``marker`` appears, then send SIGINT; its exit status."""
    import signal

    for line in p.stderr:
        lines.append(line)
        if marker in line:
            p.send_signal(signal.SIGINT)
            break
    out, err = p.communicate(timeout=600)
    lines.append(err)
    return p.returncode


def _continue_and_compare(out, want_pos, what):
    from tisim.cli import main

    assert main(["run", "--restart", str(out / "checkpoint.h5")]) == 0, f"{what}: --restart failed"
    with h5py.File(out / "result.h5", "r") as f:
        assert f.attrs["status"] == "finished", f.attrs["status"]
        pos = f["stages/2/states/pos"][-1]
        assert f["stages/2/waves/x_e"].shape == (1,), "the interrupted wave is not counted twice"
    assert np.array_equal(pos, want_pos), (
        f"{what}: the continued run's final section differs from the uninterrupted run's by "
        f"{np.abs(pos - want_pos).max():.3g} m")


def test_sigint_in_the_second_stage_continues_to_the_same_section(run, tmp_path):
    """A coupled run in its second stage (continued in a child from the stage's checkpoint)
    gets SIGINT during its DEM wave: exit 130, result ``interrupted``, the checkpoint of the last
    phase kept; ``tisim run --restart`` then ends on the uninterrupted run's section, bit for bit."""
    out = tmp_path / "int"
    p = _coupled_child(None, ["--restart", str(run["out"] / "checkpoint_stage2.h5"), "--out", str(out)], tmp_path)
    log = []
    code = _interrupt_when(p, "staggered coupling of the flume", log)  # the run loop has begun
    text = "".join(log)
    assert code == 130, f"exit status {code} after SIGINT (expected 130):\n{text}"
    assert "Traceback" not in text and "continue with: tisim run --restart" in text, text
    with h5py.File(out / "result.h5", "r") as f:
        assert f.attrs["status"] == "interrupted" and "SIGINT" in f.attrs["message"], dict(f.attrs)
    _continue_and_compare(out, run["final"]["pos"], "SIGINT during stage 2's DEM wave")


@pytest.mark.slow
def test_sigint_in_the_second_flume_stage_of_a_fresh_run(run, tmp_path):
    """The whole case from the start in a child, SIGINT as its second flume stage begins (inside a
    phase: the partial flume run is dropped); --restart repeats stage 2 from the checkpoint of
    stage 1's end and reaches the uninterrupted run's final section, bit for bit (~3 min)."""
    from tisim.options import to_toml

    case = tmp_path / "short.toml"
    case.write_text(to_toml(load_case("revetment", quick=True, overrides=SHORT).options))
    out = tmp_path / "fresh"
    p = _coupled_child(case, ["--out", str(out)], tmp_path)
    log = []
    code = _interrupt_when(p, "stage 2 flume: period 1", log)
    text = "".join(log)
    assert code == 130, f"exit status {code} after SIGINT (expected 130):\n{text}"
    with h5py.File(out / "result.h5", "r") as f:
        assert f.attrs["status"] == "interrupted" and "stage 2's flume run" in f.attrs["message"], dict(f.attrs)
        assert "stages/2" not in f, "the interrupted flume stage wrote nothing"
    _continue_and_compare(out, run["final"]["pos"], "SIGINT in stage 2's flume run")
