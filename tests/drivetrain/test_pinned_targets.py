"""The desired spring torques (Sec. 2.1) against hand values and finite differences of
an independent kinematics: the slider-crank's dead centres, the torque as the
derivative of the load's kinetic energy at constant speed, and the four-bar's
inertial and viscous terms separately."""

from __future__ import annotations

import numpy as np

from ams.core.params import default_setup
from ams.drivetrain import targets
from ams.drivetrain.linkage import rocker_angle

R, L, M = 0.05, 0.2, 3.0


def test_slider_crank_position_at_its_dead_centres() -> None:
    x = targets.slider_crank_position([0.0, np.pi / 2, np.pi], R, L)
    np.testing.assert_allclose(x, [R + L, np.sqrt(L**2 - R**2), L - R], rtol=1e-14)


def test_slider_crank_velocity_ratio_is_the_position_derivative() -> None:
    th, h = np.linspace(0.0, 2 * np.pi, 13), 1e-6
    fd = (targets.slider_crank_position(th + h, R, L)
          - targets.slider_crank_position(th - h, R, L)) / (2 * h)
    np.testing.assert_allclose(targets.slider_crank_velocity_ratio(th, R, L), fd, atol=1e-8)


def test_slider_crank_torque_is_the_kinetic_energy_slope() -> None:
    """tau = dE/dtheta with E = m x'(theta)^2 omega^2 / 2; zero mean over a turn."""
    th, h, w = np.linspace(0.1, 6.2, 17), 1e-5, 7.0

    def energy(t):
        return 0.5 * M * targets.slider_crank_velocity_ratio(t, R, L) ** 2 * w**2

    fd = (energy(th + h) - energy(th - h)) / (2 * h)
    tau = targets.slider_crank_inertial_torque(th, R, L, M, w)
    np.testing.assert_allclose(tau, fd, rtol=1e-6, atol=1e-8)
    assert np.max(np.abs(tau)) > 0.1
    turn = np.linspace(0.0, 2 * np.pi, 400, endpoint=False)
    assert abs(np.mean(targets.slider_crank_inertial_torque(turn, R, L, M, w))) < 1e-9


def test_fourbar_torque_inertial_and_viscous_terms() -> None:
    """J_l r r' omega^2 + c_l r^2 omega, r from finite differences of the rocker angle."""
    setup = default_setup()
    th, h, w = np.linspace(0.2, 6.0, 11), 1e-4, 5.0

    def psi(t):
        return rocker_angle(t, setup.linkage, 1)

    r = (psi(th + h) - psi(th - h)) / (2 * h)
    dr = (psi(th + h) - 2 * psi(th) + psi(th - h)) / h**2
    inertial = setup.load.inertia * r * dr * w**2
    viscous = setup.load.damping * r**2 * w
    assert np.max(np.abs(viscous)) > 0 and np.max(np.abs(inertial)) > 0
    no_loss = targets.fourbar_load_torque(th, w, setup, damping=False)
    np.testing.assert_allclose(no_loss, inertial, rtol=1e-5, atol=1e-6 * np.max(np.abs(inertial)))
    np.testing.assert_allclose(targets.fourbar_load_torque(th, w, setup) - no_loss, viscous,
                               rtol=1e-5, atol=1e-9)
    turn = np.linspace(0.0, 2 * np.pi, 400, endpoint=False)
    spring_part = targets.fourbar_load_torque(turn, w, setup, damping=False)
    assert abs(np.mean(spring_part)) < 1e-9 * np.max(np.abs(spring_part))
