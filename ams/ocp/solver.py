"""The IPOPT solver of the co-design OCP's NLP (:mod:`ams.ocp.transcription`, Eq. 7-8),
built once per *structure* (horizon, spring structure, linkage choices, speed-bound
basis) and reused; ``theta_init`` and ``alpha`` are NLP parameters.

The NLP's functions come from :mod:`ams.core.stagewise`: the horizon's compiled library if
it is on disk, else the per-stage library mapped over the horizon, swapped for the
horizon's library (compiled in the background) once the solves have taken
:data:`UPGRADE_AFTER` s of CPU.
"""

from __future__ import annotations

import dataclasses
import time
from concurrent.futures import Future
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import Any, Literal, Protocol, overload

import casadi as ca
import numpy as np

from ..core import stagewise
from ..core.params import Setup, setup_or_default
from ..drivetrain.model import DrivetrainConfig
from .bounds import constraint_bounds
from .problem import OcpConfig, OcpSolveError
from .transcription import Layout, nlp_parameters, objective, stage_function, variable_bounds

#: CPU time (s) of the solves with the mapped per-stage functions after which a solver
#: compiles its per-horizon library in the background (about twice what the compile
#: costs; a single cold multistart at 600 RPM stays below it, a theta_init sweep at one
#: speed passes it after some ten points).
UPGRADE_AFTER = 3.0

#: IPOPT's settings. The multipliers of the parameters are not computed (no
#: ``nlp_grad``): the per-horizon library has no derivatives of f and g, and no
#: result uses them. MUMPS orders the KKT matrix by QAMD (pivot order 6), which
#: factors it about 15 % faster than its automatic choice here, and does not permute
#: or scale it first (``mumps_permuting_scaling`` 0 instead of 7): on a poor start
#: (far from feasible, large Hessian regularisation) the permutation made each
#: iteration 10-100 times slower, e.g. 145 iterations in 29 s where 181 take 3.4 s
#: (adaptive spring, A = 4 N m, 600 RPM, theta_init = pi/4), and starts of the
#: envelope sizing ran for many minutes; on the usual starts it changes nothing.
#: IPOPT trusts MUMPS' solution of each step's linear system (``fast_step_computation``:
#: no residual check, no iterative refinement): on the usual starts the same iterates
#: and optima, on poor ones other iterates (the envelope's optima unchanged); about
#: 10 % less time per solve at 600 RPM and 20 % on the envelope's slowest starts.
#: Tried and not kept: MUMPS without scaling or with scaling 1 or 4 (with it, 7 to 14
#: of the envelope's 25 slowest starts ran into a 6 s limit where they took 1-3 s),
#: no NLP scaling and no second-order corrections (faster on some starts, slower on
#: others: the envelope as a whole no faster), SPRAL (twice as slow as MUMPS here).
#: Measured again beside these settings in one process (the multistart's five starts at
#: 600 RPM, ratio of the median fastest-of-3 times, loaded machine): ``mu_oracle``
#: probing 1.27 (25-41 iterations where these take 19-26) and loqo 1.02 (22-39), MUMPS
#: scaling 0 0.95 and ``linear_system_scaling`` none 0.96 (the same iterations: noise),
#: ``bound_push = bound_frac = 1e-4`` 0.93 (19-23 iterations; optimum moved by 6e-8),
#: ``mehrotra_algorithm`` fails (1000 iterations). None is near the 0.4 goal.
IPOPT_OPTIONS = {
    "ipopt.print_level": 0,
    "calc_lam_p": False,
    "no_nlp_grad": True,
    "ipopt.sb": "yes",
    "ipopt.mu_strategy": "adaptive",
    "ipopt.tol": 1e-8,
    "ipopt.max_iter": 1000,
    "ipopt.linear_solver": "mumps",
    "ipopt.mumps_pivot_order": 6,
    "ipopt.mumps_permuting_scaling": 0,
    "ipopt.fast_step_computation": "yes",
    "print_time": False,
}


class _Upgrade(Protocol):
    """Build the per-horizon library now (``wait``) or start compiling it."""

    @overload
    def __call__(self, wait: Literal[True]) -> stagewise.StagewiseNlp: ...
    @overload
    def __call__(self, wait: Literal[False]) -> Future: ...


@dataclass
class OcpSolver:
    """An IPOPT solver for one NLP structure, built once and reused for many solves
    (different bounds, fixed designs, theta_init, alpha, initial guesses); ``n``
    intervals of ``sample_time`` s, ``build_time`` in s."""

    n: int
    sample_time: float
    drivetrain: DrivetrainConfig
    setup: Setup
    solver: ca.Function
    layout: Layout
    build_time: float
    basis: str = "time"
    compiled: str = "none"
    library: str = ""
    upgrade: _Upgrade | None = None
    mapped_time: float = 0.0  # s of CPU
    pending: Future | None = None
    nlp: stagewise.StagewiseNlp | None = None
    capped: dict = dataclasses.field(default_factory=dict)

    def _refresh(self) -> None:
        """Switch to the per-horizon C library (:mod:`ams.core.stagewise`) once it is on
        disk or compiled by :attr:`pending`; start compiling it in the background once
        the solves with the mapped per-stage functions have taken
        :data:`UPGRADE_AFTER` s of CPU. The two give the same numbers."""
        if self.compiled != "stage" or self.upgrade is None:
            return
        nlp = None
        if self.pending is not None and self.pending.done():
            nlp, self.pending = self.pending.result(), None
        if nlp is None and self.pending is None and Path(self.library).exists():
            nlp = self.upgrade(wait=True)
        if nlp is not None:
            self.solver, self.compiled, self.nlp, self.capped = _nlpsol(nlp), nlp.compiled, nlp, {}
        elif self.pending is None and self.mapped_time >= UPGRADE_AFTER:
            self.pending = self.upgrade(wait=False)

    def solve(self, config: OcpConfig, guess: np.ndarray, max_iter: int | None = None
              ) -> tuple[np.ndarray, dict]:
        """Solve for the bounds of ``config`` from initial guess w0; return (w, stats).
        ``max_iter``: IPOPT's iteration limit for this solve (default that of
        :data:`IPOPT_OPTIONS`; a solver with another limit is built once and kept).

        Raises :class:`~ams.ocp.problem.OcpSolveError` unless IPOPT reports success
        (the last iterate is never returned), and ``ValueError`` if ``config`` has
        another structure than this solver.
        """
        structure = dataclasses.replace(config.drivetrain(), theta_init=0.0)
        basis = config.bounds.basis
        if (config.n, config.sample_time, structure, basis) != (
                self.n, self.sample_time, self.drivetrain, self.basis):
            raise ValueError(f"config (N = {config.n}, {structure}, {basis} bounds) does not "
                             f"match this solver (N = {self.n}, {self.drivetrain}, "
                             f"{self.basis} bounds)")
        lbw, ubw = variable_bounds(config, self.layout)
        lbg, ubg = constraint_bounds(config)
        w0 = np.clip(guess, lbw, ubw)
        self._refresh()
        solver = self.solver
        if max_iter is not None and self.nlp is not None:
            if max_iter not in self.capped:
                self.capped[max_iter] = _nlpsol(self.nlp, {"ipopt.max_iter": int(max_iter)})
            solver = self.capped[max_iter]
        t0, c0 = time.perf_counter(), time.process_time()
        sol = solver(x0=w0, lbx=lbw, ubx=ubw, lbg=lbg, ubg=ubg, p=nlp_parameters(config))
        wall = time.perf_counter() - t0
        if self.compiled == "stage":
            self.mapped_time += time.process_time() - c0
        stats = dict(solver.stats())
        stats["wall"] = wall
        if not stats.get("success", False):
            from .diagnose import likely_causes

            status = str(stats.get("return_status", "unknown"))
            raise OcpSolveError(status, f"rpm={config.rpm}, theta_init={config.theta_init}, "
                                        f"spring={config.spring.name}"
                                + likely_causes(config, self.layout, np.asarray(sol["x"]).ravel(),
                                                status))
        w = np.asarray(sol["x"]).ravel()
        stats["cost"] = float(sol["f"])
        return w, stats


@cache
def build_solver(n: int, sample_time: float, drivetrain: DrivetrainConfig,
                 setup: Setup | None = None, compile: bool | str = True, basis: str = "time"
                 ) -> OcpSolver:
    """Build (once per structure, then cached in this process) the IPOPT solver of
    the OCP (Eq. 7-8) with N = n intervals of ``sample_time`` s and speed bounds in
    ``basis`` ("time": variable bounds; "angle": constraint rows, Eq. 8b).
    ``drivetrain.theta_init`` is ignored: theta_init is an NLP parameter. ``compile``:
    see :func:`ams.core.stagewise.build`; True (the default) uses the horizon's compiled
    library if it is on disk, else the per-stage one, and compiles the horizon's in
    the background once the solves have taken :data:`UPGRADE_AFTER` s of CPU."""
    s = setup_or_default(setup)
    t0 = time.perf_counter()
    dconf = dataclasses.replace(drivetrain, theta_init=0.0)
    layout = Layout(n, dconf.spring.n_design)
    data = np.zeros((1, n))
    stage = stage_function(dconf, s, sample_time, basis)
    args = (stage, layout.stage_index(), layout.n_w, data, stage.size1_in(2))
    cost = objective(layout, sample_time)
    nlp = stagewise.build(*args, compile=compile, objective=cost)

    @overload
    def upgrade(wait: Literal[True]) -> stagewise.StagewiseNlp: ...
    @overload
    def upgrade(wait: Literal[False]) -> Future: ...
    def upgrade(wait: bool) -> stagewise.StagewiseNlp | Future:
        if wait:
            return stagewise.build(*args, compile=True, objective=cost)
        return stagewise.compile_horizon_later(*args, objective=cost)

    return OcpSolver(n=n, sample_time=sample_time, drivetrain=dconf, setup=s,
                     solver=_nlpsol(nlp), layout=layout, build_time=time.perf_counter() - t0,
                     basis=basis, compiled=nlp.compiled, library=nlp.library,
                     upgrade=upgrade if compile is True else None, nlp=nlp)


def _nlpsol(nlp: stagewise.StagewiseNlp, extra: dict | None = None) -> ca.Function:
    opts: dict[str, Any] = dict(IPOPT_OPTIONS, grad_f=nlp.grad_f, jac_g=nlp.jac_g,
                                hess_lag=nlp.hess_lag, **(extra or {}))
    return ca.nlpsol("ams_ocp", "ipopt", nlp.nlp, opts)


def solver_for(config: OcpConfig, setup: Setup | None = None, compile: bool = True
               ) -> OcpSolver:
    """The (cached) IPOPT solver of Eq. 7-8 for the structure of ``config``."""
    dconf = dataclasses.replace(config.drivetrain(), theta_init=0.0)
    return build_solver(config.n, config.sample_time, dconf, setup_or_default(setup), compile,
                        config.bounds.basis)
