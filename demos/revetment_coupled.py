"""The paper's case stepped by hand: each phase of the staggered coupler, a frame after each.

    sim.start()      the stones packed by gravity (the initial section); result.h5 opened
    sim.step()       the next phase (sim.model.next_phase() names it), with its results and checkpoint:
    flow_period()    the flume on the current section until steady; one period recorded
    dem_wave()       the record applied to the stones for one period; x_e
    update_section() the stones' profile becomes the flume's porous zone for the next stage

This is how a notebook drives it: the state (``sim.model``: stones, record, x_e history) can be
read and drawn between calls; ``sim.run()`` then does what is left and finishes (figures).  Run:  python demos/revetment_coupled.py [--short]
(--short: a narrower section (x <= 18 m), the coarse flume of `--quick`, one stage of one wave.)
"""
import sys
from pathlib import Path

import tisim
from tisim.case import load_case
from tisim.render.coupled import coupler_frame
from tisim.scene import Scene
from tisim.simulation import Simulation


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
                                  "waves": {"min_waves": 1, "max_waves": 1},
                                  # hot-started: the record after 2 periods (a demo, not a validation)
                                  "steady": {"hot_min_periods": 2, "min_periods": 11, "max_periods": 11}}}
    case = load_case("revetment", quick=short, overrides=overrides)
    sim = Simulation(Scene(case).build(), out, overwrite=True)   # a demo may be run again into its folder
    sim.start()
    c = sim.model
    frames = [coupler_frame(c, out / "step_0_packed.png", "packed by gravity")]
    n = 0
    while c.next_phase() is not None:
        phase = sim.step()
        if phase == "flow_period":
            n += 1
            frames.append(coupler_frame(c, out / f"step_{n}_record.png", f"stage {c.stage}: the flume's record"))
        elif phase == "dem_wave":
            n += 1
            row = c.history[-1]
            frames.append(coupler_frame(c, out / f"step_{n}_wave.png",
                                        f"stage {c.stage}, DEM wave {c.wave}: x_e/D = {row['x_e'] / c.D:+.2f}"))
    summary = sim.run().details      # nothing left to run: closes the results, draws Figs. 5-8
    history = list(c.history)
    sim.scene.release()
    return dict(summary=summary, frames=frames, history=history)


if __name__ == "__main__":
    main(short="--short" in sys.argv)
