"""The momentum advection's numerical dissipation: the Taylor-Green vortex in a closed slip box
(tests/test_flume_physics.py::taylor_green) over two turnover times, for the time schemes and
donor blends (docs/flume.md, "The momentum advection in time").  Kinetic energy against the
closed form exp(-4 nu k^2 t), and the RMS error of u, on 16^2 and 32^2 cells.

    python benchmarks/advection_dissipation.py      # writes benchmarks/results/advection_dissipation.json
"""
from __future__ import annotations

import json
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "tests"))

VARIANTS = [("euler", 0.2), ("euler", 0.1), ("adams_bashforth", 0.2), ("adams_bashforth", 0.05),
            ("adams_bashforth", 0.02), ("adams_bashforth", 0.0)]


def main():
    import tisim
    from test_flume_physics import taylor_green

    info = tisim.init()
    rows = []
    for scheme, blend in VARIANTS:
        for n in (16, 32):
            t0 = time.perf_counter()
            ke, err = taylor_green(n, momentum_time=scheme, advection_blend=blend)
            rows.append(dict(momentum_time=scheme, advection_blend=blend, cells=n, energy_error=ke, u_rms_error=err,
                             wall_s=time.perf_counter() - t0))
            print(f"{scheme:16s} blend {blend:4.2f} {n:3d}^2: kinetic energy / closed form - 1 = {ke:+.3e}, "
                  f"RMS u error / U = {err:.2e}", flush=True)
    out = dict(date=time.strftime("%Y-%m-%d"), device=info.device, precision=info.precision, rows=rows)
    (HERE / "results" / "advection_dissipation.json").write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
