"""The rig chapter's calibration, explanation and ILC rows, pinned on hand-made studies
(no rig run, no calibration, no committed result)."""

from __future__ import annotations

import importlib
from types import SimpleNamespace

import numpy as np
import pytest

from ams.repro import scorecard
from ams.results.rig import calibrated, explain
from ams.results.rig import ilc as rilc
from ams.rig import calibration, experiment, ilc, uncertain


def _ref(id_: str, value: float, tol_kind: str, tol: float, unit: str = "J"):
    return scorecard.Reference(id_, "d", value, unit, "s", tol_kind, tol, "w", "paper")


def test_targets_tolerances_by_kind(monkeypatch):
    """A relative tolerance in the row's unit is tol x |value|; abs and pp as given; a
    qualitative ('le', 'ge') row has none (inf). Only the calibrated rows count."""
    P = calibrated.PREFIX
    monkeypatch.setattr(scorecard, "references", lambda: [
        _ref(P + "rel", -40.0, "rel", 0.05), _ref(P + "abs", 3.0, "abs", 0.5),
        _ref(P + "pp", 20.0, "pp", 2.0), _ref(P + "ge", 1.0, "ge", 0.0),
        _ref(P + "le", 1.0, "le", 0.0), _ref("experiment.other", 9.0, "abs", 1.0)])
    assert calibrated.targets() == {"rel": (-40.0, 2.0), "abs": (3.0, 0.5), "pp": (20.0, 2.0),
                                    "ge": (1.0, np.inf), "le": (1.0, np.inf)}


def test_uncalibrated_rows():
    assert calibrated.uncalibrated_row("breakeven_low") == "preset.breakeven_low"
    assert calibrated.uncalibrated_row("energy_saving_low") == "experiment.energy_saving_low"


def test_study_declares_its_inputs(monkeypatch, fake_cache, capsys):
    pairs = {rpm: (SimpleNamespace(cost=rpm), SimpleNamespace(cost=2 * rpm))
             for rpm in experiment.EXPERIMENT_RPMS}
    monkeypatch.setattr(calibrated, "ocp_pair", lambda rpm: pairs[rpm])
    monkeypatch.setattr(calibrated, "targets", lambda: {"x": (1.0, 0.1)})
    seen = {}

    def calibrate(pairs_, rpms, energy, t, keys, progress):
        seen.update(rpms=rpms, t=t, keys=keys, progress=progress)
        if progress is not None:
            progress("step")
        return "fit"

    monkeypatch.setattr(calibration, "calibrate", calibrate)
    fake_cache.run = True
    assert calibrated.study() == "fit"
    (c,) = fake_cache.calls
    assert c.recompute is False and seen["progress"] is None
    assert c.inputs["ocp_costs"] == [[rpm, 2 * rpm] for rpm in experiment.EXPERIMENT_RPMS]
    assert c.inputs["calibration"] == calibrated.CALIBRATION_KEYS == seen["keys"]
    assert c.inputs["targets"] == {"x": (1.0, 0.1)}
    assert seen["rpms"] == pytest.approx(experiment.EXPERIMENT_RPMS)
    assert (c.inputs["weight"], c.inputs["step"], c.inputs["max_nfev"]) == (
        calibration.PRIOR_WEIGHT, calibration.STEP, calibration.MAX_NFEV)
    assert calibrated.study(recompute=True, progress=True) == "fit"
    assert fake_cache.calls[-1].recompute is True
    assert "calibration: step" in capsys.readouterr().out


def test_calibrated_rows(monkeypatch):
    keys = ["benchmark_peak_torque", "benchmark_violation_share", "energy_reduction_growth",
            "ams_minus_ocp_peak"]
    c = SimpleNamespace(keys=keys, at_fit=np.array([1.0, 2.0, 3.0, 4.0]),
                        at_nominal=np.array([10.0, 20.0, 30.0, 40.0]))
    seen = []
    monkeypatch.setattr(calibrated, "study", lambda **kw: seen.append(kw) or c)
    rows = calibrated.scorecard_values()
    assert seen == [{"recompute": False}]
    P = calibrated.PREFIX
    assert rows == {P + keys[0]: 1.0, P + keys[1]: 2.0, P + keys[2]: 3.0, P + keys[3]: 4.0,
                    "experiment.benchmark_violation_share": 20.0,
                    "experiment.energy_reduction_growth": 30.0,
                    "experiment.ams_minus_ocp_peak": 40.0}
    c.at_fit = np.array([1.0, 2.0, 3.0])
    with pytest.raises(ValueError):
        calibrated.scorecard_values()
    seen.clear()
    calibrated.reproduce()
    assert seen == [{"recompute": True, "progress": True}]


def _calibration() -> SimpleNamespace:
    """Four statements over four parameters (ranges [1, 3], [1, 5], [0, 2], [0, 1]; the fit
    at z = 0.25, 0.5, 0.9, 0.2 of each range)."""
    return SimpleNamespace(
        keys=["a", "b", "c", "d"], names=[p.name for p in uncertain.PARAMETERS[:4]],
        paper=np.array([10.0, 50.0, 5.0, 7.0]), at_fit=np.array([8.0, 5.0, 5.0, 7.0]),
        at_nominal=np.zeros(4), nominal=np.array([2.0, 3.0, 1.0, 0.5]),
        fitted=np.array([1.5, 3.0, 1.8, 0.2]), low=np.array([1.0, 1.0, 0.0, 0.0]),
        high=np.array([3.0, 5.0, 2.0, 1.0]), fitted_mask=np.array([True, False, True, False]),
        jac_fit=np.array([[4.0, -2.0, 1.0, 0.25], [0.1, 0.1, 0.1, 0.1],
                          [1.0, -1.0, 2.0, 0.0], [0.0, 0.0, 0.0, 0.0]]))


def test_reach_by_hand():
    """Need +2: parameters whose entry pushes up have 1 - z room, the other z: parts
    4 x 0.75, 2 x 0.5, 1 x 0.1, 0.25 x 0.8: 4.3 in all, mostly the first."""
    c = _calibration()
    need, can, top = explain.reach(c, "a")
    assert (need, top) == (2.0, c.names[0])
    assert can == pytest.approx(3.0 + 1.0 + 0.1 + 0.2)
    need, can, top = explain.reach(c, "c")  # on the paper's value: room z
    assert need == 0.0
    assert can == pytest.approx(1.0 * 0.25 + 1.0 * 0.5 + 2.0 * 0.9)
    assert top == c.names[2]


def _reasons_of(module):
    """``module.off_reasons()``; a failure is reported by its message alone (the source of
    the function is not printed, so a failure here is never taken for a stale result)."""
    try:
        return module.off_reasons()
    except Exception as exc:  # noqa: BLE001 - any failure fails the test
        err = f"{type(exc).__name__}: {exc}"
    pytest.fail(f"off_reasons() raised {err}", pytrace=False)


@pytest.fixture
def fresh_explain():
    """The reasons are memoised per process: start (and leave) with an empty memo."""
    importlib.reload(explain)
    yield explain
    importlib.reload(explain)


def test_off_reasons(monkeypatch, fresh_explain):
    c = _calibration()
    P = calibrated.PREFIX
    refs = [_ref(P + "a", 10.0, "abs", 0.5), _ref(P + "b", 50.0, "abs", 0.5),
            _ref(P + "c", 5.0, "abs", 0.5), _ref(P + "d", 7.0, "abs", 0.5),
            _ref("experiment.a", 10.0, "abs", 0.5), _ref("experiment.d", 7.0, "abs", 0.5)]
    monkeypatch.setattr(scorecard, "references", lambda: refs)
    monkeypatch.setattr(fresh_explain, "study", lambda: c)
    out = _reasons_of(fresh_explain)
    assert set(out) == {P + "a", P + "b", P + "c", P + "d", "experiment.a", "experiment.d"}
    assert all(v[1] == "rig-calibration" for v in out.values())
    assert out[P + "a"][0].startswith("within the parameters' reach (4.3 J for 2 needed")
    assert out[P + "b"][0].startswith("no physical setting reaches it: every parameter at "
                                      "its helpful bound moves it by 0.215 of the 45 J")
    assert out[P + "d"][0].startswith("within the parameters' reach (0 J for 0 needed")
    units = [uncertain.PARAMETERS[j].unit for j in (0, 2)]
    nominal = f"{c.names[0]} 2 {units[0]}, {c.names[2]} 1 {units[1]}"
    changes = f"{c.names[0]} 1.5 {units[0]}, {c.names[2]} 1.8 {units[1]}"
    assert out["experiment.a"][0] == (
        f"the uncalibrated rig: {nominal}; calibrated ({changes}) the rig gives 8 J, "
        f"still off: {out[P + 'a'][0]}")
    assert out["experiment.d"][0].endswith("the rig gives 7 J, within tolerance")


def test_off_reasons_without_a_study(monkeypatch, fresh_explain):
    def stale():
        raise explain.cache.StaleResult("missing")

    monkeypatch.setattr(fresh_explain, "study", stale)
    assert fresh_explain.off_reasons() == {}


# --------------------------------------------------------------------------- ILC
def test_ilc_inputs_are_the_ocp_ams_case(monkeypatch):
    ams = SimpleNamespace(time=np.array([0.0, 1.0]), theta=np.array([0.0, 10.0]))
    monkeypatch.setattr(rilc, "ocp_pair", lambda rpm: ("minimal", ams))
    seen = []
    monkeypatch.setattr(experiment, "case_inputs", lambda case, m, a, s: seen.append(
        (case.name, m, a)) or SimpleNamespace(reference=np.zeros(5)))
    inputs, theta = rilc.ilc_inputs(400.0, SimpleNamespace(rate=4.0))
    assert seen == [("OCP + AMS", "minimal", ams)]
    assert theta == pytest.approx([0.0, 2.5, 5.0, 7.5, 10.0])


def test_ilc_study_declares_its_inputs(monkeypatch, fake_cache):
    monkeypatch.setattr(rilc, "rig_settings", lambda m: ("settings", m))
    fake_cache.results["rig_ilc"] = "study"
    assert rilc.ilc_study(400.0) == "study"
    mine = ilc.IlcSettings(iterations=3)
    rilc.ilc_study(550.0, mine, recompute=True)
    a, b = fake_cache.calls
    assert a.recompute is False and b.recompute is True
    assert a.inputs["ilc"] == ilc.IlcSettings() and b.inputs["ilc"] is mine
    assert (a.inputs["rpm"], b.inputs["rpm"]) == (400.0, 550.0)
    assert a.inputs["settings"] == ("settings", rilc.ALL_MISMATCHES)


def test_gap_closed_by_hand():
    """RMS 10 -> 4 against the OCP's 2: 6 of the 8 closed, 75 %."""
    s = SimpleNamespace(rms=np.array([10.0, 6.0, 4.0]), ocp_rms=2.0,
                        energy=np.array([50.0, 45.0]), ocp_energy=40.0)
    assert rilc.gap_closed(s, "rms") == pytest.approx(75.0)
    assert rilc.gap_closed(s, "energy") == pytest.approx(50.0)


def test_ilc_rows_and_reproduce(monkeypatch):
    seen = []

    def study(rpm, recompute=False):
        seen.append((rpm, recompute))
        return SimpleNamespace(error_rms=np.array([4.0, 2.0, 1.0]), factor_true=0.5 + rpm / 1e4,
                               peak=np.array([3.0, 7.0, 5.0]) * rpm / 400)

    monkeypatch.setattr(rilc, "ilc_study", study)
    rows = rilc.scorecard_values()
    assert seen == [(400.0, False), (550.0, False)]
    assert rows == pytest.approx({
        "rig.ilc_error_reduction_400": 75.0, "rig.ilc_convergence_factor_400": 0.54,
        "rig.ilc_peak_torque_400": 7.0, "rig.ilc_error_reduction_550": 75.0,
        "rig.ilc_convergence_factor_550": 0.555, "rig.ilc_peak_torque_550": 9.625})
    seen.clear()
    rilc.reproduce()
    assert seen == [(400.0, True), (550.0, True)]
