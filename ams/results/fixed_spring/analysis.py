"""What the fixed-spring chapter shows, computed from the cached results of
:mod:`ams.results.fixed_spring`: the fit of every speed-bound reading to Table 3, the
argument for the default, Table 3's rows, the multistart and re-simulation tables, the
phase in the compared convention, 400 RPM, the sensitivity discussion and the
absolute-energy analysis. The chapter only formats these numbers.

Sensitivity cases are addressed by case id (:data:`CASE_IDS`), not by their labels.
Torques in N m, energies in J, reductions in %, gaps in percentage points or %, angles in
rad, times in s. This module fills no scorecard row (those are filled by
:mod:`ams.results.fixed_spring`).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from ... import ocp
from ...core import metrics
from ...core.params import default_setup
from ...ocp import OcpConfig, OcpResult, SpeedBounds
from ...ocp.bounds import speed_bounds
from ...repro.scorecard import paper_value, references, status
from ...springs.kinds import SineSpring, SpringKind
from .. import fixed_spring as fs
from . import CaseSummary

#: Case ids of :func:`ams.results.fixed_spring.sensitivity_cases`, in its order.
CASE_IDS = (
    "default",
    "bounds.period_tube", "bounds.angle_zero", "bounds.angle_tube",
    "angle.angle_zero", "angle.angle_tube", "angle.period_zero", "angle.period_tube",
    "geometry.direction", "geometry.from_o4", "geometry.theta_pi", "geometry.branch",
    "geometry.mirror",
    "alpha.0", "alpha.1e-8", "alpha.1e-6", "alpha.1e-5",
    "reading.2A/n", "reading.2nA",
    "horizon.3150", "horizon.3000", "horizon.3300",
    "hypothesis.load_damping", "hypothesis.crank_damping",
)
DEFAULT = "default"
#: The Table 3 rows of the scorecard, in the paper's order.
TABLE3_ROWS = ("table3.rms_no_spring", "table3.rms_spring", "table3.rms_reduction",
               "table3.max_no_spring", "table3.max_spring", "table3.max_reduction",
               "table3.energy_no_spring", "table3.energy_spring", "table3.energy_reduction",
               "table3.amplitude")
P = paper_value


def cases(recompute: bool = False) -> dict[str, CaseSummary]:
    """The sensitivity table by case id (cached summaries)."""
    summaries = fs.sensitivity(recompute=recompute)
    if len(summaries) != len(CASE_IDS):
        raise ValueError(f"CASE_IDS has {len(CASE_IDS)} ids for {len(summaries)} cases")
    return dict(zip(CASE_IDS, summaries, strict=True))


def _sine(spring: SpringKind) -> SineSpring:
    """``spring``, checked to be the sine spring every sensitivity case varies."""
    if not isinstance(spring, SineSpring):
        raise TypeError(f"the sensitivity cases have a sine spring, not {spring!r}")
    return spring


def case_phase(case_id: str) -> float:
    """Phase of a sensitivity case in the convention compared with the paper (rad):
    ``phi_e = -n phi`` (see :func:`ams.results.fixed_spring.paper_phase`)."""
    config = fs.sensitivity_cases()[CASE_IDS.index(case_id)][2]
    return -_sine(config.spring).order * cases()[case_id].phase


def cycle_time(config: OcpConfig) -> float:
    """Time (s) of the nominal drive cycle: two constant-acceleration ramps over the
    ramp angle and the rest of the revolutions at the mean speed."""
    return (2 * np.pi * config.revolutions + 2 * config.bounds.ramp_angle) / config.mean_speed


def time_bounds_curves() -> dict[tuple[str, str], tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """The four time-basis speed-bound readings at 600 RPM: (ramp, lower) -> time (s),
    lower and upper bound (rad/s)."""
    cfg = ocp.config_from_dict(fs.table3()[1].config)
    out = {}
    for ramp, lower in (("period", "zero"), ("period", "tube"), ("angle", "zero"),
                        ("angle", "tube")):
        c = dataclasses.replace(cfg, bounds=SpeedBounds(ramp, lower))
        lb, ub = speed_bounds(c)
        out[ramp, lower] = (np.arange(c.n + 1) * c.sample_time, lb, ub)
    return out


def angle_bounds_curves(theta: np.ndarray) -> dict[tuple[str, str], tuple[np.ndarray,
                                                                          np.ndarray]]:
    """The crank-angle speed-bound readings at crank angles ``theta`` (rad): (ramp,
    lower) -> lower and upper bound (rad/s)."""
    return {key: speed_bounds(ocp.config_from_dict(pair[1].config), theta)
            for key, pair in fs.angle_bounds_pairs().items()}


@dataclass(frozen=True)
class Table3Fit:
    """Fit of one case to Table 3: rows within the scorecard's tolerance (of ``n_rows``),
    largest reduction gap (points), amplitude gap (%), largest gap of the four torques (%),
    largest relative gap of the two peak torques (-)."""

    n_ok: int
    n_rows: int
    reduction_gap: float
    amplitude_gap: float
    torque_gap: float
    peak_gap: float


def table3_fit(c: CaseSummary) -> Table3Fit:
    """How well one case reproduces Table 3 (see :class:`Table3Fit`)."""
    refs = {r.id: r for r in references()}
    ours = dict(zip(TABLE3_ROWS, (c.rms_none, c.rms_spring, c.rms_reduction, c.peak_none,
                                  c.peak_spring, c.peak_reduction, c.energy_none,
                                  c.energy_spring, c.energy_reduction, c.amplitude),
                    strict=True))
    return Table3Fit(
        n_ok=sum(status(refs[k], v) == "ok" for k, v in ours.items()),
        n_rows=len(TABLE3_ROWS),
        reduction_gap=max(abs(ours[k] - P(k)) for k in TABLE3_ROWS if k.endswith("reduction")),
        amplitude_gap=100 * abs(ours["table3.amplitude"] / P("table3.amplitude") - 1),
        torque_gap=max(100 * abs(ours[k] / P(k) - 1) for k in TABLE3_ROWS
                       if k.startswith(("table3.rms_", "table3.max_"))
                       and not k.endswith("reduction")),
        peak_gap=max(abs(c.peak_none / P("table3.max_no_spring") - 1),
                     abs(c.peak_spring / P("table3.max_spring") - 1)))


def bounds_fit() -> dict[str, tuple[CaseSummary, Table3Fit]]:
    """The default and every speed-bound reading, by case id, with its Table 3 fit."""
    return {cid: (c, table3_fit(c)) for cid, c in cases().items()
            if cid == DEFAULT or cid.startswith(("bounds.", "angle."))}


def reproduces(c: CaseSummary) -> bool:
    """All three Table 3 reductions within the scorecard's tolerance."""
    refs = {r.id: r for r in references()}
    return all(status(refs[f"table3.{k}_reduction"], getattr(c, f"{m}_reduction")) == "ok"
               for k, m in (("rms", "rms"), ("max", "peak"), ("energy", "energy")))


def bounds_discussion() -> dict:
    """The numbers of the argument for the default speed bounds: cycle times (s) of the
    'period' and 'angle' ramps, the horizon N T_s (s), the default's and the literal
    crank-angle reading's fits, and the best crank-angle reading (by rows within
    tolerance, then smallest reduction gap)."""
    cfg = ocp.config_from_dict(fs.table3()[1].config)
    fits = bounds_fit()
    best = max((cid for cid in fits if cid.startswith("angle.")),
               key=lambda cid: (fits[cid][1].n_ok, -fits[cid][1].reduction_gap))
    return {
        "n": cfg.n, "horizon": cfg.n * cfg.sample_time, "cycle_period": cycle_time(cfg),
        "cycle_angle": cycle_time(dataclasses.replace(
            cfg, bounds=SpeedBounds("angle", "zero"))),
        "default": fits[DEFAULT], "literal": fits["angle.angle_zero"],
        "best_id": best, "best": fits[best],
        "better_torque": fits[best][1].torque_gap < fits[DEFAULT][1].torque_gap,
        "closer_peaks": fits[best][1].peak_gap < fits[DEFAULT][1].peak_gap,
    }


def table3_rows() -> list[tuple]:
    """Table 3 beside ours: (quantity, paper and ours without spring, paper and ours
    with spring, paper and our reduction, unit, decimals)."""
    none, spring = fs.table3()
    out = []
    for label, key, a, b, unit in (("RMS T_motor", "table3.rms", none.rms, spring.rms, "N m"),
                                   ("Max. T_motor", "table3.max", none.peak, spring.peak, "N m"),
                                   ("Energy (Eq. 9)", "table3.energy", none.energy,
                                    spring.energy, "J")):
        out.append((label, P(key + "_no_spring"), a, P(key + "_spring"), b,
                    P(key + "_reduction"), metrics.reduction(a, b), unit))
    return out


def spring_summary() -> dict[str, float]:
    """The optimised 600-RPM spring: amplitude (N m), compared phase (rad), Eq. 6 inertia
    (kg m^2), the largest reduction gap to Table 3 (points) and the amplitude gap (%)."""
    none, spring = fs.table3()
    gap = max(abs(red - P(f"table3.{k}_reduction")) for red, k in (
        (metrics.reduction(none.rms, spring.rms), "rms"),
        (metrics.reduction(none.peak, spring.peak), "max"),
        (metrics.reduction(none.energy, spring.energy), "energy")))
    return {"amplitude": spring.amplitude, "phase": fs.paper_phase(spring),
            "inertia": spring.spring_inertia, "reduction_gap": gap,
            "amplitude_gap": 100 * abs(spring.amplitude / P("table3.amplitude") - 1)}


def multistart_summary(result: OcpResult) -> dict[str, int]:
    """How many of the multistart's starts reach the best cost (to 1e-6 relative)."""
    costs = np.array([s["cost"] for s in result.starts if s["success"]])
    return {"best": int(np.sum(costs <= costs.min() * (1 + 1e-6))),
            "starts": len(result.starts)}


def resimulation_rows() -> tuple[list[tuple[str, float, float, float, float]], dict]:
    """Re-simulation of every solved case: (label, torque defect, open-loop speed
    deviation, open-loop bound violation / mean speed, energy balance error), all
    fractions (-); and the largest values over all cases and over the angle-basis ones."""
    none600, spring600 = fs.table3()
    none400, spring400, fixed400 = fs.rpm400()
    cases_ = [("600 RPM, no spring", none600), ("600 RPM, spring", spring600),
              ("400 RPM, no spring", none400), ("400 RPM, spring", spring400),
              ("400 RPM, 600-RPM spring", fixed400)]
    for (ramp, lower), (r0, r1) in fs.angle_bounds_pairs().items():
        cases_ += [(f"600 RPM, bounds in crank angle {ramp}/{lower}, no spring", r0),
                   (f"600 RPM, bounds in crank angle {ramp}/{lower}, spring", r1)]
    rows, angle = [], []
    for label, r in cases_:
        sim = fs.resimulation(r)
        rows.append((label, sim.torque_defect, sim.max_speed_deviation,
                     sim.max_bound_violation / ocp.config_from_dict(r.config).mean_speed,
                     sim.energy_balance_error))
        if "crank angle" in label:
            angle.append(sim.max_bound_violation)
    mean600 = ocp.config_from_dict(spring600.config).mean_speed
    return rows, {"torque_defect": max(r[1] for r in rows),
                  "energy_balance": max(r[4] for r in rows),
                  "angle_violation": max(angle) / mean600}


def phase_summary() -> dict[str, float]:
    """The compared phase at 600 and 400 RPM (rad), its gaps to the paper's (rad) and
    the gaps as crank angle (degrees) for the spring order n."""
    _, s6 = fs.table3()
    _, s4, _ = fs.rpm400()
    n = s6.config["spring"]["order"]
    p6, p4 = fs.paper_phase(s6), fs.paper_phase(s4)
    g6, g4 = p6 - P("table3.phase"), p4 - P("rpm400.phase")
    return {"phase600": p6, "phase400": p4, "gap600": g6, "gap400": g4,
            "gap600_deg": float(np.degrees(g6) / n), "gap400_deg": float(np.degrees(g4) / n)}


def rpm400_rows() -> list[tuple[str, object, float]]:
    """Sec. 3.4 beside ours: (quantity, paper, ours), in N m, rad and %."""
    none, spring, fixed = fs.rpm400()
    return [
        ("A (N m)", P("rpm400.amplitude"), spring.amplitude),
        ("φ_e compared (rad)", P("rpm400.phase"), fs.paper_phase(spring)),
        ("RMS reduction (%)", P("rpm400.rms_reduction"), metrics.reduction(none.rms, spring.rms)),
        ("max reduction (%)", P("rpm400.max_reduction"),
         metrics.reduction(none.peak, spring.peak)),
        ("RMS increase with the 600-RPM spring (%)", "≥ 100",
         metrics.increase(none.rms, fixed.rms)),
    ]


def sensitivity_discussion() -> dict:
    """The numbers of the sensitivity discussion (see the chapter): ranges over each group
    of readings, the mirror check, the alpha and E_magnet spreads, the horizon ranges."""
    by = cases()
    d = by[DEFAULT]
    group = {g: [c for cid, c in by.items() if cid.startswith(g)]
             for g in ("bounds.", "angle.", "geometry.", "alpha.", "reading.", "horizon.")}
    small_alpha = [by[k] for k in ("alpha.0", "alpha.1e-8", "alpha.1e-6")]
    angle_half = [by["angle.angle_zero"], by["angle.angle_tube"]]
    angle_quarter = [by["angle.period_zero"], by["angle.period_tube"]]
    miss = [abs(c.peak_reduction - P("table3.max_reduction")) for c in group["bounds."]]
    repro = [cid for cid in by if (cid == DEFAULT or cid.startswith(("bounds.", "angle.")))
             and reproduces(by[cid])]
    span = {g: {f"{k}_{m}": f(getattr(c, f"{k}_reduction") for c in cs)
                for k in ("rms", "peak") for m, f in (("min", min), ("max", max))}
            for g, cs in group.items()}
    return {
        "n_time": len(group["bounds."]), "n_angle": len(group["angle."]),
        "miss_min": min(miss), "miss_max": max(miss),
        "default_miss": abs(d.peak_reduction - P("table3.max_reduction")),
        "angle": by["bounds.angle_zero"], "tube": by["bounds.period_tube"], "span": span,
        "a_half": (min(c.amplitude for c in angle_half), max(c.amplitude for c in angle_half)),
        "a_quarter": (min(c.amplitude for c in angle_quarter),
                      max(c.amplitude for c in angle_quarter)),
        "only_default": repro == [DEFAULT], "reproducing": repro,
        "mirror_gap": abs(by["geometry.mirror"].rms_spring - d.rms_spring),
        "alpha_rms_spread": float(np.ptp([c.rms_reduction for c in small_alpha + [d]])),
        "alpha_peak_spread": float(np.ptp([c.peak_reduction for c in small_alpha + [d]])),
        "alpha": fs.main_config().alpha,
        "reading_a_gap": max(abs(c.amplitude / d.amplitude - 1) for c in group["reading."]) * 100,
        "reading": _sine(fs.main_config().spring).energy_reading,
        "n400": fs.main_config(fs.RPM_LOW).n,
    }


def label(case_id: str) -> str:
    """The label of a sensitivity case (for tables)."""
    return cases()[case_id].label


def energy_discussion() -> dict:
    """The absolute-energy analysis: our energies below the paper's (%), the electrical
    terms implied by the paper's RMS torques (J), the paper's mechanical terms (J), ours,
    and the damping hypotheses (cases)."""
    none, spring = fs.table3()
    cfg = ocp.config_from_dict(spring.config)
    s = default_setup()
    implied = [metrics.energy(np.full(cfg.n, P(f"table3.rms_{k}")), np.zeros(cfg.n + 1),
                              cfg.sample_time, s.motor.resistance,
                              s.motor.torque_constant).electrical
               for k in ("no_spring", "spring")]
    by = cases()
    load2, d = by["hypothesis.load_damping"], by[DEFAULT]
    return {
        "below_none": 100 * (1 - none.energy / P("table3.energy_no_spring")),
        "below_spring": 100 * (1 - spring.energy / P("table3.energy_spring")),
        "implied": implied,
        "paper_mech": [P("table3.energy_no_spring") - implied[0],
                       P("table3.energy_spring") - implied[1]],
        "none": none, "spring": spring, "load2": load2, "crank2": by["hypothesis.crank_damping"],
        "load2_torque_change": max(abs(load2.rms_none - d.rms_none),
                                   abs(load2.rms_spring - d.rms_spring),
                                   abs(load2.peak_none - d.peak_none),
                                   abs(load2.peak_spring - d.peak_spring)),
    }


def differences() -> dict[str, float]:
    """Where we differ from Sec. 3.3-3.4, in short: torque gaps (%), largest reduction
    gap (points), amplitude gaps (%), energy gap (%), 400-RPM reduction gaps (points)."""
    ours = fs.scorecard_values()
    torque = [100 * abs(ours[k] / P(k) - 1) for k in (
        "table3.rms_no_spring", "table3.rms_spring", "table3.max_no_spring",
        "table3.max_spring")]
    ph = phase_summary()
    return {
        "torque_min": min(torque), "torque_max": max(torque),
        "reduction_max": max(abs(ours[k] - P(k)) for k in (
            "table3.rms_reduction", "table3.max_reduction", "table3.energy_reduction")),
        "amplitude600": 100 * abs(ours["table3.amplitude"] / P("table3.amplitude") - 1),
        "energy": 100 * (1 - ours["table3.energy_no_spring"] / P("table3.energy_no_spring")),
        "phase600": abs(ph["gap600"]), "phase400": abs(ph["gap400"]),
        "amplitude400": 100 * abs(ours["rpm400.amplitude"] / P("rpm400.amplitude") - 1),
        "max400": ours["rpm400.max_reduction"] - P("rpm400.max_reduction"),
        "rms400": ours["rpm400.rms_reduction"] - P("rpm400.rms_reduction"),
        "increase400": ours["rpm400.rms_increase_600_spring"],
    }


def scorecard_values(recompute: bool = False) -> dict[str, float]:
    """No rows: the fixed-spring rows are filled by :mod:`ams.results.fixed_spring`."""
    return {}


def reproduce() -> None:
    """Nothing to recompute: everything here reads :mod:`ams.results.fixed_spring`."""
