"""The drivetrain's loss power with a table load and Coulomb friction by hand, the
documented defaults (assembly branch +1, 8 RK4 substeps, at most 64, frozen configs)
and the simulator's refusals (the sample where it diverged, bad control shapes, a
closed loop without a positive step count), all on tiny inputs."""

from __future__ import annotations

import dataclasses

import casadi as ca
import numpy as np
import pytest

from ams.core import loads as mech
from ams.core.params import default_setup
from ams.drivetrain import linkage as lk
from ams.drivetrain import model, sim


def test_loss_power_with_a_table_load_and_coulomb_friction() -> None:
    th = mech.grid(32)
    damping = 0.02 + 0.01 * np.cos(th)
    table = mech.TableLoad(tuple(0.01 + 0.0 * th), tuple(0.0 * th), tuple(damping), 4)
    friction = mech.Coulomb(torque=0.3, speed=2.0)
    s = dataclasses.replace(default_setup(), table=table, coulomb=friction)
    cfg = model.DrivetrainConfig(theta_init=0.5)
    x = np.array([0.7, 5.0])
    c = 0.02 + 0.01 * np.cos(0.5 + 0.7)
    want = (s.linkage.crank_damping + c) * 25.0 + 0.3 * np.tanh(2.5) * 5.0
    assert float(model.dissipated_power(x, cfg, s)) == pytest.approx(want, rel=1e-9)
    # the four-bar without friction: c_c omega^2 + c_l (r omega)^2
    s0 = default_setup()
    r = lk.transmission_ratio(1.2, s0.linkage, 1)
    assert float(model.dissipated_power(x, cfg, s0)) == pytest.approx(
        (s0.linkage.crank_damping + s0.load.damping * r * r) * 25.0, rel=1e-12)


def test_documented_defaults() -> None:
    link = default_setup().linkage
    th = np.linspace(0.0, 6.0, 7)
    np.testing.assert_array_equal(lk.rocker_angle(th, link), lk.rocker_angle(th, link, 1))
    np.testing.assert_array_equal(lk.transmission_angle(th, link),
                                  lk.transmission_angle(th, link, 1))
    assert not np.allclose(lk.rocker_angle(th, link, -1), lk.rocker_angle(th, link, 1))
    with pytest.raises(dataclasses.FrozenInstanceError):
        model.DrivetrainConfig().branch = -1  # type: ignore[misc]
    x, u = ca.SX.sym("x"), ca.SX.sym("u")
    rhs = ca.Function("decay", [x, u], [-x + u])
    f = sim.step_function(rhs, 0.5)
    np.testing.assert_array_equal(float(f(1.0, 0.0, ca.DM.zeros(0))),
                                  float(sim.step_function(rhs, 0.5, 8)(1.0, 0.0, ca.DM.zeros(0))))
    assert float(f(1.0, 0.0, ca.DM.zeros(0))) != float(
        sim.step_function(rhs, 0.5, 9)(1.0, 0.0, ca.DM.zeros(0)))
    sim.step_function(rhs, 0.5, sim.MAX_SUBSTEPS)
    with pytest.raises(ValueError, match="substeps"):
        sim.step_function(rhs, 0.5, 65)


def _rhs(expr) -> ca.Function:
    x, u = ca.SX.sym("x"), ca.SX.sym("u")
    return ca.Function("f", [x, u], [expr(x, u)])


def test_simulator_refusals_and_the_diverged_sample() -> None:
    grow = _rhs(lambda x, u: x * x + u)
    # from 1e200 the first RK4 stage overflows: sample 1 is the first non-finite one
    with pytest.raises(ValueError, match="diverged at sample 1:"):
        sim.simulate(grow, [1e200], 0.1, controls=np.zeros(3), substeps=1, compile=False)
    with pytest.raises(ValueError, match="diverged at sample 1:"):
        sim.simulate(grow, [1e200], 0.1, controller=lambda k, y: 0.0, steps=3, substeps=1,
                     compile=False)
    decay = _rhs(lambda x, u: -x + u)
    with pytest.raises(ValueError, match="controls must have shape"):
        sim.simulate(decay, [1.0], 0.1, controls=np.zeros(0), compile=False)
    with pytest.raises(ValueError, match="controls must have shape"):
        sim.simulate(decay, [1.0], 0.1, controls=np.zeros((3, 2)), compile=False)
    with pytest.raises(ValueError, match="does not match"):
        sim.simulate(decay, [1.0], 0.1, controls=np.zeros(3), steps=2, compile=False)
    one = sim.simulate(decay, [1.0], 0.1, controls=np.zeros(1), steps=1, compile=False)
    assert one.steps == 1 and one.states[1, 0] == pytest.approx(np.exp(-0.1), rel=1e-9)
    for steps in (0, True, 2.0):
        with pytest.raises(ValueError, match="steps must be an integer"):
            sim.simulate(decay, [1.0], 0.1, controller=lambda k, y: 0.0, steps=steps,
                         compile=False)
    with pytest.raises(ValueError, match="controller returned"):
        sim.simulate(decay, [1.0], 0.1, controller=lambda k, y: [0.0, 1.0], steps=2,
                     compile=False)
    two = ca.Function("g", [ca.SX.sym("x"), ca.SX.sym("u", 2)], [ca.SX(0)])
    with pytest.raises(ValueError, match="controller returned"):  # one float, two inputs
        sim.simulate(two, [1.0], 0.1, controller=lambda k, y: 1.0, steps=2, compile=False)
    # a plain float, a 1-element list: the same held input (x' = -x + 1 from 0)
    for law in (lambda k, y: 1.0, lambda k, y: [1.0]):
        r = sim.simulate(decay, [0.0], 0.1, controller=law, steps=1, compile=False)
        assert r.states[1, 0] == pytest.approx(1 - np.exp(-0.1), rel=1e-9)
