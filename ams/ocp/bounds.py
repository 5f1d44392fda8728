"""Speed, torque and design bounds of the co-design OCP (Eq. 8b-8e).

Speed bounds are functions of time (variable bounds on omega_k) or of crank angle
(four smooth-by-pieces inequality rows per stage, :func:`.angle_rows`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import casadi as ca
import numpy as np

from ..core.checks import check_choice, check_number
from ..springs.kinds import NoSpring

if TYPE_CHECKING:
    from .problem import OcpConfig

RAMPS = ("period", "angle")
LOWERS = ("tube", "zero")
BASES = ("time", "angle")
#: Rows of one stage's constraint function: the trapezoid residual (2) and, for
#: speed bounds in crank angle, the four path-constraint rows of :func:`.angle_rows`.
N_TRAPEZOID_ROWS = 2
N_ANGLE_ROWS = 4
#: ... and their NLP parameters (:func:`angle_bound_parameters`).
N_ANGLE_PARAMS = 5


@dataclass(frozen=True)
class SpeedBounds:
    """Shape of the speed bounds (Eq. 8b): ramp up from rest to the mean speed,
    then +-``tolerance``, ramp down likewise to rest at the end of the horizon.

    ramp: the nominal ramp (constant acceleration at the mean speed) covers
    ``ramp_angle`` of crank angle in ``2 ramp_angle / omega_mean`` s. "period" --
    the ramp lasts the time of half a rotation at the mean speed, ``t_r = pi /
    omega_mean`` (it then covers a quarter rotation, ``ramp_angle = pi/2``, the
    experiments' wording, and 10 revolutions take exactly N Ts = 1.05 s at 600 RPM);
    "angle" -- the ramp covers half a rotation, ``ramp_angle = pi``, ``t_r = 2 pi /
    omega_mean``.
    lower: "tube" -- both bounds follow the ramp, ``(1 -+ tol) omega_mean s``;
    "zero" -- the lower bound is 0 during the ramps.
    basis: "time" -- the bounds are functions of t (the ramp is on the clock,
    ``s(t)`` linear over ``t_r``; variable bounds on omega_k); "angle" -- they are
    functions of the crank angle (the ramp is tied to the crank: ``s(theta) =
    sqrt(theta / ramp_angle)`` over the first ``ramp_angle`` rad and likewise over
    the last, the constant-acceleration ramp drawn in the phase plane; path
    constraints g(theta_k, omega_k) of each stage, see :func:`.angle_rows`).
    tolerance: the band (dimensionless, in [0, 1)).
    """

    ramp: str = "period"
    lower: str = "zero"
    tolerance: float = 0.1
    basis: str = "time"

    def __post_init__(self) -> None:
        for name, options in (("ramp", RAMPS), ("lower", LOWERS), ("basis", BASES)):
            check_choice(name, getattr(self, name), options)
        if check_number("tolerance", self.tolerance, allow_zero=True) >= 1:
            raise ValueError(f"tolerance must be in [0, 1), got {self.tolerance!r}")

    @property
    def ramp_angle(self) -> float:
        """Crank angle (rad) that the nominal ramp covers: pi/2 ("period") or pi."""
        return np.pi / 2 if self.ramp == "period" else np.pi

    def ramp_time(self, mean_speed: float) -> float:
        """Duration (s) of the nominal ramp at ``mean_speed`` (rad/s): 2 ramp_angle / omega."""
        return 2 * self.ramp_angle / mean_speed


def speed_bounds(config: OcpConfig, theta: np.ndarray | None = None
                 ) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper speed bounds in rad/s (Eq. 8b). Time basis: at the N + 1
    samples (``theta`` ignored). Angle basis: at the crank angles ``theta`` (rad),
    e.g. the nodes of a solution (the same bounds the constraint rows of
    :func:`.angle_rows` impose, together with ``0 <= omega <= (1 + tol) omega_mean``)."""
    b = config.bounds
    w, tol = config.mean_speed, b.tolerance
    if b.basis == "angle":
        if theta is None:
            raise ValueError("speed bounds in crank angle need the angles theta")
        th = np.asarray(theta, dtype=float)
        ra, end = b.ramp_angle, config.revolutions * 2 * np.pi
        s = np.sqrt(np.clip(np.minimum.reduce([np.ones_like(th), th / ra, (end - th) / ra]),
                            0.0, None))
        ub = (1 + tol) * w * s
        if b.lower == "tube":
            lb = (1 - tol) * w * s
        else:
            delta = angle_step(config)
            lb = (1 - tol) * w * np.clip(np.minimum((th - ra) / delta, (end - ra - th) / delta)
                                         + 1.0, 0.0, 1.0)
        return lb, ub
    n = config.n
    k = np.arange(n + 1)
    steps = ramp_steps(config)
    # the ramp fraction on node indices: a node is on the plateau when it is at least
    # ``steps`` samples from both ends, decided on integers (a floating-point ramp
    # fraction of 0.9999999 would drop the plateau's first node from it)
    edge = np.minimum(k, n - k)
    plateau = edge >= np.ceil(steps - 1e-9 * steps)
    s = np.where(plateau, 1.0, np.clip(edge / steps, 0.0, 1.0))
    ub = (1 + tol) * w * s
    lb = (1 - tol) * w * s
    if b.lower == "zero":
        lb = np.where(plateau, lb, 0.0)
    return lb, ub


def ramp_steps(config: OcpConfig) -> float:
    """Length of the time-basis ramp in samples (real): ``t_r / Ts`` (Eq. 8b)."""
    return config.bounds.ramp_time(config.mean_speed) / config.sample_time


def angle_step(config: OcpConfig) -> float:
    """Width (rad) over which the angle-basis "zero" lower bound steps from 0 to
    ``(1 - tol) omega_mean`` just before the end of the ramp-up (and back just after
    the start of the ramp-down): one sample of crank angle at the mean speed,
    ``omega_mean Ts``, the resolution of the grid (a true step is not smooth)."""
    return config.mean_speed * config.sample_time


def angle_bound_parameters(config: OcpConfig) -> list[float]:
    """NLP parameters of the angle-basis speed bounds (Eq. 8b): (mean speed in rad/s,
    tolerance, ramp angle in rad, end angle in rad, step width in rad)."""
    b = config.bounds
    return [config.mean_speed, b.tolerance, b.ramp_angle, config.revolutions * 2 * np.pi,
            angle_step(config)]


def angle_rows(theta: ca.SX, omega: ca.SX, par: ca.SX) -> ca.SX:
    """The angle-basis speed bounds (Eq. 8b) at one node as four smooth-by-pieces
    inequality rows, dimensionless; par = :func:`angle_bound_parameters`. With
    ``0 <= omega <= U`` as variable bounds (U = (1 + tol) omega_mean, L = (1 - tol)
    omega_mean, r = ramp angle, E = end angle):

    0. ramp-up upper bound ``omega^2 <= U^2 theta / r`` (row <= 0);
    1. ramp-down upper bound ``omega^2 <= U^2 (E - theta) / r`` (row <= 0);
    2. "zero" lower bound ``omega >= L clip(min(theta - r, E - r - theta) / delta + 1,
       0, 1)`` (row >= 0);
    3. "tube" lower bound ``omega^2 >= L^2 min(1, theta / r, (E - theta) / r)`` (row >= 0).

    The squares keep the rows smooth at theta = 0 and E, where sqrt is not."""
    w, tol, ra, end, delta = (par[i] for i in range(5))
    up, lo = (1 + tol) * w, (1 - tol) * w
    step = ca.fmin(ca.fmax(ca.fmin(theta - ra, end - ra - theta) / delta + 1.0, 0.0), 1.0)
    shape = ca.fmin(1.0, ca.fmin(theta / ra, (end - theta) / ra))
    return ca.vertcat((omega**2 - up**2 * theta / ra) / w**2,
                      (omega**2 - up**2 * (end - theta) / ra) / w**2,
                      (omega - lo * step) / w,
                      (omega**2 - lo**2 * shape) / w**2)


def constraint_bounds(config: OcpConfig) -> tuple[np.ndarray | float, np.ndarray | float]:
    """Bounds (lbg, ubg) of the stage constraints: 0 for the trapezoid residuals;
    for the angle basis, the rows of :func:`.angle_rows` at nodes 1..N-1 (the ones
    of the chosen lower bound; node N is fixed at rest at the end angle); the rows are
    dimensionless (rad/s and rad/s^2 residuals scaled by the mean speed)."""
    if config.bounds.basis == "time":
        return 0.0, 0.0
    inf = np.inf
    zero_lb = 0.0 if config.bounds.lower == "zero" else -inf
    tube_lb = 0.0 if config.bounds.lower == "tube" else -inf
    lbg = np.tile([0.0, 0.0, -inf, -inf, zero_lb, tube_lb], (config.n, 1))
    ubg = np.tile([0.0, 0.0, 0.0, 0.0, inf, inf], (config.n, 1))
    lbg[-1, N_TRAPEZOID_ROWS:], ubg[-1, N_TRAPEZOID_ROWS:] = -inf, inf
    return lbg.ravel(), ubg.ravel()


def design_bounds(config: OcpConfig) -> tuple[np.ndarray, np.ndarray]:
    """Bounds on the design vector p (N m and rad, Eq. 7a's p): fixed for no spring
    (p = 0) or a given design; the spring kind's box otherwise."""
    if isinstance(config.spring, NoSpring):
        return config.spring.design_bounds(config.amplitude_max)
    if config.design is not None:
        d = np.asarray(config.design, dtype=float)
        return d.copy(), d.copy()
    return config.structure.design_bounds(config.amplitude_max)
