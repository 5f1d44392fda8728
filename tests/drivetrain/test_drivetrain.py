"""Drivetrain model: the Table 2 DAE and the reduced ODE agree; energy balance;
the spring and inertia laws; the model's symmetries."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from ams.core.params import default_setup
from ams.drivetrain import model as drivetrain
from ams.drivetrain.model import DrivetrainConfig
from ams.springs.adaptive import adaptive_spring_torque
from ams.springs.inertia import rotor_inertia
from ams.springs.kinds import AdaptiveSpring, FourierSeriesSpring, PrototypeSpring, SineSpring
from ams.springs.prototype import prototype_torque
from ams.springs.sine import sine_unit_torque

SETUP = default_setup()
SINE = DrivetrainConfig(theta_init=3.3, spring=SineSpring(order=2))
DESIGN = np.array([15.0, 0.1])
TS = 1 / 2000
#: A zero-order-hold torque sequence: 0.25 s of a ramp-up torque with ripple, N m
U = 12.0 * np.cos(np.linspace(0, 9, 500)) + 4.0


def test_table2_dimensions() -> None:
    fn = drivetrain.model_functions(SINE, SETUP)
    assert [fn.f_ode.size1_in(i) for i in range(4)] == [6, 3, 1, 2]
    assert fn.f_ode.size1_out(0) == 6
    assert fn.f_alg.size1_out(0) == 3
    assert fn.h.size1_out(0) == 3
    assert len(drivetrain.STATE_NAMES) == 6 and len(drivetrain.ALG_NAMES) == 3
    assert len(drivetrain.OUTPUT_NAMES) == 3


MIRROR = DrivetrainConfig(theta_init=-3.3, branch=-1, direction=-1, spring=SINE.spring)
REVERSED = DrivetrainConfig(theta_init=3.3, branch=1, direction=-1, spring=SINE.spring)


@pytest.mark.parametrize("config", [SINE, MIRROR, REVERSED], ids=["default", "mirror",
                                                                   "reversed"])
def test_dae_equals_reduced_ode(config: DrivetrainConfig) -> None:
    """IDAS on the 6+3 DAE vs the package simulator (RK4) on the 2-state reduced ODE,
    same ZOH torque; also for the mirrored assembly and the reversed rotation, where
    a dropped rotation sense in either model would show."""
    traj, alg = drivetrain.simulate_dae(U, DESIGN, config, TS, SETUP, tol=1e-11)
    red = drivetrain.simulate_reduced(U, DESIGN, config, TS, SETUP, substeps=32)
    assert red[-1, 0] > 2 * np.pi  # it really moved: more than a revolution
    np.testing.assert_allclose(traj[:, 0], red[:, 0], atol=1e-7)
    np.testing.assert_allclose(traj[:, 1], red[:, 1], atol=1e-6)
    # the DAE keeps its invariants: rocker angle and speed follow the kinematics
    consistent = np.array([drivetrain.consistent_dae_state(r, config, SETUP) for r in red])
    np.testing.assert_allclose(traj[:, 2:], consistent[:, 2:], atol=1e-6)
    # the algebraic spring torque is the spring law at the spring angle
    np.testing.assert_allclose(alg[:, 2], config.spring.torque(traj[:, 5], DESIGN),
                               atol=1e-8)
    # outputs y = (theta_motor, omega_motor, theta_linkage)
    fn = drivetrain.model_functions(config, SETUP)
    y = np.asarray(fn.h(traj[-1], alg[-1], U[-1], DESIGN)).ravel()
    np.testing.assert_allclose(y, traj[-1][[0, 1, 3]])


def test_energy_balance_of_the_reduced_ode() -> None:
    """Motor work = kinetic + spring energy change + viscous loss."""
    def rhs(_t: float, y: np.ndarray) -> np.ndarray:
        x = y[:2]
        u = 8.0
        return np.concatenate([drivetrain.reduced_rhs(x, u, DESIGN, SINE, SETUP),
                               [u * x[1], drivetrain.dissipated_power(x, SINE, SETUP)]])

    sol = solve_ivp(rhs, (0, 0.4), np.zeros(4), method="DOP853", rtol=1e-11, atol=1e-11)
    x0, x1 = sol.y[:2, 0], sol.y[:2, -1]
    work, loss = sol.y[2, -1], sol.y[3, -1]
    ke = [drivetrain.kinetic_energy(x, DESIGN, SINE, SETUP) for x in (x0, x1)]
    stored = (ke[1] - ke[0]
              + SINE.spring.energy(x1[0], DESIGN)
              - SINE.spring.energy(x0[0], DESIGN))
    assert work > 1.0 and loss > 0.0
    assert abs(work - stored - loss) < 1e-7 * work


@pytest.mark.parametrize(
    ("spec", "design"),
    [(SineSpring(2), np.array([12.0, 0.3])),
     (AdaptiveSpring(2, unit_amplitude=10.0), np.array([0.2, 0.9])),
     (PrototypeSpring(), np.array([0.1, 0.5]))],
)
def test_spring_torque_is_minus_energy_gradient(spec, design: np.ndarray) -> None:
    th = np.linspace(0, 2 * np.pi, 200)
    h = 1e-6
    up, down = spec.energy(th + h, design), spec.energy(th - h, design)
    grad = (up - down) / (2 * h)
    np.testing.assert_allclose(spec.torque(th, design), -grad, atol=1e-6)


def test_spring_models_agree_with_springs_module() -> None:
    th = np.linspace(0, 2 * np.pi, 50)
    np.testing.assert_allclose(  # the polar form is Eq. 1 as written
        SineSpring(2, polar=True).torque(th, [12.0, 0.3]),
        sine_unit_torque(th, 12.0, 2, 0.3))
    np.testing.assert_allclose(
        SineSpring(2).torque(th, SineSpring(2).design(12.0, 0.3)),
        sine_unit_torque(th, 12.0, 2, 0.3))
    np.testing.assert_allclose(
        AdaptiveSpring(2, 10.0).torque(th, [0.2, 0.9]),
        adaptive_spring_torque(th, 10.0, 2, 0.2, 0.9))
    np.testing.assert_allclose(
        PrototypeSpring().torque(th, [0.1, 0.5]),
        prototype_torque(th, 0.1, 0.5))


def test_eq6_inertia_power_law_matches_springs_module() -> None:
    spec = SineSpring(2)
    for amp in (1.0, 8.6, 18.7, 30.0):
        ref = rotor_inertia(amp, 2)
        assert abs(spec.inertia([amp, 0.0], SETUP) - ref) < 1e-6 * ref
    assert abs(spec.inertia([0.0, 0.0], SETUP)) < 1e-25
    # the smoothed law has a finite second derivative at A = 0
    a = ca.SX.sym("a")
    inertia = spec.inertia(ca.vertcat(a, 0), SETUP)
    d2 = ca.Function("d2", [a], [ca.hessian(inertia, a)[0]])
    assert np.isfinite(float(d2(0.0)))
    proto = PrototypeSpring()
    assert proto.inertia([0, 0], SETUP) == SETUP.spring.prototype_rotor_inertia


def test_mirror_configuration_has_identical_dynamics() -> None:
    """Branch -1 turning the other way from -theta_init is the mirror image of the
    default, so the reduced dynamics must be identical."""
    mirror = DrivetrainConfig(theta_init=-3.3, branch=-1, direction=-1, spring=SINE.spring)
    th = np.linspace(0, 20, 300)
    w = np.full_like(th, 60.0)
    for a, b in zip(drivetrain.reduced_terms(th, w, DESIGN, SINE, SETUP),
                    drivetrain.reduced_terms(th, w, DESIGN, mirror, SETUP), strict=True):
        np.testing.assert_allclose(a, b, atol=1e-10)


def test_bad_configuration_raises() -> None:
    with pytest.raises(ValueError, match="branch"):
        DrivetrainConfig(branch=2)
    with pytest.raises(ValueError, match="direction"):
        DrivetrainConfig(direction=0)
    with pytest.raises(ValueError, match="order"):
        SineSpring(order=0)
    with pytest.raises(ValueError, match="inertia"):
        PrototypeSpring(rotor_inertia=-1.0)
    with pytest.raises(ValueError, match="orders"):
        FourierSeriesSpring(orders=(2, 2))
    with pytest.raises(ValueError, match="theta_init"):
        DrivetrainConfig(theta_init=float("nan"))
