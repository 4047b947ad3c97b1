"""Command line: ``tisim run | calibrate | render | info | bench | cases``."""
from __future__ import annotations

import argparse
import shlex
import sys

DEFAULT_CASE = "revetment"
DEFAULT_OUT = "runs/default"


BUG_REPORT = ("this is a bug in tisim, not a problem with your input: please report it with the traceback above, "
              "the case file and the command, as an issue in the project's tracker")
EXIT_REFUSED, EXIT_RUN_STOPPED = 2, 3


def _init(args):
    import tisim

    return tisim.init(arch=args.arch, precision=args.precision, threads=args.threads)


def _positive_int(text: str) -> int:
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"got {text!r}; expected a whole number >= 1") from None
    if v < 1:
        raise argparse.ArgumentTypeError(f"got {v}; expected a whole number >= 1")
    return v


def _one_line_warnings():
    """Warnings (wave-theory validity, arch fallback) as one line each, without source lines;
    the run also keeps them in result.h5 (attribute ``warnings``)."""
    import warnings

    def show(message, category, filename, lineno, file=None, line=None):
        print(f"tisim: warning: {message}", file=sys.stderr, flush=True)

    warnings.showwarning = show


def cmd_run(args) -> int:
    from .case import load_case
    from .errors import InputError
    from .io.folders import claim_output_folder
    from .scene import Scene
    from .simulation import Simulation

    cmdline = "tisim " + " ".join(shlex.quote(a) for a in sys.argv[1:])
    if args.restart:
        if args.quick and not args.case:
            raise InputError("--quick with --restart: the checkpoint holds the case as it was run (quick or not); "
                             "name the case to continue with instead (tisim run CASE --quick --restart CHECKPOINT)")
        case = load_case(args.case, quick=args.quick) if args.case else None
        if case is not None:
            _check_quick(case, args)
        from .io.checkpoint import load_checkpoint

        load_checkpoint(args.restart)  # verified before Taichi starts (refused: one line, nothing changed)
        info = _init(args)
        sim = Simulation.restart(args.restart, args.out, case=case, command_line=cmdline, overwrite=args.overwrite)
        out = sim.out_dir
        sim.log(f"continuing {args.restart} on {info.arch}, float{info.precision}; output in {out}")
    else:
        case = load_case(args.case or DEFAULT_CASE, quick=args.quick)  # validated before anything is allocated
        _check_quick(case, args)
        out = claim_output_folder(args.out or DEFAULT_OUT, overwrite=args.overwrite)
        info = _init(args)
        sim = Simulation(Scene(case).build(), out, command_line=cmdline, overwrite=args.overwrite)
        sim.log(f"case {case.name} ({'quick' if args.quick else 'full'}) on {info.arch}, "
                f"float{info.precision}; output in {out}")
    summary = sim.run()
    print(f"result: {summary.result}")
    if summary.details:
        _report_coupled(summary.details)
    if summary.animation:
        print(f"animation: {summary.animation}")
    if summary.status == "interrupted":
        print(f"tisim: {summary.message}" + (f"; continue with: {summary.continue_command}"
                                            if summary.continue_command else ""), file=sys.stderr)
        return 128 + (summary.signal or 2)
    if summary.status == "stopped":
        print(f"tisim: {summary.message}; continue with: {summary.continue_command}", file=sys.stderr)
    return 0


def _check_quick(case, args):
    from .errors import InputError

    if args.quick and not case.has_quick:
        raise InputError(f"--quick: {case.name} has no [quick] table, so there is no short version of it; "
                         "run it without --quick, or add a [quick] table of overrides to the case file")


def _report_coupled(summary: dict):
    D = summary["diameter"]
    t = summary["timings"]
    if summary.get("mode") == "concurrent":
        print(f"{summary['periods']} wave periods together: x_e/D {summary['x_e_final'] / D:+.2f}; eroded "
              f"{summary['eroded']:.2f} m2/m, deposited {summary['deposited']:.2f} m2/m; {summary['moved']} stones moved "
              f"more than D; {summary['stones_outside_window']} outside the flume's window; largest volume error "
              f"{max(map(abs, summary['volume_errors']), default=0.0):.1e}")
        for st in summary.get("sea_steps", []):
            print(f"  after step {st['step']} (Hs = {st['hs']:g} m, {st['periods']} periods): x_e/D {st['x_e'] / D:+.2f}, "
                  f"eroded {st['eroded']:.2f} m2/m (S = {st['damage']:.1f}), deposited {st['deposited']:.2f} m2/m")
        print(f"time: packing {t['prepare']:.0f} s, flume {t['flume']:.0f} s (spin-up and coupled steps), stones "
              f"{t['stones']:.0f} s, porosity {t['porosity']:.0f} s, output {t['output']:.0f} s")
        return
    print(f"stages {summary['stages']}, DEM waves {summary['waves']}: x_e/D after stage 1 "
          f"{summary['x_e_first_stage'] / D:+.2f}, final {summary['x_e_final'] / D:+.2f}; eroded "
          f"{summary['eroded']:.2f} m2/m, deposited {summary['deposited']:.2f} m2/m; {summary['moved']} stones "
          f"moved more than D")
    print(f"time: packing {t['prepare']:.0f} s, flume {t['flume']:.0f} s, "
          f"stones {t['stones']:.0f} s, output {t['output']:.0f} s")


def cmd_calibrate(args) -> int:
    """The drive calibrated in the empty flume: run the case (once per height with --heights),
    print the drive correction's case-file lines."""
    from .case import load_case
    from .errors import InputError
    from .flume import calibration
    from .io.folders import claim_output_folder
    from .scene import Scene
    from .simulation import Simulation

    heights = None
    if args.heights:
        try:
            heights = [float(v) for v in args.heights.split(",") if v.strip()]
        except ValueError:
            raise InputError(f"--heights {args.heights!r}: give significant heights in m, comma-separated") from None
        if len(heights) < 2 or min(heights) <= 0.0 or any(b <= a for a, b in zip(heights, heights[1:])):
            raise InputError(f"--heights {args.heights}: give two or more positive, increasing heights (m)")
    gauges = [g for g in args.gauges.split(",") if g] if args.gauges else None
    runs = []   # (height or None, case, plan), all checked before anything runs
    for h in heights or [None]:
        over = {"flume": {"waves": {"height": h}}} if h is not None else None
        case = load_case(args.case, quick=args.quick, overrides=over)
        _check_quick(case, args)
        runs.append((h, case, calibration.plan(case, gauges, args.start, args.bin)))
    label = calibration.case_label(runs[0][1])
    names = [None if h is None else f"hs_{h:g}" for h, _, _ in runs]
    if len(set(names)) != len(names):
        raise InputError(f"--heights {args.heights}: two heights name the same folder ({', '.join(names)}); give "
                         "heights that differ in their first 6 digits")
    out = claim_output_folder(args.out or f"runs/calibrate_{label}", overwrite=args.overwrite)
    folders = [out if n is None else out / n for n in names]
    for folder in folders:   # every folder checked before the first run
        claim_output_folder(folder, overwrite=args.overwrite)
    info = _init(args)
    results = []
    for (h, case, p), folder in zip(runs, folders):
        sim = Simulation(Scene(case).build(), folder, overwrite=args.overwrite)
        sim.log(f"calibrating the drive of {label} ({'quick' if args.quick else 'full'}"
                f"{'' if h is None else f', Hs = {h:g} m'}) on {info.arch}: gauges {', '.join(p['gauges'])}, window "
                f"{p['window'][0]:.0f}-{p['window'][1]:.0f} s; output in {folder}")
        summary = sim.run()
        if summary.status != "finished":
            print(f"tisim: {summary.message}: no calibration from an unfinished run", file=sys.stderr)
            return 128 + (summary.signal or 2) if summary.status == "interrupted" else EXIT_RUN_STOPPED
        result = calibration.analyse(summary.result, case, p)
        calibration.write(result, folder)
        results.append(result)
        for g, r in result["gauges"].items():
            print(f"{'' if h is None else f'Hs {h:g} m: '}{g} (x = {r['x']:g} m): Hm0 {r['Hm0']:.3f} m against the "
                  f"target sea's {r['Hm0_target']:.3f} m ({r['Hm0'] / r['Hm0_target'] - 1:+.1%})")
    print(("the drive these runs call for (times their own gain); " if results[0]["previous"] else
           "the drive these runs call for; ") + "put into [flume.waves] of the case with the structure:")
    print(calibration.case_lines(results[0]) if heights is None else calibration.case_lines(results[0], heights, results))
    print(f"written: {out}/{'' if heights is None else 'hs_*/'}calibration.json")
    bad = [round(v, 3) for r in results for v in r["drive_gain"] if not 0.5 <= v <= 2.0]
    if bad:
        print(f"tisim: gains {bad} lie outside 0.5-2, which a case refuses: the grid does not carry this sea "
              "(refine it)", file=sys.stderr)
        return EXIT_RUN_STOPPED
    return 0


def cmd_info(args) -> int:
    from .io.provenance import versions

    info = _init(args)
    for k, v in versions().items():
        print(f"{k:>10}: {v}")
    print(f"{'arch':>10}: {info.arch} (asked for {info.requested_arch})")
    print(f"{'precision':>10}: float{info.precision}")
    print(f"{'device':>10}: {info.device}")
    print(f"{'why':>10}: {info.reason}")
    return 0


def cmd_render(args) -> int:
    from .render.replay import render_results

    out = render_results(args.result, args.out, every=args.every, quantity=args.color)
    print(f"frames in {out}")
    return 0


def cmd_export(args) -> int:
    from pathlib import Path

    from .io.export import export_xdmf

    result = Path(args.result)
    if not result.is_file():
        from .errors import InputError

        raise InputError(f"export: {result}: no such result file")
    prefix = Path(args.out) if args.out else result.parent / "paraview" / result.stem
    got = export_xdmf(result, prefix)
    for f in got["files"]:
        print(f)
    parts = [f"{got[k]} {k.split('_')[0]} times" for k in ("flume_times", "stone_times") if k in got]
    print(f"exported {', '.join(parts)}: open the .xdmf files in ParaView (XDMF reader; keep the .h5 beside them)")
    return 0


def cmd_sweep(args) -> int:
    from .case import load_case
    from .errors import InputError
    from .sweep import members, parse_set, plot_summary, sweep

    try:
        import distributed  # noqa: F401
    except ImportError:
        raise InputError("tisim sweep runs its members on dask.distributed: pip install 'tisim[sweep]'") from None
    sets = dict(parse_set(item) for item in args.set)
    for m in members(sets, args.seeds):  # every member's case validated before anything runs
        load_case(args.case, quick=args.quick, overrides=m["overrides"])
    rows = sweep(args.case, sets, seeds=args.seeds, out=args.out, quick=args.quick, scheduler=args.scheduler,
                 workers=args.workers, progress=True)
    done = sum(r["status"] == "finished" for r in rows)
    reused = sum(bool(r.get("reused")) for r in rows)
    print(f"{len(rows)} members: {done} finished ({reused} reused), {len(rows) - done} not; "
          f"summary: {args.out}/summary.csv, summary.h5")
    for r in rows:
        if r["status"] != "finished":
            print(f"  {r['name']}: {r['status']}: {r.get('message', '')}")
    outputs = sorted({k for r in rows for k in r.get("outputs", {})})
    want = args.plot or ("x_e_final_D" if "x_e_final_D" in outputs else (outputs[0] if outputs else None))
    if sets and want:
        print(f"figure: {plot_summary(rows, next(iter(sets)), want, f'{args.out}/sweep.png')}")
    return 0 if done == len(rows) else EXIT_RUN_STOPPED


def cmd_cases(args) -> int:
    from .case import load_case, packaged_scenes

    for name in packaged_scenes():
        c = load_case(name)
        print(f"{name:24s} {c.options.run.description}")
    return 0


def case_reference() -> str:
    """Every case-file key with its default, unit and meaning (docs/case_files.md)."""
    from .case import CaseOptions
    from .options import describe

    head = ("# Case-file reference\n\nGenerated by `tisim options` from the option declarations "
            "(tisim/options.py, tisim/dem/options.py); do not edit by hand.\n"
            "Each line: key = default [unit] (bounds, choices or length)  meaning.  Sections marked (optional) are absent unless declared;\n"
            "a case builds only the models it declares.  `[[stones.walls]]` and `[[stones.settle.temporary_walls]]`\n"
            "are arrays of tables with the keys of [stones.walls] shown once.\n\n```\n")
    return head + "\n".join(describe(CaseOptions)) + "\n```\n"


def cmd_options(args) -> int:
    print(case_reference(), end="")
    return 0


def cmd_bench(args) -> int:
    from .bench import dem_throughput

    _init(args)
    for n in args.n:
        r = dem_throughput(n, steps=args.steps, repeats=args.repeats)
        print(f"N = {n:6d}: {r['median']:.3e} stone-steps/s (median of {args.repeats}; "
              f"{r['ms_per_step']:.3f} ms/step, {r['threads']} threads)")
    return 0


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="tisim", description=__doc__)
    p.add_argument("--arch", default="cpu", choices=("cpu", "gpu", "cuda", "vulkan"))
    p.add_argument("--precision", default="64", choices=("64", "32"))
    p.add_argument("--threads", type=_positive_int, default=None, help="CPU threads (default: all)")
    p.add_argument("--log-level", default="INFO", choices=("DEBUG", "INFO", "WARNING", "ERROR"),
                   help="lines of the 'tisim' logger shown on stderr (default INFO; a run keeps every line "
                        "in its result's /log either way)")
    sub = p.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run", help="run a case (default: the built-in default case)")
    r.add_argument("case", nargs="?", help=f"case file or packaged scene name (default: {DEFAULT_CASE}); with "
                   "--restart: the case to continue with (its model sections must be the checkpoint's)")
    r.add_argument("--out", default=None, help=f"output folder (result.h5, frames, animation; default {DEFAULT_OUT}, "
                   "or the checkpoint's folder with --restart)")
    r.add_argument("--quick", action="store_true", help="apply the case's [quick] overrides (a short run)")
    r.add_argument("--restart", metavar="CHECKPOINT", help="continue from a checkpoint.h5")
    r.add_argument("--overwrite", action="store_true", help="replace the result already in --out")
    k = sub.add_parser("calibrate", help="calibrate an irregular sea's drive in the empty flume (the laboratory's "
                       "wave calibration): run the case, print flume.waves.drive_f and drive_gain")
    for q in (r, k):
        q.add_argument("--arch", default=argparse.SUPPRESS, choices=("cpu", "gpu", "cuda", "vulkan"))
        q.add_argument("--precision", default=argparse.SUPPRESS, choices=("64", "32"))
        q.add_argument("--threads", type=_positive_int, default=argparse.SUPPRESS, help="CPU threads")
    r.set_defaults(func=cmd_run)
    k.add_argument("case", help="a flume-only case with an irregular sea and its gauges (no structure)")
    k.add_argument("--gauges", default="", help="probe names to pool, comma-separated (default: every probe)")
    k.add_argument("--start", type=float, default=None, help="analysis start [s] (default: the ramp and the slowest "
                   "component's travel to the farthest gauge)")
    k.add_argument("--heights", default="", help="significant heights [m], comma-separated: one run per height and a "
                   "table (drive_heights, drive_gains) for a stepped sea (default: the case's height, one row)")
    k.add_argument("--bin", type=float, default=0.025, help="width of the correction's frequency bins [Hz] (default 0.025)")
    k.add_argument("--out", default=None, help="output folder (default runs/calibrate_CASE)")
    k.add_argument("--quick", action="store_true", help="apply the case's [quick] overrides")
    k.add_argument("--overwrite", action="store_true", help="replace the result already in --out")
    k.set_defaults(func=cmd_calibrate)
    i = sub.add_parser("info", help="versions, arch and device")
    i.set_defaults(func=cmd_info)
    d = sub.add_parser("render", help="frames and animation again from a result.h5")
    d.add_argument("result")
    d.add_argument("--out", default=None, help="folder (default: beside the result)")
    d.add_argument("--every", type=_positive_int, default=1, help="use every k-th snapshot")
    d.add_argument("--color", default=None, help="colour quantity (default: the case's)")
    d.set_defaults(func=cmd_render)
    e = sub.add_parser("export", help="a result's flume fields and stones as XDMF + HDF5 for ParaView")
    e.add_argument("result")
    e.add_argument("--format", default="xdmf", choices=("xdmf",), help="XDMF 3 with HDF5 heavy data (the one built)")
    e.add_argument("--out", default=None, help="file prefix: PREFIX.h5, PREFIX_flume.xdmf, PREFIX_stones.xdmf "
                   "(default: paraview/result beside the result)")
    e.set_defaults(func=cmd_export)
    w = sub.add_parser("sweep", help="a case over option values and seeds, each member a run, on Dask")
    w.add_argument("case", help="case file or packaged scene name")
    w.add_argument("--set", action="append", default=[], metavar="KEY=V1,V2,...",
                   help="an option and its values (repeatable: every combination is a member)")
    w.add_argument("--seeds", type=_positive_int, default=1, help="seeds 1..N per combination (run.seed)")
    w.add_argument("--out", required=True, help="folder: one sub-folder per member, summary.csv/.h5, sweep.png")
    w.add_argument("--quick", action="store_true", help="the case's [quick] overrides")
    w.add_argument("--scheduler", default=None, help="address of a running Dask scheduler (default: a LocalCluster)")
    w.add_argument("--workers", type=_positive_int, default=None, help="LocalCluster workers (default: one per core)")
    w.add_argument("--plot", default=None, help="output to plot against the first swept option")
    w.set_defaults(func=cmd_sweep)
    c = sub.add_parser("cases", help="list the packaged case files")
    c.set_defaults(func=cmd_cases)
    o = sub.add_parser("options", help="print the case-file reference (every key, default, unit, bounds)")
    o.set_defaults(func=cmd_options)
    b = sub.add_parser("bench", help="quick stone-model throughput (full benchmarks: benchmarks/)")
    b.add_argument("--n", type=_positive_int, nargs="+", default=[2000, 5000])
    b.add_argument("--steps", type=_positive_int, default=500)
    b.add_argument("--repeats", type=_positive_int, default=3)
    b.set_defaults(func=cmd_bench)
    return p


def main(argv=None) -> int:
    """Exit status: 0 done (also a run stopped by max_steps or wall_limit), 2 refused input
    (one line on stderr, nothing in the output folder changed), 3 a run stopped by a guard,
    128 + signal number when interrupted (130 SIGINT, 143 SIGTERM), 1 an internal error."""
    from .errors import InputError
    from .simulation import SimulationError

    args = _parser().parse_args(argv)
    from .simulation import configure_logging

    configure_logging(args.log_level)
    _one_line_warnings()
    try:
        return args.func(args)
    except InputError as exc:
        print(f"tisim: {exc}", file=sys.stderr)
        return EXIT_REFUSED
    except SimulationError as exc:
        print(f"tisim: run stopped: {exc}", file=sys.stderr)
        return EXIT_RUN_STOPPED
    except KeyboardInterrupt:
        print("tisim: interrupted", file=sys.stderr)
        return 130
    except Exception:  # noqa: BLE001 - an internal error: its traceback, and a request for a report
        import traceback

        traceback.print_exc()
        print(f"tisim: {BUG_REPORT}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
