"""Results of the convex-sizing chapter, Level 2: the certified lower bound on the
periodic co-design (:mod:`ams.convex.path`) beside the periodic IPOPT problems it
certifies (:mod:`ams.convex.periodic`), on several instances, under grid refinement,
with bound tightening, and the periodic cost against the spring amplitude.

Every result is cached (``ams.repro.cache``) keyed by its inputs and the source of the
modules it depends on.
"""

from __future__ import annotations

import dataclasses
import functools
import time
from dataclasses import dataclass

import numpy as np
from tqdm import tqdm

from ...convex import feasible_sets, fixed_motion, path
from ...convex import periodic as periodic_ocp
from ...convex.periodic import PeriodicConfig
from ...core import metrics, stagewise
from ...drivetrain import linkage
from ...drivetrain import model as drivetrain
from ...repro import cache
from ...springs import kinds as springs
from ...springs.kinds import AdaptiveSpring, NoSpring, PrototypeSpring
from .. import fixed_spring

MODEL = (drivetrain, linkage, springs, metrics, periodic_ocp, stagewise, feasible_sets,
         fixed_motion)
#: Grid of the Level-2 instances (crank-angle intervals per revolution).
POINTS = 500


def sine_inertia() -> float:
    """The held spring-rotor inertia (kg m^2) of the sine instances: Eq. 6 at the
    Table 3 co-design's amplitude (the NLP's own value)."""
    return float(fixed_spring.table3()[1].spring_inertia)


def instances() -> dict[str, PeriodicConfig]:
    """The Level-2 instances by label (periodic cycle, K = POINTS)."""
    j = sine_inertia()
    base = PeriodicConfig(points=POINTS, spring_inertia=j)
    return {
        "sine, 600 RPM": base,
        "sine, 400 RPM": dataclasses.replace(base, rpm=400.0),
        "sine, 600 RPM, theta_init = pi": dataclasses.replace(base, theta_init=float(np.pi)),
        "sine, 600 RPM, theta_init = 1.0": dataclasses.replace(base, theta_init=1.0),
        "no spring, 600 RPM": PeriodicConfig(points=POINTS, spring=NoSpring()),
        "adaptive (2 x 10 N m, disk), 600 RPM": PeriodicConfig(
            points=POINTS, spring=AdaptiveSpring(2, unit_amplitude=10.0)),
        "prototype (hull), 600 RPM": PeriodicConfig(points=POINTS, spring=PrototypeSpring()),
    }


# ------------------------------------------------------------------ Level 2
@dataclass
class Level2Row:
    """One Level-2 instance (costs in N^2 m^2 s, RMS in N m, times in s, gaps in %):
    the bound (and that of the loose free-surrogate form), the cost of the relaxation's
    spring re-solved with IPOPT on the grid, the same-grid and the time-domain IPOPT
    optima, and their springs (amplitude N m, phase rad)."""

    label: str
    rpm: float
    bound: float
    bound_free: float
    recovered: float
    grid: float
    time_domain: float
    gap: float
    rms_grid: float
    rms_time: float
    amplitude_relaxed: float
    phase_relaxed: float
    amplitude_grid: float
    phase_grid: float
    amplitude_time: float
    phase_time: float
    time_bound: float
    time_grid: float
    time_time: float


def _level2(label: str, cfg: PeriodicConfig) -> Level2Row:
    sset = feasible_sets.spring_set(cfg.spring, cfg.amplitude_max)
    grid = periodic_ocp.solve_grid(cfg)
    td = periodic_ocp.solve_time_domain(cfg)
    path.solve_bound(cfg, sset)  # build once, time the solve
    b = path.solve_bound(cfg, sset)
    free = path.solve_bound(cfg, sset, surrogate="free")
    recovered = grid.cost
    if sset.size:
        p0, p1 = (float(x) for x in b.design)
        fixed = dataclasses.replace(cfg, design=(p0, p1), spring_inertia=cfg.held_inertia())
        recovered = periodic_ocp.solve_grid(fixed).cost
    amp, ph = periodic_ocp.resultant(b.design, cfg.spring) if sset.size else (0.0, 0.0)
    return Level2Row(
        label=label, rpm=cfg.rpm, bound=b.bound, bound_free=free.bound,
        recovered=recovered, grid=grid.cost, time_domain=td.cost,
        gap=100 * (grid.cost - b.bound) / grid.cost,
        rms_grid=grid.rms, rms_time=td.rms, amplitude_relaxed=amp, phase_relaxed=ph,
        amplitude_grid=grid.amplitude, phase_grid=grid.phase, amplitude_time=td.amplitude,
        phase_time=td.phase, time_bound=b.solve_time, time_grid=grid.solve_time,
        time_time=td.solve_time)


def level2_rows(recompute: bool = False) -> list[Level2Row]:
    """Every Level-2 instance."""
    return [cache.get_or_compute(
        "convex_level2", functools.partial(_level2, label, cfg),
        {"label": label, "config": cfg}, Level2Row, code=(*MODEL, path), recompute=recompute)
        for label, cfg in instances().items()]


@dataclass
class TightBound:
    """Bound tightening on the 600 RPM sine instance: node bands of beta, the
    tightened bound and its gap (%) to the same-grid IPOPT cost, the cap's feasible
    cost and margin, and the wall time (s) of the 2 K tightening solves."""

    beta_lo: np.ndarray
    beta_hi: np.ndarray
    bound: float
    gap: float
    feasible_cost: float
    margin: float
    wall: float


def tightened_bound(recompute: bool = False) -> TightBound:
    """Tighten the node speed bands of the 600 RPM sine instance with the cost
    capped at the same-grid IPOPT cost times 1 + 1e-4, then re-bound."""
    label, cfg = next(iter(instances().items()))
    margin = 1e-4

    def compute() -> TightBound:
        sset = feasible_sets.spring_set(cfg.spring, cfg.amplitude_max)
        grid = periodic_ocp.solve_grid(cfg)
        t0 = time.perf_counter()
        lo, hi = path.tighten(cfg, sset, grid.cost, margin=margin, progress=True)
        wall = time.perf_counter() - t0
        b = path.solve_bound(cfg, sset, beta_lo=lo, beta_hi=hi)
        return TightBound(lo, hi, b.bound, 100 * (grid.cost - b.bound) / grid.cost, grid.cost,
                          margin, wall)

    return cache.get_or_compute("convex_tightened", compute,
                                {"label": label, "config": cfg, "margin": margin}, TightBound,
                                code=(*MODEL, path), recompute=recompute)


@dataclass
class Refinement:
    """Grid refinement at 600 RPM, sine: bound and same-grid IPOPT cost per K;
    time-domain IPOPT cost per sample time (s)."""

    points: np.ndarray
    bound: np.ndarray
    grid: np.ndarray
    solve_time: np.ndarray
    sample_time: np.ndarray
    time_domain: np.ndarray


def refinement(recompute: bool = False) -> Refinement:
    """Refine the crank-angle grid (K = 125..2000) and the time step (Ts = 1/1000
    .. 1/8000 s) of the 600 RPM sine instance."""
    base = instances()["sine, 600 RPM"]
    ks, tss = (125, 250, 500, 1000, 2000), (1 / 1000, 1 / 2000, 1 / 4000, 1 / 8000)

    def compute() -> Refinement:
        sset = feasible_sets.spring_set(base.spring)
        b, g, t = [], [], []
        for k in tqdm(ks, desc="refinement"):
            cfg = dataclasses.replace(base, points=k)
            path.solve_bound(cfg, sset)
            r = path.solve_bound(cfg, sset)
            b.append(r.bound)
            t.append(r.solve_time)
            g.append(periodic_ocp.solve_grid(cfg).cost)
        td = [periodic_ocp.solve_time_domain(dataclasses.replace(base, sample_time=ts)).cost
              for ts in tss]
        return Refinement(np.array(ks), np.array(b), np.array(g), np.array(t), np.array(tss),
                          np.array(td))

    return cache.get_or_compute("convex_refinement", compute,
                                {"config": base, "points": ks, "sample_times": tss},
                                Refinement, code=(*MODEL, path), recompute=recompute)


@dataclass
class CostCurve:
    """Periodic (same-grid IPOPT) cost against a fixed sine amplitude (N m), phase
    free, 600 RPM; ``phase`` (rad) the best phase at each A."""

    amplitude: np.ndarray
    cost: np.ndarray
    rms: np.ndarray
    phase: np.ndarray


def cost_curve(recompute: bool = False) -> CostCurve:
    """The periodic problem's cost against A (the bound certifies cost, not A)."""
    base = instances()["sine, 600 RPM"]
    amps = tuple(float(a) for a in np.linspace(0.0, 24.0, 13))

    def compute() -> CostCurve:
        cost, rms, phase = [], [], []
        for a in tqdm(amps, desc="cost against A"):
            cfg = dataclasses.replace(base, amplitude_min=a, amplitude_max=max(a, 1e-9))
            r = periodic_ocp.solve_grid(cfg)
            cost.append(r.cost)
            rms.append(r.rms)
            phase.append(r.phase)
        return CostCurve(np.array(amps), np.array(cost), np.array(rms), np.array(phase))

    return cache.get_or_compute("convex_cost_curve", compute, {"config": base, "amps": amps},
                                CostCurve, code=MODEL, recompute=recompute)


def flat_range(curve: CostCurve, tolerance: float = 0.02) -> tuple[float, float]:
    """Smallest and largest sampled amplitude (N m) whose periodic RMS torque is within
    ``tolerance`` (relative) of the lowest one."""
    near = curve.amplitude[curve.rms <= (1 + tolerance) * np.min(curve.rms)]
    return float(near.min()), float(near.max())


def table3_cost_split() -> dict[str, dict[str, float]]:
    """Share of the Table 3 solutions' ``int u^2 dt`` in the first revolution (ramp up),
    the eight middle ones and the last (ramp down), and the RMS torque (N m) of the
    middle revolutions, for "no spring" and "spring" (from the cached solutions)."""
    out = {}
    for name, r in zip(("no spring", "spring"), fixed_spring.table3(), strict=True):
        th, u = r.theta[:-1], r.torque
        first, last = th < 2 * np.pi, th > 2 * np.pi * (r.config["revolutions"] - 1)
        mid = ~(first | last)
        total = float(np.sum(u * u))
        out[name] = {"first": float(np.sum(u[first] ** 2)) / total,
                     "middle": float(np.sum(u[mid] ** 2)) / total,
                     "last": float(np.sum(u[last] ** 2)) / total,
                     "rms_middle": metrics.rms(u[mid])}
    return out


def periodic_rms(cost: float, rpm: float, revolutions: int = 1) -> float:
    """RMS torque (N m) of a periodic cost ``int u^2 dt`` (N^2 m^2 s) over the cycle
    time of ``revolutions`` turns at ``rpm``: sqrt(cost / T)."""
    return float(np.sqrt(cost / (revolutions * 60.0 / rpm)))


# ------------------------------------------------------------------ scorecard
def scorecard_values(recompute: bool = False) -> dict[str, float]:
    """Our values for the Level-2 ``convex.*`` rows of ``data/verification_targets.toml``."""
    rows = level2_rows(recompute)
    return {
        "convex.gap_600": rows[0].gap,
        "convex.gap_600_tightened": tightened_bound(recompute).gap,
        "convex.bound_excess": 100 * max((r.bound - r.grid) / r.grid for r in rows),
    }


def reproduce() -> None:
    """Recompute every cached Level-2 result of this chapter."""
    level2_rows(recompute=True)
    refinement(recompute=True)
    cost_curve(recompute=True)
    tightened_bound(recompute=True)
