"""Search of the component design (paper Sec. 4.1): NOMAD 4 and a SciPy alternative.

Both minimise the design cost of :func:`~ams.fem.design.evaluate` (the Eq. 10
mismatch plus the magnet-budget penalty) over a
:class:`~ams.fem.design.space.DesignSpace` from a start vector, and stop on a number of
evaluations or a wall time (NOMAD also on its own convergence: the mesh size falls below
its tolerance).

* :func:`.run_nomad`: NOMAD 4 (MADS, the paper's optimiser) through PyNomad
  (``pynomadbbo``), polarities as integer variables (``BB_INPUT_TYPE``); NOMAD hands out
  blocks of ``BB_MAX_BLOCK_SIZE = 2`` points, evaluated in 2 processes (joblib). An error
  inside the black box does not propagate through PyNomad, so every candidate is scored by
  ``evaluate``, which never raises: infeasible or failed candidates return a failed
  evaluation with their reason logged. NOMAD's quadratic-model search, its Nelder-Mead
  search and its model-based poll direction are switched off (plain ORTHO 2N polls):
  their internal work in 32 dimensions cost more than an FE evaluation.
* :func:`.run_scipy`: SciPy's bounded Powell search over the continuous entries, the
  discrete ones (polarities) held at the start's values: a continuous local search for one
  discrete choice, one process.

Every evaluation is appended to a JSON-lines log (``.cache/design_evals/<key>.jsonl``, key
from the space, profile, mesh and code): a stopped run resumes from it without re-solving.
"""

from __future__ import annotations

import json
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from joblib import Parallel, delayed
from numpy.typing import ArrayLike
from scipy.optimize import minimize
from tqdm import tqdm

from ...core.checks import check_bool, check_integer, check_number
from ...repro import cache
from .. import assemble, factor, fields, geometry, materials, mesh, solver, torque
from ..mesh import MeshSpec
from . import cost as design_cost
from . import space as design_space
from .cost import DESIGN_MESH, DESIGN_TOL, DesignProblem, Evaluation, evaluate_in
from .space import DesignSpace, InfeasibleDesign

#: Modules whose source is part of every evaluation-log key.
CODE = (assemble, design_cost, design_space, factor, fields, geometry, materials, mesh, solver,
        torque)
LOG_DIR = cache.RESULTS.parent.parent / ".cache" / "design_evals"


class _Budget(Exception):
    """Raised inside a SciPy objective to stop the search (evaluations or time)."""


@dataclass(frozen=True)
class SearchResult:
    """Outcome of one search: the ``best`` evaluation (lowest cost), ``history`` (the
    mismatch of the lowest-cost candidate after each
    distinct candidate, new or from the log), ``n_evals`` (new candidates scored in this
    session), ``n_cached`` (found in the log), ``n_failed`` (infeasible or failed, of all
    distinct candidates), ``eval_seconds`` (sum of the solver times of all distinct
    candidates, as logged), wall ``seconds`` of this session, ``stop``, ``costs`` (the best
    design cost after each distinct candidate)."""

    optimiser: str
    best: Evaluation
    history: np.ndarray
    n_evals: int
    n_cached: int
    n_failed: int
    eval_seconds: float
    seconds: float
    stop: str
    costs: np.ndarray  # best cost after each distinct candidate (never rises)

    @property
    def n_distinct(self) -> int:
        """Distinct candidates the search asked for (``history.size``)."""
        return int(self.history.size)


def _key(x: ArrayLike) -> str:
    return ",".join(f"{v:.10g}" for v in np.asarray(x, dtype=float))


class Evaluator:
    """Scores candidates of a checked ``problem`` in batches (``n_jobs`` processes), with the
    per-evaluation log; evaluation times in s."""

    def __init__(self, problem: DesignProblem, n_jobs: int = 2, log: bool = True,
                 fresh: bool = False, progress: str | None = None):
        self.problem = problem
        self.n_jobs = n_jobs
        self.seen: dict[str, Evaluation] = {}
        self.path: Path | None = None
        if log:
            key = cache.cache_key("design_evals", {"space": problem.space,
                                                   "wanted": problem.wanted,
                                                   "spec": problem.spec, "tol": problem.tol,
                                                   "budget": repr(problem.budget)},
                                  sys.modules[__name__], CODE)
            self.path = LOG_DIR / f"{key}.jsonl"
            if fresh and self.path.exists():
                self.path.unlink()
            if self.path.exists():
                for line in self.path.read_text().splitlines():
                    try:
                        d = json.loads(line)
                        bad = bool(d["reason"])
                        ev = Evaluation(tuple(d["x"]), np.inf if bad else float(d["mismatch"]),
                                        np.nan if bad else float(d["match"]),
                                        np.nan if bad else float(d["length"]),
                                        tuple(d["torque"]), d["reason"], d["seconds"],
                                        np.nan if bad else float(d["volume"]),
                                        np.inf if bad else float(d["cost"]))
                    except (ValueError, KeyError, TypeError):
                        continue  # a line cut short by a stopped run
                    self.seen[_key(ev.x)] = ev
        self.n_new = self.n_cached = self.n_failed = 0
        self.eval_seconds = 0.0
        self.asked: set[str] = set()
        self.history: list[float] = []
        self.costs: list[float] = []
        self.best: Evaluation | None = None
        self.bar = tqdm(desc=progress, disable=progress is None, unit="eval")
        self.parallel = Parallel(n_jobs=n_jobs, backend="loky") if n_jobs > 1 else None

    def __enter__(self) -> Evaluator:
        if self.parallel is not None:
            self.parallel.__enter__()
        return self

    def __exit__(self, *exc: object) -> None:
        if self.parallel is not None:
            self.parallel.__exit__(*exc)
        self.bar.close()

    def batch(self, xs: list[np.ndarray]) -> list[Evaluation]:
        """Evaluations of ``xs`` in order: from the log, or computed (in parallel)."""
        todo = [x for x in xs if _key(x) not in self.seen]
        uniq = list({_key(x): x for x in todo}.values())
        if uniq:
            if self.parallel is not None and len(uniq) > 1:
                evs = self.parallel(delayed(evaluate_in)(self.problem, x) for x in uniq)
            else:
                evs = [evaluate_in(self.problem, x) for x in uniq]
            for ev in evs:
                self._record(ev)
        self.n_cached += len(xs) - len(todo)
        out = [self.seen[_key(x)] for x in xs]
        for ev in out:  # logged ones count too (a resumed run)
            k = _key(ev.x)
            if k in self.asked:
                continue
            self.asked.add(k)
            self.eval_seconds += ev.seconds
            self.n_failed += bool(ev.reason)
            if self.best is None or ev.cost < self.best.cost:
                self.best = ev
            # NaN until a candidate was solved: a failed one has no match to report
            self.history.append(np.nan if self.best.reason else self.best.mismatch)
            self.costs.append(self.best.cost)
            self.bar.update(1)
            self.bar.set_postfix(match=f"{self.best.match:.2f} %")
        return out

    def _record(self, ev: Evaluation) -> None:
        self.seen[_key(ev.x)] = ev
        self.n_new += 1
        if self.path is not None:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            d = {"x": ev.x, "mismatch": ev.mismatch if np.isfinite(ev.mismatch) else 1e300,
                 "match": ev.match if np.isfinite(ev.match) else -1.0,
                 "length": ev.length if np.isfinite(ev.length) else -1.0,
                 "torque": ev.torque, "reason": ev.reason, "seconds": ev.seconds,
                 "volume": ev.volume if np.isfinite(ev.volume) else -1.0,
                 "cost": ev.cost if np.isfinite(ev.cost) else 1e300}
            with open(self.path, "a") as fh:
                fh.write(json.dumps(d) + "\n")

    def result(self, optimiser: str, seconds: float, stop: str) -> SearchResult:
        """The search's outcome so far (after at least one candidate)."""
        if self.best is None:
            raise RuntimeError("no candidate was evaluated")
        return SearchResult(optimiser, self.best, np.asarray(self.history), self.n_new,
                            self.n_cached, self.n_failed, self.eval_seconds, seconds, stop,
                            np.asarray(self.costs))


def run_nomad(space: DesignSpace, wanted: np.ndarray, x0: np.ndarray, max_evals: int = 300,
              max_seconds: float = 170.0, seed: int = 0, n_jobs: int = 2,
              log: bool = True, fresh: bool = False, progress: str | None = None,
              spec: MeshSpec = DESIGN_MESH, tol: float = DESIGN_TOL,
              budget: float | None = None) -> SearchResult:
    """NOMAD 4 from ``x0`` (module docstring); stops after ``max_evals`` evaluations,
    ``max_seconds`` of wall time or NOMAD's own convergence. ``spec`` and ``tol``: mesh and
    Newton tolerance of every evaluation; ``budget``: the magnet budget (m^3, ``None``:
    Eq. 6's, ``inf``: none); ``log``: use the evaluation log (``fresh``: start it anew)."""
    problem = DesignProblem(space, wanted, spec, tol, budget)
    reason = space.infeasibility(x0)  # NOMAD crashes (segfault) on a start outside the bounds
    if reason:
        raise InfeasibleDesign(f"x0: {reason}")
    max_evals = check_integer("max_evals", max_evals, low=1, high=10**7)
    check_number("max_seconds (s)", max_seconds, at_most=1e6)
    seed = check_integer("seed", seed, low=0, high=2**31)
    n_jobs = check_integer("n_jobs", n_jobs, low=1, high=1024)
    for name, value in (("log", log), ("fresh", fresh)):
        check_bool(name, value)
    try:
        import PyNomad
    except ImportError as exc:  # an optional extra
        raise ImportError('the NOMAD search needs PyNomadBBO: pip install "ams[nomad]"') from exc

    lo, hi = space.bounds()
    params = ["BB_OUTPUT_TYPE OBJ", f"MAX_BB_EVAL {int(max_evals)}",
              f"MAX_TIME {int(max_seconds)}", f"BB_INPUT_TYPE ( {' '.join(space.kinds())} )",
              f"BB_MAX_BLOCK_SIZE {max(2, n_jobs)}", "DISPLAY_DEGREE 0", f"SEED {seed}",
              # no quadratic-model or Nelder-Mead search, no model-based poll direction,
              # no model sort: in 32 dimensions their internal work cost more than our
              # evaluations (runs stalled for minutes, one ended in a NOMAD error)
              "QUAD_MODEL_SEARCH false", "NM_SEARCH false", "DIRECTION_TYPE ORTHO 2N",
              "EVAL_QUEUE_SORT DIR_LAST_SUCCESS"]
    t0 = time.perf_counter()
    with Evaluator(problem, n_jobs=n_jobs, log=log, fresh=fresh, progress=progress) as ev:
        def block(b: Any) -> list[bool]:
            try:
                xs = [np.array([b.get_x(k).get_coord(i) for i in range(space.size)])
                      for k in range(b.size())]
                out = ev.batch(xs)
                ok = []
                for k, e in enumerate(out):
                    good = bool(np.isfinite(e.cost))
                    if good:
                        b.get_x(k).setBBO(repr(e.cost).encode("UTF-8"))
                    ok.append(good)
                return ok
            except Exception as err:  # PyNomad swallows exceptions: report and fail
                print(f"design black box failed: {err!r}", file=sys.stderr)
                return [False] * b.size()

        ev.batch([np.asarray(x0, dtype=float)])  # the start is always scored
        res = PyNomad.optimize(block, list(map(float, x0)), list(lo), list(hi), params)
        return ev.result("NOMAD", time.perf_counter() - t0, str(res.get("stop_reason", "")))


def run_scipy(space: DesignSpace, wanted: np.ndarray, x0: np.ndarray, max_evals: int = 300,
              max_seconds: float = 170.0, log: bool = True, fresh: bool = False,
              progress: str | None = None, spec: MeshSpec = DESIGN_MESH,
              tol: float = DESIGN_TOL, budget: float | None = None) -> SearchResult:
    """SciPy's bounded Powell search over the continuous entries from ``x0``, polarities
    fixed (module docstring); stops after ``max_evals`` evaluations or ``max_seconds``;
    ``budget`` as for :func:`run_nomad`."""
    problem = DesignProblem(space, wanted, spec, tol, budget)
    reason = space.infeasibility(x0)
    if reason:
        raise InfeasibleDesign(f"x0: {reason}")
    max_evals = check_integer("max_evals", max_evals, low=1, high=10**7)
    check_number("max_seconds (s)", max_seconds, at_most=1e6)
    for name, value in (("log", log), ("fresh", fresh)):
        check_bool(name, value)
    x0 = np.asarray(x0, dtype=float)
    lo, hi = space.bounds()
    cont = np.array([k == "R" for k in space.kinds()])
    scale = hi[cont] - lo[cont]
    t0 = time.perf_counter()
    with Evaluator(problem, n_jobs=1, log=log, fresh=fresh, progress=progress) as ev:
        def full(z: np.ndarray) -> np.ndarray:
            x = x0.copy()
            x[cont] = lo[cont] + np.clip(z, 0.0, 1.0) * scale
            return x

        def cost(z: np.ndarray) -> float:
            if len(ev.asked) >= max_evals or time.perf_counter() - t0 > max_seconds:
                raise _Budget
            e = ev.batch([full(z)])[0]
            return e.cost if np.isfinite(e.cost) else 1e3

        stop = "converged (Powell tolerances)"
        try:
            minimize(cost, (x0[cont] - lo[cont]) / scale, method="Powell",
                     bounds=[(0.0, 1.0)] * int(cont.sum()),
                     options={"xtol": 1e-3, "ftol": 1e-4, "maxfev": 10 * max_evals})
        except _Budget:
            stop = "evaluation or time budget"
        return ev.result("SciPy Powell", time.perf_counter() - t0, stop)


