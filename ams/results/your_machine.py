"""Results of the chapter "Your machine": the design run of the shipped slider-crank
press (``examples/press.toml``, load table ``examples/press_load.csv`` from
:func:`ams.design.examples.slider_crank_table`) through :func:`.run_design`,
as ``python -m ams design examples/press.toml`` runs it.

The OCP points are cached by the sweep engine in a scratch folder
(``.cache/sweeps/machine_press``); the chapter's summary, a
:class:`~ams.design.run.DesignRun`, is stored through :func:`~ams.repro.get_or_compute`
in ``data/results/machine_press``.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..core import metrics
from ..core.params import ROOT
from ..design import run as design_run
from ..design.machine import Machine, load_machine
from ..design.run import DesignRun
from ..repro import cache
from . import component_design

PRESS = ROOT / "examples" / "press.toml"
SWEEP_ROOT = ROOT / ".cache" / "sweeps" / "machine_press"
JOBS = 2


def machine() -> Machine:
    """The press's validated machine file."""
    return load_machine(PRESS)


def press(recompute: bool = False, progress: bool = False) -> DesignRun:
    """The press's design run (4 speeds x 4 initial crank angles)."""
    m = machine()
    return cache.get_or_compute(
        "machine_press",
        lambda: design_run.run_design(m, jobs=JOBS, root=SWEEP_ROOT, progress=progress,
                                      fe_unit=component_design.fe_unit)[0],
        {"machine": dataclasses.replace(m, path="examples/press.toml")}, DesignRun,
        recompute=recompute)


def _mean(r: DesignRun, case: str) -> float:
    return float(np.sum(r.weights * getattr(r, f"{case}_rms")))


def scorecard_values(recompute: bool = False) -> dict[str, float]:
    """Our values for the ``machine.*`` rows (see ``data/verification_targets.toml``)."""
    r = press(recompute)
    none, sine, ams = _mean(r, "none"), _mean(r, "sine"), _mean(r, "adaptive")
    solved = r.none_success & r.sine_success & r.adaptive_success
    return {
        "machine.press_points_solved": float(np.sum(solved)),
        "machine.press_rms_reduction_sine": metrics.reduction(none, sine),
        "machine.press_rms_reduction_adaptive": metrics.reduction(none, ams),
        "machine.press_adaptive_vs_sine": 100 * (ams / sine - 1),
        "machine.press_energy_reduction_min": float(np.nanmin(
            100 * (1 - r.adaptive_energy / r.none_energy))),
        "machine.press_breakeven_max": float(np.nanmax(r.breakeven)),
    }


def reproduce() -> None:
    """Recompute the press's design run (its OCP points are re-solved only where their
    cached solution is missing or stale)."""
    press(recompute=True, progress=True)
