"""Table 5's case inputs pinned on hand-made OCP results (no OCP solve): the controller
runs at twice the OCP's 2 kHz, so the optimised reference is the OCP speed at the even
controller samples and the mean of two neighbours at the odd ones, the feed-forward is
each OCP torque held for two samples, the benchmark's reference is the drive cycle's
linear segments, and the angles are the co-design's (nearest the minimal setting)."""

from __future__ import annotations

import dataclasses
from types import SimpleNamespace

import numpy as np
import pytest

from ams.ocp import OcpResult
from ams.ocp.problem import as_dict
from ams.rig import experiment, model_link
from ams.rig.cycle import DriveCycle
from ams.rig.run import RigSettings

RPM, REVOLUTIONS = 600.0, 1.0
CODESIGN = (0.3 + np.pi / 2, -1.2)  # the co-design's unit angles (rad)


def _result(design: tuple[float, float] | None, phase: float) -> OcpResult:
    """A made-up OCP result of the experiment's OCP at 600 RPM over one revolution."""
    cfg = dataclasses.replace(model_link.experiment_ocp_config(RPM, design),
                              revolutions=REVOLUTIONS)
    n = cfg.n
    time = np.arange(n + 1) * cfg.sample_time
    omega = cfg.mean_speed * (1 + 0.05 * np.sin(40 * time + phase))
    torque = 3.0 * np.cos(25 * time[:-1] + phase)
    d = np.asarray(design if design is not None else CODESIGN, float)
    z = np.zeros(n + 1)
    return OcpResult(config=as_dict(cfg), time=time, theta=z, omega=omega, omega_lb=z,
                     omega_ub=z, torque=torque, spring_torque=z, design=d, amplitude=0.0,
                     phase=0.0, spring_inertia=0.0, rms=0.0, peak=0.0, energy=0.0,
                     energy_mechanical=0.0, energy_electrical=0.0, cost=0.0, status="ok",
                     iterations=0, solve_time=0.0, timing={}, starts=[])


def test_case_inputs_resample_the_ocp_to_the_controller_rate() -> None:
    minimal, ams = _result(model_link.MINIMAL_SETTING, 0.0), _result(None, 1.0)
    st = RigSettings()
    n = minimal.torque.size
    t = np.arange(2 * n) / st.rate
    cycle = DriveCycle(RPM, REVOLUTIONS)
    for case in experiment.CASES:
        inp = experiment.case_inputs(case, minimal, ams, st)
        source = ams if case.optimised_angles else minimal
        assert inp.reference.size == inp.feedforward.size == 2 * n
        if case.optimised_reference:
            np.testing.assert_allclose(inp.reference[0::2], source.omega[:-1], rtol=1e-12)
            np.testing.assert_allclose(inp.reference[1::2],
                                       0.5 * (source.omega[:-1] + source.omega[1:]), rtol=1e-12)
        else:
            np.testing.assert_allclose(inp.reference, cycle.linear_reference(t), rtol=1e-12)
        if case.feedforward:
            np.testing.assert_array_equal(inp.feedforward[0::2], source.torque)
            np.testing.assert_array_equal(inp.feedforward[1::2], source.torque)
        else:
            assert not np.any(inp.feedforward)
        expected = (model_link.nearest_setting(CODESIGN) if case.optimised_angles
                    else model_link.MINIMAL_SETTING)
        assert inp.design == pytest.approx(expected, abs=1e-12)
        assert inp.lower.size == inp.upper.size == 2 * n + 1
        assert np.max(inp.upper) == pytest.approx(1.1 * cycle.mean_speed, rel=1e-12)
        assert inp.lower[0] == 0.0 and np.all(inp.lower <= inp.upper)
    # the units swapped (the least travel from (-pi/4, pi/4)): an equal spring
    assert model_link.nearest_setting(CODESIGN) == pytest.approx((-1.2, 0.3 + np.pi / 2),
                                                                 abs=1e-12)
    for rate in (3000.0, 1000.0):  # not a multiple of 2 kHz; slower than the OCP
        with pytest.raises(ValueError, match="multiple"):
            experiment.case_inputs(experiment.CASES[0], minimal, ams, RigSettings(rate=rate))


def test_speed_violation_share_and_excess_by_hand() -> None:
    inputs = experiment.CaseInputs(np.zeros(4), np.zeros(4), model_link.MINIMAL_SETTING,
                                   np.array([0.0, 9.0, 9.0, 9.0, 0.0]),
                                   np.array([11.0, 11.0, 11.0, 11.0, 11.0]))
    run = SimpleNamespace(omega_meas=np.array([1.0, 8.5, 10.0, 11.75]))
    share, excess = experiment.speed_violation(run, inputs)
    assert share == pytest.approx(0.5) and excess == pytest.approx(0.75)
