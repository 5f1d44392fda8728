"""Every spring kind against its own formulas at hand-picked designs: the torque is the
series of its Fourier coefficients and minus the derivative of its energy, the defaults,
boxes, starts and resultants are the documented ones, and the Eq. 6 smoothing."""

import dataclasses

import numpy as np
import pytest

from ams.springs import adaptive, fourier, inertia, kinds, prototype, series, sine

THETA = np.array([0.0, 0.4, 1.3, 2.9, 4.4, 6.0])


def _series_torque(kind, p, theta=THETA):
    """``sum a_n sin(n theta) + b_n cos(n theta)`` of the kind's coefficients."""
    coef = np.asarray(kind.coefficients(p), dtype=float)
    orders = getattr(kind, "orders", (kind.main_order,))
    return sum(coef[2 * j] * np.sin(n * theta) + coef[2 * j + 1] * np.cos(n * theta)
               for j, n in enumerate(orders))


def _minus_slope(kind, p, theta=THETA, h=1e-6):
    return -(kind.energy(theta + h, p) - kind.energy(theta - h, p)) / (2 * h)


CASES = [
    (kinds.SineSpring(order=3), np.array([1.5, -0.7])),
    (kinds.SineSpring(order=2, polar=True), np.array([2.0, 0.3])),
    (adaptive.AdaptiveSpring(order=2, unit_amplitude=3.0), np.array([0.2, 1.1])),
    (prototype.PrototypeSpring(), np.array([0.3, -0.5])),
    (series.FourierSeriesSpring((2, 5)), np.array([1.0, -2.0, 0.5, 0.25])),
    (series.FourierSeriesSpring((1, 3), polar=True), np.array([2.0, 0.4, 1.5, -0.2])),
]


@pytest.mark.parametrize(("kind", "p"), CASES, ids=lambda c: getattr(c, "name", ""))
def test_torque_is_its_coefficient_series_and_minus_the_energy_slope(kind, p):
    torque = kind.torque(THETA, p)
    assert torque == pytest.approx(_series_torque(kind, p), abs=1e-12)
    assert torque == pytest.approx(_minus_slope(kind, p), abs=1e-6)
    u = kind.energy(np.linspace(0, 2 * np.pi, 2001), p)
    assert u.min() >= -1e-12  # zero at the stable equilibria, never below


def test_unit_formulas_by_hand():
    assert sine.sine_unit_torque(0.5, 2.0, 3, 0.1) == pytest.approx(2.0 * np.sin(1.8))
    assert sine.sine_unit_energy(0.5, 2.0, 3, 0.1) == pytest.approx(2.0 / 3 * (1 + np.cos(1.8)))
    assert adaptive.adaptive_spring_energy(0.5, 2.0, 3, 0.1, 0.4) == pytest.approx(
        2.0 / 3 * (2 + np.cos(1.8) + np.cos(2.7)))
    assert adaptive.pair_coefficients(3.0, 2, 0.1, 0.4) == pytest.approx(
        [3.0 * (np.cos(0.2) + np.cos(0.8)), 3.0 * (np.sin(0.2) + np.sin(0.8))])
    assert prototype.prototype_energy(np.array([0.0, 1.0]), 0.1, 0.4, (2.0, 1.0), 2) == \
        pytest.approx([sum(a / n * (2 + np.cos(n * (t + 0.1)) + np.cos(n * (t + 0.4)))
                           for a, n in ((2.0, 2), (1.0, 4))) for t in (0.0, 1.0)])


def test_no_spring_is_zero_everywhere():
    k = kinds.NoSpring()
    assert k.order == 2 and k.structure == kinds.SineSpring(2)
    assert k.torque(THETA, np.zeros(2)).tolist() == [0.0] * 6
    assert k.energy(THETA, np.zeros(2)).tolist() == [0.0] * 6
    assert k.inertia(np.zeros(2)) == 0.0 and k.coefficients(np.zeros(2)).size == 0
    assert [b.tolist() for b in k.design_bounds(5.0)] == [[0.0, 0.0], [0.0, 0.0]]
    assert k.resultant(np.ones(2)) == (0.0, 0.0)


def test_defaults():
    assert kinds.SineSpring().order == 2 and kinds.SineSpring().polar is False
    assert adaptive.AdaptiveSpring().order == 2
    assert adaptive.AdaptiveSpring().unit_amplitude == 10.0
    assert series.FourierSeriesSpring().orders == (2,)
    assert series.FourierSeriesSpring().polar is False
    with pytest.raises(dataclasses.FrozenInstanceError):
        series.FourierSeriesSpring().polar = True  # type: ignore[misc]


def test_zero_amplitudes_are_accepted_and_bounds_refused():
    assert adaptive.AdaptiveSpring(unit_amplitude=0.0).unit_amplitude == 0.0
    assert kinds.SineSpring().design(0.0, 0.3).tolist() == [0.0, 0.0]
    assert adaptive.adaptive_phases(0.0, 0.2, 0.0, 2) == (0.2, 0.2)
    with pytest.raises(ValueError, match="rotor_inertia"):
        series.FourierSeriesSpring(rotor_inertia=1.5)
    assert series.FourierSeriesSpring(rotor_inertia=1.0).inertia(None) == 1.0
    with pytest.raises(ValueError, match="must have 2 entries, got 3"):
        kinds.SineSpring().torque(0.0, [1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match="spring kind must be one of"):
        kinds.from_dict({"kind": "coil"})


def test_boxes_and_starts():
    two_pi = 2 * np.pi
    for k in (adaptive.AdaptiveSpring(order=2), prototype.PrototypeSpring()):
        lo, hi = k.design_bounds(5.0)
        assert lo.tolist() == [-two_pi, -two_pi] and hi.tolist() == [two_pi, two_pi]
        starts = k.start_designs(2, 5.0)  # centres -pi/4 and pi/4, units pi/8 apart
        q = np.pi / 4
        assert np.allclose(starts, [[-q - np.pi / 16, -q + np.pi / 16],
                                    [q - np.pi / 16, q + np.pi / 16]], rtol=0, atol=1e-12)
    assert sine.spread_phases(1, 2).tolist() == [0.0]
    assert sine.spread_phases(4, 1) == pytest.approx([-0.75 * np.pi, -0.25 * np.pi,
                                                      0.25 * np.pi, 0.75 * np.pi])
    assert sine.spread_phases(61, 1).size == 61
    ser = series.FourierSeriesSpring((2, 3))
    assert np.allclose(ser.start_designs(2, 8.0),
                       [[2.0 * np.cos(-np.pi / 2), 2.0 * np.sin(-np.pi / 2), 0, 0],
                        [2.0 * np.cos(np.pi / 2), 2.0 * np.sin(np.pi / 2), 0, 0]],
                       rtol=0, atol=1e-12)
    polar = series.FourierSeriesSpring((2, 3), polar=True)
    assert np.allclose(polar.start_designs(2, 8.0),
                       [[2.0, -np.pi / 4, 0, 0], [2.0, np.pi / 4, 0, 0]], rtol=0, atol=1e-12)


def test_resultants_wrap_to_one_period():
    a, ph = adaptive.AdaptiveSpring(order=2, unit_amplitude=1.5).resultant(np.array([3.0, 3.0]))
    assert a == pytest.approx(3.0) and ph == pytest.approx(3.0 - np.pi)
    a, ph = prototype.PrototypeSpring().resultant(np.array([3.0, 3.0]))
    assert a == pytest.approx(2 * prototype.PROTOTYPE_AMPLITUDES[0])
    assert ph == pytest.approx(3.0 - np.pi)
    a, ph = kinds.SineSpring(order=2, polar=True).resultant(np.array([-2.0, 0.1]))
    assert a == 2.0 and ph == pytest.approx(0.1 + np.pi / 2 - np.pi)  # flipped, wrapped
    a, ph = kinds.SineSpring(order=2).resultant(np.array([0.0, 3.0]))
    assert a == 3.0 and ph == pytest.approx(np.pi / 4)
    a, ph = series.FourierSeriesSpring((2, 3), polar=True).resultant(np.array([2.0, 3.0, 1, 1]))
    assert a == 2.0 and ph == pytest.approx(3.0 - np.pi)
    a, ph = series.FourierSeriesSpring((2, 3), polar=True).resultant(np.array([-2.0, 0.1, 1, 1]))
    assert a == 2.0 and ph == pytest.approx(0.1 - np.pi / 2)
    a, ph = series.FourierSeriesSpring((2, 3)).resultant(np.array([0.0, -3.0, 9.0, 9.0]))
    assert a == 3.0 and ph == pytest.approx(-np.pi / 4)


def test_preset_energy_sample_bounds():
    k = kinds.SineSpring(order=2)
    assert kinds.preset_energy(k, [5.0, 0.0], samples=16) == pytest.approx(2 * 5.0 / 2)
    with pytest.raises(ValueError, match=r"samples must be an integer in \[16, 10000000\]"):
        kinds.preset_energy(k, [3.0, 4.0], samples=10**7 + 1)


def test_prototype_reachable_peak_is_sampled_on_721_angles_of_one_revolution():
    d = np.array([0.0, 0.9])
    got = prototype.prototype_reachable(d)
    theta = np.linspace(0, 2 * np.pi, 721)
    for k, dk in enumerate(d):
        assert got["peak"][k] == np.max(np.abs(prototype.prototype_torque(theta, 0.0, dk)))


def test_smoothed_rotor_inertia_is_eq6_with_a_small_smoothing():
    unit = inertia.rotor_inertia(1.0, 2)
    assert inertia.INERTIA_SMOOTHING == 1e-4
    assert inertia.smoothed_rotor_inertia(0.0, 2) == pytest.approx(0.0, abs=1e-25)
    assert inertia.smoothed_rotor_inertia(4.0, 2) == pytest.approx(
        inertia.rotor_inertia(2.0, 2), rel=3e-7)
    eps = 1e-4
    assert inertia.smoothed_rotor_inertia(eps**2, 2) == pytest.approx(
        unit * ((2 * eps**2) ** (5 / 6) - eps ** (5 / 3)), rel=1e-9)
    k = kinds.SineSpring(order=2)
    assert k.inertia(np.array([0.6, 0.8])) == pytest.approx(
        inertia.smoothed_rotor_inertia(1.0, 2), rel=1e-12)
    kp = kinds.SineSpring(order=2, polar=True)
    assert kp.inertia(np.array([2.0, 0.3])) == pytest.approx(
        inertia.smoothed_rotor_inertia(4.0, 2), rel=1e-12)


def test_resolvable_order_and_sample_counts():
    for n, k in ((10, 4), (11, 5), (3, 1)):
        grid = np.linspace(0, 2 * np.pi, n, endpoint=False)
        assert fourier.max_resolvable_order(grid) == k
    grid = np.linspace(0, 2 * np.pi, 3, endpoint=False)
    assert fourier.decompose(grid, np.sin(grid)).orders.tolist() == [1]
    five = np.linspace(0, 2 * np.pi, 5, endpoint=False)
    dec = fourier.decompose(five, np.sin(2 * five), max_order=2)
    assert dec.amplitudes == pytest.approx([0.0, 1.0], abs=1e-12)
    with pytest.raises(ValueError, match="max_order 3 needs at least 7 distinct samples, got 5"):
        fourier.decompose(five, np.sin(five), max_order=3)
    with pytest.raises(ValueError, match="leave a gap"):
        fourier.decompose([0.0, 0.1, 0.2], [0.0, 1.0, 0.0])
    with pytest.raises(ValueError, match="too few samples"):
        fourier.decompose([0.0, 0.1], [0.0, 1.0])
    with pytest.raises(ValueError, match="too large"):
        fourier.basis(np.zeros(100), 5 * 10**5)  # 10^8 + 100 entries: refused before any is made


def test_the_basis_size_bound_is_inclusive(monkeypatch):
    monkeypatch.setattr(fourier, "MAX_BASIS_ENTRIES", 15)
    assert fourier.basis([0.0, 1.0, 2.0], 2).shape == (3, 5)  # exactly 15 entries: built
    with pytest.raises(ValueError, match="basis of 4 x 5 entries is too large"):
        fourier.basis([0.0, 1.0, 2.0, 3.0], 2)


def test_phases_lie_in_the_half_open_period_and_the_mean_is_kept():
    for n in (8, 12, 16):
        grid = np.linspace(0, 2 * np.pi, n, endpoint=False)
        for order in (1, 2, 3):
            dec = fourier.decompose(grid, -np.sin(order * grid))
            half = np.pi / dec.orders
            assert np.all(dec.phases >= -half) and np.all(dec.phases < half)
    grid = np.linspace(0, 2 * np.pi, 16, endpoint=False)
    with pytest.warns(fourier.MeanTorqueWarning):
        dec = fourier.decompose(grid, 0.5 + np.sin(grid))
    assert fourier.reconstruct(grid, dec) == pytest.approx(0.5 + np.sin(grid), abs=1e-12)
    errors = fourier.truncation_error(dec, grid, 0.5 + np.sin(grid))  # the mean always in
    assert errors[0] == pytest.approx(np.sqrt(0.5)) and errors[-1] == pytest.approx(0, abs=1e-12)
