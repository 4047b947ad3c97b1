"""The wave maker's cost per step at order 1 and order 2: WaveMaker.fill on the full irregular
calibration flume (124 components; at order 2 15,376 pairs merged to 330 frequencies), 200 fills
a round, the two orders alternated, medians over the rounds.  docs/waves.md, "Second-order
generation".

    python benchmarks/maker_fill_cost.py [--rounds 5]
"""
import argparse
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rounds", type=int, default=5)
    a = ap.parse_args(argv)
    sys.path.insert(0, str(HERE.parent))
    import tisim
    from tisim.case import load_case
    from tisim.flume.model import FlumeModel

    tisim.init()
    models = {o: FlumeModel(load_case("irregular_calibration", overrides={"flume": {"waves": {"order": o}}}).options.flume)
              for o in (1, 2)}
    ms = {1: [], 2: []}
    for _ in range(a.rounds):
        for o, m in models.items():
            t0 = time.perf_counter()
            for i in range(200):
                m.wave_maker.fill(m, 10.0 + 0.05 * i)
            ms[o].append((time.perf_counter() - t0) / 200 * 1e3)
    for o in (1, 2):
        print(f"order {o}: {np.median(ms[o]):.2f} ms a fill (median of {a.rounds}; {', '.join(f'{v:.2f}' for v in ms[o])})")


if __name__ == "__main__":
    main()
