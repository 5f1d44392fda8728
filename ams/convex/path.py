"""Level 2: a certified lower bound on the periodic co-design by the path-coordinate
relaxation (Verscheure et al. 2009's convex time-energy path tracking, applied to the
one-DOF four-bar; Eq. 5 reduced, the periodic counterpart of Eq. 7-8).

In the crank angle, with ``beta = omega^2 / omega_mean^2`` as the variable, the
grid problem of :func:`.solve_grid` reads, per interval i (midpoint
angle theta_m, step h)::

    omega_mean^2 [M (beta_{i+1} - beta_i) / (2 h) + M' (beta_i + beta_{i+1}) / 4]
        + C omega_mean nu_i = u_i + B(theta_m) c                      (linear)
    nu_i = sqrt((beta_i + beta_{i+1}) / 2)                            (non-convex)
    sum_i h / (omega_mean nu_i) = T,   cost  sum_i u_i^2 h / (omega_mean nu_i).

Everything is linear or convex in (beta, u, c, nu) except the equality that defines
nu (the damping term ``C omega`` needs it as an equality). The relaxation keeps
``chord(beta_bar) <= nu_i <= sqrt(beta_bar_i)`` -- the chord of the concave square
root over the interval's speed band below, the root itself above (a second-order
cone) -- and the *same* nu in the damping, the cycle time (relaxed to ``<= T``) and
the cost, so every true point (nu = sqrt(beta_bar)) is feasible in it: its optimum is
a lower bound on the grid problem's global optimum. Using one nu everywhere is
what makes it tight: lowering nu below the root to shave damping costs time and
torque. ``surrogate="free"`` keeps a separate damping surrogate (the loose
textbook form) for comparison. Bound tightening (:func:`.tighten`) shrinks each
node's speed band by two convex solves with the cost capped above a known feasible
cost, which moves the chords up.

The spring set is exact (:mod:`ams.convex.feasible_sets`); the spring-rotor
inertia is held at the value of the problem it certifies (no McCormick envelope
over A). The bound is the solver's *dual* objective, taken only at status
"Solved"; a tightening cap below a feasible cost would cut true points, so the cap
is a verified feasible cost times ``1 + margin``.
"""

from __future__ import annotations

import time
import warnings
from dataclasses import dataclass

import cvxpy as cp
import numpy as np
from scipy import sparse
from tqdm import tqdm

from ..core.checks import check_choice, check_instance, check_integer, check_number, check_vector
from ..core.params import Setup, default_setup
from . import periodic as po
from .feasible_sets import SpringSet, coefficient_basis, constraints, recover
from .fixed_motion import ConvexSolveError
from .periodic_nlp import path_terms

SURROGATES = ("shared", "free")
#: CLARABEL's tolerances (its defaults, written out): the dual objective is a bound
#: up to the dual residual, of the order of tol_feas relative.
CLARABEL_OPTIONS = {"tol_gap_abs": 1e-8, "tol_gap_rel": 1e-8, "tol_feas": 1e-8,
                    "max_iter": 200}
#: Settings tried in turn until CLARABEL reports "Solved" (same tolerances): a
#: nearly degenerate instance that stalls at "AlmostSolved" usually solves without
#: equilibration or with a smaller static regularisation.
CLARABEL_RETRIES: tuple[dict[str, float | bool], ...] = (
    {}, {"equilibrate_enable": False}, {"static_regularization_constant": 1e-7})


@dataclass
class PathBound:
    """One Level-2 solve. ``bound``: the dual objective (N^2 m^2 s, a certified lower
    bound on the grid problem's optimum); ``primal``: the primal objective;
    ``coefficients`` c (N m) of the relaxed spring and ``design`` recovered from them;
    ``beta`` (K,) speed squared over omega_mean^2 at the nodes; ``torque`` (K,) N m;
    ``nu`` (K,) the speed surrogate."""

    points: int
    bound: float
    primal: float
    status: str
    coefficients: np.ndarray
    design: np.ndarray
    beta: np.ndarray
    torque: np.ndarray
    nu: np.ndarray
    solve_time: float
    surrogate: str


@dataclass
class PathProblem:
    """The relaxation for one grid problem, spring set, surrogate and node bands (all
    data built in as constants); parameters: ``weight`` (a linear objective on beta,
    for bound tightening) and ``cap`` (the cost cap of the tightening solves)."""

    problem: cp.Problem
    tightening: cp.Problem
    beta: cp.Variable
    u: cp.Variable
    nu: cp.Variable
    c: cp.Variable
    weight: cp.Parameter
    cap: cp.Parameter


_PROBLEMS: dict = {}
_DATA: dict = {}
MAX_PROBLEMS = 8


def _terms(config: po.PeriodicConfig, setup: Setup) -> dict:
    """Grid data: h (rad), omega_mean (rad/s) and, at the interval midpoints, the
    coefficients of beta's difference, beta's sum and nu in the path dynamics (N m)."""
    _, mids, h = po.grid_angles(config)
    mass, dmass, damp = path_terms(mids, config.theta_init, config.held_inertia(setup),
                                      config.branch, config.direction, setup)
    w = config.mean_speed
    return {"h": h, "w": w, "mass": mass * w * w / (2 * h), "dmass": dmass * w * w / 4,
            "damp": damp * w, "mids": mids}


def path_problem(config: po.PeriodicConfig, sset: SpringSet, surrogate: str = "shared",
                 beta_lo: np.ndarray | None = None, beta_hi: np.ndarray | None = None,
                 setup: Setup | None = None) -> PathProblem:
    """Build (once per input, then reused in this process) the relaxation of the
    grid problem of ``config`` (see the module doc) with node bands beta_lo/hi
    (dimensionless: omega^2 / omega_mean^2 per node; default: the speed band squared
    over omega_mean^2). Torques of the problem in N m, energies in J."""
    s = setup if setup is not None else default_setup()
    k, m = config.points, sset.size
    w = config.mean_speed
    lo_w, hi_w = config.speed_band()
    lo = np.full(k, (lo_w / w) ** 2) if beta_lo is None else np.asarray(beta_lo, float)
    hi = np.full(k, (hi_w / w) ** 2) if beta_hi is None else np.asarray(beta_hi, float)
    if lo.shape != (k,) or hi.shape != (k,) or np.any(lo > hi) or np.any(lo <= 0):
        raise ValueError("beta_lo, beta_hi must be (K,) with 0 < lo <= hi")
    key = (config, sset, surrogate, lo.tobytes(), hi.tobytes(), s)
    if key in _PROBLEMS:
        return _PROBLEMS[key]
    tm = _terms(config, s)
    beta, u, nu = cp.Variable(k, name="beta"), cp.Variable(k, name="u"), cp.Variable(k, name="nu")
    t, q = cp.Variable(k, name="t"), cp.Variable(k, name="q")
    c = cp.Variable(m, name="c")
    shift = sparse.eye(k, k, 1, format="csr") + sparse.eye(k, k, 1 - k, format="csr")
    nxt = shift @ beta
    bbar = (beta + nxt) / 2
    blo, bhi = (lo + np.roll(lo, -1)) / 2, (hi + np.roll(hi, -1)) / 2
    rl, rh = np.sqrt(blo), np.sqrt(bhi)
    dt = tm["h"] / tm["w"]
    damper = nu
    cons = [beta >= lo, beta <= hi, cp.abs(u) <= config.torque_limit,
            cp.SOC(bbar + 1, cp.vstack([2 * nu, bbar - 1]), axis=0),
            cp.SOC(t + nu, cp.vstack([2 * u, t - nu]), axis=0),
            cp.SOC(q + nu, cp.vstack([2 * np.ones(k), q - nu]), axis=0),
            dt / config.cycle_time * cp.sum(q) <= 1]
    if surrogate == "free":
        damper = cp.Variable(k, name="s")
        cons += [cp.SOC(bbar + 1, cp.vstack([2 * damper, bbar - 1]), axis=0)]
    cons += [damper >= cp.multiply(1.0 / (rl + rh), bbar) + rl * rh / (rl + rh)]
    spring = coefficient_basis(tm["mids"], sset.orders) @ c if m else 0
    cons += [cp.multiply(tm["mass"], nxt - beta) + cp.multiply(tm["dmass"], nxt + beta)
             + cp.multiply(tm["damp"], damper) == u + spring]
    cons += constraints(c, sset)
    cost = dt * cp.sum(t)
    weight, cap = cp.Parameter(k, name="weight"), cp.Parameter(nonneg=True, name="cap")
    prob = cp.Problem(cp.Minimize(cost), cons)
    tightening = cp.Problem(cp.Minimize(weight @ beta), [*cons, cost <= cap])
    if len(_PROBLEMS) >= MAX_PROBLEMS:
        old = _PROBLEMS.pop(next(iter(_PROBLEMS)))
        _DATA.pop(id(old.problem), None)
    _PROBLEMS[key] = PathProblem(prob, tightening, beta, u, nu, c, weight, cap)
    return _PROBLEMS[key]


def _solve_conic(prob: cp.Problem) -> tuple[str, float, float, float]:
    """Solve with CLARABEL through cvxpy's problem data (compiled once for a problem
    without parameters), trying :data:`CLARABEL_RETRIES` in turn; return (Clarabel
    status, primal objective, dual objective, seconds of all attempts). The dual
    objective of a conic problem solved to status "Solved" is the certified bound."""
    t0 = time.perf_counter()
    if prob.parameters():
        data, chain, inv = prob.get_problem_data(cp.CLARABEL)
    else:  # no parameters: compile once, keep the conic data with the problem
        if id(prob) not in _DATA:
            _DATA[id(prob)] = (prob, prob.get_problem_data(cp.CLARABEL))
        data, chain, inv = _DATA[id(prob)][1]
    for extra in CLARABEL_RETRIES:
        raw = chain.solver.solve_via_data(data, False, False, {**CLARABEL_OPTIONS, **extra})
        if str(raw.status) == "Solved":
            break
    inv[-1].solver_options = {}
    try:
        prob.unpack_results(raw, chain, inv)
    except cp.error.SolverError:  # no usable point: report the status, callers refuse it
        return str(raw.status), np.nan, np.nan, time.perf_counter() - t0
    offset = float(inv[-1]["offset"])
    return (str(raw.status), float(raw.obj_val) + offset, float(raw.obj_val_dual) + offset,
            time.perf_counter() - t0)


def solve_bound(config: po.PeriodicConfig, sset: SpringSet, surrogate: str = "shared",
                beta_lo: np.ndarray | None = None, beta_hi: np.ndarray | None = None,
                setup: Setup | None = None) -> PathBound:
    """The Level-2 bound on the grid problem of ``config`` (same K, spring set
    ``sset``, held inertia) with node bands ``beta_lo/hi`` (dimensionless,
    omega^2 / omega_mean^2; default: the speed band squared over omega_mean^2); the
    bound is an RMS motor torque in N m. Raises
    :class:`ams.convex.fixed_motion.ConvexSolveError` unless the solver
    reports "Solved" (with given bands, after retrying with bands widened by up to
    1e-4, which keeps the relaxation valid)."""
    for name, value, kind in (("config", config, po.PeriodicConfig), ("sset", sset, SpringSet)):
        check_instance(name, value, kind)
    check_choice("surrogate", surrogate, SURROGATES)
    for name, band in (("beta_lo", beta_lo), ("beta_hi", beta_hi)):
        if band is not None:
            check_vector(name, band, size=config.points, non_negative=True)
    pp = path_problem(config, sset, surrogate, beta_lo, beta_hi, setup)
    status, primal, dual, wall = _solve_conic(pp.problem)
    if status != "Solved" and beta_lo is not None and beta_hi is not None:
        # tightened bands can make the cone problem nearly degenerate; widening them
        # keeps the relaxation valid (a larger set), so retry with wider bands
        lo_w, hi_w = config.speed_band()
        glo, ghi = (lo_w / config.mean_speed) ** 2, (hi_w / config.mean_speed) ** 2
        for widen in (1e-6, 1e-5, 1e-4):
            lo = np.maximum(np.asarray(beta_lo, float) - widen, glo)
            hi = np.minimum(np.asarray(beta_hi, float) + widen, ghi)
            pp = path_problem(config, sset, surrogate, lo, hi, setup)
            status, primal, dual, wall = _solve_conic(pp.problem)
            if status == "Solved":
                break
    if status != "Solved":
        raise ConvexSolveError(status, f"Level-2 relaxation, rpm={config.rpm}, "
                                       f"K={config.points}")
    c = np.asarray(pp.c.value, float) if sset.size else np.zeros(0)
    design, _ = recover(c, sset)
    return PathBound(points=config.points, bound=dual, primal=primal, status=status,
                     coefficients=c, design=design, beta=np.asarray(pp.beta.value, float),
                     torque=np.asarray(pp.u.value, float), nu=np.asarray(pp.nu.value, float),
                     solve_time=wall, surrogate=surrogate)


def tighten(config: po.PeriodicConfig, sset: SpringSet, feasible_cost: float,
            margin: float = 1e-3, rounds: int = 1, setup: Setup | None = None,
            progress: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """Optimisation-based bound tightening: for every node, the least and the
    largest beta of the relaxation with the cost capped at ``feasible_cost (1 +
    margin)`` (``feasible_cost`` must be the cost of a feasible point of the grid
    problem, e.g. an IPOPT solution, so the cap keeps every point that could beat
    it). Each round uses the chords of the previous round's bands; each result is
    relaxed outwards by 1e-6 against solver tolerance and only accepted from a
    "Solved" solve (otherwise the node keeps its band). Returns the node bands
    (beta_lo, beta_hi)."""
    for name, value, kind in (("config", config, po.PeriodicConfig), ("sset", sset, SpringSet)):
        check_instance(name, value, kind)
    for name, number in (("feasible_cost (N m)", feasible_cost), ("margin (fraction)", margin)):
        check_number(name, number)
    rounds = check_integer("rounds", rounds, low=1, high=100)
    k = config.points
    lo_w, hi_w = config.speed_band()
    w = config.mean_speed
    lo, hi = np.full(k, (lo_w / w) ** 2), np.full(k, (hi_w / w) ** 2)
    for _ in range(rounds):
        pp = path_problem(config, sset, "shared", lo, hi, setup)
        pp.cap.value = feasible_cost * (1 + margin)
        new_lo, new_hi = lo.copy(), hi.copy()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)  # statuses are checked here
            for i in tqdm(range(k), desc="bound tightening", disable=not progress):
                for sign in (1.0, -1.0):
                    e = np.zeros(k)
                    e[i] = sign
                    pp.weight.value = e
                    status, _, dual, _ = _solve_conic(pp.tightening)
                    if status != "Solved":
                        continue
                    if sign > 0:
                        new_lo[i] = max(lo[i], dual - 1e-6)
                    else:
                        new_hi[i] = min(hi[i], -dual + 1e-6)
        lo, hi = new_lo, np.maximum(new_hi, new_lo)
    return lo, hi
