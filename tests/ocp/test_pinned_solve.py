"""What a solve reports about itself, pinned on one revolution (N = 300, no committed
result): the solve and build times are durations of the call, for IPOPT and fatrop."""

from __future__ import annotations

import time

import pytest

from ams import ocp
from ams.ocp import OcpConfig, fatrop
from ams.ocp import solver as ocp_solver
from ams.springs.kinds import NoSpring

ONE_TURN = OcpConfig(rpm=600.0, revolutions=1.0, starts=1, spring=NoSpring())


@pytest.mark.parametrize("name", ["ipopt", "fatrop"])
def test_times_are_durations_of_the_call(name: str) -> None:
    t0 = time.perf_counter()
    built = (fatrop.fatrop_solver_for(ONE_TURN) if name == "fatrop"
             else ocp_solver.solver_for(ONE_TURN))
    r = ocp.solve(ONE_TURN, solver=name)
    elapsed = time.perf_counter() - t0
    assert 0.0 < r.solve_time <= elapsed
    assert r.starts[0]["wall"] == pytest.approx(r.solve_time)
    # the solver may have been built (and timed) earlier in this process
    assert 0.0 < built.build_time < 600.0
