"""Level 1 (convex spring sizing for a fixed motion): the same problem as the NLP
solved a second way, two conic solvers, exact feasible sets, errors."""

from __future__ import annotations

import numpy as np
import pytest

from ams import ocp
from ams.convex import feasible_sets as fsets
from ams.convex import fixed_motion as fm
from ams.core.params import default_setup
from ams.results import fixed_spring
from ams.springs.kinds import AdaptiveSpring, PrototypeSpring, SineSpring

SETUP = default_setup()
SINE = fsets.spring_set(SineSpring(polar=True))


@pytest.fixture(scope="module")
def table3() -> tuple[ocp.OcpResult, ocp.OcpResult]:
    return fixed_spring.table3()


@pytest.mark.results  # table3: the committed Table 3 solutions
def test_torque_map_reproduces_the_nlp_torque(table3) -> None:
    """u0 + G c(design) along the NLP's motion is the NLP's own torque: the affine
    map is the trapezoid step of Eq. 7b solved for u, with the same mass and Q."""
    _, spring = table3
    motion = fm.motion_of(spring)
    u0, g = fm.torque_map(motion, SINE.orders, spring.spring_inertia)
    c = fsets.design_coefficients(np.array([spring.amplitude, spring.phase]), SINE)
    np.testing.assert_allclose(u0 + g @ c, spring.torque, atol=1e-6)
    # and the spring torque basis is the drivetrain's spring law
    th = np.linspace(0, 7, 50)
    np.testing.assert_allclose(fsets.coefficient_basis(th, (2,)) @ c,
                               SineSpring().torque(th, spring.design), atol=1e-12)


@pytest.mark.results  # table3: the committed Table 3 solutions
@pytest.mark.parametrize("solver", ["CLARABEL", "SCS"])
def test_level1_on_the_nlp_motion_reproduces_the_nlp_spring(table3, solver: str) -> None:
    """Same problem, two methods: the convex optimum on IPOPT's own motion (inertia
    held at IPOPT's) is IPOPT's spring, and it costs no more than IPOPT's."""
    _, spring = table3
    opts = {"eps": 1e-9, "max_iters": 200000} if solver == "SCS" else {}
    r = fm.size_spring(fm.motion_of(spring), SINE, inertia=spring.spring_inertia,
                       solver=solver, solver_options=opts)
    assert abs(r.amplitude - spring.amplitude) <= 0.01 * spring.amplitude
    dphi = (r.phase - spring.phase + np.pi / 2) % np.pi - np.pi / 2
    assert abs(dphi) <= 0.02
    assert r.cost <= spring.cost * (1 + 1e-6)
    assert r.status == "optimal" and r.solver == solver


@pytest.mark.results  # table3: the committed Table 3 solutions
def test_two_solvers_agree_on_every_objective(table3) -> None:
    none, _ = table3
    motion = fm.motion_of(none)
    for objective in fm.OBJECTIVES:
        a = fm.size_spring(motion, SINE, inertia=1.5e-5, objective=objective)
        b = fm.size_spring(motion, SINE, inertia=1.5e-5, objective=objective, solver="SCS",
                           solver_options={"eps": 1e-5, "max_iters": 200000})
        assert abs(a.cost - b.cost) <= 1e-4 * abs(a.cost)
        np.testing.assert_allclose(a.coefficients, b.coefficients, atol=2e-2)


@pytest.mark.results  # table3: the committed Table 3 solutions
def test_disk_is_tight_for_two_pure_sines(table3) -> None:
    """Two units of amplitude A reach exactly the disk of radius 2A: the recovered
    phases reproduce the relaxed coefficients and cost, also with the bound active."""
    none, _ = table3
    motion = fm.motion_of(none)
    for unit in (10.0, 2.0):
        sset = fsets.spring_set(AdaptiveSpring(2, unit_amplitude=unit))
        r = fm.size_spring(motion, sset, inertia=SETUP.spring.prototype_rotor_inertia)
        np.testing.assert_allclose(r.design_coefficients, r.coefficients, atol=1e-7)
        assert abs(r.cost - r.relaxed_cost) <= 1e-9 * r.cost
        assert np.hypot(*r.coefficients) <= 2 * unit * (1 + 1e-7)
    # with 2A = 4 N m the bound binds (the unbounded optimum, 5.8 N m, is larger)
    assert np.hypot(*r.coefficients) == pytest.approx(4.0, rel=1e-6)
    torque = AdaptiveSpring(2, unit_amplitude=2.0).torque(motion.theta, r.design)
    np.testing.assert_allclose(torque, fsets.coefficient_basis(motion.theta, (2,))
                               @ r.coefficients, atol=1e-6)


def test_prototype_hull_is_the_convex_hull() -> None:
    """The Toeplitz set and the sampled prototype settings have the same support
    function (to the sampling resolution): the hull contains every setting and no
    more than their convex hull."""
    import cvxpy as cp

    sset = fsets.spring_set(PrototypeSpring())
    p1, p2 = fsets.unit_phases_grid(241)
    pts = np.stack([fsets.design_coefficients(np.array([a, b]), sset) for a, b in zip(p1, p2,
                                                                                   strict=True)])
    c = cp.Variable(4)
    rng = np.random.default_rng(1)
    for _ in range(5):
        d = rng.normal(size=4)
        prob = cp.Problem(cp.Maximize(d @ c), fsets.constraints(c, sset))
        prob.solve(solver="CLARABEL")
        assert prob.status == "optimal"
        assert np.max(pts @ d) <= prob.value + 1e-6
        assert prob.value <= np.max(pts @ d) + 5e-3 * np.linalg.norm(d)


@pytest.mark.results  # table3: the committed Table 3 solutions
def test_prototype_relaxation_and_recovery(table3) -> None:
    none, _ = table3
    sset = fsets.spring_set(PrototypeSpring())
    r = fm.size_spring(fm.motion_of(none), sset, inertia=SETUP.spring.prototype_rotor_inertia)
    assert r.relaxed_cost <= r.cost * (1 + 1e-9) <= r.nearest_cost * (1 + 1e-9)
    np.testing.assert_allclose(
        PrototypeSpring().torque(none.theta, r.design),
        fsets.coefficient_basis(none.theta, (2, 4)) @ r.design_coefficients, atol=1e-9)


@pytest.mark.results  # table3: the committed Table 3 solutions
def test_free_shape_budget_trade_off(table3) -> None:
    """More magnet energy never costs more; several orders never do worse than the
    order-2 unit alone under the same budget."""
    none, _ = table3
    motion = fm.motion_of(none)
    free = fsets.SpringSet("orders", (1, 2, 3, 4), (None,) * 4, budget=True)
    only2 = fsets.SpringSet("orders", (2,), (None,), budget=True)
    costs = []
    for budget in (0.0, 2.0, 5.0, 10.0):
        a = fm.size_spring(motion, free, inertia=1e-5, budget=budget)
        b = fm.size_spring(motion, only2, inertia=1e-5, budget=budget)
        assert a.cost <= b.cost * (1 + 1e-7)
        w = free.energy_weights()
        energy = sum(w[j] * np.hypot(*a.coefficients[2 * j:2 * j + 2]) for j in range(4))
        assert energy <= budget + 1e-6
        costs.append(a.cost)
    assert np.all(np.diff(costs) <= 1e-9)
    assert costs[-1] < 0.5 * costs[0]


def test_parameters_are_reused() -> None:
    motion = fm.constant_speed_motion(600.0)
    a = fm.sizing_problem(motion, SINE, 1e-5)
    assert a is fm.sizing_problem(fm.constant_speed_motion(600.0), SINE, 1e-5)
    assert a.problem.is_dcp(dpp=True)
    r1 = fm.size_spring(motion, SINE, 1e-5, torque_limit=100.0)
    r2 = fm.size_spring(motion, SINE, 1e-5, torque_limit=100.0, bounds=(0.5,))
    assert np.hypot(*r2.coefficients) <= 0.5 + 1e-7 and r2.cost >= r1.cost


@pytest.mark.results  # table3: the committed Table 3 solutions
def test_infeasible_limits_raise_with_cvxpy_status(table3) -> None:
    none, spring = table3
    with pytest.raises(fm.ConvexSolveError) as info:
        fm.size_spring(fm.motion_of(spring), SINE, inertia=spring.spring_inertia, torque_limit=3.0)
    assert info.value.status == "infeasible" and "infeasible" in str(info.value)
    budgeted = fsets.SpringSet("orders", (2,), (None,), budget=True)
    with pytest.raises(fm.ConvexSolveError, match="infeasible"):
        fm.size_spring(fm.motion_of(none), budgeted, inertia=1e-5, budget=0.0, torque_limit=15.0)


def test_bad_inputs_raise() -> None:
    motion = fm.constant_speed_motion(600.0)
    with pytest.raises(ValueError, match="torque_limit"):
        fm.size_spring(motion, SINE, torque_limit=-1.0)
    with pytest.raises(ValueError, match="budget"):
        fm.size_spring(motion, fsets.SpringSet("orders", (2,), (None,), budget=True))
    with pytest.raises(ValueError, match="inertia"):
        fm.size_spring(motion, SINE, float("nan"))
    with pytest.raises(ValueError, match="objective"):
        fm.size_spring(motion, SINE, 0.0, "power")
    with pytest.raises(ValueError, match="omega .* 5 entries"):
        fm.Motion(theta=np.zeros(5), omega=np.zeros(4), sample_time=1e-3)
    with pytest.raises(ValueError, match="kind"):
        fsets.SpringSet("cone", (2,), (1.0,))
