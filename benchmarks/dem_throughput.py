"""Stone-model throughput beside LAMMPS on the same pile, same machine, same run.

The pile is shared/peers/lammps/in.pile2d: discs D = 0.375 m, rho = 2650 kg/m^3 on a square
lattice (spacing 0.40 m) in a box, Kn = 1e8 N/m, Ks = 2/7 Kn, e = 0.5 (gamma_n = 356 1/s),
mu = 0.6, dt = 0.28 ms, skin 0.05 m.  Both codes settle the pile for --settle steps, then
time the packed pile.  tisim: median of --repeats timings of --steps steps each; LAMMPS
(gran/hooke/history, 1 and 2 MPI ranks): its "Loop time" of the packed phase, best of
--lammps-repeats.  Prints particle-steps per second and the ratio; writes JSON.

    python benchmarks/dem_throughput.py [--n 2000 5000 20000] [--quick]
"""
from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
PEER = HERE.parent.parent / "shared" / "peers" / "lammps" / "in.pile2d"
GRIDS = {2000: (63, 32), 5000: (100, 50), 20000: (200, 100)}


def tisim_rate(n, settle, steps, repeats, threads):
    code = f"""
import json, tisim
tisim.init(threads={threads!r})
from tisim.bench import dem_throughput
r = dem_throughput({n}, steps={steps}, repeats={repeats}, settle_steps={settle}, grid={GRIDS[n]!r})
print("RESULT " + json.dumps(r))
"""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=3600)
    line = [l for l in out.stdout.splitlines() if l.startswith("RESULT ")]
    if not line:
        raise RuntimeError(out.stderr[-3000:])
    return json.loads(line[0][7:])


def lammps_rate(n, settle, steps, ranks, repeats, peer=PEER):
    lmp = shutil.which("lmp")
    if lmp is None or not peer.exists():
        return None
    nx, ny = GRIDS[n]
    best = None
    for _ in range(repeats):
        with tempfile.TemporaryDirectory() as tmp:
            log = Path(tmp) / "log.lammps"
            cmd = [lmp, "-in", str(peer), "-var", "nx", str(nx), "-var", "ny", str(ny), "-var", "nsettle",
                   str(settle), "-var", "nbench", str(steps), "-log", str(log), "-screen", "none"]
            if ranks > 1:
                cmd = ["mpirun", "--allow-run-as-root", "-np", str(ranks), "--bind-to", "core"] + cmd
            env = dict(os.environ, OMP_NUM_THREADS="1")
            subprocess.run(cmd, capture_output=True, text=True, timeout=3600, env=env, cwd=tmp)
            loops = re.findall(r"^Loop time of (\S+) on \d+ procs for (\d+) steps with (\d+) atoms", log.read_text(), re.M)
        if len(loops) < 2:
            return None
        t, s, atoms = float(loops[1][0]), int(loops[1][1]), int(loops[1][2])
        rate = atoms * s / t
        best = rate if best is None else max(best, rate)
    return best


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--n", type=int, nargs="+", default=[2000, 5000, 20000], choices=sorted(GRIDS))
    p.add_argument("--settle", type=int, default=10000)
    p.add_argument("--steps", type=int, default=2000)
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--lammps-repeats", type=int, default=2)
    p.add_argument("--lammps-steps", type=int, default=10000)
    p.add_argument("--quick", action="store_true", help="fewer steps (smoke run)")
    p.add_argument("--out", default=str(HERE / "results" / "dem_throughput.json"))
    a = p.parse_args(argv)
    if a.quick:
        a.settle, a.steps, a.repeats, a.lammps_repeats, a.lammps_steps = 1000, 300, 2, 1, 1000
    rows = []
    for n in a.n:
        row = {"n": n}
        for threads in (1, None):
            r = tisim_rate(n, a.settle, a.steps, a.repeats, threads)
            key = "tisim_1thread" if threads == 1 else "tisim"
            row[key] = r["median"]
            row[key + "_detail"] = r
        for ranks in (1, 2):
            row[f"lammps_{ranks}rank"] = lammps_rate(n, a.settle, a.lammps_steps, ranks, a.lammps_repeats)
        rows.append(row)
        l2 = row["lammps_2rank"]
        ratio = f"{row['tisim'] / l2:.2f}" if l2 else "n/a"
        print(f"N = {n:6d}: tisim {row['tisim']:.3e} (all cores, {r['threads']} thread{'s' if r['threads'] > 1 else ''}) "
              f"| tisim 1 thread {row['tisim_1thread']:.3e} | LAMMPS 1 rank "
              f"{row['lammps_1rank'] or float('nan'):.3e}, 2 ranks {l2 or float('nan'):.3e} | "
              f"tisim / LAMMPS(2 ranks) = {ratio}   [particle-steps/s]", flush=True)
    meta = dict(machine=os.uname().nodename, cpus=os.cpu_count(), date=time.strftime("%Y-%m-%d %H:%M"),
                settle=a.settle, steps=a.steps, repeats=a.repeats, lammps_steps=a.lammps_steps)
    Path(a.out).parent.mkdir(parents=True, exist_ok=True)
    Path(a.out).write_text(json.dumps(dict(meta=meta, rows=rows), indent=1))
    print(f"written {a.out}")


if __name__ == "__main__":
    main()
