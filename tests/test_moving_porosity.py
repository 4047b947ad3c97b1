"""The flume with a porosity that changes in time (moving_porosity.py): the continuity and VOF
equations with d(gamma_v)/dt keep the water volume, keep full cells full and lift the surface by
the volume the porous body displaces."""
import numpy as np
import pytest

from tisim.case import load_case
from tisim.flume.model import FlumeModel
from tisim.flume.moving_porosity import rectangle_porosity, sink_block

G = 9.81


def tank(porous=False):
    over = {"flume": {} if porous else {"porous": []}}
    return FlumeModel(load_case("still_tank", overrides=over).options.flume)


def test_a_body_sinking_into_still_water_lifts_the_surface_by_its_volume(record_property):
    """A 1 m x 0.6 m block of solid fraction 0.5 lowered at 0.2 m/s from above the water to 1 m
    under it, then 2 s at rest.  The flux form keeps the water volume sum(gamma_v F) dx dz: what
    changes is only what the VOF's cut of F near 0 and 1 adds and removes, which it counts (the
    balance holds to 1e-13, measured 5.5e-15; the cut itself is 1.3e-8 of the tank).  Cells under
    the surface stay exactly full (no air is made where the porosity falls), so the surface
    averaged over the tank rises by the displaced volume over its length, 0.5 x 0.6 m^2 / 10 m =
    30 mm (to 3e-7 m: measured 2.6e-8 m, the F cut's share).  Without the continuity equation's
    d(gamma)/dt the cut takes 3.9 % of the water (measured)."""
    r = sink_block(tank())
    rise = r["mean_height"] - 2.0
    want = 0.5 * 1.0 * 0.6 / 10.0
    record_property("volume change (relative), cut included", f"{r['change']:.1e}")
    record_property("volume balance less the counted cut (relative)", f"{r['balance']:.1e}")
    record_property("mean surface rise (mm), expected 30", f"{1000 * rise:.6f}")
    record_property("largest 1 - F under the surface", f"{r['worst_full']:.1e}")
    record_property("largest speed at the end (m/s)", f"{r['max_speed']:.3f}")
    assert abs(r["balance"]) < 1e-13, \
        f"water volume must be kept while the porosity moves: off by {r['balance']:.2e} beyond the VOF's counted cut"
    assert abs(r["change"]) < 1e-7, f"the VOF cut changed the volume by {r['change']:.2e} (measured 1.3e-8)"
    assert r["worst_full"] < 1e-9, f"a full cell must stay full when its porosity changes: 1 - F reached {r['worst_full']:.2e}"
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
    good = rectangle_porosity(m.grid, (5.0, 1.0), (1.0, 0.6), 0.5)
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
