"""Results of the experimental-validation chapter (Sec. 5, Table 5, Figures 13-16)
on the simulated rig, the sensitivity to each mismatch, and the pre-set energy and
break-even of Sec. 5.3 (iterative learning control: :mod:`ams.results.rig.ilc`).

Every result is cached (``ams.repro.cache``) keyed by its inputs and the source of the
modules it depends on; the book and the scorecard read them through these functions.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from tqdm import tqdm

from ... import ocp
from ...core import metrics, stagewise
from ...core.params import default_setup
from ...drivetrain import linkage, sim
from ...drivetrain import model as drivetrain
from ...ocp import OcpConfig, OcpResult
from ...repro import cache
from ...rig import controller, cycle, encoder, experiment, model_link, plant, preset, run
from ...rig.controller import design_gains
from ...rig.experiment import CASES, EXPERIMENT_RPMS
from ...rig.plant import ALL_MISMATCHES, MISMATCH_NAMES, NO_MISMATCHES, Mismatches
from ...rig.run import DEFAULT_BANDWIDTH, NOMINAL_INERTIA, RigSettings
from ...springs import kinds as springs

#: The OCPs are keyed by their full settings (``OcpConfig``) and the model's code.
OCP_CODE = (ocp, drivetrain, linkage, springs, metrics, stagewise)
RIG_CODE = (*OCP_CODE, model_link, sim, plant, encoder, controller, cycle, run, experiment)
#: The modules every rig result depends on (for other results modules' cache keys).
CODE = RIG_CODE
#: The speeds of Figures 15 and 16.
TRACE_RPMS = (400.0, 550.0)
N_JOBS = 2


def ocp_pair(rpm: float, recompute: bool = False) -> tuple[OcpResult, OcpResult]:
    """The experiment's two OCPs at ``rpm``: minimal spring (case 2) and co-design of
    the spring angles (case 4), cached."""
    s = default_setup()
    out = []
    for cfg in (model_link.experiment_ocp_config(rpm, model_link.MINIMAL_SETTING),
                model_link.experiment_ocp_config(rpm)):
        def solve(c: OcpConfig = cfg) -> OcpResult:
            return ocp.solve(c, s, n_jobs=N_JOBS)

        out.append(cache.get_or_compute(
            "rig_ocp", solve, {"config": cfg, "setup": s},
            OcpResult, code=OCP_CODE, recompute=recompute))
    return out[0], out[1]


@dataclass
class ExperimentStudy:
    """The four cases (rows, in the order of ``CASES``) at the speeds ``rpm``
    (columns): measured RMS and peak torque (N m), Eq. 9 energy and its terms (J),
    share of samples outside the speed bounds and the largest excursion (rad/s),
    share of samples at the torque limit; the OCP + AMS angles (6, 2) in rad; the
    OCP predictions (rows: minimal spring, co-design) and the largest energy-balance
    error of the runs (fraction of the work)."""

    rpm: np.ndarray
    rms: np.ndarray
    peak: np.ndarray
    energy: np.ndarray
    energy_mechanical: np.ndarray
    energy_electrical: np.ndarray
    violation_share: np.ndarray
    violation_max: np.ndarray
    saturation: np.ndarray
    phases: np.ndarray
    ocp_rms: np.ndarray
    ocp_peak: np.ndarray
    ocp_energy: np.ndarray
    duration: np.ndarray
    balance_error: float
    mismatches: dict


def rig_settings(mismatches: Mismatches = ALL_MISMATCHES,
                 bandwidth: float = DEFAULT_BANDWIDTH) -> RigSettings:
    """The rig with ``mismatches`` and a speed loop of ``bandwidth`` Hz."""
    return RigSettings(mismatches=mismatches, gains=design_gains(bandwidth, NOMINAL_INERTIA))


def _compute_study(settings: RigSettings, progress: bool) -> ExperimentStudy:
    mismatches = settings.mismatches
    shape = (len(CASES), len(EXPERIMENT_RPMS))
    arrays = {k: np.zeros(shape) for k in ("rms", "peak", "energy", "energy_mechanical",
                                           "energy_electrical", "violation_share",
                                           "violation_max", "saturation")}
    phases = np.zeros((len(EXPERIMENT_RPMS), 2))
    pred = {k: np.zeros((2, len(EXPERIMENT_RPMS))) for k in ("rms", "peak", "energy")}
    duration = np.zeros(len(EXPERIMENT_RPMS))
    balance = 0.0
    items = [(j, i) for j in range(len(EXPERIMENT_RPMS)) for i in range(len(CASES))]
    for j, i in tqdm(items, desc="rig cases", disable=not progress):
        minimal, ams = ocp_pair(EXPERIMENT_RPMS[j])
        r, inputs = experiment.run_case(CASES[i], minimal, ams, settings)
        for k in ("rms", "peak", "energy", "energy_mechanical", "energy_electrical"):
            arrays[k][i, j] = getattr(r, k)
        share, worst = experiment.speed_violation(r, inputs)
        arrays["violation_share"][i, j], arrays["violation_max"][i, j] = share, worst
        arrays["saturation"][i, j] = r.saturation_fraction
        balance = max(balance, r.balance_error)
        phases[j] = model_link.nearest_setting(ams.design)
        duration[j] = r.time[-1]
        for row, o in enumerate((minimal, ams)):
            pred["rms"][row, j], pred["peak"][row, j] = o.rms, o.peak
            pred["energy"][row, j] = o.energy
    return ExperimentStudy(rpm=np.array(EXPERIMENT_RPMS), **arrays, phases=phases,
                           ocp_rms=pred["rms"], ocp_peak=pred["peak"], ocp_energy=pred["energy"],
                           duration=duration, balance_error=balance,
                           mismatches=mismatches.as_dict())


def study(mismatches: Mismatches = ALL_MISMATCHES, bandwidth: float = DEFAULT_BANDWIDTH,
          recompute: bool = False, progress: bool = False) -> ExperimentStudy:
    """Table 5's four cases at 350-600 RPM on the rig with ``mismatches`` and a speed
    loop of ``bandwidth`` Hz (Figure 13)."""
    ocps = [ocp_pair(rpm) for rpm in EXPERIMENT_RPMS]
    settings = rig_settings(mismatches, bandwidth)
    return cache.get_or_compute(
        "rig_study", lambda: _compute_study(settings, progress),
        {"settings": settings, "ocp_costs": [[o.cost for o in pair] for pair in ocps]},
        ExperimentStudy, code=RIG_CODE, recompute=recompute)


def ranges(s: ExperimentStudy) -> dict[str, tuple[float, float]]:
    """Min and max over the speeds of the OCP + AMS reductions (%) vs the benchmark
    and vs the OCP case: keys ``"<vs>.<metric>"`` with vs in (benchmark, ocp) and
    metric in (rms, peak, energy) (Figure 14)."""
    out = {}
    for vs, row in (("benchmark", 0), ("ocp", 1)):
        for metric in ("rms", "peak", "energy"):
            red = experiment.reductions(getattr(s, metric)[row], getattr(s, metric)[3])
            out[f"{vs}.{metric}"] = (float(np.min(red)), float(np.max(red)))
    return out


def case_reductions(s: ExperimentStudy, baseline: str) -> dict[str, np.ndarray]:
    """Reductions (%) of every case against the case ``baseline`` ("benchmark" or
    "OCP") in RMS, peak and energy: arrays (4, speeds) (Figure 14)."""
    row = [c.name for c in CASES].index(baseline)
    return {m: np.array([experiment.reductions(getattr(s, m)[row], getattr(s, m)[i])
                         for i in range(len(CASES))]) for m in ("rms", "peak", "energy")}


def sensitivity_rows(table: SensitivityTable | None = None) -> list[list[str]]:
    """The sensitivity table as text rows: setting, then "min-max" (%) of each range
    and the benchmark's peak torque (N m)."""
    t = table if table is not None else sensitivity()
    return [[label] + [f"{lo:.0f}-{hi:.0f}" for lo, hi in t.ranges[i]]
            + [f"{t.benchmark_peak[i]:.1f}"] for i, label in enumerate(t.labels)]


@dataclass
class RigTrace:
    """One run of Figures 15-16: time (n+1,) s; reference, measured speed, bounds,
    measured torque, feed-forward (n,) in rad/s and N m; cumulative mechanical and
    electrical energy of Eq. 9 (n,) in J; true speed (n+1,)."""

    case: str
    rpm: float
    time: np.ndarray
    omega_ref: np.ndarray
    omega_meas: np.ndarray
    omega_true: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    torque: np.ndarray
    feedforward: np.ndarray
    energy_mechanical: np.ndarray
    energy_electrical: np.ndarray


def trace(case: str, rpm: float, mismatches: Mismatches = ALL_MISMATCHES,
          recompute: bool = False) -> RigTrace:
    """The measured signals of one case at one speed ``rpm`` (crank RPM), cached
    (Figures 15-16): time in s, torques in N m, speeds in rad/s, energies in J."""
    index = [c.name for c in CASES].index(case)

    def compute() -> RigTrace:
        minimal, ams = ocp_pair(rpm)
        settings = rig_settings(mismatches)
        r, inputs = experiment.run_case(CASES[index], minimal, ams, settings)
        s = default_setup()
        ts = settings.sample_time
        mech = np.cumsum(ts * r.torque * r.omega_meas)
        elec = np.cumsum(ts * s.motor.resistance / s.motor.torque_constant**2 * r.torque**2)
        f32 = np.float32
        return RigTrace(case, float(rpm), r.time.astype(f32), r.omega_ref.astype(f32),
                        r.omega_meas.astype(f32), r.omega_true.astype(f32),
                        inputs.lower[:-1].astype(f32), inputs.upper[:-1].astype(f32),
                        r.torque.astype(f32), r.feedforward.astype(f32), mech.astype(f32),
                        elec.astype(f32))

    return cache.get_or_compute("rig_trace", compute,
                                {"case": case, "rpm": rpm, "settings": rig_settings(mismatches)},
                                RigTrace, code=RIG_CODE, recompute=recompute)


# ----------------------------------------------------------------- sensitivity
@dataclass
class SensitivityTable:
    """The Figure 14 ranges for each mismatch setting: ``labels`` (k,), ``ranges``
    (k, 6, 2) in % -- rows of each setting in the order of :func:`ranges`' keys
    (``keys``), columns min and max over the speeds; ``saturation`` (k,) the
    benchmark's largest share of samples at the torque limit."""

    labels: list
    keys: list
    ranges: np.ndarray
    benchmark_peak: np.ndarray


#: Speed-loop bandwidths (Hz) of the sensitivity table, all mismatches on.
SENSITIVITY_BANDWIDTHS = (15.0, 20.0, 35.0)


def sensitivity_settings() -> list[tuple[str, Mismatches, float]]:
    """(label, mismatches, bandwidth in Hz) of the sensitivity table: no mismatch,
    each alone, all, all but one; and all with another speed-loop bandwidth."""
    bw = DEFAULT_BANDWIDTH
    out = [("none", NO_MISMATCHES, bw)]
    out += [(f"only {n}", NO_MISMATCHES.only(n), bw) for n in MISMATCH_NAMES]
    out += [("all", ALL_MISMATCHES, bw)]
    out += [(f"all but {n}", ALL_MISMATCHES.without(n), bw) for n in MISMATCH_NAMES]
    out += [(f"all, speed loop {b:g} Hz", ALL_MISMATCHES, b) for b in SENSITIVITY_BANDWIDTHS]
    return out


def sensitivity(recompute: bool = False, progress: bool = False) -> SensitivityTable:
    """The OCP + AMS reduction ranges (Figure 14) with each mismatch off / on."""
    labels, rows, peaks = [], [], []
    settings = sensitivity_settings()
    for label, m, bw in tqdm(settings, desc="mismatch sensitivity", disable=not progress):
        s = study(m, bw, recompute)
        r = ranges(s)
        labels.append(label)
        rows.append([r[k] for k in r])
        peaks.append(float(np.max(s.peak[0])))
    return SensitivityTable(labels, list(ranges(study(NO_MISMATCHES)).keys()), np.array(rows),
                            np.array(peaks))


@dataclass
class Reproduction:
    """The rig with every mismatch off against the OCP (rows: minimal spring, co-design;
    columns: speeds). Open loop (the OCP torque alone): RMS speed deviation (fraction
    of the mean speed) and relative energy difference of Eq. 9. Closed loop (the OCP
    case and OCP + AMS, PI on, an ideal encoder): relative differences of the measured
    RMS torque and of the Eq. 9 energy from the OCP's."""

    rpm: np.ndarray
    speed_rms: np.ndarray
    energy_error: np.ndarray
    closed_rms_error: np.ndarray
    closed_energy_error: np.ndarray


#: An ideal encoder for the closed-loop reproduction: 2^30 counts, speed filter just
#: below the Nyquist frequency of the 4 kHz loop (Hz).
IDEAL_CPR = 2**30
IDEAL_CUTOFF = 1900.0


def reproduction(recompute: bool = False) -> Reproduction:
    """Mismatches off reproduce the OCP trajectories (cached)."""
    settings = rig_settings(NO_MISMATCHES)
    ideal = replace(settings, cpr=IDEAL_CPR, cutoff=IDEAL_CUTOFF)

    def compute() -> Reproduction:
        rms = np.zeros((2, len(EXPERIMENT_RPMS)))
        err = np.zeros_like(rms)
        c_rms, c_energy = np.zeros_like(rms), np.zeros_like(rms)
        for j, rpm in enumerate(EXPERIMENT_RPMS):
            pair = ocp_pair(rpm)
            for row, o in enumerate(pair):
                closed, _ = experiment.run_case(CASES[1 + 2 * row], *pair, ideal)
                c_rms[row, j] = abs(closed.rms / o.rms - 1)
                c_energy[row, j] = abs(closed.energy / o.energy - 1)
                inputs = experiment.case_inputs(CASES[1 + 2 * row], *pair, settings)
                r = run.run_rig(inputs.reference, inputs.feedforward, inputs.design, settings,
                                feedback=False)
                w = np.interp(r.time, o.time, o.omega)
                mean = model_link.experiment_ocp_config(rpm).mean_speed
                rms[row, j] = np.sqrt(np.mean((r.omega_true - w) ** 2)) / mean
                s = default_setup()
                e = metrics.energy(r.feedforward, r.omega_true[:-1], settings.sample_time,
                                   s.motor.resistance, s.motor.torque_constant)
                err[row, j] = abs(e.total / o.energy - 1)
        return Reproduction(np.array(EXPERIMENT_RPMS), rms, err, c_rms, c_energy)

    return cache.get_or_compute("rig_reproduction", compute,
                                {"settings": settings, "ideal": ideal},
                                Reproduction, code=RIG_CODE, recompute=recompute)


# ------------------------------------------------------------------ Sec. 5.3
#: Target setting of the pre-setting manoeuvre: the OCP + AMS angles at this speed
#: (the speed of the paper's setting-time estimate).
PRESET_RPM = 500.0
PRESET_DURATIONS = (0.24, 0.48, 1.0)


def breakeven(s: ExperimentStudy | None = None) -> dict[str, float]:
    """Per-cycle energy saving of OCP + AMS over OCP on the rig (J) at the speeds
    where it is smallest and largest, the pre-set energy (J) and the break-even
    times (s, :func:`.breakeven_time`) with the cycle time there."""
    st = s if s is not None else study()
    saving = st.energy[1] - st.energy[3]
    e = preset.preset_energy()
    lo, hi = int(np.argmin(saving)), int(np.argmax(saving))
    return {"preset_energy": e, "saving_low": float(saving[lo]), "saving_high": float(saving[hi]),
            "rpm_low": float(st.rpm[lo]), "rpm_high": float(st.rpm[hi]),
            "breakeven_low": preset.breakeven_time(e, saving[lo], st.duration[lo]),
            "breakeven_high": preset.breakeven_time(e, saving[hi], st.duration[hi])}


def preset_manoeuvre(duration: float, recompute: bool = False) -> preset.PresetResult:
    """The simulated pre-setting manoeuvre from the minimal setting to the OCP + AMS
    angles at 500 RPM, of total ``duration`` s (cached)."""
    _, ams = ocp_pair(PRESET_RPM)
    target = model_link.nearest_setting(ams.design)
    settings = preset.PresetManoeuvre(duration=duration)
    return cache.get_or_compute(
        "rig_preset", lambda: preset.simulate_preset(model_link.MINIMAL_SETTING, target, settings),
        {"target": target, "settings": settings}, preset.PresetResult,
        code=(*RIG_CODE, preset), recompute=recompute)


# ------------------------------------------------------------------ scorecard
def scorecard_values(recompute: bool = False) -> dict[str, float]:
    """Our values for the experiment, rig and pre-set rows (from cached results)."""
    s = study(recompute=recompute)
    r = ranges(s)
    out = {}
    names = {"rms": "rms_reduction", "peak": "max_reduction", "energy": "energy_reduction"}
    for vs in ("benchmark", "ocp"):
        for metric, row in names.items():
            lo, hi = r[f"{vs}.{metric}"]
            out[f"experiment.vs_{vs}.{row}_min"] = lo
            out[f"experiment.vs_{vs}.{row}_max"] = hi
    out["experiment.benchmark_peak_torque"] = float(np.max(s.peak[0]))
    b = breakeven(s)
    out["experiment.energy_saving_low"] = b["saving_low"]
    out["experiment.energy_saving_high"] = b["saving_high"]
    out["preset.breakeven_low"] = b["breakeven_low"]
    out["preset.breakeven_high"] = b["breakeven_high"]
    settings = RigSettings()
    out["rig.control_rate"] = settings.rate
    out["rig.encoder_cpr"] = float(settings.cpr)
    out["rig.torque_limit"] = settings.torque_limit
    out["rig.revolutions"] = model_link.EXPERIMENT_REVOLUTIONS
    cfg = model_link.experiment_ocp_config(400.0)
    out["rig.ramp_fraction"] = cfg.bounds.ramp_angle / (2 * np.pi)
    out["rig.energy_balance_error"] = s.balance_error
    rep = reproduction(recompute)
    out["rig.ocp_reproduction_speed_rms"] = float(np.max(rep.speed_rms))
    out["rig.ocp_reproduction_energy"] = float(np.max(rep.energy_error))
    out["rig.closed_loop_reproduction_rms"] = float(np.max(rep.closed_rms_error))
    out["rig.closed_loop_reproduction_energy"] = float(np.max(rep.closed_energy_error))
    return out


def reproduce() -> None:
    """Recompute every cached result of this chapter."""
    for rpm in tqdm(EXPERIMENT_RPMS, desc="rig OCPs"):
        ocp_pair(rpm, recompute=True)
    study(recompute=True, progress=True)
    for _, m, bw in tqdm(sensitivity_settings(), desc="mismatch sensitivity"):
        study(m, bw, recompute=True)
    reproduction(recompute=True)
    for rpm in TRACE_RPMS:
        for c in CASES:
            trace(c.name, rpm, recompute=True)
    for d in PRESET_DURATIONS:
        preset_manoeuvre(d, recompute=True)
