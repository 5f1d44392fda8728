"""Physics of the spring models: identities of Eq. 2-4, inverse of Eq. 4, energies
as integrals of torque, the prototype (Eq. 13), Eq. 6 and the pre-set energy."""

import casadi as ca
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import quad

from ams.springs.adaptive import (
    adaptive_amplitude_phase,
    adaptive_phases,
    adaptive_signed_amplitude,
    adaptive_spring_torque,
)
from ams.springs.inertia import magnet_energy, rotor_inertia
from ams.springs.kinds import (
    AdaptiveSpring,
    FourierSeriesSpring,
    PrototypeSpring,
    SineSpring,
    preset_energy,
)
from ams.springs.prototype import (
    prototype_harmonics,
    prototype_phases,
    prototype_reachable,
    prototype_torque,
)
from ams.springs.sine import energy_barrier, sine_unit_energy, sine_unit_torque, sum_of_sines

angles = st.floats(-10.0, 10.0, allow_nan=False)
amps = st.floats(0.0, 50.0, allow_nan=False)
orders = st.integers(1, 8)
theta = np.linspace(-4, 9, 257)


@settings(max_examples=200, deadline=None)
@given(a=amps, ta=angles, b=amps, tb=angles)
def test_sum_of_sines_identity(a, ta, b, tb):
    """Eq. 2-3: a sin(x+ta) + b sin(x+tb) = c sin(x+phi) to 1e-12 (relative)."""
    c, phi = sum_of_sines(a, ta, b, tb)
    lhs = a * np.sin(theta + ta) + b * np.sin(theta + tb)
    assert np.max(np.abs(lhs - c * np.sin(theta + phi))) <= 1e-12 * max(1.0, a + b)
    assert c**2 == pytest.approx(a**2 + b**2 + 2 * a * b * np.cos(ta - tb), rel=1e-12, abs=1e-12)


@settings(max_examples=200, deadline=None)
@given(amp=amps, npp=orders, p1=angles, p2=angles)
def test_eq4_closed_form(amp, npp, p1, p2):
    """Eq. 4: the two-unit sum equals c sin(Npp(theta+psi)) with the paper's
    c = sqrt(2A^2(1+cos(Npp(phi2-phi1)))), for all phases (sign folded into psi)."""
    direct = adaptive_spring_torque(theta, amp, npp, p1, p2)
    c, psi = adaptive_amplitude_phase(amp, npp, p1, p2)
    assert c == pytest.approx(np.sqrt(2 * amp**2 * (1 + np.cos(npp * (p2 - p1)))), abs=1e-12)
    assert np.max(np.abs(direct - c * np.sin(npp * (theta + psi)))) <= 1e-12 * max(1.0, amp)
    signed = adaptive_signed_amplitude(amp, npp, p1, p2)
    smooth = signed * np.sin(npp * (theta + (p1 + p2) / 2))
    assert np.max(np.abs(direct - smooth)) <= 1e-12 * max(1.0, amp)


@settings(max_examples=200, deadline=None)
@given(amp=st.floats(0.1, 50.0), frac=st.floats(0.0, 1.0), psi=angles, npp=orders)
def test_eq4_inverse_round_trip(amp, frac, psi, npp):
    """Inverse of Eq. 4: the phases returned give back the wanted amplitude and phase."""
    c = 2 * amp * frac
    p1, p2 = adaptive_phases(c, psi, amp, npp)
    got = adaptive_spring_torque(theta, amp, npp, p1, p2)
    want = c * np.sin(npp * (theta + psi))
    assert np.max(np.abs(got - want)) <= 1e-9 * amp


def test_minimal_setting_cancels_only_with_npp_in_eq4():
    """phi = (0, pi/2), Npp = 2 cancels the 2nd order (our reading of Eq. 4)."""
    c, _ = adaptive_amplitude_phase(10.0, 2, 0.0, np.pi / 2)
    assert c == pytest.approx(0.0, abs=1e-12)
    # The printed form without Npp would not cancel:
    assert np.sqrt(2 * 100 * (1 + np.cos(np.pi / 2))) > 14


#: 400-point Gauss-Legendre rule on [-1, 1] (its eigenvalue solve costs ~0.1 s: made once).
GAUSS_400 = np.polynomial.legendre.leggauss(400)


@settings(max_examples=100, deadline=None)
@given(amp=amps, n=orders, phi=angles, a=angles, b=angles)
def test_unit_energy_is_integral_of_torque(amp, n, phi, a, b):
    """U(a) - U(b) = int_a^b T dtheta (T = -dU/dtheta)."""
    nodes, weights = GAUSS_400  # exact here to round-off
    t = 0.5 * (b - a) * nodes + 0.5 * (a + b)
    work = 0.5 * (b - a) * np.sum(weights * sine_unit_torque(t, amp, n, phi))
    du = sine_unit_energy(a, amp, n, phi) - sine_unit_energy(b, amp, n, phi)
    assert du == pytest.approx(work, abs=1e-8 * max(1.0, amp))


@pytest.mark.parametrize("polar", [True, False])
def test_fourier_spring_energy_is_integral_of_torque(polar):
    spring = FourierSeriesSpring((1, 2, 5), polar=polar)
    p = np.array([3.0, 0.3, 1.5, -1.0, 0.4, 0.2])
    work, _ = quad(lambda t: spring.torque(t, p), 0.2, 2.9, epsabs=1e-13)
    du = spring.energy(0.2, p) - spring.energy(2.9, p)
    assert du == pytest.approx(work, abs=1e-10)


def test_polar_fourier_series_is_the_sum_of_its_units():
    """The polar series, its coefficients and its recovered resultant agree."""
    spring = FourierSeriesSpring((1, 2, 5), polar=True)
    p = np.array([3.0, 0.3, 1.5, -1.0, 0.4, 0.2])
    units = sum(sine_unit_torque(theta, a, n, ph)
                for n, a, ph in zip((1, 2, 5), p[0::2], p[1::2], strict=True))
    assert np.array_equal(spring.torque(theta, p), 0 * theta + units)
    coef = FourierSeriesSpring((1, 2, 5)).torque(theta, spring.coefficients(p))
    assert np.allclose(coef, units, atol=1e-12)
    assert spring.resultant(p) == pytest.approx((3.0, 0.3))


def test_barrier_and_equilibria():
    """2A/n between stable and unstable equilibria; stable where T falls through zero."""
    amp, n = 7.0, 3
    assert energy_barrier(amp, n) == pytest.approx(2 * amp / n)
    unstable, stable = 0.0, np.pi / n
    eps = 1e-6
    for t0, sign in [(unstable, +1), (stable, -1)]:
        slope = (sine_unit_torque(t0 + eps, amp, n)
                 - sine_unit_torque(t0 - eps, amp, n)) / (2 * eps)
        assert np.sign(slope) == sign
    assert sine_unit_energy(stable, amp, n) == pytest.approx(0.0, abs=1e-12)
    assert sine_unit_energy(unstable, amp, n) == pytest.approx(2 * amp / n)


def test_prototype_min_and_max_settings():
    """Eq. 13: at (0, pi/2) only the 4th order is left, with amplitude 2 A_2 = 3.6 N m."""
    th = np.linspace(0, 2 * np.pi, 4001)
    t_min = prototype_torque(th, 0.0, np.pi / 2)
    assert np.allclose(t_min, 3.6 * np.sin(4 * th), atol=1e-12)
    harm, p = prototype_harmonics(0.0, 0.0)
    assert harm.orders == (2, 4)
    assert p[0::2] == pytest.approx((17.6, 3.6))
    assert np.allclose(harm.torque(th, p), prototype_torque(th, 0.0, 0.0), atol=1e-12)


def test_prototype_reachable_and_inverse():
    d = np.linspace(0, np.pi / 2, 91)
    reach = prototype_reachable(d)
    assert np.allclose(reach["main"], 17.6 * np.abs(np.cos(d)), atol=1e-12)
    assert np.allclose(reach["parasitic"], 3.6 * np.abs(np.cos(2 * d)), atol=1e-12)
    assert np.all(reach["peak"] >= reach["main"] - 1e-9)
    p1, p2 = prototype_phases(9.0, 0.4)
    _, p = prototype_harmonics(p1, p2)
    assert p[0] == pytest.approx(9.0)
    assert p[1] == pytest.approx(0.4)
    with pytest.raises(ValueError, match="unreachable"):
        prototype_phases(18.0, 0.0)


def test_preset_energy_prototype():
    """Sec. 5.3: aligned units, barrier of the 2nd orders 2 * 2 * 8.8 / 2 = 17.6 J."""
    assert preset_energy(*prototype_harmonics(0.0, 0.0)) == pytest.approx(
        17.6, rel=1e-6)


def test_rotor_inertia_scaling_law():
    """Eq. 6 by hand for E = 9.35 J, and J ~ E^(5/3)."""
    rho, e_rho, eta = 7750.0, 668e3, 0.6
    energy = 18.7 / 2
    m_mag = rho * energy / (eta * e_rho)
    v = 0.95 * m_mag / rho
    r = (v / (3 * np.pi)) ** (1 / 3)
    assert rotor_inertia(18.7, 2) == pytest.approx(0.5 * rho * v * r**2, rel=1e-12)
    ratio = rotor_inertia(2 * 18.7, 2) / rotor_inertia(18.7, 2)
    assert ratio == pytest.approx(2 ** (5 / 3), rel=1e-12)
    assert rotor_inertia(18.7, 2, reading="2A/n") == pytest.approx(
        rotor_inertia(2 * 18.7, 2))


def test_models_evaluate_on_casadi_symbols():
    """The same functions build CasADi expressions with the same values."""
    th, p1, p2, amp = (ca.SX.sym(n) for n in ("th", "p1", "p2", "A"))
    f = ca.Function("f", [th, p1, p2, amp], [
        adaptive_spring_torque(th, amp, 2, p1, p2),
        prototype_torque(th, p1, p2),
        rotor_inertia(amp, 2),
        adaptive_amplitude_phase(amp, 2, p1, p2)[0],
    ])
    args = (0.7, 0.1, 1.2, 9.0)
    out = [float(v) for v in f(*args)]
    assert out[0] == pytest.approx(adaptive_spring_torque(*args[:1], 9.0, 2, 0.1, 1.2))
    assert out[1] == pytest.approx(prototype_torque(0.7, 0.1, 1.2))
    assert out[2] == pytest.approx(rotor_inertia(9.0, 2))
    assert out[3] == pytest.approx(adaptive_amplitude_phase(9.0, 2, 0.1, 1.2)[0])


@pytest.mark.parametrize("bad", [-1.0, np.nan, np.inf])
def test_bad_amplitude(bad):
    with pytest.raises(ValueError, match="amplitude"):
        AdaptiveSpring(2, unit_amplitude=bad)
    with pytest.raises(ValueError, match="amplitude"):
        rotor_inertia(bad, 2)


@pytest.mark.parametrize("bad", [0, -2, 1.5, np.nan, "2", True])
def test_bad_order(bad):
    for kind in (SineSpring, AdaptiveSpring):
        with pytest.raises(ValueError, match="order"):
            kind(bad)
    with pytest.raises(ValueError, match="order"):
        FourierSeriesSpring((2, bad))
    with pytest.raises(ValueError, match="order"):
        magnet_energy(1.0, bad)


def test_bad_inverse_reading_and_kinds():
    with pytest.raises(ValueError, match="unreachable"):
        adaptive_phases(21.0, 0.0, 10.0, 2)
    with pytest.raises(ValueError, match="resultant"):
        adaptive_phases(-1.0, 0.0, 10.0, 2)
    with pytest.raises(ValueError, match="reading"):
        magnet_energy(1.0, 2, reading="A")
    with pytest.raises(ValueError, match="polar"):
        FourierSeriesSpring((1, 2), polar="yes")
    with pytest.raises(ValueError, match="rotor_inertia"):
        PrototypeSpring(rotor_inertia=-1.0)
    with pytest.raises(ValueError, match="p"):
        preset_energy(FourierSeriesSpring((1, 2)), (1.0, 0.0))
