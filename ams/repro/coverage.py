# ruff: noqa: E501  (one entry per line, so that flipping a status is a one-line change)
"""What of the paper the book regenerates: every table, figure and quantitative
statement of Mrak et al. (2023), and every result beyond it -> the chapter that
regenerates it -> the scorecard rows that check it -> its status.

One line per entry in ``COVERAGE``; the opening page renders it. An entry's declared
status is the best it can have; :func:`status` lowers ``reproduced`` to ``partly`` as
soon as one of its scorecard rows is ``off``, so the opening page cannot call an item
reproduced that the scorecard contradicts. Counts (:func:`counts`) are over the paper's
own items; the items in brackets go beyond the paper (:func:`extras`). The paper's
numbers are never written here: they are read from ``data/paper_values.toml`` through
the rows. An entry links to its chapter only when its status is not ``"not yet"``.
"""

from __future__ import annotations

import fnmatch
import importlib
import pkgutil
import re
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from .scorecard import Row as RowLike

#: The allowed statuses.
STATUSES = ("reproduced", "partly", "not yet", "not applicable")

#: Chapter document -> short title (for chapters that exist and chapters still to come).
CHAPTER_TITLES = {
    "springs": "Magnetic springs",
    "fourier": "Shaping a spring",
    "drivetrain": "Four-bar drivetrain",
    "fixed_spring": "Co-design, fixed spring",
    "fem": "FE solver",
    "adaptive_spring": "Adaptive spring across conditions",
    "component_design": "Component design",
    "rig": "Simulated test rig",
    "convex": "Convex sizing",
    "your_machine": "Your machine",
    "scorecard": "Scorecard",
}

#: The stages of the toolchain (the opening page's diagram): key -> the chapters in it.
STAGES = {
    "springs": ("springs", "fourier"),
    "ocp": ("drivetrain", "fixed_spring", "adaptive_spring", "convex"),
    "fem": ("fem", "component_design"),
    "rig": ("rig",),
}


@dataclass(frozen=True)
class Entry:
    """One item of the paper: ``item`` ("Table 3", "Fig. 5", "Sec. 3.3", or "(beyond the
    paper)"), what it shows, the chapter document that regenerates it, the figure label
    there ("" if none), the declared status (one of ``STATUSES``), a short note and the
    scorecard rows that check it (``fnmatch`` patterns of row ids, space separated)."""

    item: str
    what: str
    chapter: str
    label: str
    status: str
    note: str
    rows: str = ""

    @property
    def extra(self) -> bool:
        """True for a result beyond the paper."""
        return self.item.startswith("(")


#: (item, what, chapter, label, declared status, note, scorecard rows): one line per entry.
COVERAGE: tuple[tuple[str, ...], ...] = (
    ("Table 1", "setup parameters", "drivetrain", "", "reproduced", "the model's inputs, checked row by row", "table1.*"),
    ("Table 2", "states, inputs, outputs of the DAE", "drivetrain", "", "reproduced", "6/3/1/3, same sizes"),
    ("Table 3", "torques and energy, 600 RPM", "fixed_spring", "", "reproduced", "reductions within tolerance; absolute energy low", "table3.rms_* table3.max_* table3.energy_*"),
    ("Table 4", "parameter space of the component design", "component_design", "", "reproduced", "generated from the code's parameter space"),
    ("Table 5", "the four cases of the experiments", "rig", "", "partly", "on a simulated rig; ranges differ (no PI bandwidth in the paper)"),
    ("Fig. 1", "one sinusoidal unit", "springs", "fig-paper-1", "reproduced", "torque curve; the concept sketch is not redrawn"),
    ("Fig. 2", "two phased units: phase and amplitude", "springs", "fig-paper-2", "reproduced", "torque curves, plus a sketch of the spring"),
    ("Fig. 3", "photo and CAD of the setup", "", "", "not applicable", "a photograph"),
    ("Fig. 4", "Simscape model of the four-bar", "drivetrain", "fig-paper-4", "partly", "drawn from the kinematics, not a Simscape diagram"),
    ("Fig. 5", "600 RPM, with and without spring", "fixed_spring", "fig-paper-5", "reproduced", "with our speed bounds drawn"),
    ("Fig. 6", "400 RPM, three cases", "fixed_spring", "fig-paper-6", "reproduced", "", "rpm400.rms_increase_600_spring"),
    ("Fig. 7", "adaptive spring, 300-600 RPM, trajectories", "adaptive_spring", "fig-paper-7", "reproduced", ""),
    ("Fig. 8", "adaptive spring, reductions over speed", "adaptive_spring", "fig-paper-8", "reproduced", ""),
    ("Fig. 9", "adaptive spring, reductions over θ_init", "adaptive_spring", "fig-paper-9", "partly", "ranges compared in the chapter", "adaptive.*_reduction_* adaptive.peak_spring_*"),
    ("Fig. 10", "designed spring torque and geometry", "component_design", "fig-design-torque", "reproduced", "our FE solver and search; geometry drawn", "design.torque_match"),
    ("Fig. 11", "prototype photo and CAD section", "", "", "not applicable", "a photograph"),
    ("Fig. 12", "prototype torque, two settings", "springs", "fig-paper-12", "reproduced", "from Eq. 13", "prototype.min_setting_peak"),
    ("Fig. 13", "rig: torques and energy over speed", "rig", "fig-rig-13", "partly", "simulated rig", "experiment.benchmark_peak_torque"),
    ("Fig. 14", "rig: reductions over speed", "rig", "fig-rig-14", "partly", "simulated rig", "experiment.vs_*"),
    ("Fig. 15", "rig at 400 RPM", "rig", "fig-rig-15", "partly", "simulated rig"),
    ("Fig. 16", "rig at 550 RPM", "rig", "fig-rig-16", "partly", "simulated rig"),
    ("Sec. 3.3", "amplitude and phase of the optimised spring, 600 RPM", "fixed_spring", "", "reproduced", "phase in the convention φ_e", "table3.amplitude table3.phase"),
    ("Sec. 3.3", "RMS, peak torque and energy reductions with the spring", "fixed_spring", "", "reproduced", "", "table3.*_reduction"),
    ("Eq. 6", "rotor inertia of the optimised spring", "springs", "", "reproduced", "our reconstruction of E_magnet", "eq6.rotor_inertia"),
    ("Sec. 3.3", "OCP settings (sample time, horizon, bounds)", "fixed_spring", "", "reproduced", "the model's inputs", "ocp.*"),
    ("Sec. 3.4", "the spring optimised for 400 RPM: A, φ and reductions", "fixed_spring", "", "reproduced", "", "rpm400.amplitude rpm400.phase rpm400.rms_reduction rpm400.max_reduction"),
    ("Sec. 3.4", "the 600-RPM spring at 400 RPM: RMS increase", "fixed_spring", "", "reproduced", "", "rpm400.rms_increase_600_spring"),
    ("Sec. 3.4", "adaptive spring over θ_init: reduction ranges, spring torque", "adaptive_spring", "fig-paper-9", "reproduced", "", "adaptive.*_reduction_* adaptive.peak_spring_*"),
    ("Sec. 3.4", "adaptive spring: equal to the sine optimum at 400 and 600 RPM; angle difference and energy trends", "adaptive_spring", "", "reproduced", "qualitative statements, checked as targets", "adaptive.rms_vs_sine_* adaptive.angle_difference_* adaptive.energy_reduction_drop_* adaptive.points_at_*"),
    ("Sec. 4.1", "torque match and rotor inertia of the designed unit", "component_design", "fig-design-torque", "reproduced", "ours with a magnet-volume budget (Eq. 6) the paper does not state", "design.torque_match design.torque_match_without_budget design.match_change_last_quarter design.rotor_inertia design.unit_amplitude"),
    ("Sec. 4.1", "smart start beats symmetric and random starts", "component_design", "fig-design-benchmark", "reproduced", "tested by a benchmark of five methods over five seeds (NOMAD from three starts, DE, CMA-ES)", "design.bench_smart_advantage_100 design.bench_smart_advantage_300 design.bench_smart_wins_100 design.bench_seconds"),
    ("Sec. 4.2", "sunk magnets: the parasitic 4th order; two units in series", "component_design", "", "reproduced", "", "design.fourth_order_ratio design.min_setting_peak_fe fem.fourth_harmonic_sunk"),
    ("Sec. 2.3, 5.1", "rig settings (control rate, encoder, limits, ramps)", "rig", "", "reproduced", "the model's inputs", "rig.control_rate rig.encoder_cpr rig.torque_limit rig.revolutions rig.ramp_fraction"),
    ("Sec. 5.2", "reductions against the benchmark and the OCP case (RMS up to 71 %)", "rig", "fig-rig-14", "partly", "simulated rig", "experiment.vs_* experiment.benchmark_*"),
    ("Sec. 5.2", "the benchmark leaves the speed band, the energy reduction grows with speed, the AMS peak against the OCP peak", "rig", "", "partly", "simulated rig, stated settings", "experiment.benchmark_violation_share experiment.energy_reduction_growth experiment.ams_minus_ocp_peak"),
    ("Sec. 5", "the rig calibrated within physical ranges on three statements, predicting the others", "rig", "", "partly", "calibration and prediction rows", "experiment.calibrated.*"),
    ("Sec. 5.3", "energy saved by the spring per cycle", "rig", "", "partly", "simulated rig", "experiment.energy_saving_*"),
    ("Sec. 5.3", "energy to pre-set the prototype", "springs", "", "reproduced", "", "preset.energy"),
    ("Sec. 5.3", "break-even and setting times of the pre-setting", "rig", "", "partly", "simulated rig", "preset.breakeven_* preset.setting_time_*"),
    ("(beyond the paper)", "an FE solver verified against exact solutions", "fem", "", "reproduced", "", "fem.*"),
    ("(beyond the paper)", "one adaptive spring sized for an envelope", "adaptive_spring", "fig-envelope", "reproduced", "", "envelope.* adaptive.guard_*"),
    ("(beyond the paper)", "optimiser comparison (NOMAD, SciPy) and a two-harmonic profile", "component_design", "", "reproduced", "", "design.seconds design.mesh_error design.magnet_volume_ratio"),
    ("(beyond the paper)", "3D end effects of the designed unit (magpylib)", "component_design", "", "reproduced", "", "design.end_effect_*"),
    ("(beyond the paper)", "the simulated rig's own checks and iterative learning control", "rig", "fig-rig-ilc", "reproduced", "", "rig.energy_* rig.ocp_* rig.closed_loop_* rig.ilc_*"),
    ("(beyond the paper)", "convex sizing and a certified bound", "convex", "fig-convex-budget", "reproduced", "", "convex.*"),
    ("(beyond the paper)", "a design tool for your own machine", "your_machine", "fig-machine-rms", "reproduced", "", "machine.*"),
)


def entries() -> list[Entry]:
    """The coverage list as :class:`Entry` objects; ``ValueError`` for an unknown status
    or chapter."""
    out = [Entry(*row) for row in COVERAGE]
    for e in out:
        if e.status not in STATUSES:
            raise ValueError(f"coverage {e.item}: status {e.status!r}, expected one of {STATUSES}")
        if e.chapter and e.chapter not in CHAPTER_TITLES:
            raise ValueError(f"coverage {e.item}: unknown chapter {e.chapter!r}")
    return out


def rows_of(entry: Entry, rows: Sequence[RowLike]) -> list[RowLike]:
    """The scorecard rows that check ``entry`` (in scorecard order)."""
    patterns = entry.rows.split()
    return [r for r in rows if any(fnmatch.fnmatchcase(r.id, p) for p in patterns)]


def status(entry: Entry, rows: Sequence[RowLike]) -> str:
    """The entry's status: its declared one, but ``partly`` instead of ``reproduced`` when
    one of its scorecard rows is ``off`` or ``missing``."""
    if entry.status == "reproduced" and any(r.status != "ok" for r in rows_of(entry, rows)):
        return "partly"
    return entry.status


def counts(rows: Sequence[RowLike] = ()) -> dict[str, int]:
    """Number of the paper's own items (not the extras) per status, every status in
    ``STATUSES`` order, with the statuses of :func:`status` over ``rows``."""
    es = [e for e in entries() if not e.extra]
    return {s: sum(status(e, rows) == s for e in es) for s in STATUSES}


def extras() -> list[Entry]:
    """The results beyond the paper."""
    return [e for e in entries() if e.extra]


def scope() -> dict[str, int]:
    """How many tables, figures and quantitative statements of the paper the list covers
    (items in brackets go beyond the paper and are not counted)."""
    es = [e for e in entries() if not e.extra]
    tables = sum(e.item.startswith("Table") for e in es)
    figures = sum(e.item.startswith("Fig.") for e in es)
    return {"tables": tables, "figures": figures, "numbers": len(es) - tables - figures}


def unlisted(rows: Sequence[RowLike]) -> list[str]:
    """Ids of the scorecard rows that no entry lists (there should be none)."""
    listed = {r.id for e in entries() for r in rows_of(e, rows)}
    return [r.id for r in rows if r.id not in listed]


def stage_notes(rows: Sequence[RowLike]) -> dict[str, str]:
    """For the toolchain diagram: per stage (:data:`STAGES`), how many of the paper's
    items its chapters regenerate, by status (two short lines)."""
    out = {}
    for key, chapters in STAGES.items():
        es = [e for e in entries() if e.chapter in chapters and not e.extra]
        n = {s: sum(status(e, rows) == s for e in es) for s in STATUSES}
        out[key] = f"{n['reproduced']} of {len(es)}\nreproduced\n{n['partly']} partly"
    return out


_TYPESET = ((r"\^2\b", "²"), (r"\^3\b", "³"), (r"\btheta_init\b", "θ_init"),
            (r"\bphi(\d?)\b", r"φ\1"), (r"\bpi\b", "π"), (r"\bmu_r\b", "μ_r"),
            (r"\btheta\b", "θ"))


def typeset(text: str) -> str:
    """A row's description or unit as the book prints it: ``kg m^2`` -> ``kg m²``,
    ``theta_init`` -> ``θ_init``, ``phi2`` -> ``φ2``, ``pi`` -> ``π``."""
    for pattern, repl in _TYPESET:
        text = re.sub(pattern, repl, text)
    return text


#: Why a scorecard row is ``off``: row id -> (one-line reason, section label that explains
#: it). The opening page shows the reason beside every ``off`` row; one line per row.
OFF_REASONS: dict[str, tuple[str, str]] = {
    "table3.max_no_spring": ("the peak sits in the ramps, whose exact shape the paper does not give", "fixed-bounds"),
    "table3.energy_no_spring": ("our model has only the two viscous dampers of Table 1", "fixed-energy"),
    "table3.energy_spring": ("our model has only the two viscous dampers of Table 1", "fixed-energy"),
    "table3.phase": ("unstated angle convention; bound shape and θ_init convention", "fixed-phase"),
    "rpm400.phase": ("unstated angle convention; bound shape and θ_init convention", "fixed-phase"),
    "rpm400.rms_reduction": ("the paper gives no horizon N at 400 RPM; ±5 % of N moves it more", "fixed-sensitivity"),
    "adaptive.rms_reduction_max": ("our reductions at θ_init = 3.3 rad are already 1-2 pp above the paper's (unstated ramp shape)", "adaptive-differ"),
    "adaptive.max_reduction_max": ("the peaks sit in the ramps, whose exact shape the paper does not give", "adaptive-differ"),
    "design.rotor_inertia": ("the radii are ours (the paper gives none): our solid rotor back iron (10-24 mm) carries much of it; Table 1 is the prototype's rotor", "design-inertia"),
    "fem.nonlinear_solve_seconds": ("the cache was made on a machine shared with other jobs (load average 8-14 on 2 cores); make bench times the solve", "fem-speed"),
    "fem.nonlinear_curve_seconds": ("the cache was made on a machine shared with other jobs (load average 8-14 on 2 cores); make bench times the curve", "fem-speed"),
    "design.match_change_last_quarter": ("with the budget the lowest-cost point keeps trading match against magnet volume at the end of the run; the run is a snapshot, not converged", "design-convergence"),
    "design.seconds": ("the cache was made on a machine shared with other jobs (load average 8-14 on 2 cores during the run); make bench times one candidate", "design-convergence"),
    "design.magnet_volume_ratio": ("within our fixed geometry limits no design found stores the wanted energy in the Eq. 6 volume; the budget is a penalty", "design-budget"),
    "design.torque_match": ("the magnet-volume budget we add trades match for magnet; the same converged search without it matches better than the paper (row design.torque_match_without_budget)", "design-convergence"),
}


def off_reason(row_id: str) -> tuple[str, str] | None:
    """The reason and section label of an ``off`` row, or None if none is recorded: from
    :data:`OFF_REASONS`, else from a results module's ``off_reasons()`` (reasons computed
    by a study; the modules are found by name at run time, as the scorecard finds its
    chapter modules)."""
    if row_id in OFF_REASONS:
        return OFF_REASONS[row_id]
    results = importlib.import_module("ams.results")
    for info in pkgutil.walk_packages(results.__path__, prefix=f"{results.__name__}."):
        module = importlib.import_module(info.name)
        if hasattr(module, "off_reasons"):
            found = module.off_reasons().get(row_id)
            if found is not None:
                return found
    return None


def where(entry: Entry) -> str:
    """Where the book regenerates ``entry``, as MyST Markdown: a link to its chapter and a
    numbered reference to its figure; ``—`` when the chapter does not exist yet."""
    if entry.status == "not yet" or not entry.chapter:
        return "—"
    link = f"{{doc}}`{CHAPTER_TITLES[entry.chapter]} <{entry.chapter}>`"
    return link + (f", {{numref}}`Figure %s <{entry.label}>`" if entry.label else "")


def matching(rows: Sequence[RowLike], patterns: str) -> list[RowLike]:
    """The rows whose id matches one of the space-separated ``fnmatch`` ``patterns``."""
    pats = patterns.split()
    return [r for r in rows if any(fnmatch.fnmatchcase(r.id, p) for p in pats)]


def _fmt(x: float | None) -> str:
    return "—" if x is None else f"{x:.4g}"


def unit_text(unit: str) -> str:
    """A unit as printed after a number ("" for a dimensionless ``-``)."""
    return "" if unit in ("", "-") else typeset(unit)


def paper_text(row: RowLike) -> str:
    """The paper's number of a row, or the bound (``≥ 100``) of a one-sided row."""
    return row.tolerance if row.tolerance.startswith(("≥", "≤")) else _fmt(row.paper)


def paper_beside_ours(row: RowLike) -> str:
    """``paper / ours unit`` of one row."""
    return f"{paper_text(row)} / {_fmt(row.ours)} {unit_text(row.unit)}".rstrip()


def beside(rows: Sequence[RowLike], patterns: str) -> list[tuple[str, str, str, str, str]]:
    """A chapter's opening table: per matching row (description (where), the paper's
    number or our target, ours, unit, status); see :func:`matching`."""
    return [(f"{typeset(r.description)} ({typeset(r.source)})", paper_text(r), _fmt(r.ours),
             unit_text(r.unit), f"**{r.status}**") for r in matching(rows, patterns)]


def differ_lines(rows: Sequence[RowLike], patterns: str) -> list[str]:
    """Markdown bullets for the matching rows that are ``off``: the paper's number, ours
    and the recorded reason with a link to the section that explains it."""
    out = []
    for r in matching(rows, patterns):
        if r.status == "off":
            reason = off_reason(r.id)
            why = (f"{reason[0]} (section {{ref}}`{reason[1]}`)" if reason
                   else "no reason recorded yet")
            out.append(f"* **{typeset(r.description)}**: paper {paper_text(r)}, ours "
                       f"{_fmt(r.ours)} {unit_text(r.unit)}: {why}.")
    return out
