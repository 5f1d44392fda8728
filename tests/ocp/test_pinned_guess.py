"""Initial guesses and settings pinned (no solve): a warm start onto another horizon
maps normalised time onto normalised time, rescales the angle to the new end angle,
the speed by the ratio of the cycle times and the torque by its square; the mirrored
linkage choices are accepted."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from ams.ocp import OcpConfig, guess, transcription

SMALL = OcpConfig(rpm=600.0, revolutions=2.0, starts=2)


def _unpack(cfg: OcpConfig, w: np.ndarray) -> tuple[np.ndarray, ...]:
    layout = transcription.Layout(cfg.n, 2)
    return w[layout.design()], w[layout.theta()], w[layout.omega()], w[layout.torque()]


@pytest.mark.parametrize("old_end", [4 * np.pi, 3 * np.pi, 0.5])
def test_warm_guess_onto_another_horizon(old_end: float) -> None:
    """An old solution on 12 intervals, linear in normalised time s (angle old_end s,
    speed 1 + s, torque 2 - s at the interval midpoints), onto 8 intervals: linear
    interpolation reproduces the lines, then the scalings of the docstring."""
    n_old, n = 12, 8
    cfg = dataclasses.replace(SMALL, intervals=n)
    s_old = np.linspace(0.0, 1.0, n_old + 1)
    mid_old = s_old[:-1] + 0.5 / n_old
    design = np.array([3.0, 0.4])
    w = guess.warm_guess(cfg, design, old_end * s_old, 1 + s_old, 2 - mid_old)
    p, theta, omega, torque = _unpack(cfg, w)
    s = np.linspace(0.0, 1.0, n + 1)
    mid = s[:-1] + 0.5 / n
    end = 4 * np.pi
    speed = (n_old / n) * (end / old_end)
    np.testing.assert_array_equal(p, design)
    np.testing.assert_allclose(theta, end * s, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(omega, (1 + s) * speed, rtol=1e-12)
    np.testing.assert_allclose(torque, (2 - mid) * speed**2, rtol=1e-12)


def test_warm_guess_on_the_same_horizon_is_the_solution() -> None:
    cfg = dataclasses.replace(SMALL, intervals=6)
    rng = np.random.default_rng(0)
    theta, omega, torque = rng.normal(size=7), rng.normal(size=7), rng.normal(size=6)
    _, th, om, tq = _unpack(cfg, guess.warm_guess(cfg, np.zeros(2), theta, omega, torque))
    np.testing.assert_array_equal(th, theta)
    np.testing.assert_array_equal(om, omega)
    np.testing.assert_array_equal(tq, torque)


def test_mirrored_linkage_choices_are_accepted() -> None:
    for branch, direction in ((1, -1), (-1, 1), (-1, -1)):
        cfg = dataclasses.replace(SMALL, branch=branch, direction=direction)
        d = cfg.drivetrain()
        assert (d.branch, d.direction) == (branch, direction)
    with pytest.raises(ValueError, match="direction"):
        dataclasses.replace(SMALL, direction=2)
