"""The rig's controller and drive cycle pinned by hand (no committed result): the PI
design rule, one controller step with saturation and anti-windup, the cycle's ramps
and duration."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ams.rig.controller import PIGains, SpeedController, design_gains
from ams.rig.cycle import DriveCycle
from ams.rig.encoder import Encoder
from ams.rig.run import NOMINAL_INERTIA, RigSettings


def test_pi_design_rule_by_hand() -> None:
    wc = 2 * math.pi * 15.0
    g = design_gains(15.0, 0.012)
    assert g.kp == pytest.approx(0.012 * wc, rel=1e-15)
    assert g.ki == pytest.approx(0.012 * wc * wc / 4.0, rel=1e-15)
    assert g.tracking_time == pytest.approx(4.0 / wc, rel=1e-15)
    assert design_gains(15.0, 0.012, ratio=2.0).ki == pytest.approx(2 * g.ki)
    # the rig's defaults: 15 Hz on the nominal inertia, the drive's encoder
    assert RigSettings().gains == design_gains(15.0, NOMINAL_INERTIA)
    assert RigSettings().cpr == Encoder().cpr == 8192


def test_one_step_saturates_and_unwinds() -> None:
    """Reference 10 rad/s from rest, feed-forward 1 N m, limit 2 N m: the PI asks for
    1 + kp 10 > 2, the command is 2, and the integrator takes the tracking term."""
    g = PIGains(kp=0.5, ki=20.0, tracking_time=0.01)
    ts = 1e-3
    c = SpeedController(g, np.full(3, 10.0), np.full(3, 1.0), ts, 2.0, Encoder(8192))
    assert c(0, np.array([0.0])) == 2.0 and c.saturated[0]
    u = 1.0 + 0.5 * 10.0
    assert c.integral == pytest.approx(ts * (20.0 * 10.0 + (2.0 - u) / 0.01), rel=1e-12)
    free = SpeedController(g, np.full(3, 1.0), np.zeros(3), ts, 2.0, Encoder(8192))
    assert free(0, np.array([0.0])) == pytest.approx(0.5) and not free.saturated[0]
    assert free.integral == pytest.approx(ts * 20.0 * 1.0)
    low = SpeedController(g, np.full(3, -10.0), np.zeros(3), ts, 2.0, Encoder(8192))
    assert low(0, np.array([0.0])) == -2.0 and low.torque[0] == -2.0


def test_drive_cycle_by_hand() -> None:
    c = DriveCycle(600.0, revolutions=8.0)
    w = 600.0 * 2 * math.pi / 60
    t_r = 2 * (2 * math.pi * 0.25) / w
    assert c.mean_speed == pytest.approx(w) and c.ramp_time == pytest.approx(t_r)
    assert c.duration == pytest.approx(2 * t_r + (16 * math.pi - math.pi) / w)
    t = np.array([0.0, 0.5 * t_r, t_r, 0.5 * c.duration, c.duration - 0.5 * t_r, c.duration,
                  c.duration + 1])
    np.testing.assert_allclose(c.linear_reference(t), [0, 0.5 * w, w, w, 0.5 * w, 0, 0],
                               atol=1e-12)
    assert DriveCycle(600.0, revolutions=0.6).duration > 0  # just longer than two ramps
    with pytest.raises(ValueError, match="ramps"):
        DriveCycle(600.0, revolutions=0.5)
    with pytest.raises(ValueError, match="tolerance"):
        DriveCycle(600.0, tolerance=1.0)
