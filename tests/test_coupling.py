"""The hand-over between flume and stones: the one-period flow record and the section (issue 5)."""
import math

import h5py
import numpy as np
import pytest
import taichi as ti

from tisim import runtime
from tisim.coupling.record import FlowRecord
from tisim.coupling.section import change_areas, porous_polygon, profile, swl_crossing, x_e
from tisim.dem.forcing import sample_record
from tisim.waves import LinearWave


# ---------------------------------------------------------------- section
def test_profile_of_a_row_of_discs_is_their_upper_semicircles():
    r = 0.5
    xs = np.arange(5) * 2 * r + r
    x = np.linspace(0.0, 5.0, 501)
    zp = profile(xs, np.full(5, r), r, x)
    i = np.clip(np.floor(x / (2 * r)).astype(int), 0, 4)
    want = r + np.sqrt(np.maximum(r * r - (x - xs[i]) ** 2, 0.0))
    # measured exactly equal; asserted to rounding
    assert np.allclose(zp, want, rtol=0.0, atol=1e-15), "envelope of touching discs = their upper semicircles"
    assert np.isnan(profile([0.0], [0.0], 0.5, [2.0])).all(), "no disc over x -> NaN"


def test_profile_of_a_hex_packed_slope_follows_the_slope_within_three_radii():
    """Discs of a hexagonal packing that lie wholly below the slope line z = s x (1:4/3): the
    envelope never rises above the line (highest measured 7.5e-4 m below it) and stays within
    3 radii of it, vertically (lowest measured 2.66 radii below: the dips between the outermost
    discs of the lattice rows)."""
    r, s = 0.1875, 3.0 / 4.0
    pts = []
    for row in range(60):
        z = r + row * r * math.sqrt(3)
        for col in range(120):
            x = col * 2 * r + (row % 2) * r
            if (s * x - z) / math.hypot(1.0, s) >= r and x < 30:
                pts.append((x, z))
    p = np.array(pts)
    x = np.linspace(8.0, 20.0, 300)
    zp = profile(p[:, 0], p[:, 1], r, x)
    dev = zp - s * x
    assert np.isfinite(dev).all()
    assert dev.max() <= 1e-9, f"envelope above the line by {dev.max():.3g} m"
    assert dev.min() > -3.0 * r, f"envelope {-dev.min():.3f} m below the line"


def test_x_e_of_a_shifted_slope_and_the_area_balance_of_cut_and_fill():
    x = np.linspace(0.0, 20.0, 2001)
    z0 = 0.75 * (x - 10.0)  # SWL at x = 10 m
    # crossing measured exact, x_e 6.7e-16 off: asserted to rounding of x ~ 10 m (ulp 1.8e-15)
    assert swl_crossing(x, z0) == pytest.approx(10.0, rel=0.0, abs=5e-15)
    z1 = 0.75 * (x - 10.8)
    assert x_e(x, z1, z0) == pytest.approx(0.8, rel=0.0, abs=5e-15), "recession = shoreward shift, positive"
    # S-shaped reshaping: cut above x = 9.5 m (z = -0.375 m), the same area filled below it
    bump = 0.5 * np.exp(-((x - 9.5) / 1.5) ** 2) * np.tanh(x - 9.5)
    a = change_areas(x, z0 - bump, z0)
    # measured 2.9e-16 apart (the bump is odd about a grid point, 9.5 m); asserted to rounding
    assert a["eroded"] == pytest.approx(a["deposited"], rel=2e-15), "antisymmetric change: areas balance"
    assert x_e(x, z0 - bump, z0) > 0.0, "cut at SWL is a recession"
    poly = porous_polygon(x, z0, -15.0)
    assert poly[0] == (0.0, -15.0) and poly[-1] == (20.0, -15.0) and len(poly) == x.size + 2


# ---------------------------------------------------------------- flow record
def linear_wave_record(nt=40):
    w = LinearWave(1.0, 7.0, 10.0)
    x = np.arange(20.0, 40.0, 1.0)
    z = np.arange(-9.875, 0.0, 0.25)
    t = np.arange(nt) * 7.0 / nt
    X, Z = np.meshgrid(x, z, indexing="ij")
    u = np.stack([w.velocity(X, Z, tt)[0] for tt in t])
    ww = np.stack([w.velocity(X, Z, tt)[1] for tt in t])
    eta = np.stack([w.eta(x, tt) for tt in t])
    F = (Z[None] < eta[:, :, None]).astype(float) + 0 * u
    return w, FlowRecord(x, z, 7.0, 0.0, u, ww, F, eta)


def test_record_is_periodic_and_its_acceleration_is_the_material_one():
    """A record of a linear wave (1 m x 0.25 m points, 200 per period) is periodic to rounding
    (measured 6.6e-16); its velocity and level are the wave's within 2e-3 (measured 3.6e-4 m/s and
    3.3e-4 m, the interpolation error of the record), and its Du/Dt the wave's du/dt within 8 % of
    the amplitude (measured 1.5 %: the convective part, O(ak) = 0.05, and the differencing)."""
    w, rec = linear_wave_record(nt=200)
    px, pz = np.array([25.3, 31.7]), np.array([-4.1, -1.3])
    a = rec.sample_numpy(px, pz, 1.3)
    b = rec.sample_numpy(px, pz, 1.3 + 3 * 7.0)
    assert np.allclose(np.array(a), np.array(b), rtol=0.0, atol=5e-15), "sampled a period later: the same flow"
    u, ww = w.velocity(px, pz, 1.3)
    assert np.allclose(a[0], u, rtol=0.0, atol=2e-3) and np.allclose(a[1], ww, rtol=0.0, atol=2e-3), "velocity"
    # linear wave: du/dt = a w^2 cosh/sinh sin(theta); the convective part is O(ak) smaller
    om, k = 2 * math.pi / 7.0, w.k
    th = k * px - om * 1.3
    dudt = 0.5 * om ** 2 * np.cosh(k * (pz + 10.0)) / np.sinh(k * 10.0) * np.sin(th)
    assert np.allclose(a[2], dudt, rtol=0.0, atol=0.08 * np.abs(dudt).max()), "Du/Dt ~ du/dt of the wave"
    assert np.allclose(a[4], w.eta(px, 1.3), rtol=0.0, atol=2e-3), "water level"


@ti.kernel
def _sample_kernel(d: ti.types.ndarray(), pts: ti.types.ndarray(), t: float, out: ti.types.ndarray()):
    for n in range(pts.shape[0]):
        u, acc, eta = sample_record(d, ti.Vector([pts[n, 0], pts[n, 1]]), t)
        out[n, 0], out[n, 1], out[n, 2], out[n, 3], out[n, 4] = u[0], u[1], acc[0], acc[1], eta


def test_the_stone_kernel_reads_the_record_as_numpy_does():
    """The kernel's samples equal the numpy ones to rounding (measured 1.1e-16, asserted 1e-15)."""
    runtime.ensure_init()
    _, rec = linear_wave_record()
    rng = np.random.default_rng(3)
    pts = np.column_stack([rng.uniform(18.0, 42.0, 64), rng.uniform(-11.0, 1.0, 64)])  # some outside: clamped
    for t in (0.0, 2.345, -5.0, 40.1):
        out = np.zeros((64, 5))
        P = runtime.ndarray("test", "f", (64, 2))
        O = runtime.ndarray("test", "f", (64, 5))
        P.from_numpy(pts.astype(runtime.np_real()))
        _sample_kernel(rec.data(), P, t, O)
        out = O.to_numpy()
        want = np.column_stack(rec.sample_numpy(pts[:, 0], pts[:, 1], t))
        assert np.allclose(out, want, rtol=0.0, atol=1e-15), f"kernel and numpy samples differ at t = {t}"


def test_record_round_trips_through_hdf5(tmp_path):
    _, rec = linear_wave_record()
    with h5py.File(tmp_path / "r.h5", "w") as f:
        rec.to_hdf5(f.create_group("stage_1/record"))
    with h5py.File(tmp_path / "r.h5", "r") as f:
        back = FlowRecord.from_hdf5(f["stage_1/record"])
    for name in ("x", "z", "u", "w", "F", "eta", "ax", "az"):
        assert np.array_equal(getattr(back, name), getattr(rec, name)), name
    assert back.period == rec.period and back.t0 == rec.t0


def test_capture_records_one_period_of_the_wave_flume():
    """Coarse calibration flume (2 m x 0.5 m cells), 4 periods, then one period recorded over
    x = 60..90 m: the flume ends one period later (to rounding; measured exact), the recorded
    level at the record point nearest x = 74 m (73 m) rises and falls by the target height
    3 m within 3 % (measured 2.978 m, -0.7 %; 2.94 .. 3.02 m over the record), and max |u| over
    that column lies between 0.8 and 2.5 m/s (measured 2.11 m/s)."""
    from tisim.case import load_case
    from tisim.flume.model import FlumeModel

    case = load_case("wave_calibration", overrides={"flume": {"dx": 2.0, "dz": 0.5}})
    m = FlumeModel(case.options.flume)
    while m.time < 28.0:
        m.step()
    t0 = m.time
    rec = FlowRecord.capture(m, (60.0, 90.0, -22.1, 5.0), samples=56)
    assert m.time == pytest.approx(t0 + 7.0, rel=0.0, abs=5e-14), f"flume at {m.time!r} s, wanted {t0 + 7.0!r} s"
    assert rec.u.shape == (56, 15, 54)
    i = np.argmin(abs(rec.x - 74.0))
    H = rec.eta[:, i].max() - rec.eta[:, i].min()
    assert H == pytest.approx(3.0, rel=0.03), f"recorded wave height {H:.3f} m at x = {rec.x[i]} m, target 3 m"
    assert 0.8 < np.abs(rec.u[:, i, :]).max() < 2.5, "orbital velocity of a 3 m, 7 s wave in 22 m depth"
    with pytest.raises(ValueError, match="fewer than 2 x 2 cells"):
        FlowRecord.capture(m, (1000.0, 1001.0, 0.0, 1.0))


def test_a_neutrally_buoyant_stone_follows_the_recorded_wave():
    """The stone model driven by a FlowRecord of a linear wave (1 m x 0.25 m points, 200 per
    period): a stone of the water's density moves with the recorded orbital velocity within 1 %
    of its amplitude (measured 0.29 %, against 0.004 % in the analytic wave of test_dem_motion: the
    record's interpolated Du/Dt), so the record passes through the step kernel."""
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).parent))
    from helpers import stone_options
    from tisim.dem.model import StoneModel

    _, rec = linear_wave_record(nt=200)
    forces = {"buoyancy": "swl", "morison": True, "inertia_coefficient": 1.2, "drag_coefficient": 1.0,
              "water_density": 1000.0, "swl": 0.0}
    # the case declares still water; the record given to the model replaces it
    m = StoneModel(stone_options(density=1000.0, forces=forces, flow={"kind": "still"},
                                 domain={"x": [0.0, 60.0], "z": [-12.0, 5.0]},
                                 fill={"region": [[29.0, -6.0], [31.0, -6.0], [31.0, -4.0], [29.0, -4.0]]}),
                   seed=1, flow=rec)
    x0 = np.array([30.0, -5.0])
    u0, w0, *_ = rec.sample_numpy(np.array([x0[0]]), np.array([x0[1]]), 0.0)
    m.set_stones([x0], 0.1875, vel=np.array([[u0[0], w0[0]]]))
    worst, amp = 0.0, 0.0
    for _ in range(60):
        m.advance(int(0.1 / m.dt))
        s = m.state()
        u, w, *_ = rec.sample_numpy(s["pos"][:, 0], s["pos"][:, 1], m.time)
        worst = max(worst, np.hypot(s["vel"][0, 0] - u[0], s["vel"][0, 1] - w[0]))
        amp = max(amp, np.hypot(u[0], w[0]))
    assert worst < 0.01 * amp, f"stone-water velocity difference {worst:.4f} m/s, orbital amplitude {amp:.3f} m/s"


def test_record_level_is_the_top_of_the_wet_cells():
    """A run-up sheet over unsaturated rubble (F ~ 0 in its pores) sets the level at its own top,
    so the stones under it are wet; the column sum of F would put it near the bed."""
    from tisim.coupling.record import wet_level

    F = np.zeros((3, 8))
    F[0, :3], F[0, 3] = 1.0, 0.3          # still water: 3 full cells and a part-filled one
    F[1, :2], F[1, 5], F[1, 6] = 1.0, 1.0, 0.4   # saturated base, dry pores, a sheet on top
    solid = np.zeros((3, 8), bool)
    solid[2, 0] = True                    # a dry column on a solid cell
    level = wet_level(F, solid, -2.0, 0.5)
    assert np.allclose(level, [-0.35, 1.2, -1.5], rtol=0.0, atol=1e-15), (  # measured exactly equal
        f"levels {level}: expected the still surface -0.35 m, the sheet's top 1.2 m, the solid's top -1.5 m")


def test_profile_falls_back_to_the_bed_where_no_stone_lies():
    """A stone rolled onto the bare lower slope is a deposit: the profile there is the bed."""
    from tisim.coupling.section import bed_level

    walls = np.array([[-10.0, -5.0, 0.0, 0.0], [0.0, 0.0, 10.0, 0.0], [10.0, 0.0, 10.0, 5.0]])  # slope, flat, wall
    xg = np.linspace(-10.0, 10.0, 401)
    bed = bed_level(walls, xg)
    # measured 4.4e-16 off (half an ulp of 5 m); asserted 2e-15
    assert np.allclose(bed, np.where(xg < 0, 0.5 * xg, 0.0), rtol=0.0, atol=2e-15), "bed = the slope, then the flat (vertical wall ignored)"
    p0 = profile([5.0], [0.5], [0.5], xg, floor=bed)
    p1 = profile([5.0, -4.0], [0.5, -1.5], [0.5, 0.5], xg, floor=bed)
    a = change_areas(xg, p1, p0)
    assert np.isfinite(p0).all() and a["eroded"] == 0.0
    # upper half-disc (pi r^2/2) plus the strip between its diameter (z = -1.5) and the bed
    # (mean z = -2 over the disc's width 1 m): 0.393 + 0.5 m^2.  Measured 0.913 m^2, +2.3 %: the
    # trapezoid rule on the 0.05 m grid bridges the steps at the disc's sides (0.75 m and 0.25 m
    # high) with h/2 x step = +0.025 m^2, less its chord deficit over the semicircle; asserted 5 %.
    assert a["deposited"] == pytest.approx(math.pi * 0.25 / 2 + 0.5, rel=0.05), (
        f"the stone on the slope adds its area above the bed: {a['deposited']:.4f} m^2")
