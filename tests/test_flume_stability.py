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
def test_dam_break_into_rubble_of_extreme_porosity(n, law, record_property):
    """A dam break into a rubble block of porosity 0.02 or 0.999 (both resistance laws), 0.4 s:
    runs, keeps its volume within 1e-3 (measured 1.7e-5 to 1.7e-4), F stays in [0, 1], and the
    kinetic + potential energy never exceeds its initial value by more than 1e-3 of it."""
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
    record_property("volume error", f"{d['volume_error']:.1e}")
    record_property("largest (KE + PE) / E0 - 1", f"{worst - 1:.1e}")
    assert abs(d["volume_error"]) < 1e-3, f"porosity {n}: volume error {d['volume_error']:.2e}"
    # an earlier flume (before the second-order VOF surface flux) rose by up to ~5 % in the splash
    # up the far wall, which this bound catches.  With the leapfrog step (2026-12-21) the energy
    # read after a step exceeds the initial one where the front meets the block of porosity 0.02
    # (t = 0.081 s, the step collapsing): 3.6e-4 (Sakakiyama) and 1.7e-4 (van Gent) at the
    # automatic step's safety 0.1; 6.8e-4 / 2.7e-4 at 0.2 and 9.8e-5 / 1.1e-5 at 0.05, so it is
    # the step's discretisation error and falls with it, not a growth; porosity 0.999 stays within
    # 1e-4 of it (the symplectic Euler step before kept all four under it: 1 - 5.6e-5)
    assert worst < 1.0 + 1e-3, f"porosity {n}: kinetic + potential energy grew to {worst:.6f} of the initial"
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


def test_runaway_is_reported_with_its_face_and_the_stable_step():
    """A water speed past guards.max_speed stops the run with the face where it is (x, z of the
    face) and, under the automatic step at the default Courant 0.4, a smaller step to try
    (docs/waves.md)."""
    from tisim.flume.layout import F_U

    m = FlumeModel(parse(FlumeOptions, dict(BREAK, time={"safety": 0.4})))
    m.step()
    X = m.X.to_numpy()
    X[F_U, 5, 2] = 80.0
    m.X.from_numpy(X)
    m.critical_dt()
    x, z = m.grid.xf()[5], m.grid.zc()[2]
    with pytest.raises(FlumeError, match=rf"runaway flow: speed 80 m/s at t = .* s \(step 1\), u = 80 m/s at the "
                                         rf"x-face \({x:.4g}, {z:.4g}\) m, above guards.max_speed = 50 m/s; a smaller "
                                         rf"step than flume.time.safety = 0.4 may hold it: try 0.2"):
        m.check(GuardOptions())


@pytest.mark.parametrize("form, bits", [("advective", 3), ("advective_u", 1), ("conservative", 0)])
def test_surface_momentum_of_a_uniform_stream_has_no_spurious_source(form, bits):
    """A uniform stream over a surface row of alternating liquid (F = 0.7) and surface cells
    (F = 0.3), each surface cell's far faces carrying a velocity that is not solenoidal there (as
    extended velocities are).  u.grad u = 0 in a uniform stream, so the advective form must keep
    the stream to round-off: u~ = U on the row's u-faces (u = U, w only on the surface cells'
    tops), and w~ = W - g dt on the z-faces below the surface cells (w = W, u only on their
    right sides; the liquid cells' sides are interior faces and are not checked).  The flux form adds the hidden source -dt V div, div the face volume's divergence =
    half the surface cell's: the term that made steep crests run away (docs/waves.md).  Each form
    (the default "advective", u-faces only, the flux form) against its closed form."""
    import tisim
    from tisim.flume import momentum
    from tisim.flume.layout import F_U, F_UT

    tisim.init()
    dx = dz = 0.01
    m = FlumeModel(parse(FlumeOptions, dict(x=[0.0, 0.2], z=[0.0, 0.1], dx=dx, dz=dz, viscosity=0.0,
                                            surface_momentum=form, water={"level": 0.05})))
    assert m.advective == bits
    nx, ks, dt, g = m.grid.nx, 5, 0.01, 9.81
    surface = np.arange(nx) % 2 == 1
    far = np.where(surface, 0.2 * (1.0 + np.arange(nx) / nx), 0.0)  # on surface cells only

    def predict(u, w, u_row=None, w_row=None):
        C, X, Z = m.C.to_numpy(), m.X.to_numpy(), m.Z.to_numpy()
        C[C_F, :, ks] = np.where(surface, 0.3, 0.7)
        C[C_F, :, ks + 1:] = 0.0
        X[F_U], Z[F_U] = u, w
        X[F_U, 0] = X[F_U, nx] = 0.0  # the side walls
        if u_row is not None:
            X[F_U, :, ks] = u_row
        if w_row is not None:
            Z[F_U, :, ks + 1] = w_row
        m.C.from_numpy(C), m.X.from_numpy(X), m.Z.from_numpy(Z)
        momentum.predictor(m.C, m.X, m.Z, m.par, m.bc, m.X, dt, 0.0, m.no_slip, m.left, m.right, m.top, m.smagorinsky,
                           m.advective, False, m.serial, m.dims)   # no face forces (S unused)
        return m.X.to_numpy()[F_UT], m.Z.to_numpy()[F_UT]

    def check(name, got, want, stream):
        err = np.max(np.abs(got - want))
        assert err < 1e-12 * stream, (f"{form}: {name} on the surface row departs from its closed form by {err:.3g} "
                                      f"m/s (the uniform stream's spurious acceleration there: "
                                      f"{np.max(np.abs(got - want)) / dt:.3g} m/s^2)")

    U, W = 0.5, 0.3
    ut, _ = predict(U, 0.0, w_row=far)
    div = 0.5 * (far[1:nx - 2] + far[2:nx - 1]) / dz  # face i (2 .. nx-2, clear of the walls): cells i-1, i
    check("u~", ut[2:nx - 1, ks], U - (0.0 if bits & 1 else dt * U * div), U)
    # w-faces at the bottom of the surface row; u = U_i + far on its sides: the surface cell's divergence
    u_row = np.zeros(nx + 1)
    u_row[1:nx + 1] = np.where(surface, far, 0.0)  # the right face of each surface cell
    _, wt = predict(0.0, W, u_row=u_row)
    i = np.arange(1, nx - 1, 2)  # z-faces (i, ks) below a surface cell (the liquid cells' are interior faces)
    div_w = 0.5 * (u_row[i + 1] - u_row[i]) / dx  # their volumes: cells (i, ks-1) liquid and (i, ks)
    check("w~", wt[i, ks], W - g * dt - (0.0 if bits & 2 else dt * W * div_w), W)
    if not bits & 1:
        assert np.max(np.abs(ut[2:nx - 1, ks] - U)) > 0.1 * dt * U * np.max(div), "the flux form shows the source"


@pytest.mark.slow
def test_five_metre_wave_breaks_on_the_revetment_and_overtops_into_the_damped_basin(record_property):
    """H = 5 m, T = 7 s (far above the paper's 3 m) on the paper's section (coarse flume, 12
    periods, the default step, flux Courant 0.4; it ran away at 52 s, 62 m/s, with the flux form
    of the surface momentum, docs/waves.md): it overtops the crest at +4 m into the basin with the damping zone, and the basin
    drains through the porous mound between overtoppings.  Asserted: water volume within 1e-3,
    the largest water speed below 25 m/s (breaking bores, not a blow-up), the basin gains more
    than 5 m^2/m at its fullest, and in the last two periods its volume falls by more than
    0.5 m^2/m at least once (draining, not filling up)."""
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
    late = []  # (time, basin volume) over the last two periods
    while fl.time < 12 * 7.0:
        fl.advance(50)
        d = fl.check(o.guards)
        fastest = max(fastest, d["max_speed"])
        v = basin_volume()
        most = max(most, v)
        if fl.time > 10 * 7.0:
            late.append(v)
    d = fl.check(o.guards)
    late = np.array(late)
    drop = float(np.max(np.maximum.accumulate(late) - late)) if late.size else 0.0
    record_property("volume error", f"{d['volume_error']:.1e}")
    record_property("largest speed (m/s)", round(fastest, 2))
    record_property("basin gain at its fullest (m2/m)", round(most - v0, 2))
    record_property("largest basin fall, last 2 periods (m2/m)", round(drop, 2))
    assert abs(d["volume_error"]) < 1e-3, f"water volume changed by {d['volume_error']:.2e}"
    assert fastest < 25.0, f"largest water speed {fastest:.3g} m/s: bounded (breaking bores, not a blow-up)"
    assert most > v0 + 5.0, f"the 5 m waves overtop the crest: basin volume {v0:.1f} -> at most {most:.1f} m^2"
    assert drop > 0.5, f"the basin drains between overtoppings: its largest fall in the last two periods is {drop:.2f} m^2/m"
    fl.release()
