"""The paper's upper rubble packed by gravity, then left to stand: does the 1:4/3 slope hold?

Builds the packaged ``revetment_packing`` case, runs its preparation (settle, trim to the
target profile, remove the front wall, settle again), then steps it with no waves and
reports the largest stone displacement in units of D.
Run:  python demos/revetment_packing.py [--short]
"""
import sys
from pathlib import Path

import numpy as np

import tisim
from tisim.render.frames import stone_frame
from tisim.scene import Scene


def main(short: bool = False, out: str = "runs/demo_revetment") -> dict:
    tisim.init()
    overrides = None
    if short:  # a narrower section: same slope and crest, a quarter of the stones
        overrides = {"stones": {"fill": {"region": [[0.0, -7.6], [18.0, -7.6], [18.0, 8.0], [0.0, 8.0]]},
                                "walls": [{"points": [[-30.0, -14.5], [-14.2, -14.5], [-5.0, -7.6],
                                                      [18.0, -7.6], [18.0, 14.0]]}],
                                "settle": {"max_time": 6.0}}}
    scene = Scene.from_case("revetment_packing", quick=short, overrides=overrides).build()
    stones = scene.stones
    stones.prepare(log=print)                      # gravity deposition and trimming
    start = stones.state()
    stand = 1.0 if short else 70.0
    stones.advance(int(round(stand / stones.dt)))
    end = stones.state()
    moved = np.linalg.norm(end["pos"] - start["pos"], axis=1) / stones.options.diameter
    print(f"{stones.n} stones stood {stand:g} s: largest displacement {moved.max():.3f} D, "
          f"{int((moved > 0.1).sum())} stones moved more than 0.1 D")
    stone_frame(Path(out) / "section.png", end, time=stones.time, quantity="displacement",
                segments=stones.active_walls, initial_pos=start["pos"], view=(-16.0, 27.0, -15.0, 6.0))
    return dict(max_displacement_D=float(moved.max()), n=stones.n)


if __name__ == "__main__":
    main(short="--short" in sys.argv)
