"""Flume building blocks: polygons -> porosity, the pressure preconditioner, probes, results,
frames, restart."""
import numpy as np
import pytest

from tisim.flume.geometry import build_porosity, initial_water
from tisim.flume.model import FlumeModel
from tisim.flume.options import FlumeOptions
from tisim.grid import Grid
from tisim.io.results import open_results
from tisim.options import parse
from tisim.scene import Scene
from tisim.simulation import Simulation


def options(**kw):
    base = dict(x=[0.0, 4.0], z=[0.0, 2.0], dx=1.0, dz=0.5, water={"level": 1.0})
    base.update(kw)
    return parse(FlumeOptions, base)


def exact(v):
    """Equal to rounding: the fractions below are measured exactly equal to their closed forms."""
    return pytest.approx(v, rel=0.0, abs=1e-15)


def test_partial_cells_take_area_and_length_fractions():
    """Area and face fractions of a cell cut along its diagonal and of a half-porous cell, and the
    initial water fill, equal their closed forms to 1e-15 (measured exactly equal)."""
    # a triangle cutting cell (1, 1) [x 1-2, z 0.5-1.0] along its diagonal; a porous block over column 3
    o = options(obstacles=[{"polygon": [[1.0, 0.5], [2.0, 0.5], [2.0, 1.0]]}],
                porous=[{"polygon": [[3.0, 0.0], [4.0, 0.0], [4.0, 0.75], [3.0, 0.75]], "porosity": 0.4,
                         "inertia_coefficient": 1.2}])
    g = Grid.covering(o.x, o.z, o.dx, o.dz)
    p = build_porosity(g, o)
    assert p.gv[1, 1] == exact(0.5), "half the cell is solid"
    assert p.gx[2, 1] == exact(0.0), "its right face lies on the obstacle"
    assert p.gz[1, 1] == exact(0.0) and p.gz[1, 2] == exact(1.0)
    # porous: gamma = V2 + (1 - V2) V1 with V2 the clear fraction (CADMAS): cell (3, 1) is half rubble
    assert p.gv[3, 0] == exact(0.4)
    assert p.gv[3, 1] == exact(0.5 + 0.5 * 0.4)
    assert p.cm[3, 1] == exact(1.2) and p.cm[0, 0] == 0.0
    F = initial_water(g, o)
    assert F[1, 1] == exact(1.0), "the open half below the water level is full"
    assert F[0, 2] == exact(0.0) and F[0, 1] == exact(1.0)


def test_multigrid_preconditioner_beats_jacobi():
    """The same dam-break step: the z-line multigrid V-cycle needs fewer than a tenth of the CG
    iterations of Jacobi (measured 5 against 144, a factor 29; pairwise aggregation, before the
    Galerkin interpolation: 17 against 166)."""
    its = {}
    for pre in ("multigrid", "jacobi"):
        m = FlumeModel(parse(FlumeOptions, dict(x=[0.0, 0.4], z=[0.0, 0.15], dx=0.0025, dz=0.0025,
                                                water={"regions": [[[0, 0], [0.06, 0], [0.06, 0.12], [0, 0.12]]]},
                                                solver={"preconditioner": pre, "max_iterations": 5000})))
        m.step()
        its[pre] = m.iterations
    assert its["multigrid"] * 10 < its["jacobi"], f"iterations: {its}"


SMALL = '''
[run]
end_time = 0.06
progress = "none"
[output]
state_every = 0.02
frames_every = 0.03
[flume]
x = [0.0, 0.3]
z = [0.0, 0.15]
dx = 0.005
dz = 0.005
water = { regions = [ [[0.0, 0.0], [0.06, 0.0], [0.06, 0.12], [0.0, 0.12]] ] }
porous = [ { polygon = [[0.15, 0.0], [0.2, 0.0], [0.2, 0.1], [0.15, 0.1]], porosity = 0.4 } ]
probes = [ { name = "gauge", x = 0.07, z = 0.01 } ]
probe_every = 0.005
'''


def test_flume_results_probes_frames(tmp_path):
    """Snapshots exactly at k x 0.02 s, probes every 0.005 s (to rounding: measured 4e-18 s), the
    surge at the gauge, and the water volume conserved to 2e-6 of the initial (measured 3.5e-7)."""
    sim = Simulation(Scene.from_case(SMALL).build(), tmp_path / "r", log=lambda m: None)
    s = sim.run()
    with open_results(s.result) as res:
        assert res.status == "finished"
        t = res.times("flume/snapshots")
        assert np.array_equal(t, [0.0, 0.02, 0.04, 0.06]), f"snapshot times {t}"  # measured exactly equal
        F = res["flume/snapshots/F"]
        assert F.shape[1:] == (60, 30)
        pr = res.series("flume/probes/gauge")
        # t <= 0.06 s has an ulp of 7e-18 s: differences of correctly rounded k x 0.005 are within 1.4e-17
        assert np.allclose(np.diff(pr["time"]), 0.005, rtol=0.0, atol=3e-17), "probes on their own schedule (interpolated to their times between steps)"
        assert pr["eta"][0] == pytest.approx(0.0) and pr["eta"][-1] > 0.0, "the surge reaches the gauge"
        assert res["flume/snapshots/p"].attrs["units"] == "Pa"
        d = res.series("flume/diagnostics")
        assert np.abs(d["volume_error"]).max() < 2e-6, f"volume error {np.abs(d['volume_error']).max():.2e} of the initial volume"
    assert len(s.frames) == 3 and s.animation is not None


@pytest.mark.parametrize("momentum_time", ["euler", "adams_bashforth"])
def test_flume_restart_reproduces_the_run(tmp_path, momentum_time):
    """A run split by a checkpoint gives the uninterrupted run's fields bit for bit; with
    Adams-Bashforth that needs the last step's advection (F_ADV) and step in the checkpoint."""
    text = SMALL.replace("end_time = 0.06", "end_time = 0.04").replace(
        "dz = 0.005\n", f'dz = 0.005\nmomentum_time = "{momentum_time}"\n')
    assert momentum_time in text
    full = Simulation(Scene.from_case(text).build(), tmp_path / "full", log=lambda m: None).run()
    with open_results(full.result) as res:
        want = res.row("flume/snapshots", -1)
    half = text.replace("end_time = 0.04", "end_time = 0.02")
    Simulation(Scene.from_case(half).build(), tmp_path / "split", log=lambda m: None).run()
    second = Simulation.restart(tmp_path / "split" / "checkpoint.h5", tmp_path / "split", log=lambda m: None).run(0.04)
    with open_results(second.result) as res:
        got = res.row("flume/snapshots", -1)
    for k in ("F", "u", "w", "p"):
        assert np.array_equal(got[k], want[k]), f"restart changed {k}"


def test_porosity_frame_shows_solid_porous_and_clear(tmp_path):
    from tisim.render.model_frames import flume_frame

    o = options(obstacles=[{"polygon": [[0.0, 0.0], [1.0, 0.0], [1.0, 2.0], [0.0, 2.0]]}],
                porous=[{"polygon": [[2.0, 0.0], [3.0, 0.0], [3.0, 2.0], [2.0, 2.0]], "porosity": 0.4}])
    m = FlumeModel(o)
    fr = flume_frame(m.fields(), m.grid, m.porosity, (0.0, 4.0, 0.0, 2.0), quantity="porosity", vectors=False, options=o)
    img = fr.to_array()
    solid = img[fr.pixel(0.5, 1.0)][:3].astype(int)
    rubble = img[fr.pixel(2.5, 1.0)][:3].astype(int)
    clear = img[fr.pixel(3.5, 1.0)][:3].astype(int)
    assert solid[0] == solid[1] == solid[2] and solid[0] < 128, f"obstacles are drawn dark grey, got {solid}"
    assert clear.sum() > rubble.sum(), f"porosity 1 is drawn brighter than porosity 0.4: {clear}, {rubble}"
    assert rubble[0] != rubble[2], "rubble is coloured by its porosity, not grey"


def test_smagorinsky_eddy_viscosity_of_a_uniform_shear():
    """u = S z: |S| = sqrt(2 S_ij S_ij) = S, so nu_t = (C_s sqrt(dx dz))^2 S, to rounding (measured
    1.1e-15 relative, asserted 1e-14)."""
    import numpy as np

    from tisim.flume import momentum
    from tisim.flume.layout import C_NUT, F_U

    S, cs = 2.0, 0.15
    m = FlumeModel(parse(FlumeOptions, dict(x=[0.0, 2.0], z=[0.0, 1.0], dx=0.1, dz=0.05, top="wall",
                                            water={"level": 2.0}, eddy_viscosity="smagorinsky",
                                            smagorinsky_constant=cs)))
    X = m.X.to_numpy()
    X[F_U] = S * m.grid.zc()[None, :]
    m.X.from_numpy(X)
    momentum.predictor(m.C, m.X, m.Z, m.par, m.bc, m.X, 1e-4, 0.0, m.no_slip, m.left, m.right, m.top, True, m.advective,
                       False, m.serial, m.dims)
    nut = m.C.to_numpy()[C_NUT][5:15, 2:-2]
    want = cs ** 2 * 0.1 * 0.05 * S
    assert np.allclose(nut, want, rtol=1e-14, atol=0.0), f"nu_t {nut.mean():.4g}, largest relative error {np.abs(nut / want - 1).max():.2e}"


def test_probe_values_between_steps_are_interpolated_linearly_in_time():
    """The run loop does not shorten the flume's step for probes; a probe time passed during a
    step gets the linear interpolation of the samples at the step's ends (to rounding: measured
    1.1e-15, asserted 1e-14)."""
    import numpy as np

    from tisim.flume.probes import Probes

    class Buf:
        buffer = []

    b = Buf()
    before = (1.0, np.array([[0.0, 1.0, 2.0, 3.0]]))
    now = (1.5, np.array([[1.0, 3.0, 2.0, -3.0]]))
    Probes.record_between(b, before, now, [1.1, 1.25, 1.5])
    assert [t for t, _ in b.buffer] == [1.1, 1.25, 1.5]
    close = dict(rtol=0.0, atol=1e-14)
    assert np.allclose(b.buffer[0][1], [[0.2, 1.4, 2.0, 1.8]], **close), f"at 1.1 s: {b.buffer[0][1]}"
    assert np.allclose(b.buffer[1][1], [[0.5, 2.0, 2.0, 0.0]], **close) and np.allclose(b.buffer[2][1], now[1], **close)
    Probes.record_between(b, None, now, [1.5])
    assert np.array_equal(b.buffer[-1][1], now[1]), "no earlier sample: the current values"
