"""One sweep point solved from a neighbour, on a fake solver (no OCP solve, no committed
result): warm start used, warm start failed and the multistart solved it, both failed,
infeasible before solving; and the guard's record of a re-solve."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from ams import ocp
from ams.adaptive import points
from ams.core.params import default_setup
from ams.ocp import OcpConfig, OcpInfeasibleError, OcpSolveError
from ams.ocp.problem import as_dict
from ams.springs.kinds import SineSpring

SETUP = default_setup()
CONFIG = OcpConfig(rpm=600.0, revolutions=2.0, starts=2)


def _result(config: OcpConfig, cost: float, starts: list) -> ocp.OcpResult:
    z = np.zeros(5)
    return ocp.OcpResult(
        config=as_dict(config), time=z, theta=z, omega=z, omega_lb=z, omega_ub=z,
        torque=z[:4], spring_torque=z, design=np.array([3.0, 0.1]), amplitude=3.0, phase=0.1,
        spring_inertia=0.0, rms=cost, peak=cost, energy=cost, energy_mechanical=cost,
        energy_electrical=0.0, cost=cost, status="Solve_Succeeded", iterations=7,
        solve_time=0.0, timing={}, starts=starts)


@pytest.fixture
def solver(monkeypatch):
    """A fake ``ocp.solve``: the warm start fails when ``state["warm_fails"]``, a cold
    solve when ``state["cold_fails"]``; a cold solve reports the multistart's starts."""
    state = {"warm_fails": False, "cold_fails": False, "infeasible": False, "calls": [],
             "warm_is_multistart": False}
    designs = [np.asarray(d, float) for d in points.start_designs(CONFIG)]

    def fake(config, setup=None, n_jobs=1, warm_start=None, compile=True):
        state["calls"].append(warm_start)
        if state["infeasible"]:
            raise OcpInfeasibleError("torque_limit", "too small")
        if warm_start is not None and state["warm_is_multistart"]:
            return _result(config, 2.5, [{"design0": d, "iterations": 4} for d in designs])
        if warm_start is not None:
            if state["warm_fails"]:
                raise OcpSolveError("Restoration_Failed")
            return _result(config, 2.0, [{"design0": np.array(warm_start.design),
                                          "iterations": 5}])
        if state["cold_fails"]:
            raise OcpSolveError("Maximum_Iterations_Exceeded")
        return _result(config, 3.0, [{"design0": d, "iterations": 4} for d in designs])

    monkeypatch.setattr(ocp, "solve", fake)
    return state


def test_warm_start_used_and_cold_retry(solver) -> None:
    cold = points.solve_point(CONFIG, None, SETUP, False)
    assert isinstance(cold, points.SolvedPoint)
    assert cold.warm_from is None and not cold.cold_retry
    assert cold.total_iterations == 4 * len(points.start_designs(CONFIG))
    warm = points.solve_point(CONFIG, cold, SETUP, False)
    assert warm.cost == 2.0 and warm.warm_from == cold.config and not warm.cold_retry
    assert warm.total_iterations == 5 and solver["calls"][-1] is cold
    # ocp.solve fell back to its multistart (the starts are the start designs): cold
    solver["warm_is_multistart"] = True
    fell_back = points.solve_point(CONFIG, cold, SETUP, False)
    assert fell_back.warm_from is None and not fell_back.cold_retry
    solver["warm_is_multistart"] = False
    solver["warm_fails"] = True
    retry = points.solve_point(CONFIG, cold, SETUP, False)
    assert retry.cost == 3.0 and retry.cold_retry and retry.warm_from is None
    assert retry.wall >= 0 and retry.cpu >= 0


def test_a_fixed_design_is_kept_in_the_warm_start(solver) -> None:
    fixed = dataclasses.replace(CONFIG, spring=SineSpring(), design=(4.0, -0.2))
    prev = points.solve_point(CONFIG, None, SETUP, False)
    points.solve_point(fixed, prev, SETUP, False)
    np.testing.assert_array_equal(solver["calls"][-1].design, [4.0, -0.2])


def test_failures_are_recorded(solver) -> None:
    solver["warm_fails"] = solver["cold_fails"] = True
    prev = points.SolvedPoint(**{f.name: getattr(_result(CONFIG, 1.0, []), f.name)
                                 for f in dataclasses.fields(ocp.OcpResult)})
    failed = points.solve_point(CONFIG, prev, SETUP, False)
    assert isinstance(failed, points.FailedPoint)
    assert (failed.error, failed.status) == ("OcpSolveError", "Maximum_Iterations_Exceeded")
    assert failed.config == as_dict(CONFIG)
    check, better = points.guard_solve(CONFIG, prev, SETUP, False)
    assert better is None and check == points.GuardCheck(False, None, failed.status, 0,
                                                         check.wall)
    solver["infeasible"] = True
    infeasible = points.solve_point(CONFIG, None, SETUP, False)
    assert (infeasible.error, infeasible.status) == ("OcpInfeasibleError", "torque_limit")
    solver["infeasible"] = solver["warm_fails"] = solver["cold_fails"] = False
    check, better = points.guard_solve(CONFIG, prev, SETUP, False)
    assert check.success and check.cost == 2.0 == better.cost and check.iterations == 5
