"""The uncertain rig and its calibration: the added friction terms keep the energy
balance and equal a plant with Table 1's dampers scaled; the nominal parameters are the
uncalibrated rig; the Sec. 5 statements on a hand-made outcome; identifiability and
leave-one-out on linear problems with known answers."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from ams.core.params import default_setup
from ams.drivetrain import sim
from ams.rig import calibration, model_link, plant, uncertain
from ams.rig.cycle import DriveCycle
from ams.rig.plant import NO_MISMATCHES
from ams.rig.run import DEFAULT_BANDWIDTH, NOMINAL_INERTIA, RigSettings, run_rig

TS = 1.0 / 4000.0


def test_added_friction_keeps_the_energy_balance() -> None:
    """Rocker Coulomb friction and scaled dampers: the plant's work equals the stored
    energy change plus the integrated losses, and both raise the work of the cycle."""
    cyc = DriveCycle(450.0, revolutions=2.0)
    n = int(round(cyc.duration / TS))
    ref = cyc.linear_reference(np.arange(n) * TS)
    base = dataclasses.replace(NO_MISMATCHES, coulomb=True, coulomb_torque=0.0)
    works = []
    for m in (base, dataclasses.replace(base, load_coulomb_torque=0.5),
              dataclasses.replace(base, viscous_scale=1.8)):
        r = run_rig(ref, np.zeros(n), model_link.MINIMAL_SETTING, RigSettings(mismatches=m))
        assert r.balance_error < 1e-8
        works.append(r.work_true)
    assert works[1] > works[0] * 1.02 and works[2] > works[0] * 1.1


def test_viscous_scale_equals_scaled_table1_dampers() -> None:
    """Two ways to one plant: viscous_scale = 2 against Table 1 with both dampers
    doubled (same open-loop torque, same trajectory)."""
    s = default_setup()
    doubled = dataclasses.replace(
        s, linkage=dataclasses.replace(s.linkage, crank_damping=2 * s.linkage.crank_damping),
        load=dataclasses.replace(s.load, damping=2 * s.load.damping))
    torque = np.full(2000, 3.0)
    m = dataclasses.replace(NO_MISMATCHES, coulomb=True, coulomb_torque=0.0, viscous_scale=2.0)
    a = sim.simulate(plant.plant_rhs(False, s), plant.initial_state(False), TS, torque,
                     plant.plant_parameters(model_link.MINIMAL_SETTING, m), compile=False)
    b = sim.simulate(plant.plant_rhs(False, doubled), plant.initial_state(False), TS, torque,
                     plant.plant_parameters(model_link.MINIMAL_SETTING, NO_MISMATCHES),
                     compile=False)
    np.testing.assert_allclose(a.states, b.states, rtol=1e-9, atol=1e-9)


def test_phase_error_moves_the_units() -> None:
    m = dataclasses.replace(NO_MISMATCHES, amplitude_spread=True, unit_scale=(1.0, 1.0),
                            phase_error=(0.02, -0.01))
    par = plant.plant_parameters((0.1, 0.2), m)
    np.testing.assert_allclose(par[:2], (0.12, 0.19))


def test_nominal_is_the_uncalibrated_rig_and_ranges_are_checked() -> None:
    nominal = uncertain.rig_settings(uncertain.NOMINAL)
    default = RigSettings(gains=uncertain.design_gains(DEFAULT_BANDWIDTH, NOMINAL_INERTIA),
                          mismatches=plant.ALL_MISMATCHES)
    assert nominal == default
    assert np.all(uncertain.LOW <= uncertain.NOMINAL)
    assert np.all(uncertain.NOMINAL <= uncertain.HIGH)
    uncertain.check_parameters(uncertain.NOMINAL)
    bad = uncertain.NOMINAL.copy()
    bad[uncertain.NAMES.index("resistance")] = 1.5
    with pytest.raises(ValueError, match="resistance"):
        uncertain.check_parameters(bad)


def test_statements_of_a_hand_made_outcome() -> None:
    """Rows: benchmark, OCP, AMS, OCP + AMS; two speeds."""
    rms = np.array([[10.0, 10.0], [5.0, 8.0], [4.0, 6.0], [2.0, 4.0]])
    peak = np.array([[20.0, 28.7], [10.0, 12.0], [11.0, 14.0], [5.0, 6.0]])
    energy = np.array([[100.0, 200.0], [50.0, 100.0], [45.0, 80.0], [40.0, 60.0]])
    viol = np.array([[0.2, 0.3], [0.0, 0.0], [0.1, 0.1], [0.0, 0.0]])
    o = uncertain.Outcome(np.array([350.0, 600.0]), rms, peak, energy, viol,
                          np.array([2.0, 1.0]))
    s = uncertain.statements(o, preset_energy=18.0)
    assert s["vs_benchmark.rms_reduction_min"] == pytest.approx(60.0)
    assert s["vs_benchmark.rms_reduction_max"] == pytest.approx(80.0)
    assert s["vs_ocp.energy_reduction_min"] == pytest.approx(20.0)
    assert s["vs_ocp.energy_reduction_max"] == pytest.approx(40.0)
    assert s["benchmark_peak_torque"] == pytest.approx(28.7)
    assert s["energy_saving_low"] == pytest.approx(10.0)
    assert s["energy_saving_high"] == pytest.approx(40.0)
    assert s["breakeven_low"] == pytest.approx(18.0 / 10.0 * 2.0)
    assert s["breakeven_high"] == pytest.approx(18.0 / 40.0 * 1.0)
    assert s["benchmark_violation_share"] == pytest.approx(0.2)
    assert s["energy_reduction_growth"] == pytest.approx(20.0)
    assert s["ams_minus_ocp_peak"] == pytest.approx(1.0)


def test_outcome_scales_the_electrical_term_by_the_resistance() -> None:
    per = [np.array([[1.0] * 4, [2.0] * 4, [10.0] * 4, [5.0] * 4, [0.0] * 4, [1.5] * 4])]
    x = uncertain.NOMINAL.copy()
    x[uncertain.NAMES.index("resistance")] = 1.2
    o = uncertain.outcome(x, per, np.array([400.0]))
    np.testing.assert_allclose(o.energy, 10.0 + 1.2 * 5.0)
    assert o.duration[0] == 1.5


def test_std_ratio_tells_determined_from_free_parameters() -> None:
    jac = np.array([[100.0, 0.0, 0.0]])
    r = calibration.std_ratio(jac, weight=0.3)
    assert r[0] < 0.01
    np.testing.assert_allclose(r[1:], 1.0)


def test_leave_one_out_of_two_equal_measurements() -> None:
    """Two statements measure one parameter with residuals +1 and -1 at the fit: left
    out, each is predicted from the other, off by 2 (tolerances); a refit that would
    leave the physical range stops at its bound."""
    resid, z = np.array([1.0, -1.0]), np.array([0.5])
    out = calibration.loo(np.array([[4.0], [4.0]]), resid, z, z, weight=1e-6)
    np.testing.assert_allclose(out, [2.0, -2.0], atol=1e-5)
    clipped = calibration.loo(np.array([[1.0], [1.0]]), resid, z, z, weight=1e-6)
    np.testing.assert_allclose(clipped, [1.5, -1.5], atol=1e-5)


def test_calibrated_rows_declare_their_role(tmp_path) -> None:
    from ams.repro import scorecard

    refs = {r.id: r for r in scorecard.references()}
    cal = [r for rid, r in refs.items() if rid.startswith("experiment.calibrated.")]
    assert {r.role for r in cal} == {"calibration", "prediction"}
    assert sorted(r.id.split(".", 2)[2] for r in cal if r.role == "calibration") == sorted(
        ("benchmark_peak_torque", "energy_saving_low", "energy_saving_high"))
    bad = tmp_path / "bad.toml"
    bad.write_text('[x]\ndescription = "d"\nvalue = 1.0\nunit = "-"\nsource = "s"\n'
                   'tol_kind = "abs"\ntol = 0.1\nwhy = "w"\nrole = "fitted"\n')
    with pytest.raises(ValueError, match="role"):
        scorecard.load_references(bad, "paper")


@pytest.mark.results
def test_cached_calibration_is_consistent_with_the_study() -> None:
    """At nominal the uncertain rig is the uncalibrated rig (same ranges and peak as the
    cached study); the fit stays within the physical ranges; the calibration statements
    come closer to the paper than at nominal."""
    from ams.results import rig as results
    from ams.results.rig import calibrated

    c = calibrated.study()
    ranges = results.ranges(results.study())
    at = dict(zip(c.keys, c.at_nominal, strict=True))
    assert at["vs_ocp.energy_reduction_min"] == pytest.approx(ranges["ocp.energy"][0], abs=1e-9)
    assert at["vs_benchmark.rms_reduction_max"] == pytest.approx(ranges["benchmark.rms"][1],
                                                                 abs=1e-9)
    assert np.all(c.low <= c.fitted) and np.all(c.fitted <= c.high)
    i = c.calibrated
    assert np.sum(((c.at_fit[i] - c.paper[i]) / c.tol[i]) ** 2) < np.sum(
        ((c.at_nominal[i] - c.paper[i]) / c.tol[i]) ** 2)
    assert np.all((c.std_ratio > 0) & (c.std_ratio <= 1 + 1e-9))
