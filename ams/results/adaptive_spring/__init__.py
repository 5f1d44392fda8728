"""Results of the adaptive-spring chapter (Sec. 3.4, Figures 7-9) and the sizing of
one unit amplitude for a whole envelope of operating points.

The adaptive spring is Eq. 4 with two units of A = 10 N m (the paper's choice) and
the rotor inertia of two such units by Eq. 6; every other setting is the fixed-spring
chapter's (speed bounds, N scaling, alpha, E_magnet reading). The points are solved
by :mod:`ams.adaptive.sweep` (warm starts, guard pass, per-point cache in a scratch folder,
``.cache/sweeps``); what the chapter shows is stored here, through
:func:`~ams.repro.get_or_compute`, as small summaries in ``data/results``.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from ...adaptive import envelope, sweep
from ...core import angles, metrics
from ...core.params import ROOT
from ...ocp import OcpConfig, OcpResult
from ...repro import cache
from .. import fixed_spring

#: Sec. 3.4: 300-600 RPM (we use steps of 25 RPM), theta_init over [0, 2 pi) at 600 RPM.
RPMS = tuple(float(r) for r in range(300, 601, 25))
THETAS = tuple(float(t) for t in 2 * np.pi * np.arange(64) / 64)
#: Each unit's amplitude in N m (Sec. 3.4).
UNIT_AMPLITUDE = 10.0
#: The envelope: 400-600 RPM x 8 values of theta_init, and the candidate amplitudes.
ENVELOPE_RPMS = (400.0, 500.0, 600.0)
ENVELOPE_THETAS = tuple(float(t) for t in 2 * np.pi * np.arange(8) / 8)
ENVELOPE_AMPLITUDES = (2.0, 4.0, 6.0, 8.0, 10.0, 16.0)
#: Where the sweeps keep their per-point solutions (not committed: a scratch cache).
SWEEP_ROOT = ROOT / ".cache" / "sweeps"
#: A peak torque above this fraction of the limit counts as held at the limit.
AT_LIMIT = 0.999
JOBS = 2


def base_config(rpm: float = 600.0, theta_init: float = 3.3) -> OcpConfig:
    """The chapter's OCP at ``rpm`` (RPM) and ``theta_init`` (rad): Table 3's settings
    with the adaptive spring of two 10 N m units (Eq. 4)."""
    return dataclasses.replace(fixed_spring.main_config(rpm), theta_init=theta_init,
                               spring=envelope.adaptive_spring(UNIT_AMPLITUDE))


@dataclass
class OperatingSweep:
    """No spring vs adaptive spring over operating points: ``x`` (P,) the swept value
    (RPM or theta_init in rad); per case (``none_``, ``ams_``) ``status`` (list of
    IPOPT statuses), ``rms``, ``peak`` (N m), ``energy`` (J, Eq. 9), NaN where a point
    failed; the adaptive spring's unit phases ``phi1``, ``phi2`` (rad, wrapped to one
    period), resultant ``amplitude`` (N m) and ``phase`` (rad), ``peak_spring`` (N m);
    the reductions ``rms_reduction``, ``peak_reduction``, ``energy_reduction`` (%);
    for Figure 7 the adaptive trajectories on the re-scaled time ``t rpm / 600``
    (``time``, ``torque``, ``spring_torque``, ``omega``: (P, L) in s, N m, N m,
    rad/s, NaN-padded; empty for the theta_init sweep); ``guard_gain`` (P,) the
    largest relative cost gain of the guard pass; ``solves`` run when computed."""

    x: np.ndarray
    none_status: list
    ams_status: list
    none_rms: np.ndarray
    none_peak: np.ndarray
    none_energy: np.ndarray
    ams_rms: np.ndarray
    ams_peak: np.ndarray
    ams_energy: np.ndarray
    phi1: np.ndarray
    phi2: np.ndarray
    angle_difference: np.ndarray
    amplitude: np.ndarray
    phase: np.ndarray
    peak_spring: np.ndarray
    rms_reduction: np.ndarray
    peak_reduction: np.ndarray
    energy_reduction: np.ndarray
    time: np.ndarray
    torque: np.ndarray
    spring_torque: np.ndarray
    omega: np.ndarray
    guard_gain: np.ndarray
    solves: int


def _padded(results: list[OcpResult | None], field: str, scale: np.ndarray) -> np.ndarray:
    length = max(getattr(r, field).size for r in results if r is not None)
    out = np.full((len(results), length), np.nan)
    for k, r in enumerate(results):
        if r is not None:
            values = getattr(r, field) * (scale[k] if field == "time" else 1.0)
            out[k, :values.size] = values
    return out


def _summarise(x: np.ndarray, none: sweep.Sweep, ams: sweep.Sweep, trajectories: bool
               ) -> OperatingSweep:
    tn, ta = none.table, ams.table
    ok_n = np.asarray(tn.success, bool)
    ok_a = np.asarray(ta.success, bool)
    n = ams.configs[0].spring.main_order
    period = 2 * np.pi / n

    def col(table, name: str, ok: np.ndarray) -> np.ndarray:
        return np.where(ok, np.asarray(getattr(table, name), float), np.nan)

    def reduction(name: str) -> np.ndarray:
        before, after = col(tn, name, ok_n), col(ta, name, ok_a)
        return np.array([metrics.reduction(b, a) if np.isfinite(a + b) else np.nan
                         for b, a in zip(before, after, strict=True)])

    phi = np.where(ok_a[:, None], np.asarray(ta.design, float)[:, :2], np.nan)
    phi = np.vectorize(lambda v: angles.wrap(v, period) if np.isfinite(v) else np.nan)(phi)
    results = list(ams.results)
    peak_spring = np.array([np.max(np.abs(r.spring_torque)) if r is not None else np.nan
                            for r in results])
    if trajectories:
        scale = x / 600.0
        traj = {f: _padded(results, f, scale) for f in ("time", "torque", "spring_torque",
                                                          "omega")}
    else:
        traj = {f: np.zeros((0, 0)) for f in ("time", "torque", "spring_torque", "omega")}
    return OperatingSweep(
        x=np.asarray(x, float), none_status=[str(s) for s in tn.status],
        ams_status=[str(s) for s in ta.status], none_rms=col(tn, "rms", ok_n),
        none_peak=col(tn, "peak", ok_n), none_energy=col(tn, "energy", ok_n),
        ams_rms=col(ta, "rms", ok_a), ams_peak=col(ta, "peak", ok_a),
        ams_energy=col(ta, "energy", ok_a), phi1=phi[:, 0], phi2=phi[:, 1],
        angle_difference=np.abs(np.vectorize(
            lambda d: angles.wrap(d, period) if np.isfinite(d) else np.nan)(phi[:, 1]
                                                                            - phi[:, 0])),
        amplitude=col(ta, "amplitude", ok_a), phase=col(ta, "phase", ok_a),
        peak_spring=peak_spring, rms_reduction=reduction("rms"),
        peak_reduction=reduction("peak"), energy_reduction=reduction("energy"),
        guard_gain=np.maximum(np.asarray(tn.guard_gain, float), np.asarray(ta.guard_gain,
                                                                            float)),
        solves=int(none.solved + ams.solved + none.guard_solves + ams.guard_solves), **traj)


def _pair(configs: list[OcpConfig], recompute: bool, progress: bool
          ) -> tuple[sweep.Sweep, sweep.Sweep]:
    none = [c.without_spring() for c in configs]

    def run(points: list[OcpConfig]) -> sweep.Sweep:
        return sweep.run(points, jobs=JOBS, guard=True, root=SWEEP_ROOT, recompute=recompute,
                         progress=progress)

    return run(none), run(configs)


def rpm_sweep(recompute: bool = False, progress: bool = False) -> OperatingSweep:
    """Figures 7 and 8: 300-600 RPM at theta_init = 3.3 rad, no spring vs adaptive."""
    def compute() -> OperatingSweep:
        configs = [base_config(rpm) for rpm in RPMS]
        return _summarise(np.array(RPMS), *_pair(configs, recompute, progress), True)

    return cache.get_or_compute("adaptive_rpm", compute,
                                {"config": base_config(), "rpm": RPMS}, OperatingSweep,
                                recompute=recompute)


def theta_sweep(recompute: bool = False, progress: bool = False) -> OperatingSweep:
    """Figure 9: theta_init over [0, 2 pi) (64 points) at 600 RPM, no spring vs adaptive."""
    def compute() -> OperatingSweep:
        configs = [base_config(600.0, th) for th in THETAS]
        return _summarise(np.array(THETAS), *_pair(configs, recompute, progress), False)

    return cache.get_or_compute("adaptive_theta", compute,
                                {"config": base_config(), "theta_init": THETAS},
                                OperatingSweep, recompute=recompute)


def envelope_sizing(recompute: bool = False, progress: bool = False,
                    method: str = "ladder") -> envelope.EnvelopeSizing:
    """The unit amplitude sized for 400-600 RPM x 8 theta_init (equal weights), each
    point up the ladder of amplitudes or, with ``method="multistart"`` (the check of
    the ladder), by a cold multistart at every amplitude (see
    :func:`ams.adaptive.envelope.climb`)."""
    def compute() -> envelope.EnvelopeSizing:
        points = [base_config(r, t) for t in ENVELOPE_THETAS for r in ENVELOPE_RPMS]
        return envelope.size_amplitude(points, ENVELOPE_AMPLITUDES, jobs=JOBS,
                                       root=SWEEP_ROOT, recompute=recompute,
                                       progress=progress, method=method)

    return cache.get_or_compute(
        "adaptive_envelope" if method == "ladder" else f"adaptive_envelope_{method}",
        compute,
        {"config": base_config(), "rpm": ENVELOPE_RPMS, "theta_init": ENVELOPE_THETAS,
         "amplitudes": ENVELOPE_AMPLITUDES, "method": method}, envelope.EnvelopeSizing,
        recompute=recompute)


def ladder_gap() -> tuple[float, float]:
    """The largest and the smallest relative difference (%) of the envelope's RMS values
    up the ladder against those of a cold multistart at every amplitude (positive: the
    ladder is worse)."""
    gap = 100 * (envelope_sizing().rms / envelope_sizing(method="multistart").rms - 1)
    return float(np.nanmax(gap)), float(np.nanmin(gap))


def branch_jumps(result: OperatingSweep, threshold: float = 0.3) -> list[int]:
    """Indices k where the resultant phase jumps by more than ``threshold`` rad
    (wrapped to one period) between points k and k + 1 (cyclic for the theta_init
    sweep): where the optimum changes branch."""
    n = 2
    d = np.array([angles.wrap(b - a, 2 * np.pi / n)
                  for a, b in zip(result.phase, np.roll(result.phase, -1), strict=True)])
    return [int(k) for k in np.flatnonzero(np.abs(d) > threshold)]


def paper_statements() -> dict[str, float]:
    """Sec. 3.4's statements, as numbers: at 400 and 600 RPM the adaptive optimum's
    RMS against the individually optimised sine spring's (relative difference, %),
    the resultant amplitude (N m) and phase (rad) differences; the largest increase of
    the unit-angle difference with speed (rad; <= 0 means it grows as the speed drops);
    the largest decrease of the energy reduction with speed (pp; <= 0 means it grows
    with speed)."""
    r = rpm_sweep()
    out: dict[str, float] = {}
    _, sine600 = fixed_spring.table3()
    _, sine400, _ = fixed_spring.rpm400()
    for rpm, sine in ((600.0, sine600), (400.0, sine400)):
        k = int(np.flatnonzero(r.x == rpm)[0])
        tag = f"{int(rpm)}"
        out[f"rms_vs_sine_{tag}"] = 100 * (r.ams_rms[k] - sine.rms) / sine.rms
        out[f"amplitude_vs_sine_{tag}"] = r.amplitude[k] - sine.amplitude
        out[f"phase_vs_sine_{tag}"] = angles.wrap(r.phase[k] - sine.phase, np.pi)
    out["angle_difference_rise_with_speed"] = float(np.max(np.diff(r.angle_difference)))
    out["energy_reduction_drop_with_speed"] = float(np.max(-np.diff(r.energy_reduction)))
    return out


def scorecard_values(recompute: bool = False) -> dict[str, float]:
    """Our values for the ``adaptive.*`` and ``envelope.*`` rows."""
    th = theta_sweep(recompute)
    th_limit = base_config().torque_limit
    st = paper_statements()
    env = envelope_sizing(recompute)
    at10 = int(np.argmin(np.abs(env.amplitudes - UNIT_AMPLITUDE)))
    return {
        "adaptive.rms_reduction_min": float(np.nanmin(th.rms_reduction)),
        "adaptive.rms_reduction_max": float(np.nanmax(th.rms_reduction)),
        "adaptive.energy_reduction_min": float(np.nanmin(th.energy_reduction)),
        "adaptive.energy_reduction_max": float(np.nanmax(th.energy_reduction)),
        "adaptive.max_reduction_max": float(np.nanmax(th.peak_reduction)),
        "adaptive.peak_spring_torque_min": float(np.nanmin(th.peak_spring)),
        "adaptive.peak_spring_torque_max": float(np.nanmax(th.peak_spring)),
        "adaptive.points_at_torque_limit": float(np.sum(
            (th.none_peak > AT_LIMIT * th_limit) & (th.ams_peak > AT_LIMIT * th_limit))),
        "adaptive.rms_vs_sine_600": abs(st["rms_vs_sine_600"]),
        "adaptive.rms_vs_sine_400": abs(st["rms_vs_sine_400"]),
        "adaptive.angle_difference_rise_with_speed": st["angle_difference_rise_with_speed"],
        "adaptive.energy_reduction_drop_with_speed": st["energy_reduction_drop_with_speed"],
        "adaptive.guard_gain_max": 100 * float(max(np.nanmax(th.guard_gain),
                                                   np.nanmax(rpm_sweep().guard_gain))),
        "envelope.knee_amplitude": envelope.knee(env),
        "envelope.mean_rms_ratio_at_10": float(env.mean_rms[at10]
                                               / np.sum(env.weights * env.rms_none)),
        "envelope.all_better_at_10": float(env.all_better[at10]),
        "envelope.ladder_vs_multistart": ladder_gap()[0],
    }


def reproduce() -> None:
    """Recompute the chapter's results (sweeps, guard passes, envelope) from scratch."""
    rpm_sweep(recompute=True, progress=True)
    theta_sweep(recompute=True, progress=True)
    envelope_sizing(recompute=True, progress=True)
    envelope_sizing(recompute=True, progress=True, method="multistart")
