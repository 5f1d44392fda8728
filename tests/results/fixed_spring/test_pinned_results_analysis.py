"""The fixed-spring chapter's tables and discussion numbers, pinned on hand-made cases
built from the paper's own values (no OCP solve, no committed result)."""

from __future__ import annotations

import dataclasses
from types import SimpleNamespace

import numpy as np
import pytest

from ams import ocp
from ams.core.params import default_setup
from ams.ocp import SpeedBounds
from ams.ocp.bounds import speed_bounds
from ams.repro.scorecard import paper_value as P
from ams.results import fixed_spring as fs
from ams.results.fixed_spring import CaseSummary, solvers
from ams.results.fixed_spring import analysis as an

ROWS = {"rms_none": "table3.rms_no_spring", "rms_spring": "table3.rms_spring",
        "peak_none": "table3.max_no_spring", "peak_spring": "table3.max_spring",
        "energy_none": "table3.energy_no_spring", "energy_spring": "table3.energy_spring",
        "amplitude": "table3.amplitude", "rms_reduction": "table3.rms_reduction",
        "peak_reduction": "table3.max_reduction", "energy_reduction": "table3.energy_reduction"}


def case(label: str = "c", **kw) -> CaseSummary:
    """A case exactly at the paper's Table 3 values, but for ``kw``."""
    values = {k: P(row) for k, row in ROWS.items()}
    values.update(mech_none=1.0, mech_spring=1.0, elec_none=1.0, elec_spring=1.0, phase=0.0)
    values.update(kw)
    return CaseSummary(label=label, group="g", **values)


@pytest.fixture
def main_cfg(monkeypatch):
    """A result's config dict stands for the chapter's main OCP config."""
    cfg = fs.main_config()
    monkeypatch.setattr(ocp, "config_from_dict", lambda d: cfg if d == "main" else d)
    return cfg


def test_cases_by_id(monkeypatch):
    seen = []
    monkeypatch.setattr(fs, "sensitivity", lambda recompute=False: seen.append(recompute)
                        or [case(cid) for cid in an.CASE_IDS])
    by = an.cases()
    assert seen == [False] and list(by) == list(an.CASE_IDS)
    assert all(by[cid].label == cid for cid in an.CASE_IDS)
    monkeypatch.setattr(fs, "sensitivity", lambda recompute=False: [case()] * 3)
    with pytest.raises(ValueError, match="CASE_IDS"):
        an.cases()


def test_case_phase_is_minus_n_phi(monkeypatch):
    """phi_e = -n phi: a sine of order 2 at phi = 0.1 rad is compared as -0.2 rad."""
    monkeypatch.setattr(an, "cases", lambda: {"default": case(phase=0.1),
                                              "geometry.mirror": case(phase=-0.3)})
    assert an.case_phase("default") == pytest.approx(-0.2)
    assert an.case_phase("geometry.mirror") == pytest.approx(0.6)


def test_cycle_time_by_hand():
    """Ten revolutions and two ramps of pi rad at 20 pi rad/s: 22 pi / 20 pi = 1.1 s."""
    cfg = SimpleNamespace(revolutions=10, bounds=SimpleNamespace(ramp_angle=np.pi),
                          mean_speed=20 * np.pi)
    assert an.cycle_time(cfg) == pytest.approx(1.1)


def test_time_bounds_curves(monkeypatch, main_cfg):
    monkeypatch.setattr(fs, "table3", lambda recompute=False: (
        SimpleNamespace(config="none"), SimpleNamespace(config="main")))
    out = an.time_bounds_curves()
    assert set(out) == {("period", "zero"), ("period", "tube"), ("angle", "zero"),
                        ("angle", "tube")}
    for (ramp, lower), (t, lb, ub) in out.items():
        assert t == pytest.approx(np.arange(main_cfg.n + 1) * main_cfg.sample_time)
        want = speed_bounds(dataclasses.replace(main_cfg, bounds=SpeedBounds(ramp, lower)))
        assert lb == pytest.approx(want[0]) and ub == pytest.approx(want[1])


def test_table3_fit_at_and_off_the_paper():
    """At the paper's values: 10 of 10 rows, no gaps. Amplitude 10 % high, RMS with
    spring 20 % high, peak without spring 4 % low, RMS reduction 4 points high."""
    fit = an.table3_fit(case())
    assert fit == an.Table3Fit(10, 10, 0.0, 0.0, 0.0, 0.0)
    with pytest.raises(dataclasses.FrozenInstanceError):
        fit.n_ok = 0  # type: ignore[misc]
    off = an.table3_fit(case(amplitude=1.1 * P("table3.amplitude"),
                             rms_spring=1.2 * P("table3.rms_spring"),
                             peak_none=0.96 * P("table3.max_no_spring"),
                             rms_reduction=P("table3.rms_reduction") + 4.0))
    assert off.n_ok == 7 and off.n_rows == 10
    assert off.reduction_gap == pytest.approx(4.0)
    assert off.amplitude_gap == pytest.approx(10.0)
    assert off.torque_gap == pytest.approx(20.0)
    assert off.peak_gap == pytest.approx(0.04)
    low = an.table3_fit(case(peak_spring=0.8 * P("table3.max_spring")))
    assert low.peak_gap == pytest.approx(0.2) and low.torque_gap == pytest.approx(20.0)


def test_bounds_fit_and_reproduces(monkeypatch):
    by = {cid: case(cid) for cid in an.CASE_IDS}
    monkeypatch.setattr(an, "cases", lambda: by)
    fits = an.bounds_fit()
    assert list(fits) == [c for c in an.CASE_IDS if c == "default"
                          or c.startswith(("bounds.", "angle."))]
    assert all(f[0] is by[cid] and f[1].n_ok == 10 for cid, f in fits.items())
    assert an.reproduces(case())
    assert not an.reproduces(case(peak_reduction=P("table3.max_reduction") + 3.5))
    assert not an.reproduces(case(energy_reduction=P("table3.energy_reduction") - 3.5))


def _fit(n_ok, reduction_gap, torque_gap, peak_gap):
    return (case(), an.Table3Fit(n_ok, 10, reduction_gap, 1.0, torque_gap, peak_gap))


def test_bounds_discussion(monkeypatch, main_cfg):
    """The best crank-angle reading: most rows within tolerance, then the smallest
    reduction gap; 'better' and 'closer' are strict."""
    monkeypatch.setattr(fs, "table3", lambda recompute=False: (None, SimpleNamespace(
        config="main")))
    fits = {"default": _fit(9, 1.0, 5.0, 0.1), "angle.angle_zero": _fit(7, 0.5, 1.0, 0.0),
            "angle.angle_tube": _fit(8, 2.0, 5.0, 0.05), "angle.period_zero": _fit(8, 1.5, 5.0,
                                                                                  0.05),
            "bounds.period_tube": _fit(10, 0.0, 0.0, 0.0)}
    monkeypatch.setattr(an, "bounds_fit", lambda: fits)
    d = an.bounds_discussion()
    assert d["best_id"] == "angle.period_zero" and d["best"] is fits["angle.period_zero"]
    assert d["default"] is fits["default"] and d["literal"] is fits["angle.angle_zero"]
    assert (d["n"], d["horizon"]) == (main_cfg.n, pytest.approx(main_cfg.n
                                                                * main_cfg.sample_time))
    assert d["cycle_period"] == pytest.approx(an.cycle_time(main_cfg))
    assert d["cycle_angle"] == pytest.approx(an.cycle_time(dataclasses.replace(
        main_cfg, bounds=SpeedBounds("angle", "zero"))))
    assert d["better_torque"] is False and d["closer_peaks"] is True
    fits["angle.period_zero"] = _fit(8, 1.5, 4.0, 0.1)
    d = an.bounds_discussion()
    assert d["better_torque"] is True and d["closer_peaks"] is False


def _pair(rms, peak, energy, amplitude=18.7):
    none = SimpleNamespace(rms=rms[0], peak=peak[0], energy=energy[0])
    spring = SimpleNamespace(rms=rms[1], peak=peak[1], energy=energy[1], amplitude=amplitude,
                             spring_inertia=1e-4)
    return none, spring


def test_table3_rows_and_spring_summary(monkeypatch):
    """RMS 10 -> 4 (60 %), peak 20 -> 11 (45 %), energy 100 -> 70 (30 %, 4 points above
    the paper's 26 %); amplitude 10 % above the paper's."""
    pair = _pair((10.0, 4.0), (20.0, 11.0), (100.0, 70.0), amplitude=1.1 * 18.7)
    monkeypatch.setattr(fs, "table3", lambda recompute=False: pair)
    monkeypatch.setattr(fs, "paper_phase", lambda r: 0.5)
    rows = an.table3_rows()
    assert rows[0] == ("RMS T_motor", P("table3.rms_no_spring"), 10.0, P("table3.rms_spring"),
                       4.0, P("table3.rms_reduction"), pytest.approx(60.0), "N m")
    assert rows[1][0] == "Max. T_motor" and rows[1][6] == pytest.approx(45.0)
    assert rows[2][1] == P("table3.energy_no_spring") and rows[2][6] == pytest.approx(30.0)
    assert rows[2][7] == "J"
    s = an.spring_summary()
    assert s["reduction_gap"] == pytest.approx(4.0)
    assert s["amplitude_gap"] == pytest.approx(10.0)
    assert (s["phase"], s["inertia"]) == (0.5, 1e-4)


def test_multistart_summary():
    starts = [{"cost": c, "success": True} for c in (1.0, 1.0 + 1e-7, 1.0 * (1 + 1e-6), 1.01)]
    starts.append({"cost": 0.5, "success": False})
    assert an.multistart_summary(SimpleNamespace(starts=starts)) == {"best": 3, "starts": 5}


def test_resimulation_rows(monkeypatch):
    """Torque defect, speed deviation, bound violation over the case's mean speed and
    energy balance per case; the largest over all, the angle-basis violation over the
    600 RPM mean speed."""
    def r(name, speed):
        return SimpleNamespace(name=name, config=speed)

    monkeypatch.setattr(ocp, "config_from_dict", lambda d: SimpleNamespace(mean_speed=d))
    monkeypatch.setattr(fs, "table3", lambda recompute=False: (r("n6", 20.0), r("s6", 20.0)))
    monkeypatch.setattr(fs, "rpm400", lambda recompute=False: (
        r("n4", 10.0), r("s4", 10.0), r("f4", 10.0)))
    monkeypatch.setattr(fs, "angle_bounds_pairs", lambda recompute=False: {
        ("angle", "zero"): (r("a0", 20.0), r("a1", 20.0))})
    sims = {"n6": (1e-3, 0.1, 2.0, 1e-4), "s6": (2e-3, 0.2, 4.0, 3e-4),
            "n4": (5e-4, 0.3, 1.0, 2e-4), "s4": (1e-4, 0.9, 0.0, 1e-4),
            "f4": (1e-4, 0.1, 3.0, 1e-4), "a0": (1e-4, 0.1, 6.0, 1e-4),
            "a1": (1e-4, 0.1, 8.0, 1e-4)}
    monkeypatch.setattr(fs, "resimulation", lambda res, recompute=False: SimpleNamespace(
        torque_defect=sims[res.name][0], max_speed_deviation=sims[res.name][1],
        max_bound_violation=sims[res.name][2], energy_balance_error=sims[res.name][3]))
    rows, worst = an.resimulation_rows()
    assert [row[0] for row in rows][-2:] == [
        "600 RPM, bounds in crank angle angle/zero, no spring",
        "600 RPM, bounds in crank angle angle/zero, spring"]
    assert len(rows) == 7
    assert rows[1] == ("600 RPM, spring", 2e-3, 0.2, pytest.approx(0.2), 3e-4)
    assert rows[4][3] == pytest.approx(0.3)
    assert worst == pytest.approx({"torque_defect": 2e-3, "energy_balance": 3e-4,
                                   "angle_violation": 0.4})


def test_phase_summary(monkeypatch):
    """Gaps to the paper's phases, and as crank angle: degrees / n (n = 2)."""
    s6 = SimpleNamespace(config={"spring": {"order": 2}}, p=P("table3.phase") + 0.02)
    s4 = SimpleNamespace(p=P("rpm400.phase") - 0.04)
    monkeypatch.setattr(fs, "table3", lambda recompute=False: (None, s6))
    monkeypatch.setattr(fs, "rpm400", lambda recompute=False: (None, s4, None))
    monkeypatch.setattr(fs, "paper_phase", lambda r: r.p)
    ph = an.phase_summary()
    assert (ph["gap600"], ph["gap400"]) == pytest.approx((0.02, -0.04))
    assert ph["gap600_deg"] == pytest.approx(np.degrees(0.02) / 2)
    assert ph["gap400_deg"] == pytest.approx(np.degrees(-0.04) / 2)


def _sensitivity_cases() -> dict[str, CaseSummary]:
    by = {cid: case(cid) for cid in an.CASE_IDS}
    red, pk = P("table3.rms_reduction"), P("table3.max_reduction")
    e = P("table3.energy_reduction")
    by["default"] = case("default", peak_reduction=pk + 0.5)
    for cid, miss in (("bounds.period_tube", 4.0), ("bounds.angle_zero", -1.0),
                      ("bounds.angle_tube", 2.0)):
        by[cid] = case(cid, peak_reduction=pk + miss, rms_reduction=red + 5.0)
    for cid in ("angle.angle_zero", "angle.angle_tube", "angle.period_zero"):
        by[cid] = case(cid, energy_reduction=e + 10.0, amplitude=15.0 + len(cid) / 4)
    by["angle.period_tube"] = case("angle.period_tube", amplitude=12.0)
    by["geometry.mirror"] = case("geometry.mirror", rms_spring=P("table3.rms_spring") + 0.3)
    for cid, r_, p_ in (("alpha.0", 61.0, 44.0), ("alpha.1e-8", 59.5, 46.5),
                        ("alpha.1e-6", 60.0, 45.0)):
        by[cid] = case(cid, rms_reduction=r_, peak_reduction=p_)
    a = P("table3.amplitude")
    by["reading.2A/n"] = case("reading.2A/n", amplitude=1.2 * a)
    by["reading.2nA"] = case("reading.2nA", amplitude=0.9 * a)
    return by


def test_sensitivity_discussion(monkeypatch):
    by = _sensitivity_cases()
    monkeypatch.setattr(an, "cases", lambda: by)
    d = an.sensitivity_discussion()
    assert (d["n_time"], d["n_angle"]) == (3, 4)
    assert (d["miss_min"], d["miss_max"]) == pytest.approx((1.0, 4.0))
    assert d["default_miss"] == pytest.approx(0.5)
    assert d["reproducing"] == ["default", "angle.period_tube"]
    assert d["only_default"] is False
    assert d["mirror_gap"] == pytest.approx(0.3)
    assert d["alpha_rms_spread"] == pytest.approx(1.5)
    assert d["alpha_peak_spread"] == pytest.approx(2.5)
    assert d["reading_a_gap"] == pytest.approx(20.0)
    assert d["a_half"] == (by["angle.angle_tube"].amplitude, by["angle.angle_zero"].amplitude)
    assert d["a_quarter"] == (12.0, by["angle.period_zero"].amplitude)
    assert d["span"]["alpha."]["rms_min"] == 59.5 and d["span"]["alpha."]["peak_max"] == 46.5
    assert d["n400"] == fs.main_config(fs.RPM_LOW).n


def test_energy_discussion(monkeypatch, main_cfg):
    """Energies 20 % and 10 % below the paper's; the electrical energy the paper's RMS
    torque implies, R (T_rms / K)^2 N Ts; damping doubled changes the torques by 0.4."""
    none = SimpleNamespace(energy=0.8 * P("table3.energy_no_spring"))
    spring = SimpleNamespace(energy=0.9 * P("table3.energy_spring"), config="main")
    monkeypatch.setattr(fs, "table3", lambda recompute=False: (none, spring))
    by = {cid: case(cid) for cid in an.CASE_IDS}
    by["hypothesis.load_damping"] = case(
        "load", rms_none=P("table3.rms_no_spring") + 0.1, rms_spring=P("table3.rms_spring") + 0.2,
        peak_none=P("table3.max_no_spring") + 0.4, peak_spring=P("table3.max_spring") - 0.3)
    monkeypatch.setattr(an, "cases", lambda: by)
    d = an.energy_discussion()
    s = default_setup()
    implied = [s.motor.resistance * (P(f"table3.rms_{k}") / s.motor.torque_constant) ** 2
               * main_cfg.n * main_cfg.sample_time for k in ("no_spring", "spring")]
    assert d["implied"] == pytest.approx(implied)
    assert d["paper_mech"] == pytest.approx([P("table3.energy_no_spring") - implied[0],
                                             P("table3.energy_spring") - implied[1]])
    assert (d["below_none"], d["below_spring"]) == pytest.approx((20.0, 10.0))
    assert d["load2_torque_change"] == pytest.approx(0.4)
    assert d["crank2"] is by["hypothesis.crank_damping"]


def test_differences(monkeypatch):
    """Torque gaps 2-10 %, the largest reduction gap 1.5 points, amplitudes 5 % and 20 %
    off, energy 25 % below, 400 RPM reductions 2 points above and 1 below."""
    ours = {k: P(k) for k in (
        "table3.rms_no_spring", "table3.rms_spring", "table3.max_no_spring",
        "table3.max_spring", "table3.rms_reduction", "table3.max_reduction",
        "table3.energy_reduction", "table3.amplitude", "table3.energy_no_spring",
        "rpm400.amplitude", "rpm400.max_reduction", "rpm400.rms_reduction")}
    ours["table3.rms_no_spring"] *= 1.02
    ours["table3.max_spring"] *= 0.9
    ours["table3.energy_reduction"] -= 1.5
    ours["table3.amplitude"] *= 1.05
    ours["table3.energy_no_spring"] *= 0.75
    ours["rpm400.amplitude"] *= 0.8
    ours["rpm400.max_reduction"] += 2.0
    ours["rpm400.rms_reduction"] -= 1.0
    ours["rpm400.rms_increase_600_spring"] = 130.0
    monkeypatch.setattr(fs, "scorecard_values", lambda recompute=False: ours)
    monkeypatch.setattr(an, "phase_summary", lambda: {"gap600": -0.02, "gap400": 0.01})
    d = an.differences()
    assert d == pytest.approx({
        "torque_min": 0.0, "torque_max": 10.0, "reduction_max": 1.5, "amplitude600": 5.0,
        "energy": 25.0, "phase600": 0.02, "phase400": 0.01, "amplitude400": 20.0,
        "max400": 2.0, "rms400": -1.0, "increase400": 130.0})


def test_fatrop_result_inputs(fake_cache):
    fake_cache.results["fixed_spring_fatrop"] = "r"
    assert solvers.table3_fatrop() == "r"
    (c,) = fake_cache.calls
    assert c.recompute is False and c.inputs["solver"] == "fatrop"
    assert c.inputs["config"] == fs.main_config()
