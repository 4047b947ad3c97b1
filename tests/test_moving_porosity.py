"""The flume with a porosity that changes in time (moving_porosity.py): the continuity and VOF
equations with d(gamma_v)/dt keep the water volume, keep full cells full and lift the surface by
the volume the porous body displaces."""
import numpy as np
import pytest

from tisim.case import load_case
from tisim.flume.model import FlumeModel

G = 9.81


def _overlap(a0, a1, b0, b1):
    return np.clip(np.minimum(a1, b1) - np.maximum(a0, b0), 0.0, None)


def block_fields(m, centre, size, solid):
    """Porous fields of a rectangle of solid fraction ``solid`` (exact area and length fractions
    of the rectangle on every cell and face), with the case's resistance-free faces."""
    g = m.grid
    xf, zf = g.xf(), g.zf()
    (xc, zc), (w, h) = centre, size
    ox = _overlap(xf[:-1], xf[1:], xc - w / 2, xc + w / 2) / g.dx           # per column
    oz = _overlap(zf[:-1], zf[1:], zc - h / 2, zc + h / 2) / g.dz           # per row
    inx = ((xf >= xc - w / 2) & (xf <= xc + w / 2)).astype(float)          # x-faces inside in x
    inz = ((zf >= zc - h / 2) & (zf <= zc + h / 2)).astype(float)
    gv = 1.0 - solid * ox[:, None] * oz[None, :]
    gx = 1.0 - solid * inx[:, None] * oz[None, :]
    gz = 1.0 - solid * ox[:, None] * inz[None, :]
    zero_x, zero_z = np.zeros_like(gx), np.zeros_like(gz)
    return dict(gv=gv, gx=gx, gz=gz, cm=np.zeros_like(gv), r1x=zero_x, r2x=zero_x, r1z=zero_z, r2z=zero_z)


def tank(porous=False):
    over = {"flume": {} if porous else {"porous": []}}
    return FlumeModel(load_case("still_tank", overrides=over).options.flume)


def column_heights(m):
    """Height of the water and the submerged body in each column [m]: z0 + sum_k F dz (F is the
    filled fraction of a cell's pores, 1 in every cell under the surface whatever its porosity)."""
    return m.grid.z0 + m.fields()["F"].sum(axis=1) * m.grid.dz


def test_a_body_sinking_into_still_water_lifts_the_surface_by_its_volume(record_property):
    """A 1 m x 0.6 m block of solid fraction 0.5 lowered at 0.2 m/s from above the water to 1 m
    under it, then 2 s at rest.  The flux form keeps the water volume sum(gamma_v F) dx dz: what
    changes is only what the VOF's cut of F near 0 and 1 adds and removes, which it counts (the
    balance holds to 1e-13, measured 5.5e-15; the cut itself is 1.3e-8 of the tank).  Cells under the
    surface stay exactly full (no air is made where the porosity falls), so the surface averaged
    over the tank rises by the displaced volume over its length, 0.5 x 0.6 m^2 / 10 m = 30 mm (to 3e-7 m: measured 2.6e-8 m, the
    F cut's share)."""
    m = tank()
    solid, size = 0.5, (1.0, 0.6)
    z_start, z_end, speed = 2.6, 1.0, 0.2
    m.set_porous_fields(**block_fields(m, (5.0, z_start), size, solid))
    m.step(1e-3)  # the block above the water: no water moves
    v0, d0 = m.volume(), m.diagnostics()
    worst_full = 0.0
    while m.time < (z_start - z_end) / speed + 2.0:
        dt = m.dt
        zc = max(z_start - speed * (m.time + dt), z_end)
        m.set_porous_fields(**block_fields(m, (5.0, zc), size, solid))
        m.step(dt)
        f = m.fields()
        deep = m.grid.zc() < 1.75
        worst_full = max(worst_full, float(np.abs(1.0 - f["F"][:, deep]).max()))
    d = m.diagnostics()
    cut = (d["cut_gain"] - d0["cut_gain"]) - (d["cut_loss"] - d0["cut_loss"])
    change = (m.volume() - v0) / v0
    balance = (m.volume() - v0 - cut) / v0
    rise = float(column_heights(m).mean()) - 2.0
    want = solid * size[0] * size[1] / 10.0
    record_property("volume change (relative), cut included", f"{change:.1e}")
    record_property("volume balance less the counted cut (relative)", f"{balance:.1e}")
    record_property("mean surface rise (mm), expected 30", f"{1000 * rise:.6f}")
    record_property("largest 1 - F under the surface", f"{worst_full:.1e}")
    record_property("largest speed at the end (m/s)", f"{d['max_speed']:.3f}")
    assert abs(balance) < 1e-13, \
        f"water volume must be kept while the porosity moves: off by {balance:.2e} beyond the VOF's counted cut"
    assert abs(change) < 1e-7, f"the VOF cut changed the volume by {change:.2e} (measured 1.3e-8)"
    assert worst_full < 1e-9, f"a full cell must stay full when its porosity changes: 1 - F reached {worst_full:.2e}"
    assert abs(rise - want) < 3e-7, f"the surface must rise by the displaced volume / length {want:.4f} m; rose {rise:.6f} m"


@pytest.mark.parametrize("tolerance, bound", [(None, 3e-11)])
def test_a_porous_block_given_again_every_step_stays_at_rest(tolerance, bound):
    """The still tank's porous block through the surface, its fields handed to the flume again
    before every step through the moving-porosity path: 10 s later still at rest and hydrostatic
    to the static test's bound (test_flume_physics: 3e-11 at the default CG tolerance)."""
    m = tank(porous=True)
    p = m.porosity
    fields = dict(gv=p.gv, gx=p.gx, gz=p.gz, cm=p.cm, r1x=p.r1x, r2x=p.r2x, r1z=p.r1z, r2z=p.r2z)
    while m.time < 10.0 - 1e-12:
        m.set_porous_fields(**fields)
        m.step(min(m.dt, 10.0 - m.time))
    f = m.fields()
    umax = max(np.abs(f["u"]).max(), np.abs(f["w"]).max())
    zc = m.grid.zc()
    deep = zc < 2.0 - 2 * m.grid.dz
    want = 1000.0 * G * (2.0 - zc[deep])
    err = float((np.abs(f["p"][:, deep] - want) / want).max())
    assert umax < bound, f"a tank at rest must stay at rest under the moving-porosity path: max |u| = {umax:.2e} m/s"
    assert err < bound, f"pressure must stay rho g depth under the moving-porosity path; worst {err:.3g} relative"
    assert abs(m.diagnostics()["volume_error"]) < 3e-13


def test_bad_porous_fields_are_refused_with_the_name_and_value():
    m = tank()
    good = block_fields(m, (5.0, 1.0), (1.0, 0.6), 0.5)
    with pytest.raises(ValueError, match=r"gv has shape"):
        m.set_porous_fields(**{**good, "gv": good["gv"][:-1]})
    bad = good["gv"].copy()
    bad[3, 4] = 0.0
    with pytest.raises(ValueError, match=r"gv\[3, 4\] = 0; expected 0 < gv <= 1"):
        m.set_porous_fields(**{**good, "gv": bad})
    bad = good["gx"].copy()
    bad[0, 0] = np.nan
    with pytest.raises(ValueError, match="gx holds a NaN"):
        m.set_porous_fields(**{**good, "gx": bad})
