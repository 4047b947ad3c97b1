"""Stiff and extreme flume cases: run stably, or stop with a message saying where and when."""
import numpy as np
import pytest

from tisim.flume.layout import C_F
from tisim.flume.model import FlumeError, FlumeModel
from tisim.flume.options import FlumeOptions
from tisim.options import CaseError, GuardOptions, parse
from tisim.scene import Scene
from tisim.simulation import Simulation, SimulationError

A = 0.05715
BREAK = dict(x=[0.0, 0.3], z=[0.0, 0.15], dx=0.005, dz=0.005, time={"safety": 0.1},
             water={"regions": [[[0.0, 0.0], [0.06, 0.0], [0.06, 0.12], [0.0, 0.12]]]})


@pytest.mark.parametrize("n", [0.02, 0.999])
@pytest.mark.parametrize("law", ["sakakiyama", "van_gent"])
def test_dam_break_into_rubble_of_extreme_porosity(n, law):
    opts = dict(BREAK, porous=[{"polygon": [[0.12, 0.0], [0.2, 0.0], [0.2, 0.15], [0.12, 0.15]], "porosity": n,
                                "resistance": law, "d50": 0.01}])
    m = FlumeModel(parse(FlumeOptions, opts))

    def energies():
        f = m.fields()
        uc = 0.5 * (f["u"][:-1] + f["u"][1:])
        wc = 0.5 * (f["w"][:, :-1] + f["w"][:, 1:])
        vol = f["F"] * f["gv"] * m.grid.dx * m.grid.dz
        return 0.5 * 1000 * np.sum(vol * (uc ** 2 + wc ** 2)), 1000 * 9.81 * np.sum(vol * m.grid.zc()[None, :])

    _, pe0 = energies()
    worst = 0.0
    while m.time < 0.4:
        m.step()
        m.check(GuardOptions())
        ke, pe = energies()
        worst = max(worst, (ke + pe) / pe0)
    d = m.diagnostics()
    assert abs(d["volume_error"]) < 1e-3, f"porosity {n}: volume error {d['volume_error']:.2e}"
    # bounded, not conserved: the splash up the far wall gains up to ~5 % with the 80 % central
    # advection of CADMAS's blend 0.2 (0.2 % with pure upwind); measured in docs/flume.md
    assert worst < 1.10, f"porosity {n}: kinetic + potential energy grew to {worst:.4f} of the initial"
    F = m.fields()["F"]
    assert F.min() >= 0.0 and F.max() <= 1.0


def test_column_taller_than_the_tank_is_refused_before_allocation():
    opts = dict(BREAK, water={"regions": [[[0.0, 0.0], [0.06, 0.0], [0.06, 0.2], [0.0, 0.2]]]})
    with pytest.raises(CaseError) as err:
        parse(FlumeOptions, opts)
    assert err.value.problems == ["water: the water reaches z = 0.2 m, above the top of the flume (z_max = 0.15 m); "
                                  "raise flume.z or lower the water"]


def test_column_filling_a_closed_tank_runs():
    """A lidded tank filled to the lid (no air at all): the pressure needs no free surface (open side)."""
    m = FlumeModel(parse(FlumeOptions, dict(BREAK, top="wall", right="open", water={"level": 1.0})))
    for _ in range(20):
        m.step()
    assert m.diagnostics()["max_speed"] < 1e-6


def test_fixed_step_above_the_stability_limit_stops_with_the_limit(tmp_path):
    text = f'''
[run]
end_time = 0.3
progress = "none"
[flume]
x = [0.0, 0.3]
z = [0.0, 0.15]
dx = 0.005
dz = 0.005
time = {{ dt = 0.01 }}
water = {{ regions = [ [[0.0, 0.0], [0.06, 0.0], [0.06, 0.12], [0.0, 0.12]] ] }}
'''
    sim = Simulation(Scene.from_case(text).build(), tmp_path / "o", log=lambda m: None)
    with pytest.raises(SimulationError, match=r"flume.time.dt = 0.01 s is above the stability limit: the flux "
                                              r"Courant number reached .* > 1 at t = .* s \(step \d+\); use dt <= "):
        sim.run()


def test_nan_is_reported_with_its_cell():
    m = FlumeModel(parse(FlumeOptions, BREAK))
    m.step()
    C = m.C.to_numpy()
    C[C_F, 7, 3] = np.nan
    m.C.from_numpy(C)
    m.critical_dt()
    with pytest.raises(FlumeError, match=r"NaN or Inf in the flume at cell \(7, 3\) = \(0.0375, 0.0175\) m at t = "):
        m.check(GuardOptions())


@pytest.mark.slow
def test_five_metre_wave_breaks_on_the_revetment_and_overtops_into_the_damped_basin():
    """H = 5 m, T = 7 s (far above the paper's 3 m) on the paper's section (coarse flume):
    it breaks on the slope and overtops the crest at +4 m into the basin with the damping zone.
    The run stays stable: water volume within 0.1 %, speeds bounded, and the basin fills then
    drains through the porous mound instead of reflecting the water back."""
    import tisim
    from tisim.case import load_case
    from tisim.flume.model import FlumeModel

    tisim.init()
    o = load_case("revetment_waves", overrides={"flume": {"dx": 2.0, "dz": 0.5, "waves": {"height": 5.0}}}).options
    fl = FlumeModel(o.flume)
    g = fl.grid
    basin = g.xc() > 356.67
    def basin_volume():
        f = fl.fields()
        return float(np.sum((f["F"] * f["gv"])[basin]) * g.dx * g.dz)
    v0 = basin_volume()
    most, fastest = v0, 0.0
    while fl.time < 12 * 7.0:
        fl.advance(50)
        d = fl.check(o.guards)
        fastest = max(fastest, d["max_speed"])
        most = max(most, basin_volume())
    d = fl.check(o.guards)
    assert abs(d["volume_error"]) < 1e-3, f"water volume changed by {d['volume_error']:.2e}"
    assert fastest < 25.0, f"largest water speed {fastest:.3g} m/s: bounded (breaking bores, not a blow-up)"
    assert most > v0 + 5.0, f"the 5 m waves overtop the crest: basin volume {v0:.1f} -> at most {most:.1f} m^2"
    fl.release()
