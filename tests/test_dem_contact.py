"""Contact law against closed forms (validation.md section 5).

The restitution checks run at dt = 0.01 x the critical step (about t_c/100 for a wall contact,
t_c/70 for a pair): the damping force jumps at the start and end of a contact, and the step
sampling of those jumps gives an O(dt) error in e that grows as 1/e; at the default step
(0.1 x critical, t_c/20) e = 0.1 comes out within about 10 %, e >= 0.5 within 5 %
(docs/dem.md has the table of error against step and run time).
"""
import math

import numpy as np
import pytest

from helpers import stones
from tisim.dem.contact import contact_duration, damping_ratio, restitution_with_clipping

R = 0.1875
NO_G = {"forces": {"gravity": 0.0}}


ACCURATE = 0.01  # dt as a fraction of the critical step for the 1 % checks


def rebound(e, clip=False, pair=False, dt_fraction=ACCURATE, momentum=None):
    """Normal restitution measured from the velocities well before and after one impact."""
    over = dict(NO_G, contact={"restitution": e, "clip_tensile": clip, "friction": 0.0},
                integration={"dt_fraction": dt_fraction})
    v0 = 1.0
    if pair:
        m = stones([[-0.25, 0.0], [0.25, 0.0]], R, vel=np.array([[v0, 0.0], [-v0, 0.0]]), **over)
    else:
        over["walls"] = [{"points": [[-5.0, 0.0], [5.0, 0.0]]}]
        m = stones([[0.0, R + 0.05]], R, vel=np.array([[0.0, -v0]]), **over)
    gap = 0.125 / 2 if pair else 0.05  # distance each stone travels before touching [m]
    t_end = gap / v0 + 4 * contact_duration(1e8, m.state()["mass"][0] / (2 if pair else 1), e)
    m.advance(int(t_end / m.dt) + 1)
    v = m.state()["vel"]
    d = m.diagnostics()
    assert d["contacts"] + d["wall_contacts"] == 0, "the stones must have separated"
    if momentum is not None:
        momentum.append(d["momentum"])
    return (v[0, 0] - v[1, 0]) / (2 * v0) * -1 if pair else v[0, 1] / v0


@pytest.mark.parametrize("e", [0.1, 0.3, 0.5, 0.7, 0.9])
def test_wall_rebound_gives_target_restitution(e):
    got = rebound(e)
    assert got == pytest.approx(e, rel=0.01), f"wall impact: restitution {got:.4f} for target {e} (dashpot from e, m_eff = m)"


@pytest.mark.parametrize("e", [0.1, 0.5, 0.9])
def test_pair_collision_gives_target_restitution_and_conserves_momentum(e):
    mom = []
    got = rebound(e, pair=True, momentum=mom)
    assert got == pytest.approx(e, rel=0.01), f"pair impact: restitution {got:.4f} for target {e} (m_eff = m/2)"
    px, pz = mom[0]
    assert abs(px) < 1e-9 * 293 and abs(pz) < 1e-9 * 293, f"a head-on pair keeps zero total momentum, got {mom[0]}"


@pytest.mark.parametrize("e", [0.1, 0.3, 0.5, 0.8])
def test_clipped_tensile_force_matches_its_closed_form(e):
    """With F_n >= 0 the stone leaves when F_n first vanishes: e_clip from the damped oscillator."""
    want = restitution_with_clipping(e)
    assert want > e, "clipping the attractive dashpot force makes the rebound livelier"
    got = rebound(e, clip=True)
    assert got == pytest.approx(want, rel=0.01), f"clipped: restitution {got:.4f}, closed form {want:.4f}"


def test_clipped_restitution_closed_form_matches_published_table():
    # validation.md section 5, symplectic Euler at dt = T_n/2000: 0.252, 0.397, 0.550, 0.808
    for e, tab in [(0.1, 0.252), (0.3, 0.397), (0.5, 0.550), (0.8, 0.808)]:
        assert restitution_with_clipping(e) == pytest.approx(tab, abs=0.002)


def test_damping_ratio_formula():
    for e in (0.1, 0.5, 0.95):
        z = damping_ratio(e)
        assert math.exp(-z * math.pi / math.sqrt(1 - z * z)) == pytest.approx(e, rel=1e-12)
