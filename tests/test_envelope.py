"""The envelope sizing's solve order and the warm starts' iteration limit."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from ams import envelope, ocp
from ams.ocp import OcpConfig, OcpSolveError
from ams.spring_kinds import NoSpring

SMALL = OcpConfig(rpm=600.0, revolutions=2.0, starts=2)


def test_neighbour_order_walks_neighbours() -> None:
    """The solve order is a permutation in which each point follows a neighbour: the
    same speed at the next angle, or the same angle at the next speed (never both)."""
    thetas = 2 * np.pi * np.arange(5) / 5
    points = [dataclasses.replace(SMALL, rpm=r, theta_init=t)
              for t in thetas for r in (600.0, 300.0, 450.0)]
    order = envelope.neighbour_order(points)
    assert sorted(order) == list(range(len(points)))
    step = np.diff(thetas)[0]
    for a, b in zip(order[:-1], order[1:], strict=True):
        pa, pb = points[a], points[b]
        same_rpm, same_theta = pa.rpm == pb.rpm, pa.theta_init == pb.theta_init
        assert same_rpm != same_theta
        if same_rpm:
            assert abs(abs(pa.theta_init - pb.theta_init) - step) < 1e-12
    assert [points[i].rpm for i in order[:5]] == [300.0] * 5


def test_sizing_reports_points_in_the_callers_order(tmp_path) -> None:
    """Solved in the neighbour order, the figures come back in the order of the
    points: each point's no-spring RMS is that of its own solve."""
    points = [dataclasses.replace(SMALL, rpm=r, theta_init=t)
              for t in (3.3, 0.5) for r in (600.0, 500.0)]
    sizing = envelope.size_amplitude(points, [6.0, 12.0], root=tmp_path, progress=False)
    assert np.array_equal(sizing.rpm, [p.rpm for p in points])
    for i, p in enumerate(points):
        ref = ocp.solve(dataclasses.replace(p, spring=NoSpring(), design=None))
        assert abs(sizing.rms_none[i] / ref.rms - 1) < 1e-6
    assert np.all(np.isfinite(sizing.rms)) and np.all(sizing.failed == 0)


def test_warm_start_iteration_limit() -> None:
    """A warm start gets at most ``warm_max_iter`` IPOPT iterations (then IPOPT's status
    says so, and callers fall back to the multistart); a bad limit is refused."""
    cold = ocp.solve(SMALL)
    far = dataclasses.replace(SMALL, theta_init=SMALL.theta_init + 2.0)
    with pytest.raises(OcpSolveError, match="Maximum_Iterations_Exceeded"):
        ocp.solve(far, warm_start=cold, warm_max_iter=1)
    assert ocp.solve(far, warm_start=cold).status == "Solve_Succeeded"
    with pytest.raises(ValueError, match="warm_max_iter"):
        ocp.solve(far, warm_start=cold, warm_max_iter=0)
