"""Flume throughput beside OpenFOAM interFoam, same machine, same run.

tisim: the paper's flume size (400 m x 28 m, dx = 1 m, dz = 0.25 m: 400 x 112 cells) and 4
times refined (1600 x 448), water 22.1 m deep with a 1.5 m cosine surface (a sloshing wave
train), automatic step; cell-updates per second (cells x steps / wall) and pressure-solve
iterations per step, medians over repeats, float64 and float32.  interFoam: the damBreak
tutorial as shipped and 4 times refined (shared/peers/openfoam/run.sh cases B and C, fixed
step), its cell-updates/s and pressure iterations per step.

    python benchmarks/flume_throughput.py [--quick] [--no-peer] [--threads]

--threads adds the paper's grid in float64 with the parallel path forced (``SERIAL_BELOW = 0``
in tisim/flume/model.py; that grid normally runs its step in one thread), to check the
threshold on the machine at hand.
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
PEER = HERE.parent.parent / "shared" / "peers" / "openfoam" / "run.sh"


def case(refine: int) -> str:
    dx, dz = 1.0 / refine, 0.25 / refine
    return f"""
[run]
end_time = 1e9
progress = "none"
[flume]
x = [0.0, 400.0]
z = [-22.1, 5.9]
dx = {dx}
dz = {dz}
water = {{ regions = [ {[[float(x), -22.1] for x in (0.0, 400.0)] + [[400.0 - 2.0 * i, round(1.5 * __import__('math').cos(2 * 3.14159265 * (400.0 - 2.0 * i) / 73.0), 4)] for i in range(201)]} ] }}
"""


def tisim_rate(refine, precision, steps, repeats, force_parallel=False):
    code = f"""
import json, time, statistics, tisim
tisim.init(precision={precision!r})
import tisim.flume.model
if {force_parallel!r}:
    tisim.flume.model.SERIAL_BELOW = 0
from tisim.scene import Scene
import sys
sys.path.insert(0, {str(HERE)!r})
from flume_throughput import case
m = Scene.from_case(case({refine})).build().flume
for _ in range(3): m.step()
rates, its, dts = [], [], []
for _ in range({repeats}):
    t0 = time.perf_counter(); it = 0
    for _ in range({steps}):
        m.step(); it += m.iterations
    el = time.perf_counter() - t0
    rates.append(m.grid.cells * {steps} / el); its.append(it / {steps}); dts.append(el / {steps})
print("RESULT " + json.dumps(dict(cells=m.grid.cells, nx=m.grid.nx, nz=m.grid.nz, rate=statistics.median(rates),
      rates=rates, iterations=statistics.median(its), ms_per_step=1e3 * statistics.median(dts), dt=m.dt,
      serial=m.serial, levels=m.nlev)))
"""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=7200)
    line = [l for l in out.stdout.splitlines() if l.startswith("RESULT ")]
    if not line:
        raise RuntimeError(out.stderr[-3000:])
    return json.loads(line[0][7:])


def interfoam(cases="B C"):
    if shutil.which("interFoam") is None or not PEER.exists():
        return {}
    with tempfile.TemporaryDirectory() as tmp:
        out = subprocess.run(["bash", str(PEER), tmp], capture_output=True, text=True, timeout=3600,
                             env=dict(os.environ, CASES=cases))
    rows = {}
    for line in out.stdout.splitlines():
        m = re.search(r"OF case=(\S+) cells=(\d+) .* steps=(\d+) .* cell-updates/s=(\S+)", line)
        if m:
            rows[m.group(1)] = dict(cells=int(m.group(2)), steps=int(m.group(3)), rate=float(m.group(4)), line=line)
    for line in out.stdout.splitlines():
        m = re.search(r"case=(\S+).*p.*iter.*?([\d.]+)", line)
    return rows


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--quick", action="store_true")
    p.add_argument("--no-peer", action="store_true")
    p.add_argument("--threads", action="store_true", help="also the paper's grid with the parallel path forced")
    p.add_argument("--out", default=str(HERE / "results" / "flume_throughput.json"))
    a = p.parse_args(argv)
    steps, repeats = (5, 2) if a.quick else (30, 3)
    rows = []
    runs = [(refine, prec, False) for refine in (1, 4) for prec in ("64", "32")]
    if a.threads:
        runs.insert(1, (1, "64", True))
    for refine, prec, forced in runs:
        st = max(2, steps // (8 if refine == 4 else 1))
        r = tisim_rate(refine, prec, st, repeats, force_parallel=forced)
        r.update(refine=refine, precision=prec, forced_parallel=forced)
        rows.append(r)
        print(f"tisim {r['nx']} x {r['nz']} float{prec}: {r['rate']:.3e} cell-updates/s, "
              f"{r['iterations']:.1f} CG iterations/step, {r['ms_per_step']:.1f} ms/step "
              f"({'1 thread' if r['serial'] else 'parallel'}{', forced' if forced else ''}, {r['levels']} MG levels)",
              flush=True)
    peer = {} if a.no_peer else interfoam()
    for name, r in peer.items():
        print(f"interFoam {name}: {r['cells']} cells, {r['rate']:.3e} cell-updates/s  [{r['line']}]", flush=True)
    Path(a.out).parent.mkdir(parents=True, exist_ok=True)
    Path(a.out).write_text(json.dumps(dict(date=time.strftime("%Y-%m-%d %H:%M"), cpus=os.cpu_count(), tisim=rows,
                                           interfoam=peer), indent=1))
    print(f"written {a.out}")


if __name__ == "__main__":
    main()
