"""One adaptive spring for a whole operating envelope: size the unit amplitude A
shared by every operating point (Sec. 3.4 picks A = 10 N m by hand).

Every point of the envelope (an rpm and a theta_init) gets its own unit angles and
motor torques; only A is shared. We search A from the outside: for each candidate
A each point is solved as the co-design OCP of Eq. 7-9 with the adaptive spring of
Eq. 4 at that A (unit phases free, rotor inertia of two units by Eq. 6). The outer
problem is one dimensional and cheap to tabulate, each inner problem is exactly the
paper's OCP, and a point that fails stays a failed point instead of blocking a
coupled NLP of all points (one multi-scenario NLP over every point's horizon).

Each point climbs the ladder of candidate amplitudes (:func:`.climb`): at the
smallest A its multistart's starts are solved one by one (``ams.ocp.solve_starts``);
at each next A every start's solution is carried on with its unit angles, and the
best solution so far with the unit angles turned so that the larger units give the
same resultant (Eq. 4 inverse, :func:`carry_over`), a spring torque the larger A can
always reach, so the tabulated RMS cannot rise with A by more than what the larger
rotor inertia costs; a path that fails restarts cold from its start design. A
carried-on start begins near its optimum, so it takes fewer iterations than a cold
one; it can miss an optimum that only a cold start finds, and
``method="multistart"`` runs the cold multistart at every amplitude instead (how the
two compare on the chapter's envelope is a result,
:func:`ams.results.adaptive_spring.ladder_gap`).
Each point's ladder is one joblib task, cached under ``envelope_ladder``; the points
without spring go through :func:`~ams.adaptive.run`.

Figures of the envelope for each A: the weighted mean and the worst-case RMS motor
torque (N m), the worst ratio to the point's no-spring RMS, whether every point is
better than without a spring (the guarantee set of A, as in Yang, Dickens,
Schmiedeler and Bolivar-Nieto's parallel-spring sizing across tasks), and the magnet
energy and rotor inertia of the two units (Eq. 6) as the magnet cost.
"""

from __future__ import annotations

import dataclasses
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from joblib import Parallel, delayed
from tqdm import tqdm

from .. import ocp
from ..core.checks import (
    check_bool,
    check_choice,
    check_instance,
    check_integer,
    check_number,
    check_sequence,
    check_vector,
)
from ..core.params import Setup, setup_or_default
from ..core.workers import die_with_parent
from ..ocp import OcpConfig, OcpResult
from ..ocp.guess import start_designs
from ..repro import cache
from ..springs.adaptive import adaptive_phases
from ..springs.inertia import magnet_energy, rotor_inertia
from ..springs.kinds import AdaptiveSpring, NoSpring
from ..springs.sine import check_amplitude
from . import sweep
from .points import MODEL_CODE, PointStore


def adaptive_spring(unit_amplitude: float, order: int = 2) -> AdaptiveSpring:
    """The adaptive spring of Eq. 4 with units of ``unit_amplitude`` (N m) and the
    rotor inertia of two such units by Eq. 6 (kg m^2)."""
    check_amplitude(unit_amplitude, "unit_amplitude")
    inertia = 2 * float(rotor_inertia(unit_amplitude, order))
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


#: How :func:`.climb` finds each point's solution at each amplitude after the first.
METHODS = ("ladder", "multistart")


def carry_over(point: OcpConfig, kind: AdaptiveSpring, prev: OcpResult,
               setup: Setup | None = None, keep: bool = True) -> OcpResult | None:
    """Solve ``point`` with the spring ``kind`` warm-started from ``prev``, a solution
    with a smaller (or equal) unit amplitude. ``keep``: with the unit angles turned so
    that the units of ``kind`` give the same resultant (Eq. 4 inverse; capped at 2A):
    that spring torque stays reachable, so this start can only help; else with
    ``prev``'s unit angles (the resultant grows with the units). None if the solve
    fails."""
    design = np.asarray(prev.design, float)
    if keep:
        c = min(float(prev.amplitude), 2 * kind.unit_amplitude)
        design = np.array(adaptive_phases(c, float(prev.phase), kind.unit_amplitude,
                                                  kind.order))
    config = dataclasses.replace(point, spring=kind, design=None)
    try:
        return ocp.solve(config, setup, warm_start=dataclasses.replace(prev, design=design))
    except (ocp.OcpSolveError, ValueError):
        return None


@dataclass
class AmplitudeLadder:
    """One point up the ladder of unit amplitudes (see :func:`.climb`), per amplitude
    (K,): ``rms`` (N m) and ``cost`` of the best solution (NaN where every solve
    failed), ``design`` (K, 2) its unit angles (rad), ``alive`` the paths (one per
    start of the multistart) that solved, ``restarts`` the paths restarted cold,
    ``iterations`` IPOPT iterations of all solves; ``solves`` OCP solves in all,
    ``wall`` (s)."""

    rms: np.ndarray
    cost: np.ndarray
    design: np.ndarray
    alive: np.ndarray
    restarts: np.ndarray
    iterations: np.ndarray
    solves: int
    wall: float


def _paths(config: OcpConfig, kind: AdaptiveSpring, paths: list, setup: Setup | None,
           compile: bool, cold: bool) -> tuple[list[OcpResult | None], int]:
    """The paths at ``config``'s amplitude: each carried on with its unit angles
    (``keep=False``), or restarted cold from its start design where it failed or
    ``cold``; and the number of cold restarts."""
    carried = [None if cold or prev is None else carry_over(config, kind, prev, setup, False)
               for prev in paths]
    starts = start_designs(config)
    carried += [None] * (len(starts) - len(carried))
    lost = [j for j, r in enumerate(carried) if r is None]
    if lost:
        for j, r in zip(lost, ocp.solve_starts(config, setup, compile,
                                               [starts[j] for j in lost]), strict=True):
            carried[j] = r
    return carried, len(lost)


def climb(point: OcpConfig, amplitudes: Sequence[float], setup: Setup | None = None,
          compile: bool = True, method: str = "ladder") -> AmplitudeLadder:
    """Solve ``point`` with the adaptive spring at each of the increasing unit
    ``amplitudes`` (N m). At the first, each start of the multistart on its own
    (``ams.ocp.solve_starts``: the best is the multistart's solution). At each next
    one, the previous best carried over with the same resultant (:func:`carry_over`,
    ``keep=True``: the RMS cannot rise with A by more than the larger rotor inertia
    costs), and with ``method`` "ladder" each start's path carried on with its unit
    angles (restarted cold from its start design if it fails), with "multistart" a
    cold multistart; the best of these solves is the point's solution there."""
    die_with_parent()  # a worker never outlives the run
    amps = np.asarray(amplitudes, dtype=float)
    order = point.spring.main_order if isinstance(point.spring, AdaptiveSpring) else 2
    t0 = time.perf_counter()
    k_n = amps.size
    rms, cost = np.full(k_n, np.nan), np.full(k_n, np.nan)
    design = np.full((k_n, 2), np.nan)
    alive, restarts, iterations = (np.zeros(k_n, int) for _ in range(3))
    paths: list[OcpResult | None] = []
    best: OcpResult | None = None
    solves = 0
    for k, a in enumerate(amps):
        kind = adaptive_spring(float(a), order)
        config = dataclasses.replace(point, spring=kind, design=None)
        cold = k == 0 or method == "multistart"
        paths, restarts[k] = _paths(config, kind, paths, setup, compile, cold)
        solves += len(paths)
        candidates = [r for r in paths if r is not None]
        alive[k] = len(candidates)
        if best is not None:
            solves += 1
            kept = carry_over(config, kind, best, setup, True)
            candidates += [kept] if kept is not None else []
        iterations[k] = sum(r.iterations for r in candidates)
        best = min(candidates, key=lambda r: r.cost) if candidates else None
        if best is not None:
            rms[k], cost[k], design[k] = best.rms, best.cost, best.design
    restarts[0] = 0
    return AmplitudeLadder(rms=rms, cost=cost, design=design, alive=alive,
                           restarts=restarts, iterations=iterations, solves=solves,
                           wall=time.perf_counter() - t0)


def size_amplitude(points: Sequence[OcpConfig], amplitudes: Sequence[float],
                   weights: Sequence[float] | None = None, setup: Setup | None = None,
                   jobs: int = 1, root: Path | None = None, recompute: bool = False,
                   progress: bool = True, method: str = "ladder") -> EnvelopeSizing:
    """Tabulate the envelope's figures (see :class:`EnvelopeSizing`) over the candidate
    unit amplitudes (N m). ``points``: the operating points (their spring is replaced);
    ``weights``: of the points in the mean (default equal). Each point climbs the
    ladder of amplitudes (:func:`.climb` with ``method``, one joblib task per point,
    ``jobs`` at once) and is solved without spring (:func:`~ams.adaptive.run`); both are
    cached under ``root`` (default :func:`ams.repro.cache.user_cache`; ``recompute``:
    solve again)."""
    check_sequence("points", points, OcpConfig)
    root = cache.user_cache() if root is None else root
    amps = check_vector("amplitudes (N m)", amplitudes, min_size=2)
    if np.any(amps <= 0) or np.any(np.diff(amps) <= 0):
        raise ValueError(f"amplitudes must be increasing values > 0 (N m), got {amps!r}")
    w = (np.full(len(points), 1.0) if weights is None
         else check_vector("weights", weights, size=len(points), non_negative=True))
    if w.sum() <= 0:
        raise ValueError(f"weights must have a positive sum, got {weights!r}")
    for name, flag in (("recompute", recompute), ("progress", progress)):
        check_bool(name, flag)
    jobs = check_integer("jobs", jobs, low=1, high=sweep.MAX_TASKS)
    check_choice("method", method, METHODS)
    w = w / w.sum()
    s = setup_or_default(setup)
    order = points[0].spring.main_order if isinstance(points[0].spring, AdaptiveSpring) else 2
    adaptive_spring(float(amps[-1]), order)  # the largest rotor must exist (Eq. 6)

    none = sweep.run([dataclasses.replace(p, spring=NoSpring(order), design=None)
                      for p in points], setup=s, jobs=jobs, chains=len(points), root=root,
                     recompute=recompute, progress=progress)
    store = PointStore(s, Path(root), (*MODEL_CODE, sys.modules[__name__]))
    inputs = [{"point": dataclasses.replace(p, spring=adaptive_spring(amps[0], order),
                                            design=None),
               "amplitudes": amps, "setup": s, "method": method} for p in points]
    ladders = [None if recompute else store.get("envelope_ladder", x, AmplitudeLadder)
               for x in inputs]
    # the longest horizons (lowest speeds) first, so that no long task runs alone last
    todo = sorted((i for i, lad in enumerate(ladders) if lad is None),
                  key=lambda i: -points[i].n)
    bar = tqdm(total=len(points), desc="envelope points", disable=not progress,
               initial=len(points) - len(todo))
    parallel = Parallel(n_jobs=jobs, return_as="generator")
    for i, lad in zip(todo, parallel(delayed(climb)(inputs[i]["point"], amps, s, True, method)
                                     for i in todo), strict=True):
        store.put("envelope_ladder", inputs[i], lad)
        ladders[i] = lad
        bar.update()
    bar.close()
    done = [lad for lad in ladders if lad is not None]  # every point's ladder, in order
    rms = np.array([lad.rms for lad in done]).T
    rms_none = np.array([np.nan if r is None else r.rms for r in none.results])
    ratio = rms / rms_none[None, :]
    failed = np.sum(~np.isfinite(rms), axis=1)
    return EnvelopeSizing(
        amplitudes=amps, rpm=np.array([p.rpm for p in points]),
        theta_init=np.array([p.theta_init for p in points]), weights=w, rms=rms,
        rms_none=rms_none, mean_rms=np.sum(w[None, :] * rms, axis=1),
        worst_rms=np.max(rms, axis=1), worst_ratio=np.max(ratio, axis=1),
        all_better=(failed == 0) & np.all(ratio < 1.0, axis=1),
        magnet_energy=np.array([2 * float(magnet_energy(a, order)) for a in amps]),
        rotor_inertia=np.array([adaptive_spring(a, order).rotor_inertia for a in amps]),
        failed=failed, solves=int(none.solved + sum(done[i].solves for i in todo)))


def knee(sizing: EnvelopeSizing, within: float = 0.01) -> float:
    """The smallest unit amplitude (N m) whose mean RMS is within ``within`` (a
    fraction) of the best mean RMS of the table, by linear interpolation between the
    tabulated amplitudes: the amplitude the envelope asks for when magnets cost."""
    check_instance("sizing", sizing, EnvelopeSizing)
    if not 0 < check_number("within (fraction)", within, at_most=1.0) < 1:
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
