"""The experiment of Sec. 5.1-5.2 on the simulated rig: the four cases of Table 5
at 350-600 RPM.

* benchmark -- PI on the linear-segment reference, minimal spring;
* OCP -- PI + feed-forward + optimised reference, minimal spring;
* AMS -- PI on the linear-segment reference, optimised spring angles;
* OCP + AMS -- PI + feed-forward + optimised reference + optimised angles.

"Minimal" is the spring setting (-pi/4, pi/4), where the second orders cancel.
The optimised angles of the AMS case are those of the OCP + AMS co-design at the
same speed: the paper optimises the angles only in that problem, and a PI-only
drive has no model-based optimum of its own (the angles minimise the torque the
drive must supply along the optimised motion, which the PI then approximates on
the linear reference). The OCPs use the prototype spring of Eq. 13 and the drive
cycle of :mod:`ams.rig.cycle` (:func:`.experiment_ocp_config`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core import metrics
from ..core.checks import check_bool, check_instance
from ..core.params import Setup
from ..ocp import OcpResult
from .cycle import DriveCycle
from .model_link import MINIMAL_SETTING, nearest_setting, result_config, speed_bounds_on_grid
from .run import RigRun, RigSettings, run_rig

#: Sec. 5.1: 350-600 RPM in steps of 50 RPM.
EXPERIMENT_RPMS = (350.0, 400.0, 450.0, 500.0, 550.0, 600.0)


@dataclass(frozen=True)
class Case:
    """One row of Table 5: which parts of the drive are used (flags, no units)."""

    name: str
    feedback: bool
    feedforward: bool
    optimised_reference: bool
    optimised_angles: bool

    def __post_init__(self) -> None:
        for name in ("feedback", "feedforward", "optimised_reference", "optimised_angles"):
            check_bool(name, getattr(self, name))


CASES = (
    Case("benchmark", True, False, False, False),
    Case("OCP", True, True, True, False),
    Case("AMS", True, False, False, True),
    Case("OCP + AMS", True, True, True, True),
)


@dataclass(frozen=True)
class CaseInputs:
    """What the drive is given: reference (rad/s) and feed-forward (N m) at the
    controller rate, the spring's unit angles (rad), and the speed bounds (rad/s) at
    the n + 1 controller instants."""

    reference: np.ndarray
    feedforward: np.ndarray
    design: tuple[float, float]
    lower: np.ndarray
    upper: np.ndarray


def case_inputs(case: Case, ocp_minimal: OcpResult, ocp_ams: OcpResult,
                settings: RigSettings) -> CaseInputs:
    """The inputs of ``case`` from the two OCPs of its speed (minimal spring, and
    co-design), resampled to the controller rate (feed-forward held, reference
    interpolated linearly)."""
    cfg_ts = float(ocp_minimal.time[1] - ocp_minimal.time[0])
    factor = int(round(cfg_ts * settings.rate))
    if factor < 1 or abs(factor / settings.rate - cfg_ts) > 1e-12:
        raise ValueError(f"the controller rate {settings.rate} Hz must be a multiple of the "
                         f"OCP's sample rate {1 / cfg_ts} Hz")
    n = factor * ocp_minimal.torque.size
    t = np.arange(n) / settings.rate
    cfg = result_config(ocp_minimal)
    source = ocp_ams if case.optimised_angles else ocp_minimal
    cycle = DriveCycle(cfg.rpm, cfg.revolutions, cfg.bounds.ramp_angle / (2 * np.pi),
                       cfg.bounds.tolerance)
    ref = (np.interp(t, source.time, source.omega) if case.optimised_reference
           else cycle.linear_reference(t))
    ff = np.repeat(source.torque, factor) if case.feedforward else np.zeros(n)
    design = nearest_setting(ocp_ams.design) if case.optimised_angles else MINIMAL_SETTING
    lb, ub = speed_bounds_on_grid(cfg, factor)
    return CaseInputs(ref, ff, design, lb, ub)


def run_case(case: Case, ocp_minimal: OcpResult, ocp_ams: OcpResult, settings: RigSettings,
             setup: Setup | None = None) -> tuple[RigRun, CaseInputs]:
    """Run one case of Table 5 on the rig; returns the run and its inputs."""
    for name, value, kind in (("case", case, Case), ("ocp_minimal", ocp_minimal, OcpResult),
                              ("ocp_ams", ocp_ams, OcpResult), ("settings", settings, RigSettings),
                              ("setup", setup, (Setup, type(None)))):
        check_instance(name, value, kind)
    inputs = case_inputs(case, ocp_minimal, ocp_ams, settings)
    run = run_rig(inputs.reference, inputs.feedforward, inputs.design, settings, setup,
                  feedback=case.feedback)
    return run, inputs


def speed_violation(run: RigRun, inputs: CaseInputs) -> tuple[float, float]:
    """Share of samples whose measured speed is outside the bounds, and the largest
    excursion beyond them (rad/s)."""
    w = run.omega_meas
    lb, ub = inputs.lower[:w.size], inputs.upper[:w.size]
    excess = np.maximum(lb - w, 0.0) + np.maximum(w - ub, 0.0)
    return float(np.mean(excess > 0)), float(np.max(excess))


def reductions(before: np.ndarray, after: np.ndarray) -> np.ndarray:
    """Reductions in % of ``after`` against ``before`` (elementwise)."""
    before, after = np.asarray(before, dtype=float), np.asarray(after, dtype=float)
    return np.array([metrics.reduction(float(b), float(a)) for b, a in
                     zip(np.ravel(before), np.ravel(after), strict=True)]).reshape(np.shape(before))
