"""The H = 5 m breaking and overtopping wave on the revetment, run concurrently (issue 14, item 6).

    python benchmarks/concurrent_h5.py [--out runs/conc_h5] [--periods 6] [--full]

The quick case of `revetment_concurrent` (2 m x 0.5 m cells; `--full`: the paper's grid) with
`flume.waves.height = 5`: a spin-up of 4 periods, then `--periods` together.  Prints the run's
status and what stability asks: the water volume error, the stones outside the flume's window,
over the crest and below the toe, the largest stone speed and the peak force at SWL per period.
"""
import argparse
import sys
import time

import h5py
import numpy as np


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="runs/conc_h5")
    ap.add_argument("--periods", type=int, default=6)
    ap.add_argument("--full", action="store_true")
    a = ap.parse_args(argv)
    import tisim
    from tisim.case import load_case
    from tisim.scene import Scene
    from tisim.simulation import Simulation

    tisim.init()
    t0 = time.perf_counter()
    case = load_case("revetment_concurrent", quick=not a.full,
                     overrides={"flume": {"waves": {"height": 5.0}},
                                "coupling": {"concurrent": {"spin_up_periods": 4, "periods": a.periods}}})
    s = Simulation(Scene(case).build(), a.out, overwrite=True).run()
    print(f"status {s.status} {s.message} after {time.perf_counter() - t0:.0f} s")
    if not s.details:
        return 1
    d = s.details
    with h5py.File(f"{a.out}/result.h5", "r") as f:
        pos = f["stages/1/states/pos"][...]
        w = f["stages/1/waves"]
        D = float(f["section"].attrs["diameter"])
        print("x_e/D per period:", np.round(w["x_e"][...] / D, 2).tolist())
        print("largest stone speed per period (m/s):", np.round(w["max_speed"][...], 2).tolist())
        print("peak Morison force on a stone at SWL per period (kN/m):", np.round(w["peak_force_swl"][...] / 1e3, 1).tolist())
    crest, back = 4.0, 25.47  # the case's crest level and back wall (section x)
    print(f"eroded {d['eroded']:.2f}, deposited {d['deposited']:.2f} m2/m; {d['moved']} stones moved > D; "
          f"{d['stones_outside_window']} outside the flume's window; highest stone centre {pos[..., 1].max():.2f} m "
          f"(crest {crest} m); behind the back wall at the end {int((pos[-1, :, 0] > back).sum())}; below the toe "
          f"{int((pos[-1, :, 0] < 0.0).sum())}; largest volume error {max(map(abs, d['volume_errors'])):.1e}")
    return 0 if s.status == "finished" else 1


if __name__ == "__main__":
    sys.exit(main())
