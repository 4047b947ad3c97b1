"""The calibration flume (issue 4): wave height at 1L, 2L, 3L against run time, wall time per wave period.

Each variant runs the shipped ``wave_calibration`` case (depth 22.1 m, Stokes 5th H = 3 m,
T = 7 s, definition 2) with its grid and time step; the zero-crossing height at each gauge is
the mean over the analysis window.  Wall time per wave period is timed period by period after
the compile (the first step) and reported as the median over the periods after the 2-period
ramp (each period is one repeat).  ``--long`` adds the 25-period run of the case as shipped
with the issue's calibration figures (period, mean-level drift, reflection).

    python benchmarks/wave_calibration.py [--variants auto,small_step,clip_only,conservative,advective_u,coarse,upwind_vof,fixed,fine_x,
                                           fixed_0.01,fixed_0.01_clip_only]
                                          [--long [--long-small] [--long-ab2]] [--out benchmarks/results/wave_calibration.json]
    python benchmarks/wave_calibration.py --report A.json [B.json ...]   # table + plot from results
"""
from __future__ import annotations

import argparse
import json
import platform
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
T = 7.0
GAUGES = ("1L", "2L", "3L", "3L+0.125L", "3L+0.25L")
# the wave front reaches 3L (221 m) at about 50 s (c_g = 6.2 m/s after the 14 s ramp); the
# leading waves of the train are higher, so the window at all gauges is periods 10-14
WINDOW = (70.0, 98.0)
# the flume's defaults, as the calibration case ships (flux Courant 0.4, dt <= 0.1 s, CG to 1e-7,
# the VOF redistribution), and the earlier default step (Courant 0.2, dt <= 0.05 s, CG to 1e-9)
GENERIC = {"time": {"safety": 0.4, "dt_max": 0.1}, "solver": {"tolerance": 1e-7}}
SMALL_STEP = {"time": {"safety": 0.2, "dt_max": 0.05}, "solver": {"tolerance": 1e-9}}
VARIANTS = {
    # name: (flume overrides, end time [s], analysis window at the gauges [s])
    "auto": ({"dx": 1.0, "dz": 0.25, **GENERIC}, 98.0, WINDOW),
    "small_step": ({"dx": 1.0, "dz": 0.25, **SMALL_STEP}, 98.0, WINDOW),
    # the shipped step at Courant 0.2 (the steep-crest runaway at 0.4: docs/waves.md)
    "safety_0.2": ({"dx": 1.0, "dz": 0.25, "time": {"safety": 0.2, "dt_max": 0.1}, "solver": {"tolerance": 1e-7}}, 98.0,
                   WINDOW),
    "clip_only": ({"dx": 1.0, "dz": 0.25, **GENERIC, "vof_redistribute": False}, 98.0, WINDOW),
    # the surface momentum in the flux form (before 2026-12-20: it ran away on steep crests) and
    # with the advective form on the u-faces only (docs/waves.md)
    "conservative": ({"dx": 1.0, "dz": 0.25, **GENERIC, "surface_momentum": "conservative"}, 98.0, WINDOW),
    "advective_u": ({"dx": 1.0, "dz": 0.25, **GENERIC, "surface_momentum": "advective_u"}, 98.0, WINDOW),
    "fixed": ({"dx": 1.0, "dz": 0.25, "time": {"dt": T / 2500}, "solver": {"tolerance": 1e-9}}, 98.0, WINDOW),
    "coarse": ({"dx": 2.0, "dz": 0.5, **GENERIC}, 98.0, WINDOW),
    "fine_x": ({"dx": 0.5, "dz": 0.25, **GENERIC}, 98.0, WINDOW),
    "upwind_vof": ({"dx": 1.0, "dz": 0.25, "vof_parallel_flux": "upwind", **GENERIC}, 98.0, WINDOW),
    # half the momentum advection's upwind blend (the irregular sea's loss scales with it: docs/waves.md)
    "blend_0.1": ({"dx": 1.0, "dz": 0.25, **GENERIC, "advection_blend": 0.1}, 98.0, WINDOW),
    # the momentum advection in time by second-order Adams-Bashforth (momentum_time, docs/flume.md):
    # its default blend 0.02, other blends, half the step, half the cell width
    "ab2": ({"dx": 1.0, "dz": 0.25, **GENERIC, "momentum_time": "adams_bashforth"}, 98.0, WINDOW),
    "ab2_blend_0.05": ({"dx": 1.0, "dz": 0.25, **GENERIC, "momentum_time": "adams_bashforth", "advection_blend": 0.05},
                       98.0, WINDOW),
    "ab2_blend_0.2": ({"dx": 1.0, "dz": 0.25, **GENERIC, "momentum_time": "adams_bashforth", "advection_blend": 0.2},
                      98.0, WINDOW),
    "ab2_safety_0.2": ({"dx": 1.0, "dz": 0.25, "time": {"safety": 0.2, "dt_max": 0.1}, "solver": {"tolerance": 1e-7},
                        "momentum_time": "adams_bashforth"}, 98.0, WINDOW),
    "ab2_fine_x": ({"dx": 0.5, "dz": 0.25, **GENERIC, "momentum_time": "adams_bashforth"}, 98.0, WINDOW),
    # the VOF's surface flux without the limiter that flattens crests each step (docs/waves.md)
    "fromm": ({"dx": 1.0, "dz": 0.25, **GENERIC, "vof_parallel_flux": "fromm"}, 98.0, WINDOW),
    "ab2_fromm": ({"dx": 1.0, "dz": 0.25, **GENERIC, "momentum_time": "adams_bashforth", "vof_parallel_flux": "fromm"},
                  98.0, WINDOW),
    # a fixed small step, with and without the VOF redistribution (docs/waves.md: the height lost
    # at small steps is lost near the maker)
    "fixed_0.01": ({"dx": 1.0, "dz": 0.25, "time": {"dt": 0.01}, "solver": {"tolerance": 1e-7}}, 98.0, WINDOW),
    "fixed_0.01_clip_only": ({"dx": 1.0, "dz": 0.25, "time": {"dt": 0.01}, "solver": {"tolerance": 1e-7},
                             "vof_redistribute": False}, 98.0, WINDOW),
}


def run(name, flume, t_end, window):
    import tisim
    from tisim.case import load_case
    from tisim.diagnostics.waves import goda_suzuki, zero_crossing
    from tisim.flume.model import FlumeModel
    from tisim.waves import Stokes5

    tisim.init()
    case = load_case("wave_calibration", overrides={"flume": flume})
    m = FlumeModel(case.options.flume)
    m.step()  # compile
    ts, vals, period_wall = [], [], []
    t_period, t0 = T, time.perf_counter()
    while m.time < t_end - 1e-9:
        m.step()
        if m.step_count % 2 == 0:
            ts.append(m.time)
            vals.append(m.probes.sample(m)[:, 0].copy())
        if m.time >= t_period - 1e-9:
            now = time.perf_counter()
            period_wall.append(now - t0)
            t0, t_period = now, t_period + T
    ts, vals = np.array(ts), np.array(vals)
    zc = {g: zero_crossing(ts, vals[:, j], *window) for j, g in enumerate(GAUGES)}
    sel = (ts >= window[0]) & (ts <= window[1])
    w = Stokes5(3.0, T, 22.1)
    gs = goda_suzuki(ts[sel], vals[sel, 2], vals[sel, 4], 239.59 - 221.16, w.k, T)
    # the theory's first harmonic at a point over one period: the incident first harmonic at 3L
    # as a height, H a_I / a_1 (Stokes 5th H = 3 m: a_1 = 1.487 m), free of the zero-crossing
    # height's higher harmonics and of the standing part the damping zone's reflection leaves
    tt = np.linspace(0.0, T, 2001)[:-1]
    a1 = float(2.0 * abs(np.mean(np.asarray(w.eta(0.0, tt)) * np.exp(-2j * np.pi * tt / T))))
    steady = period_wall[2:]
    d = m.diagnostics()
    out = dict(variant=name, overrides=flume, nx=m.grid.nx, nz=m.grid.nz, end_time=t_end, window=window,
               H={g: zc[g]["H"] for g in GAUGES}, T3L=zc["3L"]["T"], Kr=gs["Kr"], a1_incident_3L=gs["incident"],
               H1_incident_3L=3.0 * gs["incident"] / a1,
               wall_per_period_median=float(np.median(steady)), wall_per_period=period_wall,
               steps=m.step_count, mean_dt=m.time / m.step_count, it_per_step=m.total_iterations / m.step_count,
               volume_error=d["volume_error"], boundary_inflow=d["boundary_inflow"])
    if t_end >= 150:  # the long run: also the figures over the short window, as the variants
        out["H_short_window"] = {g: zero_crossing(ts, vals[:, j], *WINDOW)["H"] for j, g in enumerate(GAUGES)}
        g3 = vals[:, 2]
        means = [float(g3[(ts >= a) & (ts < a + T)].mean()) for a in np.arange(56.0, t_end - T + 1e-9, T)]
        out["mean_level_3L"] = means
    print(json.dumps({k: v for k, v in out.items() if k != "wall_per_period"}, default=float), flush=True)
    return out


def table(rows):
    lines = ["| variant | grid | step | mean dt | H 1L | H 2L | H 3L | error 3L | incident first harmonic at 3L, as H | Kr | volume error | wall / period (median) | CG it./step |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        o = r["overrides"]
        tm = o.get("time", GENERIC["time"])
        tol = o.get("solver", GENERIC["solver"])["tolerance"]
        step = (f"fixed {tm['dt']:.4g} s" if "dt" in tm
                else f"auto, safety {tm['safety']}, dt <= {tm['dt_max']} s") + f", CG {tol:g}"
        H = r["H"]
        lines.append(f"| {r['variant']} | {r['nx']} x {r['nz']} (dx {o['dx']} m, dz {o['dz']} m) | {step} | "
                     f"{r['mean_dt']:.4f} s | {H['1L']:.3f} | {H['2L']:.3f} | {H['3L']:.3f} | "
                     f"{100 * (H['3L'] / 3.0 - 1):+.1f} % | {_incident(r)} | {100 * r['Kr']:.1f} % | {r['volume_error']:.1e} | "
                     f"{r['wall_per_period_median']:.1f} s | {r['it_per_step']:.1f} |")
    return "\n".join(lines)


def _incident(r) -> str:
    h = r.get("H1_incident_3L")  # rows written before 2026-12-21 lack it
    return "-" if h is None else f"{h:.3f} ({100 * (h / 3.0 - 1):+.1f} %)"


def plot(rows, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.0, 4.0), dpi=100)
    for r in rows:
        err = abs(100 * (r["H"]["3L"] / 3.0 - 1))
        ax.loglog(r["wall_per_period_median"], err, "o")
        ax.annotate(r["variant"], (r["wall_per_period_median"], err), textcoords="offset points", xytext=(5, 3))
    ax.axhline(2.0, color="0.5", ls="--", lw=1)
    ax.text(ax.get_xlim()[0], 2.05, " target 2 %", color="0.4", va="bottom")
    ax.set_xlabel("wall time per wave period [s] (2-core VM)")
    ax.set_ylabel("|H(3L)/3 m - 1| [%]")
    ax.set_title("Calibration flume: height error at 3L against run time")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--variants", default="auto,small_step,clip_only,coarse,upwind_vof,fixed,fine_x")
    ap.add_argument("--long", action="store_true", help="also the 25-period calibration run (about 8 min)")
    ap.add_argument("--long-small", action="store_true", help="with --long: also with the earlier small step")
    ap.add_argument("--long-ab2", action="store_true", help="with --long: also with momentum_time = adams_bashforth")
    ap.add_argument("--long-variants", default="",
                    help="the 25-period run (175 s, window 49-175 s) with these variants' flume options")
    ap.add_argument("--out", default=str(HERE / "results" / "wave_calibration.json"))
    ap.add_argument("--report", nargs="*", help="result files to tabulate and plot (runs nothing)")
    ap.add_argument("--plot", default=str(HERE.parent / "docs" / "figures" / "wave_error_vs_time.png"))
    a = ap.parse_args(argv)
    if a.report:
        rows = [r for f in a.report for r in json.loads(Path(f).read_text())["rows"]]
        plot(rows, a.plot)
        print(table(rows))
        return
    rows = [run(n, *VARIANTS[n]) for n in a.variants.split(",") if n]
    if a.long:
        rows.append(run("calibration_25_periods", {"dx": 1.0, "dz": 0.25, **GENERIC}, 175.0, (49.0, 175.0)))
        if a.long_ab2:
            rows.append(run("calibration_25_periods_ab2", {"dx": 1.0, "dz": 0.25, **GENERIC,
                                                           "momentum_time": "adams_bashforth"}, 175.0, (49.0, 175.0)))
        if a.long_small:
            rows.append(run("calibration_25_periods_small_step", {"dx": 1.0, "dz": 0.25, **SMALL_STEP}, 175.0,
                            (49.0, 175.0)))
    for n in (v for v in a.long_variants.split(",") if v):
        rows.append(run(f"calibration_25_periods_{n}", VARIANTS[n][0], 175.0, (49.0, 175.0)))
    meta = dict(machine=platform.processor() or platform.machine(), python=sys.version.split()[0])
    Path(a.out).parent.mkdir(parents=True, exist_ok=True)
    Path(a.out).write_text(json.dumps(dict(meta=meta, rows=rows), indent=1, default=float))
    print(table(rows))


if __name__ == "__main__":
    main()
