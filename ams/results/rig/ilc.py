"""Results of the iterative-learning-control section of the experimental-validation
chapter (the future work of Sec. 6): norm-optimal ILC of the OCP + AMS feed-forward
on the simulated rig with every mismatch on, at 400 and 550 RPM (cached)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...repro import cache
from ...rig import experiment, ilc
from ...rig.experiment import CASES
from ...rig.plant import ALL_MISMATCHES
from ...rig.run import RigSettings
from . import CODE, TRACE_RPMS, ocp_pair, rig_settings


@dataclass
class IlcStudy:
    """ILC of OCP + AMS with all mismatches at one speed: the history (see
    :class:`ams.rig.ilc.IlcHistory`, with its ``status``: "completed" or "diverged")
    and the OCP's predicted RMS, peak (N m) and energy (J)."""

    rpm: float
    error_rms: np.ndarray
    error_peak: np.ndarray
    rms: np.ndarray
    peak: np.ndarray
    energy: np.ndarray
    error_first: np.ndarray
    error_last: np.ndarray
    feedforward: np.ndarray
    ocp_feedforward: np.ndarray
    factor_model: float
    factor_true: float
    factor_true_without_q: float
    ocp_rms: float
    ocp_peak: float
    ocp_energy: float
    torque_limit: float
    status: str = "completed"


def ilc_inputs(rpm: float, settings: RigSettings) -> tuple[experiment.CaseInputs, np.ndarray]:
    """The OCP + AMS inputs at ``rpm`` and the OCP's crank angle at the controller samples."""
    minimal, ams = ocp_pair(rpm)
    inputs = experiment.case_inputs(CASES[3], minimal, ams, settings)
    t = np.arange(inputs.reference.size) / settings.rate
    return inputs, np.interp(t, ams.time, ams.theta)


def ilc_study(rpm: float, ilc_settings: ilc.IlcSettings | None = None,
              recompute: bool = False) -> IlcStudy:
    """Norm-optimal ILC of the feed-forward on the rig with all mismatches at ``rpm``
    (crank RPM), cached: tracking errors in rad/s, torques in N m, energies in J."""
    c = ilc_settings if ilc_settings is not None else ilc.IlcSettings()
    settings = rig_settings(ALL_MISMATCHES)

    def compute() -> IlcStudy:
        inputs, theta = ilc_inputs(rpm, settings)
        h = ilc.run_ilc(inputs.reference, inputs.feedforward, theta, inputs.design, settings, c)
        _, ams = ocp_pair(rpm)
        f32 = np.float32
        return IlcStudy(float(rpm), h.error_rms, h.error_peak, h.rms, h.peak, h.energy,
                        h.error_first.astype(f32), h.error_last.astype(f32),
                        h.feedforward.astype(f32), inputs.feedforward.astype(f32),
                        h.factor_model, h.factor_true, h.factor_true_without_q, ams.rms,
                        ams.peak, ams.energy,
                        settings.torque_limit, h.status)

    return cache.get_or_compute("rig_ilc", compute,
                                {"rpm": rpm, "ilc": c, "settings": settings},
                                IlcStudy, code=(*CODE, ilc), recompute=recompute)


def gap_closed(s: IlcStudy, metric: str) -> float:
    """Share (%) of the gap between the rig (trial 0) and the OCP prediction in
    ``metric`` ("rms" or "energy") that ILC closes by its last trial."""
    values, target = getattr(s, metric), getattr(s, f"ocp_{metric}")
    return 100.0 * (values[0] - values[-1]) / (values[0] - target)


def scorecard_values(recompute: bool = False) -> dict[str, float]:
    """Our values for the ``rig.ilc_*`` rows (from cached results)."""
    out = {}
    for rpm in TRACE_RPMS:
        h = ilc_study(rpm, recompute=recompute)
        tag = int(rpm)
        out[f"rig.ilc_error_reduction_{tag}"] = 100.0 * (1 - h.error_rms[-1] / h.error_rms[0])
        out[f"rig.ilc_convergence_factor_{tag}"] = h.factor_true
        out[f"rig.ilc_peak_torque_{tag}"] = float(np.max(h.peak))
    return out


def reproduce() -> None:
    """Recompute the ILC results."""
    for rpm in TRACE_RPMS:
        ilc_study(rpm, recompute=True)
