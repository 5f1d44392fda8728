"""Level 1 pinned for every objective (no committed result): the conic optimum that
cvxpy reports equals the objective evaluated on the optimal coefficients by plain
numpy, and the recovered spring's cost is the metric of its own torque (RMS: Ts sum
u^2 = T rms^2 plus the rate term; peak; Eq. 9 energy). A weight that differs between
the cvxpy objective and the evaluated one breaks the first identity."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from ams.convex import feasible_sets as fsets
from ams.convex import fixed_motion as fm
from ams.core import metrics
from ams.core.params import default_setup
from ams.springs.kinds import SineSpring

SETUP = default_setup()
SINE = fsets.spring_set(SineSpring(polar=True))
_W, _TS = 20 * np.pi, 2e-3  # 600 RPM, one revolution in 50 samples
_T = _TS * np.arange(51)
# a speed that varies by +-10 % over the turn, so that every sample's speed counts
BASE = fm.Motion(theta=_W * _T + 0.1 * np.sin(_W * _T), omega=_W * (1 + 0.1 * np.cos(_W * _T)),
                 sample_time=_TS)


@pytest.mark.parametrize(("objective", "alpha"), [("rms", 0.0), ("rms", 1e-6), ("peak", 0.0),
                                                  ("energy", 0.0)])
def test_optimum_is_the_metric_at_the_optimum(objective: str, alpha: float) -> None:
    motion = dataclasses.replace(BASE, alpha=alpha)
    r = fm.size_spring(motion, SINE, inertia=0.01, objective=objective, torque_limit=20.0)
    sp = fm.sizing_problem(motion, SINE, 0.01, objective, SETUP)
    assert r.relaxed_cost == pytest.approx(float(sp.problem.value), rel=1e-5, abs=1e-9)
    u, ts, w = r.torque, motion.sample_time, motion.omega
    np.testing.assert_allclose(u, sp.u0 + sp.g @ r.design_coefficients, rtol=1e-12)
    by_hand = {"rms": ts * np.sum(u**2) + alpha / ts * np.sum(np.diff(u) ** 2),
               "peak": np.max(np.abs(u)),
               "energy": ts * np.sum(u * w[:-1]) + ts * SETUP.motor.resistance
               / SETUP.motor.torque_constant**2 * np.sum(u**2)}[objective]
    assert r.cost == pytest.approx(by_hand, rel=1e-10)
    n = u.size
    assert r.rms == pytest.approx(np.sqrt(np.sum(u**2) / n), rel=1e-12)
    assert r.peak == pytest.approx(np.max(np.abs(u)), rel=1e-12)
    assert r.energy == pytest.approx(
        metrics.energy(u, w, ts, SETUP.motor.resistance, SETUP.motor.torque_constant).total)
    # the exact (polar sine) set: the recovered spring is the relaxed optimum
    assert r.cost == pytest.approx(r.relaxed_cost, rel=1e-6, abs=1e-9)
    if objective == "rms" and alpha == 0.0:
        assert r.cost == pytest.approx(n * ts * r.rms**2, rel=1e-10)
    # the optimum beats no spring (c = 0) and a spring 10 % off the optimum
    zero = sp.u0
    worse = sp.u0 + sp.g @ (1.1 * r.design_coefficients)
    for other in (zero, worse):
        cost = {"rms": ts * np.sum(other**2) + alpha / ts * np.sum(np.diff(other) ** 2),
                "peak": np.max(np.abs(other)),
                "energy": ts * np.sum(other * w[:-1]) + ts * SETUP.motor.resistance
                / SETUP.motor.torque_constant**2 * np.sum(other**2)}[objective]
        assert r.cost <= cost * (1 + 1e-7)


def test_torque_map_is_the_drivetrains_trapezoid_step() -> None:
    """u = u0 + G c along the motion is the motor torque of Eq. 7b's trapezoid step,
    (w_k+1 - w_k) / Ts = ((u + Q_k) / M_k + (u + Q_k+1) / M_k+1) / 2, with M and Q of
    the drivetrain's reduced model (ams.drivetrain) for the sine spring of c."""
    from ams.drivetrain import model

    spring = SineSpring(polar=True)
    design = np.array([8.0, 0.3])
    rotor = float(spring.inertia(design, SETUP))
    c = fsets.design_coefficients(design, SINE)
    u0, g = fm.torque_map(BASE, SINE.orders, rotor)
    config = model.DrivetrainConfig(theta_init=BASE.theta_init, spring=spring)
    mass, q = (np.array(v, float) for v in zip(*(model.reduced_terms(t, w, design, config)
                                                 for t, w in zip(BASE.theta, BASE.omega,
                                                                 strict=True)), strict=True))
    dw = np.diff(BASE.omega) / BASE.sample_time
    u = (dw - 0.5 * (q[:-1] / mass[:-1] + q[1:] / mass[1:])) / (0.5 * (1 / mass[:-1]
                                                                       + 1 / mass[1:]))
    np.testing.assert_allclose(u0 + g @ c, u, rtol=1e-9, atol=1e-9)
