"""The full concurrent case over packing seeds (docs/coupling.md, issue 14).

    tisim run revetment_concurrent --out runs/c2002          # the case's seed; other seeds: a copy of
    tisim run my_concurrent_2003.toml --out runs/c2003       # the case file with run.seed changed
    python benchmarks/concurrent_full_seeds.py runs/c2002 runs/c2003 ... [--json benchmarks/results/X.json]

Reads each run's result.h5: x_e/D after periods 1, 4, 13, 24 and the last, the
eroded and deposited areas, stones moved more than D, the largest water volume error of a
period, the peak Morison force at SWL (largest and median of the periods), the exchange's
figures, and the wall time (the run phase's, ``run/wall_run``, and with the preparation) with
its parts (``summary/timings``: the parent's flume, stones = waiting for the second process,
porosity, output, and that process's own stepping); prints a row per run and the median.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import h5py
import numpy as np


def run(folder: Path) -> dict:
    with h5py.File(folder / "result.h5", "r") as f:
        w = f["stages/1/waves"]
        D = float(f["section"].attrs["diameter"])
        xe = w["x_e"][...] / D
        out = dict(folder=str(folder), seed=int(f["provenance"].attrs["seed"]),
                   wall_s=float(f["run"].attrs["wall_run"]), prepare_s=float(f["run"].attrs["wall_prepare"]),
                   timings=json.loads(f["summary"].attrs["timings"]),
                   x_e_D=[float(v) for v in xe], eroded=float(w["eroded"][-1]), deposited=float(w["deposited"][-1]),
                   moved=int(w["moved"][-1]), volume_error=float(np.abs(w["volume_error"][...]).max()),
                   peak_force_swl_max=float(w["peak_force_swl"][...].max()),
                   peak_force_swl_median=float(np.median(w["peak_force_swl"][...])),
                   drag_on_stones_x=float(np.median(w["drag_on_stones_x"][...])),
                   water_x=float(np.median(w["resistance_on_water_x"][...])),
                   mismatch=float(np.median(w["exchange_mismatch"][...])), periods=int(xe.size))
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--json", default=None)
    a = ap.parse_args(argv)
    rows = [run(Path(p)) for p in a.runs]
    print("| run | seed | x_e/D after 1, 4, 13, 24, last | eroded, deposited (m^2/m) | moved > D | volume error | "
          "peak force at SWL, largest, median (kN/m) | wall |")
    print("|---|---|---|---|---|---|---|---|")
    for r in rows:
        xe = r["x_e_D"]
        picks = ", ".join(f"{xe[i - 1]:+.2f}" for i in (1, 4, 13, 24) if i <= len(xe)) + f", **{xe[-1]:+.2f}**"
        wall = f"{r['wall_s']:.0f} s (+ {r['prepare_s']:.0f} s packing)"
        print(f"| {r['folder']} | {r['seed']} | {picks} | {r['eroded']:.2f}, {r['deposited']:.2f} | {r['moved']} | "
              f"{r['volume_error']:.1e} | {r['peak_force_swl_max'] / 1e3:.1f}, {r['peak_force_swl_median'] / 1e3:.1f} | {wall} |")
    last = [r["x_e_D"][-1] for r in rows]
    print(f"x_e/D at the end over {len(rows)} runs: median {np.median(last):+.2f}, range {min(last):+.2f} .. {max(last):+.2f}")
    for r in rows:
        print(f"{r['folder']}: " + ", ".join(f"{k} {v:.0f} s" for k, v in r["timings"].items()))
    if a.json:
        Path(a.json).write_text(json.dumps(rows, indent=1))
        print("written:", a.json)
    return 0


if __name__ == "__main__":
    sys.exit(main())
