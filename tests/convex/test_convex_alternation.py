"""The alternation of Level 1 and the OCP on a small horizon (2 revolutions)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from ams import ocp
from ams.convex import alternation
from ams.ocp import OcpConfig
from ams.springs.kinds import PrototypeSpring

SMALL = OcpConfig(rpm=600.0, revolutions=2.0, starts=2)


@pytest.fixture(scope="module")
def codesign() -> ocp.OcpResult:
    return ocp.solve(SMALL)


def test_alternation_descends_from_the_no_spring_motion(codesign) -> None:
    r = alternation.alternate(SMALL, max_iter=4)
    assert r.iterations == 4 and r.amplitude.size == 4
    # each round cannot raise the cost (up to the held-inertia mismatch of Level 1)
    assert np.all(np.diff(r.ocp_cost) <= 1e-6 * r.ocp_cost[0])
    # and never beats the co-design optimum by more than IPOPT's tolerance
    assert np.all(r.ocp_cost >= codesign.cost * (1 - 1e-6))
    assert abs(r.amplitude[-1] - codesign.amplitude) < abs(r.amplitude[0] - codesign.amplitude)


def test_the_codesign_is_a_fixed_point(codesign) -> None:
    r = alternation.alternate(SMALL, start=codesign, max_iter=5, tol=1e-3)
    assert r.converged
    assert abs(r.amplitude[-1] - codesign.amplitude) <= 0.01 * codesign.amplitude
    assert abs(r.ocp_cost[-1] - codesign.cost) <= 1e-4 * codesign.cost


def test_alternation_needs_a_free_sine() -> None:
    with pytest.raises(ValueError, match="sine"):
        alternation.alternate(dataclasses.replace(SMALL, spring=PrototypeSpring()))
    with pytest.raises(ValueError, match="max_iter"):
        alternation.alternate(SMALL, max_iter=0)
