"""The paper's case run concurrently and stepped from Python: a frame after each call.

    sim.start()             the stones packed by gravity (the initial section); result.h5 opened
    sim.step()              the next phase: the flume's spin-up (stones held), then a wave period
    c.advance(duration=s)   the flume and the stones together for s seconds of flume time
    c.advance(steps=n)      ... or for n flume steps (the stones sub-stepped inside each)

Between calls the state is readable: ``c.stones.state()``, ``c.flume.fields()``, ``c.live.now``
(the flume's u, w, F, eta over the section), ``c.flume.time``.  ``sim.run()`` then runs the
phases left and finishes (figures).  Run:  python demos/revetment_concurrent.py [--short]
(--short: a narrower section (x <= 18 m), the coarse flume of `--quick`, a 1-period spin-up and
a few calls of a quarter period.)
"""
import sys
from pathlib import Path

import tisim
from tisim.case import load_case
from tisim.render.coupled import coupler_frame
from tisim.scene import Scene
from tisim.simulation import Simulation


def main(short: bool = False, out: str = "runs/demo_concurrent") -> dict:
    tisim.init()
    out = Path(out)
    overrides = {"coupling": {"concurrent": {"spin_up_periods": 4, "periods": 1}}}
    if short:
        overrides = {"stones": {"fill": {"region": [[0.0, -7.6], [18.0, -7.6], [18.0, 10.0], [0.0, 10.0]]},
                                "walls": [{"points": [[-60.0, -14.5], [-14.2, -14.5], [-5.0, -7.6],
                                                      [18.0, -7.6], [18.0, 18.0]]}],
                                "settle": {"max_time": 8.0, "trim_passes": 1}},
                     "coupling": {"concurrent": {"spin_up_periods": 1, "periods": 1}}}
    case = load_case("revetment_concurrent", quick=short, overrides=overrides)
    sim = Simulation(Scene(case).build(), out, overwrite=True)   # a demo may be run again into its folder
    sim.start()
    c = sim.model
    frames = [coupler_frame(c, out / "step_0_packed.png", "packed by gravity")]
    sim.step()                                                    # the spin-up phase: the waves reach the slope
    frames.append(coupler_frame(c, out / "step_1_spun_up.png", "after the spin-up"))
    T = c.period
    calls = [dict(duration=T / 4), dict(duration=T / 4), dict(steps=20)] if short else \
        [dict(duration=T / 8) for _ in range(8)]
    times = []
    for n, call in enumerate(calls, start=2):
        c.advance(**call)                                         # flume and stones together
        times.append(c.flume.time)
        what = f"{call['duration']:.2f} s" if "duration" in call else f"{call['steps']} flume steps"
        frames.append(coupler_frame(c, out / f"step_{n}.png", f"after advance({what}): x_e/D = {c.x_e() / c.D:+.2f}"))
    summary = sim.run().details      # the wave period left, then the results and figures
    history = list(c.history)
    sim.scene.release()
    return dict(summary=summary, frames=frames, times=times, history=history)


if __name__ == "__main__":
    main(short="--short" in sys.argv)
