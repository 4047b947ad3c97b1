"""Contact law against closed forms (validation.md section 5).

The restitution checks run at the default step (0.1 x the critical step, about t_c/34 for a pair
at e = 0.1) with the contact starting at five places inside a step: the contact law resolves the
start and end of a contact inside the step and takes its dashpot implicit in its own force
(contact.contact_force), so the error no longer depends on where the step falls (docs/dem.md has
the table of error against step and run time).
"""
import math

import numpy as np
import pytest

from helpers import stone_options, stones
from tisim.dem.contact import contact_duration, critical_dt, damping_ratio, restitution_with_clipping

R = 0.1875
NO_G = {"forces": {"gravity": 0.0}}


DEFAULT = 0.1  # dt as a fraction of the critical step: the default (integration.dt_fraction)
PHASES = (0.0, 0.2, 0.4, 0.6, 0.8)  # where in a step the contact starts


def rebound(e, clip=False, pair=False, dt_fraction=DEFAULT, momentum=None, phase=0.0):
    """Normal restitution measured from the velocities well before and after one impact.

    ``phase`` in [0, 1): where in a step the contact starts (the approach is lengthened by phase x
    v0 dt), so that a set of phases samples the step's position against the contact's start."""
    over = dict(NO_G, contact={"restitution": e, "clip_tensile": clip, "friction": 0.0},
                integration={"dt_fraction": dt_fraction})
    v0 = 1.0
    dt = dt_fraction * critical_dt(stone_options(**over))
    shift = phase * v0 * dt
    if pair:
        m = stones([[-0.25 - shift, 0.0], [0.25 + shift, 0.0]], R, vel=np.array([[v0, 0.0], [-v0, 0.0]]), **over)
    else:
        over["walls"] = [{"points": [[-5.0, 0.0], [5.0, 0.0]]}]
        m = stones([[0.0, R + 0.05 + shift]], R, vel=np.array([[0.0, -v0]]), **over)
    assert m.dt == pytest.approx(dt, rel=1e-12)
    gap = (0.125 / 2 if pair else 0.05) + shift  # distance each stone travels before touching [m]
    t_end = gap / v0 + 4 * contact_duration(1e8, m.state()["mass"][0] / (2 if pair else 1), e)
    m.advance(int(t_end / m.dt) + 1)
    v = m.state()["vel"]
    d = m.diagnostics()
    assert d["contacts"] + d["wall_contacts"] == 0, "the stones must have separated"
    if momentum is not None:
        momentum.append(d["momentum"])
    return (v[0, 0] - v[1, 0]) / (2 * v0) * -1 if pair else v[0, 1] / v0


def clipped_restitution(e):
    """e of a linear spring-dashpot whose force is clipped at zero, in closed form (independent of
    restitution_with_clipping): delta = (v0/wd) exp(-g t) sin(wd t), g = zeta w0, wd = w0 sqrt(1 - zeta^2);
    F = m (w0^2 delta + 2 g delta') first vanishes at wd t = pi - atan2(2 g wd, w0^2 - 2 g^2), where
    the stone leaves with -delta'(t)."""
    ln_e = math.log(e)
    zeta = -ln_e / math.sqrt(math.pi ** 2 + ln_e ** 2)  # e = exp(-zeta pi / sqrt(1 - zeta^2))
    w0 = 1.0
    g, wd = zeta * w0, w0 * math.sqrt(1.0 - zeta * zeta)
    t = (math.pi - math.atan2(2.0 * g * wd, w0 * w0 - 2.0 * g * g)) / wd
    return -math.exp(-g * t) * (math.cos(wd * t) - g / wd * math.sin(wd * t))


# Measured restitution errors at the default step (0.1 x critical), over the five contact-start phases:
# wall -0.15 % .. +0.13 %, pair -0.40 % .. +0.33 % (e = 0.1 the largest), clipped -0.16 % .. +0.04 %.
# The 1 % asserted is the target (issue 18); before the contact window and the implicit dashpot
# (contact.contact_force) the same checks gave -10.8 % (pair, e = 0.1) and needed 0.01 x critical.
@pytest.mark.parametrize("e", [0.1, 0.3, 0.5, 0.7, 0.9])
def test_wall_rebound_gives_target_restitution(e):
    for phase in PHASES:
        got = rebound(e, phase=phase)
        assert got == pytest.approx(e, rel=0.01), \
            f"wall impact at the default step, contact starting {phase:.1f} into a step: restitution {got:.4f} for target {e}"


@pytest.mark.parametrize("e", [0.1, 0.5, 0.9])
def test_pair_collision_gives_target_restitution_and_conserves_momentum(e):
    scale = 2650.0 * math.pi * R * R * 1.0  # m v0 = 293 kg m/s
    for phase in PHASES:
        mom = []
        got = rebound(e, pair=True, momentum=mom, phase=phase)
        assert got == pytest.approx(e, rel=0.01), \
            f"pair impact at the default step, contact starting {phase:.1f} into a step: restitution {got:.4f} for target {e}"
        px, pz = mom[0]
        # measured exactly 0 (the pair is mirror-symmetric); asserted to rounding, 1e-13 of m v0
        assert abs(px) < 1e-13 * scale and abs(pz) < 1e-13 * scale, f"a head-on pair keeps zero total momentum, got {mom[0]}"


@pytest.mark.parametrize("e", [0.1, 0.3, 0.5, 0.8])
def test_clipped_tensile_force_matches_its_closed_form(e):
    """With F_n >= 0 the stone leaves when F_n first vanishes: e_clip of the damped oscillator in
    closed form (clipped_restitution, not the code's restitution_with_clipping), within 1 % at the
    default step over the contact-start phases."""
    want = clipped_restitution(e)
    assert want > e, "clipping the attractive dashpot force makes the rebound livelier"
    for phase in PHASES:
        got = rebound(e, clip=True, phase=phase)
        assert got == pytest.approx(want, rel=0.01), f"clipped, phase {phase:.1f}: restitution {got:.4f}, closed form {want:.4f}"


def test_clipped_restitution_closed_form_matches_published_table():
    # validation.md section 5, symplectic Euler at dt = T_n/2000: 0.252, 0.397, 0.550, 0.808.
    # Measured differences 1e-4 .. 7.3e-4 (the table's 3 decimals and its own step error); asserted 0.002.
    # Against the independent closed form clipped_restitution: measured 2e-16 (relative); asserted 1e-15.
    for e in (0.01, 0.03):  # strong damping (zeta > 1/sqrt(2)): the force vanishes before pi/(2 wd)
        assert restitution_with_clipping(e) == pytest.approx(clipped_restitution(e), rel=1e-14), f"e = {e}"
    for e, tab in [(0.1, 0.252), (0.3, 0.397), (0.5, 0.550), (0.8, 0.808)]:
        got = restitution_with_clipping(e)
        assert got == pytest.approx(tab, abs=0.002), f"e = {e}: e_clip {got:.5f}, published {tab}"
        assert got == pytest.approx(clipped_restitution(e), rel=1e-15), f"e = {e}: e_clip {got!r} against the closed form"


def test_damping_ratio_formula():
    """zeta(e) inverts e = exp(-zeta pi / sqrt(1 - zeta^2)) to rounding: measured 2.8e-16, asserted 2e-15."""
    for e in (0.1, 0.5, 0.95):
        z = damping_ratio(e)
        assert math.exp(-z * math.pi / math.sqrt(1 - z * z)) == pytest.approx(e, rel=2e-15), f"e = {e}, zeta = {z!r}"


def test_the_paper_cases_own_step_gives_its_restitution():
    """The revetment case's stones run at the case's own step fraction (the default 0.1 today: a
    0.2 step would halve their cost, but x_e over seeds did not settle the question,
    docs/coupling_seeds.md); at that fraction the case's e must come out within 1 % for a wall
    and a pair impact, wherever the contact starts inside a step.  Measured for e = 0.3
    (docs/dem_accuracy.md): at 0.1 wall -0.04 .. +0.11 %, pair -0.07 .. +0.22 %; at 0.2 wall
    -0.25 .. +0.37 %, pair -0.27 .. +0.89 %."""
    from tisim.case import load_case

    st = load_case("revetment").options.stones
    e, frac = st.contact.restitution, st.integration.dt_fraction
    assert st.integration.dt == 0.0, "the case's step is a fraction of the critical step"
    for pair in (False, True):
        for phase in PHASES:
            got = rebound(e, pair=pair, dt_fraction=frac, phase=phase)
            assert got == pytest.approx(e, rel=0.01), \
                (f"{'pair' if pair else 'wall'} impact at the revetment case's step ({frac} x critical), contact "
                 f"starting {phase:.1f} into a step: restitution {got:.4f} for the case's e = {e}")
