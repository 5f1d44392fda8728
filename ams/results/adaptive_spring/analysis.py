"""What the adaptive-spring chapter says about its cached results (no computation of
its own): how the optimal spring phase follows the initial crank angle, and where the
two units are fully aligned. Reads :mod:`ams.results.adaptive_spring`."""

from __future__ import annotations

import numpy as np

from .. import adaptive_spring as ad


def phase_tracking() -> dict[str, float]:
    """The resultant phase (rad) of the theta_init sweep unwrapped over its period
    (``pi`` for n = 2) and fitted by a line against theta_init (rad): ``slope``
    (dimensionless; 1 means the spring's phase on the motor axle moves one for one
    with theta_init, as it must for a load that only depends on the linkage angle),
    ``offset`` (rad) and the largest deviation from the line, ``deviation`` (rad)."""
    th = ad.theta_sweep()
    n = 2
    period = 2 * np.pi / n
    phase = np.unwrap(th.phase * n) / n
    slope, offset = np.polyfit(th.x, phase, 1)
    return {"slope": float(slope), "offset": float(offset),
            "deviation": float(np.max(np.abs(phase - (slope * th.x + offset)))),
            "period": period}


def saturated_points(within: float = 1e-3) -> list[float]:
    """theta_init values (rad) of the sweep at which the resultant amplitude is at the
    adaptive spring's reach 2A (N m, within ``within`` relative): both units aligned."""
    th = ad.theta_sweep()
    reach = 2 * ad.UNIT_AMPLITUDE
    return [float(x) for x, a in zip(th.x, th.amplitude, strict=True)
            if a >= reach * (1 - within)]


def scorecard_values(recompute: bool = False) -> dict[str, float]:
    """No scorecard rows: the chapter's numbers are ``ams.results.adaptive_spring``'s."""
    return {}


def reproduce() -> None:
    """Nothing to recompute: this module only reads cached results."""
