"""The two IPOPT problems of the steady periodic cycle (:mod:`ams.convex.periodic`):
the reduced model's terms along the path and the transcriptions, built once per
structure with :func:`ams.core.stagewise.build` (Sec. 3.2 dynamics, Eq. 5 reduced).

* time domain (:func:`time_solver`) -- as the paper's OCP: states (theta, omega) at
  ``t_k = k T/N``, zero-order-hold torque, the trapezoidal step of Eq. 7b,
  ``omega_N = omega_0``, ``theta_0 = 0``, ``theta_N = 2 pi revolutions``;
* crank-angle grid (:func:`grid_solver`) -- the grid of the relaxation: nodes
  ``theta_i = i h`` (i = 0..K-1, periodic), ``b_i = omega^2`` at the nodes, one
  torque ``u_i`` and one speed ``v_i = sqrt((b_i + b_{i+1}) / 2)`` per interval;
  per interval (at its midpoint angle ``theta_m``) the path form of the reduced
  model

      M(theta_m) (b_{i+1} - b_i) / (2 h) + M'(theta_m) (b_i + b_{i+1}) / 4
          + C(theta_m) v_i = u_i + T_spring(theta_m),

  the interval's time ``h / v_i`` (cumulated in tau, ``tau_K = T``) and cost
  ``u_i^2 h / v_i``. ``M = J_c + J_l r^2`` (kg m^2), ``M' = dM/dtheta_motor``,
  ``C = c_c + c_l r^2`` (N m s/rad), see :func:`path_terms`.

The functions take the checked settings of a :class:`~ams.convex.periodic.PeriodicConfig`.
"""

from __future__ import annotations

from functools import cache
from typing import Any

import casadi as ca
import numpy as np

from ..core import stagewise
from ..core.params import Setup, setup_or_default
from ..drivetrain import linkage as lk
from ..springs.kinds import SpringKind

IPOPT_OPTIONS = {"ipopt.print_level": 0, "ipopt.sb": "yes", "ipopt.tol": 1e-10,
                 "ipopt.constr_viol_tol": 1e-10,
                 "ipopt.mu_strategy": "adaptive", "ipopt.max_iter": 2000,
                 "ipopt.linear_solver": "mumps", "print_time": False}


def path_terms(theta: Any, theta_init: Any, inertia: Any, branch: int = 1, direction: int = 1,
               setup: Setup | None = None) -> tuple[Any, Any, Any]:
    """``(M, M', C)`` of the reduced model at motor angle theta (rad), Eq. 5 reduced:
    ``M omega' + M'/2 omega^2 + C omega = T_motor + T_spring`` with ``M = J_motor +
    J_crank + inertia + J_l r^2`` (kg m^2), ``M' = dM/dtheta = 2 direction J_l r r'``
    and ``C = c_c + c_l r^2`` (N m s/rad); numpy or CasADi."""
    s = setup_or_default(setup)
    if s.table is not None or s.coulomb is not None:
        raise ValueError("the periodic OCP models the four-bar without Coulomb friction; "
                         "this setup has a table load or Coulomb friction")
    kin = lk.kinematics(theta_init + direction * theta, s.linkage, branch)
    r, dr = kin.ratio, kin.ratio_slope
    jl = s.load.inertia
    mass = s.motor.inertia + s.linkage.crank_inertia + inertia + jl * r * r
    return mass, 2 * direction * jl * r * dr, s.linkage.crank_damping + s.load.damping * r * r


@cache
def grid_solver(points: int, h: float, spring: SpringKind, branch: int, direction: int,
                setup: Setup) -> tuple[ca.Function, int]:
    """IPOPT for :func:`.solve_grid` on K = ``points`` intervals of
    ``h`` rad, and the size of its decision vector (the grid problem of the module
    doc); parameters (theta_init, held inertia)."""
    v = ca.SX.sym("v", 7)  # b_i, u_i, tau_i, b_i+1, tau_i+1, p0, p1
    d = ca.SX.sym("d", 1)  # midpoint angle
    par = ca.SX.sym("P", 2)  # theta_init, held inertia
    b0, u, t0, b1, t1, p = v[0], v[1], v[2], v[3], v[4], v[5:7]
    mass, dmass, damp = path_terms(d[0], par[0], par[1], branch, direction, setup)
    speed = ca.sqrt((b0 + b1) / 2)
    res = (mass * (b1 - b0) / (2 * h) + dmass * (b0 + b1) / 4 + damp * speed - u
           - spring.torque(d[0], p))
    stage = ca.Function("ams_periodic_grid", [v, d, par],
                        [u * u * h / speed, ca.vertcat(res, (t1 - t0 - h / speed) / h)])
    i = np.arange(points)
    nxt = (i + 1) % points
    tau_next = np.where(i + 1 < points, 4 + 3 * (i + 1), 2 + 3 * points)
    index = np.stack([2 + 3 * i, 3 + 3 * i, 4 + 3 * i, 2 + 3 * nxt, tau_next,
                      np.zeros_like(i), np.ones_like(i)], axis=1)
    n_w = 2 + 3 * points + 1
    data = (h * np.arange(points) + h / 2)[None, :]
    nlp = stagewise.build(stage, index, n_w, data, n_par=2, compile=False)
    opts: dict[str, Any] = dict(IPOPT_OPTIONS, grad_f=nlp.grad_f, jac_g=nlp.jac_g,
                                hess_lag=nlp.hess_lag)
    return ca.nlpsol("ams_periodic_grid", "ipopt", nlp.nlp, opts), n_w


@cache
def time_solver(n: int, ts: float, spring: SpringKind, branch: int, direction: int,
                setup: Setup) -> tuple[ca.Function, int]:
    """IPOPT for :func:`.solve_time_domain` on ``n`` samples of
    ``ts`` s, and the size of its decision vector (the time-domain problem of the module
    doc); parameters (theta_init, held inertia)."""
    v = ca.SX.sym("v", 7)  # theta_k, omega_k, u_k, theta_k+1, omega_k+1, p0, p1
    d = ca.SX.sym("d", 1)
    par = ca.SX.sym("P", 2)

    def rhs(th: Any, w: Any, u: Any, p: Any) -> Any:
        mass, dmass, damp = path_terms(th, par[0], par[1], branch, direction, setup)
        return (u + spring.torque(th, p) - damp * w - dmass / 2 * w * w) / mass

    th0, w0, u, th1, w1, p = v[0], v[1], v[2], v[3], v[4], v[5:7]
    g = ca.vertcat((th1 - th0) / ts - (w0 + w1) / 2,
                   (w1 - w0) / ts - (rhs(th0, w0, u, p) + rhs(th1, w1, u, p)) / 2)
    stage = ca.Function("ams_periodic_time", [v, d, par], [ts * u * u + 0 * d[0], g])
    k = np.arange(n)
    w_next = np.where(k + 1 < n, 3 + 3 * (k + 1), 3)  # omega_N is omega_0 (periodic)
    th_next = np.where(k + 1 < n, 2 + 3 * (k + 1), 2 + 3 * n)
    index = np.stack([2 + 3 * k, 3 + 3 * k, 4 + 3 * k, th_next, w_next,
                      np.zeros_like(k), np.ones_like(k)], axis=1)
    n_w = 2 + 3 * n + 1
    nlp = stagewise.build(stage, index, n_w, np.zeros((1, n)), n_par=2, compile=False)
    opts: dict[str, Any] = dict(IPOPT_OPTIONS, grad_f=nlp.grad_f, jac_g=nlp.jac_g,
                                hess_lag=nlp.hess_lag)
    return ca.nlpsol("ams_periodic_time", "ipopt", nlp.nlp, opts), n_w
