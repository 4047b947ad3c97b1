"""Flume diagnostics behind the figures of docs/flume.md and docs/waves.md that no test asserts.

    python benchmarks/flume_diagnostics.py seiche [--a 0.05] [--dz 0.01] [--dt 0 | --dt-max-per-T 40 --safety 0.4]
        the seiche of tests/test_flume_physics.py: the height kept per period and the mean step
        (the standing-wave loss under the automatic step; a fixed --dt in periods, e.g. T/132)
    python benchmarks/flume_diagnostics.py lin-cm [--cm 1.0,1.34,2.0] [--dx 0.01]
        Lin (1998): RMS at the five times against the rock's inertia coefficient C_M
    python benchmarks/flume_diagnostics.py dam-break [--cells 20]
        Martin & Moyce, n^2 = 1 and 2, slip and no-slip floor: front errors and the simulation's
        lead on the data (tau) at Z = 1.44 ... 4.11
    python benchmarks/flume_diagnostics.py envelope [--flume JSON] [--waves JSON] [--x-max 400]
                                                   [--window 42,56] [--columns 0,5,12,20,40]
        the calibration flume's crest-to-trough envelope per column over a window (near-maker
        loss at small steps; --x-max 150 makes the short flume with damping from 75 m)
    python benchmarks/flume_diagnostics.py runaway [--case irregular|regular5|revetment5]
                                                  [--flume JSON] [--t-end S]
        the steep-crest runaway (docs/waves.md): the fastest water over a run and, if it passes
        50 m/s, when and where (irregular: irregular_calibration --quick; regular5: H = 5 m,
        T = 7 s in the calibration flume; revetment5: H = 5 m on the revetment, coarse flume)
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "tests"))


def seiche(a):
    from test_flume_physics import seiche as run

    T = 2 * math.pi / math.sqrt(9.81 * 1.9 * math.tanh(1.9))
    time = {"dt": a.dt * T} if a.dt > 0 else {"dt_max": T / a.dt_max_per_T, "safety": a.safety}
    r = run(a.a, a.dz, time)
    print(f"a = {a.a} m, dz = {a.dz} m, time {time}: mean step T/{r['T'] / r['mean_dt']:.0f}, period error "
          f"{100 * (r['period'] / r['T'] - 1):+.2f} %, volume error {r['volume_error']:.1e}")
    print("crest-to-trough / 2a per period:", " ".join(f"{v:.3f}" for v in r["kept"]))


def lin_cm(a):
    from test_flume_physics import porous_dam_break_rms

    from tisim.diagnostics.reference_data import LIN1998

    for cm in (float(v) for v in a.cm.split(",")):
        rms, _, surf = porous_dam_break_rms(a.dx, rock={"inertia_coefficient": cm})
        print(f"C_M = {cm}: " + ", ".join(f"{t} s {1000 * v:.1f} mm" for t, v in sorted(rms.items())))
        xc, eta = surf[0.35]
        print("  0.35 s, lab / model surface (mm) at x (m): " + ", ".join(
            f"{x:.3f}: {1000 * z:.0f} / {1000 * np.interp(x, xc, eta):.0f}" for x, z in LIN1998[0.35][::2]))


def dam_break(a):
    import test_flume_physics as tf
    from tisim.diagnostics.reference_data import MM1_T, MM1_Z, MM2_T, MM2_Z

    for slip in ("slip", "no_slip"):
        for n2, (Td, Zd) in ((1, (MM1_T, MM1_Z)), (2, (MM2_T, MM2_Z))):
            g, d = tf.G, 0.05715
            h = d / a.cells
            m = tf.flume(x=[0.0, 7 * d], z=[0.0, (n2 + 0.5) * d], dx=h, dz=h, time={"safety": 0.1}, wall_slip=slip,
                         water={"regions": [[[0.0, 0.0], [d, 0.0], [d, n2 * d], [0.0, n2 * d]]]})
            ts, Z, _ = tf.front_history(m, d, n2, 3.4 / math.sqrt(n2 * g / d))
            m.release()
            T = ts * math.sqrt(n2 * g / d)
            shift, best = tf.best_shift(T, Z, Td, Zd)
            tau = ts * math.sqrt(g / d)
            leads = ", ".join(f"Z {zq}: {tf.front_lead(tau, Z, Td / math.sqrt(n2), Zd, zq):.2f}"
                              for zq in (1.44, 2.11, 3.0, 3.67, 4.11))
            print(f"{slip}, n^2 = {n2}: {100 * tf.front_error(T, Z, Td, Zd, tf.GATE_SHIFT):.1f} % after the 0.175 shift, "
                  f"{100 * best:.1f} % after the best ({shift:.3f}); lead (tau) {leads}")


def envelope(a):
    from tisim.case import load_case
    from tisim.diagnostics.free_surface import column_surface
    from tisim.flume.model import FlumeModel

    flume = {"dx": 1.0, "dz": 0.25, **json.loads(a.flume)}
    if a.x_max < 400.0:  # a short flume: the damping zone over its second half, no gauges
        flume.update(x=[0.0, a.x_max], probes=[], damping={"x_start": a.x_max / 2, "width": a.x_max / 2 - 1.0})
    if a.waves:
        flume["waves"] = {"theory": "stokes5", "height": 3.0, "period": 7.0, "definition": 2, "ramp_periods": 2.0,
                          **json.loads(a.waves)}
    m = FlumeModel(load_case("wave_calibration", overrides={"flume": flume}).options.flume)
    t0, t1 = (float(v) for v in a.window.split(","))
    cols = [int(c) for c in a.columns.split(",")]
    hi = lo = None
    while m.time < t1:
        m.step()
        if m.time >= t0:
            eta = column_surface(m.fields()["F"], m.grid)[cols]
            hi = eta.copy() if hi is None else np.maximum(hi, eta)
            lo = eta.copy() if lo is None else np.minimum(lo, eta)
    print(f"flume {flume}, {m.step_count} steps; envelope over {t0:g}-{t1:g} s:")
    print(" ".join(f"x {m.grid.xc()[c]:.1f} m: {h:.3f}" for c, h in zip(cols, hi - lo)))


RUNAWAY_CASES = {
    # name: (case, quick, flume overrides, default end time [s])
    "irregular": ("irregular_calibration", True, {}, 280.0),
    "regular5": ("wave_calibration", False, {"waves": {"height": 5.0, "period": 7.0}}, 60.0),
    "revetment5": ("revetment_waves", False, {"dx": 2.0, "dz": 0.5, "waves": {"height": 5.0}}, 84.0),
}


def runaway(a):
    from tisim.case import load_case
    from tisim.flume.model import FlumeModel

    name, quick, base, t_end = RUNAWAY_CASES[a.case]
    over = json.loads(a.flume) if a.flume else {}
    flume = {**base, **over, "waves": {**base.get("waves", {}), **over.get("waves", {})}} if (base or over) else {}
    if not flume.get("waves"):
        flume.pop("waves", None)
    m = FlumeModel(load_case(name, quick=quick, overrides={"flume": flume} if flume else None).options.flume)
    t_end = a.t_end or t_end
    fastest, when, where = 0.0, 0.0, ""
    while m.time < t_end:
        m.step()
        if m.step_count % 5 == 0:
            v = m.diagnostics()["max_speed"]
            if v > fastest:
                fastest, when = v, m.time
            if v > 50.0:
                where = m._fastest_face()
                break
    d = m.diagnostics()
    print(f"{a.case} ({name}{' --quick' if quick else ''}, flume {flume}): fastest water {fastest:.2f} m/s at "
          f"t = {when:.1f} s; reached t = {m.time:.1f} s of {t_end:g}; volume error {d['volume_error']:.1e}"
          + (f"; RUNAWAY: {where}" if where else ""))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="what", required=True)
    s = sub.add_parser("seiche")
    s.add_argument("--a", type=float, default=0.05)
    s.add_argument("--dz", type=float, default=0.01)
    s.add_argument("--dt", type=float, default=0.0, help="a fixed step as a fraction of T (0: automatic)")
    s.add_argument("--dt-max-per-T", type=float, default=40.0)
    s.add_argument("--safety", type=float, default=0.4)
    s = sub.add_parser("lin-cm")
    s.add_argument("--cm", default="1.0,1.34,2.0")
    s.add_argument("--dx", type=float, default=0.01)
    s = sub.add_parser("dam-break")
    s.add_argument("--cells", type=int, default=20, help="cells per column width a")
    s = sub.add_parser("envelope")
    s.add_argument("--flume", default='{"time": {"safety": 0.4, "dt_max": 0.1}, "solver": {"tolerance": 1e-7}}')
    s.add_argument("--waves", default="")
    s.add_argument("--x-max", type=float, default=400.0)
    s.add_argument("--window", default="42,56")
    s.add_argument("--columns", default="0,2,5,8,12,20,30,40,60")
    s = sub.add_parser("runaway")
    s.add_argument("--case", choices=sorted(RUNAWAY_CASES), default="irregular")
    s.add_argument("--flume", default="", help='flume overrides, e.g. {"time": {"safety": 0.2}}')
    s.add_argument("--t-end", type=float, default=0.0)
    a = ap.parse_args(argv)
    import tisim

    tisim.init()
    {"seiche": seiche, "lin-cm": lin_cm, "dam-break": dam_break, "envelope": envelope, "runaway": runaway}[a.what](a)


if __name__ == "__main__":
    main()
