"""Where the irregular sea's height is lost: Hm0 over the band at gauges 1-219 m from the maker
in the quick irregular calibration flume, against the target sea at the same x over the repeat
window (80-280 s).  docs/waves.md, "Second-order generation".

    python benchmarks/maker_near_field.py LABEL [--flume JSON] [--hs 3.0]

``--flume``: flume overrides, e.g. '{"momentum_time": "euler", "vof_parallel_flux": "van_leer",
"waves": {"order": 1}}' (the linear maker at the default schemes).  Prints a row and writes
benchmarks/results/maker_near_field_LABEL.json.
"""
import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
GAUGES = (1, 3, 5, 9, 15, 21, 31, 45, 61, 73, 110, 146, 183, 219)


def run(flume: dict, hs: float) -> dict:
    import tisim
    from tisim.case import load_case
    from tisim.diagnostics.spectral import sea_state
    from tisim.io.results import open_results
    from tisim.scene import Scene
    from tisim.simulation import Simulation

    flume = {**flume, "probes": [{"name": f"x{x}", "x": float(x)} for x in GAUGES],
             "waves": {**flume.get("waves", {}), "height": hs}}
    tisim.init()
    case = load_case("irregular_calibration", quick=True,
                     overrides={"flume": flume, "output": {"frames_every": 1e3, "state_every": 1e3, "animation": "none"}})
    out = Path(tempfile.mkdtemp(prefix="near_field_"))
    t0 = time.perf_counter()
    Simulation(Scene(case).build(), out, overwrite=True, log=lambda m: None).run()
    wall = time.perf_counter() - t0
    w = case.options.flume.waves
    sea = w.make(case.options.flume.wave_depth(), case.options.flume.gravity)
    band = tuple(w.f_range)
    ta, tb = 80.0, 80.0 + w.repeat - 0.5 * case.options.flume.probe_every
    ratio = {}
    with open_results(out / "result.h5") as r:
        for x in GAUGES:
            d = r.series(f"flume/probes/x{x}")
            t, e = np.asarray(d["time"]), np.asarray(d["eta"])
            got = sea_state(t, e, ta, tb, band=band, segments=4)["Hm0"]
            want = sea_state(t, sea.eta(float(x), t), ta, tb, band=band, segments=4)["Hm0"]
            ratio[str(x)] = got / want
    return dict(flume=flume, hs=hs, ratio=ratio, wall_s=wall, date=time.strftime("%Y-%m-%d"))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("label")
    ap.add_argument("--flume", default="{}", help="flume overrides (JSON)")
    ap.add_argument("--hs", type=float, default=3.0, help="significant height [m] (default 3)")
    a = ap.parse_args(argv)
    sys.path.insert(0, str(HERE.parent))
    d = run(json.loads(a.flume), a.hs)
    (HERE / "results" / f"maker_near_field_{a.label}.json").write_text(json.dumps(d, indent=1))
    print(a.label, " ".join(f"{x}:{v:.3f}" for x, v in d["ratio"].items()), f"({d['wall_s']:.0f} s)")


if __name__ == "__main__":
    main()
