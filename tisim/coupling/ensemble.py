"""A coupled case over several packing seeds: one staggered run per seed, each in its own
process, and the numbers an engineer compares across them.

x_e and the eroded areas of one run are chaotic (which stones roll out first depends on the
packing: a 0.09 % change of the DEM step moved stage 1's x_e from 2.31 to 3.53 D), so claims
about them are made over seeds, as a median and a spread (docs/coupling_seeds.md).

    rows = seed_ensemble("revetment", seeds=[1, 2, 3, 4], quick=True, jobs=2)
    spread(rows, "x_e_final_D")      # {'median': ..., 'q1': ..., 'q3': ..., 'min': ..., 'max': ...}
"""
from __future__ import annotations

import multiprocessing as mp
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

# Bands of section x (m, 0 at the upper toe) for the erosion type of the paper's case: at and
# above SWL (x = 8-15 m on the 1:4/3 face from -7.6 m to +4 m) and from the toe to below SWL.
SWL_BAND = (8.0, 15.0)
TOE_BAND = (-2.0, 6.0)


def _band_mean(x, d, band) -> float:
    sel = (x > band[0]) & (x < band[1])
    return float(np.nanmean(d[sel]))


def run_seed(case: str, seed: int, quick: bool, threads: int | None, out: str | None,
             overrides: dict | None = None) -> dict:
    """One coupled run with ``run.seed = seed`` (in this process); its per-stage numbers.

    Returns a dict: seed, stages, waves, stones, D (m), x_e_D per stage (x_e / D after each
    stage, > 0 recession), eroded / deposited per stage (m²/m, from the initial section),
    moved (stones moved more than D, from the start), volume_errors per flume stage,
    swl_band / toe_band (mean profile change, m, over SWL_BAND and TOE_BAND), wall_s, timings.
    """
    import tisim
    from ..case import load_case
    from ..case import _merge
    from ..scene import Scene
    from ..simulation import Simulation

    tisim.init(threads=threads)
    over = _merge(overrides or {}, {"run": {"seed": int(seed)}})
    sim = Simulation(Scene(load_case(case, quick=quick, overrides=over)).build(), out, log=lambda m: None)
    c = sim.model
    t0 = time.perf_counter()
    summary = sim.run()
    if summary.status != "finished":
        raise RuntimeError(f"seed {seed}: the run ended {summary.status} ({summary.message}); no row for it")
    s = summary.details
    D = s["diameter"]
    sections = [st["section"] for st in c.stage_log]
    d = c.profile() - c.profile0
    row = dict(seed=int(seed), case=case, quick=bool(quick), stages=s["stages"], waves=s["waves"], stones=s["stones"],
               D=D, x_e_D=[sec["x_e"] / D for sec in sections], eroded=[sec["eroded"] for sec in sections],
               deposited=[sec["deposited"] for sec in sections], moved=[sec["moved"] for sec in sections],
               waves_per_stage=[sec["waves"] for sec in sections], volume_errors=s["volume_errors"],
               swl_band=_band_mean(c.x_grid, d, SWL_BAND), toe_band=_band_mean(c.x_grid, d, TOE_BAND),
               wall_s=time.perf_counter() - t0, timings=s["timings"])
    c.release()
    return row


def seed_ensemble(case: str = "revetment", seeds=(1, 2, 3, 4), quick: bool = True, jobs: int = 1,
                  threads: int | None = 1, out: str | Path | None = None, overrides: dict | None = None,
                  log=None) -> list[dict]:
    """Run ``case`` once per seed, ``jobs`` processes at a time (each with Taichi on ``threads``
    CPU threads; spawned, so each starts its own Taichi).  ``out``: a folder that receives one
    sub-folder ``seed<k>`` per run (None: nothing written).  Rows as :func:`run_seed`, in seed
    order."""
    futures = []
    ctx = mp.get_context("spawn")
    with ProcessPoolExecutor(max_workers=max(1, int(jobs)), mp_context=ctx) as pool:
        for s in seeds:
            o = None if out is None else str(Path(out) / f"seed{s}")
            futures.append(pool.submit(run_seed, case, int(s), quick, threads, o, overrides))
        rows = []
        for f in futures:
            rows.append(f.result())
            if log:
                r = rows[-1]
                log(f"seed {r['seed']}: x_e/D per stage {', '.join(f'{v:+.2f}' for v in r['x_e_D'])}; eroded "
                    f"{r['eroded'][-1]:.2f}, deposited {r['deposited'][-1]:.2f} m2/m; {r['wall_s']:.0f} s")
    return rows


def spread(values) -> dict:
    """Median, quartiles, extremes and count of ``values`` (a chaotic output over seeds)."""
    v = np.asarray(list(values), dtype=float)
    q1, med, q3 = np.percentile(v, [25, 50, 75])
    return dict(median=float(med), q1=float(q1), q3=float(q3), min=float(v.min()), max=float(v.max()), n=int(v.size))
