"""The speed bounds in crank angle pinned (Eq. 8b, no solve): the four constraint rows
of angle_rows are the formulas of its docstring, written out with numpy, and they
vanish on the bounds that speed_bounds gives at the same angles; the band may be
zero."""

from __future__ import annotations

import dataclasses

import casadi as ca
import numpy as np
import pytest

from ams.ocp import OcpConfig, SpeedBounds
from ams.ocp import bounds as ob

SMALL = OcpConfig(rpm=600.0, revolutions=2.0, starts=2)


def _rows(theta: np.ndarray, omega: np.ndarray, cfg: OcpConfig) -> np.ndarray:
    par = ob.angle_bound_parameters(cfg)
    return np.asarray(ob.angle_rows(ca.DM(theta).T, ca.DM(omega).T, ca.DM(par)))


@pytest.mark.parametrize("lower", ["zero", "tube"])
def test_angle_rows_are_the_bounds_written_out(lower: str) -> None:
    cfg = dataclasses.replace(SMALL, bounds=SpeedBounds("period", lower, basis="angle"))
    w, tol = cfg.mean_speed, cfg.bounds.tolerance
    up, lo = (1 + tol) * w, (1 - tol) * w
    r, end, delta = cfg.bounds.ramp_angle, 4 * np.pi, ob.angle_step(cfg)
    assert ob.angle_bound_parameters(cfg) == pytest.approx([w, tol, r, end, delta])
    # angles in both ramps, on the plateau and across the steps of the "zero" bound
    theta = np.concatenate([np.linspace(0.0, end, 41), r + delta * np.array([-1.5, -0.5, -0.2]),
                            end - r + delta * np.array([0.2, 0.5, 1.5])])
    omega = np.random.default_rng(3).uniform(0.0, up, theta.size)
    rows = _rows(theta, omega, cfg)
    step = np.clip(np.minimum(theta - r, end - r - theta) / delta + 1.0, 0.0, 1.0)
    shape = np.minimum(1.0, np.minimum(theta / r, (end - theta) / r))
    np.testing.assert_allclose(rows[0], (omega**2 - up**2 * theta / r) / w**2, atol=1e-12)
    np.testing.assert_allclose(rows[1], (omega**2 - up**2 * (end - theta) / r) / w**2,
                               atol=1e-12)
    np.testing.assert_allclose(rows[2], (omega - lo * step) / w, atol=1e-12)
    np.testing.assert_allclose(rows[3], (omega**2 - lo**2 * shape) / w**2, atol=1e-12)
    # on the bounds of speed_bounds the binding rows vanish
    lb, ub = ob.speed_bounds(cfg, theta)
    on_ub = _rows(theta, ub, cfg)
    up_ramp, down_ramp = theta <= r, theta >= end - r
    np.testing.assert_allclose(on_ub[0][up_ramp], 0.0, atol=1e-12)
    np.testing.assert_allclose(on_ub[1][down_ramp], 0.0, atol=1e-12)
    on_lb = _rows(theta, lb, cfg)
    np.testing.assert_allclose(on_lb[2 if lower == "zero" else 3], 0.0, atol=1e-12)


def test_zero_tolerance_band() -> None:
    """The band is in [0, 1): a zero band is a speed fixed to the ramp shape."""
    b = SpeedBounds(tolerance=0.0)
    lb, ub = ob.speed_bounds(dataclasses.replace(SMALL, bounds=SpeedBounds("period", "tube",
                                                                          tolerance=0.0)))
    np.testing.assert_array_equal(lb, ub)
    assert b.tolerance == 0.0
    with pytest.raises(ValueError, match="tolerance"):
        SpeedBounds(tolerance=1.0)
