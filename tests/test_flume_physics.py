"""The porous VOF flume against closed forms and published data (validation.md sections 3-4)."""
import dataclasses
import math

import numpy as np
import pytest

from tisim.case import load_case
from tisim.diagnostics.free_surface import column_surface, rms_against, surge_front
from tisim.diagnostics.reference_data import LIN1998, MM1_T, MM1_Z, MM2_H, MM2_T, MM2_TAU, MM2_Z
from tisim.flume.model import FlumeModel
from tisim.flume.options import FlumeOptions
from tisim.options import parse

G = 9.81


def flume(**kw):
    return FlumeModel(parse(FlumeOptions, kw))


def run_to(m, t):
    while m.time < t - 1e-12:
        m.step(min(m.dt, t - m.time))


# (CG tolerance, bound): at the default 1e-7 the solve stops with the velocities at up to 7.1e-12 m/s
# and the pressure 3.3e-12 off hydrostatic (measured); at 1e-9 both are at round-off (5.6e-14, 5.9e-14):
# the hydrostatic state is the discrete solution, what is left is where CG stops.
@pytest.mark.parametrize("tolerance, bound", [(None, 3e-11), (1e-9, 3e-13)])
@pytest.mark.parametrize("porous", [False, True])
def test_tank_at_rest_stays_at_rest_and_hydrostatic(porous, tolerance, bound, record_property):
    """10 s at rest, with and without a porous block crossing the surface: the velocities stay at
    rest and the pressure is rho g depth, to ``bound`` (above), and the volume is kept to 3e-13
    (measured 1.5e-14, 3.0e-14)."""
    over = {"flume": {}}
    if not porous:
        over["flume"]["porous"] = []
    if tolerance is not None:
        over["flume"]["solver"] = {"tolerance": tolerance}
    case = load_case("still_tank", overrides=over)
    m = FlumeModel(case.options.flume)
    run_to(m, 10.0)
    f = m.fields()
    umax = max(np.abs(f["u"]).max(), np.abs(f["w"]).max())
    zc = m.grid.zc()
    deep = zc < 2.0 - 2 * m.grid.dz  # cells below the surface cell
    want = 1000.0 * G * (2.0 - zc[deep])
    err = np.abs(f["p"][:, deep] - want) / want
    vol = m.diagnostics()["volume_error"]
    record_property("max |u|, |w| (m/s)", f"{umax:.1e}")
    record_property("pressure error (relative)", f"{err.max():.1e}")
    record_property("volume error", f"{vol:.1e}")
    assert umax < bound, f"a tank at rest must stay at rest: max |u| = {umax:.2e} m/s after 10 s (CG tolerance {tolerance})"
    assert err.max() < bound, f"pressure must be rho g depth; worst {err.max():.3g} relative (CG tolerance {tolerance})"
    assert abs(vol) < 3e-13, f"volume error {vol:.2e}"


def seiche(a, dz=0.01, time=None, periods=20, **flume_options):
    """The fourth mode of a 1 m deep tank two wavelengths long (kh = 1.9), eta = a cos(k x) at
    rest at t = 0, L/40 x dz cells, run for ``periods`` periods with the flume time options
    ``time`` (default: the automatic step up to T/40).  Returns the mean zero-up-crossing period
    at the wall [s], the linear theory's T [s], the crest-to-trough height at the wall in each
    period over 2a ("kept"), the mean step and the volume error."""
    kh, depth = 1.9, 1.0
    k = kh / depth
    L = 2 * math.pi / k
    T = 2 * math.pi / math.sqrt(G * k * math.tanh(kh))
    dx = L / 40
    xs = np.linspace(0.0, 2 * L, 161)
    top = [[float(x), float(a * math.cos(k * x))] for x in xs[::-1]]
    m = flume(x=[0.0, 80 * dx], z=[-depth, 0.15], dx=dx, dz=dz, time=time or {"dt_max": T / 40}, **flume_options,
              water={"regions": [[[0.0, -depth], [80 * dx, -depth]] + top]},
              probes=[{"name": "wall", "x": 0.5 * dx}])
    ts, e = [], []
    while m.time < periods * T:
        m.step()
        ts.append(m.time)
        e.append(m.probes.read(m)[0, 0])
    ts, e = np.array(ts), np.array(e) - np.mean(e)
    up = np.nonzero((e[:-1] < 0) & (e[1:] >= 0))[0]
    tc = ts[up] - e[up] * (ts[up + 1] - ts[up]) / (e[up + 1] - e[up])
    kept = [float(np.ptp(e[(ts >= p * T) & (ts < (p + 1) * T)]) / (2 * a)) for p in range(periods)]
    out = dict(period=float(np.diff(tc).mean()), T=T, kept=kept, mean_dt=m.time / m.step_count,
               volume_error=m.diagnostics()["volume_error"])
    m.release()
    return out


@pytest.mark.parametrize("a, surface_flux", [(0.025, "van_leer"), (0.05, "van_leer"), (0.05, "fromm")])
def test_standing_wave_in_a_closed_tank_keeps_its_period_and_height(a, surface_flux, record_property):
    """A seiche: the fourth mode of a 1 m deep tank two wavelengths long (kh = 1.9, the paper's),
    eta = a cos(k x) at rest at t = 0, L/40 x 0.01 m cells.  Over 20 periods the period is the
    linear theory's, 2 pi / sqrt(g k tanh kh), within 0.5 % (measured 0.08 % at a = 0.025 m),
    the crest-to-trough height at the wall keeps 90 % of 2a in the last period, and the volume
    is kept to 1e-7.  Measured 2026-12-21 (leapfrog step): 97.7 % at a = 0.025 m (2.5 dz) and
    93.2 % at a = 0.05 m (5 dz, a steepness of 3 %, far from breaking) with the van Leer surface
    flux; 95.8 % at 0.05 m with vof_parallel_flux = "fromm", whose unlimited slope does not
    flatten the crest each step (docs/waves.md)."""
    r = seiche(a, vof_parallel_flux=surface_flux)
    period, T, last, vol = r["period"], r["T"], r["kept"][-1], r["volume_error"]
    record_property("period error", f"{100 * (period / T - 1):+.3f} %")
    record_property("height kept, last period", round(float(last), 3))
    record_property("volume error", f"{vol:.1e}")
    assert abs(period / T - 1) < 5e-3, f"seiche period {period:.4f} s, linear theory {T:.4f} s"
    assert last > 0.9, f"the standing wave kept {100 * last:.1f} % of its height over 20 periods"
    assert abs(vol) < 1e-7, f"volume error {vol:.2e}"


def taylor_green(n, t_end=20.0, U=0.1, nu=1e-3, **flume_options):
    """The Taylor-Green vortex u = U sin(k x) cos(k z), w = -U cos(k x) sin(k z), k = pi / L, in a
    closed 1 m box of slip walls full of water (no gravity), n x n cells, to ``t_end``.  It is
    an exact solution of the Navier-Stokes equations whose pressure balances the advection and
    whose kinetic energy decays as exp(-4 nu k^2 t); returns the kinetic energy over the closed
    form's, minus 1, and the RMS error of u over U.  The velocities are those at the last
    step's middle (the leapfrog), compared with the closed form there."""
    from tisim.flume.layout import F_U

    k = math.pi
    m = flume(x=[0.0, 1.0], z=[0.0, 1.0], dx=1.0 / n, dz=1.0 / n, top="wall", gravity=0.0, viscosity=nu,
              water={"level": 2.0}, **flume_options)
    g = m.grid
    X, Z = m.X.to_numpy(), m.Z.to_numpy()
    X[F_U] = U * np.sin(k * g.xf())[:, None] * np.cos(k * g.zc())[None, :]
    Z[F_U] = -U * np.cos(k * g.xc())[:, None] * np.sin(k * g.zf())[None, :]
    m.X.from_numpy(X), m.Z.from_numpy(Z)

    def energy(f):
        return 0.5 * (np.sum(f["u"] ** 2) + np.sum(f["w"] ** 2)) * g.dx * g.dz

    e0 = energy(m.fields())
    run_to(m, t_end)
    t_u = m.time - 0.5 * m.last_dt
    f = m.fields()
    decay = math.exp(-2 * nu * k * k * t_u)
    u_exact = X[F_U] * decay
    return energy(f) / (e0 * decay ** 2) - 1, float(np.sqrt(np.mean((f["u"] - u_exact) ** 2)) / U)


def test_taylor_green_vortex_decays_at_the_viscous_rate(record_property):
    """The momentum advection's own dissipation, free of surfaces: the Taylor-Green vortex
    (above) over two turnover times L/U.  Its kinetic energy follows exp(-4 nu k^2 t), less what
    the scheme dissipates, which falls with the cell (the donor blend's upwind part is first
    order in dx).  Measured (2026-12-21): the default (CADMAS's forward Euler, blend 0.2) -12.9 %
    on 16 x 16 cells and -6.9 % on 32 x 32, asserted within 10 % on 32 x 32; Adams-Bashforth
    (momentum_time = "adams_bashforth", blend 0.02) -1.26 % and -0.74 %, asserted within 1.5 %,
    and at least 4x less than the default (measured 9x)."""
    rows = {}
    for name, over in (("default", {}), ("adams_bashforth", {"momentum_time": "adams_bashforth"})):
        coarse, _ = taylor_green(16, **over)
        fine, err = taylor_green(32, **over)
        rows[name] = fine
        record_property(f"{name}: kinetic energy / closed form - 1, 16^2 / 32^2", f"{coarse:+.2e} / {fine:+.2e}")
        record_property(f"{name}: RMS error of u / U, 32^2", f"{err:.2e}")
        bound = 0.10 if name == "default" else 0.015
        assert abs(fine) < bound, f"{name}: the vortex's kinetic energy departs from the viscous decay by {100 * fine:+.2f} %"
        assert err < 0.5 * bound, f"{name}: u departs from the closed form by {100 * err:.2f} % of U (RMS)"
        assert abs(coarse) > 1.5 * abs(fine), \
            f"{name}: the scheme's dissipation does not fall with the cell: {coarse:+.2e} at 16^2, {fine:+.2e} at 32^2"
    assert abs(rows["default"]) > 4 * abs(rows["adams_bashforth"]), \
        f"Adams-Bashforth should dissipate far less than forward Euler with blend 0.2 ({rows['adams_bashforth']:+.2e} against {rows['default']:+.2e})"


def dam_break(n2, cells_per_a=20):
    a = 0.05715
    h = a / cells_per_a
    return flume(x=[0.0, 7 * a], z=[0.0, (n2 + 0.5) * a], dx=h, dz=h, time={"safety": 0.1},
                 water={"regions": [[[0.0, 0.0], [a, 0.0], [a, n2 * a], [0.0, n2 * a]]]}), a


def front_history(m, a, n2, t_end):
    ts, zs, hs = [], [], []
    while m.time < t_end:
        m.step()
        f = m.fields()
        ts.append(m.time)
        zs.append(surge_front(f["F"], m.grid) / a)
        hs.append(f["F"][0].sum() * m.grid.dz / (n2 * a))
    return np.array(ts), np.array(zs), np.array(hs)


GATE_SHIFT = 0.175  # dimensionless T added to the simulation for the experiment's finite gate removal (Lethe's value, validation.md section 3)
TAU_END = 7.5        # the last wall height of Martin & Moyce's Table 6 is at tau = 7.40


def best_shift(T, Z, Td, Zd):
    """Time shift (dimensionless) that minimises the largest relative front error for 0.8 <= T <= 3
    (reported for information; the assertions use the literature's fixed GATE_SHIFT)."""
    sel = (Td >= 0.8) & (Td <= 3.0)
    shifts = np.linspace(0.0, 0.6, 121)
    errs = [np.abs(np.interp(Td[sel] - s, T, Z) / Zd[sel] - 1).max() for s in shifts]
    k = int(np.argmin(errs))
    return shifts[k], errs[k]


def front_error(T, Z, Td, Zd, shift):
    """Largest relative front error against the data for 0.8 <= T <= 3, the simulation shifted by ``shift``."""
    sel = (Td >= 0.8) & (Td <= 3.0)
    return float(np.abs(np.interp(Td[sel] - shift, T, Z) / Zd[sel] - 1).max())


@pytest.fixture(scope="module")
def dam_break_a20():
    """n^2 = 2 at a/20 (140 x 50 cells) until tau = 7.5: front and wall height histories, and the
    volume error at T = 3.3 (before the surge reaches the far wall at Z = 7) and at the end."""
    m, a = dam_break(2)
    t1, Z1, H1 = front_history(m, a, 2, 3.3 / math.sqrt(2 * G / a))
    vol_early = m.diagnostics()["volume_error"]
    t2, Z2, H2 = front_history(m, a, 2, TAU_END / math.sqrt(G / a))
    return m, np.concatenate([t1, t2]) * math.sqrt(G / a), np.concatenate([Z1, Z2]), np.concatenate([H1, H2]), vol_early


def test_dam_break_residual_height_at_the_wall_martin_moyce_n2_2(dam_break_a20, record_property):
    """Residual height at the wall H = eta/(2a) against all of Martin & Moyce's Table 6 (tau = 0.56
    to 7.40), no time shift: within 0.03 (of 2a; the table's steps are 0.056).  Measured worst
    0.025 at a/20.  Water volume: within 3e-6 until T = 3.3, before the surge meets the far wall
    (measured 2.6e-7); by tau = 7.5, after it has splashed up and off that wall, 1.1e-3 is lost
    (8e-5 by tau = 4.3; F clipped in the spray), above the 1e-3 the wave cases keep: asserted
    within 2e-3 so that a larger loss fails."""
    m, tau, _, H, vol_early = dam_break_a20
    herr = float(np.abs(np.interp(MM2_TAU, tau, H) - MM2_H).max())
    vol = m.diagnostics()["volume_error"]
    record_property("wall height worst error (of 2a)", round(herr, 4))
    record_property("volume error T 3.3, tau 7.5", f"{vol_early:.1e}, {vol:.1e}")
    assert herr < 0.03, f"residual height at the wall within 0.03 (of 2a) of Table 6 for tau <= 7.4: worst {herr:.3f}"
    assert abs(vol_early) < 3e-6, f"water volume conserved until the surge meets the far wall: {vol_early:.2e}"
    assert abs(vol) < 2e-3, f"water volume after the splash off the far wall: {vol:.2e}"


@pytest.mark.xfail(strict=True, reason="the simulated front runs ahead of Martin & Moyce after the literature's "
                                       "gate shift (T + 0.175); figures recorded by the test, docs/validation.md")
def test_dam_break_surge_front_martin_moyce_n2_2(dam_break_a20, record_property):
    """n^2 = 2 (validation.md section 3, [V]): surge front within 5 % of Table 2 for 0.8 <= T <= 3
    with the simulation shifted by the fixed T = 0.175 for the gate's removal (Lethe).  The best
    free shift and the unshifted error are recorded beside it."""
    _, tau, Z, _, _ = dam_break_a20
    T = tau * math.sqrt(2.0)
    err = front_error(T, Z, MM2_T, MM2_Z, GATE_SHIFT)
    shift, best = best_shift(T, Z, MM2_T, MM2_Z)
    record_property("front error, shift 0.175", f"{100 * err:.1f} %")
    record_property("front error, no shift", f"{100 * front_error(T, Z, MM2_T, MM2_Z, 0.0):.1f} %")
    record_property("best free shift", f"{shift:.3f} ({100 * best:.1f} %)")
    record_property("lead at Z = 2.11, 4.11 (tau)", f"{front_lead(tau, Z, MM2_T / math.sqrt(2.0), MM2_Z, 2.11):.2f}, "
                                                    f"{front_lead(tau, Z, MM2_T / math.sqrt(2.0), MM2_Z, 4.11):.2f}")
    assert err < 0.05, f"surge front within 5 % of Martin & Moyce for 0.8 <= T <= 3 after the 0.175 shift: worst {100 * err:.1f} %"


def front_lead(tau, Z, Td_tau, Zd, Zq):
    """How much earlier (dimensionless tau = t sqrt(g/a)) the simulated front reaches Z = Zq than the data."""
    k = int(np.argmax(Z >= Zq))
    t_model = tau[k - 1] + (Zq - Z[k - 1]) * (tau[k] - tau[k - 1]) / (Z[k] - Z[k - 1])
    return float(np.interp(Zq, Zd, Td_tau) - t_model)


@pytest.mark.xfail(strict=True, reason="the square column's data decelerate after Z ~ 2 more than any constant shift "
                                       "allows: the simulation's lead grows from 0.15 to 0.38 tau (n^2 = 2: a constant "
                                       "0.18-0.22); 9.0 % after the 0.175 shift, 6.8 % after the best (figures recorded; "
                                       "docs/flume.md)")
def test_dam_break_front_martin_moyce_n2_1(record_property):
    """n^2 = 1 (data digitised from a secondary source, validation.md [S]): front within 5 % for
    0.8 <= T <= 3 after the 0.175 gate shift.  Recorded beside it: the best free shift and the
    simulation's lead at Z = 2.11 and 4.11 (in tau), which for n^2 = 2 is a constant gate delay."""
    m, a = dam_break(1)
    ts, Z, _ = front_history(m, a, 1, 3.2 / math.sqrt(G / a))
    T = ts * math.sqrt(G / a)
    err = front_error(T, Z, MM1_T, MM1_Z, GATE_SHIFT)
    shift, best = best_shift(T, Z, MM1_T, MM1_Z)
    record_property("front error, shift 0.175", f"{100 * err:.1f} %")
    record_property("front error, no shift", f"{100 * front_error(T, Z, MM1_T, MM1_Z, 0.0):.1f} %")
    record_property("best free shift", f"{shift:.3f} ({100 * best:.1f} %)")
    record_property("lead at Z = 2.11, 4.11 (tau)",
                    f"{front_lead(T, Z, MM1_T, MM1_Z, 2.11):.2f}, {front_lead(T, Z, MM1_T, MM1_Z, 4.11):.2f}")
    assert err < 0.05, f"n^2 = 1 front: worst {100 * err:.1f} % after the 0.175 shift"


@pytest.fixture(scope="module")
def dam_break_grids():
    """n^2 = 2 on three grids (a/10, a/20, a/40) until tau = 7.5."""
    out = {}
    for n in (10, 20, 40):
        m, a = dam_break(2, n)
        ts, Z, H = front_history(m, a, 2, TAU_END / math.sqrt(G / a))
        out[n] = (ts * math.sqrt(G / a), Z, H, m.diagnostics()["volume_error"])
        m.release()
    return out


@pytest.mark.slow
def test_dam_break_wall_height_under_grid_refinement(dam_break_grids, record_property):
    """The wall height on a/10, a/20, a/40: within 0.03 of Table 6 on each grid, and the
    successive differences between grids shrink (the solution converges)."""
    tq = np.linspace(0.56, 7.4, 200)
    h = {n: np.interp(tq, g[0], g[2]) for n, g in dam_break_grids.items()}
    errs = {n: float(np.abs(np.interp(MM2_TAU, g[0], g[2]) - MM2_H).max()) for n, g in dam_break_grids.items()}
    d1, d2 = float(np.abs(h[20] - h[10]).max()), float(np.abs(h[40] - h[20]).max())
    for n in (10, 20, 40):
        record_property(f"wall height error a/{n}", round(errs[n], 4))
    record_property("|a/20 - a/10|, |a/40 - a/20|", f"{d1:.4f}, {d2:.4f}")
    assert max(errs.values()) < 0.03, f"wall height errors {errs} (of 2a): within 0.03 on every grid"
    assert d2 < d1, f"grid differences grow: {d1:.4f} -> {d2:.4f}: the wall height does not converge"


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="the surge front gets faster with each refinement (the thin tongue at the bed "
                                       "is resolved better): successive differences grow; figures recorded")
def test_dam_break_front_under_grid_refinement(dam_break_grids, record_property):
    """The surge front on a/10, a/20, a/40 (0.8 <= T <= 3, gate shift 0.175): the successive
    differences between grids shrink and the error against Table 2 does not grow."""
    Tq = np.linspace(0.8, 3.0, 45)
    z = {n: np.interp(Tq - GATE_SHIFT, g[0] * math.sqrt(2.0), g[1]) for n, g in dam_break_grids.items()}
    errs = {n: front_error(g[0] * math.sqrt(2.0), g[1], MM2_T, MM2_Z, GATE_SHIFT) for n, g in dam_break_grids.items()}
    d1, d2 = float(np.abs(z[20] - z[10]).max()), float(np.abs(z[40] - z[20]).max())
    for n in (10, 20, 40):
        record_property(f"front error a/{n}", f"{100 * errs[n]:.1f} %")
    record_property("|a/20 - a/10|, |a/40 - a/20| (Z)", f"{d1:.3f}, {d2:.3f}")
    assert d2 < d1 and errs[40] <= errs[20] <= errs[10], (
        f"front: grid differences {d1:.3f} -> {d2:.3f}, errors {errs}: no convergence towards the data")


def porous_dam_break_rms(dx=0.01, dz=None, rock=None):
    """RMS (m) of the surface against Lin (1998) at the five published times, and the surfaces
    (whole cells in the 0.89 m x 0.58 m tank: the 20 mm grid is 0.89/45 x 0.02 m).  ``rock``:
    overrides of the crushed-rock zone's options (e.g. inertia_coefficient)."""
    case = load_case("porous_dam_break", overrides={"flume": {"dx": dx, "dz": dz or dx}})
    o = case.options.flume
    if rock:
        o = dataclasses.replace(o, porous=tuple(dataclasses.replace(z, **rock) for z in o.porous))
    m = FlumeModel(o)
    out, surf = {}, {}
    for t in sorted(LIN1998):
        run_to(m, t)
        surf[t] = (m.grid.xc(), column_surface(m.fields()["F"], m.grid))
        out[t] = rms_against(LIN1998[t], *surf[t])
    return out, m, surf


@pytest.fixture(scope="module")
def lin1998():
    return porous_dam_break_rms()


@pytest.mark.parametrize("t", [1.15, 1.55, 1.95])
def test_porous_dam_break_free_surface_lin1998(lin1998, t, record_property):
    """Crushed rock (D50 15.9 mm, n = 0.49), van Gent resistance with alpha = 500, beta = 2.0
    (Jensen et al. 2014, as validation.md quotes them; not tuned here), 10 mm cells.  RMS of the
    surface against the lab points under the 10 mm target; volume within 1e-3."""
    rms, m, _ = lin1998
    record_property("RMS (mm)", round(1000 * rms[t], 2))
    assert rms[t] < 0.010, f"t = {t} s: RMS {1000 * rms[t]:.1f} mm against Lin (1998)"
    assert abs(m.diagnostics()["volume_error"]) < 1e-3


@pytest.mark.xfail(strict=True, reason="the early inflow into the rock is too slow with a steady-flow resistance "
                                       "law: RMS above 10 mm at 0.35 s and 0.75 s; the literature's transient term (added "
                                       "mass, C_M 1.0 to 2.0) moves 0.35 s by 1.3 mm, the wrong way (figures recorded; docs/flume.md)")
def test_porous_dam_break_early_times_lin1998(lin1998, record_property):
    rms, _, _ = lin1998
    record_property("RMS 0.35 s, 0.75 s (mm)", f"{1000 * rms[0.35]:.1f}, {1000 * rms[0.75]:.1f}")
    assert rms[0.35] < 0.010 and rms[0.75] < 0.010


@pytest.fixture(scope="module")
def lin_grids():
    """Lin (1998) on 20, 10 and 5 mm cells (the 20 mm grid is 0.89/45 x 0.02 m: whole cells)."""
    return {dx: porous_dam_break_rms(dx, dz) for dx, dz in ((0.89 / 45, 0.02), (0.01, 0.01), (0.005, 0.005))}


@pytest.mark.slow
def test_porous_dam_break_fine_grid_meets_the_lab_from_1_15_s(lin_grids, record_property):
    """Lin (1998) on 20, 10 and 5 mm cells: on the 5 mm grid the RMS against the lab is under the
    10 mm target from 1.15 s on (measured 2026-12-20: 9.8, 7.4, 7.6 mm at 1.15, 1.55, 1.95 s)."""
    for dx in sorted(lin_grids, reverse=True):
        rms, m, _ = lin_grids[dx]
        record_property(f"RMS at {1000 * dx:.3g} mm (mm)", ", ".join(f"{1000 * rms[t]:.1f}" for t in sorted(LIN1998)))
    fine = lin_grids[0.005][0]
    assert all(fine[t] < 0.010 for t in (1.15, 1.55, 1.95)), f"5 mm cells: RMS {fine} m"


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="the late-time RMS moves by more than 1 mm from 10 to 5 mm cells since the "
                                       "advective surface momentum (2026-12-20): 5 mm 9.8, 7.4, 7.6 mm at 1.15, 1.55, "
                                       "1.95 s against 10 mm 9.5, 7.0, 5.9 (1.7 mm); and the 10 mm figures at 1.55 and "
                                       "1.95 s move by up to 1 mm with the pressure solve's tolerance and "
                                       "preconditioner alone (docs/flume.md), so a 1 mm test is at the noise")
def test_porous_dam_break_rms_under_grid_refinement(lin_grids, record_property):
    """Lin (1998): the RMS against the lab at each published time changes by less than 1 mm from
    10 to 5 mm cells (0.4 mm with the flux-form surface momentum, 2026-12-15)."""
    mid, fine = lin_grids[0.01][0], lin_grids[0.005][0]
    change = max(abs(fine[t] - mid[t]) for t in LIN1998)
    record_property("largest RMS change 10 -> 5 mm (mm)", round(1000 * change, 2))
    assert change < 0.001, f"RMS against the lab changes by {1000 * change:.1f} mm from 10 to 5 mm cells"


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="the computed surfaces hardly converge under refinement: the RMS difference "
                                       "between 10 and 5 mm surfaces is 0.95 of that between 20 and 10 mm (6.3 and "
                                       "6.6 mm; figures recorded), not the 0.75 asked")
def test_porous_dam_break_surface_converges_under_grid_refinement(lin_grids, record_property):
    """The surfaces themselves: the RMS over x of the difference between the 10 and 5 mm surfaces
    (worst of the five times) at most 0.75 of that between 20 and 10 mm (a first-order scheme
    halves it; the test asked only for "smaller" until 2026-12-15, when the normal-axis VOF
    redistribution made it 6.6 -> 6.3 mm and so a pass that says nothing).  The largest pointwise
    difference is no measure here: it sits at the steep front inside the rock."""
    coarse = 0.89 / 45

    def diff(c, f):
        return max(float(np.sqrt(np.mean((np.interp(lin_grids[f][2][t][0], *lin_grids[c][2][t]) - lin_grids[f][2][t][1]) ** 2)))
                   for t in LIN1998)

    d1, d2 = diff(coarse, 0.01), diff(0.01, 0.005)
    record_property("surface RMS difference 20-10, 10-5 mm (mm)", f"{1000 * d1:.1f}, {1000 * d2:.1f}")
    assert d2 < 0.75 * d1, f"surfaces differ by {1000 * d1:.1f} mm (20 -> 10 mm) and {1000 * d2:.1f} mm (10 -> 5 mm)"


@pytest.mark.parametrize("law", ["van_gent", "sakakiyama"])
def test_steady_flow_through_porous_column_pressure_drop(law, record_property):
    """A full channel with a rubble section: -dp/dx equals rho R/gamma of the law's closed form
    (Forchheimer, van Gent's coefficients; Sakakiyama's drag).  Steady and uniform, the
    discrete balance is exact: measured 2.9e-14 (van Gent) and 5.4e-13 (Sakakiyama); asserted 5e-12."""
    U, n, D, nu = 0.2, 0.45, 0.02, 1e-6
    m = flume(x=[0.0, 4.0], z=[0.0, 0.5], dx=0.05, dz=0.05, top="wall", left="inflow", right="open",
              inflow_velocity=U, water={"level": 1.0}, viscosity=nu, time={"dt_max": 0.01},
              porous=[{"polygon": [[1.0, -0.1], [3.0, -0.1], [3.0, 0.6], [1.0, 0.6]], "porosity": n, "resistance": law,
                       "alpha": 500.0, "beta": 2.0, "d50": D, "drag_coefficient": 1.0}])
    run_to(m, 10.0)
    f = m.fields()
    xc = m.grid.xc()
    sel = (xc > 1.5) & (xc < 2.5)
    drop = -np.polyfit(xc[sel], f["p"][sel, m.grid.nz // 2], 1)[0]
    if law == "van_gent":
        want = 1000.0 * (500 * (1 - n) ** 2 / n ** 3 * nu / D ** 2 * U + 2.0 * (1 - n) / n ** 3 / D * U * U)
    else:
        u = U / n
        want = 1000.0 * 0.5 * 1.0 / 0.05 * (1 - n) * u * u / n  # R = C_D/(2 dx) (1 - gamma) u|u|, / gamma
    record_property("relative error", f"{abs(drop / want - 1):.1e}")
    assert drop == pytest.approx(want, rel=5e-12), f"{law}: pressure drop {drop:.6f} Pa/m, closed form {want:.6f} Pa/m"
