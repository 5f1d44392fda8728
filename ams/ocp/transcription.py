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

The IPOPT solver of this NLP is built in :mod:`ams.ocp.solver`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..core.params import Setup
from ..drivetrain import model as drivetrain
from ..drivetrain.model import DrivetrainConfig
from .bounds import N_ANGLE_PARAMS, angle_bound_parameters, angle_rows, design_bounds, speed_bounds
from .problem import OcpConfig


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
