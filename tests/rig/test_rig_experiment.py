"""The experiment on the rig: Table 5's cases, iterative learning control on a small
case, the pre-set energy and manoeuvre, and the cached full-size study."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from ams import ocp
from ams.results import rig as results
from ams.results.rig import ilc as rig_ilc
from ams.rig import experiment, ilc, model_link, preset
from ams.rig.plant import ALL_MISMATCHES
from ams.rig.run import RigSettings
from ams.springs.prototype import prototype_torque


@pytest.fixture(scope="module")
def small_pair() -> tuple[ocp.OcpResult, ocp.OcpResult]:
    """The experiment's two OCPs at 600 RPM shortened to 2 revolutions."""
    out = []
    for design in (model_link.MINIMAL_SETTING, None):
        cfg = dataclasses.replace(model_link.experiment_ocp_config(600.0, design, starts=2),
                                  revolutions=2.0)
        out.append(ocp.solve(cfg))
    return out[0], out[1]


def test_table5_cases() -> None:
    names = [c.name for c in experiment.CASES]
    assert names == ["benchmark", "OCP", "AMS", "OCP + AMS"]
    assert all(c.feedback for c in experiment.CASES)
    flags = [(c.feedforward, c.optimised_reference, c.optimised_angles) for c in experiment.CASES]
    assert flags == [(False, False, False), (True, True, False), (False, False, True),
                     (True, True, True)]


def test_case_inputs_follow_table5(small_pair) -> None:
    minimal, ams = small_pair
    st = RigSettings()
    for case in experiment.CASES:
        inp = experiment.case_inputs(case, minimal, ams, st)
        assert inp.reference.size == 2 * minimal.torque.size
        assert np.any(inp.feedforward != 0) == case.feedforward
        expected = (model_link.nearest_setting(ams.design) if case.optimised_angles
                    else model_link.MINIMAL_SETTING)
        np.testing.assert_allclose(inp.design, expected)
        if case.optimised_angles:  # the co-design's spring, whichever equal design it is
            th = np.linspace(0, 2 * np.pi, 91)
            np.testing.assert_allclose(prototype_torque(th, *inp.design),
                                       prototype_torque(th, *ams.design), atol=1e-9)
        if not case.optimised_reference:  # linear segments: piecewise linear, max = mean speed
            assert np.max(inp.reference) == pytest.approx(minimal.omega_ub.max() / 1.1)
    with pytest.raises(ValueError, match="multiple"):
        experiment.case_inputs(experiment.CASES[0], minimal, ams, RigSettings(rate=3000.0))


def test_ilc_converges_monotonically_within_the_torque_limit(small_pair) -> None:
    """Norm-optimal ILC with a Q-filter on the rig with its mismatches (noise off so that
    trials repeat): the convergence factor on the true plant is below 1, the error falls
    and does not rise again, and the learned torque respects the limit."""
    _, ams = small_pair
    settings = RigSettings(mismatches=ALL_MISMATCHES.without("ripple"))
    inputs = experiment.case_inputs(experiment.CASES[3], *small_pair, settings)
    t = np.arange(inputs.reference.size) / settings.rate
    theta = np.interp(t, ams.time, ams.theta)
    c = ilc.IlcSettings(iterations=4)
    h = ilc.run_ilc(inputs.reference, inputs.feedforward, theta, inputs.design, settings, c)
    assert h.factor_true < 1.0 and h.factor_model < 1.0
    assert h.error_rms[-1] < 0.7 * h.error_rms[0]
    assert np.all(np.diff(h.error_rms) < 0.02 * h.error_rms[0])
    assert np.max(np.abs(h.feedforward)) <= (1 - c.margin) * settings.torque_limit + 1e-12
    assert np.max(h.peak) <= settings.torque_limit
    # a tight limit: the learned feed-forward is projected onto it
    tight = dataclasses.replace(settings, torque_limit=1.02 * float(np.max(np.abs(ams.torque))))
    h2 = ilc.run_ilc(inputs.reference, inputs.feedforward, theta, inputs.design, tight,
                     ilc.IlcSettings(iterations=2, margin=0.0))
    assert np.max(np.abs(h2.feedforward)) <= tight.torque_limit + 1e-12
    assert np.max(h2.peak) <= tight.torque_limit


def test_lifted_model_is_causal_and_matches_a_perturbed_run(small_pair) -> None:
    """The lifted closed loop is lower triangular, and predicts the change of the
    measured speed that a small feed-forward pulse causes on the rig (no quantisation
    effect at this size is expected to dominate: compare on the block samples)."""
    _, ams = small_pair
    st = RigSettings(cpr=2**24)  # a fine encoder so that the response is nearly linear
    inputs = experiment.case_inputs(experiment.CASES[3], *small_pair, st)
    t = np.arange(inputs.reference.size) / st.rate
    theta = np.interp(t, ams.time, ams.theta)
    block = 8
    p = ilc.lifted_model(theta, inputs.reference, inputs.feedforward, inputs.design, st, block)
    assert np.allclose(np.triu(p, 1), 0.0)
    assert np.all(np.diag(p) > 0)
    from ams.rig.run import run_rig

    base = run_rig(inputs.reference, inputs.feedforward, inputs.design, st)
    pulse = inputs.feedforward.copy()
    j = 40
    pulse[j * block:(j + 1) * block] += 0.2
    bumped = run_rig(inputs.reference, pulse, inputs.design, st)
    nb = p.shape[0]
    dy = (bumped.omega_meas - base.omega_meas)[: nb * block].reshape(nb, block)[:, -1]
    pred = 0.2 * p[:, j]
    window = slice(j, j + 60)
    assert np.max(np.abs(dy[window] - pred[window])) < 0.1 * np.max(np.abs(pred[window]))


def test_preset_energy_and_breakeven() -> None:
    e = preset.preset_energy()
    assert e == pytest.approx(17.6, abs=0.5)  # Sec. 5.3: 18 J
    assert preset.breakeven_time(18.0, 17.0, 8 * 60 / 350) == pytest.approx(1.452, abs=1e-3)
    with pytest.raises(ValueError, match="saving"):
        preset.breakeven_time(18.0, -1.0, 1.0)
    assert preset.phase_step(0.1, 0.1 + np.pi) == pytest.approx(0.0, abs=1e-12)
    assert preset.phase_step(-np.pi / 4, 0.3) == pytest.approx(0.3 + np.pi / 4)


def test_preset_manoeuvre_reaches_the_target() -> None:
    start, target = model_link.MINIMAL_SETTING, (-0.57, 0.25)
    r = preset.simulate_preset(start, target, preset.PresetManoeuvre(duration=1.0))
    assert r.phase_error < 0.01
    assert r.peak <= model_link.EXPERIMENT_TORQUE_LIMIT
    assert abs(r.theta[-1]) < 0.01  # the shaft is back at its start angle
    assert r.energy > 0
    with pytest.raises(ValueError, match="duration"):
        preset.PresetManoeuvre(duration=-1.0)


@pytest.mark.results
def test_cached_study_shows_the_experiment() -> None:
    """The full-size study (cached): OCP + AMS needs the least torque and energy at
    every speed, the benchmark leaves the speed band most often, the runs balance."""
    s = results.study()
    assert s.rms.shape == (4, 6)
    assert np.all(s.rms[3] < s.rms[[0, 1, 2]].min(axis=0))
    assert np.all(s.energy[3] < s.energy[[0, 1, 2]].min(axis=0))
    assert np.all(s.violation_share[0] > s.violation_share[3])
    assert s.balance_error < 1e-8
    rep = results.reproduction()
    assert np.max(rep.speed_rms) < 0.005


@pytest.mark.results
def test_cached_ilc_and_preset_results() -> None:
    """The full-size ILC runs (cached): monotonic-convergence condition met on the true
    plant (and not met without the Q-filter), error reduced, torque limit respected;
    the slow pre-setting manoeuvre reaches its target."""
    for rpm in results.TRACE_RPMS:
        h = rig_ilc.ilc_study(rpm)
        assert h.factor_true < 1.0 < h.factor_true_without_q
        assert h.error_rms[-1] < 0.7 * h.error_rms[0]
        assert np.max(h.peak) <= h.torque_limit
        assert np.max(np.abs(h.feedforward)) <= h.torque_limit
    assert results.preset_manoeuvre(1.0).phase_error < 0.01
