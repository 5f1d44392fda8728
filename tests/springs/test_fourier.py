"""Fourier decomposition into sinusoidal units (Sec. 2.1)."""

import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ams.drivetrain import targets
from ams.springs import fourier
from ams.springs.inertia import magnet_energy, rotor_inertia
from ams.springs.series import FourierSeriesSpring

SIGNAL = FourierSeriesSpring((1, 2, 5, 7), polar=True)
#: Amplitudes (N m) and phases (rad) of the units of SIGNAL.
AMPLITUDES, PHASES = (0.8, 3.0, 0.7, 0.2), (0.5, 0.3, -0.1, 0.05)
DESIGN = np.ravel(np.column_stack([AMPLITUDES, PHASES]))


def _signal(theta):
    return SIGNAL.torque(theta, DESIGN)


def test_reconstructs_known_signal_exactly_uniform():
    th = np.linspace(0, 2 * np.pi, 64, endpoint=False)
    dec = fourier.decompose(th, _signal(th), max_order=10)
    spring, p = fourier.units(dec, n_units=4)
    assert spring == SIGNAL
    assert np.allclose(p, DESIGN, atol=1e-12)
    assert dec.residual_rms < 1e-12
    assert abs(dec.mean) < 1e-12
    # The uniform fit is the DFT.
    dft = np.fft.rfft(_signal(th)) / th.size
    assert np.allclose(dec.amplitudes, 2 * np.abs(dft[1:11]), atol=1e-12)


@settings(max_examples=30, deadline=None)
@given(shift=st.floats(-7.0, 7.0), seed=st.integers(0, 10_000))
def test_invariant_to_grid_shift_and_nonuniform(shift, seed):
    """Any shift of the sample grid (uniform or random) gives the same units."""
    rng = np.random.default_rng(seed)
    for th in (np.linspace(0, 2 * np.pi, 40, endpoint=False) + shift,
               np.sort(rng.uniform(0, 2 * np.pi, 60)) + shift):
        dec = fourier.decompose(th, _signal(th), max_order=8)
        _, p = fourier.units(dec, n_units=4)
        assert np.allclose(p, DESIGN, atol=1e-9)


def test_unsorted_and_closing_sample():
    th = np.linspace(0, 2 * np.pi, 33)  # includes theta = 2 pi, same torque as 0
    perm = np.random.default_rng(1).permutation(th.size)
    dec = fourier.decompose(th[perm], _signal(th)[perm], max_order=8)
    assert np.allclose(fourier.units(dec, 4)[1][0::2], AMPLITUDES, atol=1e-12)


def test_truncation_error_follows_parseval():
    th = np.linspace(0, 2 * np.pi, 128, endpoint=False)
    dec = fourier.decompose(th, _signal(th), max_order=10)
    err = fourier.truncation_error(dec, th, _signal(th))
    amps_sorted = np.sort(np.asarray(AMPLITUDES))[::-1]
    for k in range(5):
        expected = np.sqrt(np.sum(amps_sorted[k:] ** 2) / 2)
        assert err[k] == pytest.approx(expected, abs=1e-12)
    assert np.all(np.diff(err) <= 1e-15)


def test_mean_is_reported_not_dropped():
    th = np.linspace(0, 2 * np.pi, 50, endpoint=False)
    with pytest.warns(fourier.MeanTorqueWarning, match="mean torque"):
        dec = fourier.decompose(th, _signal(th) + 1.25, max_order=8)
    assert dec.mean == pytest.approx(1.25, abs=1e-12)
    assert np.allclose(fourier.reconstruct(th, dec), _signal(th) + 1.25, atol=1e-12)
    assert np.allclose(fourier.reconstruct(th, dec, include_mean=False), _signal(th), atol=1e-12)


def test_slider_crank_target_has_zero_mean_and_matches_finite_differences():
    th = np.linspace(0, 2 * np.pi, 720, endpoint=False)
    omega = 50.0
    torque = targets.slider_crank_inertial_torque(th, 0.05, 0.15, 2.0, omega)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        dec = fourier.decompose(th, torque, max_order=20)
    assert abs(dec.mean) < 1e-10
    # dE/dtheta with E = m x'^2 omega^2 / 2, by central differences
    h = 1e-5
    energy = [0.5 * 2.0 * (targets.slider_crank_velocity_ratio(th + s, 0.05, 0.15) * omega) ** 2
              for s in (h, -h)]
    assert np.allclose((energy[0] - energy[1]) / (2 * h), torque, atol=1e-6)


def test_unit_energies_use_eq6():
    th = np.linspace(0, 2 * np.pi, 64, endpoint=False)
    dec = fourier.decompose(th, _signal(th), max_order=10)
    out = fourier.unit_energies(dec)
    i = int(np.flatnonzero(dec.orders == 2)[0])
    assert out["energy"][i] == pytest.approx(magnet_energy(3.0, 2))
    assert out["inertia"][i] == pytest.approx(rotor_inertia(3.0, 2))


@pytest.mark.parametrize(
    ("theta", "torque", "order", "match"),
    [
        ([], [], None, "empty"),
        ([0.0, 1.0, 2.0], [1.0, np.nan, 0.0], None, "finite"),
        ([0.0, np.pi, 2 * np.pi], [0.0, 1.0, 5.0], 1, "not periodic"),
        (np.linspace(0, 3 * np.pi, 20), np.zeros(20), None, "more than one period"),
        (np.linspace(0, 2 * np.pi, 8, endpoint=False), np.zeros(8), 5, "at least"),
        (np.linspace(0, 2 * np.pi, 8, endpoint=False), np.zeros(8), 1.5, "max_order"),
        (np.zeros((2, 2)), np.zeros((2, 2)), None, "1-D"),
    ],
)
def test_bad_input(theta, torque, order, match):
    with pytest.raises(ValueError, match=match):
        fourier.decompose(theta, torque, max_order=order)


def test_clustered_samples_cannot_resolve_high_order():
    th = np.linspace(0, 0.5, 40)  # all samples within a quarter turn
    with pytest.raises(ValueError, match="do not resolve"):
        fourier.decompose(th, np.sin(th), max_order=10)


def test_fourbar_target_is_the_derivative_of_load_kinetic_energy():
    from ams.core.params import default_setup
    from ams.drivetrain.linkage import kinematics

    setup = default_setup()
    th = np.linspace(0, 2 * np.pi, 360, endpoint=False)
    omega = 40.0

    def kinetic(t):
        return 0.5 * setup.load.inertia * (kinematics(t, setup.linkage).ratio * omega) ** 2

    h = 1e-5
    torque = targets.fourbar_load_torque(th, omega, damping=False)
    assert np.allclose((kinetic(th + h) - kinetic(th - h)) / (2 * h), torque, atol=1e-7)
    dec = fourier.decompose(th, torque, max_order=30)
    assert abs(dec.mean) < 1e-10  # a conservative load torque has no mean
    with pytest.warns(fourier.MeanTorqueWarning):
        with_loss = fourier.decompose(th, targets.fourbar_load_torque(th, omega), max_order=30)
    r2 = kinematics(th, setup.linkage).ratio ** 2
    assert with_loss.mean == pytest.approx(setup.load.damping * omega * np.mean(r2), rel=1e-9)


def test_graded_grid_with_content_above_the_fitted_order() -> None:
    """On a graded (non-uniform) periodic grid, a signal with orders 7 and 11 above
    the fitted order 4: quadrature-weighted least squares is the L2 projection, so the
    low orders come out as if the high ones were not there (unweighted least squares
    lets them leak in by about 1e-2 N m, which this test would catch)."""
    m = 300
    u = np.arange(m) / m
    theta = 2 * np.pi * (u + 0.35 * np.sin(2 * np.pi * u) / (2 * np.pi))
    torque = 3 * np.sin(2 * (theta + 0.2)) + np.sin(7 * theta) + 0.5 * np.cos(11 * theta)
    dec = fourier.decompose(theta, torque, max_order=4)
    np.testing.assert_allclose(dec.amplitudes, [0.0, 3.0, 0.0, 0.0], atol=1e-5)
    assert abs(dec.phases[1] - 0.2) < 1e-6
    assert abs(dec.mean) < 1e-6
