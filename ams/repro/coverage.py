# ruff: noqa: E501  (one entry per line, so that flipping a status is a one-line change)
"""What of the paper the book regenerates: every table, figure and headline number of
Mrak et al. (2023) -> the chapter that regenerates it -> its status.

One line per entry in ``COVERAGE``; the opening page renders it. When a chapter lands,
flip its entries' status (and give the figure's label): nothing else changes. An entry
links to its chapter only when its status is not ``"not yet"``.
"""

from __future__ import annotations

from dataclasses import dataclass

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
}


@dataclass(frozen=True)
class Entry:
    """One item of the paper: ``item`` ("Table 3", "Fig. 5", or a number), what it shows,
    the chapter document that regenerates it, the figure/table label there ("" if none),
    the status (one of ``STATUSES``) and a short note."""

    item: str
    what: str
    chapter: str
    label: str
    status: str
    note: str


#: (item, what, chapter, label, status, note): one line per entry.
COVERAGE: tuple[tuple[str, str, str, str, str, str], ...] = (
    ("Table 1", "setup parameters", "drivetrain", "", "reproduced", "the model's inputs, checked row by row"),
    ("Table 2", "states, inputs, outputs of the DAE", "drivetrain", "", "reproduced", "6/3/1/3, same sizes"),
    ("Table 3", "torques and energy, 600 RPM", "fixed_spring", "", "partly", "reductions within tolerance; absolute energy low"),
    ("Table 4", "parameter space of the component design", "component_design", "", "reproduced", "generated from the code's parameter space"),
    ("Table 5", "the four cases of the experiments", "rig", "", "partly", "on a simulated rig; ranges differ (no PI bandwidth in the paper)"),
    ("Fig. 1", "one sinusoidal unit", "springs", "fig-paper-1", "reproduced", "torque curve; the concept sketch is not redrawn"),
    ("Fig. 2", "two phased units: phase and amplitude", "springs", "fig-paper-2", "reproduced", "torque curves, plus a sketch of the spring"),
    ("Fig. 3", "photo and CAD of the setup", "", "", "not applicable", "a photograph"),
    ("Fig. 4", "Simscape model of the four-bar", "drivetrain", "fig-paper-4", "partly", "drawn from the kinematics, not a Simscape diagram"),
    ("Fig. 5", "600 RPM, with and without spring", "fixed_spring", "fig-paper-5", "reproduced", "with our speed bounds drawn"),
    ("Fig. 6", "400 RPM, three cases", "fixed_spring", "fig-paper-6", "reproduced", ""),
    ("Fig. 7", "adaptive spring, 300-600 RPM, trajectories", "adaptive_spring", "fig-paper-7", "reproduced", ""),
    ("Fig. 8", "adaptive spring, reductions over speed", "adaptive_spring", "fig-paper-8", "reproduced", ""),
    ("Fig. 9", "adaptive spring, reductions over θ_init", "adaptive_spring", "fig-paper-9", "partly", "ranges compared in the chapter"),
    ("Fig. 10", "designed spring torque and geometry", "component_design", "fig-design-torque", "reproduced", "our FE solver and search; geometry drawn"),
    ("Fig. 11", "prototype photo and CAD section", "", "", "not applicable", "a photograph"),
    ("Fig. 12", "prototype torque, two settings", "springs", "fig-paper-12", "reproduced", "from Eq. 13"),
    ("Fig. 13", "rig: torques and energy over speed", "rig", "fig-rig-13", "partly", "simulated rig"),
    ("Fig. 14", "rig: reductions over speed", "rig", "fig-rig-14", "partly", "simulated rig"),
    ("Fig. 15", "rig at 400 RPM", "rig", "fig-rig-15", "partly", "simulated rig"),
    ("Fig. 16", "rig at 550 RPM", "rig", "fig-rig-16", "partly", "simulated rig"),
    ("−60 % / −45 % / −26 %", "RMS, peak torque and energy with the spring (Sec. 3.3)", "fixed_spring", "", "reproduced", ""),
    ("≥ 100 %", "RMS increase at 400 RPM with the 600-RPM spring (Sec. 3.4)", "fixed_spring", "", "reproduced", ""),
    ("1.47e-5 kg m²", "rotor inertia of the optimised spring (Eq. 6)", "springs", "", "reproduced", "our reconstruction of E_magnet"),
    ("18 J", "energy to pre-set the prototype (Sec. 5.3)", "springs", "", "reproduced", ""),
    ("13-62 %", "RMS reduction of the adaptive spring over θ_init (Sec. 3.4)", "adaptive_spring", "fig-paper-9", "partly", "see the scorecard rows adaptive.*"),
    ("95.9 %", "match of the designed unit (Sec. 4.1)", "component_design", "fig-design-torque", "reproduced", "ours with a magnet-volume budget (Eq. 6) the paper does not state"),
    ("47 % / 64 %", "energy and peak saving on the rig (Sec. 5)", "rig", "fig-rig-14", "partly", "simulated rig; see the experiment.* rows"),
    ("(beyond the paper)", "one adaptive spring sized for an envelope", "adaptive_spring", "fig-envelope", "reproduced", ""),
    ("(beyond the paper)", "iterative learning control on the rig", "rig", "fig-rig-ilc", "reproduced", ""),
    ("(beyond the paper)", "convex sizing and a certified bound", "convex", "fig-convex-budget", "reproduced", ""),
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


def counts() -> dict[str, int]:
    """Number of entries per status (every status, in ``STATUSES`` order)."""
    es = entries()
    return {s: sum(e.status == s for e in es) for s in STATUSES}


def scope() -> dict[str, int]:
    """How many tables, figures and headline numbers of the paper the list covers (items
    in brackets go beyond the paper and are not counted)."""
    es = [e for e in entries() if not e.item.startswith("(")]
    tables = sum(e.item.startswith("Table") for e in es)
    figures = sum(e.item.startswith("Fig.") for e in es)
    return {"tables": tables, "figures": figures, "numbers": len(es) - tables - figures}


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
    "preset.breakeven_low": ("our per-cycle saving at low speed is half the paper's", "rig-preset"),
    "experiment.benchmark_peak_torque": ("the paper gives no PI bandwidth; ours (15 Hz) never saturates the benchmark", "rig-experiment"),
    "experiment.energy_saving_low": ("the energy saving of OCP + AMS over OCP is lower in our model, mismatches off too", "rig-experiment"),
    "experiment.energy_saving_high": ("the energy saving of OCP + AMS over OCP is lower in our model, mismatches off too", "rig-experiment"),
    "experiment.vs_benchmark.rms_reduction_min": ("relative to a PI benchmark whose bandwidth the paper does not give", "rig-experiment"),
    "experiment.vs_benchmark.rms_reduction_max": ("relative to a PI benchmark whose bandwidth the paper does not give", "rig-experiment"),
    "experiment.vs_benchmark.max_reduction_min": ("relative to a PI benchmark whose bandwidth the paper does not give", "rig-experiment"),
    "experiment.vs_benchmark.max_reduction_max": ("relative to a PI benchmark whose bandwidth the paper does not give", "rig-experiment"),
    "experiment.vs_benchmark.energy_reduction_min": ("relative to a PI benchmark whose bandwidth the paper does not give", "rig-experiment"),
    "experiment.vs_benchmark.energy_reduction_max": ("relative to a PI benchmark whose bandwidth the paper does not give", "rig-experiment"),
    "experiment.vs_ocp.rms_reduction_min": ("the simulated rig's OCP case differs from the real rig's (see the chapter)", "rig-experiment"),
    "experiment.vs_ocp.rms_reduction_max": ("the simulated rig's OCP case differs from the real rig's (see the chapter)", "rig-experiment"),
    "experiment.vs_ocp.max_reduction_min": ("the simulated rig's OCP case differs from the real rig's (see the chapter)", "rig-experiment"),
    "experiment.vs_ocp.max_reduction_max": ("the simulated rig's OCP case differs from the real rig's (see the chapter)", "rig-experiment"),
    "experiment.vs_ocp.energy_reduction_min": ("the simulated rig's OCP case differs from the real rig's (see the chapter)", "rig-experiment"),
    "experiment.vs_ocp.energy_reduction_max": ("the simulated rig's OCP case differs from the real rig's (see the chapter)", "rig-experiment"),
}


def off_reason(row_id: str) -> tuple[str, str] | None:
    """The reason and section label of an ``off`` row, or None if none is recorded."""
    return OFF_REASONS.get(row_id)


def where(entry: Entry) -> str:
    """Where the book regenerates ``entry``, as MyST Markdown: a link to its chapter and a
    numbered reference to its figure; ``—`` when the chapter does not exist yet."""
    if entry.status == "not yet" or not entry.chapter:
        return "—"
    link = f"{{doc}}`{CHAPTER_TITLES[entry.chapter]} <{entry.chapter}>`"
    return link + (f", {{numref}}`Figure %s <{entry.label}>`" if entry.label else "")
