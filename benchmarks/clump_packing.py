"""Does a packed section of clumps hold the design's outline? (issue 17, part 3)

Packs the paper's upper rubble (the packaged ``revetment_packing`` case: fill behind a temporary
front wall, settle with low friction, trim to the design profile, restore the contact law, drop
the wall, settle again), once with its discs (mu_r = 0.3, the shipped case) and once with
clumps and no rolling resistance (mu_r = 0: the shape must hold the slope), then lets each stand
for --stand seconds under gravity.  Per seed and variant: the deviation of the section's upper
envelope from the design outline (largest above and below, in D, over the slope and crest, and
at the crest corner x = 15.47 m), the SWL crossing against the design's 10.13 m, the largest
displacement while standing (in D; the issue's target: under 0.01 D over 70 s), stone count and
wall time.  Medians and ranges over seeds go to the JSON and the printout.

    python benchmarks/clump_packing.py [--seeds 1 2 3] [--stand 70] [--kinds block triangle]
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

CHILD = r"""
import json, time
import numpy as np
import tisim
tisim.init()
from tisim.scene import Scene
from tisim.coupling.section import profile, swl_crossing
over = json.loads({over!r})
over.setdefault("run", {{}})["seed"] = {seed}
t0 = time.perf_counter()
scene = Scene.from_case("revetment_packing", overrides=over).build()
m = scene.stones
m.prepare(log=lambda s: None)
t_pack = time.perf_counter() - t0
s0 = m.state()
moved = 0.0
for _ in range(int(round({stand} / 5.0))):
    m.advance(int(round(5.0 / m.dt)))
    moved = max(moved, float(np.hypot(*(m.state()["pos"] - s0["pos"]).T).max()))
s1 = m.state()
D = m.options.diameter
design = np.array(m.options.settle.trim_above)
x = np.arange(0.0, 25.0, 0.05)
prof = profile(s1["pos"][:, 0], s1["pos"][:, 1], s1["radius"], x)
zd = np.interp(x, design[:, 0], design[:, 1])
dev = (prof - zd) / D
corner = np.abs(x - design[1, 0]) <= 1.0
print("RESULT " + json.dumps(dict(
    stones=m.n_bodies or m.n, discs=m.n, above=float(np.nanmax(dev)), below=float(-np.nanmin(dev)),
    corner_below=float(-np.nanmin(dev[corner])), corner_above=float(np.nanmax(dev[corner])),
    worst=float(np.nanmax(np.abs(dev))), swl_x=float(swl_crossing(x, prof)), moved=moved / D,
    max_speed=m.diagnostics()["max_speed"], pack_wall=t_pack, wall=time.perf_counter() - t0)))
"""

VARIANTS = {
    "discs": {},
    "clumps": {"stones": {"shape": {"kinds": ["block", "triangle"], "elongation": [1.2, 1.5]},
                          "contact": {"rolling_friction": 0.0},
                          # the clumps' lattice is spaced for the largest clump: fill higher to reach the crest
                          "fill": {"region": [[0.0, -7.6], [25.47, -7.6], [25.47, 30.0], [0.0, 30.0]],
                                   "spacing": 1.05, "jitter": 0.02},
                          "domain": {"x": [-60.0, 27.0], "z": [-16.0, 34.0]},
                          "walls": [{"name": "seabed, lower mound and back wall",
                                     "points": [[-60.0, -14.5], [-14.2, -14.5], [-5.0, -7.6], [25.47, -7.6],
                                                [25.47, 34.0]]}],
                          "settle": {"temporary_walls": [{"name": "front wall", "points": [[0.0, -7.6], [0.0, 34.0]]}],
                                     "trim_rule": "top"}}},
}
# the same clumps trimmed and resettled three times (the face slumps when the wall goes; each pass moves less)
VARIANTS["clumps_3_passes"] = json.loads(json.dumps(VARIANTS["clumps"]))
VARIANTS["clumps_3_passes"]["stones"]["settle"]["trim_passes"] = 3
# the same clumps deposited without friction (mu = 0 while packing: the densest random packing
# that gravity gives), the real law (mu = 0.8, mu_r = 0) restored before the trim
VARIANTS["clumps_dense"] = json.loads(json.dumps(VARIANTS["clumps"]))
VARIANTS["clumps_dense"]["stones"]["settle"]["friction"] = 0.0
# the same clumps with the discs' rolling resistance (mu_r = 0.3): shape and the stand-in together
VARIANTS["clumps_mu_r"] = json.loads(json.dumps(VARIANTS["clumps"]))
VARIANTS["clumps_mu_r"]["stones"]["contact"]["rolling_friction"] = 0.3
# the same with a fill shaped like the design (a packing-time lever): the loose lattice compacts
# about 2.4x (seed 1 of revetment_clumps: 3015 clumps filled over 958 m2, 1557 kept in 206 m2),
# so the fill's top rises from z = -3 m at the toe to 24 m at the crest corner (about 1.6-1.9 m of
# packed margin above the design), then stays flat: 38 % less fill than the box to z = 30 m
VARIANTS["clumps_mu_r_shaped_fill"] = json.loads(json.dumps(VARIANTS["clumps_mu_r"]))
VARIANTS["clumps_mu_r_shaped_fill"]["stones"]["fill"]["region"] = [[0.0, -7.6], [25.47, -7.6], [25.47, 24.0],
                                                                   [15.47, 24.0], [0.0, -3.0]]


def run(over, seed, stand):
    code = CHILD.format(over=json.dumps(over), seed=seed, stand=stand)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=7200)
    line = [ln for ln in out.stdout.splitlines() if ln.startswith("RESULT ")]
    if not line:
        return dict(error=out.stderr[-2000:])
    return json.loads(line[0][7:])


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    p.add_argument("--stand", type=float, default=70.0)
    p.add_argument("--variants", nargs="+", default=list(VARIANTS), choices=list(VARIANTS))
    p.add_argument("--out", default=str(HERE / "results" / "clump_packing.json"))
    a = p.parse_args(argv)
    res = dict(date=time.strftime("%Y-%m-%d"), stand=a.stand, seeds=a.seeds, variants={})
    keys = ("stones", "worst", "above", "below", "corner_below", "swl_x", "moved", "max_speed", "pack_wall", "wall")
    for v in a.variants:
        runs = [run(VARIANTS[v], s, a.stand) for s in a.seeds]
        ok = [r for r in runs if "error" not in r]
        summary = {k: dict(median=statistics.median(r[k] for r in ok), min=min(r[k] for r in ok),
                           max=max(r[k] for r in ok)) for k in keys} if ok else {}
        res["variants"][v] = dict(overrides=VARIANTS[v], runs=runs, summary=summary)
        for s, r in zip(a.seeds, runs):
            if "error" in r:
                print(f"{v} seed {s}: FAILED {r['error'].strip().splitlines()[-1]}")
            else:
                print(f"{v} seed {s}: {r['stones']} stones; envelope - design: worst {r['worst']:.2f} D (above "
                      f"{r['above']:.2f}, below {r['below']:.2f}; crest corner below {r['corner_below']:.2f}); SWL at "
                      f"{r['swl_x']:.2f} m (design 10.13); moved {r['moved']:.4f} D in {a.stand:g} s; "
                      f"wall {r['wall']:.0f} s")
        Path(a.out).parent.mkdir(parents=True, exist_ok=True)
        Path(a.out).write_text(json.dumps(res, indent=1))


if __name__ == "__main__":
    main()
