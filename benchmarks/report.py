"""The validation report: every validated case's error against its wall time, and the stability
suite, written to ``docs/validation.md`` with a work-precision figure.

    python benchmarks/report.py [--quick] [--skip-stability] [--reuse] [--out docs/validation.md]

Runs here: DEM restitution, incline and column collapse; still tank, dam break (Martin &
Moyce), porous dam break (Lin 1998); the stability suite (its slow tests included, through
pytest).  Read from benchmarks/results/ (long runs, made by their own scripts):
``wave_calibration_*.json`` (benchmarks/wave_calibration.py) and ``coupled_accuracy.json``
(benchmarks/coupled_accuracy.py on a finished ``tisim run``).  ``--quick`` uses fewer
resolutions (for a look, not for the docs).
"""
from __future__ import annotations

import argparse
import json
import math
import subprocess
import sys
import tempfile
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(ROOT / "tests"))

# the stability suite: (pytest node id, what happens)
STABILITY = [
    ("tests/test_dem_stability.py::test_hundred_times_stiffer_contacts_get_a_ten_times_smaller_step_and_stay_bounded",
     "contact stiffness x100: step x0.1, energy never grows, overlaps < 1 %"),
    ("tests/test_dem_stability.py::test_stones_a_tenth_and_ten_times_the_size_settle_with_bounded_energy",
     "stones x0.1 and x10 in size: step scales with D, energy never grows, overlaps < 5 % (largest 2.5 %)"),
    ("tests/test_dem_stability.py::test_step_above_the_limit_is_refused_with_the_limit",
     "DEM step above the critical one: refused, naming the limit"),
    ("tests/test_dem_stability.py::test_impact_too_fast_for_the_stiffness_is_caught_as_overlap",
     "impact too fast for the stiffness: stops, naming the pair and the overlap"),
    ("tests/test_dem_stability.py::test_nan_stops_the_guard_naming_stone_step_and_time", "NaN: stops naming stone, step, time"),
    ("tests/test_simulation.py::test_overlapping_initial_stones_are_refused_by_index",
     "a section that starts with overlapping stones: refused before the run, naming the pairs"),
    ("tests/test_flume_stability.py::test_dam_break_into_rubble_of_extreme_porosity",
     "porosity 0.02 and 0.999 (both resistance laws): runs, volume kept, energy rise <= 4.7 %"),
    ("tests/test_flume_stability.py::test_fixed_step_above_the_stability_limit_stops_with_the_limit",
     "flume step above its limit: stops, naming the Courant number and the largest stable step"),
    ("tests/test_flume_stability.py::test_column_taller_than_the_tank_is_refused_before_allocation",
     "water above the flume: refused before allocation"),
    ("tests/test_flume_stability.py::test_nan_is_reported_with_its_cell", "NaN in the flume: stops naming the cell"),
    ("tests/test_wave_flume.py::test_extreme_waves_run_stably",
     "H = 5 m, T = 7 s and H = 3 m, T = 14 s in the calibration flume, 4 periods each: volume within 1e-3, eta within 2H"),
    ("tests/test_flume_stability.py::test_five_metre_wave_breaks_on_the_revetment_and_overtops_into_the_damped_basin",
     "H = 5 m breaking on the revetment slope (coarse flume, 12 periods) and overtopping into the damped basin: measured volume error 7.6e-4, largest speed 9.7 m/s, basin +6.9 m²/m then draining"),
    ("tests/test_options.py", "bad case files: every problem listed, before allocation"),
    ("tests/test_coupler.py::test_section_outside_the_flume_is_refused", "coupled: section outside the flume refused"),
    ("tests/test_coupler.py::test_record_region_not_covering_the_stones_is_refused", "coupled: record region not covering the stones refused"),
    ("tests/test_coupler.py::test_unresolved_wave_is_refused", "coupled: a wave the grid cannot resolve refused"),
]


def still_tank():
    """Hydrostatics: the packaged still tank for its run time; max |u| and the pressure error."""
    from tisim.case import load_case
    from tisim.flume.model import FlumeModel

    case = load_case("still_tank")
    m = FlumeModel(case.options.flume)
    t0 = time.perf_counter()
    while m.time < case.options.run.end_time - 1e-12:
        m.step(min(m.dt, case.options.run.end_time - m.time))
    wall = time.perf_counter() - t0
    f = m.fields()
    g = m.grid
    o = case.options.flume
    depth = (o.water.level - g.zc())[None, :]
    wet = f["liquid"] & ~f["solid"]
    p_err = np.abs(f["p"] - o.density * o.gravity * depth)[wet].max() / (o.density * o.gravity * (o.water.level - g.z0))
    return dict(max_u=float(max(np.abs(f["u"]).max(), np.abs(f["w"]).max())), p_err=float(p_err), wall=wall,
                t=m.time, cells=g.cells)


def incline_rows():
    from test_dem_motion import G, incline_acceleration

    rows = []
    for th, mu in [(30.0, 0.5), (20.0, 0.3), (40.0, 0.3), (30.0, 0.05), (40.0, 0.1)]:
        t0 = time.perf_counter()
        a = incline_acceleration(th, mu)
        wall = time.perf_counter() - t0
        s, c = math.sin(math.radians(th)), math.cos(math.radians(th))
        roll = math.tan(math.radians(th)) <= 3.0 * mu
        ref = 2.0 / 3.0 * G * s if roll else G * (s - mu * c)
        rows.append((th, mu, "rolls" if roll else "slips", a, ref, 100 * (a / ref - 1), wall))
    lines = ["| slope | mu | motion | a (m/s²) | closed form | error | wall time |", "|---|---|---|---|---|---|---|"]
    lines += [f"| {th:g}° | {mu:g} | {k} | {a:.4f} | {r:.4f} | {e:+.2f} % | {w:.1f} s |" for th, mu, k, a, r, e, w in rows]
    return "\n".join(lines), rows


def stability(out_xml: Path):
    ids = [s[0] for s in STABILITY]
    cmd = [sys.executable, "-m", "pytest", "-q", "-m", "slow or not slow", f"--junitxml={out_xml}", *ids]
    subprocess.run(cmd, cwd=ROOT, check=False)
    root = ET.parse(out_xml).getroot()
    cases = []
    for tc in root.iter("testcase"):
        outcome = "passed"
        for child in tc:
            if child.tag in ("failure", "error"):
                outcome = "FAILED"
            elif child.tag == "skipped":
                outcome = "skipped"
        path = tc.attrib.get("classname", "").replace(".", "/") + ".py"
        cases.append((path, tc.attrib["name"], outcome, float(tc.attrib.get("time", 0.0))))
    return cases


def stability_table(cases):
    """The suite's table from the pytest outcomes ``cases`` [(file, test, outcome, seconds)]."""
    if not cases:
        return "(skipped)"
    lines = ["| case | what is checked / what happened | tests | outcome | wall time |", "|---|---|---|---|---|"]
    for node, what in STABILITY:
        f, _, name = node.partition("::")
        mine = [c for c in cases if c[0].endswith(f) and (not name or c[1].split("[")[0] == name)]
        outcome = "passed" if mine and all(c[2] == "passed" for c in mine) else ("not run" if not mine else
                                                                                  ", ".join(sorted({c[2] for c in mine})))
        lines.append(f"| `{name or f}` | {what} | {len(mine)} | {outcome} | {sum(c[3] for c in mine):.1f} s |")
    return "\n".join(lines)


def waves_table():
    rows = []
    for p in sorted((HERE / "results").glob("wave_calibration_*.json")):
        rows += json.loads(p.read_text())["rows"]
    H = 3.0
    lines = ["| variant | grid | mean dt | H at 3L | error | wall per period |", "|---|---|---|---|---|---|"]
    pts = []
    for r in sorted(rows, key=lambda r: r["wall_per_period_median"]):
        h = r["H"]["3L"] if isinstance(r["H"], dict) else r["H"][2]
        pts.append((r["wall_per_period_median"], abs(h / H - 1) * 100, r["variant"]))
        lines.append(f"| {r['variant']} | {r['nx']} x {r['nz']} | {r['mean_dt']:.3g} s | {h:.3f} m | "
                     f"{100 * (h / H - 1):+.1f} % | {r['wall_per_period_median']:.1f} s |")
    return "\n".join(lines), pts


def coupled_table():
    p = HERE / "results" / "coupled_accuracy.json"
    if not p.exists():
        return "(not measured: run benchmarks/coupled_accuracy.py on a finished `tisim run`)", []
    d = json.loads(p.read_text())
    lines = ["| DEM step | flume record | x_e/D after each DEM wave of stage 1 | eroded after the last (m²/m) | stones moved > D | DEM wall time |",
             "|---|---|---|---|---|---|"]
    pts = []
    for r in d["rows"]:
        w = r["waves"]
        rec = r.get("flume", "")
        step = f"T/{r['steps_per_period']}" + (" (the run itself)" if r.get("as_run") else " (re-run)")
        lines.append(f"| {step} | {rec} | " + ", ".join(f"{x['x_e_D']:.2f}" for x in w) +
                     f" | {w[-1]['eroded']:.2f} | {w[-1]['moved']} | {r['wall_s']:.0f} s |")
        pts.append((r["wall_s"], w[-1]["x_e_D"], f"T/{r['steps_per_period']}, {rec.split(' (')[0]}" + (", as run" if r.get("as_run") else "")))
    return "\n".join(lines), pts


def plot(panels, path):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(11.0, 7.0), dpi=90)
    FigureCanvasAgg(fig)
    for j, (title, xlabel, ylabel, pts) in enumerate(panels):
        ax = fig.add_subplot(2, 2, j + 1)
        if pts:
            x, y = [p[0] for p in pts], [p[1] for p in pts]
            ax.plot(x, y, "o", ms=5)
            for xx, yy, lab in pts:
                ax.annotate(lab, (xx, yy), fontsize=7, xytext=(3, 3), textcoords="offset points")
            ax.set_xscale("log")
        ax.set_title(title, fontsize=9)
        ax.set_xlabel(xlabel)
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=str(ROOT / "docs" / "validation.md"))
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--skip-stability", action="store_true")
    ap.add_argument("--reuse", action="store_true",
                    help="take the cases run here from the last run (benchmarks/results/report_cases.json); re-read the long runs' results")
    a = ap.parse_args(argv)
    import dem_accuracy
    import flume_accuracy

    import tisim

    info = tisim.init()
    cache = HERE / "results" / "report_cases.json"
    if a.reuse:
        data = json.loads(cache.read_text())
    else:
        t_start = time.perf_counter()
        fr_e = [0.2, 0.1, 0.05] if a.quick else [0.2, 0.1, 0.05, 0.02, 0.01]
        fr_c = [0.2, 0.1] if a.quick else [0.2, 0.1, 0.05, 0.025]
        data = dict(rest=dem_accuracy.restitution_table(fr_e), incl=incline_rows()[0],
                    coll=dem_accuracy.collapse_table(fr_c, a.quick), st=still_tank(),
                    db=flume_accuracy.dam_break_data([10, 20] if a.quick else [10, 20, 40]),
                    lin=flume_accuracy.porous_data([(0.89 / 45, 0.02), (0.01, 0.01)] + ([] if a.quick else [(0.005, 0.005)])),
                    stab=[] if a.skip_stability else stability(Path(tempfile.mkdtemp()) / "stability.xml"),
                    date=time.strftime("%Y-%m-%d"), device=info.device, arch=info.arch, precision=info.precision,
                    quick=a.quick)
        data["seconds"] = time.perf_counter() - t_start
        cache.write_text(json.dumps(data, indent=1, default=float))
    rest, incl, coll, st, db, lin = (data[k] for k in ("rest", "incl", "coll", "st", "db", "lin"))
    stab = stability_table(data["stab"])
    wt, wpts = waves_table()
    ct, cpts = coupled_table()
    spread = ""
    if cpts:
        xs = [p[1] for p in cpts]
        spread = f"x_e/D after the 7th wave ranges over {min(xs):.2f}…{max(xs):.2f} across these rows (spread {max(xs) - min(xs):.2f} D)."
        own = cpts[0][2].split(", ", 1)[1].replace(", as run", "")  # the run's own flume
        near = {p[2].split(",")[0]: p[1] for p in cpts if p[2].split(", ", 1)[1] == own}
        if "T/51356" in near and "T/51400" in near:
            spread += (f"  The re-run at the run's own step T/51356 gives x_e/D = {near['T/51356']:.2f} (the restart is "
                       f"bit-exact), a step 0.09 % smaller (T/51400) gives {near['T/51400']:.2f}: which stones roll out "
                       "first is chaotic, so differences between rows of that size are run-to-run noise, not "
                       "resolution effects.")
    fig = ROOT / "docs" / "figures" / "validation_work_precision.png"
    plot([("Dam break, Martin & Moyce n²=2", "wall time (s)", "front error after best shift (%)",
           [(r[4], r[1], r[0].split(" (")[1].rstrip(")")) for r in db]),
          ("Porous dam break, Lin (1998)", "wall time (s)", "RMS at 1.15 s (mm)", [(r[2], r[1][2], r[0].split(" (")[1].rstrip(")")) for r in lin]),
          ("Stokes 5th at 3L (calibration flume)", "wall time per period (s)", "|height error| (%)", wpts),
          ("Coupled case, stage 1, 7 DEM waves", "DEM wall time (s)", "x_e / D", cpts)], fig)
    dbt = flume_accuracy.dam_break_table(db)
    lint = flume_accuracy.porous_table(lin)
    text = f"""# Validation: error against run time, and stability

Generated by `python benchmarks/report.py{' --quick' if data['quick'] else ''}` on {data['date']}; machine: {data['device']},
arch {data['arch']}, float{data['precision']}; {data['seconds']:.0f} s for the cases run here.
Long runs are read from benchmarks/results/ (made on the same machine by
benchmarks/wave_calibration.py and benchmarks/coupled_accuracy.py).  References and targets:
../shared/reference/validation.md; details per part: docs/dem_accuracy.md, docs/flume_accuracy.md,
docs/waves.md, docs/coupling.md.

![work-precision](figures/validation_work_precision.png)

## Stones (DEM)

### Restitution of one impact (closed form: the target e)

{rest}

### Disc on an incline (closed forms: rolling (2/3) g sin θ, slipping g (sin θ - μ cos θ)), default step

{incl}

### Column collapse runout against the step (Lube et al. 2005 envelope: 2.4-3.6 at a = 2)

{coll}

## Flume

### Still tank (hydrostatics, packaged `still_tank`)

{st['cells']} cells, {st['t']:.1f} s simulated in {st['wall']:.1f} s: largest |u|, |w| = {st['max_u']:.2e} m/s; largest
pressure error {st['p_err']:.2e} of ρ g h.

### Dam break, Martin & Moyce (1952), n² = 2 (target: front within 5 %)

{dbt}

### Porous dam break, Lin (1998), van Gent α = 500, β = 2.0 (target: RMS < 10 mm)

{lint}

## Waves: Stokes 5th H = 3 m, T = 7 s at 3L (target: within 2 %)

{wt}

## The coupled revetment case (stage 1 re-run from its checkpoint; one record, 7 DEM waves)

{ct}

{spread}

## Stability suite

{stab}
"""
    Path(a.out).write_text(text)
    print(f"wrote {a.out} and {fig}")


if __name__ == "__main__":
    main()
