"""Stones with shape (issue 17): rigid clumps of discs against closed forms.

The union's area, centre and moment of inertia (Green's theorem on the boundary arcs) against
closed forms and a fine raster; the discs' diagnostic shares against the body's totals; free
flight (parabola, constant spin, rigid discs); a rectangle-like clump on an incline (sliding at
g (sin - mu cos), the sliding threshold tan(theta) = mu and the toppling threshold
tan(theta) = (w/2) / (h/2 + r) of a block on two supports); a collision of two clumps (momentum
and angular momentum); sinking at the terminal velocity on the projected width; restart bit for
bit; the Rosin-Rammler grading.
"""
import math

import numpy as np
import pytest

from helpers import stone_options
from tisim.dem.clumps import (ClumpSet, diagnostic_shares, generate_clumps, lens_area, make_clump, rosin_rammler_masses,
                              rosin_rammler_n, shape_template, union_moments)
from tisim.dem.model import StoneModel

G = 9.81
D = 0.375


def raster_moments(centres, radii, n=3000):
    """Area, centroid and polar moment about the centroid of a union of discs on an n x n raster."""
    c, r = np.asarray(centres, float), np.asarray(radii, float)
    lo, hi = (c - r[:, None]).min(0), (c + r[:, None]).max(0)
    xs = np.linspace(lo[0], hi[0], n + 1)
    zs = np.linspace(lo[1], hi[1], n + 1)
    xm, zm = 0.5 * (xs[1:] + xs[:-1]), 0.5 * (zs[1:] + zs[:-1])
    X, Z = np.meshgrid(xm, zm)
    inside = np.zeros(X.shape, bool)
    for (cx, cz), rk in zip(c, r):
        inside |= (X - cx) ** 2 + (Z - cz) ** 2 < rk * rk
    da = (xs[1] - xs[0]) * (zs[1] - zs[0])
    A = inside.sum() * da
    cen = np.array([X[inside].sum(), Z[inside].sum()]) * da / A
    J = (((X - cen[0]) ** 2 + (Z - cen[1]) ** 2)[inside]).sum() * da
    return A, cen, J


# ---------------------------------------------------------------------- geometry
def test_union_of_one_and_two_discs_matches_closed_forms():
    """One disc: A = pi r^2, J = pi r^4 / 2; two overlapping discs: A = 2 pi r^2 - lens, centroid at
    the midpoint; a disc inside another counts once.  Within 1e-12 (relative; Gauss-Legendre on arcs)."""
    A, c, J = union_moments([[0.3, -0.2]], [0.5])
    assert A == pytest.approx(math.pi * 0.25, rel=1e-12) and np.allclose(c, [0.3, -0.2], atol=1e-12)
    assert J == pytest.approx(math.pi * 0.5 ** 4 / 2, rel=1e-12), "polar moment of a disc"
    A, c, J = union_moments([[0.0, 0.0], [0.7, 0.0]], [0.5, 0.5])
    assert A == pytest.approx(2 * math.pi * 0.25 - lens_area(0.5, 0.5, 0.7), rel=1e-12), "two discs less their lens"
    assert np.allclose(c, [0.35, 0.0], atol=1e-12)
    A, c, J = union_moments([[0.0, 0.0], [0.2, 0.1]], [1.0, 0.5])
    assert A == pytest.approx(math.pi, rel=1e-12) and J == pytest.approx(math.pi / 2, rel=1e-12), (
        "a disc inside another adds nothing")


@pytest.mark.parametrize("shape, elongation", [("pair", 1.5), ("triangle", 1.0), ("block", 1.3), ("rock4", 1.4)])
def test_union_moments_match_a_raster(shape, elongation):
    """Area, centroid and polar moment of each library shape against a 3000^2 raster of the union
    (measured 2e-6 to 1.2e-5 in the area, 2.6e-5 in the moment: the raster's error): within 1e-4
    (relative; the centroid within 1e-4 of the size)."""
    cen, rad = shape_template(shape, elongation)
    cen = cen + np.array([0.1, -0.3])  # off the origin, so the centroid is found, not assumed
    A, c, J = union_moments(cen, rad)
    Ar, cr, Jr = raster_moments(cen, rad)
    size = math.sqrt(A)
    assert A == pytest.approx(Ar, rel=1e-4), f"{shape}: area {A:.6f} against the raster's {Ar:.6f}"
    assert np.abs(c - cr).max() < 1e-4 * size, f"{shape}: centroid {c} against the raster's {cr}"
    assert J == pytest.approx(Jr, rel=1e-4), f"{shape}: polar moment {J:.6f} against the raster's {Jr:.6f}"
    assert union_moments(cen, rad)[0] < math.pi * (rad ** 2).sum(), "the union is less than the sum of its discs"


@pytest.mark.parametrize("shape, elongation", [("disc", 1.0), ("pair", 1.8), ("triangle", 1.0), ("block", 1.0),
                                               ("block", 1.6), ("rock3", 1.0), ("rock4", 1.6)])
def test_clump_scaled_to_its_equivalent_diameter_and_shares(shape, elongation):
    """make_clump: the union's area is that of the disc of diameter D (1e-12); the area shares sum
    to it; the diagnostic shares give the body's mass, centre and inertia exactly (1e-12)."""
    c = make_clump(*shape_template(shape, elongation), diameter=D)
    assert c.area == pytest.approx(math.pi * D * D / 4, rel=1e-12) and c.diameter == pytest.approx(D, rel=1e-12)
    assert c.shares.sum() == pytest.approx(c.area, rel=1e-12)
    M, I = 2650 * c.area, 2650 * c.inertia_area
    s = diagnostic_shares(c, M, I)
    assert s[:, 0].sum() == pytest.approx(M, rel=1e-12)
    assert np.abs(s[:, 0] @ c.offsets).max() < 1e-12 * M * D, "the mass shares' centre is the union's centroid"
    assert (s[:, 1] + s[:, 0] * (c.offsets ** 2).sum(1)).sum() == pytest.approx(I, rel=1e-12)


def test_bad_clumps_are_refused():
    with pytest.raises(ValueError, match="connected"):
        make_clump([[0.0, 0.0], [3.0, 0.0]], [1.0, 1.0])
    with pytest.raises(ValueError, match="1 to 6 discs"):
        make_clump(np.zeros((7, 2)), np.ones(7))
    with pytest.raises(ValueError, match="elongation"):
        shape_template("pair", 2.5)


# ---------------------------------------------------------------------- grading
def test_rosin_rammler_grading_has_the_asked_m50_and_width():
    """20000 masses drawn for M85/M15 = 2.25 (the Rock Manual's narrow grading band): M50 within
    1.5 % and M85/M15 within 3 % (sampling error ~0.5 % and ~1 %); n = 2.5 / ln(M85/M15) within 2 %."""
    rng = np.random.default_rng(4)
    m = rosin_rammler_masses(20000, 100.0, 2.25, rng, passing=(0.0, 1.0))
    q15, q50, q85 = np.quantile(m, [0.15, 0.5, 0.85])
    assert q50 == pytest.approx(100.0, rel=0.015), f"M50 {q50:.2f}, asked 100"
    assert q85 / q15 == pytest.approx(2.25, rel=0.03), f"M85/M15 {q85 / q15:.3f}, asked 2.25"
    assert rosin_rammler_n(2.25) == pytest.approx(2.5 / math.log(2.25), rel=0.02)
    clumps = generate_clumps(200, np.random.default_rng(1), shapes=(("block", 1), ("triangle", 1)), d50=D,
                             ratio_85_15=2.25)
    areas = np.array([c.area for c in clumps])
    assert len({len(c.radii) for c in clumps}) == 2, "both shapes drawn"
    assert np.median(areas) == pytest.approx(math.pi * D * D / 4, rel=0.15), "the clumps' median mass is M50"


# ---------------------------------------------------------------------- motion
def _model(**over) -> StoneModel:
    return StoneModel(stone_options(**over), seed=1)


def test_free_flight_is_a_parabola_with_constant_spin_and_rigid_discs():
    """No contact: the centre follows the leapfrog's parabola (1e-12 m), the spin stays constant and
    theta grows as omega t (1e-12), and the discs keep their distances (1e-12 m)."""
    c = make_clump(*shape_template("block", 1.4), diameter=D)
    m = _model()
    m.set_clumps(ClumpSet([c], np.array([[0.0, 1.0]]), np.array([0.3])), vel=[[1.0, 0.5]], omega=[2.0])
    d0 = np.linalg.norm(m.state()["pos"][:, None] - m.state()["pos"][None], axis=-1)
    n = 3000
    m.advance(n)
    b = m.bodies()
    dt = m.dt
    # leapfrog from v^{-1/2} = v0: z_n = z0 + n dt w0 - g dt^2 n (n + 1) / 2
    assert b["pos"][0, 0] == pytest.approx(n * dt * 1.0, abs=1e-12)
    assert b["pos"][0, 1] == pytest.approx(1.0 + n * dt * 0.5 - G * dt * dt * n * (n + 1) / 2, abs=1e-12)
    assert b["omega"][0] == pytest.approx(2.0, abs=1e-12) and b["theta"][0] == pytest.approx(0.3 + 2.0 * n * dt, abs=1e-11)
    d1 = np.linalg.norm(m.state()["pos"][:, None] - m.state()["pos"][None], axis=-1)
    assert np.abs(d1 - d0).max() < 1e-12, "the clump is rigid"
    d = m.diagnostics()
    ke = 0.5 * b["mass"][0] * b["vel"][0] @ b["vel"][0] + 0.5 * b["inertia"][0] * b["omega"][0] ** 2
    assert d["kinetic_energy"] + d["rotational_energy"] == pytest.approx(ke, rel=1e-9), "the body's kinetic energy"
    assert np.allclose(d["momentum"], b["mass"][0] * b["vel"][0], rtol=1e-12)
    assert d["potential_energy"] == pytest.approx(b["mass"][0] * G * b["pos"][0, 1], rel=1e-12)


def _block_on_incline(theta_deg, mu, elongation=1.0, t_end=2.0):
    """A block clump (4 discs) at rest on a plane wall inclined at theta, long side on the slope:
    its acceleration along the slope (after the transient), largest rotation, and the closed-form
    toppling angle atan((w/2) / (h/2 + r)) (w, h: the disc centres' rectangle, r their radius)."""
    th = math.radians(theta_deg)
    down = np.array([math.cos(th), -math.sin(th)])
    n_up = np.array([math.sin(th), math.cos(th)])
    c = make_clump(*shape_template("block", elongation), diameter=D)
    r, w, h = c.radii[0], 2 * c.offsets[:, 0].max(), 2 * c.offsets[:, 1].max()
    m = _model(walls=[{"points": [list(-20 * down), list(20 * down)]}],
               contact={"friction": mu, "wall_friction": mu, "restitution": 0.5},
               domain={"x": [-25.0, 25.0], "z": [-25.0, 25.0]})
    kn = m.options.contact.normal_stiffness
    centre = n_up * (h / 2 + r - 2650 * c.area * G * math.cos(th) / 2 / kn)  # on its static overlaps
    m.set_clumps(ClumpSet([c], centre[None], np.array([-th])))
    ts, vs, rot = [], [], []
    for _ in range(int(t_end / m.dt / 50)):
        m.advance(50)
        b = m.bodies()
        ts.append(m.time)
        vs.append(b["vel"][0] @ down)
        rot.append(abs(b["theta"][0] + th))
    ts, vs = np.array(ts), np.array(vs)
    late = ts > 0.3 * t_end
    return dict(a=np.polyfit(ts[late], vs[late], 1)[0], rotation=max(rot),
                moved=float(np.linalg.norm(m.bodies()["pos"][0] - centre)),
                topple=math.degrees(math.atan((w / 2) / (h / 2 + r))))


@pytest.mark.parametrize("theta, mu", [(20.0, 0.3), (30.0, 0.2)])
def test_block_slides_at_g_sin_minus_mu_cos(theta, mu):
    """tan(theta) > mu, below the toppling angle: the block slides without turning at
    g (sin(theta) - mu cos(theta)), within 2e-12 (relative; measured 3.9e-13), rotation under 1e-3 rad
    (measured 4e-5 to 1.7e-4)."""
    out = _block_on_incline(theta, mu, elongation=1.6 if theta > 25 else 1.0)
    th = math.radians(theta)
    want = G * (math.sin(th) - mu * math.cos(th))
    assert theta < out["topple"]
    assert out["a"] == pytest.approx(want, rel=2e-12), f"block sliding on {theta} deg, mu={mu}: a = {out['a']:.12f}, g(sin - mu cos) = {want:.12f}"
    assert out["rotation"] < 1e-3, f"a sliding block turned by {out['rotation']:.2e} rad"


@pytest.mark.parametrize("elongation, mu", [(1.0, 0.6), (1.6, 0.8)])
def test_block_stands_below_and_topples_above_the_closed_form_angle(elongation, mu):
    """tan(theta) < mu (no sliding): half a degree below atan((w/2)/(h/2 + r)) (23.20 deg at
    elongation 1, 34.44 deg at 1.6) the block stands (moved under 0.001 D, measured 2e-4 D; turned
    under 0.01 rad in 2 s, measured 4.2e-3 rad: it rocks on its contacts' springs after being set
    down); half a degree above it topples (turned over 1 rad; measured 7.2-7.5 rad)."""
    th_t = _block_on_incline(10.0, mu, elongation)["topple"]
    assert math.tan(math.radians(th_t + 0.5)) < mu, "no sliding at these angles"
    below = _block_on_incline(th_t - 0.5, mu, elongation)
    above = _block_on_incline(th_t + 0.5, mu, elongation)
    assert below["moved"] < 1e-3 * D and below["rotation"] < 1e-2, (
        f"block (elongation {elongation}) at {th_t - 0.5:.2f} deg, 0.5 deg below toppling at {th_t:.2f}: moved "
        f"{below['moved'] / D:.2e} D, turned {below['rotation']:.2e} rad")
    assert above["rotation"] > 1.0, (f"block at {th_t + 0.5:.2f} deg, 0.5 deg above toppling at {th_t:.2f}: turned "
                                     f"only {above['rotation']:.3f} rad")


def test_block_stands_below_and_slides_above_the_friction_angle():
    """Below the toppling angle: 1 degree under atan(mu) the block stands (moved under 0.001 D);
    1 degree over it slides (moved over 0.1 D in 2 s)."""
    mu = 0.3
    th_s = math.degrees(math.atan(mu))
    below, above = _block_on_incline(th_s - 1.0, mu), _block_on_incline(th_s + 1.0, mu)
    assert below["moved"] < 1e-3 * D, f"block 1 deg below the friction angle moved {below['moved'] / D:.2e} D"
    assert above["moved"] > 0.1 * D and above["rotation"] < 1e-3, (
        f"block 1 deg above the friction angle: moved {above['moved'] / D:.3f} D, turned {above['rotation']:.2e} rad")


@pytest.mark.parametrize("mu", [0.0, 0.5])
def test_collision_of_two_clumps_keeps_momentum_and_angular_momentum(mu):
    """No gravity, e = 0.5: an off-centre impact of a block on a triangle sets both spinning; linear
    momentum is kept within 1e-14 (relative to M |V0|; measured 2e-16); the angular momentum
    about the origin, sum (M X x V + I omega), within 1e-12 without friction (the torques r_k x F_k
    of the normal forces: measured 2e-14) and 1e-2 with friction 0.5 (measured 3.2e-3): the tangential force acts
    at each disc's radius, so a pair's torques differ by F_t x overlap, as in the disc model and
    most DEM codes; the kinetic energy does not grow."""
    blk = make_clump(*shape_template("block", 1.4), diameter=D)
    tri = make_clump(*shape_template("triangle"), diameter=D)
    m = _model(forces={"gravity": 0.0}, contact={"restitution": 0.5, "friction": mu, "wall_friction": mu})
    m.set_clumps(ClumpSet([blk, tri], np.array([[-0.5, 0.08], [0.0, 0.0]]), np.array([0.2, 0.0])),
                 vel=[[2.0, 0.0], [0.0, 0.0]])

    def totals():
        b = m.bodies()
        p = (b["mass"][:, None] * b["vel"]).sum(0)
        L = (b["mass"] * (b["pos"][:, 0] * b["vel"][:, 1] - b["pos"][:, 1] * b["vel"][:, 0])
             + b["inertia"] * b["omega"]).sum()
        e = 0.5 * (b["mass"] * (b["vel"] ** 2).sum(1) + b["inertia"] * b["omega"] ** 2).sum()
        return p, L, e, b

    p0, L0, e0, b0 = totals()
    m.advance(int(0.2 / m.dt))
    p1, L1, e1, b1 = totals()
    assert m.diagnostics()["contacts"] == 0, "the clumps have parted"
    assert np.abs(b1["omega"]).min() > 0.5, f"an off-centre impact spins both: omega {b1['omega']}"
    assert b1["vel"][1, 0] > 0.5, "the triangle was hit"
    assert np.abs(p1 - p0).max() < 1e-14 * abs(p0[0]), f"momentum {p0} -> {p1}"
    tol = 1e-12 if mu == 0 else 1e-2
    assert abs(L1 / L0 - 1) < tol, f"angular momentum {L0:.12g} -> {L1:.12g} (friction {mu})"
    assert e1 < e0, f"kinetic energy grew in an inelastic impact: {e0:.6g} -> {e1:.6g} J/m"


WATER = dict(forces={"buoyancy": "submerged_fraction", "morison": True, "inertia_coefficient": 1.2,
                     "drag_coefficient": 1.0, "water_density": 1000.0, "swl": 0.0},
             flow={"kind": "still"}, domain={"x": [-10.0, 10.0], "z": [-40.0, 5.0]})


@pytest.mark.parametrize("turn", [0.0, math.pi / 2])
def test_clump_sinks_at_the_terminal_velocity_of_its_projected_width(turn):
    """A block (elongation 1.6) released at rest under water, long side horizontal or vertical,
    sinks without turning at w_t tanh(g' t / w_t), w_t = sqrt(2 (s - 1) g A / (C_D W)), g' =
    (s - 1) g / (s + C_a): buoyancy on the union's area, drag on its width W normal to the
    flow, added mass on the area.  Within 5e-7 after 3 s (measured 4e-9 flat, 4.1e-8 upright); the
    two orientations sink at 2.80 and 3.54 m/s (sqrt of the width ratio)."""
    c = make_clump(*shape_template("block", 1.6), diameter=D)
    m = _model(**WATER)
    m.set_clumps(ClumpSet([c], np.array([[0.0, -1.0]]), np.array([turn])))
    m.advance(int(3.0 / m.dt))
    b = m.bodies()
    w = -b["vel"][0, 1]
    ext = c.offsets @ np.array([math.cos(turn), math.sin(turn)])
    width = float((ext + c.radii).max() - (ext - c.radii).min())  # horizontal extent
    s, ca = 2.65, 0.2
    wt = math.sqrt(2 * (s - 1) * G * c.area / (1.0 * width))
    gp = (s - 1) * G / (s + ca)
    want = wt * math.tanh(gp * m.time / wt)
    assert w == pytest.approx(want, rel=5e-7), f"turn {turn:.2f}: sinking at {w:.7f} m/s, closed form {want:.7f} (W = {width:.4f} m)"
    assert abs(b["omega"][0]) < 1e-9, "a symmetric clump sinks without turning"


def test_restart_continues_bit_for_bit(tmp_path):
    """A heap of 12 clumps dropped into a box: state_dict after 0.2 s, loaded into a fresh model,
    continues to the same state after 0.3 s more, bit for bit."""
    rng = np.random.default_rng(3)
    clumps = generate_clumps(12, rng, shapes=(("block", 1), ("triangle", 1), ("pair", 1)), d50=D)
    xs = np.array([[-0.8 + 0.55 * (k % 4), 0.4 + 0.6 * (k // 4)] for k in range(12)])
    over = dict(walls=[{"points": [[-1.5, 3.0], [-1.5, 0.0], [1.5, 0.0], [1.5, 3.0]]}],
                domain={"x": [-2.0, 2.0], "z": [-1.5, 4.0]})
    a = _model(**over)
    a.set_clumps(ClumpSet(clumps, xs, rng.uniform(0, math.pi, 12)))
    a.advance(int(0.2 / a.dt))
    sd = a.state_dict()
    b = _model(**over)
    b.load_state_dict(sd)
    n = int(0.3 / a.dt)
    a.advance(n)
    b.advance(n)
    assert a.diagnostics()["contacts"] > 0, "the clumps touch"
    for k in ("pos", "vel", "theta", "omega"):
        assert np.array_equal(a.bodies()[k], b.bodies()[k]), f"restart differs in the bodies' {k}"
        assert np.array_equal(a.state()[k], b.state()[k]), f"restart differs in the discs' {k}"


# ---------------------------------------------------------------------- the case file
CASE = '''
[run]
name = "clump_box"
end_time = 0.5
seed = 4
progress = "none"
[output]
state_every = 0.25
animation = "none"
[stones]
diameter = 0.375
grading = "rosin_rammler"
grading_ratio = 2.0
domain = { x = [-0.5, 4.5], z = [-0.5, 6.0] }
fill = { region = [[0.0, 0.0], [4.0, 0.0], [4.0, 3.0], [0.0, 3.0]], lattice = "square", spacing = 1.05, jitter = 0.02 }
walls = [ { points = [[0.0, 6.0], [0.0, 0.0], [4.0, 0.0], [4.0, 6.0]] } ]
shape = { kinds = ["block", "triangle", "pair"], weights = [2.0, 1.0, 1.0], elongation = [1.1, 1.5] }
[stones.settle]
trim_above = [[0.0, 1.2], [4.0, 1.2]]
trim_rule = "top"
max_speed = 0.02
max_time = 5.0
'''


def test_a_case_of_clumps_is_filled_settled_trimmed_and_run(tmp_path):
    """[stones.shape] in a stone-only case: the fill places seeded clumps of the three kinds
    (weights 2:1:1) with Rosin-Rammler sizes; settling and trimming (rule top) keep whole clumps,
    every disc of which is under the profile; the run writes per-disc snapshots and ends
    finished, with the clumps at rest."""
    from tisim.io.results import open_results
    from tisim.scene import Scene
    from tisim.simulation import Simulation

    scene = Scene.from_case(CASE).build()
    m = scene.stones
    b0 = m.bodies()
    counts = np.bincount(b0["count"], minlength=5)
    assert counts[4] > counts[3] > 0 and counts[2] > 0, f"kinds drawn 2:1:1 (blocks, triangles, pairs): {counts}"
    assert b0["diameter"].std() > 0.05 * 0.375, "graded sizes"
    res = Simulation(scene, tmp_path / "run", log=lambda msg: None).run()
    s, b = m.state(), m.bodies()
    assert m.n_bodies < len(b0["pos"]), "the trim removed clumps"
    assert m.n == int(b["count"].sum()), "whole clumps kept"
    assert ((s["pos"][:, 1] + s["radius"]).max()) < 1.2 + 0.375, "every kept clump's top was under the profile"
    assert m.diagnostics()["max_speed"] < 0.05, "the trimmed heap of clumps stands"
    with open_results(res.result) as r:
        assert r.status == "finished"
        assert r.row("stones/snapshots", -1)["pos"].shape == (m.n, 2), "snapshots hold the discs"


def test_a_clump_run_restarts_from_its_checkpoint_exactly(tmp_path):
    """A clump case stopped at 0.25 s and continued with ``tisim run --restart`` reaches the
    uninterrupted run's state at 0.5 s bit for bit (the bodies' arrays travel in the checkpoint)."""
    from tisim.cli import main
    from tisim.io.results import open_results
    from tisim.scene import Scene
    from tisim.simulation import Simulation

    full = Simulation(Scene.from_case(CASE).build(), tmp_path / "full", log=lambda msg: None).run()
    part = Simulation(Scene.from_case(CASE).build(), tmp_path / "part", log=lambda msg: None).run(end_time=0.25)
    assert main(["run", "--restart", str(part.result.parent / "checkpoint.h5")]) == 0
    with open_results(full.result) as a, open_results(part.result) as b:
        assert b.status == "finished" and b.times("stones/snapshots")[-1] == a.times("stones/snapshots")[-1] == 0.5
        want, got = a.row("stones/snapshots", -1), b.row("stones/snapshots", -1)
    for k in ("pos", "vel", "omega", "theta"):
        assert np.array_equal(got[k], want[k]), f"the continued clump run differs in {k}"


# the paper's case with clumps: the fill raised so that the clumps (spaced for the largest) reach
# the crest, the trim rule top (benchmarks/clump_packing.py's clumps_mu_r variant); mu_r = 0.3 kept
PAPER_CLUMPS = {"stones": {
    "shape": {"kinds": ["block", "triangle"], "elongation": [1.2, 1.5]},
    "fill": {"region": [[0.0, -7.6], [25.47, -7.6], [25.47, 30.0], [0.0, 30.0]], "spacing": 1.05, "jitter": 0.02},
    "domain": {"x": [-60.0, 27.0], "z": [-16.0, 34.0]},
    "walls": [{"name": "seabed, lower mound and back wall",
               "points": [[-60.0, -14.5], [-14.2, -14.5], [-5.0, -7.6], [25.47, -7.6], [25.47, 34.0]]}],
    "settle": {"temporary_walls": [{"name": "front wall", "points": [[0.0, -7.6], [0.0, 34.0]]}], "trim_rule": "top"}}}


@pytest.mark.slow
def test_the_papers_case_runs_with_clumps(tmp_path):
    """The staggered paper case (quick) with clumps, one stage of one DEM wave: the section
    packs (clumps, the face near the design's SWL crossing 10.13 m: within 2 D; seed 2002 is
    the case's; seed 1 packed at 10.60 m in a full quick run), the stage runs, every clump stays in the domain, and
    the moved-stone count counts clumps, not discs.  About 8 min here (the packing is 5)."""
    from tisim.case import load_case
    from tisim.scene import Scene
    from tisim.simulation import Simulation
    from helpers import merge

    over = merge(PAPER_CLUMPS, {"coupling": {"stages": {"max_stages": 1, "min_stages": 1},
                                             "waves": {"min_waves": 1, "max_waves": 1}}})
    sim = Simulation(Scene(load_case("revetment", quick=True, overrides=over)).build(), tmp_path, log=lambda m: None)
    summary = sim.run().details
    c = sim.model
    n_b = c.stones.n_bodies
    assert n_b > 1000 and c.stones.n > 3 * n_b, f"{n_b} clumps of {c.stones.n} discs"
    assert abs(c.swl_x(c.profile0) - 10.13) < 2 * 0.375, f"packed face at {c.swl_x(c.profile0):.2f} m"
    assert summary["stages"] == 1 and summary["waves"] == 1, summary
    info = c.stage_log[-1]["section"]
    assert 0 <= info["moved"] <= n_b and 0 <= info["moved_in_stage"] <= n_b, f"moved stones counted per clump: {info}"
    assert np.isfinite(c.x_e()), "x_e of the clump section"
    pos = c.stones.bodies()["pos"]
    assert np.all(pos[:, 0] < 25.47) and np.all(pos[:, 1] > -14.5), "every clump stays in the section"
    c.release()


@pytest.mark.slow
def test_the_concurrent_case_runs_with_clumps(tmp_path, record_property):
    """The concurrent paper case (quick) with clumps, one period after the spin-up: the flume sees
    the clumps' union areas (the packed solid fraction of the section is a 2D packing's, not
    the discs' sum with the overlaps counted twice), the water volume is kept, every clump stays
    in the section, the moved-stone count counts clumps.  About 8 min here (the packing is 5).
    Measured (seed 2002): 1508 clumps, solid fraction 0.857, volume error 2.8e-8, 4 clumps moved
    more than D, x_e/D +0.07."""
    from tisim.case import load_case
    from tisim.scene import Scene
    from tisim.simulation import Simulation
    from helpers import merge

    over = merge(PAPER_CLUMPS, {"coupling": {"concurrent": {"periods": 1}}})
    sim = Simulation(Scene(load_case("revetment_concurrent", quick=True, overrides=over)).build(), tmp_path,
                     log=lambda m: None)
    summary = sim.run()
    c = sim.model
    d = summary.details
    assert summary.status == "finished", summary.message
    n_b = c.stones.n_bodies
    assert n_b > 1000 and c.stones.n > 3 * n_b and d["stones"] == n_b, f"{n_b} clumps of {c.stones.n} discs"
    cells = c.section.packed[0]
    worst = max(abs(v) for v in d["volume_errors"])
    info = c.stage_log[-1]["section"]
    for name, value in (("clumps", n_b), ("packed solid fraction (cells)", cells), ("volume error", worst),
                        ("moved > D", info["moved"]), ("x_e / D", info["x_e"] / 0.375)):
        record_property(name, value)
        print(f"{name}: {value}")
    # measured 0.857 (seed 2002): a dense 2D packing; the same discs summed without the weights
    # would give ~1.2, more than the cells hold (a triangle's discs have 1.32 of its union's
    # area, a block's 1.40-1.80)
    assert 0.75 < cells < 0.95, f"packed solid fraction of the clumps' cells {cells:.3f}"
    assert worst < 1e-4, f"water volume error {worst:.2e} in a period with the clumps moving (bound 1e-4)"
    assert 0 <= info["moved"] <= n_b, f"moved stones counted per clump: {info}"
    pos = c.stones.bodies()["pos"]
    assert np.all(pos[:, 0] < 25.47) and np.all(pos[:, 1] > -14.5), "every clump stays in the section"
    c.release()
