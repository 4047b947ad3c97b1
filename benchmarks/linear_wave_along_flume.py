"""A small linear wave along the calibration flume: how much of its height the maker makes and
how it changes on the way, per momentum scheme (docs/flume.md, "Where Adams-Bashforth's growth
comes from").

The shipped ``wave_calibration`` flume (depth 22.1 m, dx = 1 m, dz = 0.25 m, damping zone from
252 m) driven by an Airy wave; eleven gauges from 2 to 230 m.  At each the first harmonic's
amplitude over 75-110 s (least squares of cos, sin, mean) over the Airy wave's H/2, and the
wavenumber from the phases over 48-200 m against the linear one (k_num / k_lin < 1: the flume's
wave runs faster).  A linear wave has no advection at first order: what changes along the flume
is the schemes' doing.

    python benchmarks/linear_wave_along_flume.py [--period 4.5] [--height 0.6] [--variants default,ab2,...]
        (results/linear_wave_along_flume_T{period}_H{height}.json)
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
ROOT = HERE.parent
GAUGES = (2, 6, 12, 24, 48, 72, 96, 128, 160, 200, 230)
WINDOW = (75.0, 110.0)
VARIANTS = {
    "default": {},
    "ab2": {"momentum_time": "adams_bashforth"},
    "ab2_blend_0.2": {"momentum_time": "adams_bashforth", "advection_blend": 0.2},
    "ab2_dt_0.05": {"momentum_time": "adams_bashforth", "time": {"dt": 0.05}},
    "euler_dt_0.05": {"time": {"dt": 0.05}},
    "euler_blend_0.05": {"advection_blend": 0.05},
    "euler_blend_0.02": {"advection_blend": 0.02},
    "fromm": {"vof_parallel_flux": "fromm"},
    "ab2_fromm": {"momentum_time": "adams_bashforth", "vof_parallel_flux": "fromm"},
}


def run(period: float, height: float, flume: dict, theory: str = "linear") -> dict:
    import tisim
    from tisim.case import load_case
    from tisim.flume.waves import linear_wavenumber
    from tisim.io.results import open_results
    from tisim.scene import Scene
    from tisim.simulation import Simulation, SimulationError
    import tempfile

    over = {"flume": {"waves": {"theory": theory, "height": height, "period": period, "ramp_periods": 2.0},
                      "probes": [{"name": f"x{x}", "x": float(x)} for x in GAUGES], **flume},
            "run": {"end_time": WINDOW[1]}, "output": {"frames_every": 1e3, "state_every": 1e3, "animation": "none"}}
    tisim.init()
    out = Path(tempfile.mkdtemp(prefix="linear_wave_"))
    t0 = time.perf_counter()
    try:
        Simulation(Scene(load_case("wave_calibration", overrides=over)).build(), out, overwrite=True,
                   log=lambda m: None).run()
    except SimulationError as exc:
        return dict(error=str(exc).splitlines()[0], wall_s=time.perf_counter() - t0)
    wall = time.perf_counter() - t0
    w = 2.0 * np.pi / period
    # the theory's own first harmonic (H/2 for Airy; a_1 of a Stokes wave), fitted as the gauges are
    from tisim.flume.waves import make_wave
    tt = np.linspace(0.0, period, 2001)[:-1]
    a1 = float(2.0 * abs(np.mean(np.asarray(make_wave(theory, height, period, 22.1).eta(0.0, tt)) * np.exp(-1j * w * tt))))
    amp, phase = {}, {}
    with open_results(out / "result.h5") as r:
        for x in GAUGES:
            d = r.series(f"flume/probes/x{x}")
            t, e = np.asarray(d["time"]), np.asarray(d["eta"])
            m = (t >= WINDOW[0]) & (t <= WINDOW[1])
            c = np.linalg.lstsq(np.c_[np.cos(w * t[m]), np.sin(w * t[m]), np.ones(m.sum())], e[m], rcond=None)[0]
            amp[x] = float(np.hypot(c[0], c[1]) / a1)
            phase[x] = float(np.arctan2(c[1], c[0]))  # eta = A cos(w t - phi): phi = k x + phi0
    k = linear_wavenumber(period, 22.1)
    xs = np.array(GAUGES, float)
    drift = np.unwrap(np.array([phase[x] for x in GAUGES]) - k * xs)
    sel = (xs >= 48) & (xs <= 200)
    k_num = k + float(np.polyfit(xs[sel], drift[sel], 1)[0])
    return dict(amplitude={str(x): v for x, v in amp.items()}, k_ratio=k_num / k, wall_s=wall)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--period", type=float, default=4.5)
    ap.add_argument("--height", type=float, default=0.6)
    ap.add_argument("--variants", default=",".join(VARIANTS))
    ap.add_argument("--theory", default="linear", choices=("linear", "stokes5"),
                    help="the maker's wave (stokes5: its first harmonic a_1 is the reference)")
    a = ap.parse_args(argv)
    sys.path.insert(0, str(ROOT))
    names = [v for v in a.variants.split(",") if v]
    unknown = [v for v in names if v not in VARIANTS]
    if unknown:
        ap.error(f"unknown variants {unknown}; known: {', '.join(VARIANTS)}")
    path = HERE / "results" / (f"linear_wave_along_flume_T{a.period:g}_H{a.height:g}"
                               + ("" if a.theory == "linear" else f"_{a.theory}") + ".json")
    d = json.loads(path.read_text()) if path.exists() else {}
    d.update(period=a.period, height=a.height, gauges=list(GAUGES), window=list(WINDOW),
             machine=platform.processor() or platform.machine(), date=time.strftime("%Y-%m-%d"))
    rows = d.setdefault("variants", {})
    for v in names:
        rows[v] = dict(run(a.period, a.height, VARIANTS[v], a.theory), overrides=VARIANTS[v])
        r = rows[v]
        line = r.get("error") or "  ".join(f"{x}:{r['amplitude'][str(x)]:.3f}" for x in GAUGES) + f"  k_num/k {r['k_ratio']:.4f}"
        print(f"{v:18s} {line}  ({r['wall_s']:.0f} s)", flush=True)
        path.write_text(json.dumps(d, indent=1))


if __name__ == "__main__":
    main()
