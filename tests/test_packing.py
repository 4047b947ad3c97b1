"""The paper's upper rubble packed by gravity: it holds its 1:4/3 slope for 70 s under gravity,
and it fails, as it must, when friction is set near zero."""
import math

import numpy as np
import pytest

from tisim.dem.packing import lattice_points
from tisim.scene import Scene

D = 0.375
COT = 4.0 / 3.0  # the paper's upper slope 1:4/3


def face(pos, z_levels=np.arange(-6.0, 3.01, 1.0)):
    """Seaward face: the outermost stone centre at each level; fitted line -> (angle deg, x at SWL)."""
    xs = []
    for z in z_levels:
        sel = np.abs(pos[:, 1] - z) < 0.4
        xs.append(pos[sel, 0].min() if sel.any() else np.nan)
    xs = np.array(xs)
    ok = ~np.isnan(xs)
    slope, x0 = np.polyfit(z_levels[ok], xs[ok], 1)  # x = x0 + slope z
    return math.degrees(math.atan(1.0 / slope)), x0


def test_lattice_fill_respects_polygon_and_margin():
    poly = [[0.0, 0.0], [4.0, 0.0], [4.0, 3.0], [0.0, 3.0]]
    pts = lattice_points(poly, 0.5, "hex", 0.2)
    assert len(pts) > 20
    assert pts[:, 0].min() >= 0.2 - 1e-12 and pts[:, 0].max() <= 3.8 + 1e-12
    assert pts[:, 1].min() >= 0.2 - 1e-12 and pts[:, 1].max() <= 2.8 + 1e-12
    d = np.linalg.norm(pts[:, None] - pts[None], axis=-1) + np.eye(len(pts))
    assert d.min() == pytest.approx(0.5), "hex lattice spacing"


def test_packed_section_holds_its_slope_for_70_s():
    scene = Scene.from_case("revetment_packing").build()
    stones = scene.stones
    stones.prepare()
    start = stones.state()
    angle, x_swl = face(start["pos"])
    target_swl = 7.6 * COT - 0.5 * D / math.sin(math.atan(1 / COT))  # outermost centres sit ~r inside the line
    assert angle == pytest.approx(math.degrees(math.atan(1 / COT)), abs=2.0), \
        f"packed face angle {angle:.1f} deg, target 36.9 deg (1:4/3)"
    assert x_swl == pytest.approx(target_swl, abs=D), f"face at SWL x = {x_swl:.2f} m, target {target_swl:.2f} m"
    assert (start["pos"][:, 1] + start["radius"]).max() > 4.0 - D, "crest near +4 m after packing"
    stones.advance(int(round(70.0 / stones.dt)))
    end = stones.state()
    moved = np.linalg.norm(end["pos"] - start["pos"], axis=1) / D
    assert moved.max() < 0.1, (f"the packed section must stand under gravity: largest displacement "
                               f"{moved.max():.3f} D in 70 s ({int((moved > 0.1).sum())} stones > 0.1 D)")
    d = stones.diagnostics()
    assert d["max_overlap"] < 0.01 and d["max_speed"] < 1e-3
    scene.release()


def test_near_frictionless_section_runs_down():
    """mu = 0.02, no rolling resistance: the slope cannot stand; the face retreats and stones reach
    the lower mound's slope."""
    over = {"stones": {"contact": {"friction": 0.02, "wall_friction": 0.02, "rolling_friction": 0.0},
                       "settle": {"max_time": 3.0}}}
    scene = Scene.from_case("revetment_packing", overrides=over).build()
    stones = scene.stones
    stones.prepare()
    stones.advance(int(round(3.0 / stones.dt)))
    pos = stones.state()["pos"]
    angle, x_swl = face(pos)
    assert angle < 25.0 or x_swl > 7.6 * COT + 3 * D, f"frictionless face still at {angle:.1f} deg, x_swl {x_swl:.2f} m"
    assert pos[:, 0].min() < -5.0, "stones run off the berm onto the lower mound"
    scene.release()
