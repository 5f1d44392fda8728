"""The co-design OCP (Eq. 7-8) in the stage form of a structure-exploiting solver
(fatrop: Vanroye et al., IROS 2023), the same problem as :mod:`ams.ocp.transcription`.

fatrop factorises each interior-point step by a Riccati recursion over the stages,
which needs every constraint to couple one stage's state and control only, the
dynamics in the explicit form ``x_{k+1} = F(x_k, u_k)`` and a Hessian that is
block-diagonal over the stages. The transcription's NLP has none of the three: the
trapezoid (Eq. 7b) is implicit in x_{k+1}, the design p is shared by all stages and
the torque-rate term of Eq. 8a couples u_{k-1} with u_k. So the stage form carries

* the state ``x_k = (theta_k, omega_k, p_k, s_k)``: the design as a constant state
  (``p_{k+1} = p_k``) and the previous torque ``s_k = u_{k-1}`` (``s_0 = 0``);
* the control ``u_k = (T_k, z_k)``: the torque and the next node's
  ``z_k = (theta, omega)_{k+1}``;
* stage k's rows: the linear gap ``x_{k+1} - (z_k, p_k, T_k) = 0`` first, then the
  transcription's own stage rows (:func:`~ams.ocp.transcription.stage_function`)
  with x_{k+1} replaced by z_k, which is x_{k+1} at every feasible point;
* the cost ``Ts sum_k T_k^2 + alpha/Ts sum_{k>=1} (T_k - s_k)^2``, Eq. 8a's with
  u_{k-1} = s_k.

The design's bounds sit on p_0 only (the gaps carry them to every stage), the speed
bounds on omega_k of x_k and the torque bounds on T_k, exactly those of
:func:`~ams.ocp.transcription.variable_bounds`; z_k and s_k (k >= 1) are free. A
point of this NLP is feasible if and only if its (theta, omega, T, p) is feasible for
the transcription's, with the same cost: the optima are the same.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..core.params import Setup
from ..drivetrain.model import DrivetrainConfig
from .transcription import Layout, stage_function


@dataclass(frozen=True)
class StageLayout:
    """Positions in the stage-form vector ``(x_0, u_0, x_1, u_1, ..., x_N)`` of the
    N-interval OCP with a design of ``n_p`` entries: ``x_k = (theta, omega, p, s)`` at
    ``k (n_x + 3)``, ``u_k = (T, z_theta, z_omega)`` after it."""

    n: int
    n_p: int = 2

    @property
    def n_x(self) -> int:
        """States per stage: theta, omega, the design and the previous torque."""
        return 3 + self.n_p

    @property
    def n_u(self) -> int:
        """Controls per stage: the torque and the next node's (theta, omega)."""
        return 3

    @property
    def n_w(self) -> int:
        """Number of decision variables."""
        return (self.n_x + self.n_u) * self.n + self.n_x

    def _state(self, j: int) -> np.ndarray:
        return (self.n_x + self.n_u) * np.arange(self.n + 1) + j

    def theta(self) -> np.ndarray:
        """Indices of theta_0..theta_N (rad)."""
        return self._state(0)

    def omega(self) -> np.ndarray:
        """Indices of omega_0..omega_N (rad/s)."""
        return self._state(1)

    def design(self, k: int = 0) -> np.ndarray:
        """Indices of p_k."""
        return self._state(2)[k] + np.arange(self.n_p)

    def previous_torque(self) -> np.ndarray:
        """Indices of s_0..s_N (N m)."""
        return self._state(2 + self.n_p)

    def torque(self) -> np.ndarray:
        """Indices of T_0..T_{N-1} (N m)."""
        return self._state(self.n_x)[:-1]

    def next_node(self) -> np.ndarray:
        """(N, 2) indices of z_k = (theta, omega)_{k+1}."""
        z = self._state(self.n_x + 1)[:-1]
        return np.stack([z, z + 1], axis=1)

    def stage_index(self) -> np.ndarray:
        """(N, 2 n_x + n_u) positions of stage k's local vector (x_k, u_k, x_{k+1})."""
        width = 2 * self.n_x + self.n_u
        return self._state(0)[:-1, None] + np.arange(width)[None, :]

    def from_layout(self, layout: Layout, w: np.ndarray) -> np.ndarray:
        """The stage-form vector of a transcription vector w (rad, rad/s, N m)."""
        w = np.asarray(w, dtype=float)
        theta, omega, torque = w[layout.theta()], w[layout.omega()], w[layout.torque()]
        out = np.zeros(self.n_w)
        out[self.theta()], out[self.omega()], out[self.torque()] = theta, omega, torque
        for k in range(self.n + 1):
            out[self.design(k)] = w[layout.design()]
        out[self.previous_torque()[1:]] = torque
        z = self.next_node()
        out[z[:, 0]], out[z[:, 1]] = theta[1:], omega[1:]
        return out

    def to_layout(self, layout: Layout, v: np.ndarray) -> np.ndarray:
        """The transcription vector of a stage-form vector v (its p_0, theta, omega, T)."""
        v = np.asarray(v, dtype=float)
        return layout.pack(v[self.design(0)], v[self.theta()], v[self.omega()], v[self.torque()])

    def bounds_from_layout(self, layout: Layout, lbw: np.ndarray, ubw: np.ndarray
                           ) -> tuple[np.ndarray, np.ndarray]:
        """The stage form's variable bounds from the transcription's: the same bounds
        on theta, omega and T, the design's on p_0 only, s_0 = 0, the rest free."""
        lo, hi = np.full(self.n_w, -np.inf), np.full(self.n_w, np.inf)
        for dst, src in ((self.theta(), layout.theta()), (self.omega(), layout.omega()),
                         (self.torque(), layout.torque()), (self.design(0), layout.design())):
            lo[dst], hi[dst] = lbw[src], ubw[src]
        lo[self.previous_torque()[0]] = hi[self.previous_torque()[0]] = 0.0
        return lo, hi

    def structure(self, n_g: int) -> dict:
        """fatrop's manual stage structure with ``n_g`` path constraints per stage (the
        rows of :func:`.stage_form_function` after its gaps; none at node N)."""
        return {"N": self.n, "nx": [self.n_x] * (self.n + 1),
                "nu": [self.n_u] * self.n + [0], "ng": [n_g] * self.n + [0]}


def stage_form_function(dconf: DrivetrainConfig, setup: Setup, ts: float, basis: str
                        ) -> ca.Function:
    """Stage k's constraints in the stage form, ``(v, d, P) -> (0, g)`` with v = (x_k,
    u_k, x_{k+1}): the gap rows ``x_{k+1} - (z_k, p_k, T_k)`` (rad, rad/s, design
    units, N m), then the transcription's stage rows at (theta_k, omega_k, T_k, z_k,
    p_k) (see :func:`~ams.ocp.transcription.stage_function`)."""
    n_p = dconf.spring.n_design
    n_x = 3 + n_p
    inner = stage_function(dconf, setup, ts, basis)
    v = ca.SX.sym("v", 2 * n_x + 3)
    d = ca.SX.sym("d", inner.size1_in(1))
    par = ca.SX.sym("P", inner.size1_in(2))
    x, torque, z, x_next = v[0:n_x], v[n_x], v[n_x + 1:n_x + 3], v[n_x + 3:]
    p = x[2:2 + n_p]
    gap = x_next - ca.vertcat(z, p, torque)
    _, rows = inner(ca.vertcat(x[0], x[1], torque, z, p), d, par)
    return ca.Function("ams_interval_stage_form", [v, d, par], [ca.SX(0), ca.vertcat(gap, rows)])


def objective(layout: StageLayout, ts: float) -> Callable[[ca.MX, ca.MX], ca.MX]:
    """Eq. 8a's cost times Ts in the stage form, ``Ts sum_k T_k^2 + alpha/Ts
    sum_{k>=1} (T_k - s_k)^2`` with alpha = P[1] (s^2)."""
    idx = layout.torque().tolist()
    prev = layout.previous_torque()[1:-1].tolist()

    def cost(w: ca.MX, par: ca.MX) -> ca.MX:
        u = w[idx]
        return ts * ca.sumsqr(u) + par[1] / ts * ca.sumsqr(u[1:] - w[prev])

    return cost
