"""Throughput of the stone model on the peer benchmark's pile (benchmarks/ calls this).

The pile matches ``shared/peers/lammps/in.pile2d``: discs D = 0.375 m, rho = 2650 kg/m^3,
on a square lattice of spacing 0.40 m (nx columns, ny rows) in a closed box, Kn = 1e8 N/m,
Ks = 2/7 Kn, e = 0.5, tangential dashpot 0.5 of the normal one, mu = 0.6, dt = 0.28 ms.
"""
from __future__ import annotations

import math
import os
import statistics
import time



def pile_case(nx: int, ny: int, dt: float = 7.0 / 25000.0) -> str:
    sp = 0.40
    w = nx * sp
    h = (ny + 2) * sp * 1.5
    return f"""
[run]
name = "pile_{nx}x{ny}"
end_time = 1.0
progress = "none"
[stones]
diameter = 0.375
density = 2650.0
domain = {{ x = [0.0, {w}], z = [0.0, {h}] }}
fill = {{ region = [[0.0, 0.0], [{w}, 0.0], [{w}, {ny * sp}], [0.0, {ny * sp}]], lattice = "square", spacing = {sp / 0.375}, jitter = 0.026 }}
walls = [ {{ points = [[0.0, {h}], [0.0, 0.0], [{w}, 0.0], [{w}, {h}]] }} ]
[stones.contact]
normal_stiffness = 1.0e8
stiffness_ratio = {2.0 / 7.0}
restitution = 0.5
tangential_damping_ratio = 0.5
friction = 0.6
[stones.integration]
dt = {dt}
skin = {0.05 / 0.375}
"""


def _grid(n: int) -> tuple[int, int]:
    ny = max(1, int(round(math.sqrt(n / 2.0))))
    nx = max(1, int(round(n / ny)))
    return nx, ny


def dem_throughput(n: int, steps: int = 1000, repeats: int = 3, settle_steps: int = 2000, grid=None) -> dict:
    """Median stone-steps per second of the packed pile phase after ``settle_steps`` of settling.

    ``grid`` = (nx, ny) lattice columns and rows (default: about n stones, twice as wide as high).
    """
    from .scene import Scene

    nx, ny = grid if grid is not None else _grid(n)
    scene = Scene.from_case(pile_case(nx, ny)).build()
    m = scene.stones
    m.warmup()
    m.advance(settle_steps)
    rates = []
    for _ in range(repeats):
        r0 = m.rebuilds
        t0 = time.perf_counter()
        m.advance(steps)
        el = time.perf_counter() - t0
        rates.append(m.n * steps / el)
    d = m.diagnostics()
    med = statistics.median(rates)
    out = dict(n=m.n, nx=nx, ny=ny, steps=steps, rates=rates, median=med, ms_per_step=1e3 * m.n / med,
               threads=1 if m._serial else os.cpu_count(), serial=m._serial,
               rebuilds_last=m.rebuilds - r0, max_speed=d["max_speed"], contacts=d["contacts"])
    scene.release()
    return out
