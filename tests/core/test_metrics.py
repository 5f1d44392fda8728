"""Figures of merit of a drive cycle (Table 3, Eq. 9) on profiles where the sampling
convention matters."""

from __future__ import annotations

import numpy as np
import pytest

from ams.core import metrics


def test_eq9_takes_the_speed_at_the_start_of_each_interval() -> None:
    """Eq. 9 as printed, ``Ts sum_k T_k omega_k``: on an accelerating profile the
    speed at the start, the end or the middle of an interval give different sums;
    only the start is Eq. 9, and "mean" is the exact work on a linear speed."""
    ts, torque = 0.5, np.array([2.0, -1.0, 3.0])
    omega = np.array([0.0, 4.0, 10.0, 12.0])
    e = metrics.energy(torque, omega, ts, resistance=0.0, torque_constant=1.0)
    assert e.mechanical == pytest.approx(ts * (2 * 0 - 1 * 4 + 3 * 10))
    mean = metrics.energy(torque, omega, ts, 0.0, 1.0, omega_samples="mean")
    assert mean.mechanical == pytest.approx(ts * (2 * 2 - 1 * 7 + 3 * 11))
    copper = metrics.energy(torque, omega, ts, resistance=2.0, torque_constant=0.5)
    assert copper.electrical == pytest.approx(ts * 2.0 / 0.25 * (4 + 1 + 9))
