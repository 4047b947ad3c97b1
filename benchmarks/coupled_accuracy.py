"""The coupled case's first stage against its numerical parameters (work-precision).

From a finished paper-case run (``tisim run --out RUN``), stage 1 is re-run from its
checkpoint (the packed section and the stage's record) with other DEM steps, and with the
records of other runs (e.g. the ``--quick`` run's coarse flume, or a run at the paper's fixed
flume step T/2500) on the same stones; x_e/D and
the eroded area after each DEM wave, beside the wall time of the DEM stage.

    python benchmarks/coupled_accuracy.py --run runs/paper [--records runs/quick runs/t2500] [--waves 7]
        [--steps 25000 51356 51400 100000] [--out benchmarks/results/coupled_accuracy.json]

A run at the paper's fixed fluid step T/2500 costs about 190 s per flume period
(docs/waves.md), ~54 min for the 17 periods of stage 1: make it apart (one stage) and pass it
with ``--records``.
"""
from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

import h5py

HERE = Path(__file__).resolve().parent


def stage1(run: Path, steps_per_period: int | None, waves: int, record_from: Path | None = None) -> dict:
    from tisim.coupling import FlowRecord
    from tisim.simulation import Simulation

    with tempfile.TemporaryDirectory() as tmp:
        c = Simulation.restart(run / "checkpoint_stage1.h5", tmp, log=lambda m: None).model
        T = c.period
        if steps_per_period:
            c.stones.dt = T / steps_per_period
        if record_from is not None:
            with h5py.File(record_from / "result.h5", "r") as f:
                r = FlowRecord.from_hdf5(f["stages/1/record"])
            c.record = FlowRecord(r.x, r.z, r.period, c._t_record, r.u, r.w, r.F, r.eta)
        rows = []
        t0 = time.perf_counter()
        for _ in range(waves):
            h = c.dem_wave()
            rows.append(dict(wave=h["wave"], x_e_D=h["x_e"] / c.D, eroded=h["eroded"], deposited=h["deposited"],
                             moved=h["moved"], wall_s=h["wall_s"], dt=h["dt"]))
        wall = time.perf_counter() - t0
        n = c.stones.n
        c.release()
    return dict(steps_per_period=round(T / rows[0]["dt"]), record=str(record_from or run), waves=rows,
                wall_s=wall, stones=n)


def flume_label(run: Path) -> str:
    """The flume of a run: cells and step, from its resolved case."""
    with h5py.File(run / "result.h5", "r") as f:
        fl = json.loads(f["provenance"].attrs["case_resolved"])["flume"]
        wall = float(f["stages/1"].attrs["wall_s"])
    dt = fl["time"]["dt"]
    step = f"fixed T/{round(7.0 / dt)}" if dt > 0 else "automatic"
    return f"{fl['dx']:g} m x {fl['dz']:g} m, {step} (flume stage {wall:.0f} s)"


def as_run(run: Path) -> dict:
    """Stage 1 of the run itself, as it was run (its own DEM step)."""
    with h5py.File(run / "result.h5", "r") as f:
        w = f["stages/1/waves"]
        D = float(f["section"].attrs["diameter"])
        T = float(f["section"].attrs["period"])
        rows = [dict(wave=int(w["wave"][j]), x_e_D=float(w["x_e"][j]) / D, eroded=float(w["eroded"][j]),
                     deposited=float(w["deposited"][j]), moved=int(w["moved"][j]), wall_s=float(w["wall_s"][j]),
                     dt=float(w["dt"][j])) for j in range(w["x_e"].shape[0])]
        n = f["section/radius"].shape[0]
    return dict(steps_per_period=round(T / rows[0]["dt"]), record=str(run), waves=rows,
                wall_s=sum(r["wall_s"] for r in rows), stones=n, as_run=True)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--run", required=True, type=Path)
    ap.add_argument("--records", type=Path, nargs="*", default=[],
                    help="other finished runs (same stones: same [stones] and seed) whose stage-1 record to apply")
    ap.add_argument("--waves", type=int, default=7)
    # the paper's T/25000; the run's own step (reproduces it bit for bit); 0.09 % smaller; about half
    ap.add_argument("--steps", type=int, nargs="+", default=[25000, 51356, 51400, 100000])
    ap.add_argument("--out", default=str(HERE / "results" / "coupled_accuracy.json"))
    a = ap.parse_args()
    import tisim

    info = tisim.init()
    rows = [as_run(a.run)]
    for n in a.steps:
        r = stage1(a.run, n, a.waves)
        rows.append(r)
        print(json.dumps(dict(steps=n, x_e_D=[round(w["x_e_D"], 2) for w in r["waves"]],
                              eroded=round(r["waves"][-1]["eroded"], 2), wall_s=round(r["wall_s"], 1))), flush=True)
    for other in a.records:
        r = stage1(a.run, None, a.waves, record_from=other)
        r["flume"] = flume_label(other)
        rows.append(r)
        print(json.dumps(dict(record=r["flume"], x_e_D=[round(w["x_e_D"], 2) for w in r["waves"]],
                              eroded=round(r["waves"][-1]["eroded"], 2), wall_s=round(r["wall_s"], 1))), flush=True)
    for r in rows:
        r.setdefault("flume", flume_label(a.run))
    meta = dict(date=time.strftime("%Y-%m-%d %H:%M"), arch=info.arch, precision=info.precision, run=str(a.run))
    Path(a.out).write_text(json.dumps(dict(meta=meta, rows=rows), indent=1))


if __name__ == "__main__":
    main()
