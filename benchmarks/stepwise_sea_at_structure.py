"""The target sea a stepwise run's structure should have got in each step's record window
(docs/coupling.md, "The model test"): Hm0 over the band of the target sea (linear, uncorrected,
in the maker's depth: no shoaling) at the three separation gauges on the seabed, mean of the
three, over two windows of each step,

  * from the step's passage at the maker (one Tp) to its end: the window the runs read until
    2026-12-21.  Its first part holds the last, lower height's waves, still on their way: the
    sea is evaluated at the height it was generated with, t - travel (the peak's group velocity
    from the maker to the gauges);
  * from the step's own waves' arrival (the passage and that travel) to its end: the window
    read since (the run's own ``hm0_target`` column then).

Beside them the run's own incident Hm0 (``stages/1/sea_steps/hm0_incident``), over whichever
window the run that wrote the file used (its ``window_start`` column, where it has one).

    python benchmarks/stepwise_sea_at_structure.py RESULT.h5 [--quick] [--json OUT]
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import h5py
import numpy as np

ROOT = Path(__file__).resolve().parent.parent


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("result")
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--json", default="")
    a = ap.parse_args(argv)
    sys.path.insert(0, str(ROOT))
    from tisim.case import load_case
    from tisim.coupling.concurrent import SEPARATION_GAUGES, target_at_gauges, travel_to_gauges

    case = load_case("revetment_stepwise", quick=a.quick)
    o, c = case.options.flume, case.options.coupling
    sea = o.waves.make(o.wave_depth(), o.gravity)   # the target stepped sea (no drive)
    period = o.waves.period
    x = np.asarray(SEPARATION_GAUGES) + c.x_toe - o.x[0]   # from the maker
    travel = travel_to_gauges(o, c.x_toe)

    def hm0(t0, t1):
        """The target's Hm0 at the gauges over t0-t1, each sample at the height its waves left the maker with."""
        return target_at_gauges(o, c.x_toe, t0, t1,
                                lambda t: [sea.factor(max(ti - travel, 0.0)) * sea.wave.hs for ti in t])

    rows = []
    with h5py.File(a.result, "r") as f:
        st = f["stages/1/sea_steps"]
        for k in range(st["hs"].shape[0]):
            hs, t1, n = float(st["hs"][k]), float(st["flume_time"][k]), int(st["periods"][k])
            t_pass = t1 - n * period + (sea.transition if k > 0 else 0.0)
            t_own = t_pass + (travel if k > 0 else 0.0)
            row = dict(hs=hs, incident_run=float(st["hm0_incident"][k]),
                       run_window_start=float(st["window_start"][k]) if "window_start" in st else t_pass,
                       window_passage=[t_pass, t1], target_passage=hm0(t_pass, t1),
                       window_own=[t_own, t1], target_own=hm0(t_own, t1))
            rows.append(row)
            print(f"step {k + 1} Hs {hs:g} m: the run's incident Hm0 {row['incident_run']:.2f} m (from "
                  f"{row['run_window_start']:.0f} s); the target's over {t_pass:.0f}-{t1:.0f} s (from the passage) "
                  f"{row['target_passage']:.2f} m, over {t_own:.0f}-{t1:.0f} s (the step's own waves) {row['target_own']:.2f} m")
    print(f"travel to the gauges ({x[0]:g}-{x[-1]:g} m from the maker): {travel:.1f} s")
    if a.json:
        Path(a.json).write_text(json.dumps(dict(rows=rows, travel_s=travel), indent=1))


if __name__ == "__main__":
    main()
