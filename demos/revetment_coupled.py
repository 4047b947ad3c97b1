"""The paper's case stepped by hand: each step of the staggered coupler, a frame after each.

    prepare()        the stones packed by gravity (the initial section)
    flow_period()    the flume on the current section until steady; one period recorded
    dem_wave()       the record applied to the stones for one period; x_e
    update_section() the stones' profile becomes the flume's porous zone for the next stage

This is how a notebook drives it: the state (stones, record, x_e history) can be read and drawn
between calls.  Run:  python demos/revetment_coupled.py [--short]
(--short: a narrower section (x <= 18 m), the coarse flume of `--quick`, one stage of one wave.)
"""
import sys
from pathlib import Path

import tisim
from tisim.case import load_case
from tisim.coupling.coupler import StaggeredCoupler
from tisim.render.coupled import coupler_frame


def main(short: bool = False, out: str = "runs/demo_coupled") -> dict:
    tisim.init()
    out = Path(out)
    overrides = None
    if short:
        overrides = {"stones": {"fill": {"region": [[0.0, -7.6], [18.0, -7.6], [18.0, 10.0], [0.0, 10.0]]},
                                "walls": [{"points": [[-60.0, -14.5], [-14.2, -14.5], [-5.0, -7.6],
                                                      [18.0, -7.6], [18.0, 18.0]]}],
                                "settle": {"max_time": 8.0, "trim_passes": 1}},
                     "coupling": {"stages": {"max_stages": 1, "min_stages": 1},
                                  "waves": {"min_waves": 1, "max_waves": 1}}}
    case = load_case("revetment", quick=short, overrides=overrides)
    c = StaggeredCoupler(case, out)
    frames = [coupler_frame(c.prepare(), out / "step_0_packed.png", "packed by gravity")]
    n = 0
    while c.stage < c.c.stages.max_stages and not c.section_stands():
        c.flow_period()
        n += 1
        frames.append(coupler_frame(c, out / f"step_{n}_record.png", f"stage {c.stage}: the flume's record"))
        while not c.waves_settled():
            row = c.dem_wave()
            n += 1
            frames.append(coupler_frame(c, out / f"step_{n}_wave.png",
                                        f"stage {c.stage}, DEM wave {c.wave}: x_e/D = {row['x_e'] / c.D:+.2f}"))
        c.update_section()
    summary = c.summary()
    summary["wall_s"] = sum(c.timings.values())
    c.finish(summary)
    c.release()
    return dict(summary=summary, frames=frames, history=c.history)


if __name__ == "__main__":
    main(short="--short" in sys.argv)
