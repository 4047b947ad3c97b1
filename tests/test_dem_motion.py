"""Single-stone and many-stone motion against closed forms (validation.md sections 0 and 5)."""
import math

import numpy as np
import pytest

from helpers import stones

R = 0.1875
G = 9.81


def incline_acceleration(theta_deg, mu, t_end=1.0):
    """Disc released at rest on a plane wall inclined at theta; acceleration along the slope."""
    th = math.radians(theta_deg)
    down = np.array([math.cos(th), -math.sin(th)])
    n_up = np.array([math.sin(th), math.cos(th)])
    a, b = -20.0 * down, 20.0 * down
    m_disc = 2650 * math.pi * R * R
    centre = n_up * (R - m_disc * G * math.cos(th) / 1e8)  # resting on its static overlap
    m = stones([centre], R, walls=[{"points": [list(a), list(b)]}],
               contact={"friction": mu, "wall_friction": mu, "restitution": 0.5},
               domain={"x": [-25.0, 25.0], "z": [-25.0, 25.0]})
    ts, vs = [], []
    for _ in range(int(t_end / m.dt)):
        m.step()
        ts.append(m.time)
        vs.append(m.state()["vel"][0] @ down)
    ts, vs = np.array(ts), np.array(vs)
    late = ts > 0.3 * t_end  # after the short elastic transient of the tangential spring
    return np.polyfit(ts[late], vs[late], 1)[0]


@pytest.mark.parametrize("theta, mu", [(30.0, 0.5), (20.0, 0.3), (40.0, 0.3)])
def test_disc_rolls_without_slip_at_two_thirds_g_sin_theta(theta, mu):
    th = math.radians(theta)
    assert math.tan(th) <= 3 * mu, "rolling regime: tan(theta) <= 3 mu"
    a = incline_acceleration(theta, mu)
    want = 2.0 / 3.0 * G * math.sin(th)
    assert a == pytest.approx(want, rel=0.01), f"rolling disc on {theta} deg, mu={mu}: a = {a:.4f}, (2/3) g sin = {want:.4f} m/s^2"


@pytest.mark.parametrize("theta, mu", [(30.0, 0.1), (45.0, 0.2)])
def test_disc_slips_at_g_sin_minus_mu_cos(theta, mu):
    th = math.radians(theta)
    assert math.tan(th) > 3 * mu, "slipping regime: tan(theta) > 3 mu"
    a = incline_acceleration(theta, mu)
    want = G * (math.sin(th) - mu * math.cos(th))
    assert a == pytest.approx(want, rel=0.01), f"slipping disc on {theta} deg, mu={mu}: a = {a:.4f}, g(sin - mu cos) = {want:.4f} m/s^2"


def test_elastic_collisions_conserve_energy():
    """e = 1, no friction, no gravity: kinetic + spring energy constant within 1e-3 over 10^4 steps.

    Leapfrog gains energy at each contact at O((omega dt)^2): at the default step (0.1 x critical,
    t_c/20) the drift over these 10^4 steps is 3.5e-3, at 0.05 x critical 0.9e-3; so the check
    runs at 0.04 x critical (docs/dem.md).
    """
    rng = np.random.default_rng(3)
    side = 6.0
    xs = np.arange(0.4, side - 0.3, 0.55)
    pos = np.array([(x, z) for x in xs for z in xs])
    vel = rng.normal(0.0, 2.0, size=pos.shape)
    m = stones(pos, R, vel=vel, forces={"gravity": 0.0},
               contact={"restitution": 1.0, "friction": 0.0, "wall_friction": 0.0},
               integration={"dt_fraction": 0.04},
               walls=[{"points": [[0.0, 0.0], [side, 0.0], [side, side], [0.0, side], [0.0, 0.0]]}],
               domain={"x": [-1.0, side + 1.0], "z": [-1.0, side + 1.0]})

    def energy():
        d = m.diagnostics()
        return d["kinetic_energy"] + d["rotational_energy"] + d["elastic_energy"]

    e0 = energy()
    worst, contacts = 0.0, 0
    for _ in range(100):
        m.advance(100)
        worst = max(worst, abs(energy() - e0) / e0)
        contacts += m.diagnostics()["contacts"]
    assert contacts > 50, "the gas must actually collide for this check to mean anything"
    assert worst < 1e-3, f"elastic gas: total energy drifted by {worst:.2e} (relative) over 10^4 steps"


def test_settled_pile_stays_at_rest():
    """A pile settled by gravity in a box: at rest (< 1e-3 m/s) with overlaps below 1 % of D."""
    from tisim.dem.packing import settle

    w = 5.0
    over = dict(domain={"x": [-1.0, w + 1.0], "z": [-1.0, 8.0]},
                fill={"region": [[0.0, 0.0], [w, 0.0], [w, 3.0], [0.0, 3.0]], "lattice": "square",
                      "spacing": 1.2, "jitter": 0.1},
                walls=[{"points": [[0.0, 8.0], [0.0, 0.0], [w, 0.0], [w, 8.0]]}],
                contact={"friction": 0.6, "restitution": 0.5})
    from helpers import stone_options
    from tisim.dem.model import StoneModel

    m = StoneModel(stone_options(**over), seed=5).build()
    info = settle(m, max_speed=1e-3, max_time=20.0)
    assert info["settled"], f"the pile did not settle: max speed {info['max_speed']:.2e} m/s"
    m.advance(int(2.0 / m.dt))
    d = m.diagnostics()
    assert d["max_speed"] < 1e-3, f"settled pile moves: max speed {d['max_speed']:.2e} m/s after 2 s more"
    assert d["max_overlap"] < 0.01, f"settled pile overlap {d['max_overlap']:.4f} D, must stay below 1 % of D"
    assert d["contacts"] > m.n, "a packed pile has more than one contact per stone"


WATER = dict(forces={"buoyancy": "swl", "morison": True, "inertia_coefficient": 1.2, "drag_coefficient": 1.0,
                     "water_density": 1000.0, "swl": 0.0},
             flow={"kind": "still"}, domain={"x": [-10.0, 10.0], "z": [-40.0, 5.0]})


def test_stone_sinks_at_the_terminal_velocity():
    s = 2.65
    want = math.sqrt(math.pi / 2 * (s - 1) * G * 2 * R / 1.0)  # 3.088 m/s (validation.md section 0)
    m = stones([[0.0, -1.0]], R, **WATER)
    m.advance(int(3.0 / m.dt))
    w = -m.state()["vel"][0, 1]
    assert w == pytest.approx(want, rel=0.01), f"terminal velocity {w:.4f} m/s, closed form {want:.4f} m/s"


def test_initial_acceleration_includes_added_mass():
    s, ca = 2.65, 0.2
    want = (s - 1) * G / (s + ca)  # 5.68 m/s^2 with C_a = C_M - 1 on the left-hand side
    m = stones([[0.0, -1.0]], R, **WATER)
    m.advance(3)
    v1 = m.state()["vel"][0, 1]
    m.step()
    a = -(m.state()["vel"][0, 1] - v1) / m.dt
    assert a == pytest.approx(want, rel=0.01), f"initial acceleration {a:.4f}, (s-1)g/(s+C_a) = {want:.4f} m/s^2"


def test_buoyancy_by_submerged_fraction():
    """A disc of half the water density is in equilibrium with its centre at SWL; lowered by
    0.1 m it starts up with (rho phi - rho_s) V g / (m + m'), phi the area fraction under SWL."""
    from helpers import stone_options
    from tisim.dem.forcing import submerged_fraction_numpy
    from tisim.dem.model import StoneModel

    over = dict(WATER)
    over["forces"] = dict(WATER["forces"], buoyancy="submerged_fraction")
    m = StoneModel(stone_options(density=500.0, **over), seed=1)
    m.set_stones([[0.0, 0.0]], R)
    m.advance(int(1.0 / m.dt))
    z = m.state()["pos"][0, 1]
    assert abs(z) < 1e-9, f"half-density disc at SWL must stay there, moved to {z:.3e} m"
    z0 = -0.1
    m.set_stones([[0.0, z0]], R)
    m.advance(3)
    v1 = m.state()["vel"][0, 1]
    m.step()
    a = (m.state()["vel"][0, 1] - v1) / m.dt
    vol = math.pi * R * R
    phi = submerged_fraction_numpy(z0, R, 0.0)
    want = (1000.0 * phi - 500.0) * vol * G / (500.0 * vol + 1000.0 * 0.2 * vol * phi)
    assert a == pytest.approx(want, rel=0.01), f"restoring acceleration {a:.4f}, closed form {want:.4f} m/s^2"


def test_contact_history_survives_neighbour_rebuilds():
    """A disc held on a 10 deg slope by friction and rolling resistance stays put even when the
    neighbour lists are rebuilt every step: the tangential and rolling springs carry over."""
    th = math.radians(10.0)
    down = np.array([math.cos(th), -math.sin(th)])
    n_up = np.array([math.sin(th), math.cos(th)])
    m_disc = 2650 * math.pi * R * R
    centre = n_up * (R - m_disc * G * math.cos(th) / 1e8)
    m = stones([centre], R, walls=[{"points": [list(-5 * down), list(5 * down)]}],
               contact={"friction": 0.5, "rolling_friction": 0.5, "restitution": 0.5})
    m.advance(int(0.5 / m.dt))  # let the springs load
    x0 = m.state()["pos"][0].copy()
    for _ in range(int(0.5 / m.dt)):
        m.step()
        m.rebuild()
    creep = np.linalg.norm(m.state()["pos"][0] - x0)
    assert creep < 1e-6, f"disc crept {creep:.2e} m over 0.5 s with a rebuild every step: history lost"


def test_neutrally_buoyant_stone_follows_the_wave():
    """rho_s = rho: (m + m') dv/dt = rho C_M V Du/Dt + drag with C_M = 1 + C_a, so the stone's
    acceleration equals the water's and it moves with the orbital velocity of a linear wave."""
    from helpers import stone_options
    from tisim.dem.model import StoneModel

    over = dict(WATER, flow={"kind": "linear_wave", "height": 1.0, "period": 6.0, "depth": 10.0},
                domain={"x": [-50.0, 50.0], "z": [-12.0, 5.0]})
    over["forces"] = dict(WATER["forces"], buoyancy="swl")
    m = StoneModel(stone_options(density=1000.0, **over), seed=1)
    x0 = np.array([0.0, -5.0])
    u0, w0, *_ = m._make_flow().sample_numpy(np.array([x0[0]]), np.array([x0[1]]), 0.0)
    m.set_stones([x0], R, vel=np.array([[u0[0], w0[0]]]))
    worst = 0.0
    for _ in range(60):
        m.advance(int(0.1 / m.dt))
        s = m.state()
        u, w, *_ = m.flow.sample_numpy(s["pos"][:, 0], s["pos"][:, 1], m.time)
        worst = max(worst, np.hypot(s["vel"][0, 0] - u[0], s["vel"][0, 1] - w[0]))
    amp = math.pi * 1.0 / 6.0 * math.cosh(linear_k(6.0, 10.0) * 5.0) / math.sinh(linear_k(6.0, 10.0) * 10.0)
    assert worst < 0.02 * amp, f"stone-water velocity difference {worst:.4f} m/s, orbital amplitude {amp:.3f} m/s"


def linear_k(T, h):
    from tisim.dem.forcing import linear_wavenumber

    return linear_wavenumber(T, h, 9.81)
