"""The concurrent coupler (issue 14): the flume and the stones in one loop."""
import numpy as np
import pytest


def test_a_stone_in_a_steady_current_in_the_flume_reaches_the_morison_terminal_velocity(record_property):
    """A stone (D = 0.1 m, s = 2.65) released at rest 1 m under the surface of the flume's steady
    0.5 m/s current, stepped inside the flume's steps on the flow the flume computes (LiveFlow):
    3 s later it moves with the water horizontally and sinks through it at the terminal speed,
    v = u(x_p) + (0, -w_t), w_t = sqrt((s - 1) g pi D / (2 C_D)) (buoyant weight = drag); u(x_p)
    is the flume's own velocity at the stone, read as the stone kernel reads it.  The issue asks
    2 % of w_t; measured 1.3e-5 (the approach w_t tanh(g' t / w_t) is not quite over at 3 s, as
    in the stones-alone test), so the bound is 1e-4."""
    from tisim.coupling.scenarios import stone_in_current

    r = stone_in_current(U=0.5, D=0.1, s=2.65, cd=1.0, duration=3.0)
    record_property("stone velocity (m/s)", f"{r['vx']:.4f}, {r['vz']:.4f}")
    record_property("expected u + (0, -w_t) (m/s)", f"{r['u']:.4f}, {r['w'] - r['w_t']:.4f}")
    record_property("error / w_t", f"{r['error']:.1e}")
    assert abs(r["u"] - 0.5) < 1e-3, f"the flume's current at the stone is {r['u']:.4f} m/s, not the 0.5 m/s let in"
    assert r["error"] < 1e-4, (f"a stone in a steady current must move at the water's velocity plus the terminal "
                               f"sinking speed: ({r['vx']:.4f}, {r['vz']:.4f}) m/s against ({r['u']:.4f}, "
                               f"{r['w'] - r['w_t']:.4f}) m/s ({100 * r['error']:.3f} % of w_t)")
    assert r["substeps"] >= 3.0 / r["dt_stones"] * (1 - 1e-9), "the stones are sub-stepped at their own step"
    # at the terminal velocity the water's force (exchange.stone_fluid_forces, the peak-force
    # diagnostic's) holds the buoyant weight: straight up, (rho_s - rho) g pi D^2 / 4
    fw = r["buoyant_weight"]
    record_property("water's force on the stone / buoyant weight", f"{r['force_x'] / fw:.1e}, {r['force_z'] / fw:.6f}")
    assert abs(r["force_x"]) < 1e-4 * fw and abs(r["force_z"] / fw - 1.0) < 1e-4, (  # measured 1.3e-5, 5e-7
        f"the water's force on a stone at its terminal velocity must equal its buoyant weight {fw:.3f} N/m, "
        f"upward: got ({r['force_x']:.4f}, {r['force_z']:.4f}) N/m")
    record_property("inertia part / buoyant weight", f"{r['inertia_force'] / fw:.1e}")
    assert r["inertia_force"] < 1e-3 * fw, (  # a steady current: Du/Dt = 0 but for the flume's own round-off
        f"in a steady current the force is all drag: the inertia part is {r['inertia_force']:.3g} N/m")



@pytest.mark.parametrize("shape", [("pair", 1.5), ("block", 1.4)])
def test_a_clump_in_the_flumes_current_sinks_at_the_terminal_velocity_of_its_projected_width(shape):
    """A clump (issue 17; equivalent diameter 0.1 m, long axis horizontal) released in the flume's
    0.5 m/s current: 3 s later it moves with the water and sinks at w_t = sqrt(2 (s - 1) g A /
    (C_D W)), A the union's area, W its horizontal extent (the drag on the width projected
    normal to the relative flow, shared by its discs), without turning (the drag is symmetric
    about its centroid).  Measured: 5.7e-6 (pair), 7.2e-6 (block) of w_t; the water's force on
    its discs, summed (``stone_fluid_forces``: the discs' area shares and projected widths, as
    the step kernel), equals the buoyant weight to 2e-9 and 1.0e-6."""
    from tisim.coupling.scenarios import stone_in_current

    r = stone_in_current(U=0.5, D=0.1, duration=3.0, clump=shape)
    assert r["error"] < 5e-5, (f"{shape[0]}: the clump must sink at u + (0, -w_t) with the drag on its projected width: "
                               f"({r['vx']:.5f}, {r['vz']:.5f}) m/s, w_t = {r['w_t']:.5f} m/s ({r['error']:.1e} of w_t)")
    assert abs(r["theta"]) < 1e-6, f"{shape[0]}: a symmetric clump in a uniform current turned by {r['theta']:.2e} rad"
    fw = r["buoyant_weight"]
    assert abs(r["force_z"] / fw - 1.0) < 1e-5 and abs(r["force_x"]) < 1e-2 * fw, (
        f"{shape[0]}: the water's force on the clump's discs at its terminal velocity must be its buoyant weight "
        f"{fw:.4f} N/m: got ({r['force_x']:.2e}, {r['force_z']:.6f}) N/m")


def test_a_clump_steps_in_a_second_process_as_in_one_and_gives_the_water_its_drag():
    """The overlapped loop carries the clump's rigid-body state back (its discs end bit for bit
    where the one-process loop puts them), and with the one drag term the water takes minus the
    impulse of the clump's discs to round-off (measured 5e-18)."""
    from tisim.coupling.scenarios import stone_in_current

    one = stone_in_current(duration=1.0, clump=("pair", 1.5))
    two = stone_in_current(duration=1.0, clump=("pair", 1.5), overlap=True)
    for q in ("pos", "vel", "omega", "theta"):
        assert np.array_equal(one["state"][q], two["state"][q]), (
            f"the clump's {q} stepped in a second process differs by {np.abs(one['state'][q] - two['state'][q]).max():.3g}")
    r = stone_in_current(duration=3.0, clump=("pair", 1.5), exchange=True)
    given, kept = r["impulse_given"], r["impulse_kept"]
    rel = np.hypot(*(given - r["impulse_held"] + kept)) / np.hypot(*given)
    assert rel < 1e-12, f"the water must take minus the clump's drag impulse: {given} against {kept} N s/m ({rel:.1e})"

# the stepwise case (issue 15: an irregular sea raised in steps, active absorption at the maker)
# cut to a spin-up of 2 periods and 2 periods together, one step of the sea each (Hs 1.5, 3 m);
# the regular wave's concurrent case runs in the demo's test (test_demos.py)
SHORT = {"coupling": {"concurrent": {"spin_up_periods": 2, "periods": 2}},
         "flume": {"waves": {"steps": [1.5, 3.0], "step_start": 14.0, "step_duration": 7.0}}}


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    """The quick stepwise case (concurrent coupling) cut to 2 + 2 periods (SHORT)."""
    import tisim
    from tisim.case import load_case
    from tisim.scene import Scene
    from tisim.simulation import Simulation

    tisim.init()
    out = tmp_path_factory.mktemp("concurrent")
    sim = Simulation(Scene(load_case("revetment_stepwise", quick=True, overrides=SHORT)).build(), out,
                     log=lambda m: None)
    summary = sim.run()
    c = sim.model
    yield dict(out=out, summary=summary, details=summary.details, final=c.stones.state(), coupler=c)
    c.release()


def test_the_concurrent_loop_keeps_the_water_and_every_stone(run):
    """Volume error per period below 1e-4 (the issue's bound; measured ~1e-7 on the quick grid,
    the VOF's cut of F near 0 and 1), no stone outside the flume's window, every stone finite."""
    d = run["details"]
    assert run["summary"].status == "finished", run["summary"].message
    assert d["periods"] == 2 and d["mode"] == "concurrent"
    worst = max(abs(v) for v in d["volume_errors"])
    assert worst < 1e-4, f"water volume error {worst:.2e} in a period with the rubble moving (bound 1e-4)"
    assert d["stones_outside_window"] == 0, f"{d['stones_outside_window']} stones left the flume's window"
    assert np.isfinite(run["final"]["pos"]).all()


def test_the_concurrent_result_has_the_staggered_layout(run):
    """One stage: a row per period, the stone states four times a period with the flume's water
    over the section at the same times, the profiles before and after, the figures of the
    staggered case drawn from them (Fig. 5 from the run's own water); a row per step of the sea
    with its Hs, the periods it ran and the section after it, and its figure."""
    import h5py

    with h5py.File(run["out"] / "result.h5", "r") as f:
        g = f["stages/1"]
        assert g["waves/x_e"].shape == (2,) and g["states/pos"].shape[0] == 8
        assert g["water/u"].shape == (8, g["water_x"].size, g["water_z"].size), "the flume's water with each state"
        assert g["profile_before"].shape == g["profile_after"].shape == f["section/x"].shape
        assert g.attrs["mode"] == "concurrent" and g.attrs["spin_up_periods"] == 2
        assert list(g["waves/sea_step"][...]) == [1, 2] and list(g["waves/hs"][...]) == [1.5, 3.0]
        st = g["sea_steps"]
        assert list(st["hs"][...]) == [1.5, 3.0] and list(st["periods"][...]) == [1, 1], "one row per step of the sea"
        assert np.array_equal(st["profile"][1], g["profile_after"][...], equal_nan=True), "the last step's profile is the run's end"
        assert np.allclose(st["x_e"][...], g["waves/x_e"][...]) and np.allclose(st["eroded"][...], g["waves/eroded"][...])
        assert g["gauges/eta"].shape[1] == 4 and g["gauges/time"].shape[0] == g["gauges/eta"].shape[0] > 100, \
            "the window's four gauges at every flume step"
        assert st["hm0_front"][0] > 0.5, "the waves at the structure's front (step 2 is all passage: NaN)"
        assert 0.75 < g.attrs["packed_fraction_cells"] < 0.95, "the packed discs' solid fraction"
        assert g["waves/force_samples"][0] == 100 and g["waves/peak_force_swl"][0] > 0.0, "the peak force at SWL"
        peak, drag, inertia = (g[f"waves/{n}"][...] for n in ("peak_force_swl", "peak_drag_swl", "peak_inertia_swl"))
        assert np.all(peak <= drag + inertia + 1e-9 * peak) and np.all(g["waves/drag_of_peak_swl"][...] <= drag), \
            "the peak force's parts: |drag + inertia| <= the largest drag + the largest inertia"
    assert [s["hs"] for s in run["details"]["sea_steps"]] == [1.5, 3.0]
    for name in ("profiles.png", "x_e.png", "fig5_stage1.png", "evolution.gif", "sea_steps.png"):
        assert (run["out"] / name).stat().st_size > 5000, name


def test_a_steps_waves_at_the_structure_are_read_after_their_travel_from_the_maker(run):
    """The incident Hm0 of a step is read once the step's own waves reach the separation gauges:
    after the passage (one Tp) and their travel from the maker at the peak's group velocity
    (c_g = 6.10 m/s at Tp = 7 s in 22.1 m; the gauges 305-315 m from the maker: 50.8 s).  Before
    2026-12-21 the window began at the passage, so a quarter to a third of a 20-period step's
    record held the last, lower height's waves.  Its reference, the target sea's Hm0 over the
    same window at the gauges, holds Hs within 3 % over a long record (200 components)."""
    from tisim.coupling.concurrent import target_at_gauges, travel_to_gauges

    c = run["coupler"]
    travel = travel_to_gauges(c.o.flume, c.c.x_toe)
    assert travel == pytest.approx(310.2 / 6.10, rel=0.01), f"travel {travel:.1f} s to the gauges"
    with __import__("h5py").File(run["out"] / "result.h5", "r") as f:
        st = f["stages/1/sea_steps"]
        t_end, start = st["flume_time"][...], st["window_start"][...]
        assert start[1] == pytest.approx(t_end[1] - c.period + c.period + travel, abs=1e-6), "one period, its passage (one Tp), the travel"
        assert np.isnan(st["hm0_target"][1]) and np.isnan(st["hm0_incident"][1]), "no record of the step's own waves yet"
    hm0 = target_at_gauges(c.o.flume, c.c.x_toe, 0.0, 1400.0, lambda t: 2.0)
    assert hm0 == pytest.approx(2.0, rel=0.03), f"the target sea's Hm0 over 200 Tp: {hm0:.3f} m against Hs = 2 m"


def test_a_restart_from_the_end_of_the_spin_up_gives_the_same_stones(run, tmp_path):
    """The coupled period run again from ``checkpoint_spun_up.h5`` (the flume's water, porosity
    and clock, the stones and their contacts) reproduces the uninterrupted run bit for bit."""
    from tisim.simulation import Simulation

    import h5py

    sim = Simulation.restart(run["out"] / "checkpoint_spun_up.h5", tmp_path, log=lambda m: None)
    assert sim.model.spun_up and sim.model.periods == 0
    sim.run()
    pos = sim.model.stones.state()["pos"]
    sim.model.release()
    assert np.array_equal(pos, run["final"]["pos"]), (
        f"restarted stones differ by {np.abs(pos - run['final']['pos']).max():.3g} m")
    with h5py.File(tmp_path / "result.h5", "r") as a, h5py.File(run["out"] / "result.h5", "r") as b:
        for name in ("hs", "x_e", "eroded", "hm0_front"):   # the sea's steps written once each, as uninterrupted
            assert np.array_equal(a[f"stages/1/sea_steps/{name}"][...], b[f"stages/1/sea_steps/{name}"][...],
                                  equal_nan=True), name
        assert np.array_equal(a["stages/1/gauges/eta"][...], b["stages/1/gauges/eta"][...]), "the gauges once each"


def test_the_stones_in_a_second_process_step_as_in_the_flumes_own():
    """The overlapped loop (``coupling.concurrent.overlap``: the stones in a child process while
    the flume makes its next step) on a one-way coupling, where the flume does not feel the stone:
    the stone ends bit for bit where the one-process loop puts it, at the flume's clock."""
    from tisim.coupling.scenarios import stone_in_current

    one = stone_in_current(duration=1.0)
    two = stone_in_current(duration=1.0, overlap=True)
    for q in ("pos", "vel", "omega"):
        assert np.array_equal(one["state"][q], two["state"][q]), (
            f"the stone's {q} stepped in a second process differs from the one-process loop's by "
            f"{np.abs(one['state'][q] - two['state'][q]).max():.3g}")
    assert two["substeps"] == one["substeps"] and two["time"] == one["time"]
    assert abs(two["time"] - 1.0) < 1e-9, "the stones' clock lands on the flume's"


def test_the_stones_process_reports_a_stone_error_and_its_end():
    """A failure in the child comes back as the stone model's own error with its message (a step
    above the contact law's stable limit), and a child that died is named, not waited for."""
    import tisim
    from tisim.coupling.stone_process import StoneProcess
    from tisim.dem.model import StoneError, StoneModel
    from tisim.dem.options import StoneOptions
    from tisim.options import parse

    tisim.init()
    o = parse(StoneOptions, dict(diameter=0.1, domain={"x": [0.0, 4.0], "z": [0.0, 4.0]},
                                 fill={"region": [[1.0, 1.0], [2.0, 1.0], [2.0, 2.0], [1.0, 2.0]]}))
    m = StoneModel(o)
    m.set_stones([[1.5, 1.5]], 0.05)
    p = StoneProcess(m, 16)
    try:
        p.load(m)
        p.submit(np.zeros(16), 1, 10.0 * m.dt_crit, 0.0)
        with pytest.raises(StoneError, match="above the stable limit"):
            p.collect()
        assert not p.pending
        p._proc.kill()
        p._proc.wait()
        with pytest.raises(StoneError, match="ended unexpectedly"):
            p.load(m)
    finally:
        p.close()


def test_one_exchange_term_the_water_takes_minus_the_stones_drag():
    """``exchange = "drag"``: a stone sinking through the flume's current at its terminal speed
    receives a drag impulse equal to its buoyant weight x time plus its momentum, and the water
    takes minus the same impulse, to round-off (the stone under water: every face beside it has
    its momentum equation).  The stone still reaches the terminal velocity relative to the water."""
    from tisim.coupling.scenarios import stone_in_current

    r = stone_in_current(duration=3.0, exchange=True)
    # the impulse of the last stones' step is held for the water's next step
    given, kept = r["impulse_given"], r["impulse_kept"]
    rel = np.hypot(*(given - r["impulse_held"] + kept)) / np.hypot(*given)
    assert rel < 1e-12, (f"the water must take minus the stones' drag impulse: stones {given} N s/m, water {kept} "
                         f"N s/m (relative mismatch {rel:.2e})")
    # momentum: (m + m') dv/dt = drag - W (+ the inertia term, ~0 in a current): the drag's impulse
    # is W t + (m + m') v_end; measured within 1.2 % (the water's reaction to the stone, w = -0.05
    # m/s at it, gives the inertia term that the closed form leaves out)
    mass = (2650.0 + 1000.0 * 0.2) * np.pi * 0.1 ** 2 / 4.0      # stone + added mass (C_a = C_M - 1)
    want = np.array([mass * r["vx"], r["buoyant_weight"] * 3.0 + mass * r["vz"]])
    assert np.all(np.abs(given - want) < 0.03 * np.abs(want)), (
        f"the stone's drag impulse must be its momentum change plus W t: {given} against {want} N s/m")
    # measured 5.5e-3 (one-way 1.3e-5): the water the stone pushes down (its own wake in its cell) is
    # the velocity it reads; the 2 % bound for the terminal speed
    assert r["error"] < 2e-2, f"the stone still moves at u + (0, -w_t): error {r['error']:.2e} of w_t"


def test_a_face_force_reaches_the_water_through_the_predictor_exactly():
    """``FlumeModel.set_face_forces``: a force f on a face's water for one step changes the
    predictor's velocity by f dt / (rho dx dz den) with den = gamma / beta (the implicit
    resistance's denominator), i.e. the face's momentum by f dt, to round-off (dt the velocities'
    step, ``momentum_step``: the mean of the last and this step); faces beside dry
    cells drop it, and the step after holds none."""
    import tisim
    from tisim.flume.layout import F_B, F_GVF, F_UT
    from tisim.flume.model import FlumeModel
    from tisim.flume.options import FlumeOptions
    from tisim.options import parse

    tisim.init()
    f = FlumeModel(parse(FlumeOptions, dict(x=[0.0, 4.0], z=[-2.0, 1.0], dx=0.25, dz=0.25, water={"level": 0.0})))
    f.step(0.02)   # so that the forced step's momentum advances over (0.02 + 0.01) / 2 (momentum_step)
    sd = f.state_dict()
    g = f.grid
    fx, fz = np.zeros((g.nx + 1, g.nz)), np.zeros((g.nx, g.nz + 1))
    fx[5, 3], fz[7, 4], fx[5, 10] = 120.0, -80.0, 50.0     # z-row 10 is above the water: dropped
    kept_x, kept_z = f.face_force_applied()
    assert kept_x[5, 3] and kept_z[7, 4] and not kept_x[5, 10]
    f.step(0.01)
    X0, Z0 = f.X.to_numpy(), f.Z.to_numpy()
    f.load_state_dict(sd)
    dt_u = f.momentum_step(0.01)
    assert abs(dt_u - 0.015) < 1e-15, f"the velocities' step after 0.02 s and 0.01 s: {dt_u} s, not their mean"
    f.set_face_forces(fx, fz)
    f.step(0.01)
    X1, Z1 = f.X.to_numpy(), f.Z.to_numpy()
    scale = f.options.density * g.dx * g.dz / dt_u
    got_x = scale * (X1[F_UT] - X0[F_UT]) * X1[F_GVF] / X1[F_B]
    got_z = scale * (Z1[F_UT] - Z0[F_UT]) * Z1[F_GVF] / Z1[F_B]
    assert abs(got_x[5, 3] / 120.0 - 1.0) < 1e-10 and abs(got_z[7, 4] / -80.0 - 1.0) < 1e-10, (
        f"the face's momentum must change by f dt_u: got {got_x[5, 3]:.6f}, {got_z[7, 4]:.6f} N against 120, -80")
    got_x[5, 3] = got_z[7, 4] = 0.0
    assert np.abs(got_x).max() < 1e-9 and np.abs(got_z).max() < 1e-9, "only the forced faces change, a dry one not"
    f.step(0.01)   # one step only: the next holds none
    assert not f.source_pending


def test_an_impulse_at_the_surface_goes_down_to_the_water():
    """DragExchange: a stone's impulse spread to faces beside dry cells (a stone at the surface)
    goes down its column to the nearest face with a momentum equation; the water then keeps all
    of it (to round-off), a column with no such face below loses it (counted)."""
    from types import SimpleNamespace

    from tisim.coupling.exchange import DragExchange
    from tisim.grid import Grid

    g = Grid(x0=0.0, z0=0.0, dx=1.0, dz=0.5, nx=4, nz=6)
    de = DragExchange(g)
    de.last = np.zeros((3, 2))
    pos = np.array([[0.3, 2.2], [1.6, 1.1], [3.5, 0.2]])    # stones' centres (x, z) in m
    de.take({"pos": pos}, np.c_[np.zeros((3, 7)), [[1.0, -2.0], [0.5, 0.25], [-1.0, 3.0]]])
    assert np.allclose([de.jx.sum(), de.jz.sum()], de.given), "the faces hold the stones' impulse"
    kept_x = np.zeros((5, 6), bool)
    kept_z = np.zeros((4, 7), bool)
    kept_x[1:4, :3] = True      # water up to z = 1.5 m in the inner columns; column x = 3-4 m dry
    kept_z[:3, 1:3] = True
    flume = SimpleNamespace(face_force_applied=lambda F=None, i0=0: (kept_x, kept_z))
    jx0, jz0 = de.jx.copy(), de.jz.copy()
    fx, fz = de.forces(flume, 0.1)
    assert np.all(fx[~kept_x] == 0.0) and np.all(fz[~kept_z] == 0.0), "only faces with a momentum equation get a force"
    lost_x = jx0[~kept_x & ~np.maximum.accumulate(kept_x, axis=1)].sum()
    lost_z = jz0[~kept_z & ~np.maximum.accumulate(kept_z, axis=1)].sum()
    assert abs(-fx.sum() * 0.1 - (jx0.sum() - lost_x)) < 1e-12 and abs(-fz.sum() * 0.1 - (jz0.sum() - lost_z)) < 1e-12
    assert np.allclose(de.applied, -(de.offered - [lost_x, lost_z])), "what is not lost is kept, equal and opposite"
    # lost: the third stone's (x = 3.5 m) z-impulse in the dry column and half its x-impulse (-0.5) on
    # the closed end face x = 4 m; the first's (x = 0.3 m) share 0.7 of its x-impulse 1.0 on the end face x = 0
    assert abs(lost_z - 3.0) < 1e-12 and abs(lost_x - 0.2) < 1e-12, (lost_x, lost_z)
