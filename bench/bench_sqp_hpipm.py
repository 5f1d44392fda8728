"""CasADi's SQP method with HPIPM (a Riccati-based interior-point QP solver) for its
QPs, on the co-design OCP in fatrop's stage form (:mod:`ams.ocp.stages`), beside the
IPOPT solver in one process: one 600 RPM revolution (N = 300), the multistart's third
start, and the same SQP started at IPOPT's optimum. Prints iterations, times, their
ratio to IPOPT's solve against the goal (0.4) and the optimum's difference. Not a
test: timings depend on the machine's load."""

from __future__ import annotations

import dataclasses
import time

import casadi as ca
import numpy as np

from ams.core import jit, stagewise
from ams.core.params import default_setup
from ams.ocp import OcpConfig, fatrop, guess
from ams.ocp import solver as ocp_solver
from ams.ocp.stages import objective, stage_form_function
from ams.ocp.transcription import nlp_parameters, variable_bounds

GOAL = 0.4  # SQP-HPIPM solve / IPOPT solve
MAX_ITER = 100


def _oracle(config: OcpConfig, fs: fatrop.FatropSolver) -> ca.Function:
    """The stage form's NLP with the functions sqpmethod asks for, compiled."""
    dconf = dataclasses.replace(config.drivetrain(), theta_init=0.0)
    stage = stage_form_function(dconf, default_setup(), config.sample_time, config.bounds.basis)
    args = (stage, fs.stages.stage_index(), fs.stages.n_w, np.zeros((1, config.n)),
            stage.size1_in(2))
    cost = objective(fs.stages, config.sample_time)
    key = "sqp " + stagewise.horizon_key(*args, objective=cost)
    lib = jit.library_path("ams_sqp", key)
    if not lib.exists():
        nlp = stagewise.build(*args, compile=False, objective=cost)
        w, p = nlp.nlp["x"], nlp.nlp["p"]
        lam_f, lam_g = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", nlp.n_g)
        f, g = nlp.nlp["f"], nlp.nlp["g"]
        _, grad = nlp.grad_f(w, p)
        _, jac = nlp.jac_g(w, p)
        upper = nlp.hess_lag(w, p, lam_f, lam_g)
        hess = upper + upper.T - ca.diag(ca.diag(upper))
        grad_l = lam_f * grad + ca.mtimes(jac.T, lam_g)
        xp, lam = ["x", "p"], ["x", "p", "lam_f", "lam_g"]
        jit.compile_library([
            ca.Function("nlp", [w, p], [f, g], xp, ["f", "g"]),
            ca.Function("nlp_jac_fg", [w, p], [f, grad, g, jac], xp,
                        ["f", "grad_f_x", "g", "jac_g_x"]),
            ca.Function("nlp_grad", [w, p, lam_f, lam_g],
                        [f, g, grad_l, ca.MX.zeros(p.sparsity())], lam,
                        ["f", "g", "grad_gamma_x", "grad_gamma_p"]),
            ca.Function("nlp_hess_l", [w, p, lam_f, lam_g], [hess], lam, ["hess_gamma_x_x"])],
            "ams_sqp", key)
    return ca.external("nlp", str(lib))


def main() -> None:
    config = OcpConfig(revolutions=1.0)
    fs, ipopt = fatrop.fatrop_solver_for(config), ocp_solver.solver_for(config)
    structure = fs.stages.structure(fs.n_rows - fs.stages.n_x)
    opts = {"qpsol": "hpipm", "print_time": False, "max_iter": MAX_ITER, "tol_pr": 1e-8,
            "tol_du": 1e-8, "print_iteration": False, "print_header": False,
            "print_status": False, "calc_lam_p": False, "convexify_strategy": "regularize",
            "qpsol_options": dict(structure, hpipm={"iter_max": 300, "mode": "robust"},
                                  error_on_fail=False)}
    sqp = ca.nlpsol("ams_ocp_sqp", "sqpmethod", _oracle(config, fs), opts)
    w0 = guess.inverse_dynamics_guess(config, guess.start_designs(config)[2])
    lbw, ubw = variable_bounds(config, fs.layout)
    lo, hi = fs.stages.bounds_from_layout(fs.layout, lbw, ubw)
    lbg, ubg = fs._row_bounds(config)
    w_i, s_i = ipopt.solve(config, w0)
    w_i, s_i = ipopt.solve(config, w0)  # warm
    for label, start in (("cold start", w0), ("at IPOPT's optimum", w_i)):
        v0 = np.clip(fs.stages.from_layout(fs.layout, np.clip(start, lbw, ubw)), lo, hi)
        t0 = time.perf_counter()
        sol = sqp(x0=v0, lbx=lo, ubx=hi, lbg=lbg, ubg=ubg, p=nlp_parameters(config))
        wall = time.perf_counter() - t0
        st = sqp.stats()
        w = np.clip(fs.stages.to_layout(fs.layout, np.asarray(sol["x"]).ravel()), lbw, ubw)
        d_rel = np.max(np.abs(w[:2] - w_i[:2]) / np.abs(w_i[:2]))
        ratio = wall / s_i["wall"]
        print(f"SQP-HPIPM, N = {config.n}, {label}: {st['return_status']}, "
              f"{st['iter_count']} it, {wall:.3f} s ({wall / max(st['iter_count'], 1):.3f} s/it)"
              f" vs IPOPT {s_i['wall']:.3f} s, {s_i['iter_count']} it: ratio {ratio:.1f} -> "
              f"ratio to goal ({GOAL}) {ratio / GOAL:.1f}; design rel. diff {d_rel:.1e}")


if __name__ == "__main__":
    main()
