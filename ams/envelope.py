"""One adaptive spring for a whole operating envelope: size the unit amplitude A
shared by every operating point (Sec. 3.4 picks A = 10 N m by hand).

Every point of the envelope (an rpm and a theta_init) gets its own unit angles and
motor torques; only A is shared. We search A from the outside: for each candidate
A the points are solved as the co-design OCP of Eq. 7-9 with the adaptive spring
of Eq. 4 at that A (unit phases free, rotor inertia of two units by Eq. 6), through
the sweep engine (warm starts, per-point cache, parallel). The outer problem is one
dimensional and cheap to tabulate, each inner problem is exactly the paper's OCP,
and a point that fails stays a failed point instead of blocking a coupled NLP of
all points (which a multi-scenario NLP over 32 horizons of 2100 samples would be).

Figures of the envelope for each A: the weighted mean and the worst-case RMS motor
torque (N m), the worst ratio to the point's no-spring RMS, whether every point is
better than without a spring (the guarantee set of A, as in Yang, Dickens,
Schmiedeler and Bolivar-Nieto's parallel-spring sizing across tasks), and the magnet
energy and rotor inertia of the two units (Eq. 6) as the magnet cost.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from joblib import Parallel, delayed

from . import cache, ocp, springs, sweep
from .checks import check_instance, check_number, check_sequence, check_vector
from .ocp import OcpConfig, OcpResult
from .params import Setup
from .spring_kinds import AdaptiveSpring, NoSpring

__all__ = ["EnvelopeSizing", "adaptive_spring", "knee", "neighbour_order", "size_amplitude"]


def adaptive_spring(unit_amplitude: float, order: int = 2) -> AdaptiveSpring:
    """The adaptive spring of Eq. 4 with units of ``unit_amplitude`` (N m) and the
    rotor inertia of two such units by Eq. 6 (kg m^2)."""
    springs.check_amplitude(unit_amplitude, "unit_amplitude")
    inertia = 2 * float(springs.rotor_inertia(unit_amplitude, order))
    if inertia > 1.0:
        raise ValueError(f"unit_amplitude = {unit_amplitude!r} N m needs a rotor of {inertia:.3g} "
                         "kg m^2 by Eq. 6, beyond any spring of this kind (at most 1 kg m^2)")
    return AdaptiveSpring(order=order, unit_amplitude=float(unit_amplitude),
                          rotor_inertia=inertia)


@dataclass
class EnvelopeSizing:
    """The envelope sizing: ``amplitudes`` (K,) candidate unit amplitudes A (N m);
    ``rpm``, ``theta_init`` (P,) the points (RPM, rad) and ``weights`` (P,) their
    weights (sum 1); ``rms`` (K, P) RMS motor torque (N m, NaN where a point failed)
    and ``rms_none`` (P,) without spring; ``mean_rms``, ``worst_rms`` (K,) the
    weighted mean and the largest RMS over the points (N m); ``worst_ratio`` (K,) the
    largest ``rms / rms_none``; ``all_better`` (K,) every point solved and better than
    without spring; ``magnet_energy`` (K,) of the two units (J, Eq. 6's ``E_magnet``)
    and ``rotor_inertia`` (K,) (kg m^2); ``failed`` (K,) failed points per A;
    ``solves`` OCP solves run when it was computed."""

    amplitudes: np.ndarray
    rpm: np.ndarray
    theta_init: np.ndarray
    weights: np.ndarray
    rms: np.ndarray
    rms_none: np.ndarray
    mean_rms: np.ndarray
    worst_rms: np.ndarray
    worst_ratio: np.ndarray
    all_better: np.ndarray
    magnet_energy: np.ndarray
    rotor_inertia: np.ndarray
    failed: np.ndarray
    solves: int


def _check_points(points: Sequence[OcpConfig], amplitudes: np.ndarray,
                  weights: np.ndarray) -> None:
    check_sequence("points", points, OcpConfig)
    if not points or not all(isinstance(p, OcpConfig) for p in points):
        raise ValueError(f"points must be a non-empty sequence of OcpConfig, got {points!r}")
    if amplitudes.ndim != 1 or amplitudes.size < 2 or not np.all(np.isfinite(amplitudes)) \
            or np.any(amplitudes <= 0) or np.any(np.diff(amplitudes) <= 0):
        raise ValueError(f"amplitudes must be at least two increasing finite values > 0 "
                         f"(N m), got {amplitudes!r}")
    if weights.shape != (len(points),) or not np.all(np.isfinite(weights)) \
            or np.any(weights < 0) or weights.sum() <= 0:
        raise ValueError(f"weights must be {len(points)} finite values >= 0 with a positive "
                         f"sum, got {weights!r}")


def _carry_over(point: OcpConfig, kind: AdaptiveSpring, prev: OcpResult | None,
                setup: Setup | None) -> OcpResult | None:
    """Solve ``point`` with the spring ``kind`` warm-started from ``prev``, a solution
    with a smaller unit amplitude, with the unit angles turned so that the larger
    units give the same resultant (Eq. 4 inverse): that spring torque stays reachable,
    so this start can only help. None if there is no ``prev`` or the solve fails."""
    if prev is None:
        return None
    c = min(float(prev.amplitude), 2 * kind.unit_amplitude)
    design = np.array(springs.adaptive_phases(c, float(prev.phase), kind.unit_amplitude,
                                              kind.order))
    config = dataclasses.replace(point, spring=kind, design=None)
    try:
        return ocp.solve(config, setup, warm_start=dataclasses.replace(prev, design=design))
    except (ocp.OcpSolveError, ValueError):
        return None


def neighbour_order(points: Sequence[OcpConfig]) -> list[int]:
    """The order in which the envelope's points are solved: by speed, and at each
    speed by initial angle, ascending and descending in turn (a snake), so that each
    point of a warm-start chain follows a neighbour: the same horizon N at the next
    angle, or the same angle at the next speed. (Warm starts across both, e.g. from
    600 RPM at one angle to 300 RPM at the next, took hundreds of iterations or
    failed.)"""
    check_sequence("points", points, OcpConfig)
    speeds = sorted({float(p.rpm) for p in points})
    order: list[int] = []
    for k, rpm in enumerate(speeds):
        at = sorted((i for i, p in enumerate(points) if float(p.rpm) == rpm),
                    key=lambda i: float(points[i].theta_init))
        order += at if k % 2 == 0 else at[::-1]
    return order


def size_amplitude(points: Sequence[OcpConfig], amplitudes: Sequence[float],
                   weights: Sequence[float] | None = None, setup: Setup | None = None,
                   jobs: int = 1, root: Path = cache.RESULTS, recompute: bool = False,
                   progress: bool = True, chains: int | None = None) -> EnvelopeSizing:
    """Tabulate the envelope's figures (see :class:`EnvelopeSizing`) over the candidate
    unit amplitudes (N m). ``points``: the operating points (their spring is replaced);
    ``weights``: of the points in the mean (default equal); the points are solved by
    :func:`ams.sweep.run` with ``jobs`` parallel tasks in ``chains`` warm-start chains
    (None: one per task; ``len(points)``: every point a cold multistart) and cached
    under ``root``, and each point is also solved from its own solution at the previous
    amplitude (with the same resultant, see ``_carry_over``; ``jobs`` joblib tasks),
    keeping the better: a larger A reaches every spring a smaller one does, so the
    tabulated RMS cannot rise with A by more than what the
    larger rotor inertia costs."""
    check_sequence("points", points, OcpConfig)
    amps = check_vector("amplitudes (N m)", amplitudes, min_size=2)
    w = (np.full(len(points), 1.0) if weights is None
         else check_vector("weights", weights, size=len(points), non_negative=True))
    _check_points(points, amps, w)
    w = w / w.sum()
    order = points[0].spring.main_order if points[0].spring.name == "adaptive" else 2

    walk = neighbour_order(points)

    def run(kind) -> tuple[sweep.Sweep, list[OcpResult | None]]:
        """The sweep of every point with ``kind`` (solved in :func:`neighbour_order`)
        and its results in the order of ``points``."""
        configs = [dataclasses.replace(points[i], spring=kind, design=None) for i in walk]
        out = sweep.run(configs, setup=setup, jobs=jobs, chains=chains, root=root,
                        recompute=recompute, progress=progress)
        results: list[OcpResult | None] = [None] * len(points)
        for k, i in enumerate(walk):
            results[i] = out.results[k]
        return out, results

    none, none_results = run(NoSpring(order))
    solves = none.solved
    rms = np.full((amps.size, len(points)), np.nan)
    previous: list[OcpResult | None] = [None] * len(points)
    for k, a in enumerate(amps):
        kind = adaptive_spring(a, order)
        out, kept = run(kind)
        solves += out.solved
        carries = Parallel(n_jobs=jobs)(delayed(_carry_over)(points[i], kind, prev, setup)
                                        for i, prev in enumerate(previous))
        for i, carried in enumerate(carries):
            solves += carried is not None
            if carried is not None and (kept[i] is None or carried.cost < kept[i].cost):
                kept[i] = carried
        rms[k] = [r.rms if r is not None else np.nan for r in kept]
        previous = kept
    rms_none = np.array([np.nan if r is None else r.rms for r in none_results])
    ratio = rms / rms_none[None, :]
    failed = np.sum(~np.isfinite(rms), axis=1)
    return EnvelopeSizing(
        amplitudes=amps, rpm=np.array([p.rpm for p in points]),
        theta_init=np.array([p.theta_init for p in points]), weights=w, rms=rms,
        rms_none=rms_none, mean_rms=np.sum(w[None, :] * rms, axis=1),
        worst_rms=np.max(rms, axis=1), worst_ratio=np.max(ratio, axis=1),
        all_better=(failed == 0) & np.all(ratio < 1.0, axis=1),
        magnet_energy=np.array([2 * float(springs.magnet_energy(a, order)) for a in amps]),
        rotor_inertia=np.array([adaptive_spring(a, order).rotor_inertia for a in amps]),
        failed=failed, solves=int(solves))


def knee(sizing: EnvelopeSizing, within: float = 0.01) -> float:
    """The smallest unit amplitude (N m) whose mean RMS is within ``within`` (a
    fraction) of the best mean RMS of the table, by linear interpolation between the
    tabulated amplitudes: the amplitude the envelope asks for when magnets cost."""
    check_instance("sizing", sizing, EnvelopeSizing)
    check_number("within (fraction)", within, at_most=1.0)
    if not 0 < within < 1:
        raise ValueError(f"within must be a fraction in (0, 1), got {within!r}")
    mean = sizing.mean_rms
    if not np.all(np.isfinite(mean)):
        raise ValueError("the sizing has amplitudes with failed points; no knee")
    target = (1 + within) * np.min(mean)
    k = int(np.argmax(mean <= target))
    if k == 0:
        return float(sizing.amplitudes[0])
    a0, a1 = sizing.amplitudes[k - 1], sizing.amplitudes[k]
    m0, m1 = mean[k - 1], mean[k]
    return float(a0 + (a1 - a0) * (m0 - target) / (m0 - m1))
