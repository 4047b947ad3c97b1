"""Parameter sweeps and seed ensembles of a case, run as Dask tasks (issue 16, part 3).

Every member is a normal run (:class:`~tisim.simulation.Simulation`) in its own folder
``OUT/<member>/`` (its result.h5, frames, checkpoints: the rules of docs/runs.md hold), with the
swept options set and ``run.seed`` = the member's seed index (1 ... N), so members of different
values and the same seed index share their packing (paired comparisons), and every random
choice is keyed by the member.  A member whose folder holds a finished result of the same
options is not run again; a member that fails is recorded (status, message), not fatal.

    rows = sweep("revetment", {"stones.contact.rolling_friction": [0.2, 0.3, 0.4]}, seeds=4,
                 out="runs/mur", quick=True)          # a LocalCluster, one worker per core

Outputs per member (``row["outputs"]``): a coupled case's x_e/D after stage 1 and at the end
and the eroded area; any case's final diagnostics row (flume or stones: scalars) and its wall
time.  ``OUT/summary.csv`` (a row per member) and ``OUT/summary.h5`` (the same, and the median
and quartiles over seeds per value of each swept option) are written by :func:`write_summary`,
``OUT/sweep.png`` by :func:`plot_summary`.
"""
from __future__ import annotations

import csv
import itertools
import json
import os
import re
import time
import tomllib
from pathlib import Path

import numpy as np


def parse_set(item: str) -> tuple[str, list]:
    """``"a.b=1,2"`` -> ("a.b", [1, 2]) (each value read as TOML: numbers, true/false, "strings";
    a bare word that is not TOML is the string itself, e.g. ``exchange=porous,drag``)."""
    key, sep, values = item.partition("=")
    if not sep or not key.strip() or not values.strip():
        from .errors import InputError

        raise InputError(f"--set {item!r}: expected KEY=V1,V2,... (e.g. stones.contact.friction=0.4,0.6)")
    out = []
    for v in values.split(","):
        v = v.strip()
        try:
            out.append(tomllib.loads(f"v = {v}")["v"])
        except tomllib.TOMLDecodeError:
            if not v or any(c in v for c in "\"'[]{}= "):
                from .errors import InputError

                raise InputError(f"--set {item!r}: the value {v!r} is neither TOML (a number, true/false, "
                                 f"\"a string\") nor a bare word") from None
            out.append(v)
    return key.strip(), out


def nested(key: str, value) -> dict:
    """``("a.b.c", v)`` -> {"a": {"b": {"c": v}}} (a case override)."""
    node: dict = {}
    top = node
    *path, last = key.split(".")
    for k in path:
        node = node.setdefault(k, {})
    node[last] = value
    return top


def members(sets: dict, seeds: int) -> list[dict]:
    """The members: every combination of the swept values, times seeds 1 ... ``seeds``; each with
    its folder name, values, seed and case overrides."""
    from .case import _merge

    keys = list(sets)
    out = []
    for combo in itertools.product(*[sets[k] for k in keys]):
        for seed in range(1, int(seeds) + 1):
            values = dict(zip(keys, combo))
            over: dict = {"run": {"seed": seed}}
            for k, v in values.items():
                over = _merge(over, nested(k, v))
            name = "_".join(f"{k.rsplit('.', 1)[-1]}={v}" for k, v in values.items()) or "case"
            name = re.sub(r"[^A-Za-z0-9=._-]", "-", f"{name}_seed{seed}")
            out.append(dict(name=name, values=values, seed=seed, overrides=over))
    return out


def _outputs(result: Path, details: dict) -> dict:
    """The member's numbers: coupled x_e/D and eroded area, the final diagnostics row's scalars."""
    import h5py

    out = {}
    if details and details.get("mode") == "concurrent":
        D = details["diameter"]
        out.update(x_e_final_D=details["x_e_final"] / D, eroded=details["eroded"], deposited=details["deposited"],
                   moved=details["moved"], periods=details["periods"],
                   max_volume_error=max(map(abs, details["volume_errors"]), default=0.0),
                   stones_outside_window=details["stones_outside_window"])
        out.update({f"x_e_period{k + 1}_D": x / D for k, x in enumerate(details.get("x_e_by_period", []))})
        for st in details.get("sea_steps", []):   # a stepwise sea: the section after each step
            k = st["step"]
            out.update({f"step{k}_hs": st["hs"], f"step{k}_x_e_D": st["x_e"] / D, f"step{k}_eroded": st["eroded"],
                        f"step{k}_deposited": st["deposited"], f"step{k}_damage": st["damage"],
                        f"step{k}_moved": st["moved"]})
    elif details and "diameter" in details:
        D = details["diameter"]
        out.update(x_e_stage1_D=details["x_e_first_stage"] / D, x_e_final_D=details["x_e_final"] / D,
                   eroded=details["eroded"], stages=details["stages"])
    with h5py.File(result, "r") as f:
        for g in ("flume/diagnostics", "stones/diagnostics"):
            if g in f and f[g]["time"].shape[0]:
                for name, ds in f[g].items():
                    if ds.ndim == 1 and name not in ("time", "step"):
                        out[f"{g.split('/')[0]}_{name}"] = float(ds[-1])
    return out


def _row(case: str, member: dict, quick: bool) -> dict:
    """The start of a member's row: what it is, before it runs."""
    return dict(name=member["name"], values=member["values"], seed=member["seed"], overrides=member["overrides"],
                quick=quick, case=case, reused=False)


def run_member(case: str, member: dict, out: str, quick: bool = False, threads: int = 1) -> dict:
    """One member (a Dask task): its row.  Reused when ``out/<name>/member.json`` says it
    finished with the same overrides; a failure is a row with status "failed".

    The run goes in a child process (``python -m tisim.sweep``), so that
    it runs as a plain ``tisim run`` does, not beside the Dask worker's event loop and
    heartbeats in one interpreter (its many kernel launches hold the GIL: the members ran
    1.2-1.3x slower in the worker, docs/runs.md), and a crash of Taichi's runtime is the
    member's failure, not the worker's."""
    folder = Path(out) / member["name"]
    record = folder / "member.json"
    if record.exists():
        try:
            old = json.loads(record.read_text())
            if old.get("status") == "finished" and old.get("overrides") == member["overrides"] \
                    and old.get("quick") == quick and (folder / "result.h5").exists():
                return dict(old, reused=True)
        except (OSError, ValueError):
            pass
    import subprocess
    import sys

    t0 = time.perf_counter()
    record.unlink(missing_ok=True)
    job = json.dumps(dict(case=case, member=member, out=str(out), quick=quick, threads=threads))
    proc = subprocess.run([sys.executable, "-m", "tisim.sweep", job], capture_output=True, text=True)
    try:
        return json.loads(record.read_text())
    except (OSError, ValueError):  # the child died before writing its record
        tail = (proc.stderr or proc.stdout or "").strip().splitlines()[-1:] or ["no output"]
        row = dict(_row(case, member, quick), status="failed", outputs={},
                   message=f"the member's process ended with status {proc.returncode}: {tail[0]}",
                   wall_s=time.perf_counter() - t0)
        folder.mkdir(parents=True, exist_ok=True)
        record.write_text(json.dumps(row, indent=1, default=float))
        return row


def _run_member_here(case: str, member: dict, out: str, quick: bool, threads: int) -> dict:
    """The member's run in this process (the child's body); writes and returns its row."""
    folder = Path(out) / member["name"]
    row = _row(case, member, quick)
    t0 = time.perf_counter()
    try:
        import tisim
        from .case import load_case
        from .scene import Scene
        from .simulation import Simulation

        tisim.init(threads=threads)
        sim = Simulation(Scene(load_case(case, quick=quick, overrides=member["overrides"])).build(), folder,
                         log=lambda m: None, overwrite=True)
        summary = sim.run()
        row.update(status=summary.status, message=summary.message, time=summary.time,
                   outputs=_outputs(folder / "result.h5", summary.details))
        sim.scene.release()
    except Exception as exc:  # noqa: BLE001 - a member's failure is its row, not the sweep's end
        row.update(status="failed", message=f"{type(exc).__name__}: {exc}".splitlines()[0], outputs={})
    row["wall_s"] = time.perf_counter() - t0
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "member.json").write_text(json.dumps(row, indent=1, default=float))
    return row


def sweep(case: str, sets: dict, seeds: int = 1, out="runs/sweep", quick: bool = False,
          scheduler: str | None = None, workers: int | None = None, progress: bool = True) -> list[dict]:
    """Run every member (:func:`members`) as a Dask task: on the cluster at ``scheduler``
    (an address) or on a ``dask.distributed.LocalCluster`` of ``workers`` processes (default: one
    per core), each with Taichi on one thread.  A progress bar over the members; the rows in
    member order; summary files written (:func:`write_summary`)."""
    from dask.distributed import Client, LocalCluster, as_completed

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    todo = members(sets, seeds)
    cluster = None
    if scheduler:
        client = Client(scheduler)
    else:
        import dask

        # the members run in child processes: the workers only wait, so their statistical
        # profiler (a stack sample every 10 ms) is ~6 % of a core each for nothing
        with dask.config.set({"distributed.worker.profile.enabled": False,
                              "distributed.admin.system-monitor.interval": "5s"}):
            cluster = LocalCluster(n_workers=int(workers or os.cpu_count() or 1), threads_per_worker=1,
                                   processes=True, dashboard_address=None)
        client = Client(cluster)
    try:
        futures = {client.submit(run_member, case, m, str(out), quick, 1, pure=False, key=f"tisim-{m['name']}"): k
                   for k, m in enumerate(todo)}
        rows: list = [None] * len(todo)
        bar = None
        if progress:
            from tqdm import tqdm

            bar = tqdm(total=len(todo), unit="member", desc="sweep")
        for fut in as_completed(futures):
            k = futures[fut]
            try:
                rows[k] = fut.result()
            except Exception as exc:  # noqa: BLE001 - a worker lost: the member's row says so
                m = todo[k]
                rows[k] = dict(name=m["name"], values=m["values"], seed=m["seed"], status="failed",
                               message=f"{type(exc).__name__}: {exc}", outputs={}, reused=False, wall_s=0.0)
            if bar is not None:
                bar.update(1)
        if bar is not None:
            bar.close()
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    write_summary(rows, list(sets), out)
    return rows


def _stats(values) -> dict:
    v = np.asarray([x for x in values if x is not None and np.isfinite(x)], float)
    if v.size == 0:
        return dict(median=np.nan, q1=np.nan, q3=np.nan, n=0)
    q1, med, q3 = np.percentile(v, [25, 50, 75])
    return dict(median=float(med), q1=float(q1), q3=float(q3), n=int(v.size))


def write_summary(rows: list[dict], keys: list[str], out) -> dict:
    """OUT/summary.csv (one row per member: its values, seed, status, wall time, outputs) and
    OUT/summary.h5 (the same columns; group ``by_value/<key>``: per value of each swept key, the
    median and quartiles over the finished members of every output).  Returns the by-value table."""
    import h5py

    out = Path(out)
    names = sorted({k for r in rows for k in r.get("outputs", {})})
    header = ["member", *keys, "seed", "status", "reused", "wall_s", *names, "message"]
    with open(out / "summary.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(header)
        for r in rows:
            o = r.get("outputs", {})
            w.writerow([r["name"], *[r["values"].get(k) for k in keys], r["seed"], r["status"], r.get("reused", False),
                        f"{r.get('wall_s', 0.0):.3f}", *[o.get(n, "") for n in names], r.get("message", "")])
    table: dict = {}
    with h5py.File(out / "summary.h5", "w") as f:
        f.attrs["keys"] = json.dumps(keys)
        f["member"] = np.array([r["name"] for r in rows], dtype=h5py.string_dtype())
        f["status"] = np.array([r["status"] for r in rows], dtype=h5py.string_dtype())
        f["seed"] = np.array([r["seed"] for r in rows])
        f["wall_s"] = np.array([r.get("wall_s", 0.0) for r in rows])
        for n in names:
            f[f"outputs/{n}"] = np.array([r.get("outputs", {}).get(n, np.nan) for r in rows], float)
        for k in keys:
            vals = list(dict.fromkeys(r["values"][k] for r in rows))
            f[f"values/{k}"] = np.array([str(r["values"][k]) for r in rows], dtype=h5py.string_dtype())
            table[k] = {}
            for v in vals:
                done = [r for r in rows if r["values"][k] == v and r["status"] == "finished"]
                table[k][v] = {n: _stats([r["outputs"].get(n) for r in done]) for n in names}
                g = f.require_group(f"by_value/{k}/{v}")
                for n, s in table[k][v].items():
                    g.attrs[n] = json.dumps(s)
    return table


def plot_summary(rows: list[dict], key: str, output: str, path) -> Path:
    """``output`` against the swept ``key``: each member a dot, the median over seeds a line with
    the quartile band."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    done = [r for r in rows if r["status"] == "finished" and output in r.get("outputs", {})]
    vals = sorted({r["values"][key] for r in done})
    fig, ax = plt.subplots(figsize=(5, 3.5))
    for r in done:
        ax.plot(r["values"][key], r["outputs"][output], "o", color="0.6", ms=4)
    st = [_stats([r["outputs"][output] for r in done if r["values"][key] == v]) for v in vals]
    ax.plot(vals, [s["median"] for s in st], "-", color="C0", label="median over seeds")
    ax.fill_between(vals, [s["q1"] for s in st], [s["q3"] for s in st], color="C0", alpha=0.2, label="quartiles")
    ax.set_xlabel(key)
    ax.set_ylabel(output)
    ax.legend(fontsize=8)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _stop_when_orphaned(every: float = 1.0):
    """In a member's child process: when the worker that started it is gone (the sweep stopped
    or killed: the parent pid changes), SIGTERM this process, so the run finishes its step,
    writes its checkpoint and is marked interrupted (docs/runs.md), instead of running on
    unseen.  A daemon thread."""
    import signal
    import threading

    parent = os.getppid()

    def watch():
        while True:
            time.sleep(every)
            if os.getppid() != parent:
                os.kill(os.getpid(), signal.SIGTERM)
                return

    threading.Thread(target=watch, daemon=True, name="tisim-orphan-watch").start()


if __name__ == "__main__":  # a member's child process (run_member)
    import sys

    _stop_when_orphaned()
    _job = json.loads(sys.argv[1])
    _run_member_here(_job["case"], _job["member"], _job["out"], _job["quick"], _job["threads"])
