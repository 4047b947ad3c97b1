"""A stepped sea in the empty quick flume, with and without a drive table (docs/waves.md, "A
drive calibrated in the empty flume"): does each step reach its height at the gauges?

The quick ``irregular_calibration`` flume (2 m x 0.5 m cells, JONSWAP Tp = 7 s, periodic over
200 s) driven by a stepped sea, Hs 1.5 m over 0-300 s then 3.0 m; Hm0 over the band at 1, 2 and
3 Lp in one repeat period of each step (80-280 s and 380-580 s: after the slowest component's
travel, before the next step's fastest arrives) against the target stepped sea's at the same
gauge.  The drive table (one row per height) comes from `tisim calibrate irregular_calibration
--quick --heights 1.5,3`, run here first.

    python benchmarks/stepped_drive.py      (results/stepped_drive_quick.json)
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
WINDOWS = ((80.0, 280.0), (380.0, 580.0))
STEPS = {"steps": list(HEIGHTS), "step_start": 0.0, "step_duration": 300.0}


def run(waves: dict, out: Path) -> dict:
    from tisim.case import load_case
    from tisim.diagnostics.spectral import band_moments, periodogram
    from tisim.io.results import open_results
    from tisim.scene import Scene
    from tisim.simulation import Simulation

    case = load_case("irregular_calibration", quick=True,
                     overrides={"flume": {"waves": {**STEPS, **waves}}, "run": {"end_time": WINDOWS[-1][1]}})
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
            for k, (a, b) in enumerate(WINDOWS):
                sel = (t >= a - 1e-9) & (t < b - 0.5 * o.probe_every + 1e-9)
                want = np.array([target.eta(x, ti) for ti in t[sel]])
                h = [4.0 * np.sqrt(band_moments(*periodogram(t[sel], e), band)[0]) for e in (eta[sel], want)]
                rows[f"{g} step {k} (Hs {HEIGHTS[k]:g} m)"] = dict(Hm0=h[0], Hm0_target=h[1], error=h[0] / h[1] - 1)
    return dict(rows=rows, wall_s=time.perf_counter() - t0)


def main():
    import subprocess

    sys.path.insert(0, str(ROOT))
    import tisim
    import tomllib

    tisim.init()
    tmp = Path(tempfile.mkdtemp(prefix="stepped_drive_"))
    cal = subprocess.run([sys.executable, "-m", "tisim.cli", "calibrate", "irregular_calibration", "--quick", "--heights",
                          ",".join(f"{h:g}" for h in HEIGHTS), "--out", str(tmp / "cal")], capture_output=True, text=True,
                         check=True)
    table = tomllib.loads("\n".join(ln for ln in cal.stdout.splitlines() if ln.startswith("drive_")))
    out = dict(table=table, date=time.strftime("%Y-%m-%d"))
    for name, waves in (("uncorrected", {}), ("drive table", table)):
        out[name] = run(waves, tmp / name.replace(" ", "_"))
        for k, v in out[name]["rows"].items():
            print(f"{name:12s} {k}: Hm0 {v['Hm0']:.3f} m against {v['Hm0_target']:.3f} m ({v['error']:+.1%})", flush=True)
    (HERE / "results" / "stepped_drive_quick.json").write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
