"""Co-design optimal control problem (Sec. 3.2-3.3, Eq. 7-9).

Decision variables: the spring design p (2 entries, see
:class:`ams.drivetrain.SpringSpec`), the reduced states ``x_k = (theta_motor,
omega_motor)`` at ``t_k = k Ts`` (k = 0..N) and the zero-order-hold motor torque
``u_k`` (k = 0..N-1). Constraints: the trapezoidal ("central Euler", Eq. 7b)
step of the reduced ODE with the torque of the interval,

    x_{k+1} = x_k + Ts/2 (f(x_k, u_k, p) + f(x_{k+1}, u_k, p)),

speed bounds (Eq. 8b, see :class:`SpeedBounds`: functions of time as variable
bounds, or of crank angle as extra inequality rows of each stage), torque bounds (8c), ``theta(N) =
revolutions * 2 pi`` (8d) and rest at ``theta = 0`` (8e). Cost (Eq. 8a, times Ts,
which does not move the optimum):

    Ts sum_k u_k^2 + alpha Ts sum_{k>=1} ((u_k - u_{k-1}) / Ts)^2.

One NLP is built per *structure* (horizon, spring kind, linkage choices) and
reused: no spring and a fixed given spring are the sinusoidal structure with the
design fixed through its bounds; ``theta_init`` and ``alpha`` are NLP parameters.
A solve that IPOPT does not report as successful raises :class:`OcpSolveError`
carrying IPOPT's return status.
"""

from __future__ import annotations

import dataclasses
import threading
import time
from dataclasses import dataclass, field
from functools import cache

import casadi as ca
import numpy as np

from . import drivetrain as dt
from . import metrics, springs, stagewise
from .drivetrain import DrivetrainConfig, SpringSpec
from .params import Setup, default_setup

#: The paper's horizon: N = 2100 samples at 600 RPM (Sec. 3.3).
REFERENCE_INTERVALS = 2100
REFERENCE_RPM = 600.0
#: ... for 10 revolutions, i.e. 10.5 periods of the mean speed (see ``OcpConfig.n``).
REFERENCE_CYCLES = 10.5
#: Default weight of the torque-rate regulariser of Eq. 8a, in s^2 (the paper gives
#: no value; the sensitivity section shows the results do not depend on it).
DEFAULT_ALPHA = 1e-7
RAMPS = ("period", "angle")
LOWERS = ("tube", "zero")
BASES = ("time", "angle")
#: Rows of one stage's constraint function: the trapezoid residual (2) and, for
#: speed bounds in crank angle, the four path-constraint rows of ``_angle_rows``.
N_TRAPEZOID_ROWS = 2
N_ANGLE_ROWS = 4
#: ... and their NLP parameters (:func:`angle_bound_parameters`).
N_ANGLE_PARAMS = 5
IPOPT_OPTIONS = {
    "ipopt.print_level": 0,
    "ipopt.sb": "yes",
    "ipopt.mu_strategy": "adaptive",
    "ipopt.tol": 1e-8,
    "ipopt.max_iter": 1000,
    "ipopt.linear_solver": "mumps",
    "print_time": False,
}


class OcpSolveError(RuntimeError):
    """IPOPT did not solve the OCP; ``status`` is IPOPT's return status."""

    def __init__(self, status: str, message: str = "") -> None:
        super().__init__(f"IPOPT failed: {status}{'; ' + message if message else ''}")
        self.status = status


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
    constraints g(theta_k, omega_k) of each stage, see ``_angle_rows``).
    """

    ramp: str = "period"
    lower: str = "zero"
    tolerance: float = 0.1
    basis: str = "time"

    def __post_init__(self) -> None:
        if self.ramp not in RAMPS:
            raise ValueError(f"ramp must be one of {RAMPS}, got {self.ramp!r}")
        if self.lower not in LOWERS:
            raise ValueError(f"lower must be one of {LOWERS}, got {self.lower!r}")
        if self.basis not in BASES:
            raise ValueError(f"basis must be one of {BASES}, got {self.basis!r}")
        if not 0 <= self.tolerance < 1:
            raise ValueError(f"tolerance must be in [0, 1), got {self.tolerance!r}")

    @property
    def ramp_angle(self) -> float:
        """Crank angle (rad) that the nominal ramp covers: pi/2 ("period") or pi."""
        return np.pi / 2 if self.ramp == "period" else np.pi

    def ramp_time(self, mean_speed: float) -> float:
        """Duration (s) of the nominal ramp at ``mean_speed`` (rad/s): 2 ramp_angle / omega."""
        return 2 * self.ramp_angle / mean_speed


@dataclass(frozen=True)
class OcpConfig:
    """Everything that defines one co-design OCP (SI units, angles in rad).

    rpm: mean crank speed (RPM); theta_init: crank angle at t = 0 (rad);
    spring: spring structure; design: fixed design vector p (None: optimise it;
    ignored for kind "none"); revolutions: total crank revolutions (Eq. 8d);
    sample_time: Ts (s); intervals: N (None: ``round(2100 (600 / rpm) (revolutions +
    1/2) / 10.5)``, the paper's N = 2100 at 600 RPM and 10 revolutions, scaled to the
    same drive cycle in crank angle);
    torque_limit: bound on abs(T_motor) (N m); alpha: regulariser weight (s^2);
    amplitude_max: upper bound on the sine amplitude (N m); starts: multistart
    count over the spring phase.
    """

    rpm: float = 600.0
    theta_init: float = 3.3
    spring: SpringSpec = field(default_factory=SpringSpec)
    design: tuple[float, float] | None = None
    revolutions: float = 10.0
    sample_time: float = 1.0 / 2000.0
    intervals: int | None = None
    torque_limit: float = 20.0
    alpha: float = DEFAULT_ALPHA
    bounds: SpeedBounds = field(default_factory=SpeedBounds)
    branch: int = 1
    direction: int = 1
    amplitude_max: float = 40.0
    starts: int = 5

    def __post_init__(self) -> None:
        for name in ("rpm", "sample_time", "torque_limit", "revolutions"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be positive, got {getattr(self, name)!r}")
        if self.alpha < 0:
            raise ValueError(f"alpha must be >= 0, got {self.alpha!r}")
        if self.intervals is not None and self.intervals < 2:
            raise ValueError(f"intervals must be >= 2, got {self.intervals!r}")
        if self.starts < 1:
            raise ValueError(f"starts must be >= 1, got {self.starts!r}")

    @property
    def n(self) -> int:
        """Number of intervals N."""
        if self.intervals is not None:
            return int(self.intervals)
        # the paper's 1.05 s at 600 RPM is the time of the revolutions at the mean
        # speed plus one half-period ramp: (revolutions + 1/2) periods
        scale = (REFERENCE_RPM / self.rpm) * (self.revolutions + 0.5) / REFERENCE_CYCLES
        return int(round(REFERENCE_INTERVALS * scale))

    @property
    def mean_speed(self) -> float:
        """Mean crank speed in rad/s."""
        return self.rpm * 2 * np.pi / 60.0

    @property
    def structure(self) -> SpringSpec:
        """The spring structure of the NLP ("none" is the sine with A fixed to 0)."""
        if self.spring.kind == "none":
            return dataclasses.replace(self.spring, kind="sine")
        return self.spring

    def drivetrain(self) -> DrivetrainConfig:
        """The drivetrain modelling choices of this OCP."""
        return DrivetrainConfig(theta_init=self.theta_init, branch=self.branch,
                                direction=self.direction, spring=self.structure)


@dataclass
class OcpResult:
    """One solved OCP: trajectories, design, figures of merit, solver statistics and
    the inputs that made it (``config``, as a dict). Arrays: ``time``, ``theta``,
    ``omega``, ``omega_lb``, ``omega_ub`` (the bounds at the nodes; for the angle
    basis at the solution's crank angles), ``spring_torque`` (N+1,) in s, rad,
    rad/s, N m; ``torque`` (N,) in N m; ``design`` (2,)."""

    config: dict
    time: np.ndarray
    theta: np.ndarray
    omega: np.ndarray
    omega_lb: np.ndarray
    omega_ub: np.ndarray
    torque: np.ndarray
    spring_torque: np.ndarray
    design: np.ndarray
    amplitude: float
    phase: float
    spring_inertia: float
    rms: float
    peak: float
    energy: float
    energy_mechanical: float
    energy_electrical: float
    cost: float
    status: str
    iterations: int
    solve_time: float
    timing: dict
    starts: list


# ----------------------------------------------------------------------- bounds
def speed_bounds(config: OcpConfig, theta: np.ndarray | None = None
                 ) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper speed bounds in rad/s (Eq. 8b). Time basis: at the N + 1
    samples (``theta`` ignored). Angle basis: at the crank angles ``theta`` (rad),
    e.g. the nodes of a solution (the same bounds the constraint rows of
    ``_angle_rows`` impose, together with ``0 <= omega <= (1 + tol) omega_mean``)."""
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
    n, ts = config.n, config.sample_time
    t = np.arange(n + 1) * ts
    ramp = b.ramp_time(w)
    s = np.clip(np.minimum(t / ramp, (n * ts - t) / ramp), 0.0, 1.0)
    ub = (1 + tol) * w * s
    lb = (1 - tol) * w * s
    if b.lower == "zero":
        lb = np.where(s < 1.0, 0.0, lb)
    return lb, ub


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


def _angle_rows(theta: ca.SX, omega: ca.SX, par: ca.SX) -> ca.SX:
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
    for the angle basis, the rows of ``_angle_rows`` at nodes 1..N-1 (the ones
    of the chosen lower bound; node N is fixed at rest at the end angle)."""
    if config.bounds.basis == "time":
        return 0.0, 0.0
    inf = np.inf
    zero_lb = 0.0 if config.bounds.lower == "zero" else -inf
    tube_lb = 0.0 if config.bounds.lower == "tube" else -inf
    lbg = np.tile([0.0, 0.0, -inf, -inf, zero_lb, tube_lb], (config.n, 1))
    ubg = np.tile([0.0, 0.0, 0.0, 0.0, inf, inf], (config.n, 1))
    lbg[-1, N_TRAPEZOID_ROWS:], ubg[-1, N_TRAPEZOID_ROWS:] = -inf, inf
    return lbg.ravel(), ubg.ravel()


def nlp_parameters(config: OcpConfig) -> list[float]:
    """The NLP parameter vector P: (theta_init in rad, alpha in s^2) and, for the
    angle basis, :func:`angle_bound_parameters`."""
    extra = angle_bound_parameters(config) if config.bounds.basis == "angle" else []
    return [config.theta_init, config.alpha, *extra]


def design_bounds(config: OcpConfig) -> tuple[np.ndarray, np.ndarray]:
    """Bounds on the design vector p (N m and rad, Eq. 7a's p): fixed for "none"
    (A = 0) or a given design; A in [0, amplitude_max] and free phases otherwise."""
    if config.spring.kind == "none":
        return np.zeros(2), np.zeros(2)
    if config.design is not None:
        d = np.asarray(config.design, dtype=float)
        return d.copy(), d.copy()
    if config.structure.kind == "sine":
        return np.array([0.0, -np.inf]), np.array([config.amplitude_max, np.inf])
    return np.full(2, -np.inf), np.full(2, np.inf)


# ------------------------------------------------------------------ NLP structure
@dataclass(frozen=True)
class _Layout:
    """Positions in w: p at 0..1, x_k at 2+3k, 3+3k, u_k at 4+3k, x_N at 2+3N."""

    n: int

    @property
    def n_w(self) -> int:
        return 2 + 3 * self.n + 2

    def theta(self) -> np.ndarray:
        return 2 + 3 * np.arange(self.n + 1)

    def omega(self) -> np.ndarray:
        return 3 + 3 * np.arange(self.n + 1)

    def torque(self) -> np.ndarray:
        return 4 + 3 * np.arange(self.n)

    def stage_index(self) -> np.ndarray:
        k = np.arange(self.n)
        prev = np.where(k >= 1, 4 + 3 * (k - 1), 4)
        return np.stack([2 + 3 * k, 3 + 3 * k, 4 + 3 * k, 5 + 3 * k, 6 + 3 * k, prev,
                         np.zeros_like(k), np.ones_like(k)], axis=1)


def _stage_function(dconf: DrivetrainConfig, setup: Setup, ts: float, basis: str = "time"
                    ) -> ca.Function:
    """Cost and constraints of one interval, ``(v, d, P) -> (l, g)``, with
    v = (theta_k, omega_k, u_k, theta_k+1, omega_k+1, u_k-1, p0, p1), d = (regulariser
    on/off), P = (theta_init, alpha) (+ :func:`angle_bound_parameters` for the angle
    basis). g: the trapezoid residual scaled by 1/Ts (rad/s, rad/s^2) and, for the
    angle basis, the speed-bound rows of ``_angle_rows`` at node k+1."""
    n_par = 2 + (N_ANGLE_PARAMS if basis == "angle" else 0)
    v = ca.SX.sym("v", 8)
    d = ca.SX.sym("d", 1)
    par = ca.SX.sym("P", n_par)
    xk, uk, xk1, uprev, p = v[0:2], v[2], v[3:5], v[5], v[6:8]
    fk = dt.reduced_rhs(xk, uk, p, dconf, setup, theta_init=par[0])
    fk1 = dt.reduced_rhs(xk1, uk, p, dconf, setup, theta_init=par[0])
    g = (xk1 - xk) / ts - 0.5 * (fk + fk1)
    if basis == "angle":
        g = ca.vertcat(g, _angle_rows(xk1[0], xk1[1], par[2:]))
    cost = ts * uk**2 + ts * par[1] * d[0] * ((uk - uprev) / ts) ** 2
    return ca.Function("ams_interval", [v, d, par], [cost, g])


@dataclass
class OcpSolver:
    """An IPOPT solver for one NLP structure, built once and reused for many solves
    (different bounds, fixed designs, theta_init, alpha, initial guesses)."""

    n: int
    sample_time: float
    drivetrain: DrivetrainConfig
    setup: Setup
    solver: ca.Function
    layout: _Layout
    build_time: float
    basis: str = "time"

    def solve(self, config: OcpConfig, guess: np.ndarray) -> tuple[np.ndarray, dict]:
        """Solve for the bounds of ``config`` from initial guess w0; return (w, stats).

        Raises :class:`OcpSolveError` unless IPOPT reports success, and
        ``ValueError`` if ``config`` has another structure than this solver.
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
        t0 = time.perf_counter()
        sol = self.solver(x0=w0, lbx=lbw, ubx=ubw, lbg=lbg, ubg=ubg,
                          p=nlp_parameters(config))
        wall = time.perf_counter() - t0
        stats = dict(self.solver.stats())
        stats["wall"] = wall
        if not stats.get("success", False):
            raise OcpSolveError(str(stats.get("return_status", "unknown")),
                                f"rpm={config.rpm}, theta_init={config.theta_init}, "
                                f"spring={config.spring.kind}")
        w = np.asarray(sol["x"]).ravel()
        stats["cost"] = float(sol["f"])
        return w, stats


def variable_bounds(config: OcpConfig, layout: _Layout) -> tuple[np.ndarray, np.ndarray]:
    """Bounds on w: design, speed (8b; for the angle basis only the envelope
    ``0 <= omega <= (1 + tol) omega_mean`` and rest at the end, the rest are
    constraint rows), torque (8c), end angle (8d), rest start (8e)."""
    lbw = np.full(layout.n_w, -np.inf)
    ubw = np.full(layout.n_w, np.inf)
    lbw[:2], ubw[:2] = design_bounds(config)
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


@cache
def build_solver(n: int, sample_time: float, drivetrain: DrivetrainConfig,
                 setup: Setup | None = None, compile: bool = True, basis: str = "time"
                 ) -> OcpSolver:
    """Build (once per structure, then cached in this process) the IPOPT solver of
    the OCP (Eq. 7-8) with N = n intervals of ``sample_time`` s and speed bounds in
    ``basis`` ("time": variable bounds; "angle": constraint rows, Eq. 8b).
    ``drivetrain.theta_init`` is ignored: theta_init is an NLP parameter."""
    s = setup if setup is not None else default_setup()
    t0 = time.perf_counter()
    dconf = dataclasses.replace(drivetrain, theta_init=0.0)
    layout = _Layout(n)
    data = (np.arange(n) >= 1).astype(float)[None, :]
    stage = _stage_function(dconf, s, sample_time, basis)
    nlp = stagewise.build(stage, layout.stage_index(), layout.n_w, data,
                          n_par=stage.size1_in(2), compile=compile)
    opts = dict(IPOPT_OPTIONS, grad_f=nlp.grad_f, jac_g=nlp.jac_g, hess_lag=nlp.hess_lag)
    solver = ca.nlpsol("ams_ocp", "ipopt", nlp.nlp, opts)
    return OcpSolver(n=n, sample_time=sample_time, drivetrain=dconf, setup=s, solver=solver,
                     layout=layout, build_time=time.perf_counter() - t0, basis=basis)


def solver_for(config: OcpConfig, setup: Setup | None = None, compile: bool = True
               ) -> OcpSolver:
    """The (cached) IPOPT solver of Eq. 7-8 for the structure of ``config``."""
    dconf = dataclasses.replace(config.drivetrain(), theta_init=0.0)
    s = setup if setup is not None else default_setup()
    return build_solver(config.n, config.sample_time, dconf, s, compile, config.bounds.basis)


# ------------------------------------------------------------------ initial guess
def inverse_dynamics_guess(config: OcpConfig, design: np.ndarray,
                           setup: Setup | None = None) -> np.ndarray:
    """Initial guess w0 (rad, rad/s, N m) for Eq. 7-8: a trapezoidal speed profile
    (the middle of the bounds,
    scaled so that the trapezoid integral reaches the end angle) and the motor
    torque that makes the discrete dynamics hold exactly along it (clipped). For the
    angle basis the profile is that of the time basis with the same ramp: its
    constant-acceleration ramp is the middle of the angle-basis tube."""
    s = setup if setup is not None else default_setup()
    n, ts = config.n, config.sample_time
    lb, ub = speed_bounds(dataclasses.replace(
        config, bounds=dataclasses.replace(config.bounds, basis="time")))
    shape = 0.5 * (lb + ub)
    target = config.revolutions * 2 * np.pi
    shape_int = ts * np.sum(0.5 * (shape[:-1] + shape[1:]))
    omega = shape * target / shape_int
    theta = np.concatenate([[0.0], np.cumsum(ts * 0.5 * (omega[:-1] + omega[1:]))])
    mass, q = dt.reduced_terms(theta, omega, design, config.drivetrain(), s)
    rate = np.diff(omega) / ts - 0.5 * (q[:-1] / mass[:-1] + q[1:] / mass[1:])
    torque = rate / (0.5 * (1 / mass[:-1] + 1 / mass[1:]))
    layout = _Layout(n)
    w0 = np.zeros(layout.n_w)
    w0[:2] = design
    w0[layout.theta()] = theta
    w0[layout.omega()] = omega
    w0[layout.torque()] = np.clip(torque, -config.torque_limit, config.torque_limit)
    return w0


def start_designs(config: OcpConfig) -> list[np.ndarray]:
    """Initial designs p0 (N m, rad) of the multistart (Sec. 3.2.1): ``config.starts``
    phases spread over one
    period of the spring (pi/n); sine: A0 = amplitude_max/4; two-unit springs: units
    a quarter period apart around the phase."""
    if config.spring.kind == "none" or config.design is not None:
        lo, _ = design_bounds(config)
        return [lo]
    n = config.structure.order if config.structure.kind != "prototype" else springs.PROTOTYPE_NPP
    phases = np.arange(config.starts) * np.pi / n / config.starts
    if config.structure.kind == "sine":
        return [np.array([config.amplitude_max / 4, ph]) for ph in phases]
    half = np.pi / (4 * n)
    return [np.array([ph - half / 2, ph + half / 2]) for ph in phases]


# ------------------------------------------------------------------------ results
def resultant(design: np.ndarray, spec: SpringSpec) -> tuple[float, float]:
    """Amplitude (N m, >= 0) and mechanical phase (rad, wrapped to one period
    ``[-pi/n, pi/n)``) of the spring's main order, ``c sin(n (theta + psi))``; for the
    two-unit springs from Eq. 4 (:func:`ams.springs.adaptive_amplitude_phase`)."""
    if spec.kind == "none":
        return 0.0, 0.0
    if spec.kind == "sine":
        a, ph, n = float(design[0]), float(design[1]), spec.order
    else:
        n = spec.order if spec.kind == "adaptive" else springs.PROTOTYPE_NPP
        unit = spec.unit_amplitude if spec.kind == "adaptive" else springs.PROTOTYPE_AMPLITUDES[0]
        a, ph = springs.adaptive_amplitude_phase(unit, n, float(design[0]), float(design[1]))
        a, ph = float(a), float(ph)
    period = 2 * np.pi / n
    ph = (ph + period / 2) % period - period / 2
    return a, ph


def make_result(config: OcpConfig, w: np.ndarray, stats: dict, starts: list,
                setup: Setup | None = None) -> OcpResult:
    """Assemble an :class:`OcpResult` from the solution vector w and IPOPT's stats,
    with the Table 3 metrics (RMS, peak in N m; Eq. 9 energy in J)."""
    s = setup if setup is not None else default_setup()
    layout = _Layout(config.n)
    design = w[:2].copy()
    theta, omega, torque = w[layout.theta()], w[layout.omega()], w[layout.torque()]
    spec = config.spring
    en = metrics.energy(torque, omega, config.sample_time, s.motor.resistance,
                        s.motor.torque_constant)
    lb, ub = speed_bounds(config, theta)
    amp, ph = resultant(design, spec)
    timing = {k: float(v) for k, v in stats.items()
              if k.startswith("t_wall_") or k.startswith("n_call_")}
    return OcpResult(
        config=_as_dict(config),
        time=np.arange(config.n + 1) * config.sample_time,
        theta=theta, omega=omega, omega_lb=lb, omega_ub=ub, torque=torque,
        spring_torque=np.asarray(dt.spring_torque(theta, design, config.structure), float),
        design=design, amplitude=amp, phase=ph,
        spring_inertia=float(dt.spring_inertia(design, config.structure, s))
        if spec.kind != "none" else 0.0,
        rms=metrics.rms(torque), peak=metrics.peak(torque), energy=en.total,
        energy_mechanical=en.mechanical, energy_electrical=en.electrical,
        cost=float(stats["cost"]), status=str(stats["return_status"]),
        iterations=int(stats["iter_count"]), solve_time=float(stats["wall"]),
        timing=timing, starts=starts,
    )


def config_from_dict(d: dict) -> OcpConfig:
    """Rebuild an :class:`OcpConfig` (Eq. 7-8 settings, SI units) from
    ``OcpResult.config`` (its dict form)."""
    d = dict(d)
    d["spring"] = SpringSpec(**d["spring"])
    d["bounds"] = SpeedBounds(**d["bounds"])
    d["design"] = None if d["design"] is None else tuple(float(x) for x in d["design"])
    return OcpConfig(**d)


def _as_dict(config: OcpConfig) -> dict:
    d = dataclasses.asdict(config)
    d["design"] = None if config.design is None else [float(x) for x in config.design]
    return d


def _solve_start(config: OcpConfig, design0: np.ndarray, guess: np.ndarray | None,
                 setup: Setup | None, compile: bool) -> dict:
    """One start: returns a report dict (with w if it succeeded)."""
    solver = solver_for(config, setup, compile)
    w0 = guess if guess is not None else inverse_dynamics_guess(config, design0, setup)
    report = {"design0": [float(x) for x in design0]}
    try:
        w, stats = solver.solve(config, w0)
    except OcpSolveError as exc:
        report.update(status=exc.status, success=False)
        return report
    report.update(status=str(stats["return_status"]), success=True, cost=stats["cost"],
                  design=[float(x) for x in w[:2]], iterations=int(stats["iter_count"]),
                  wall=float(stats["wall"]), w=w, stats=stats)
    return report


def _multistart_shared(config: OcpConfig, designs: list[np.ndarray], setup: Setup | None,
                       compile: bool, n_jobs: int) -> list[dict]:
    """Run the starts of a multistart in this process and ``n_jobs - 1`` worker
    processes at once: this process takes starts from the front of the list, a driver
    thread per worker feeds it one start at a time from the back (CasADi releases
    the GIL while IPOPT runs, so the threads do not block each other). The workers'
    start-up (process, imports, solver build) thus overlaps with this process's own
    solver build and first solves instead of adding to them."""
    from joblib.externals.loky import get_reusable_executor

    executor = get_reusable_executor(max_workers=n_jobs - 1)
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
                                             compile).result()
        except BaseException as exc:  # re-raised in the calling thread
            errors.append(exc)

    drivers = [threading.Thread(target=drive, daemon=True) for _ in range(n_jobs - 1)]
    for t in drivers:
        t.start()
    while (i := take(front=True)) is not None:
        reports[i] = _solve_start(config, designs[i], None, setup, compile)
    for t in drivers:
        t.join()
    if errors:
        raise errors[0]
    return [r for r in reports if r is not None]


def solve(config: OcpConfig, setup: Setup | None = None, n_jobs: int = 1,
          warm_start: OcpResult | None = None, compile: bool = True) -> OcpResult:
    """Solve the co-design OCP of ``config`` (Eq. 7-9; multistart over the spring
    phase when the design is free) and return the best solution.

    Every start is reported in ``result.starts`` (initial design, IPOPT status, cost,
    design, iterations, wall time). ``warm_start``: a previous result with the same
    N whose trajectories (and design) start a single solve instead of the
    multistart. ``n_jobs`` > 1 runs the starts in that many processes (this one and
    ``n_jobs - 1`` workers, see ``_multistart_shared``). Raises
    :class:`OcpSolveError` (with the statuses) if no start succeeds.
    """
    if warm_start is not None and warm_start.torque.size == config.n:
        layout = _Layout(config.n)
        w0 = np.zeros(layout.n_w)
        w0[:2] = warm_start.design
        w0[layout.theta()], w0[layout.omega()] = warm_start.theta, warm_start.omega
        w0[layout.torque()] = warm_start.torque
        reports = [_solve_start(config, warm_start.design, w0, setup, compile)]
    else:
        designs = start_designs(config)
        if n_jobs > 1 and len(designs) > 1:
            reports = _multistart_shared(config, designs, setup, compile, n_jobs)
        else:
            reports = [_solve_start(config, d0, None, setup, compile) for d0 in designs]
    ok = [r for r in reports if r["success"]]
    public = [{k: v for k, v in r.items() if k not in ("w", "stats")} for r in reports]
    if not ok:
        raise OcpSolveError("; ".join(sorted({r["status"] for r in reports})),
                            f"all {len(reports)} starts failed")
    best = min(ok, key=lambda r: r["cost"])
    return make_result(config, best["w"], best["stats"], public, setup)
