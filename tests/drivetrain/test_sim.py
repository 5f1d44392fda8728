"""The zero-order-hold simulator: RK4 order on an exact solution, agreement with an
independent adaptive integrator, the energy balance of the drivetrain, closed loop
equal to open loop, and bad input."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.linalg import expm

from ams.core.params import default_setup
from ams.drivetrain import model as drivetrain
from ams.drivetrain import sim
from ams.drivetrain.model import DrivetrainConfig
from ams.springs.kinds import PrototypeSpring

SETUP = default_setup()
CONFIG = DrivetrainConfig(theta_init=np.pi, spring=PrototypeSpring())
DESIGN = np.array([0.05, 0.25])
TS = 1.0 / 4000.0


def _oscillator(omega: float = 30.0, damping: float = 2.0) -> tuple[ca.Function, np.ndarray]:
    """Forced damped oscillator ``q'' = -omega^2 q - 2 d q' + u`` and its system matrix."""
    x, u = ca.SX.sym("x", 2), ca.SX.sym("u")
    a = np.array([[0.0, 1.0], [-omega**2, -2 * damping]])
    rhs = ca.Function("osc", [x, u, ca.SX.sym("p", 0)], [ca.mtimes(ca.DM(a), x) + ca.vertcat(0, u)])
    return rhs, a


def _exact_zoh(a: np.ndarray, x0: np.ndarray, u: np.ndarray, ts: float) -> np.ndarray:
    """Exact sampled solution of x' = A x + B u with ZOH u (augmented matrix exponential)."""
    m = np.zeros((3, 3))
    m[:2, :2], m[1, 2] = a, 1.0
    e = expm(m * ts)
    xs = [x0]
    for uk in u:
        xs.append(e[:2, :2] @ xs[-1] + e[:2, 2] * uk)
    return np.array(xs)


def _reduced() -> ca.Function:
    return drivetrain.model_functions(CONFIG, SETUP).f_red


def _torque(n: int) -> np.ndarray:
    t = np.arange(n) * TS
    return 6.0 + 4.0 * np.sin(2 * np.pi * 7 * t) + 2.0 * np.sign(np.sin(2 * np.pi * 3 * t))


def test_rk4_is_fourth_order_on_exact_zoh_solution() -> None:
    rhs, a = _oscillator()
    rng = np.random.default_rng(0)
    u = rng.normal(size=40) * 50
    x0 = np.array([0.3, -2.0])
    ts = 0.01
    exact = _exact_zoh(a, x0, u, ts)
    errors = []
    for m in (1, 2, 4, 8):
        r = sim.simulate(rhs, x0, ts, u, substeps=m)
        errors.append(np.max(np.abs(r.states - exact)))
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(orders > 3.8) and np.all(orders < 4.3), orders
    assert errors[-1] < 1e-5 * np.max(np.abs(exact))


def test_reduced_drivetrain_agrees_with_dop853() -> None:
    """RK4 with 8 substeps of 1/32000 s against scipy's adaptive DOP853 at 1e-11."""
    u = _torque(400)
    x0 = np.array([0.0, 30.0])
    r = sim.simulate(_reduced(), x0, TS, u, DESIGN)
    ref = [x0]
    for uk in u:
        step = solve_ivp(lambda _t, y, v=uk: drivetrain.reduced_rhs(y, v, DESIGN, CONFIG, SETUP),
                         (0.0, TS), ref[-1], method="DOP853", rtol=1e-11, atol=1e-11)
        ref.append(step.y[:, -1])
    ref = np.array(ref)
    assert np.max(np.abs(r.states - ref)) < 1e-8
    assert r.states.shape == (401, 2) and r.controls.shape == (400,)
    np.testing.assert_allclose(r.time[-1], 400 * TS)


def test_energy_balance_of_drivetrain_with_zoh_torque() -> None:
    """Motor work = change of kinetic + spring energy + viscous loss (Eq. 5, 9),
    integrated along with the state."""
    x, u, p = ca.SX.sym("x", 4), ca.SX.sym("u"), ca.SX.sym("p", 2)
    dx = ca.vertcat(drivetrain.reduced_rhs(x[:2], u, p, CONFIG, SETUP), u * x[1],
                    drivetrain.dissipated_power(x[:2], CONFIG, SETUP))
    rhs = ca.Function("red_energy", [x, u, p], [dx])
    n = 2000
    r = sim.simulate(rhs, [0.0, 0.0, 0.0, 0.0], TS, _torque(n), DESIGN)
    s0, s1 = r.states[0], r.states[-1]

    def stored(s: np.ndarray) -> float:
        return float(drivetrain.kinetic_energy(s[:2], DESIGN, CONFIG, SETUP)
                     + CONFIG.spring.energy(s[0], DESIGN))

    work, loss = s1[2], s1[3]
    assert work > 10.0 and loss > 0.1
    assert abs(work - loss - (stored(s1) - stored(s0))) < 1e-8 * work
    # a wrong sign of the spring torque breaks the balance
    flipped = 2 * CONFIG.spring.torque(x[0], p) / drivetrain.reduced_terms(
        x[0], x[1], p, CONFIG, SETUP)[0]
    bad = ca.Function("bad", [x, u, p], [ca.vertcat(dx[0], dx[1] - flipped, dx[2:])])
    rb = sim.simulate(bad, [0.0, 0.0, 0.0, 0.0], TS, _torque(n), DESIGN).states[-1]
    assert abs(rb[2] - rb[3] - (stored(rb) - stored(s0))) > 1e-3 * rb[2]


@pytest.mark.parametrize("compile_c", [True, False])
def test_closed_loop_equals_open_loop(compile_c: bool) -> None:
    u = _torque(500)
    x0 = np.array([0.1, 20.0])
    seen = []

    def controller(k: int, y: np.ndarray) -> float:
        seen.append(y.copy())
        return float(u[k])

    closed = sim.simulate(_reduced(), x0, TS, p=DESIGN, steps=u.size, controller=controller,
                          compile=compile_c)
    open_ = sim.simulate(_reduced(), x0, TS, u, DESIGN, compile=compile_c)
    np.testing.assert_allclose(closed.states, open_.states, rtol=1e-12, atol=1e-12)
    np.testing.assert_array_equal(closed.controls, u)
    np.testing.assert_array_equal(np.array(seen), closed.states[:-1])
    np.testing.assert_array_equal(closed.measurements, closed.states[:-1])


def test_measurement_hook_and_state_feedback() -> None:
    """A proportional speed loop on a measured speed: the controller sees measure(x_k)
    and drives the speed to its set point."""
    target = 40.0

    def measure(xk: np.ndarray) -> np.ndarray:
        return np.array([xk[1]])

    r = sim.simulate(_reduced(), [0.0, 0.0], TS, p=DESIGN, steps=4000, measure=measure,
                     controller=lambda k, y: float(np.clip(2.0 * (target - y[0]), -30, 30)))
    assert r.measurements.shape == (4000, 1)
    np.testing.assert_array_equal(r.measurements[:, 0], r.states[:-1, 1])
    assert abs(np.mean(r.states[-400:, 1]) - target) < 0.1 * target


def test_step_function_is_built_once_and_compiled_map_agrees() -> None:
    f = _reduced()
    a = sim.step_function(f, TS, 8)
    assert sim.step_function(f, TS, 8) is a
    assert sim.step_function(f, TS, 4) is not a
    c = sim.step_function(f, TS, 8, compile=True)
    x = np.array([0.2, 35.0])
    np.testing.assert_allclose(np.asarray(c(x, 3.0, DESIGN)), np.asarray(a(x, 3.0, DESIGN)),
                               rtol=1e-13, atol=1e-13)


def test_bad_input_raises() -> None:
    f = _reduced()
    with pytest.raises(ValueError, match="sample_time"):
        sim.simulate(f, [0, 0], -1e-3, np.zeros(3), DESIGN)
    with pytest.raises(ValueError, match="sample_time"):
        sim.step_function(f, float("nan"))
    with pytest.raises(ValueError, match="substeps"):
        sim.simulate(f, [0, 0], TS, np.zeros(3), DESIGN, substeps=0)
    with pytest.raises(ValueError, match="substeps"):
        sim.step_function(f, TS, 2.5)
    with pytest.raises(ValueError, match="x0"):
        sim.simulate(f, [0, np.inf], TS, np.zeros(3), DESIGN)
    with pytest.raises(ValueError, match="x0"):
        sim.simulate(f, [0, 0, 0], TS, np.zeros(3), DESIGN)
    with pytest.raises(ValueError, match="p must"):
        sim.simulate(f, [0, 0], TS, np.zeros(3), [1.0])
    with pytest.raises(ValueError, match="controls"):
        sim.simulate(f, [0, 0], TS, np.zeros((3, 2)), DESIGN)
    with pytest.raises(ValueError, match="controls"):
        sim.simulate(f, [0, 0], TS, np.array([0.0, np.nan]), DESIGN)
    with pytest.raises(ValueError, match="exactly one"):
        sim.simulate(f, [0, 0], TS, p=DESIGN, steps=3)
    with pytest.raises(ValueError, match="steps"):
        sim.simulate(f, [0, 0], TS, p=DESIGN, controller=lambda k, y: 0.0)
    with pytest.raises(ValueError, match="method"):
        sim.step_function(f, TS, method="euler")
    with pytest.raises(ValueError, match="rhs"):
        sim.simulate(lambda x, u: x, [0, 0], TS, np.zeros(3))
    with pytest.raises(ValueError, match="non-finite"):
        sim.simulate(f, [0, 0], TS, p=DESIGN, steps=3, controller=lambda k, y: float("nan"))
