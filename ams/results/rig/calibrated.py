"""Results of the calibration section of the experimental-validation chapter: the
uncertain rig (:mod:`ams.rig.uncertain`) fitted on three of the paper's Sec. 5
statements and predicting the others (:mod:`ams.rig.calibration`), its scorecard rows
(``experiment.calibrated.*``, role calibration or prediction) and the qualitative
statements of Sec. 5.2 on the uncalibrated rig (the reasons of the rows that are off:
:mod:`ams.results.rig.explain`)."""

from __future__ import annotations

import numpy as np

from ...repro import cache, scorecard
from ...rig import calibration, experiment, preset, uncertain
from . import CODE, ocp_pair

#: The calibration set: the benchmark's saturation and the two energy savings.
CALIBRATION_KEYS = ("benchmark_peak_torque", "energy_saving_low", "energy_saving_high")
#: The qualitative statements of Sec. 5.2 (rows of kind 'ge': a threshold, no tolerance).
QUALITATIVE = ("benchmark_violation_share", "energy_reduction_growth", "ams_minus_ocp_peak")
PREFIX = "experiment.calibrated."
#: The uncalibrated rig's row of each statement (the qualitative ones: new rows).
UNCALIBRATED_ROW = {"breakeven_low": "preset.breakeven_low",
                    "breakeven_high": "preset.breakeven_high"}


def uncalibrated_row(key: str) -> str:
    """The scorecard row of statement ``key`` on the uncalibrated rig."""
    return UNCALIBRATED_ROW.get(key, f"experiment.{key}")


def _abs_tol(ref: scorecard.Reference) -> float:
    if ref.tol_kind in ("le", "ge"):
        return float("inf")
    return ref.tol * abs(ref.value) if ref.tol_kind == "rel" else ref.tol


def targets() -> dict[str, tuple[float, float]]:
    """Statement key -> (paper value, tolerance; both in the row's unit, N m, J, s, % or
    pp; inf for a qualitative one),
    from the ``experiment.calibrated.*`` rows of data/paper_values.toml."""
    return {r.id.removeprefix(PREFIX): (r.value, _abs_tol(r))
            for r in scorecard.references() if r.id.startswith(PREFIX)}


def study(recompute: bool = False, progress: bool = False) -> calibration.Calibration:
    """The calibration of the uncertain rig (cached)."""
    pairs = [ocp_pair(rpm) for rpm in experiment.EXPERIMENT_RPMS]
    t = targets()

    def compute() -> calibration.Calibration:
        say = (lambda s: print(f"   calibration: {s}", flush=True)) if progress else None
        return calibration.calibrate(pairs, np.array(experiment.EXPERIMENT_RPMS),
                                     preset.preset_energy(), t, CALIBRATION_KEYS,
                                     progress=say)

    inputs = {"targets": t, "calibration": CALIBRATION_KEYS, "fitted": calibration.FITTED,
              "parameters": [vars(p) for p in uncertain.PARAMETERS],
              "ocp_costs": [[o.cost for o in pair] for pair in pairs],
              "weight": calibration.PRIOR_WEIGHT, "step": calibration.STEP,
              "max_nfev": calibration.MAX_NFEV}
    return cache.get_or_compute("rig_calibration", compute, inputs, calibration.Calibration,
                                code=(*CODE, uncertain, calibration, preset),
                                recompute=recompute)


def scorecard_values(recompute: bool = False) -> dict[str, float]:
    """The calibrated rows, and the qualitative statements on the uncalibrated rig."""
    c = study(recompute=recompute)
    out = {PREFIX + k: float(v) for k, v in zip(c.keys, c.at_fit, strict=True)}
    for k in QUALITATIVE:
        out[uncalibrated_row(k)] = float(c.at_nominal[c.keys.index(k)])
    return out


def reproduce() -> None:
    """Recompute the calibration."""
    study(recompute=True, progress=True)
