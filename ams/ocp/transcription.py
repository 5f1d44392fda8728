"""Transcription of the co-design OCP into one NLP (Sec. 3.2, Eq. 7-8).

Decision variables ``w = (p, x_0, u_0, x_1, u_1, ..., x_N)``: the spring design p
(the spring kind's ``n_design`` entries), the reduced states ``x_k = (theta_motor,
omega_motor)`` at ``t_k = k Ts`` and the zero-order-hold motor torque u_k. Each
interval contributes the trapezoidal ("central Euler", Eq. 7b) step

    x_{k+1} = x_k + Ts/2 (f(x_k, u_k, p) + f(x_{k+1}, u_k, p)),

(plus, for speed bounds in crank angle, the rows of :func:`~ams.ocp.bounds.angle_rows`)
and the cost (Eq. 8a, times Ts, which does not move the optimum) is the quadratic

    Ts sum_k u_k^2 + alpha Ts sum_{k>=1} ((u_k - u_{k-1}) / Ts)^2,

evaluated on the whole vector (:func:`objective`).

One solver is built per *structure* (horizon, spring structure, linkage choices,
speed-bound basis) and reused; ``theta_init`` and ``alpha`` are NLP parameters.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable
from concurrent.futures import Future
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import casadi as ca
import numpy as np

from .. import drivetrain, stagewise
from ..drivetrain import DrivetrainConfig
from ..params import Setup, setup_or_default
from .bounds import (
    N_ANGLE_PARAMS,
    angle_bound_parameters,
    angle_rows,
    constraint_bounds,
    design_bounds,
    speed_bounds,
)
from .problem import OcpConfig, OcpSolveError

__all__ = [
    "IPOPT_OPTIONS",
    "UPGRADE_AFTER",
    "Layout",
    "OcpSolver",
    "build_solver",
    "nlp_parameters",
    "objective",
    "solver_for",
    "stage_function",
    "variable_bounds",
]

#: Solve time (s) with the mapped per-stage functions after which a solver compiles
#: its per-horizon library in the background (about what the compile costs).
UPGRADE_AFTER = 2.0

#: IPOPT's settings. The multipliers of the parameters are not computed (no
#: ``nlp_grad``): the per-horizon library has no derivatives of f and g, and no
#: result uses them. MUMPS orders the KKT matrix by QAMD (pivot order 6), which
#: factors it about 15 % faster than its automatic choice here; the optima agree to
#: rounding (costs to 1e-13 relative, the same iterations).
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
    "print_time": False,
}


@dataclass(frozen=True)
class Layout:
    """Positions in w of the N-interval NLP with a design of ``n_p`` entries: p at
    0..n_p-1, theta_k at n_p+3k, omega_k at n_p+1+3k, u_k at n_p+2+3k, x_N last."""

    n: int
    n_p: int = 2

    @property
    def n_w(self) -> int:
        """Number of decision variables."""
        return self.n_p + 3 * self.n + 2

    def design(self) -> np.ndarray:
        """Indices of p."""
        return np.arange(self.n_p)

    def theta(self) -> np.ndarray:
        """Indices of theta_0..theta_N (rad)."""
        return self.n_p + 3 * np.arange(self.n + 1)

    def omega(self) -> np.ndarray:
        """Indices of omega_0..omega_N (rad/s)."""
        return self.n_p + 1 + 3 * np.arange(self.n + 1)

    def torque(self) -> np.ndarray:
        """Indices of u_0..u_{N-1} (N m)."""
        return self.n_p + 2 + 3 * np.arange(self.n)

    def stage_index(self) -> np.ndarray:
        """(N, 5 + n_p) positions of each stage's local vector v_k (see
        :func:`stage_function`)."""
        k = np.arange(self.n)
        o = self.n_p
        cols = [o + 3 * k, o + 1 + 3 * k, o + 2 + 3 * k, o + 3 + 3 * k, o + 4 + 3 * k]
        cols += [np.full_like(k, j) for j in range(self.n_p)]
        return np.stack(cols, axis=1)

    def pack(self, design: np.ndarray, theta: np.ndarray, omega: np.ndarray,
             torque: np.ndarray) -> np.ndarray:
        """The vector w of a design and trajectories (rad, rad/s, N m)."""
        w = np.zeros(self.n_w)
        w[self.design()] = design
        w[self.theta()], w[self.omega()], w[self.torque()] = theta, omega, torque
        return w


def stage_function(dconf: DrivetrainConfig, setup: Setup, ts: float, basis: str = "time"
                   ) -> ca.Function:
    """Constraints of one interval, ``(v, d, P) -> (0, g)`` (the cost is the global
    :func:`objective`), with
    v = (theta_k, omega_k, u_k, theta_k+1, omega_k+1, p), d = (one unused per-stage
    constant), P = (theta_init in rad, alpha in s^2) (+ the angle-bound parameters for
    the angle basis). g: the trapezoid residual scaled by 1/Ts (rad/s, rad/s^2) and,
    for the angle basis, the speed-bound rows at node k+1."""
    n_p = dconf.spring.n_design
    n_par = 2 + (N_ANGLE_PARAMS if basis == "angle" else 0)
    v = ca.SX.sym("v", 5 + n_p)
    d = ca.SX.sym("d", 1)
    par = ca.SX.sym("P", n_par)
    xk, uk, xk1, p = v[0:2], v[2], v[3:5], v[5:5 + n_p]
    fk = drivetrain.reduced_rhs(xk, uk, p, dconf, setup, theta_init=par[0])
    fk1 = drivetrain.reduced_rhs(xk1, uk, p, dconf, setup, theta_init=par[0])
    g = (xk1 - xk) / ts - 0.5 * (fk + fk1)
    if basis == "angle":
        g = ca.vertcat(g, angle_rows(xk1[0], xk1[1], par[2:]))
    return ca.Function("ams_interval", [v, d, par], [ca.SX(0), g])


def objective(layout: Layout, ts: float) -> Callable[[ca.MX, ca.MX], ca.MX]:
    """The cost of Eq. 8a times Ts on the whole decision vector, ``Ts sum_k u_k^2 +
    alpha Ts sum_{k>=1} ((u_k - u_{k-1}) / Ts)^2`` with alpha = P[1] (s^2): a
    quadratic, evaluated and differentiated directly (its Hessian is constant)."""
    idx = layout.torque().tolist()

    def cost(w: ca.MX, par: ca.MX) -> ca.MX:
        u = w[idx]
        return ts * ca.sumsqr(u) + par[1] / ts * ca.sumsqr(u[1:] - u[:-1])

    return cost


def nlp_parameters(config: OcpConfig) -> list[float]:
    """The NLP parameter vector P: (theta_init in rad, alpha in s^2) and, for the
    angle basis, :func:`~ams.ocp.bounds.angle_bound_parameters`."""
    extra = angle_bound_parameters(config) if config.bounds.basis == "angle" else []
    return [config.theta_init, config.alpha, *extra]


def variable_bounds(config: OcpConfig, layout: Layout) -> tuple[np.ndarray, np.ndarray]:
    """Bounds on w: design, speed (8b; for the angle basis only the envelope
    ``0 <= omega <= (1 + tol) omega_mean`` and rest at the end, the rest are
    constraint rows), torque (8c), end angle (8d), rest start (8e); in rad, rad/s,
    N m and the design's units."""
    lbw = np.full(layout.n_w, -np.inf)
    ubw = np.full(layout.n_w, np.inf)
    lbw[layout.design()], ubw[layout.design()] = design_bounds(config)
    if config.bounds.basis == "angle":
        lb = np.zeros(config.n + 1)
        ub = np.full(config.n + 1, (1 + config.bounds.tolerance) * config.mean_speed)
        ub[-1] = 0.0
    else:
        lb, ub = speed_bounds(config)
    lbw[layout.omega()], ubw[layout.omega()] = lb, ub
    lbw[layout.torque()], ubw[layout.torque()] = -config.torque_limit, config.torque_limit
    th = layout.theta()
    lbw[th[0]] = ubw[th[0]] = 0.0
    lbw[th[-1]] = ubw[th[-1]] = config.revolutions * 2 * np.pi
    lbw[layout.omega()[0]] = ubw[layout.omega()[0]] = 0.0
    return lbw, ubw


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
    upgrade: Callable[[bool], stagewise.StagewiseNlp | Future] | None = None
    mapped_time: float = 0.0
    pending: Future | None = None
    nlp: stagewise.StagewiseNlp | None = None
    capped: dict = dataclasses.field(default_factory=dict)

    def _refresh(self) -> None:
        """Switch to the per-horizon C library (:mod:`ams.stagewise`) once it is on
        disk or compiled by :attr:`pending`; start compiling it in the background once
        the solves with the mapped per-stage functions have taken
        :data:`UPGRADE_AFTER` s. The two give the same numbers."""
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
        t0 = time.perf_counter()
        solver = self.solver
        if max_iter is not None and self.nlp is not None:
            if max_iter not in self.capped:
                self.capped[max_iter] = _nlpsol(self.nlp, {"ipopt.max_iter": int(max_iter)})
            solver = self.capped[max_iter]
        sol = solver(x0=w0, lbx=lbw, ubx=ubw, lbg=lbg, ubg=ubg, p=nlp_parameters(config))
        wall = time.perf_counter() - t0
        if self.compiled == "stage":
            self.mapped_time += wall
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
    see :func:`ams.stagewise.build`; True (the default) uses the horizon's compiled
    library if it is on disk, else the per-stage one, and compiles the horizon's in
    the background once the solves have taken :data:`UPGRADE_AFTER` s."""
    s = setup_or_default(setup)
    t0 = time.perf_counter()
    dconf = dataclasses.replace(drivetrain, theta_init=0.0)
    layout = Layout(n, dconf.spring.n_design)
    data = np.zeros((1, n))
    stage = stage_function(dconf, s, sample_time, basis)
    args = (stage, layout.stage_index(), layout.n_w, data, stage.size1_in(2))
    cost = objective(layout, sample_time)
    nlp = stagewise.build(*args, compile=compile, objective=cost)

    def upgrade(wait: bool) -> stagewise.StagewiseNlp | Future:
        if wait:
            return stagewise.build(*args, compile=True, objective=cost)
        return stagewise.compile_horizon_later(*args, objective=cost)

    return OcpSolver(n=n, sample_time=sample_time, drivetrain=dconf, setup=s,
                     solver=_nlpsol(nlp), layout=layout, build_time=time.perf_counter() - t0,
                     basis=basis, compiled=nlp.compiled, library=nlp.library,
                     upgrade=upgrade if compile is True else None, nlp=nlp)


def _nlpsol(nlp: stagewise.StagewiseNlp, extra: dict | None = None) -> ca.Function:
    opts = dict(IPOPT_OPTIONS, grad_f=nlp.grad_f, jac_g=nlp.jac_g, hess_lag=nlp.hess_lag,
                **(extra or {}))
    return ca.nlpsol("ams_ocp", "ipopt", nlp.nlp, opts)


def solver_for(config: OcpConfig, setup: Setup | None = None, compile: bool = True
               ) -> OcpSolver:
    """The (cached) IPOPT solver of Eq. 7-8 for the structure of ``config``."""
    dconf = dataclasses.replace(config.drivetrain(), theta_init=0.0)
    return build_solver(config.n, config.sample_time, dconf, setup_or_default(setup), compile,
                        config.bounds.basis)
