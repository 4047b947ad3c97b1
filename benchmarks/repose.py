"""Angle of repose of a heap of clumps against discs (issue 17, part 4).

The discharge method: stones settle in a box 6 m wide behind a temporary wall with the real
contact law (a dumped fill, not a packed one), the wall is removed, the stones run out onto the
floor and come to rest (max speed 5 mm/s).  The angle is a straight-line fit of the upper
envelope over the face, between 20 % and 80 % of the remaining height.  Stones D = 0.1 m
(equivalent diameter), mu = 0.8 between stones and on the floor, e = 0.3, Kn = 1e7 N/m; per
variant and seed: the angle and the wall time; median and range over seeds.

Reference: dumped angular (crushed) rock stands at about 40 deg and rounded rock a few degrees
lower (Froehlich 2011, "Mass angle of repose of open-graded rock riprap", J. Irrig. Drain. Eng.
137(7), 74 stockpiles: the angle grows with angularity, non-uniformity and size).  Discs without
rolling resistance are the low baseline (they roll), rolling resistance mu_r = 0.3 the shipped
stand-in for angularity.

    python benchmarks/repose.py [--seeds 1 2 3] [--variants discs discs_mu_r clumps]
"""
from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent

CASE = """
[run]
name = "repose"
end_time = 1.0
seed = 1
progress = "none"
[output]
animation = "none"
[stones]
diameter = 0.1
domain = {{ x = [-0.5, 20.5], z = [-0.5, 6.0] }}
fill = {{ region = [[0.0, 0.0], [6.0, 0.0], [6.0, {fill_top}], [0.0, {fill_top}]], lattice = "square", spacing = {spacing}, jitter = 0.05 }}
walls = [ {{ points = [[0.0, 6.0], [0.0, 0.0], [20.0, 0.0], [20.0, 6.0]] }} ]
[stones.contact]
normal_stiffness = 1.0e7
restitution = 0.3
friction = 0.8
rolling_friction = {mu_r}
[stones.settle]
temporary_walls = [ {{ points = [[6.0, 0.0], [6.0, 6.0]] }} ]
max_speed = 0.005
max_time = 30.0
"""

CHILD = r"""
import json, time, sys
import numpy as np
import tisim
tisim.init()
from tisim.case import load_case
from tisim.scene import Scene
from tisim.coupling.section import profile
case = load_case({case!r}, overrides=json.loads({over!r}))
t0 = time.perf_counter()
scene = Scene(case).build()
m = scene.stones
m.prepare(log=lambda s: None)
s = m.state()
x = np.arange(0.0, 20.0, 0.01)
z = profile(s["pos"][:, 0], s["pos"][:, 1], s["radius"], x)
h = np.nanmax(z)
xf = x[(x > 0.5) & np.isfinite(z)]
zf = z[(x > 0.5) & np.isfinite(z)]
face = (zf > 0.2 * h) & (zf < 0.8 * h) & (xf > xf[np.argmax(zf)])
slope = -np.polyfit(xf[face], zf[face], 1)[0]
print("RESULT " + json.dumps(dict(angle=float(np.degrees(np.arctan(slope))), height=float(h), stones=m.n_bodies or m.n,
                                  settled=m.preparation["second"]["settled"], wall=time.perf_counter() - t0)))
"""

VARIANTS = {
    "discs": dict(mu_r=0.0, spacing=1.25, shape=None),
    "discs_mu_r": dict(mu_r=0.3, spacing=1.25, shape=None),
    "clumps": dict(mu_r=0.0, spacing=1.05, shape={"kinds": ["block", "triangle"], "elongation": [1.2, 1.5]}),
    "angular_clumps": dict(mu_r=0.0, spacing=1.05, shape={"kinds": ["block", "triangle"], "elongation": [1.2, 1.5],
                                                          "angularity": 1.0}),
    "rocks": dict(mu_r=0.0, spacing=1.05, shape={"kinds": ["rock3", "rock4"], "elongation": [1.2, 1.5]}),
    # the most non-convex shapes of the library: two discs overlapping by 0.2 radii (dimers) and
    # three by 0.1 (trimers); interlocking grows with non-convexity (Saint-Cyr et al. 2012, EPL 98, 44008)
    "dimers": dict(mu_r=0.0, spacing=1.05, shape={"kinds": ["pair"], "elongation": [1.9, 1.9]}),
    "trimers": dict(mu_r=0.0, spacing=1.05, shape={"kinds": ["triangle"], "angularity": 1.0}),
}


def run(variant, seed):
    v = VARIANTS[variant]
    case = CASE.format(fill_top=3.0, spacing=v["spacing"], mu_r=v["mu_r"])
    over = {"run": {"seed": seed}}
    if v["shape"]:
        over["stones"] = {"shape": v["shape"]}
    code = CHILD.format(case=case, over=json.dumps(over))
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=7200)
    line = [ln for ln in out.stdout.splitlines() if ln.startswith("RESULT ")]
    return json.loads(line[0][7:]) if line else dict(error=out.stderr[-2000:])


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    p.add_argument("--variants", nargs="+", default=list(VARIANTS), choices=list(VARIANTS))
    p.add_argument("--out", default=str(HERE / "results" / "repose.json"))
    a = p.parse_args(argv)
    res = dict(date=time.strftime("%Y-%m-%d"), seeds=a.seeds, variants={})
    for v in a.variants:
        runs = [run(v, s) for s in a.seeds]
        ok = [r["angle"] for r in runs if "error" not in r]
        res["variants"][v] = dict(runs=runs, median=statistics.median(ok) if ok else None,
                                  min=min(ok) if ok else None, max=max(ok) if ok else None)
        for s, r in zip(a.seeds, runs):
            print(f"{v} seed {s}: " + (f"FAILED {r['error'].strip().splitlines()[-1]}" if "error" in r else
                                        f"{r['angle']:.1f} deg ({r['stones']} stones, height {r['height']:.2f} m, "
                                        f"settled {r['settled']}, wall {r['wall']:.0f} s)"))
        if ok:
            print(f"{v}: median {statistics.median(ok):.1f} deg, range {min(ok):.1f}-{max(ok):.1f}")
        Path(a.out).parent.mkdir(parents=True, exist_ok=True)
        Path(a.out).write_text(json.dumps(res, indent=1))


if __name__ == "__main__":
    main()
