"""Dry granular column collapse against the published 2D scaling (validation.md section 2).

Lube et al. (2005), 2D: runout (L_inf - L_i)/L_i ~ 1.6 a for a <~ 1.8 and ~ 2.2 a^(2/3) for
a >~ 2.8 (the secondary sources disagree on prefactors; the robust criteria are the exponents
and the runout at a = 2 inside [2.4, 3.6]).  Each aspect ratio is run with two seeds; the
aspect ratio and runout are measured on the settled column and the final deposit.
"""
import math

import numpy as np
import pytest

from tisim.diagnostics.granular import deposit_front
from tisim.scene import Scene

D = 0.375


def collapse(a_target, columns, seed, contact=None):
    L = columns * D
    H = a_target * L / 0.765  # the loose fill settles to ~0.77 of its height (measured)
    far = L + 14 * L + 20.0
    over = {"run": {"seed": seed},
            "stones": {"fill": {"region": [[0, 0], [L, 0], [L, H], [0, H]]},
                       "domain": {"x": [-1.0, far], "z": [-1.0, H + 5]},
                       "walls": [{"points": [[0.0, H + 5], [0.0, 0.0], [far, 0.0]]}],
                       "settle": {"temporary_walls": [{"points": [[L, 0.0], [L, H + 5]]}], "max_time": 8.0}}}
    if contact:
        over["stones"]["contact"] = contact
    scene = Scene.from_case("column_collapse", overrides=over).build()
    m = scene.stones
    m.prepare()
    s0 = m.state()
    Li = deposit_front(s0["pos"], s0["radius"])
    Hi = float((s0["pos"][:, 1] + s0["radius"]).max())
    t_max = 4.0 * math.sqrt(Hi / 9.81) + 6.0
    while m.time < t_max:
        m.advance(int(0.1 / m.dt))
        if m.diagnostics()["max_speed"] < 0.02:
            break
    s1 = m.state()
    scene.release()
    return Hi / Li, (deposit_front(s1["pos"], s1["radius"]) - Li) / Li, m.time


@pytest.mark.slow
def test_runout_follows_the_2d_scaling():
    cases = [(0.5, 40), (0.75, 34), (1.0, 30), (2.0, 20), (3.5, 14), (7.0, 10)]
    rows = []
    for a, cols in cases:
        for seed in (7, 8):
            rows.append(collapse(a, cols, seed))
    r = np.array(rows)
    for (a_i, ro, t) in rows:
        print(f"a = {a_i:.2f}: runout {ro:.2f}, stopped at {t:.1f} s")
    small = r[:, 0] < 1.5
    large = r[:, 0] > 3.0
    k_small = np.polyfit(np.log(r[small, 0]), np.log(r[small, 1]), 1)[0]
    k_large = np.polyfit(np.log(r[large, 0]), np.log(r[large, 1]), 1)[0]
    near2 = np.abs(r[:, 0] - 2.0) < 0.3
    ro2 = float(np.exp(np.polyval(np.polyfit(np.log(r[near2, 0]), np.log(r[near2, 1]), 0), 0)))
    print(f"exponent a < 1.5: {k_small:.2f}; a > 3: {k_large:.2f}; runout at a ~ 2: {ro2:.2f}")
    assert 0.65 <= k_small <= 1.35, f"runout ~ a^{k_small:.2f} for small a; published ~ a^1"
    assert 0.47 <= k_large <= 0.87, f"runout ~ a^{k_large:.2f} for large a; published ~ a^(2/3)"
    assert 2.4 <= ro2 <= 3.6, f"runout {ro2:.2f} at a ~ 2, published envelope [2.4, 3.6]"
