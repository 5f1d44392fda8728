"""Solving the co-design OCP: a multistart over the spring phase (Sec. 3.2.1), run
in this process and worker processes at once, or one warm-started solve."""

from __future__ import annotations

import threading
from typing import Any

import numpy as np

from ..core.checks import (
    check_choice,
    check_instance,
    check_integer,
    check_sequence,
    check_vector,
)
from ..core.params import Setup
from .bounds import design_bounds
from .diagnose import refuse_infeasible
from .fatrop import fatrop_solver_for
from .guess import inverse_dynamics_guess, start_designs, warm_guess
from .problem import OcpConfig, OcpResult, OcpSolveError
from .solution import make_result
from .solver import solver_for

#: IPOPT iteration limit of a warm-started solve (a warm start from a solved neighbour
#: takes 5-90 iterations; one that needs hundreds is slower than the multistart).
WARM_MAX_ITER = 150


#: The solver switch of ``solve`` and ``solve_starts``: "ipopt" (the
#: reference, ``ams.ocp.solver``), "fatrop" (``ams.ocp.fatrop``; a failed
#: solve is a failed start) or "fatrop+ipopt" (fatrop, and IPOPT from the same start
#: where fatrop fails).
SOLVERS = ("ipopt", "fatrop", "fatrop+ipopt")


def _solve_start(config: OcpConfig, design0: np.ndarray, guess: np.ndarray | None,
                 setup: Setup | None, compile: bool, max_iter: int | None = None,
                 solver: str = "ipopt") -> dict:
    """One start: returns a report dict (with w if it succeeded)."""
    w0 = guess if guess is not None else inverse_dynamics_guess(config, design0, setup)
    report: dict[str, Any] = {"design0": [float(x) for x in design0]}
    try:
        if solver == "ipopt":
            w, stats = solver_for(config, setup, compile).solve(config, w0, max_iter=max_iter)
        else:
            report["solver"] = "fatrop"
            try:
                w, stats = fatrop_solver_for(config, setup).solve(config, w0, max_iter=max_iter)
            except OcpSolveError as exc:
                if solver != "fatrop+ipopt":
                    raise
                report.update(solver="ipopt", fatrop_status=exc.status)
                w, stats = solver_for(config, setup, compile).solve(config, w0,
                                                                    max_iter=max_iter)
    except OcpSolveError as exc:
        report.update(status=exc.status, success=False, message=str(exc))
        return report
    n_p = config.structure.n_design
    report.update(status=str(stats["return_status"]), success=True, cost=stats["cost"],
                  design=[float(x) for x in w[:n_p]], iterations=int(stats["iter_count"]),
                  wall=float(stats["wall"]), w=w, stats=stats)
    return report


def _multistart_shared(config: OcpConfig, designs: list[np.ndarray], setup: Setup | None,
                       compile: bool, n_jobs: int, solver: str = "ipopt") -> list[dict]:
    """Run the starts of a multistart in this process and ``n_jobs - 1`` worker
    processes at once: this process takes starts from the front of the list, a driver
    thread per worker feeds it one start at a time from the back (CasADi releases
    the GIL while IPOPT runs, so the threads do not block each other). The workers'
    start-up (process, imports, solver build) thus overlaps with this process's own
    solver build and first solves instead of adding to them."""
    from joblib.executor import get_memmapping_executor

    # joblib's own reusable executor: a bare loky one (loky's get_reusable_executor)
    # would be handed to every later joblib.Parallel of this process, which then fails
    # on the attribute joblib adds to its executors (a sweep after a multistart)
    executor = get_memmapping_executor(n_jobs - 1)
    todo = list(range(len(designs)))
    lock = threading.Lock()
    reports: list[dict | None] = [None] * len(designs)
    errors: list[BaseException] = []

    def take(front: bool) -> int | None:
        with lock:
            return (todo.pop(0) if front else todo.pop()) if todo else None

    def drive() -> None:
        try:
            while (i := take(front=False)) is not None:
                reports[i] = executor.submit(_solve_start, config, designs[i], None, setup,
                                             compile, None, solver).result()
        except BaseException as exc:  # re-raised in the calling thread
            errors.append(exc)

    drivers = [threading.Thread(target=drive, daemon=True) for _ in range(n_jobs - 1)]
    for t in drivers:
        t.start()
    while (i := take(front=True)) is not None:
        reports[i] = _solve_start(config, designs[i], None, setup, compile, None, solver)
    for t in drivers:
        t.join()
    if errors:
        raise errors[0]
    return [r for r in reports if r is not None]


def solve_starts(config: OcpConfig, setup: Setup | None = None, compile: bool = True,
                 designs: list[np.ndarray] | None = None, solver: str = "ipopt"
                 ) -> list[OcpResult | None]:
    """Every start of :func:`solve`'s multistart (or the given start ``designs``)
    solved on its own, in this process: one solution per start (its ``starts`` lists
    that start only), None where IPOPT failed. For callers that follow each start
    further, e.g. up a ladder of spring amplitudes (:mod:`ams.adaptive.envelope`).
    ``solver``: one of ``SOLVERS``."""
    check_instance("config", config, OcpConfig)
    check_choice("solver", solver, SOLVERS)
    lo, hi = design_bounds(config)
    if designs is not None:
        designs = [check_vector(f"designs[{i}]", d0, size=lo.size)
                   for i, d0 in enumerate(check_sequence("designs", designs, object))]
    refuse_infeasible(config, setup)
    if designs is None:
        designs = start_designs(config)
    out: list[OcpResult | None] = []
    for d0 in designs:
        d0 = np.asarray(d0, float)
        report = _solve_start(config, np.clip(d0, lo, hi), None, setup, compile, None, solver)
        public = {k: v for k, v in report.items() if k not in ("w", "stats", "message")}
        out.append(make_result(config, report["w"], report["stats"], [public], setup)
                   if report["success"] else None)
    return out


def solve(config: OcpConfig, setup: Setup | None = None, n_jobs: int = 1,
          warm_start: OcpResult | None = None, compile: bool = True,
          warm_max_iter: int = WARM_MAX_ITER, solver: str = "ipopt") -> OcpResult:
    """Solve the co-design OCP of ``config`` (Eq. 7-9; multistart over the spring
    phase when the design is free) and return the best solution.

    Settings that make the problem infeasible before any solve (see
    :func:`~ams.ocp.diagnose.refuse_infeasible`) raise
    :class:`~ams.ocp.problem.OcpInfeasibleError` at once. Every start is reported in
    ``result.starts`` (initial design, IPOPT status, cost, design, iterations, wall
    time). ``warm_start``: a previous result whose trajectories (interpolated onto this
    horizon if its N differs, see :func:`~ams.ocp.guess.warm_guess`) and design start a
    single solve instead of the multistart, of at most ``warm_max_iter`` IPOPT
    iterations (a guess that needs more is a poor one: callers such as the sweep fall
    back to the multistart, which is then faster). ``n_jobs`` > 1 runs the
    starts in that many processes (this one and ``n_jobs - 1`` workers). ``solver``:
    one of ``SOLVERS`` (IPOPT by default, the reference). Raises
    :class:`~ams.ocp.problem.OcpSolveError` (with the statuses) if no start succeeds.
    """
    n_jobs, warm_max_iter = (check_integer(name, value, low=1, high=10**6) for name, value in
                             (("n_jobs", n_jobs), ("warm_max_iter", warm_max_iter)))
    check_instance("config", config, OcpConfig)
    check_choice("solver", solver, SOLVERS)
    if warm_start is not None:
        check_instance("warm_start", warm_start, OcpResult)
        size = np.asarray(warm_start.torque).size
        for name, value, entries in (("design", warm_start.design, config.structure.n_design),
                                     ("torque", warm_start.torque, size),
                                     ("theta", warm_start.theta, size + 1),
                                     ("omega", warm_start.omega, size + 1)):
            check_vector(f"warm_start.{name}", value, size=entries)
    refuse_infeasible(config, setup)
    if warm_start is not None:
        design0 = np.clip(warm_start.design, *design_bounds(config))
        w0 = warm_guess(config, design0, warm_start.theta, warm_start.omega, warm_start.torque)
        reports = [_solve_start(config, design0, w0, setup, compile, warm_max_iter, solver)]
    else:
        designs = start_designs(config)
        if n_jobs > 1 and len(designs) > 1:
            reports = _multistart_shared(config, designs, setup, compile, n_jobs, solver)
        else:
            reports = [_solve_start(config, d0, None, setup, compile, None, solver)
                       for d0 in designs]
    ok = [r for r in reports if r["success"]]
    public = [{k: v for k, v in r.items() if k not in ("w", "stats", "message")}
              for r in reports]
    if not ok:
        messages = sorted({r.get("message", r["status"]) for r in reports})
        raise OcpSolveError("; ".join(sorted({r["status"] for r in reports})),
                            f"all {len(reports)} starts failed: " + " | ".join(messages))
    best = min(ok, key=lambda r: r["cost"])
    return make_result(config, best["w"], best["stats"], public, setup)
