"""Four-bar kinematics: loop closure, derivatives, branches, Grashof checks."""

from __future__ import annotations

import dataclasses

import casadi as ca
import numpy as np
import pytest

from ams.core.params import default_setup
from ams.drivetrain import linkage as lk

LINK = default_setup().linkage
THETA = np.linspace(0.0, 2 * np.pi, 721)


@pytest.mark.parametrize("branch", [1, -1])
def test_loop_closes(branch: int) -> None:
    joints = lk.joint_positions(THETA, LINK, branch)
    a = np.array(joints["A"])
    b = np.array(joints["B"])
    o2 = np.array(joints["O2"])
    o4 = np.array(joints["O4"])
    np.testing.assert_allclose(np.hypot(*(b - a)), LINK.coupler_length, atol=1e-12)
    np.testing.assert_allclose(np.hypot(*(a - o2)), LINK.crank_length, atol=1e-12)
    np.testing.assert_allclose(np.hypot(*(b - o4)), LINK.rocker_length, atol=1e-12)


@pytest.mark.parametrize("branch", [1, -1])
def test_ratio_and_slope_match_finite_differences(branch: int) -> None:
    h = 1e-6
    kin = lk.kinematics(THETA, LINK, branch)
    psi_fd = (lk.rocker_angle(THETA + h, LINK, branch) - lk.rocker_angle(THETA - h, LINK, branch))
    np.testing.assert_allclose(kin.ratio, psi_fd / (2 * h), atol=1e-8)
    r_fd = (lk.transmission_ratio(THETA + h, LINK, branch)
            - lk.transmission_ratio(THETA - h, LINK, branch)) / (2 * h)
    np.testing.assert_allclose(kin.ratio_slope, r_fd, atol=1e-7)


def test_casadi_matches_numpy_and_its_own_derivative() -> None:
    th = ca.SX.sym("th")
    kin = lk.kinematics(th, LINK, 1)
    fn = ca.Function("k", [th], [kin.psi, kin.ratio, kin.ratio_slope,
                                 ca.jacobian(kin.psi, th), ca.jacobian(kin.ratio, th)])
    ref = lk.kinematics(THETA, LINK, 1)
    out = [np.asarray(o).ravel() for o in fn.map(THETA.size)(THETA)]
    np.testing.assert_allclose(out[0], ref.psi, atol=1e-13)
    np.testing.assert_allclose(out[1], ref.ratio, atol=1e-13)
    np.testing.assert_allclose(out[2], ref.ratio_slope, atol=1e-12)
    np.testing.assert_allclose(out[3], ref.ratio, atol=1e-12)
    np.testing.assert_allclose(out[4], ref.ratio_slope, atol=1e-11)


def test_branches_are_mirror_images() -> None:
    up = lk.kinematics(THETA, LINK, 1)
    down = lk.kinematics(-THETA, LINK, -1)
    np.testing.assert_allclose(down.psi, -up.psi, atol=1e-12)
    np.testing.assert_allclose(down.ratio, up.ratio, atol=1e-12)
    np.testing.assert_allclose(down.ratio_slope, -up.ratio_slope, atol=1e-12)


def test_rocker_oscillates_and_never_locks() -> None:
    kin = lk.kinematics(THETA, LINK, 1)
    # the rocker swings back and forth: the ratio changes sign, the angle is periodic
    assert kin.ratio.min() < 0 < kin.ratio.max()
    assert abs(kin.psi[0] - kin.psi[-1]) < 1e-12
    mu = lk.transmission_angle(THETA, LINK, 1)
    assert np.all(np.sin(mu) > 0.5)
    # the rocker's net rotation over a crank turn is zero: int r dtheta = 0
    assert abs(np.trapezoid(kin.ratio, THETA)) < 1e-6


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"coupler_length": 0.2}, "not a Grashof"),
        ({"crank_length": 0.2}, "crank is not the shortest"),
        ({"ground_length": 1.0}, "cannot assemble"),
    ],
)
def test_bad_linkages_raise_naming_lengths(changes: dict, message: str) -> None:
    """A Linkage is a crank-rocker: other lengths are refused when it is built."""
    with pytest.raises(ValueError, match=message) as info:
        dataclasses.replace(LINK, **changes)
    assert "crank" in str(info.value) and "ground" in str(info.value)


@pytest.mark.parametrize("value", [-0.09, 0.0, np.nan, np.inf])
def test_link_lengths_must_be_positive_and_finite(value: float) -> None:
    """A NaN length used to pass the assembly check (every comparison is False)."""
    with pytest.raises(ValueError, match="linkage.rocker_length must be"):
        dataclasses.replace(LINK, rocker_length=value)
    with pytest.raises(ValueError, match="theta"):
        lk.kinematics(np.array([0.0, np.nan]), LINK)


def test_table1_linkage_is_a_crank_rocker() -> None:
    assert dataclasses.replace(LINK) == LINK  # Table 1 passes the crank-rocker check
    for branch in (0, 2, True):
        with pytest.raises(ValueError, match="branch"):
            lk.kinematics(0.0, LINK, branch)
    with pytest.raises(ValueError, match="linkage"):
        lk.kinematics(0.0, "Table 1")
