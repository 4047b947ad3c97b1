"""Granular column collapse with the run loop: the packaged case, run from Python.

``Simulation`` does what ``tisim run column_collapse`` does: gravity deposition behind the
gate, gate removed at t = 0, results in result.h5, frames and a GIF.  Afterwards the runout
is measured from the results file.
Run:  python demos/column_collapse.py [--short]
"""
import sys


import tisim
from tisim.io.results import open_results
from tisim.scene import Scene
from tisim.simulation import Simulation


def runout(pos, radius, floor_z=0.0):
    """Front position: the largest x + r of the stones touching the deposit (on the floor)."""
    near = pos[:, 1] - radius < floor_z + 2.5 * radius.max()
    return float((pos[near, 0] + radius[near]).max())


def main(short: bool = False, out: str = "runs/demo_collapse") -> dict:
    tisim.init()
    scene = Scene.from_case("column_collapse", quick=short).build()    # the [quick] table when short
    summary = Simulation(scene, out, overwrite=True).run()    # a demo may be run again into its folder
    with open_results(summary.result) as res:
        radius = res["stones/radius"][...]
        first = res.row("stones/snapshots", 0)["pos"]
        last = res.row("stones/snapshots", -1)["pos"]
    L0 = runout(first, radius)
    H0 = float((first[:, 1] + radius).max())
    Lf = runout(last, radius)
    a = H0 / L0
    print(f"column L_i = {L0:.2f} m, H_i = {H0:.2f} m, a = {a:.2f}; runout (L_inf - L_i)/L_i = {(Lf - L0) / L0:.2f}")
    return dict(a=a, runout=(Lf - L0) / L0, summary=summary)


if __name__ == "__main__":
    main(short="--short" in sys.argv)
