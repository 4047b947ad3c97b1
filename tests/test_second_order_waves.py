"""Second-order bound waves of an irregular sea (tisim.flume.second_order) against closed forms:
Stokes' second order for one component, Longuet-Higgins & Stewart's deep-water pair terms, the
set-down of a wave group in finite depth, and the wave maker's tables against direct sums."""
import math

import numpy as np
import pytest

from tisim.errors import InputError
from tisim.flume.irregular import IrregularWave
from tisim.flume.second_order import SecondOrder
from tisim.flume.waves import _coefficients, linear_wavenumber

G = 9.81


@pytest.mark.parametrize("period, depth", [(7.0, 22.1), (12.0, 10.0), (4.0, 60.0)])
def test_one_component_is_stokes_second_order(period, depth):
    """A single component's sum term with itself is Stokes' second harmonic: eta22 = k a^2 B22
    (Fenton 1985's table) and phi22 = 3/8 a^2 w cosh 2k(z+h) / sinh^4 kh, here at kh = 1.9, 0.9
    and 6.1; no difference term (the mean is left to the flume)."""
    a, w = 0.4, 2.0 * math.pi / period
    k = linear_wavenumber(period, depth)
    s = SecondOrder([a], [w], [k], [0.0], depth)
    assert len(s.omega) == 1 and s.omega[0] == pytest.approx(2.0 * w) and s.k[0] == pytest.approx(2.0 * k)
    want_eta = k * a * a * _coefficients(k * depth)["B22"]
    assert s.E[0].real == pytest.approx(want_eta, rel=1e-12), "second harmonic of the surface (Stokes 2nd order)"
    assert abs(s.E[0].imag) < 1e-15
    # phi2 = Re(Phi cosh 2k(z+h)/cosh 2kh e^{2i th}) = (3/8) a^2 w cosh 2k(z+h)/sinh^4 kh sin 2 th
    want_phi = 3.0 / 8.0 * a * a * w * math.cosh(2.0 * k * depth) / math.sinh(k * depth) ** 4
    assert -s.Phi[0].imag == pytest.approx(want_phi, rel=1e-10), "second-order potential (Stokes 2nd order)"


def test_deep_water_pairs_are_longuet_higgins_and_stewarts():
    """Two components in deep water (h = 1000 m, T = 7 and 5 s): the sum term a1 a2 (k1 + k2)/2
    and the difference term -a1 a2 |k1 - k2|/2 (Longuet-Higgins & Stewart 1960), each
    self-interaction k a^2/2."""
    h = 1000.0
    a = np.array([0.5, 0.8])
    w = 2.0 * math.pi / np.array([7.0, 5.0])
    k = w * w / G
    s = SecondOrder(a, w, k, [0.3, 1.1], h)
    got = {round(float(o), 9): complex(e) for o, e in zip(s.omega, s.E)}
    want = {2 * w[0]: 0.5 * k[0] * a[0] ** 2, 2 * w[1]: 0.5 * k[1] * a[1] ** 2,
            w[0] + w[1]: 0.5 * a[0] * a[1] * (k[0] + k[1]), w[1] - w[0]: -0.5 * a[0] * a[1] * abs(k[1] - k[0])}
    assert len(got) == 4
    for om, amp in want.items():
        e = got[round(float(om), 9)]
        assert e.real == pytest.approx(amp, rel=1e-9) and abs(e.imag) < 1e-12 * abs(amp), f"term at {om:.4f} rad/s"
    # its phase is the pair's: eta2 at (x, t) from the terms equals the closed forms' sum
    x, t = 13.0, 2.7
    th = k * x - w * t + np.array([0.3, 1.1])
    closed = (0.5 * k[0] * a[0] ** 2 * math.cos(2 * th[0]) + 0.5 * k[1] * a[1] ** 2 * math.cos(2 * th[1])
              + 0.5 * a[0] * a[1] * (k[0] + k[1]) * math.cos(th[0] + th[1])
              - 0.5 * a[0] * a[1] * abs(k[1] - k[0]) * math.cos(th[1] - th[0]))
    assert s.eta(x, t) == pytest.approx(closed, rel=1e-12)


def test_a_narrow_group_sets_down_the_level_as_radiation_stress_says():
    """Two close components (T = 7.00 and 7.07 s, 22.1 m: kh = 1.9) make a group whose bound long
    wave is the set-down -S_xx / (rho (g h - c_g^2)) of Longuet-Higgins & Stewart (1964), with
    S_xx = E (2 c_g / c - 1/2) and E's group modulation 2 (rho g / 2) a1 a2 cos(th1 - th2): the
    difference term -a1 a2 g (2 c_g/c - 1/2) / (g h - c_g^2).  The narrow-band limit holds to
    O(dw/w) = 1 %: bound 2 %."""
    h = 22.1
    a = np.array([0.6, 0.5])
    T = np.array([7.0, 7.07])
    w = 2.0 * math.pi / T
    k = np.array([linear_wavenumber(p, h) for p in T])
    s = SecondOrder(a, w, k, [0.0, 0.0], h)
    diff = [e for o, e in zip(s.omega, s.E) if o < 0.5 * w.min()]
    assert len(diff) == 1
    kh = k.mean() * h
    c = w.mean() / k.mean()
    cg = 0.5 * c * (1.0 + 2.0 * kh / math.sinh(2.0 * kh))
    want = -a[0] * a[1] * G * (2.0 * cg / c - 0.5) / (G * h - cg * cg)
    assert diff[0].real == pytest.approx(want, rel=0.02), \
        f"set-down under the group: {diff[0].real:.5f} m against the radiation-stress {want:.5f} m"
    assert diff[0].real < 0.0, "the level falls under the group's high waves"


def test_the_makers_tables_are_the_direct_sums():
    """WaveMaker's fast path: the bound terms merged by frequency at fixed levels
    (SecondOrder.boundary_tables) give the same u, w and surface at x = 0 as the direct
    sums over every pair (a periodic sea of 30 harmonics, where pairs share frequencies)."""
    sea = IrregularWave("jonswap", 3.0, 7.0, 22.1, repeat=100.0, f_range=(0.08, 0.38), seed=4, order=2)
    s = sea.second_order
    zc = np.linspace(-21.9, 1.9, 12)
    zf = np.linspace(-22.1, 2.0, 13)
    om, Cu, Cw, Ce = s.boundary_tables(0.0, zc, zf)
    assert len(om) < len(s.omega), "pairs of one frequency are merged"
    for t in (0.0, 13.37, 77.1):
        e = np.exp(-1j * om * t)
        u, _ = s.velocity(np.zeros_like(zc), zc, t)
        _, w = s.velocity(np.zeros_like(zf), zf, t)
        np.testing.assert_allclose(np.real(e @ Cu), u, rtol=0, atol=1e-12)
        np.testing.assert_allclose(np.real(e @ Cw), w, rtol=0, atol=1e-12)
        assert np.real(e @ Ce) == pytest.approx(s.eta(0.0, t), abs=1e-12)


def test_a_second_order_sea_adds_bound_terms_and_its_return_current():
    """IrregularWave(order = 2): the surface is the linear sea plus the bound terms (crests
    higher than troughs are deep: positive skewness, measured over a record), the velocity below
    the still level is Airy plus the bound terms plus the return current -sum a^2 w coth(kh)
    / (2 h), and above it the Taylor continuation, continuous at z = 0; order 1 is unchanged."""
    lin = IrregularWave("jonswap", 3.0, 7.0, 22.1, repeat=200.0, f_range=(0.07, 0.2), seed=1)
    sea = IrregularWave("jonswap", 3.0, 7.0, 22.1, repeat=200.0, f_range=(0.07, 0.2), seed=1, order=2)
    t = np.arange(0.0, 200.0, 0.25)
    e1, e2 = lin.eta(0.0, t), sea.eta(0.0, t)
    np.testing.assert_allclose(e2 - e1, sea.second_order.eta(0.0, t), atol=1e-12)
    skew = lambda e: float(np.mean((e - e.mean()) ** 3) / np.std(e) ** 3)  # noqa: E731
    assert abs(skew(e1)) < 0.1 < skew(e2), f"skewness linear {skew(e1):.3f}, second order {skew(e2):.3f}"
    m = -float(np.sum(0.5 * sea.a ** 2 * sea.omega / np.tanh(sea.k * 22.1))) / 22.1
    assert sea.second_order.mean_current == pytest.approx(m, rel=1e-12)
    assert -0.05 < m < 0.0, f"return current {m:.4f} m/s"
    z = np.array([-10.0, -1e-9, 1e-9, 1.5])
    u1, w1 = sea.linear_velocity(np.zeros(4), z, 3.0)
    assert u1[1] == pytest.approx(u1[2], abs=1e-8) and w1[1] == pytest.approx(w1[2], abs=1e-8), "continuous at z = 0"
    u, w = sea.velocity(np.zeros(4), z, 3.0)
    u2, w2 = sea.second_order.velocity(np.zeros(4), z, 3.0)
    np.testing.assert_allclose(u, u1 + u2 + m, atol=1e-12)
    np.testing.assert_allclose(w, w1 + w2, atol=1e-12)


def test_order_other_than_one_or_two_is_refused():
    with pytest.raises(InputError, match="order = 3"):
        IrregularWave("jonswap", 3.0, 7.0, 22.1, order=3)
