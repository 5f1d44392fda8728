"""The rig's controller and drive cycle pinned by hand (no committed result): the PI
design rule, one controller step with saturation and anti-windup, the cycle's ramps
and duration."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from ams.rig import experiment, ilc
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
    # the rig's defaults: 25 Hz on the nominal inertia, the drive's encoder
    assert RigSettings().gains == design_gains(25.0, NOMINAL_INERTIA)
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


def test_q_filter_is_zero_phase_with_unit_dc_gain() -> None:
    """The Q-filter (forward and backward low-pass): the response to an impulse far
    from the ends is symmetric about it and sums to 1; its pole is exp(-2 pi f_c Ts)."""
    q = ilc.ZeroPhaseFilter(50.0, 8 / 4000.0)
    assert q.coefficient == pytest.approx(math.exp(-2 * math.pi * 50.0 * 8 / 4000.0))
    v = np.zeros(201)
    v[100] = 1.0
    r = q(v)
    np.testing.assert_allclose(r[100:], r[100::-1], rtol=1e-9, atol=1e-15)
    assert np.sum(r) == pytest.approx(1.0, rel=1e-9)
    assert 0 < r[100] < 1 and np.all(np.diff(r[100:]) < 0)
    np.testing.assert_allclose(ilc.ZeroPhaseFilter(np.inf, 1e-3)(v), v)
    with pytest.raises(ValueError, match="q_cutoff"):
        ilc.IlcSettings(q_cutoff=0.0)


def test_speed_violation_and_reductions_by_hand() -> None:
    run = SimpleNamespace(omega_meas=np.array([1.0, 2.0, 3.0, 4.0]))
    inputs = experiment.CaseInputs(np.zeros(4), np.zeros(4), (0.0, 0.0),
                                   lower=np.array([1.5, 1.0, 1.0, 1.0, 0.0]),
                                   upper=np.array([5.0, 5.0, 2.5, 5.0, 0.0]))
    share, worst = experiment.speed_violation(run, inputs)
    assert share == 0.5 and worst == 0.5
    np.testing.assert_allclose(experiment.reductions([10.0, 4.0], [8.0, 5.0]), [20.0, -25.0])
    assert experiment.EXPERIMENT_RPMS == tuple(float(r) for r in range(350, 601, 50))
