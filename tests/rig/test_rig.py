"""The simulated rig: plant, encoder, PI + feed-forward controller, energy balance
(Eq. 9), reproduction of the OCP with every mismatch off, bad input."""

from __future__ import annotations

import dataclasses

import casadi as ca
import numpy as np
import pytest

from ams import ocp
from ams.core import metrics
from ams.drivetrain import sim
from ams.rig import model_link, plant
from ams.rig.controller import PIGains, SpeedController, design_gains
from ams.rig.cycle import DriveCycle
from ams.rig.encoder import Encoder, SpeedEstimator
from ams.rig.experiment import Case
from ams.rig.plant import ALL_MISMATCHES, MISMATCH_NAMES, NO_MISMATCHES, Mismatches
from ams.rig.run import RigSettings, run_rig

TS = 1.0 / 4000.0
LIMIT = 28.7


@pytest.fixture(scope="module")
def small_ocp() -> ocp.OcpResult:
    """The experiment's co-design OCP at 600 RPM, shortened to 2 revolutions."""
    cfg = dataclasses.replace(model_link.experiment_ocp_config(600.0, starts=2), revolutions=2.0)
    return ocp.solve(cfg)


def _inputs(r: ocp.OcpResult) -> tuple[np.ndarray, np.ndarray]:
    n = 2 * r.torque.size
    return np.interp(np.arange(n) * TS, r.time, r.omega), np.repeat(r.torque, 2)


def test_mismatches_off_reproduce_the_ocp(small_ocp: ocp.OcpResult) -> None:
    """Driven by the OCP torque alone, the rig without mismatches follows the OCP
    trajectory within 0.5 % RMS of the mean speed; the plant's energy balances."""
    ref, ff = _inputs(small_ocp)
    r = run_rig(ref, ff, tuple(small_ocp.design), RigSettings(), feedback=False)
    w = np.interp(r.time, small_ocp.time, small_ocp.omega)
    mean = model_link.experiment_ocp_config(600.0).mean_speed
    assert np.sqrt(np.mean((r.omega_true - w) ** 2)) < 0.005 * mean
    assert r.balance_error < 1e-9
    np.testing.assert_array_equal(r.torque, ff)
    # a wrong spring sign in the plant would not reproduce it
    bad = plant.plant_parameters((small_ocp.design[0] + np.pi / 2, small_ocp.design[1] + np.pi / 2),
                                 NO_MISMATCHES)
    out = sim.simulate(plant.plant_rhs(False), plant.initial_state(False), TS, ff, bad)
    assert np.sqrt(np.mean((out.states[:, 1] - w) ** 2)) > 0.05 * mean


def test_closed_loop_without_mismatches_stays_near_the_ocp(small_ocp: ocp.OcpResult) -> None:
    ref, ff = _inputs(small_ocp)
    r = run_rig(ref, ff, tuple(small_ocp.design))
    mean = model_link.experiment_ocp_config(600.0).mean_speed
    w = np.interp(r.time, small_ocp.time, small_ocp.omega)
    assert np.sqrt(np.mean((r.omega_true - w) ** 2)) < 0.03 * mean
    assert abs(r.rms / small_ocp.rms - 1) < 0.1


def _inertia_loop(gains: PIGains, reference: np.ndarray, disturbance: np.ndarray,
                  limit: float = LIMIT, inertia: float = 0.012
                  ) -> tuple[SpeedController, np.ndarray]:
    """The controller on a pure inertia ``J domega = u + d`` (no linkage), with the
    encoder in the loop."""
    x, u = ca.SX.sym("x", 2), ca.SX.sym("u")
    d = ca.SX.sym("p")
    rhs = ca.Function("inertia", [x, u, d], [ca.vertcat(x[1], (u + d) / inertia)])
    ctrl = SpeedController(gains, reference, np.zeros(reference.size), TS, limit)
    enc = Encoder()
    dist = disturbance.tolist()
    # the disturbance enters through the input: u + d_k (the rhs parameter stays 0)
    out = sim.simulate(rhs, [0.0, 0.0], TS, p=[0.0], steps=reference.size,
                       controller=lambda k, y: ctrl(k, y) + dist[k],
                       measure=lambda xk: [enc.count(xk[0])])
    return ctrl, out.states[:, 1]


def test_pi_tracks_constant_speed_and_rejects_a_torque_step() -> None:
    n = 8000
    ref = np.full(n, 40.0)
    dist = np.where(np.arange(n) >= 4000, -5.0, 0.0)
    ctrl, w = _inertia_loop(design_gains(15.0, 0.012), ref, dist)
    before = w[3000:4000]
    after = w[7000:8000]
    assert abs(np.mean(before) - 40.0) < 0.02 * 40.0
    assert abs(np.mean(after) - 40.0) < 0.02 * 40.0  # integral action: no offset
    assert np.min(w[4000:5000]) < 39.0  # the step was felt ...
    assert abs(np.mean(ctrl.torque[7000:]) - 5.0) < 0.2  # ... and is now compensated
    # without integral action an offset of d / Kp remains
    g = design_gains(15.0, 0.012)
    _, wp = _inertia_loop(PIGains(g.kp, 0.0), ref, dist)
    assert np.mean(wp[7000:8000]) < 40.0 - 0.8 * 5.0 / g.kp


def test_encoder_quantisation_and_speed_estimate() -> None:
    enc = Encoder(8192)
    assert enc.resolution == pytest.approx(2 * np.pi / 8192)
    theta = np.linspace(0.0, 3.0, 1001)
    counts = enc.counts(theta)
    assert np.all(counts == np.floor(counts))
    err = theta - counts * enc.resolution
    assert np.all(err >= 0) and np.all(err < enc.resolution)
    assert enc.count(float(theta[500])) == counts[500]
    est = SpeedEstimator(enc, TS, cutoff=150.0)
    w = 50.0
    out = np.array([est.update(enc.count(w * k * TS)) for k in range(4000)])
    steady = out[1000:]
    assert abs(np.mean(steady) - w) < 1e-3 * w
    # the raw difference is off by up to one count per sample; the filter shrinks it
    assert np.max(np.abs(steady - w)) < enc.resolution / TS
    assert np.std(steady) < 0.5 * enc.resolution / TS
    with pytest.raises(ValueError, match="cpr"):  # the settings refuse it
        RigSettings(cpr=0)
    with pytest.raises(ValueError, match="cutoff .* Nyquist"):  # the settings refuse it
        RigSettings(rate=4000.0, cutoff=3000.0)


def test_saturation_and_anti_windup() -> None:
    """A large speed step saturates the torque at the limit (never beyond it); with
    back-calculation the overshoot is much smaller than with a winding-up integrator."""
    n = 6000
    ref = np.full(n, 60.0)
    limit = 5.0
    g = design_gains(15.0, 0.012)
    ctrl, w = _inertia_loop(g, ref, np.zeros(n), limit=limit)
    assert np.max(np.abs(ctrl.torque)) <= limit
    assert ctrl.saturated[:100].all() and not ctrl.saturated[-1000:].any()
    wound, ww = _inertia_loop(PIGains(g.kp, g.ki, tracking_time=1e6), ref, np.zeros(n),
                              limit=limit)
    over_aw, over_wind = np.max(w) - 60.0, np.max(ww) - 60.0
    assert over_wind > 3 * max(over_aw, 0.1)
    assert abs(np.mean(w[-500:]) - 60.0) < 0.5


def test_energy_balance_and_eq9_measurement() -> None:
    """Every mismatch on: the plant's motor work equals the change of kinetic, spring
    and coupling energy plus all losses; the Eq. 9 mechanical term from the measured
    torque and the count increments is the true work (to 1 %, the PI reacting to the
    quantisation; within 2 % when the
    unmeasured ripple and noise torques act too)."""
    cyc = DriveCycle(450.0)
    n = int(round(cyc.duration / TS))
    ref = cyc.linear_reference(np.arange(n) * TS)
    for m in (ALL_MISMATCHES, ALL_MISMATCHES.without("ripple")):
        r = run_rig(ref, np.zeros(n), model_link.MINIMAL_SETTING, RigSettings(mismatches=m))
        assert r.balance_error < 1e-8
        assert r.energy == pytest.approx(r.energy_mechanical + r.energy_electrical)
        # the drive's lagging estimate would understate the work
        lagging = metrics.energy(r.torque, r.omega_meas, TS, 1.0, 1.0).mechanical
        assert lagging < r.energy_mechanical - 0.02 * abs(r.energy_mechanical)
        if not m.ripple:  # no unmeasured motor torque
            assert abs(r.energy_mechanical - r.work_true) < 0.01 * r.work_true
        else:
            assert abs(r.energy_mechanical - r.work_true) < 0.02 * r.work_true


@pytest.mark.parametrize("name", MISMATCH_NAMES)
def test_each_mismatch_changes_the_run_and_keeps_the_balance(name: str,
                                                            small_ocp: ocp.OcpResult) -> None:
    ref, ff = _inputs(small_ocp)
    base = run_rig(ref, ff, tuple(small_ocp.design), RigSettings(), feedback=False)
    r = run_rig(ref, ff, tuple(small_ocp.design),
                RigSettings(mismatches=NO_MISMATCHES.only(name)), feedback=False)
    assert r.balance_error < 1e-8
    assert np.max(np.abs(r.omega_true - base.omega_true)) > 1e-3


def test_drive_cycle_matches_the_ocp_horizon() -> None:
    for rpm in (350.0, 600.0):
        cyc = DriveCycle(rpm)
        cfg = model_link.experiment_ocp_config(rpm)
        assert cyc.duration == pytest.approx(cfg.n * cfg.sample_time, abs=cfg.sample_time)
        t = np.linspace(0.0, cyc.duration, 200001)
        w = cyc.linear_reference(t)
        angle = np.sum(0.5 * (w[1:] + w[:-1]) * np.diff(t))
        assert angle == pytest.approx(2 * np.pi * 8, rel=1e-6)
        ramp = t < cyc.ramp_time
        assert np.sum(0.5 * (w[1:] + w[:-1])[ramp[:-1]] * np.diff(t)[ramp[:-1]]) == pytest.approx(
            np.pi / 2, rel=1e-3)


def test_bad_input_raises() -> None:
    with pytest.raises(ValueError, match="kp"):
        PIGains(kp=-1.0, ki=1.0)
    with pytest.raises(ValueError, match="bandwidth"):
        design_gains(-5.0, 0.01)
    with pytest.raises(ValueError, match="shorter than the two ramps"):
        DriveCycle(400.0, revolutions=0.4)
    with pytest.raises(ValueError, match="stiffness"):
        Mismatches(stiffness=-1.0)
    with pytest.raises(ValueError, match="mismatch must be"):
        NO_MISMATCHES.only("backlash")
    cyc = DriveCycle(600.0)
    n = 400
    ref = cyc.linear_reference(np.arange(n) * TS)
    slow = RigSettings(rate=250.0, substeps=1, cutoff=100.0, mismatches=ALL_MISMATCHES)
    with pytest.raises(ValueError, match="cannot resolve|needs <="):
        run_rig(ref, np.zeros(n), model_link.MINIMAL_SETTING, slow)
    with pytest.raises(ValueError, match="rate"):
        RigSettings(rate=0.0)
    with pytest.raises(ValueError, match="feedforward .* 3 entries"):
        run_rig(np.zeros(3), np.zeros(4), model_link.MINIMAL_SETTING)
    with pytest.raises(ValueError, match="reference .* within"):  # RPM given as rad/s
        run_rig(np.full(3, 6e4), np.zeros(3), model_link.MINIMAL_SETTING)
    with pytest.raises(ValueError, match="settings"):
        run_rig(ref, np.zeros(n), model_link.MINIMAL_SETTING, settings="fast")
    with pytest.raises(ValueError, match="feedback"):
        Case("x", 1, False, False, False)
