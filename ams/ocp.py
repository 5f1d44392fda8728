"""Co-design optimal control problem (Sec. 3.2-3.3, Eq. 7-9).

Decision variables: the spring design p (2 entries, see
:class:`ams.drivetrain.SpringSpec`), the reduced states ``x_k = (theta_motor,
omega_motor)`` at ``t_k = k Ts`` (k = 0..N) and the zero-order-hold motor torque
``u_k`` (k = 0..N-1). Constraints: the trapezoidal ("central Euler", Eq. 7b)
step of the reduced ODE with the torque of the interval,

    x_{k+1} = x_k + Ts/2 (f(x_k, u_k, p) + f(x_{k+1}, u_k, p)),

speed bounds (Eq. 8b, see :class:`SpeedBounds`), torque bounds (8c), ``theta(N) =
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

    ramp: "period" -- the ramp lasts the time of half a rotation at the mean speed,
    ``t_r = pi / omega_mean`` (a linear ramp then covers a quarter rotation, the
    experiments' wording, and 10 revolutions take exactly N Ts = 1.05 s at 600 RPM);
    "angle" -- a linear ramp covers half a rotation, ``t_r = 2 pi / omega_mean``.
    lower: "tube" -- both bounds scale with the ramp, ``(1 -+ tol) omega_mean s(t)``;
    "zero" -- the lower bound is 0 during the ramps.
    """

    ramp: str = "period"
    lower: str = "zero"
    tolerance: float = 0.1

    def __post_init__(self) -> None:
        if self.ramp not in RAMPS:
            raise ValueError(f"ramp must be one of {RAMPS}, got {self.ramp!r}")
        if self.lower not in LOWERS:
            raise ValueError(f"lower must be one of {LOWERS}, got {self.lower!r}")
        if not 0 <= self.tolerance < 1:
            raise ValueError(f"tolerance must be in [0, 1), got {self.tolerance!r}")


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
    ``omega``, ``omega_lb``, ``omega_ub``, ``spring_torque`` (N+1,) in s, rad,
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
def speed_bounds(config: OcpConfig) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper speed bounds in rad/s at the N + 1 samples (Eq. 8b)."""
    n, ts = config.n, config.sample_time
    w = config.mean_speed
    t = np.arange(n + 1) * ts
    ramp = (np.pi if config.bounds.ramp == "period" else 2 * np.pi) / w
    s = np.clip(np.minimum(t / ramp, (n * ts - t) / ramp), 0.0, 1.0)
    tol = config.bounds.tolerance
    ub = (1 + tol) * w * s
    lb = (1 - tol) * w * s
    if config.bounds.lower == "zero":
        lb = np.where(s < 1.0, 0.0, lb)
    return lb, ub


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


def _stage_function(dconf: DrivetrainConfig, setup: Setup, ts: float) -> ca.Function:
    """Cost and trapezoid residual of one interval, ``(v, d, P) -> (l, g)``, with
    v = (theta_k, omega_k, u_k, theta_k+1, omega_k+1, u_k-1, p0, p1), d = (regulariser
    on/off), P = (theta_init, alpha). The residual is scaled by 1/Ts (rad/s, rad/s^2)."""
    v = ca.SX.sym("v", 8)
    d = ca.SX.sym("d", 1)
    par = ca.SX.sym("P", 2)
    xk, uk, xk1, uprev, p = v[0:2], v[2], v[3:5], v[5], v[6:8]
    fk = dt.reduced_rhs(xk, uk, p, dconf, setup, theta_init=par[0])
    fk1 = dt.reduced_rhs(xk1, uk, p, dconf, setup, theta_init=par[0])
    g = (xk1 - xk) / ts - 0.5 * (fk + fk1)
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

    def solve(self, config: OcpConfig, guess: np.ndarray) -> tuple[np.ndarray, dict]:
        """Solve for the bounds of ``config`` from initial guess w0; return (w, stats).

        Raises :class:`OcpSolveError` unless IPOPT reports success, and
        ``ValueError`` if ``config`` has another structure than this solver.
        """
        structure = dataclasses.replace(config.drivetrain(), theta_init=0.0)
        if (config.n, config.sample_time, structure) != (self.n, self.sample_time,
                                                          self.drivetrain):
            raise ValueError(f"config (N = {config.n}, {structure}) does not match this "
                             f"solver (N = {self.n}, {self.drivetrain})")
        lbw, ubw = variable_bounds(config, self.layout)
        w0 = np.clip(guess, lbw, ubw)
        t0 = time.perf_counter()
        sol = self.solver(x0=w0, lbx=lbw, ubx=ubw, lbg=0.0, ubg=0.0,
                          p=[config.theta_init, config.alpha])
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
    """Bounds on w: design, speed (8b), torque (8c), end angle (8d), rest start (8e)."""
    lbw = np.full(layout.n_w, -np.inf)
    ubw = np.full(layout.n_w, np.inf)
    lbw[:2], ubw[:2] = design_bounds(config)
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
                 setup: Setup | None = None, compile: bool = True) -> OcpSolver:
    """Build (once per structure, then cached in this process) the IPOPT solver of
    the OCP (Eq. 7-8) with N = n intervals of ``sample_time`` s. ``drivetrain.theta_init`` is
    ignored: theta_init is an NLP parameter."""
    s = setup if setup is not None else default_setup()
    t0 = time.perf_counter()
    dconf = dataclasses.replace(drivetrain, theta_init=0.0)
    layout = _Layout(n)
    data = (np.arange(n) >= 1).astype(float)[None, :]
    nlp = stagewise.build(_stage_function(dconf, s, sample_time), layout.stage_index(),
                          layout.n_w, data, n_par=2, compile=compile)
    opts = dict(IPOPT_OPTIONS, grad_f=nlp.grad_f, jac_g=nlp.jac_g, hess_lag=nlp.hess_lag)
    solver = ca.nlpsol("ams_ocp", "ipopt", nlp.nlp, opts)
    return OcpSolver(n=n, sample_time=sample_time, drivetrain=dconf, setup=s, solver=solver,
                     layout=layout, build_time=time.perf_counter() - t0)


def solver_for(config: OcpConfig, setup: Setup | None = None, compile: bool = True
               ) -> OcpSolver:
    """The (cached) IPOPT solver of Eq. 7-8 for the structure of ``config``."""
    dconf = dataclasses.replace(config.drivetrain(), theta_init=0.0)
    s = setup if setup is not None else default_setup()
    return build_solver(config.n, config.sample_time, dconf, s, compile)


# ------------------------------------------------------------------ initial guess
def inverse_dynamics_guess(config: OcpConfig, design: np.ndarray,
                           setup: Setup | None = None) -> np.ndarray:
    """Initial guess w0 (rad, rad/s, N m) for Eq. 7-8: a trapezoidal speed profile
    (the middle of the bounds,
    scaled so that the trapezoid integral reaches the end angle) and the motor
    torque that makes the discrete dynamics hold exactly along it (clipped)."""
    s = setup if setup is not None else default_setup()
    n, ts = config.n, config.sample_time
    lb, ub = speed_bounds(config)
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
    lb, ub = speed_bounds(config)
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


def solve(config: OcpConfig, setup: Setup | None = None, n_jobs: int = 1,
          warm_start: OcpResult | None = None, compile: bool = True) -> OcpResult:
    """Solve the co-design OCP of ``config`` (Eq. 7-9; multistart over the spring
    phase when the design is free) and return the best solution.

    Every start is reported in ``result.starts`` (initial design, IPOPT status, cost,
    design, iterations, wall time). ``warm_start``: a previous result with the same
    N whose trajectories (and design) start a single solve instead of the
    multistart. ``n_jobs`` > 1 runs the starts in that many processes. Raises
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
            from joblib import Parallel, delayed

            reports = Parallel(n_jobs=n_jobs)(
                delayed(_solve_start)(config, d0, None, setup, compile) for d0 in designs)
        else:
            reports = [_solve_start(config, d0, None, setup, compile) for d0 in designs]
    ok = [r for r in reports if r["success"]]
    public = [{k: v for k, v in r.items() if k not in ("w", "stats")} for r in reports]
    if not ok:
        raise OcpSolveError("; ".join(sorted({r["status"] for r in reports})),
                            f"all {len(reports)} starts failed")
    best = min(ok, key=lambda r: r["cost"])
    return make_result(config, best["w"], best["stats"], public, setup)
