"""The porous VOF flume against closed forms and published data (validation.md sections 3-4)."""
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


@pytest.mark.parametrize("porous", [False, True])
def test_tank_at_rest_stays_at_rest_and_hydrostatic(porous):
    """10 s at rest, with and without a porous block crossing the surface."""
    case = load_case("still_tank", overrides=None if porous else {"flume": {"porous": []}})
    m = FlumeModel(case.options.flume)
    run_to(m, 10.0)
    f = m.fields()
    umax = max(np.abs(f["u"]).max(), np.abs(f["w"]).max())
    assert umax < 1e-6, f"a tank at rest must stay at rest: max |u| = {umax:.2e} m/s after 10 s"
    zc = m.grid.zc()
    deep = zc < 2.0 - 2 * m.grid.dz  # cells below the surface cell
    want = 1000.0 * G * (2.0 - zc[deep])
    err = np.abs(f["p"][:, deep] - want) / want
    assert err.max() < 1e-3, f"pressure must be rho g depth within 0.1 %; worst {100 * err.max():.3g} %"
    assert abs(m.diagnostics()["volume_error"]) < 1e-10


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


def best_shift(T, Z, Td, Zd):
    """Time shift (dimensionless) that minimises the largest relative front error for 0.8 <= T <= 3."""
    sel = (Td >= 0.8) & (Td <= 3.0)
    shifts = np.linspace(0.0, 0.6, 121)
    errs = [np.abs(np.interp(Td[sel] - s, T, Z) / Zd[sel] - 1).max() for s in shifts]
    k = int(np.argmin(errs))
    return shifts[k], errs[k]


def test_dam_break_front_and_wall_height_martin_moyce_n2_2():
    """n^2 = 2 (validation.md section 3, [V]).  The gate of the experiment did not open at once:
    the measured front barely moves between T = 0.41 and 0.84, so the comparison is for
    0.8 <= T <= 3 after the best constant time shift (Lethe uses 0.175 for the same reason)."""
    m, a = dam_break(2)
    ts, Z, H = front_history(m, a, 2, 4.3 / math.sqrt(G / a))
    T = ts * math.sqrt(2 * G / a)
    shift, err = best_shift(T, Z, MM2_T, MM2_Z)
    assert 0.0 <= shift <= 0.4, f"time shift {shift:.2f} (dimensionless) is larger than a gate release explains"
    assert err < 0.05, f"surge front within 5 % of Martin & Moyce for T <= 3 after a shift of {shift:.2f}: worst {100 * err:.1f} %"
    tau = ts * math.sqrt(G / a)
    sel = MM2_TAU <= 4.2
    herr = np.abs(np.interp(MM2_TAU[sel], tau, H) - MM2_H[sel]).max()
    assert herr < 0.03, f"residual height at the wall within 0.03 (of 2a) of the table for tau <= 4.2: worst {herr:.3f}"
    d = m.diagnostics()
    assert abs(d["volume_error"]) < 1e-3, f"water volume conserved within 0.1 %: {100 * d['volume_error']:.3g} %"


@pytest.mark.xfail(strict=True, reason="measured: 12 % worst front error after the best shift against the n^2 = 1 "
                                       "data, which is digitised from a secondary source (validation.md [S])")
def test_dam_break_front_martin_moyce_n2_1():
    m, a = dam_break(1)
    ts, Z, _ = front_history(m, a, 1, 3.2 / math.sqrt(G / a))
    shift, err = best_shift(ts * math.sqrt(G / a), Z, MM1_T, MM1_Z)
    assert err < 0.05, f"n^2 = 1 front: worst {100 * err:.1f} % after shift {shift:.2f}"


def porous_dam_break_rms():
    case = load_case("porous_dam_break", overrides={"flume": {"dx": 0.01, "dz": 0.01}})
    m = FlumeModel(case.options.flume)
    out = {}
    for t in sorted(LIN1998):
        run_to(m, t)
        out[t] = rms_against(LIN1998[t], m.grid.xc(), column_surface(m.fields()["F"], m.grid))
    return out, m


@pytest.fixture(scope="module")
def lin1998():
    return porous_dam_break_rms()


@pytest.mark.parametrize("t", [1.15, 1.55, 1.95])
def test_porous_dam_break_free_surface_lin1998(lin1998, t):
    """Crushed rock (D50 15.9 mm, n = 0.49), van Gent resistance with alpha = 500, beta = 2.0
    (Jensen et al. 2014, as validation.md quotes them; not tuned here).  RMS of the surface
    against the lab points, target under 10 mm."""
    rms, m = lin1998
    assert rms[t] < 0.010, f"t = {t} s: RMS {1000 * rms[t]:.1f} mm against Lin (1998)"
    assert abs(m.diagnostics()["volume_error"]) < 1e-3


@pytest.mark.xfail(strict=True, reason="measured 18 mm at 0.35 s and 13 mm at 0.75 s: the early inflow into the "
                                       "rock is too slow with a steady-flow resistance law")
def test_porous_dam_break_early_times_lin1998(lin1998):
    rms, _ = lin1998
    assert rms[0.35] < 0.010 and rms[0.75] < 0.010


@pytest.mark.parametrize("law", ["van_gent", "sakakiyama"])
def test_steady_flow_through_porous_column_pressure_drop(law):
    """A full channel with a rubble section: -dp/dx equals rho R/gamma of the implemented law."""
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
    assert drop == pytest.approx(want, rel=0.01), f"{law}: pressure drop {drop:.1f} Pa/m, closed form {want:.1f} Pa/m"
