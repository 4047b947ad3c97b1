"""A stepped sea in the empty quick flume, with and without a drive table (docs/waves.md, "A
drive calibrated in the empty flume"): does each step reach its height at the gauges?

The quick ``irregular_calibration`` flume (2 m x 0.5 m cells, JONSWAP Tp = 7 s, periodic over
200 s) driven by a stepped sea, Hs 1.5 m over 0-300 s then 3.0 m; Hm0 over the band at 1, 2 and
3 Lp in one repeat period of each step (80-280 s and 380-580 s: after the slowest component's
travel, before the next step's fastest arrives) against the target stepped sea's at the same
gauge.  The drive table (one row per height) comes from `tisim calibrate irregular_calibration
--quick --heights 1.5,3`, run here first.

    python benchmarks/stepped_drive.py      (results/stepped_drive_quick.json)
    python benchmarks/stepped_drive.py --stepwise   (results/stepped_drive_quick_stepwise.json)

``--stepwise``: revetment_stepwise's five heights (Hs 1.0, 1.5, 2.0, 2.5, 3.0 m, 300 s each) with
the drive table packaged in that case's [quick] section, not a new calibration: is the table the
case ships right for a stepped sea (each step after the ones before it), not only from rest?
"""
from __future__ import annotations

import json
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
HEIGHTS = (1.5, 3.0)
STEPWISE_HEIGHTS = (1.0, 1.5, 2.0, 2.5, 3.0)
STEP = 300.0   # s a step: the slowest component's travel to 3 Lp (80 s), then one repeat period (200 s)


def windows(heights) -> tuple:
    return tuple((80.0 + STEP * k, 280.0 + STEP * k) for k in range(len(heights)))


def run(waves: dict, out: Path, heights=HEIGHTS) -> dict:
    from tisim.case import load_case
    from tisim.diagnostics.spectral import band_moments, periodogram
    from tisim.io.results import open_results
    from tisim.scene import Scene
    from tisim.simulation import Simulation

    steps = {"steps": list(heights), "step_start": 0.0, "step_duration": STEP}
    wins = windows(heights)
    case = load_case("irregular_calibration", quick=True,
                     overrides={"flume": {"waves": {**steps, **waves}}, "run": {"end_time": wins[-1][1]}})
    o = case.options.flume
    target = o.waves.make(o.wave_depth(), o.gravity)
    band = target.f_range
    t0 = time.perf_counter()
    Simulation(Scene(case).build(), out, overwrite=True, log=lambda m: None).run()
    rows = {}
    with open_results(out / "result.h5") as r:
        for g in ("1Lp", "2Lp", "3Lp"):
            d = r.series(f"flume/probes/{g}")
            t, eta = np.asarray(d["time"]), np.asarray(d["eta"])
            x = float(r.attrs(f"flume/probes/{g}")["x"])
            for k, (a, b) in enumerate(wins):
                sel = (t >= a - 1e-9) & (t < b - 0.5 * o.probe_every + 1e-9)
                want = np.array([target.eta(x, ti) for ti in t[sel]])
                h = [4.0 * np.sqrt(band_moments(*periodogram(t[sel], e), band)[0]) for e in (eta[sel], want)]
                rows[f"{g} step {k} (Hs {heights[k]:g} m)"] = dict(Hm0=h[0], Hm0_target=h[1], error=h[0] / h[1] - 1)
    return dict(rows=rows, wall_s=time.perf_counter() - t0)


def main():
    import subprocess

    sys.path.insert(0, str(ROOT))
    import tisim
    import tomllib

    tisim.init()
    tmp = Path(tempfile.mkdtemp(prefix="stepped_drive_"))
    if "--stepwise" in sys.argv[1:]:   # the table the case ships
        from tisim.case import load_case

        w = load_case("revetment_stepwise", quick=True).options.flume.waves
        heights, label, path = STEPWISE_HEIGHTS, "the case's drive table", "stepped_drive_quick_stepwise.json"
        table = dict(drive_f=list(w.drive_f), drive_heights=list(w.drive_heights),
                     drive_gains=[list(r) for r in w.drive_gains])
    else:                              # a new calibration at the two heights
        heights, label, path = HEIGHTS, "drive table", "stepped_drive_quick.json"
        cal = subprocess.run([sys.executable, "-m", "tisim.cli", "calibrate", "irregular_calibration", "--quick",
                              "--heights", ",".join(f"{h:g}" for h in HEIGHTS), "--out", str(tmp / "cal")],
                             capture_output=True, text=True, check=True)
        table = tomllib.loads("\n".join(ln for ln in cal.stdout.splitlines() if ln.startswith("drive_")))
    out = dict(table=table, heights=list(heights), date=time.strftime("%Y-%m-%d"))
    for name, waves in (("uncorrected", {}), (label, table)):
        out[name] = run(waves, tmp / name.replace(" ", "_").replace("'", ""), heights)
        for k, v in out[name]["rows"].items():
            print(f"{name:22s} {k}: Hm0 {v['Hm0']:.3f} m against {v['Hm0_target']:.3f} m ({v['error']:+.1%})", flush=True)
    (HERE / "results" / path).write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
