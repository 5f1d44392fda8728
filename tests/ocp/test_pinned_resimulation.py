"""The re-simulation pinned on one revolution without spring (N = 300, no committed
result): its torque defect equals the definition in its docstring evaluated with an
integrator of the test's own (RK4, 32 substeps per sample, from every OCP node), and
by default it runs the open loop from rest, with the package's simulator."""

from __future__ import annotations

import numpy as np
import pytest

from ams import ocp
from ams.core.params import default_setup
from ams.drivetrain import model as drivetrain
from ams.ocp import OcpConfig, resimulate
from ams.springs.kinds import NoSpring

SETUP = default_setup()
ONE_TURN = OcpConfig(rpm=600.0, revolutions=1.0, starts=1, spring=NoSpring())


@pytest.fixture(scope="module")
def solved() -> ocp.OcpResult:
    return ocp.solve(ONE_TURN)


def _one_step(r: ocp.OcpResult, substeps: int = 32) -> np.ndarray:
    """Speed after one sample from every node (theta_k, omega_k) under u_k, by RK4."""
    dconf, p = ONE_TURN.drivetrain(), r.design
    x = np.vstack([r.theta[:-1], r.omega[:-1]])
    h = ONE_TURN.sample_time / substeps

    def f(x: np.ndarray) -> np.ndarray:
        return np.asarray(drivetrain.reduced_rhs(x, r.torque, p, dconf, SETUP))

    for _ in range(substeps):
        k1 = f(x)
        k2 = f(x + 0.5 * h * k1)
        k3 = f(x + 0.5 * h * k2)
        k4 = f(x + h * k3)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return x[1]


def test_torque_defect_is_its_definition(solved) -> None:
    r = solved
    sim = resimulate(r)
    mass, _ = drivetrain.reduced_terms(r.theta[1:], r.omega[1:], r.design,
                                       ONE_TURN.drivetrain(), SETUP)
    delta = mass * (r.omega[1:] - _one_step(r)) / ONE_TURN.sample_time
    defect = np.sqrt(np.mean(delta**2)) / np.sqrt(np.mean(r.torque**2))
    assert 1e-5 < defect < 0.005
    assert sim.torque_defect == pytest.approx(defect, rel=1e-3)
    assert sim.energy_balance_error < 1e-8


def test_open_loop_by_default(solved) -> None:
    r = solved
    sim = resimulate(r)
    open_loop = drivetrain.simulate_reduced(r.torque, r.design, ONE_TURN.drivetrain(),
                                            ONE_TURN.sample_time, SETUP, substeps=16)[:, 1]
    np.testing.assert_allclose(sim.omega, open_loop, rtol=1e-6, atol=1e-4)
    deviation = np.max(np.abs(open_loop - r.omega)) / ONE_TURN.mean_speed
    assert deviation > 0 and sim.max_speed_deviation == pytest.approx(deviation, rel=1e-6)
    closed = resimulate(r, open_loop=False)
    assert closed.max_speed_deviation == 0.0
