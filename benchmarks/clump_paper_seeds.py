"""The paper's case with clumps beside the discs, over packing seeds (issue 17, part 5).

Runs ``tisim sweep revetment`` and ``tisim sweep revetment_clumps`` (quick unless --full) over
seeds 1..N, one member at a time (``--workers 1``: each member on one thread, so the wall times
compare), into OUT/discs and OUT/clumps (finished members are reused), then reads each member's
result.h5 and writes per seed and case: stones, the packed SWL crossing (design 10.13 m), x_e/D
after stage 1 and at the end, the eroded area, stones moved more than D, the crest corner
(x = 14-17 m, the design's corner at 15.47 m): how far the packed profile lies below the design
and how far it is lowered in stage 1 and by the end (the paper's Fig. 6: "the crest corner barely
eroded" in stage 1), the face's lowering (x = 2-13 m), and the wall time (total, packing, mean
per DEM wave).  Medians and ranges over seeds (the wall and packing times over the members that
packed their own section: one whose section came from the cache, from an earlier run of the same
seed, is left out of them); the ratio of the clumps' median wall time to the discs' (the issue's
target: at most 2), of the packing and of a DEM wave.

    python benchmarks/clump_paper_seeds.py --seeds 5 --out runs/clump_seeds [--full]
"""
from __future__ import annotations

import argparse
import json
import re
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
D = 0.375
DESIGN = np.array([[0.0, -7.6], [15.467, 4.0], [25.47, 4.0]])   # revetment.toml's trim_above
CASES = {"discs": "revetment", "clumps": "revetment_clumps"}


def member_row(folder: Path) -> dict | None:
    import h5py

    if not (folder / "member.json").exists():
        return None
    meta = json.loads((folder / "member.json").read_text())
    if meta.get("status") != "finished":
        return None
    with h5py.File(folder / "result.h5", "r") as f:
        msgs = [m.decode() if isinstance(m, bytes) else str(m) for m in f["log/message"][...]]
        x = f["section/x"][...]
        p0 = f["section/initial_profile"][...]
        p1 = f["stages/1/profile_after"][...]
        pe = f[f"stages/{len(f['stages'])}/profile_after"][...]
    packed = next(m for m in msgs if m.startswith("section packed"))
    cached = any(m.startswith("packed section from the cache") for m in msgs)
    waves = [m for m in msgs if re.match(r"stage \d+ wave \d+:", m)]
    zd = np.interp(x, DESIGN[:, 0], DESIGN[:, 1])
    corner = (x >= 14.0) & (x <= 17.0)
    face = (x >= 2.0) & (x <= 13.0)
    out = meta["outputs"]
    return dict(seed=meta["seed"], stones=int(re.search(r"packed: (\d+)", packed).group(1)),
                swl_x=float(re.search(r"x = ([\d.]+) m", packed).group(1)),
                x_e_stage1=out["x_e_stage1_D"], x_e_end=out["x_e_final_D"], eroded=out["eroded"],
                moved=int(re.search(r"moved > D (\d+)", waves[-1]).group(1)),
                corner_packed_below=float(np.nanmax(zd[corner] - p0[corner]) / D),
                corner_lowered_stage1=float(np.nanmax(p0[corner] - p1[corner]) / D),
                corner_lowered_end=float(np.nanmax(p0[corner] - pe[corner]) / D),
                face_lowered_end=float(np.nanmax(p0[face] - pe[face]) / D),
                wall=meta["wall_s"], packing=float(re.search(r"\(([\d.]+) s\)", packed).group(1)), cached=cached,
                wave=statistics.mean(float(re.search(r", ([\d.]+) s \(", m).group(1)) for m in waves))


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--seeds", type=int, default=5)
    p.add_argument("--out", default="runs/clump_seeds")
    p.add_argument("--full", action="store_true", help="the full case (default: --quick)")
    p.add_argument("--json", default=str(HERE / "results" / "clump_paper_seeds.json"))
    a = p.parse_args(argv)
    res = dict(date=time.strftime("%Y-%m-%d"), seeds=a.seeds, quick=not a.full, cases={})
    for kind, case in CASES.items():
        cmd = [sys.executable, "-m", "tisim.cli", "sweep", case, "--seeds", str(a.seeds), "--workers", "1",
               "--out", str(Path(a.out) / kind)] + ([] if a.full else ["--quick"])
        subprocess.run(cmd, check=True)
        rows = [r for r in (member_row(f) for f in sorted((Path(a.out) / kind).glob("case_seed*"))) if r]
        rows = [r for r in rows if r["seed"] <= a.seeds]
        summary = {k: dict(median=statistics.median(r[k] for r in rows), min=min(r[k] for r in rows),
                           max=max(r[k] for r in rows)) for k in rows[0] if k not in ("seed", "cached")}
        # wall and packing times only of the members that packed their own section (a member
        # whose section came from the cache, packed by an earlier run of the same seed, did not)
        fresh = [r for r in rows if not r["cached"]]
        for k in ("wall", "packing"):
            summary[k] = dict(median=statistics.median(r[k] for r in fresh), min=min(r[k] for r in fresh),
                              max=max(r[k] for r in fresh), seeds=[r["seed"] for r in fresh]) if fresh else None
        res["cases"][kind] = dict(case=case, runs=rows, summary=summary)
    d, c = (res["cases"][k]["summary"] for k in ("discs", "clumps"))
    res["wall_ratio"] = c["wall"]["median"] / d["wall"]["median"]
    res["packing_ratio"] = c["packing"]["median"] / d["packing"]["median"]
    res["wave_ratio"] = c["wave"]["median"] / d["wave"]["median"]
    Path(a.json).parent.mkdir(parents=True, exist_ok=True)
    Path(a.json).write_text(json.dumps(res, indent=1))
    cols = ("stones", "swl_x", "x_e_stage1", "x_e_end", "eroded", "moved", "corner_packed_below",
            "corner_lowered_stage1", "corner_lowered_end", "face_lowered_end", "wall", "packing", "wave")
    print("| case | seed | " + " | ".join(cols) + " |")
    print("|---" * (len(cols) + 2) + "|")
    for kind in CASES:
        for r in res["cases"][kind]["runs"]:
            print(f"| {kind} | {r['seed']} | " + " | ".join(f"{r[k]:.2f}" if isinstance(r[k], float) else str(r[k])
                                                        for k in cols) + " |")
        s = res["cases"][kind]["summary"]
        print(f"| {kind} | median | " + " | ".join(f"{s[k]['median']:.2f}" for k in cols) + " |")
        print(f"  (wall and packing medians over the seeds that packed their own section: {s['wall']['seeds']})")
    print(f"wall time, clumps / discs (medians): {res['wall_ratio']:.2f} (target: at most 2); packing "
          f"{res['packing_ratio']:.2f}; a DEM wave {res['wave_ratio']:.2f}")


if __name__ == "__main__":
    main()
