"""A fatrop solver of the co-design OCP (Eq. 7-8), the alternative to the IPOPT one
of :mod:`ams.ocp.solver`: the same problem in the stage form of :mod:`.stages`,
solved by fatrop's Riccati-based interior point (CasADi's ``"fatrop"`` nlpsol
plugin, manual stage structure), built once per structure like the IPOPT solver.

fatrop takes no user derivative functions, so the stage form's exact sparse
functions (:mod:`ams.core.stagewise`) are compiled into one C library under the
names CasADi's solver asks its NLP for (``nlp_f``, ``nlp_g``, ``nlp_grad_f``,
``nlp_jac_g``, ``nlp_grad``, ``nlp_hess_l``): a compiled NLP answers those from the
library. A solve that fatrop does not report as successful (or that throws) raises
:class:`~ams.ocp.problem.OcpSolveError` like a failed IPOPT solve: its last iterate
is never returned.

Measured on the paper's problem (600 RPM, N = 2100, the multistart's five starts)
against the IPOPT solver, side by side in one process: the same optimum (cost to
2e-8, design to 6e-7, relative; fatrop lands on the same digits from every start),
but 32-41 fatrop iterations where IPOPT takes 19-26, and fatrop's search direction
(the Riccati recursion over the 2100 stages of 5 states and 3 controls) alone takes
1.3-3.4 times IPOPT's whole solve, its function evaluations (with the interface's
copies into the stage blocks) 2-5 times IPOPT's: a solve takes 2.5-6 times as long
(median ratio 4), and CasADi's set-up of the stage structure costs some 15-20 s per
horizon and process. The BLASFEO library under fatrop in the CasADi 3.8.2 wheel is
its generic build (no AVX or FMA instructions in ``libblasfeo.so``, only the 4x4
reference kernels), which is the likely reason a Riccati step costs more than MUMPS'
factorisation of the whole banded KKT system here. Over the envelope sizing's cold
starts (24 points x 5 starts, unit amplitudes 2 and 16 N m) fatrop reaches the
point's best from 229 of the 240 starts (IPOPT from 198) and fails once (IPOPT
never), in 3.1 times IPOPT's wall time. So this solver is kept as an independent
check of the IPOPT one, not as the default. CasADi's set-up of the fatrop solver
grows with the square of the horizon (0.07 s at N = 200, 0.14 s at N = 300, 6.2-6.4 s
at N = 2100), so the paper-size solver costs some 6 s per process before its first
solve.

The next lever tried, CasADi's ``sqpmethod`` with HPIPM (also a Riccati-based
interior point, for the QPs) on the same stage form (``bench/bench_sqp_hpipm.py``, one
revolution, N = 300), does not pay either: from the multistart's start HPIPM fails on
the first QPs (its speed and robust modes, up to 300 iterations) and the SQP stops
after 5 iterations 17 % away from the optimal design (with 100 iterations and failed
QPs ignored it ends infeasible); started at IPOPT's optimum it stays there in 2
iterations, but each costs 0.13-0.38 s, 2-5 times IPOPT's whole solve (0.05-0.07 s).
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field
from functools import cache
from typing import Any

import casadi as ca
import numpy as np

from ..core import jit, stagewise
from ..core.params import Setup, setup_or_default
from ..drivetrain.model import DrivetrainConfig
from .bounds import constraint_bounds
from .problem import OcpConfig, OcpSolveError
from .stages import StageLayout, objective, stage_form_function
from .transcription import Layout, nlp_parameters, variable_bounds

#: fatrop's settings: IPOPT's tolerance and iteration limit (:data:`ams.ocp.solver.IPOPT_OPTIONS`).
FATROP_OPTIONS = {"tol": 1e-8, "max_iter": 1000, "print_level": 0}
#: Name of the compiled stage-form library (its file name adds a hash of the key).
LIBRARY = "ams_fatrop"
_NAMES = ("nlp", "nlp_f", "nlp_g", "nlp_grad_f", "nlp_jac_g", "nlp_grad", "nlp_hess_l")


def _nlp_functions(nlp: stagewise.StagewiseNlp) -> list[ca.Function]:
    """The functions CasADi's nlpsol asks a compiled NLP for, from the stage form's
    exact sparse pieces (the Lagrangian Hessian as a full symmetric matrix)."""
    w, p = nlp.nlp["x"], nlp.nlp["p"]
    lam_f, lam_g = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", nlp.n_g)
    f, g = nlp.nlp["f"], nlp.nlp["g"]
    _, grad = nlp.grad_f(w, p)
    _, jac = nlp.jac_g(w, p)
    upper = nlp.hess_lag(w, p, lam_f, lam_g)
    hess = upper + upper.T - ca.diag(ca.diag(upper))
    grad_l = lam_f * grad + ca.mtimes(jac.T, lam_g)
    xp, lam = ["x", "p"], ["x", "p", "lam_f", "lam_g"]
    return [ca.Function("nlp", [w, p], [f, g], xp, ["f", "g"]),
            ca.Function("nlp_f", [w, p], [f], xp, ["f"]),
            ca.Function("nlp_g", [w, p], [g], xp, ["g"]),
            ca.Function("nlp_grad_f", [w, p], [grad], xp, ["grad_f_x"]),
            ca.Function("nlp_jac_g", [w, p], [g, jac], xp, ["g", "jac_g_x"]),
            ca.Function("nlp_grad", [w, p, lam_f, lam_g],
                        [f, g, grad_l, ca.MX.zeros(p.sparsity())], lam,
                        ["f", "g", "grad_gamma_x", "grad_gamma_p"]),
            ca.Function("nlp_hess_l", [w, p, lam_f, lam_g], [grad_l, hess], lam,
                        ["grad_gamma_x", "hess_gamma_x_x"])]


@dataclass
class FatropSolver:
    """A fatrop solver for one NLP structure (horizon ``n``, ``sample_time`` s, the
    drivetrain's structure, speed-bound ``basis``), built once and reused; the same
    ``solve`` as :class:`ams.ocp.solver.OcpSolver`. ``build_time`` in s."""

    n: int
    sample_time: float
    drivetrain: DrivetrainConfig
    oracle: ca.Function
    options: dict
    layout: Layout
    stages: StageLayout
    n_rows: int
    build_time: float
    basis: str = "time"
    solvers: dict = field(default_factory=dict)

    def _solver(self, max_iter: int | None) -> ca.Function:
        key = FATROP_OPTIONS["max_iter"] if max_iter is None else int(max_iter)
        if key not in self.solvers:
            opts = dict(self.options, fatrop=dict(FATROP_OPTIONS, max_iter=key))
            self.solvers[key] = ca.nlpsol("ams_ocp_fatrop", "fatrop", self.oracle, opts)
        return self.solvers[key]

    def solve(self, config: OcpConfig, guess: np.ndarray, max_iter: int | None = None
              ) -> tuple[np.ndarray, dict]:
        """Solve for the bounds of ``config`` from the transcription's initial guess
        w0 (:class:`~ams.ocp.transcription.Layout`); return (w, stats) in the
        transcription's layout, stats as IPOPT's (``return_status``, ``iter_count``,
        ``wall`` s, ``cost``, the ``t_wall_*`` of the function evaluations) plus
        fatrop's own times (``fatrop``). Raises
        :class:`~ams.ocp.problem.OcpSolveError` unless fatrop reports success, and
        ``ValueError`` if ``config`` has another structure than this solver."""
        structure = dataclasses.replace(config.drivetrain(), theta_init=0.0)
        if (config.n, config.sample_time, structure, config.bounds.basis) != (
                self.n, self.sample_time, self.drivetrain, self.basis):
            raise ValueError(f"config (N = {config.n}, {structure}, {config.bounds.basis} "
                             f"bounds) does not match this solver (N = {self.n}, "
                             f"{self.drivetrain}, {self.basis} bounds)")
        lbw, ubw = variable_bounds(config, self.layout)
        lo, hi = self.stages.bounds_from_layout(self.layout, lbw, ubw)
        lbg, ubg = self._row_bounds(config)
        v0 = np.clip(self.stages.from_layout(self.layout, np.clip(guess, lbw, ubw)), lo, hi)
        solver = self._solver(max_iter)
        t0 = time.perf_counter()
        where = f"rpm={config.rpm}, theta_init={config.theta_init}, spring={config.spring.name}"
        try:
            sol = solver(x0=v0, lbx=lo, ubx=hi, lbg=lbg, ubg=ubg, p=nlp_parameters(config))
        except RuntimeError as exc:  # fatrop throws on some failures (e.g. NaN steps)
            raise OcpSolveError("fatrop exception", f"{where}; {str(exc)[-200:]}",
                                solver="fatrop") from exc
        stats: dict[str, Any] = dict(solver.stats())
        stats["wall"] = time.perf_counter() - t0
        code = stats.get("return_status", "unknown")
        if not stats.get("success", False):
            raise OcpSolveError(f"fatrop return status {code}", where, solver="fatrop")
        stats["return_status"] = "Solve_Succeeded"
        # onto the bounds, which the interior point relaxes by 1e-8 (relative), as
        # CasADi does for IPOPT's solution
        w = np.clip(self.stages.to_layout(self.layout, np.asarray(sol["x"]).ravel()), lbw, ubw)
        u = w[self.layout.torque()]
        ts = config.sample_time
        # the transcription's cost (Eq. 8a times Ts) at the solution
        stats["cost"] = float(ts * np.sum(u**2) + config.alpha / ts * np.sum(np.diff(u) ** 2))
        return w, stats

    def _row_bounds(self, config: OcpConfig) -> tuple[np.ndarray, np.ndarray]:
        """Bounds of the stage form's rows: 0 on the gaps, the transcription's on its
        own stage rows."""
        n_gap = self.stages.n_x
        lbg, ubg = (np.broadcast_to(np.asarray(b, float), (config.n * (self.n_rows - n_gap),))
                    .reshape(config.n, -1) for b in constraint_bounds(config))
        zeros = np.zeros((config.n, n_gap))
        return (np.hstack([zeros, lbg]).ravel(), np.hstack([zeros, ubg]).ravel())


@cache
def build_fatrop_solver(n: int, sample_time: float, drivetrain: DrivetrainConfig,
                        setup: Setup | None = None, basis: str = "time") -> FatropSolver:
    """Build (once per structure, then cached in this process) the fatrop solver of
    the OCP (Eq. 7-8) with N = n intervals of ``sample_time`` s and speed bounds in
    ``basis``; its compiled library is cached on disk (:mod:`ams.core.jit`).
    ``drivetrain.theta_init`` is ignored: theta_init is an NLP parameter."""
    s = setup_or_default(setup)
    t0 = time.perf_counter()
    dconf = dataclasses.replace(drivetrain, theta_init=0.0)
    stages = StageLayout(n, dconf.spring.n_design)
    stage = stage_form_function(dconf, s, sample_time, basis)
    args = (stage, stages.stage_index(), stages.n_w, np.zeros((1, n)), stage.size1_in(2))
    cost = objective(stages, sample_time)
    key = "fatrop " + stagewise.horizon_key(*args, objective=cost)
    lib = jit.library_path(LIBRARY, key)
    if jit.load_library(lib, _NAMES[:1]) is None:
        nlp = stagewise.build(*args, compile=False, objective=cost)
        if jit.compile_library(_nlp_functions(nlp), LIBRARY, key) is None:
            raise RuntimeError("the fatrop solver needs a C compiler (gcc or cc)")
    oracle = ca.external("nlp", str(lib))
    n_rows = stage.size1_out(1)
    options = {"structure_detection": "manual", **stages.structure(n_rows - stages.n_x),
               "print_time": False, "calc_lam_p": False}
    solver = FatropSolver(n=n, sample_time=sample_time, drivetrain=dconf, oracle=oracle,
                          options=options, layout=Layout(n, dconf.spring.n_design),
                          stages=stages, n_rows=n_rows, build_time=0.0, basis=basis)
    solver._solver(None)
    solver.build_time = time.perf_counter() - t0
    return solver


def fatrop_solver_for(config: OcpConfig, setup: Setup | None = None) -> FatropSolver:
    """The (cached) fatrop solver of Eq. 7-8 for the structure of ``config``."""
    dconf = dataclasses.replace(config.drivetrain(), theta_init=0.0)
    return build_fatrop_solver(config.n, config.sample_time, dconf, setup_or_default(setup),
                               config.bounds.basis)
