"""The closed-form chapter results (springs, Fourier units, drivetrain) and the
"your machine" scorecard rows, pinned on hand-known values; no committed result is read
(the press run is replaced by a small hand-made run)."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from ams.core.params import default_setup
from ams.drivetrain import linkage, targets
from ams.repro.scorecard import paper_value
from ams.results import drivetrain as rd
from ams.results import fourier as rf
from ams.results import springs as rs
from ams.results import your_machine as ym
from ams.springs import fourier
from ams.springs import inertia as spring_inertia
from ams.springs.kinds import preset_energy
from ams.springs.prototype import prototype_torque


# ------------------------------------------------------------------ springs chapter
def test_setting_time_is_periods_of_the_motion():
    """Sec. 5.3: at 500 RPM one period is 0.12 s; 2 and 4 periods are 0.24 and 0.48 s."""
    assert rs.setting_time(2) == pytest.approx(0.24)
    assert rs.setting_time(3, rpm=600.0) == pytest.approx(0.3)
    rows = rs.scorecard_values()
    assert rows["preset.setting_time_low"] == pytest.approx(0.24)
    assert rows["preset.setting_time_high"] == pytest.approx(0.48)
    s = rs.preset_summary()
    assert (s["time_low"], s["time_high"]) == pytest.approx((0.24, 0.48))


def test_eq6_row_is_the_paper_sine_of_order_two():
    """Sec. 3.3's optimum, 18.7 sin(2 theta) N m: its Eq. 6 inertia is the row."""
    assert rs.scorecard_values()["eq6.rotor_inertia"] == pytest.approx(
        float(spring_inertia.rotor_inertia(18.7, 2)), rel=1e-12)
    readings = rs.inertia_readings()
    for k, v in readings.items():
        assert v["inertia"] == pytest.approx(float(spring_inertia.rotor_inertia(18.7, 2, k)))


def test_inertia_table_deviation_in_percent():
    paper = paper_value("eq6.rotor_inertia")
    rows = rs.inertia_table()
    assert len(rows) == len(rs.inertia_readings())
    for name, energy, inertia, dev in rows:
        assert energy == pytest.approx(rs.inertia_readings()[name]["energy"])
        assert dev == pytest.approx(100.0 * (inertia - paper) / paper, rel=1e-9, abs=1e-9)


def test_prototype_peaks_against_a_dense_grid():
    """The peaks of Eq. 13 at (0, 0) and (0, pi/2), against a 20x denser sample of a full
    revolution; at (0, pi/2) the 2nd orders cancel: the peak is 2 * 1.8 N m."""
    theta = np.linspace(0, 2 * np.pi, 144001)
    s = rs.prototype_settings()
    for name, (p1, p2) in {"max": (0.0, 0.0), "min": (0.0, np.pi / 2)}.items():
        dense = float(np.max(np.abs(prototype_torque(theta, p1, p2))))
        assert s[name]["peak"] == pytest.approx(dense, rel=1e-6)
    assert s["min"]["peak"] == pytest.approx(3.6, rel=1e-9)
    assert rs.scorecard_values()["prototype.min_setting_peak"] == pytest.approx(3.6)
    summary = rs.prototype_summary()
    paper = paper_value("prototype.min_setting_peak")
    assert summary["min_gap"] == pytest.approx(3.6 - paper)
    assert summary["bound"] == pytest.approx(2 * (8.8 + 1.8))
    assert summary["max_peak"] == pytest.approx(s["max"]["peak"])


def test_preset_energies_by_hand():
    """One unit, U = (A2/2) cos 2θ + (A4/4) cos 4θ: its barrier, from θ = 0 to π/2, is
    A2 = 8.8 J; the aligned pair has twice that, 17.6 J, against the paper's."""
    assert rs.single_unit_preset_energy() == pytest.approx(8.8, rel=1e-6)
    s = rs.preset_summary()
    assert s["single"] == pytest.approx(8.8, rel=1e-6)
    assert s["aligned"] == pytest.approx(17.6, rel=1e-6)
    assert s["barrier"] == pytest.approx(2 * 8.8)
    paper = paper_value("preset.energy")
    assert s["gap"] == pytest.approx(100 * (17.6 - paper) / paper, rel=1e-6)
    assert rs.scorecard_values()["preset.energy"] == pytest.approx(17.6, rel=1e-6)


def test_reachable_grid_is_half_degree_steps_over_a_quarter_turn():
    r = rs.reachable()
    assert r["d"][0] == 0.0 and r["d"][-1] == pytest.approx(np.pi / 2)
    assert np.diff(r["d"]) == pytest.approx(np.full(180, np.radians(0.5)))
    i = int(np.argmin(r["peak"]))
    assert r["min_peak"] == r["peak"][i] and r["d_min"] == r["d"][i]
    assert rs.reachable(5)["d"] == pytest.approx(np.linspace(0, np.pi / 2, 5))


# ------------------------------------------------------------------ Fourier chapter
def test_slider_example_on_one_degree_steps():
    """360 uniform angles from 0 (1 degree apart), the slider target at 600 RPM
    (62.8 rad/s) and a decomposition into 12 orders."""
    assert rf.THETA.size == 360 and rf.THETA[0] == 0.0
    assert np.diff(rf.THETA) == pytest.approx(np.full(359, np.pi / 180))
    ex = rf.slider_example()
    w = 600 * 2 * np.pi / 60
    assert ex["target"] == pytest.approx(
        targets.slider_crank_inertial_torque(rf.THETA, 0.05, 0.15, 2.0, w), rel=1e-12)
    assert len(ex["dec"].amplitudes) == 12
    rms = np.sqrt(np.mean(ex["target"] ** 2))
    assert ex["relative_errors"] == pytest.approx(ex["errors"] / rms)


def test_fourbar_example_to_order_twenty():
    ex = rf.fourbar_example()
    assert len(ex["dec"].amplitudes) == 20
    load = targets.fourbar_load_torque(rf.THETA, 600 * np.pi / 30)
    dec = fourier.decompose(rf.THETA, load, max_order=20)
    assert ex["dec"].amplitudes == pytest.approx(dec.amplitudes)


def test_nonuniform_example():
    """Seed 7's 200 angles; the mean of 2 N m is recovered, a warning says so, the three
    units are the three largest amplitudes, and ``diff`` compares the first six orders."""
    ex = rf.nonuniform_example()
    again = rf.nonuniform_example(n=200, mean=2.0, seed=7)
    assert ex["diff"] == again["diff"] and ex["amplitudes"] == again["amplitudes"]
    assert "mean torque of 2 N m" in ex["warning"]
    assert ex["mean"] == pytest.approx(2.0, abs=0.05)
    rng = np.random.default_rng(7)
    theta = np.sort(rng.uniform(0, 2 * np.pi, 200))
    w = 600 * np.pi / 30
    target = targets.slider_crank_inertial_torque(theta, 0.05, 0.15, 2.0, w) + 2.0
    with pytest.warns(UserWarning):
        dec = fourier.decompose(theta, target, max_order=12)
    uniform = rf.slider_example()["dec"]
    assert ex["diff"] == pytest.approx(float(np.max(np.abs(dec.amplitudes[:6]
                                                           - uniform.amplitudes[:6]))))
    assert len(ex["amplitudes"]) == 3
    assert sorted(ex["amplitudes"]) == pytest.approx(sorted(dec.amplitudes)[-3:])


def test_built_spring_of_three_units():
    """The pre-set energy of the three-unit spring, beside the swing of the slider's
    kinetic energy 0.5 m (r omega)^2 over a revolution."""
    out = rf.built_spring()
    assert out == rf.built_spring(n_units=3)
    spring = fourier.units(rf.slider_example()["dec"], n_units=3)
    assert out["preset"] == pytest.approx(preset_energy(*spring))
    w = 600 * 2 * np.pi / 60
    ratio = targets.slider_crank_velocity_ratio(rf.THETA, 0.05, 0.15)
    assert out["kinetic_swing"] == pytest.approx(float(np.ptp(0.5 * 2.0 * (ratio * w) ** 2)))


# ------------------------------------------------------------------ drivetrain chapter
def test_inertial_ripple_two_ways():
    """J_l r r' omega^2 at 600 RPM, with r' from a finite difference of r on a dense
    grid of a whole revolution; the ratio's range over the same revolution."""
    s = default_setup()
    theta = np.linspace(0, 2 * np.pi, 20001)
    r = linkage.kinematics(theta, s.linkage, 1).ratio
    slope = np.gradient(r, theta)
    w = 600 * np.pi / 30
    out = rd.inertial_ripple()
    assert out["peak_torque"] == pytest.approx(
        float(np.max(np.abs(s.load.inertia * r * slope))) * w**2, rel=1e-3)
    assert out["ratio_min"] == pytest.approx(float(r.min()), rel=1e-4)
    assert out["ratio_max"] == pytest.approx(float(r.max()), rel=1e-4)
    assert rd.inertial_ripple(rpm=300.0)["peak_torque"] == pytest.approx(
        out["peak_torque"] / 4)
    assert out["inertia_ratio"] == pytest.approx(
        s.load.inertia / (s.motor.inertia + s.linkage.crank_inertia))


def test_table2_sizes():
    """Table 2: 6 differential states, 3 algebraic, 1 input, 3 outputs."""
    assert rd.table2_sizes() == {"x": 6, "z": 3, "u": 1, "y": 3}


def test_dae_vs_ode_bookkeeping(monkeypatch):
    """The comparison on stand-in simulations: the torque is 12 cos + 4 N m over 500
    steps, time in steps of 0.5 ms, differences of angle (column 0) and speed (1)."""
    seen = {}
    n = 501
    x_red = np.column_stack([np.linspace(0, 1, n), np.linspace(2, 3, n)])
    x_dae = x_red + np.array([0.25, -0.5])

    def dae(torque, design, config, ts, setup):
        seen["torque"], seen["design"], seen["ts"] = torque, design, ts
        return x_dae, None

    monkeypatch.setattr(rd.drivetrain, "simulate_dae", dae)
    monkeypatch.setattr(rd.drivetrain, "simulate_reduced", lambda *a: x_red)
    out = rd.dae_vs_ode()
    assert seen["torque"] == pytest.approx(12 * np.cos(np.linspace(0, 9, 500)) + 4)
    assert seen["design"] == pytest.approx([15.0, 0.1]) and seen["ts"] == 5e-4
    assert out.time == pytest.approx(np.arange(n) * 5e-4)
    assert out.omega_ode == pytest.approx(x_red[:, 1])
    assert out.omega_dae == pytest.approx(x_dae[:, 1])
    assert out.theta_diff == pytest.approx(np.full(n, 0.25))
    assert out.max_theta_diff == pytest.approx(0.25)
    assert out.max_omega_diff == pytest.approx(0.5)


# ------------------------------------------------------------------ your machine
def _press_run() -> SimpleNamespace:
    ones = np.ones(3, dtype=bool)
    return SimpleNamespace(
        weights=np.array([0.5, 0.25, 0.25]),
        none_rms=np.array([10.0, 20.0, 20.0]), sine_rms=np.array([5.0, 10.0, 10.0]),
        adaptive_rms=np.array([4.0, 8.0, 8.0]),
        none_success=ones, sine_success=ones, adaptive_success=np.array([True, False, True]),
        none_energy=np.array([100.0, 200.0, 50.0]),
        adaptive_energy=np.array([60.0, 150.0, 45.0]),
        breakeven=np.array([3.0, np.nan, 7.0]))


def test_press_rows_on_a_hand_made_run(monkeypatch):
    """Weighted means 15, 7.5, 6 N m: reductions 50 % and 60 %, adaptive 20 % below the
    sine; the smallest energy reduction 10 % (of 40, 25, 10 %); breakeven at most 7."""
    calls = []
    monkeypatch.setattr(ym, "press", lambda recompute=False: calls.append(recompute)
                        or _press_run())
    rows = ym.scorecard_values()
    assert calls == [False]
    assert rows == pytest.approx({
        "machine.press_points_solved": 2.0,
        "machine.press_rms_reduction_sine": 50.0,
        "machine.press_rms_reduction_adaptive": 60.0,
        "machine.press_adaptive_vs_sine": -20.0,
        "machine.press_energy_reduction_min": 10.0,
        "machine.press_breakeven_max": 7.0})


def test_press_reproduce_and_cache_inputs(monkeypatch, fake_cache):
    calls = []
    monkeypatch.setattr(ym, "press", lambda **kw: calls.append(kw))
    ym.reproduce()
    assert calls == [{"recompute": True, "progress": True}]
    monkeypatch.undo()
    monkeypatch.setattr(ym.cache, "get_or_compute", fake_cache)
    fake_cache.results["machine_press"] = "run"
    assert ym.press() == "run"
    (call,) = fake_cache.calls
    assert call.recompute is False
    assert call.inputs["machine"].path == "examples/press.toml"
