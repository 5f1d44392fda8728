"""Level 1: spring sizing for a fixed motion, an exactly convex problem (Sec. 3.2,
Eq. 7b, 8a, 8c, 9).

Along a given motion (theta_k, omega_k) on the OCP's time grid, the trapezoidal step
of Eq. 7b fixes the motor torque of every interval once the spring is chosen:

    u_k = [ (omega_{k+1} - omega_k) / Ts - (Q_k / M_k + Q_{k+1} / M_{k+1}) / 2 ]
          / [ (1 / M_k + 1 / M_{k+1}) / 2 ],

with ``Q = T_spring(theta) - C omega - M'/2 omega^2`` (:func:`ams.convex.periodic_nlp.path_terms`).
The spring torque is linear in its Fourier coefficients c, so ``u = u0 + G c`` is
affine, provided the spring's rotor inertia in M is *held* at a given value (here it
is; it is not optimised, see :func:`torque_map`). Minimising the Eq. 8a cost
(``Ts sum u^2 + alpha Ts sum ((u_k - u_{k-1}) / Ts)^2``, the NLP's own), the peak
torque or the Eq. 9 energy (mechanical part linear, electrical part quadratic in u)
over c in a convex set (:mod:`ams.convex.feasible_sets`) under ``|u_k| <= T_max`` is
a convex program. Zero mean is structural: the basis has no constant term.

The problem is built once per motion with cvxpy parameters (DPP) for the limits, so
a sweep over torque limit, amplitude bounds or budget re-solves without re-compiling;
CLARABEL by default. A solve that does not end "optimal" raises
:class:`ConvexSolveError` with cvxpy's status.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import cvxpy as cp
import numpy as np
from scipy.optimize import minimize

from ..core import metrics
from ..core.checks import check_choice, check_instance, check_number, check_vector
from ..core.params import Setup, default_setup
from ..ocp import OcpResult
from ..ocp.problem import MAX_INTERVALS
from ..springs.prototype import PrototypeSpring
from .feasible_sets import (
    SpringSet,
    coefficient_basis,
    constraints,
    design_coefficients,
    recover,
    unit_phases_grid,
)
from .periodic_nlp import path_terms

OBJECTIVES = ("rms", "peak", "energy")
DEFAULT_SOLVER = "CLARABEL"


class ConvexSolveError(RuntimeError):
    """The convex solver did not return an optimum; ``status`` is cvxpy's status."""

    def __init__(self, status: str, message: str = "") -> None:
        super().__init__(f"convex solve failed: {status}{'; ' + message if message else ''}")
        self.status = status


@dataclass(frozen=True)
class Motion:
    """A fixed motion on a time grid: crank angle theta (N+1,) in rad and speed omega
    (N+1,) in rad/s at ``t_k = k Ts``; the drivetrain choices that place it on the
    linkage (theta_init in rad, branch, direction); alpha (s^2), the weight of the
    torque-rate term of Eq. 8a."""

    theta: np.ndarray
    omega: np.ndarray
    sample_time: float
    theta_init: float = 3.3
    branch: int = 1
    direction: int = 1
    alpha: float = 0.0

    def __post_init__(self) -> None:
        th = check_vector("theta (rad)", self.theta, min_size=3)
        check_vector("omega (rad/s)", self.omega, size=th.size)
        for name, value, kw in (("sample_time (s)", self.sample_time, {}),
                                ("theta_init (rad)", self.theta_init, {"positive": False}),
                                ("alpha (s^2)", self.alpha, {"allow_zero": True})):
            check_number(name, value, **kw)
        for name in ("branch", "direction"):
            check_choice(name, getattr(self, name), (1, -1))

    @property
    def n(self) -> int:
        """Number of intervals N."""
        return int(np.size(self.theta) - 1)


@dataclass
class SizingResult:
    """A Level-1 optimum. ``coefficients`` c (N m) over ``orders`` (the relaxed
    optimum); ``design`` and ``design_coefficients``: the spring recovered from c (equal
    to c on exact sets; for the prototype hull the best unit phases, see
    :func:`size_spring`); ``nearest_design``/``nearest_cost``: the design nearest to c
    in the torque metric ``||G (c' - c)||`` and its cost; ``torque`` (N,) in N m of the
    recovered spring; ``relaxed_cost`` and ``cost`` (recovered) in the objective's
    unit; RMS and peak in N m, Eq. 9 energy in J, all of the recovered spring."""

    objective: str
    orders: list
    coefficients: np.ndarray
    design: np.ndarray
    design_coefficients: np.ndarray
    torque: np.ndarray
    relaxed_cost: float
    cost: float
    nearest_design: np.ndarray
    nearest_cost: float
    rms: float
    peak: float
    energy: float
    amplitude: float
    phase: float
    status: str
    solver: str
    solve_time: float


#: Largest torque limit (N m) accepted: far above any drive here; beyond it the conic
#: solver's scaling breaks down (and it is most likely a unit slip).
MAX_TORQUE_LIMIT = 1e6


def motion_of(result) -> Motion:
    """The motion of an :class:`ams.ocp.OcpResult` (its theta, omega and settings)."""
    check_instance("result", result, OcpResult)
    cfg = result.config
    return Motion(theta=np.asarray(result.theta, float), omega=np.asarray(result.omega, float),
                  sample_time=float(cfg["sample_time"]), theta_init=float(cfg["theta_init"]),
                  branch=int(cfg["branch"]), direction=int(cfg["direction"]),
                  alpha=float(cfg["alpha"]))


def constant_speed_motion(rpm: float, revolutions: float = 1.0, sample_time: float = 5e-4,
                          theta_init: float = 3.3) -> Motion:
    """A cycle at constant speed ``rpm`` over ``revolutions`` turns (theta in rad)."""
    for name, value, positive in (("rpm (RPM)", rpm, True), ("revolutions", revolutions, True),
                                  ("sample_time (s)", sample_time, True),
                                  ("theta_init (rad)", theta_init, False)):
        check_number(name, value, positive=positive)
    if not 2 <= revolutions * 60.0 / rpm / sample_time <= MAX_INTERVALS:
        raise ValueError(f"revolutions = {revolutions!r} at rpm = {rpm!r} with sample_time = "
                         f"{sample_time!r} s must give between 2 and {MAX_INTERVALS} samples")
    w = rpm * 2 * np.pi / 60
    n = int(round(revolutions * 2 * np.pi / w / sample_time))
    t = sample_time * np.arange(n + 1)
    return Motion(theta=w * t, omega=np.full(n + 1, w), sample_time=sample_time,
                  theta_init=theta_init)


def torque_map(motion: Motion, orders: tuple[int, ...], inertia: float,
               setup: Setup | None = None) -> tuple[np.ndarray, np.ndarray]:
    """``(u0, G)`` with ``u = u0 + G c`` the motor torque (N m) of every interval along
    the motion for spring coefficients c (N m; see the module doc), with the spring's
    rotor inertia held at ``inertia`` (kg m^2)."""
    th, w, ts = np.asarray(motion.theta, float), np.asarray(motion.omega, float), motion.sample_time
    mass, dmass, damp = path_terms(th, motion.theta_init, inertia, motion.branch,
                                                motion.direction, setup)
    q0 = -damp * w - 0.5 * dmass * w * w
    inv = 1.0 / mass
    scale = 1.0 / (0.5 * (inv[:-1] + inv[1:]))
    u0 = scale * (np.diff(w) / ts - 0.5 * (q0[:-1] * inv[:-1] + q0[1:] * inv[1:]))
    basis = coefficient_basis(th, tuple(orders))
    g = -scale[:, None] * 0.5 * (basis[:-1] * inv[:-1, None] + basis[1:] * inv[1:, None])
    return u0, g


@dataclass
class SizingProblem:
    """A Level-1 problem for one motion, held inertia and spring set: the motion's
    torque map (u0, G) is built in as constants, the limits are cvxpy parameters
    (DPP), so a sweep over torque limit, amplitude bounds or budget re-solves the
    compiled problem."""

    sset: SpringSet
    objective: str
    problem: cp.Problem
    c: cp.Variable
    params: dict
    u0: np.ndarray
    g: np.ndarray


_PROBLEMS: dict = {}
#: Compiled Level-1 problems kept per process (most recent first out last).
MAX_PROBLEMS = 16


def sizing_problem(motion: Motion, sset: SpringSet, inertia: float, objective: str = "rms",
                   setup: Setup | None = None) -> SizingProblem:
    """Build (once per motion, inertia, set and objective; then reused) the DPP
    problem; parameters: torque_limit (N m), bounds (N m per order), budget (J)."""
    s = setup if setup is not None else default_setup()
    key = (np.asarray(motion.theta, float).tobytes(), np.asarray(motion.omega, float).tobytes(),
           motion.sample_time, motion.theta_init, motion.branch, motion.direction, motion.alpha,
           float(inertia), sset, objective, s)
    if key in _PROBLEMS:
        return _PROBLEMS[key]
    u0, g = torque_map(motion, sset.orders, inertia, s)
    ts = motion.sample_time
    m = sset.size
    c = cp.Variable(m, name="c")
    par = {"torque_limit": cp.Parameter(nonneg=True, name="torque_limit")}
    u = u0 + g @ c
    if objective == "rms":
        w = np.sqrt(motion.alpha / ts)
        rate = w * np.diff(u0) + (w * np.diff(g, axis=0)) @ c
        cost = ts * cp.sum_squares(u) + cp.sum_squares(rate)
    elif objective == "peak":
        cost = cp.max(cp.abs(u))
    else:
        k2 = s.motor.resistance / s.motor.torque_constant ** 2
        cost = ts * (motion.omega[:-1] @ u) + ts * k2 * cp.sum_squares(u)
    if sset.kind == "orders":
        par["bounds"] = cp.Parameter(len(sset.orders), nonneg=True, name="bounds")
    if sset.budget:
        par["budget"] = cp.Parameter(nonneg=True, name="budget")
    cons = [cp.abs(u) <= par["torque_limit"]]
    cons += constraints(c, sset, par.get("bounds"), par.get("budget"))
    prob = cp.Problem(cp.Minimize(cost), cons)
    if not prob.is_dpp():
        raise RuntimeError("the Level-1 problem is not DPP")
    if len(_PROBLEMS) >= MAX_PROBLEMS:
        _PROBLEMS.pop(next(iter(_PROBLEMS)))
    _PROBLEMS[key] = SizingProblem(sset, objective, prob, c, par, u0, g)
    return _PROBLEMS[key]


def _best_unit_phases(evaluate, sset: SpringSet, start: np.ndarray, start_cost: float
                      ) -> tuple[np.ndarray, np.ndarray, float]:
    """The best prototype unit phases for the fixed motion: every point of a 61 x 61
    grid over the torus of (phi1, phi2), then Nelder-Mead from the best of the grid
    and from ``start``; two angles, so the grid makes the search exhaustive up to its
    spacing."""
    p1, p2 = unit_phases_grid(61)
    costs = np.array([evaluate(design_coefficients(np.array([a, b]), sset))[0]
                      for a, b in zip(p1, p2, strict=True)])
    best_p, best_c = start, start_cost
    for p0 in (np.array([p1[np.argmin(costs)], p2[np.argmin(costs)]]), start):
        res = minimize(lambda p: evaluate(design_coefficients(p, sset))[0], p0,
                       method="Nelder-Mead", options={"xatol": 1e-8, "fatol": 1e-12})
        if res.fun < best_c:
            best_p, best_c = np.asarray(res.x, float), float(res.fun)
    return best_p, design_coefficients(best_p, sset), best_c


def size_spring(motion: Motion, sset: SpringSet, inertia: float = 0.0, objective: str = "rms",
                torque_limit: float = 20.0, budget: float | None = None,
                bounds: tuple[float, ...] | None = None, solver: str = DEFAULT_SOLVER,
                setup: Setup | None = None, solver_options: dict | None = None) -> SizingResult:
    """Size a spring in ``sset`` for a fixed ``motion`` (Level 1, see module doc).

    inertia: held spring-rotor inertia (kg m^2); torque_limit: bound on abs(u) (N m);
    budget: magnet-energy budget (J, sets with ``budget``); bounds: per-order amplitude
    bounds (N m) replacing ``sset.amplitudes``. Raises ``ValueError`` for bad inputs and
    :class:`ConvexSolveError` (cvxpy's status) if the problem is infeasible or the
    solver fails; no number is returned then."""
    records: tuple[tuple[str, object, type], ...] = (("motion", motion, Motion),
                                                     ("sset", sset, SpringSet))
    for name, record, kind in records:
        check_instance(name, record, kind)
    limits: tuple[tuple[str, float | None, dict[str, Any]], ...] = (
        ("inertia (kg m^2)", inertia, {"allow_zero": True}),
        ("torque_limit (N m)", torque_limit, {"at_most": MAX_TORQUE_LIMIT}),
        ("budget (J)", budget, {"allow_zero": True}))
    for name, number, kw in limits:
        if number is not None or name != "budget (J)":  # budget None: the set has none
            check_number(name, number, **kw)
    if bounds is not None:
        bounds = tuple(check_vector("bounds (N m)", bounds, size=len(sset.orders),
                                    min_size=0, non_negative=True))
    for name, choice, options in (("objective", objective, OBJECTIVES),
                                  ("solver", solver, cp.installed_solvers())):
        check_choice(name, choice, options)
    s = setup if setup is not None else default_setup()
    if sset.budget and budget is None:
        raise ValueError("this spring set has a magnet-energy budget: give budget (J)")
    if not sset.budget and budget is not None:
        raise ValueError(f"budget = {budget!r} J was given, but this spring set has no "
                         "magnet-energy budget (build it with budget=True)")
    amps = tuple(sset.amplitudes) if bounds is None else tuple(bounds)
    sp = sizing_problem(motion, sset, inertia, objective, s)
    u0, g, ts = sp.u0, sp.g, motion.sample_time
    p = sp.params
    p["torque_limit"].value = float(torque_limit)
    if "bounds" in p:
        p["bounds"].value = np.array([float(a) if a is not None else 0.0 for a in amps])
    if "budget" in p and budget is not None:  # a budget set has refused budget None
        p["budget"].value = float(budget)
    t0 = time.perf_counter()
    try:
        sp.problem.solve(solver=solver, **(solver_options or {}))
    except cp.error.SolverError as exc:
        raise ConvexSolveError("solver_error", str(exc)) from exc
    wall = time.perf_counter() - t0
    if sp.problem.status != cp.OPTIMAL:
        raise ConvexSolveError(str(sp.problem.status),
                               f"objective {objective}, torque limit {torque_limit} N m, "
                               f"budget {budget} J, solver {solver}")
    c = np.asarray(sp.c.value, float)

    def evaluate(coef: np.ndarray) -> tuple[float, np.ndarray]:
        u = u0 + g @ coef
        if np.max(np.abs(u)) > torque_limit * (1 + 1e-9):
            return np.inf, u
        if objective == "rms":
            return ts * float(u @ u) + motion.alpha / ts * float(np.sum(np.diff(u) ** 2)), u
        if objective == "peak":
            return metrics.peak(u), u
        e = metrics.energy(u, motion.omega, ts, s.motor.resistance, s.motor.torque_constant)
        return e.total, u

    relaxed, _ = evaluate(c)
    if not np.isfinite(relaxed):  # solver tolerance on the torque limit
        relaxed = float(sp.problem.value)
    nearest, ncoef = recover(c, sset, weight=g.T @ g)
    nearest_cost, u = evaluate(ncoef)
    design, dcoef, cost = nearest, ncoef, nearest_cost
    if isinstance(sset.spring, PrototypeSpring):
        design, dcoef, cost = _best_unit_phases(evaluate, sset, nearest, nearest_cost)
        _, u = evaluate(dcoef)
    if not np.isfinite(cost):
        raise ConvexSolveError("infeasible_recovery", "no recovered spring meets the torque limit")
    amp, ph = (float(np.hypot(*dcoef[:2])), float(np.arctan2(dcoef[1], dcoef[0]) / sset.orders[0])
               ) if sset.size else (0.0, 0.0)
    return SizingResult(
        objective=objective, orders=list(sset.orders), coefficients=c, design=design,
        design_coefficients=dcoef, torque=u, relaxed_cost=relaxed, cost=cost,
        nearest_design=nearest, nearest_cost=nearest_cost,
        rms=metrics.rms(u), peak=metrics.peak(u),
        energy=metrics.energy(u, motion.omega, ts, s.motor.resistance,
                              s.motor.torque_constant).total,
        amplitude=amp, phase=ph, status=str(sp.problem.status), solver=solver, solve_time=wall)
