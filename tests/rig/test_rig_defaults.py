"""The rig's default settings follow what the paper states about them (Sec. 2.3, 5.1-5.2),
and an encoder too coarse for the speed loop is refused before the run."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ams.core import limits
from ams.repro.scorecard import paper_value
from ams.results.rig import ALL_MISMATCHES
from ams.rig import model_link
from ams.rig.controller import design_gains
from ams.rig.cycle import DriveCycle
from ams.rig.run import DEFAULT_BANDWIDTH, NOMINAL_INERTIA, RigSettings, run_rig

HIGHEST_RPM = 600.0  # Sec. 5.1: 350-600 RPM


def _benchmark_peak(rpm: float, bandwidth: float) -> tuple[float, float]:
    """Peak torque (N m) and saturated share of the benchmark (PI on the linear-segment
    reference, minimal spring) at ``rpm`` on the rig with its mismatches."""
    cfg = model_link.experiment_ocp_config(rpm)
    st = RigSettings(mismatches=ALL_MISMATCHES, gains=design_gains(bandwidth, NOMINAL_INERTIA))
    n = int(round(cfg.sample_time * st.rate)) * cfg.n
    cycle = DriveCycle(cfg.rpm, cfg.revolutions, cfg.bounds.ramp_angle / (2 * np.pi),
                       cfg.bounds.tolerance)
    ref = cycle.linear_reference(np.arange(n) / st.rate)
    run = run_rig(ref, np.zeros(n), model_link.MINIMAL_SETTING, st)
    return run.peak, run.saturation_fraction


def test_default_speed_loop_saturates_the_benchmark_as_the_paper_says():
    # Sec. 5.2: "for the higher operating speeds, the peak motor torque reaches a maximum
    # of 28.7 Nm". The default crossover is the smallest on a 5 Hz grid that does so.
    limit = paper_value("experiment.benchmark_peak_torque")
    peak, share = _benchmark_peak(HIGHEST_RPM, DEFAULT_BANDWIDTH)
    assert peak == pytest.approx(limit, abs=1e-9) and share > 0
    lower, _ = _benchmark_peak(HIGHEST_RPM, DEFAULT_BANDWIDTH - 5.0)
    assert lower < limit - 0.5  # one grid step lower it does not saturate


def test_default_settings_are_the_papers():
    st, cycle = RigSettings(), DriveCycle(400.0)
    assert st.rate == paper_value("rig.control_rate")  # Sec. 2.3: 4000 Hz
    assert st.cpr == paper_value("rig.encoder_cpr")  # Sec. 2.3: 8192 CPR
    assert st.torque_limit == paper_value("rig.torque_limit")  # Sec. 5.1: 28.7 N m
    assert st.torque_limit == paper_value("table1.motor_peak_torque")
    for revolutions, ramp in ((cycle.revolutions, cycle.ramp_fraction),
                              (model_link.EXPERIMENT_REVOLUTIONS,
                               model_link.experiment_ocp_config(400.0).bounds.ramp_angle
                               / (2 * math.pi))):
        assert revolutions == paper_value("rig.revolutions")  # eight rotations
        assert ramp == pytest.approx(paper_value("rig.ramp_fraction"), abs=1e-12)  # 1/4 turn


def test_counts_per_sample_is_speed_times_cpr_over_two_pi_rate():
    # one revolution per second on a 4000-count encoder read at 4 kHz: one count a sample
    assert limits.counts_per_sample(2 * math.pi, 4000, 4000.0) == pytest.approx(1.0)
    assert limits.counts_per_sample(-4 * math.pi, 4000, 4000.0) == pytest.approx(2.0)


def test_encoder_too_coarse_for_the_speed_loop_is_refused_before_the_run():
    # 350 RPM, the experiment's lowest speed: 8192 CPR at 4 kHz gives 11.9 counts a sample
    w = 350.0 * 2 * math.pi / 60
    limits.check_encoder(8192, 4000.0, w)
    n = 400
    ref, ff = np.full(n, w), np.zeros(n)
    with pytest.raises(ValueError, match=r"cpr = 1 .*counts per sample"):
        run_rig(ref, ff, model_link.MINIMAL_SETTING, RigSettings(cpr=1))
    # the boundary: the smallest encoder with one count a sample passes, one less fails
    need = math.ceil(2 * math.pi * 4000.0 / w)
    limits.check_encoder(need, 4000.0, w)
    with pytest.raises(ValueError, match=f"use cpr >= {need}"):
        limits.check_encoder(need - 1, 4000.0, w)
    run_rig(ref, ff, model_link.MINIMAL_SETTING, RigSettings(cpr=1), feedback=False)  # no loop
