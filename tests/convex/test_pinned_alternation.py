"""The alternation's stopping rule pinned on one revolution (N = 75, no committed
result): with the default tolerance it stops at the first round whose design step
is below 1e-4 in both coefficients, not before."""

from __future__ import annotations

import numpy as np

from ams import ocp
from ams.convex import alternation
from ams.ocp import OcpConfig

ONE_TURN = OcpConfig(rpm=600.0, revolutions=1.0, starts=1, sample_time=2e-3)


def test_default_tolerance_stops_at_the_first_small_step() -> None:
    start = ocp.solve(ONE_TURN)
    r = alternation.alternate(ONE_TURN, start=start, max_iter=30)
    assert r.converged and r.iterations < 30
    n = ONE_TURN.spring.order
    a, b = r.amplitude * np.cos(n * r.phase), r.amplitude * np.sin(n * r.phase)
    steps = np.maximum(np.abs(np.diff(a)), np.abs(np.diff(b)))
    assert steps[-1] < 1e-4
    assert np.all(steps[:-1] >= 1e-4)
    # started at the co-design optimum, it stays there (to Level 1's held inertia)
    assert np.all(r.ocp_cost >= start.cost * (1 - 1e-6))
    assert abs(r.ocp_cost[-1] - start.cost) <= 1e-4 * start.cost
