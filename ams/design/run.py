"""The design run of ``python -m ams design``: a machine's envelope solved without a
spring, with a sinusoidal spring (co-designed per point) and with the adaptive spring
(one unit amplitude for the envelope, unit angles per point; a point whose adaptive
solution is worse than its sine solution is solved again from that one), through the
sweep engine (:func:`~ams.adaptive.run`: per-point cache, warm starts, joblib) and the
envelope sizing (:func:`.size_amplitude`, :func:`.knee`).

Per point: RMS and peak motor torque (N m), Eq. 9 energy of the OCP cycle (J), the
adaptive spring's unit angles (rad) and resultant, and the break-even time (s) of the
pre-set energy (:func:`.breakeven_time`; the pre-set energy of two
units of amplitude A and order n aligned is ``max U - min U = 4 A / n`` J, Sec. 5.3),
with the per-revolution saving ``(E_none - E_adaptive) / revolutions`` over revolutions
of ``60 / rpm`` s. The unit: the two units' rotor inertia by Eq. 6; and, if the
finite-element design of one 10 N m unit is in the cache, its cross-section scaled
by Eq. 12 (the torque is proportional to the axial length l, so a unit of amplitude A
is the same cross-section at ``l A / 10``, with its rotor inertia scaled likewise).
SI units, angles in rad.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, cast

import numpy as np

from .. import ocp
from ..adaptive import envelope, sweep
from ..adaptive.points import fingerprint
from ..core import angles
from ..core import loads as mech
from ..core.checks import check_instance, check_integer
from ..ocp import OcpResult
from ..repro import cache
from ..rig.preset import breakeven_time
from ..springs.adaptive import adaptive_phases
from ..springs.kinds import NoSpring, SineSpring
from .machine import Machine, configs

#: The three cases of a design run.
CASES = ("none", "sine", "adaptive")
#: Relative RMS excess of the adaptive over the sine solution at a point above which
#: the point is solved again from the sine solution (``_from_sine``).
REPAIR = 0.01


@dataclass
class DesignRun:
    """A machine's design run. Points (P,), rpm-major: ``rpm`` (RPM), ``theta_init``
    (rad), ``weights``; per case c in ``CASES``: ``c_success``, ``c_rms``,
    ``c_peak`` (N m), ``c_energy`` (J per OCP cycle, Eq. 9), NaN where it failed, and
    ``c_message`` (the reason); ``sine_amplitude`` (N m), ``sine_phase`` (rad);
    ``phi1``, ``phi2`` (rad, wrapped to one unit period ``[-pi/n, pi/n)``),
    ``resultant`` (N m), ``resultant_phase`` (rad) of the adaptive spring;
    ``saving_per_rev`` (J), ``breakeven`` (s, inf if no saving);
    ``unit_amplitude`` (N m), ``sized`` (from the envelope sizing over the points that
    can be driven without a spring: the smallest candidate at or above
    :func:`.knee`, whose points are then in the cache; or given),
    ``sizing_amplitudes``, ``sizing_mean_rms``, ``sizing_worst_rms`` (N m),
    ``sizing_worst_ratio`` (K,) (empty if not sized); ``rotor_inertia`` (kg m^2, two
    units, Eq. 6), ``preset_energy`` (J); the FE unit (NaN if not available):
    ``fe_length`` (m, one unit's axial length, Eq. 12), ``fe_rotor_inertia`` (kg m^2,
    two units); ``angle``, ``load_inertia``, ``load_torque`` (fine grid of the load,
    rad, kg m^2, N m); ``show`` (index of the point whose trajectories are kept),
    ``time`` (s), ``omega`` (rad/s) and ``c_torque`` (N m) there (NaN if failed)."""

    rpm: np.ndarray
    theta_init: np.ndarray
    weights: np.ndarray
    none_success: np.ndarray
    none_rms: np.ndarray
    none_peak: np.ndarray
    none_energy: np.ndarray
    none_message: list
    sine_success: np.ndarray
    sine_rms: np.ndarray
    sine_peak: np.ndarray
    sine_energy: np.ndarray
    sine_message: list
    adaptive_success: np.ndarray
    adaptive_rms: np.ndarray
    adaptive_peak: np.ndarray
    adaptive_energy: np.ndarray
    adaptive_message: list
    sine_amplitude: np.ndarray
    sine_phase: np.ndarray
    phi1: np.ndarray
    phi2: np.ndarray
    resultant: np.ndarray
    resultant_phase: np.ndarray
    saving_per_rev: np.ndarray
    breakeven: np.ndarray
    unit_amplitude: float
    sized: bool
    sizing_amplitudes: np.ndarray
    sizing_mean_rms: np.ndarray
    sizing_worst_rms: np.ndarray
    sizing_worst_ratio: np.ndarray
    rotor_inertia: float
    preset_energy: float
    fe_length: float
    fe_rotor_inertia: float
    angle: np.ndarray
    load_inertia: np.ndarray
    load_torque: np.ndarray
    show: int
    time: np.ndarray
    omega: np.ndarray
    none_torque: np.ndarray
    sine_torque: np.ndarray
    adaptive_torque: np.ndarray


def _load_curves(machine: Machine) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    theta = np.linspace(0, 2 * np.pi, 721)
    s = machine.setup
    if s.table is not None:
        ev = mech.evaluate(s.table, theta)
        return theta, np.asarray(ev.inertia), np.asarray(ev.torque)
    from ..drivetrain import linkage as lk

    r = lk.transmission_ratio(theta, s.linkage, machine.branch)
    return theta, s.load.inertia * r * r, np.zeros_like(theta)


def _wrapped(angle: float, order: int) -> float:
    """A unit angle (rad) wrapped to one period of the unit, ``[-pi/n, pi/n)``."""
    return angles.wrap(angle, 2 * np.pi / order) if np.isfinite(angle) else float("nan")


def _column(results, field: str) -> np.ndarray:
    return np.array([getattr(r, field) if r is not None else np.nan for r in results], float)


def _sizing(machine: Machine, drivable: list[bool], jobs: int, root: Path, progress: bool):
    """The envelope sizing over the points that can be driven without a spring."""
    kind = envelope.adaptive_spring(machine.size_candidates[0], machine.order)
    points = [c for c, ok in zip(configs(machine, kind), drivable, strict=True) if ok]
    weights = [w for w, ok in zip(machine.weights, drivable, strict=True) if ok]
    if not points or sum(weights) <= 0:
        return None
    return cache.get_or_compute(
        "design_sizing",
        lambda: envelope.size_amplitude(points, machine.size_candidates, weights,
                                        machine.setup, jobs=jobs, root=root,
                                        progress=progress),
        {"points": points, "amplitudes": machine.size_candidates, "weights": weights,
         "setup": machine.setup}, envelope.EnvelopeSizing, root=root)


def _from_sine(machine: Machine, kind, adaptive: list, sine: list, root: Path) -> list:
    """Where the adaptive spring's solution is worse than the sinusoidal spring's by more
    than :data:`REPAIR` in RMS, solve the point again warm-started from the sine
    solution with the unit angles that give its resultant (Eq. 4 inverse; the resultant
    is capped at 2A): that spring torque is reachable, so this start can only help.
    Cached under ``root``; the lower cost is kept."""
    out = list(adaptive)
    for i, (config, a, s) in enumerate(zip(configs(machine, kind), adaptive, sine, strict=True)):
        if s is None or (a is not None and a.rms <= (1 + REPAIR) * s.rms):
            continue
        c = min(float(s.amplitude), 2 * kind.unit_amplitude)
        design = np.array(adaptive_phases(c, float(s.phase), kind.unit_amplitude,
                                                  kind.order))
        start = dataclasses.replace(s, design=design)

        def solve(config=config, start=start) -> OcpResult:
            return ocp.solve(config, machine.setup, warm_start=start)

        try:
            r = cache.get_or_compute("design_from_sine", solve,
                                     {"config": config, "setup": machine.setup,
                                      "start": fingerprint(s)}, OcpResult, root=root)
        except (ocp.OcpSolveError, ValueError):
            continue
        if a is None or r.cost < a.cost:
            out[i] = r
    return out


def run_design(machine: Machine, jobs: int = 1, root: Path | None = None,
               progress: bool = True, fe_unit: Callable[[float], tuple[float, float]] | None = None,
               ) -> tuple[DesignRun, dict[str, list[OcpResult | None]]]:
    """Run the design of ``machine`` (see the module docstring); points are cached under
    ``root`` (default ``design`` in :func:`ams.repro.cache.user_cache`).
    ``fe_unit(amplitude)`` gives (axial length in m, rotor inertia in kg m^2) of one
    FE-designed unit of that amplitude (N m), for example scaled by Eq. 12 from the
    component design (:func:`ams.results.component_design.fe_unit`); without it both are
    NaN. Returns the :class:`DesignRun` and the kept OCP results per case."""
    check_instance("machine", machine, Machine)
    root = cache.user_cache() / "design" if root is None else root
    check_integer("jobs", jobs, low=1, high=1024)
    order = machine.order
    run = {}
    for case, fixed in (("none", NoSpring(order)), ("sine", SineSpring(order))):
        if isinstance(fixed, SineSpring) and not machine.sine:
            continue
        run[case] = sweep.run(configs(machine, fixed), machine.setup, jobs=jobs, root=root,
                              progress=progress)
    amp: float | None = machine.unit_amplitude
    sized = amp is None
    sizing = None
    if machine.adaptive:
        if sized:
            drivable = [r is not None for r in run["none"].results]
            sizing = _sizing(machine, drivable, jobs, root, progress)
            finite = sizing is not None and np.any(np.isfinite(sizing.mean_rms))
            if not finite:
                amp = float(machine.size_candidates[-1])
            elif np.all(np.isfinite(sizing.mean_rms)):
                knee = envelope.knee(sizing)
                amp = float(sizing.amplitudes[np.argmax(sizing.amplitudes >= knee - 1e-9)])
            else:
                amp = float(sizing.amplitudes[int(np.nanargmin(sizing.mean_rms))])
        assert amp is not None  # given in the machine file, or sized just above
        adaptive = envelope.adaptive_spring(amp, order)
        run["adaptive"] = sweep.run(configs(machine, adaptive), machine.setup, jobs=jobs,
                                    root=root, progress=progress)
    n_pts = len(machine.rpm) * len(machine.theta_init)
    res: dict[str, list[OcpResult | None]] = {
        c: list(run[c].results) if c in run else [None] * n_pts for c in CASES}
    if machine.adaptive and machine.sine:
        res["adaptive"] = _from_sine(machine, adaptive, res["adaptive"], res["sine"], root)
    out: dict[str, Any] = {}
    for c in CASES:
        t = run.get(c)
        out[f"{c}_success"] = np.array([r is not None for r in res[c]])
        for f in ("rms", "peak", "energy"):
            out[f"{c}_{f}"] = _column(res[c], f)
        out[f"{c}_message"] = ([str(m) for m in t.table.message] if t is not None
                               else ["not asked for"] * n_pts)
    unit = float(amp) if amp is not None else float("nan")
    kind = envelope.adaptive_spring(unit, order) if machine.adaptive else None
    preset = 4 * unit / order if machine.adaptive else float("nan")
    saving = (out["none_energy"] - out["adaptive_energy"]) / machine.revolutions
    cycle = 60.0 / np.array([c.rpm for c in configs(machine, NoSpring(order))])
    breakeven = np.array([breakeven_time(preset, s, t) if s > 0 else np.inf
                          for s, t in zip(saving, cycle, strict=True)])
    design = [np.asarray(r.design) if r is not None else np.full(2, np.nan)
              for r in res["adaptive"]]
    fe_len, fe_j = (fe_unit(unit) if machine.adaptive and fe_unit is not None
                    else (float("nan"), float("nan")))
    angle, j_load, t_load = _load_curves(machine)
    ok_all = out["none_success"] & out["adaptive_success"]
    show = int(np.argmax(ok_all)) if np.any(ok_all) else 0
    n_show = max((r.torque.size for c in CASES for r in [res[c][show]] if r is not None),
                 default=0)

    def traj(c: str) -> np.ndarray:
        r = res[c][show]
        return np.asarray(r.torque, float) if r is not None else np.full(n_show, np.nan)

    base = res["none"][show]
    empty = np.zeros(0)
    result = DesignRun(
        rpm=np.array([c.rpm for c in configs(machine, NoSpring(order))]),
        theta_init=np.array([c.theta_init for c in configs(machine, NoSpring(order))]),
        weights=np.asarray(machine.weights, float) / sum(machine.weights), **out,
        sine_amplitude=_column(res["sine"], "amplitude"), sine_phase=_column(res["sine"], "phase"),
        phi1=np.array([_wrapped(d[0], order) for d in design]),
        phi2=np.array([_wrapped(d[1], order) for d in design]),
        resultant=_column(res["adaptive"], "amplitude"),
        resultant_phase=_column(res["adaptive"], "phase"),
        saving_per_rev=saving, breakeven=breakeven, unit_amplitude=unit, sized=bool(sized),
        sizing_amplitudes=sizing.amplitudes if sizing else empty,
        sizing_mean_rms=sizing.mean_rms if sizing else empty,
        sizing_worst_rms=sizing.worst_rms if sizing else empty,
        sizing_worst_ratio=sizing.worst_ratio if sizing else empty,
        rotor_inertia=float(cast(float, kind.rotor_inertia)) if kind else float("nan"),
        preset_energy=float(preset), fe_length=fe_len,
        fe_rotor_inertia=2 * fe_j, angle=angle, load_inertia=np.asarray(j_load, float),
        load_torque=np.asarray(t_load, float), show=show,
        time=np.asarray(base.time, float) if base is not None else empty,
        omega=np.asarray(base.omega, float) if base is not None else empty,
        none_torque=traj("none"), sine_torque=traj("sine"), adaptive_torque=traj("adaptive"))
    return result, res


def failures(result: DesignRun) -> list[str]:
    """One line per failed point and case: the point (rpm, theta_init) and the reason
    (the binding limit named by :mod:`ams.ocp.diagnose`, or IPOPT's status)."""
    lines = []
    for c in CASES:
        for i, ok in enumerate(getattr(result, f"{c}_success")):
            msg = getattr(result, f"{c}_message")[i]
            if not ok and msg != "not asked for":
                lines.append(f"point {i} (rpm = {result.rpm[i]:g}, theta_init = "
                             f"{result.theta_init[i]:g} rad), {c}: {msg}")
    return lines

