"""Pile settling: the stone model from Python, step by step.

A loose lattice of stones falls into a box and settles.  Read this to learn the API:
a case (TOML text or file) -> Scene -> StoneModel, then step, read the state, render.
Run:  python demos/pile_settling.py [--short]
"""
import sys
from pathlib import Path

import tisim
from tisim.render.frames import stone_frame
from tisim.scene import Scene

CASE = """
[run]
name = "pile"
end_time = 3.0
[stones]
diameter = 0.375                      # m, the paper's stone
density = 2650.0                      # kg/m^3
domain = { x = [-0.5, 6.5], z = [-0.5, 9.0] }
fill = { region = [[0.0, 0.0], [6.0, 0.0], [6.0, 6.0], [0.0, 6.0]], lattice = "square", spacing = 1.2, jitter = 0.1 }
walls = [ { name = "box", points = [[0.0, 9.0], [0.0, 0.0], [6.0, 0.0], [6.0, 9.0]] } ]
[stones.contact]
normal_stiffness = 1.0e8              # N/m per metre width
restitution = 0.5
friction = 0.6
"""


def main(short: bool = False, out: str = "runs/demo_pile") -> dict:
    tisim.init(arch="cpu")                                 # float64 on the CPU (the default)
    scene = Scene.from_case(CASE).build()                  # validated, then only the stone model is built
    stones = scene.stones
    print(f"{stones.n} stones, step {stones.dt:.3g} s (critical {stones.critical_dt():.3g} s)")
    out = Path(out)
    t_end = 0.3 if short else 3.0
    frame = 0
    while stones.time < t_end - 1e-12:
        stones.advance(int(round(0.1 / stones.dt)))        # 0.1 s of simulated time
        d = stones.diagnostics()                           # energies, overlaps, speeds
        print(f"t = {stones.time:5.2f} s  kinetic energy {d['kinetic_energy']:10.1f} J/m  "
              f"max speed {d['max_speed']:.3f} m/s  contacts {d['contacts']}")
        if short or frame % 5 == 0:
            stone_frame(out / f"pile_{frame:03d}.png", stones.state(), time=stones.time,
                        segments=stones.active_walls, quantity="speed")
        frame += 1
    return d


if __name__ == "__main__":
    main(short="--short" in sys.argv)
