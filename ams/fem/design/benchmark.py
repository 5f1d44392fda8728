"""A benchmark of optimisers on the component design (beyond the paper's Sec. 4.1).

The paper designs the unit with NOMAD from a "smart" start built from the wanted torque's
features and reports that this start beats a symmetric and a random one. To test that
claim with its spread, every method here runs on the same black box (the design cost of
:func:`~ams.fem.design.evaluate`: Eq. 10 plus the magnet-budget penalty, with the shared
per-evaluation log of :class:`~ams.fem.design.search.Evaluator`), with the same budget of
distinct evaluations, once per seed:

* ``NOMAD smart``, ``NOMAD symmetric``: NOMAD 4 (:func:`~ams.fem.design.run_nomad`) from
  the paper's two fixed starts, NOMAD's own random seed set to the seed;
* ``NOMAD random``: NOMAD from a random feasible start drawn with the seed;
* ``DE``: SciPy's differential evolution (Storn and Price, J. Global Optim. 11, 1997)
  over the whole box, polarities as integers, a population of one member per variable
  (32), Latin-hypercube initial population from the seed, no start vector;
* ``CMA-ES``: the covariance-matrix adaptation evolution strategy (Hansen, "The CMA
  Evolution Strategy: A Tutorial", arXiv:1604.00772) of the ``cma`` package, from the same
  random start as ``NOMAD random``, step 0.25 of each variable's range, polarities as
  integer variables, its default population (14 in 32 dimensions).

Candidates a method proposes outside the feasible geometries count as evaluations (they
cost little: the geometry check refuses them before any FE solve) and score 1e3 for DE and
CMA-ES (NOMAD is told the evaluation failed). Costs are dimensionless; times s.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np
from scipy.optimize import differential_evolution

from ...core.checks import check_bool, check_choice, check_integer
from .cost import DESIGN_MESH, DESIGN_TOL, DesignProblem, random_start, smart_start, symmetric_start
from .search import Evaluator, SearchResult, run_nomad
from .space import DesignSpace, InfeasibleDesign

#: The methods of the benchmark, in the order of its tables.
METHODS = ("NOMAD smart", "NOMAD symmetric", "NOMAD random", "DE", "CMA-ES")

#: Cost given to DE and CMA-ES for a candidate that could not be scored.
FAILED_COST = 1e3


class _Budget(Exception):
    """Raised inside an objective once the evaluation budget is spent."""


def start_of(method: str, space: DesignSpace, wanted: np.ndarray, seed: int) -> np.ndarray:
    """The start vector of ``method`` for ``seed`` (thickness in m, the rest fractions or
    integers; DE has none: its population is drawn, so the random start stands for its
    reference)."""
    if method == "NOMAD smart":
        return smart_start(space, wanted)
    if method == "NOMAD symmetric":
        return symmetric_start(space)
    return random_start(space, seed)


def _integer(space: DesignSpace) -> np.ndarray:
    return np.array([k == "I" for k in space.kinds()])


def _checked(seed: int, max_evals: int, n_jobs: int, log: bool) -> tuple[int, int, int]:
    """The run settings every method shares, checked before any evaluation."""
    check_bool("log", log)
    return (check_integer("seed", seed, low=0, high=2**31 - 2),
            check_integer("max_evals", max_evals, low=1, high=10**6),
            check_integer("n_jobs", n_jobs, low=1, high=1024))


def run_de(space: DesignSpace, wanted: np.ndarray, seed: int, max_evals: int,
           n_jobs: int = 2, budget: float | None = None, log: bool = True,
           progress: str | None = None) -> SearchResult:
    """Differential evolution (module docstring) until ``max_evals`` distinct candidates;
    ``budget``: the magnet budget (m^3) and ``log`` the evaluation log, as for
    :func:`~ams.fem.design.run_nomad`."""
    seed, max_evals, n_jobs = _checked(seed, max_evals, n_jobs, log)
    problem = DesignProblem(space, wanted, DESIGN_MESH, DESIGN_TOL, budget)
    lo, hi = space.bounds()
    t0 = time.perf_counter()
    with Evaluator(problem, n_jobs=n_jobs, log=log, progress=progress) as ev:
        def cost(xs: np.ndarray) -> np.ndarray:  # (n, S): one column per member
            left = max_evals - len(ev.asked)
            cols = [np.asarray(c, dtype=float) for c in np.atleast_2d(xs.T)]
            if left <= 0:
                raise _Budget
            out = ev.batch(cols[:left])
            if len(cols) > left:
                raise _Budget
            return np.array([e.cost if np.isfinite(e.cost) else FAILED_COST for e in out])

        stop = "converged (DE tolerances)"
        try:
            differential_evolution(cost, list(zip(lo, hi, strict=True)), popsize=1,
                                   init="latinhypercube", rng=np.random.default_rng(seed),
                                   integrality=_integer(space), vectorized=True,
                                   updating="deferred", polish=False, maxiter=10**6,
                                   tol=0.0, atol=0.0)
        except _Budget:
            stop = "evaluation budget"
        return ev.result("DE", time.perf_counter() - t0, stop)


def run_cma(space: DesignSpace, wanted: np.ndarray, x0: np.ndarray, seed: int,
            max_evals: int, n_jobs: int = 2, budget: float | None = None, log: bool = True,
            progress: str | None = None) -> SearchResult:
    """CMA-ES from ``x0`` (module docstring) until ``max_evals`` distinct candidates or
    the strategy's own stop; ``budget`` and ``log`` as for :func:`run_de`."""
    seed, max_evals, n_jobs = _checked(seed, max_evals, n_jobs, log)
    problem = DesignProblem(space, wanted, DESIGN_MESH, DESIGN_TOL, budget)
    reason = space.infeasibility(x0)
    if reason:
        raise InfeasibleDesign(f"x0: {reason}")
    try:
        import cma
    except ImportError as exc:  # an optional extra
        raise ImportError('the CMA-ES benchmark needs cma: pip install "ams[benchmark]"') \
            from exc
    lo, hi = space.bounds()
    integer = _integer(space)
    scale = hi - lo

    def full(z: np.ndarray) -> np.ndarray:
        x = lo + np.clip(z, 0.0, 1.0) * scale
        return np.where(integer, np.round(x), x)

    options: dict[str, Any] = {"seed": seed + 1, "bounds": [0.0, 1.0], "verbose": -9,
                               "integer_variables": list(np.flatnonzero(integer))}
    es = cma.CMAEvolutionStrategy(list((np.asarray(x0) - lo) / scale), 0.25, options)
    t0 = time.perf_counter()
    stop = "evaluation budget"
    with Evaluator(problem, n_jobs=n_jobs, log=log, progress=progress) as ev:
        ev.batch([full((np.asarray(x0) - lo) / scale)])  # the start is scored, as NOMAD's
        while len(ev.asked) < max_evals:
            if es.stop():
                stop = "converged (CMA-ES: " + ", ".join(map(str, es.stop())) + ")"
                break
            zs = es.ask()
            left = max_evals - len(ev.asked)
            out = ev.batch([full(np.asarray(z)) for z in zs[:left]])
            if len(zs) > left:
                break
            es.tell(zs, [e.cost if np.isfinite(e.cost) else FAILED_COST for e in out])
        return ev.result("CMA-ES", time.perf_counter() - t0, stop)


def run_method(method: str, space: DesignSpace, wanted: np.ndarray, seed: int,
               max_evals: int, n_jobs: int = 2, progress: str | None = None) -> SearchResult:
    """One run of a method of :data:`METHODS` with ``seed`` and the design's magnet budget
    (Eq. 6's), ``max_evals`` distinct candidates at most."""
    check_choice("method", method, METHODS)
    seed = check_integer("seed", seed, low=0, high=2**31 - 2)
    if method == "DE":
        return run_de(space, wanted, seed, max_evals, n_jobs, progress=progress)
    x0 = start_of(method, space, wanted, seed)
    if method == "CMA-ES":
        return run_cma(space, wanted, x0, seed, max_evals, n_jobs, progress=progress)
    return run_nomad(space, wanted, x0, max_evals=max_evals, max_seconds=1e6, seed=seed,
                     n_jobs=n_jobs, progress=progress)


def padded(costs: np.ndarray, n: int) -> np.ndarray:
    """The best-so-far ``costs`` (dimensionless) of a run as ``n`` values (a run that
    stopped early keeps its last value; one that found nothing scores ``inf``)."""
    c = np.minimum.accumulate(np.asarray(costs, dtype=float))
    if c.size >= n:
        return c[:n]
    last = c[-1] if c.size else np.inf
    return np.concatenate([c, np.full(n - c.size, last)])
