"""The paper's coupled case over packing seeds: x_e, areas and the erosion type as median and
spread (the run-to-run chaos that a single run hides), written to docs/coupling_seeds.md.

    python benchmarks/coupled_seeds.py [--quick] [--seeds 1 2 3 4] [--jobs 2] [--threads 1]
    python benchmarks/coupled_seeds.py --render        # the doc again from the stored JSON
    python benchmarks/coupled_seeds.py --quick --set stones.integration.dt_fraction=0.1 --tag dt0.1

``--set KEY=VALUE`` (repeatable) overrides a case option for every seed; ``--tag`` names the
variant's result file (coupled_seeds_{quick,full}_TAG.json; its own section in the doc).

Each seed is a whole `tisim run` of `revetment` with `run.seed` set (its own packing), in its
own process.  Results: benchmarks/results/coupled_seeds_{quick,full}.json; the doc holds one
section per stored file.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent


def result_path(quick: bool, tag: str = "") -> Path:
    return HERE / "results" / f"coupled_seeds_{'quick' if quick else 'full'}{'_' + tag if tag else ''}.json"


def parse_sets(items) -> dict:
    """``["a.b.c=0.2", ...]`` -> nested overrides {"a": {"b": {"c": 0.2}}} (values parsed as TOML;
    one value per key: a variant, not a sweep)."""
    from tisim.case import _merge
    from tisim.sweep import nested, parse_set

    out: dict = {}
    for item in items or []:
        key, values = parse_set(item)
        if len(values) != 1:
            raise SystemExit(f"--set {item!r}: one value per key here (tisim sweep takes several)")
        out = _merge(out, nested(key, values[0]))
    return out


def section(d: dict) -> str:
    from tisim.coupling.ensemble import SWL_BAND, TOE_BAND, spread

    rows = d["rows"]
    n_st = max(r["stages"] for r in rows)
    head = ("| seed | " + " | ".join(f"x_e/D stage {k}" for k in range(1, n_st + 1)) +
            " | eroded / deposited (m²/m) | balance | moved > D | SWL band | toe band | volume error (worst) | wall time |")
    lines = [head, "|" + "---|" * (n_st + 8)]
    for r in rows:
        xs = [f"{v:+.2f}" for v in r["x_e_D"]] + [""] * (n_st - len(r["x_e_D"]))
        bal = (r["deposited"][-1] - r["eroded"][-1]) / max(r["eroded"][-1], 1e-9)
        lines.append(f"| {r['seed']} | " + " | ".join(xs) + f" | {r['eroded'][-1]:.2f} / {r['deposited'][-1]:.2f} | "
                     f"{100 * bal:+.0f} % | {r['moved'][-1]} | {r['swl_band']:+.2f} m | {r['toe_band']:+.2f} m | "
                     f"{max(abs(v) for v in r['volume_errors']):.1e} | {r['wall_s']:.0f} s |")

    def stat_line(name, vals, fmt="{:+.2f}"):
        s = spread(vals)
        return (f"| {name} | {fmt.format(s['median'])} | {fmt.format(s['q1'])} … {fmt.format(s['q3'])} | "
                f"{fmt.format(s['min'])} … {fmt.format(s['max'])} |")

    stats = ["| over the seeds | median | quartiles | range |", "|---|---|---|---|",
             stat_line("x_e/D after stage 1 (one pass)", [r["x_e_D"][0] for r in rows]),
             stat_line("x_e/D at the end (iterated)", [r["x_e_D"][-1] for r in rows]),
             stat_line("x_e/D end - stage 1", [r["x_e_D"][-1] - r["x_e_D"][0] for r in rows]),
             stat_line("eroded area at the end (m²/m)", [r["eroded"][-1] for r in rows], "{:.2f}"),
             stat_line("eroded at the end - after stage 1 (m²/m)", [r["eroded"][-1] - r["eroded"][0] for r in rows]),
             stat_line("(deposited - eroded) / eroded", [(r["deposited"][-1] - r["eroded"][-1]) / r["eroded"][-1]
                                                         for r in rows]),
             stat_line(f"mean change over x = {SWL_BAND[0]:g}…{SWL_BAND[1]:g} m (m)", [r["swl_band"] for r in rows]),
             stat_line(f"mean change over x = {TOE_BAND[0]:g}…{TOE_BAND[1]:g} m (m)", [r["toe_band"] for r in rows])]
    iterated = sum(r["x_e_D"][-1] > r["x_e_D"][0] for r in rows)
    s_type = sum(r["swl_band"] < 0 < r["toe_band"] for r in rows)
    mode = "quick (`--quick`: coarse flume, fewer waves and stages)" if d["quick"] else "full (the default case)"
    if d.get("sets"):
        mode += ", with " + ", ".join(f"`{k}`" for k in d["sets"])
    start = d.get("flume_start", "from rest (before the hot start became the default, 2026-12-15)")
    return (f"### {mode}: {len(rows)} seeds, {d['date']}\n\n"
            f"Machine: {d['device']}, float{d['precision']}, {d['jobs']} runs at a time with {d['threads']} "
            f"thread(s) each; {d['seconds']:.0f} s in all.  Stage 1's flume: {start}.\n\n" + "\n".join(lines) + "\n\n" + "\n".join(stats) +
            f"\n\nIterated x_e larger than after one pass in {iterated} of {len(rows)} seeds; erosion at SWL with "
            f"deposition at the toe (S-shaped) in {s_type} of {len(rows)}.\n")


def render(out: Path):
    parts = []
    for quick in (False, True):
        base = result_path(quick)
        for p in [base] + sorted(base.parent.glob(base.stem + "_*.json")):
            if p.exists():
                parts.append(section(json.loads(p.read_text())))
    text = ("# The coupled case over packing seeds\n\n"
            "Generated by `python benchmarks/coupled_seeds.py` (one section per stored run of it); every number "
            "below comes from the runs in benchmarks/results/coupled_seeds_*.json.  Each seed is the whole "
            "`revetment` case with its own packing (`run.seed`).  x_e > 0 is recession; areas from the initial "
            "section; the bands are the mean profile change over the stated section x (erosion at and above SWL is "
            "< 0 over the SWL band, deposition from the toe to below SWL > 0 over the toe band).  What a "
            "single run says about x_e is one draw of the spread below (docs/coupling.md).\n\n" + "\n".join(parts))
    out.write_text(text)
    print(f"wrote {out}")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3, 4])
    ap.add_argument("--jobs", type=int, default=2, help="runs at a time (default 2)")
    ap.add_argument("--threads", type=int, default=1, help="Taichi CPU threads per run (default 1)")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="a case option for every seed (repeatable), e.g. stones.integration.dt_fraction=0.2")
    ap.add_argument("--tag", default="", help="name of this variant's result file (needed with --set)")
    ap.add_argument("--render", action="store_true", help="only write the doc from the stored results")
    ap.add_argument("--doc", default=str(ROOT / "docs" / "coupling_seeds.md"))
    a = ap.parse_args(argv)
    sys.path.insert(0, str(ROOT))
    if a.set and not a.tag:
        raise SystemExit("--set needs --tag (the variant's results go beside the case's, not over them)")
    overrides = parse_sets(a.set)
    if not a.render:
        import tisim
        from tisim.coupling.ensemble import seed_ensemble

        info = tisim.init(threads=a.threads)
        t0 = time.perf_counter()
        rows = seed_ensemble("revetment", a.seeds, quick=a.quick, jobs=a.jobs, threads=a.threads,
                             overrides=overrides or None, log=lambda m: print(m, flush=True))
        from tisim.case import load_case

        hot = load_case("revetment", quick=a.quick, overrides=overrides or None).options.coupling.steady.hot_start
        d = dict(quick=a.quick, date=time.strftime("%Y-%m-%d"), device=info.device, precision=info.precision,
                 jobs=a.jobs, threads=a.threads, seconds=time.perf_counter() - t0, rows=rows, sets=a.set,
                 flume_start="hot start (coupling.steady.hot_start)" if hot else "from rest")
        result_path(a.quick, a.tag).write_text(json.dumps(d, indent=1))
    render(Path(a.doc))


if __name__ == "__main__":
    main()
