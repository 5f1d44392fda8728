"""The steady periodic cycle of the co-design OCP as two IPOPT problems (Sec. 3.2
dynamics, Eq. 5 reduced; the periodic counterpart of Eq. 7-8).

The crank turns ``revolutions`` times in the cycle time ``T = revolutions 60 / rpm``
(so the mean speed is fixed), the speed stays within ``+-tolerance`` of the mean and
the cycle closes on itself (periodic speed). The spring's rotor inertia is *held*
at a given value (``spring_inertia``) rather than following Eq. 6, so that the
problem is the same one the convex relaxation of :mod:`ams.convex.path` bounds.
Cost: ``int T_motor^2 dt`` (no torque-rate term).

* :func:`.solve_time_domain` -- as the paper's OCP, in time (trapezoidal step of Eq. 7b);
* :func:`.solve_grid` -- on the crank-angle grid of the relaxation.

The two transcriptions and the model's terms are in :mod:`ams.convex.periodic_nlp`.
Both are built once per structure; a free design is found by a multistart over the
spring phase. A solve IPOPT does not report as successful raises
:class:`PeriodicSolveError` with IPOPT's status. The settings are checked when a
:class:`PeriodicConfig` is built.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from ..core import metrics
from ..core.checks import check_instance, check_integer, check_number, check_vector
from ..core.params import Setup, setup_or_default
from ..ocp.problem import MAX_INTERVALS
from ..springs.kinds import KINDS_TUPLE, NoSpring, SineSpring, SpringKind
from .periodic_nlp import grid_solver, path_terms, time_solver


class PeriodicSolveError(RuntimeError):
    """IPOPT did not solve a periodic problem; ``status`` is its return status."""

    def __init__(self, status: str, message: str = "") -> None:
        super().__init__(f"IPOPT failed: {status}{'; ' + message if message else ''}")
        self.status = status


@dataclass(frozen=True)
class PeriodicConfig:
    """One steady periodic cycle (SI units, angles in rad).

    rpm: mean crank speed; revolutions: crank turns per cycle; tolerance: speed band
    ``(1 -+ tol) omega_mean``; torque_limit: bound on abs(T_motor) (N m); spring and
    design (None: optimise it; see :mod:`ams.springs.kinds`); amplitude_min,
    amplitude_max: bounds on a free sine amplitude (N m); spring_inertia: held rotor
    inertia (kg m^2; None: Eq. 6 / Table 1 at the fixed design, 0 without spring); points: K, crank
    angle intervals of the grid problem; sample_time: Ts (s) of the time-domain
    problem (rounded so that N Ts = T); starts: multistart count.
    """

    rpm: float = 600.0
    revolutions: int = 1
    theta_init: float = 3.3
    branch: int = 1
    direction: int = 1
    tolerance: float = 0.1
    torque_limit: float = 20.0
    spring: SpringKind = field(default_factory=lambda: SineSpring(polar=True))
    design: tuple[float, float] | None = None
    amplitude_max: float = 40.0
    amplitude_min: float = 0.0
    spring_inertia: float | None = None
    points: int = 500
    sample_time: float = 1.0 / 2000.0
    starts: int = 4

    def __post_init__(self) -> None:
        for name, label, kw in (
                ("rpm", "rpm", {}), ("torque_limit", "torque_limit (N m)", {}),
                ("sample_time", "sample_time (s)", {}),
                ("amplitude_max", "amplitude_max (N m)", {}),
                ("amplitude_min", "amplitude_min (N m)", {"allow_zero": True}),
                ("theta_init", "theta_init (rad)", {"positive": False}),
                ("tolerance", "tolerance", {"at_most": 1.0 - 1e-12})):  # tolerance in (0, 1)
            check_number(label, getattr(self, name), **kw)
        for name in ("branch", "direction"):
            if isinstance(getattr(self, name), bool) or getattr(self, name) not in (1, -1):
                raise ValueError(f"{name} must be +1 or -1, got {getattr(self, name)!r}")
        check_instance("spring", self.spring, KINDS_TUPLE)
        for name, low, high in (("revolutions", 1, 1000), ("points", 8, MAX_INTERVALS),
                                ("starts", 1, 1000)):
            check_integer(name, getattr(self, name), low, high)
        if self.design is not None:
            check_vector("design", self.design, size=2)
        inertia = 0.0 if self.spring_inertia is None else self.spring_inertia
        check_number("spring_inertia (kg m^2)", inertia, allow_zero=True)
        if self.cycle_time / self.sample_time > MAX_INTERVALS:
            raise ValueError(f"sample_time = {self.sample_time!r} s makes T / Ts > {MAX_INTERVALS}")
        if not 0 <= self.amplitude_min <= self.amplitude_max:
            raise ValueError(f"need 0 <= amplitude_min <= amplitude_max, got "
                             f"{self.amplitude_min!r}, {self.amplitude_max!r}")
        if self.spring_inertia is None and self.design is None and isinstance(self.spring,
                                                                                SineSpring):
            raise ValueError("a free sine spring needs a held spring_inertia (kg m^2)")

    mean_speed = property(lambda self: self.rpm * 2 * np.pi / 60.0, doc="Mean crank speed, rad/s.")
    cycle_time = property(lambda self: self.revolutions * 60.0 / self.rpm,
                          doc="T in s: ``revolutions`` turns at the mean speed.")
    intervals = property(lambda self: max(int(round(self.cycle_time / self.sample_time)), 8),
                         doc="N of the time-domain problem, ``round(T / Ts)``.")

    def held_inertia(self, setup: Setup | None = None) -> float:
        """The held spring-rotor inertia in kg m^2."""
        if self.spring_inertia is not None:
            return float(self.spring_inertia)
        p = np.zeros(2) if self.design is None else np.asarray(self.design, float)
        return float(self.spring.inertia(p, setup))

    def speed_band(self) -> tuple[float, float]:
        """Bounds on omega in rad/s."""
        w = self.mean_speed
        return (1 - self.tolerance) * w, (1 + self.tolerance) * w


@dataclass
class PeriodicResult:
    """One solved periodic problem. ``theta``, ``omega``, ``time`` at the nodes
    (rad, rad/s, s; the closing node included), ``torque`` per interval (N m),
    ``duration`` of each interval (s); ``cost = int T^2 dt`` (N^2 m^2 s), ``rms``
    = sqrt(cost / T) (N m), ``peak`` (N m), Eq. 9 energy (J)."""

    method: str
    config: dict
    theta: np.ndarray
    omega: np.ndarray
    time: np.ndarray
    torque: np.ndarray
    duration: np.ndarray
    design: np.ndarray
    amplitude: float
    phase: float
    cost: float
    rms: float
    peak: float
    energy: float
    status: str
    iterations: int
    solve_time: float
    starts: list


# ------------------------------------------------------------------ model terms
def resultant(design: np.ndarray, spring: SpringKind) -> tuple[float, float]:
    """Amplitude (N m) and phase (rad, one period) of the spring's main order."""
    return spring.resultant(np.asarray(design, float))


def design_space(config: PeriodicConfig) -> tuple[np.ndarray, np.ndarray, list[np.ndarray]]:
    """Bounds (lb, ub) of the design p and the multistart's initial designs."""
    if isinstance(config.spring, NoSpring):
        return np.zeros(2), np.zeros(2), [np.zeros(2)]
    if config.design is not None:
        d = np.asarray(config.design, float)
        return d.copy(), d.copy(), [d.copy()]
    n = config.spring.main_order
    phases = np.arange(config.starts) * np.pi / n / config.starts
    if isinstance(config.spring, SineSpring):
        a0 = max(config.amplitude_max / 4, config.amplitude_min)
        starts = [np.array([a0, ph]) for ph in phases]
        return (np.array([config.amplitude_min, -np.inf]), np.array([config.amplitude_max, np.inf]),
                starts)
    half = np.pi / (4 * n)
    starts = [np.array([ph - half / 2, ph + half / 2]) for ph in phases]
    return np.full(2, -np.inf), np.full(2, np.inf), starts


def grid_angles(config: PeriodicConfig) -> tuple[np.ndarray, np.ndarray, float]:
    """Nodes (K,), interval midpoints (K,) in rad and the step h (rad) of the grid."""
    k = config.points
    h = 2 * np.pi * config.revolutions / k
    nodes = h * np.arange(k)
    return nodes, nodes + h / 2, h


# ------------------------------------------------------------------ solving
def _run(solver: ca.Function, w0: np.ndarray, lbw: np.ndarray, ubw: np.ndarray,
         par: list[float], design0: np.ndarray) -> dict:
    t0 = time.perf_counter()
    sol = solver(x0=np.clip(w0, lbw, ubw), lbx=lbw, ubx=ubw, lbg=0.0, ubg=0.0, p=par)
    stats = solver.stats()
    report = {"design0": [float(x) for x in design0], "status": str(stats["return_status"]),
              "success": bool(stats["success"]), "wall": time.perf_counter() - t0,
              "iterations": int(stats["iter_count"])}
    return report | ({"cost": float(sol["f"]), "w": np.asarray(sol["x"]).ravel()}
                     if report["success"] else {})


def _best(reports: list[dict], config: PeriodicConfig) -> dict:
    ok = [r for r in reports if r["success"]]
    if not ok:
        raise PeriodicSolveError("; ".join(sorted({r["status"] for r in reports})),
                                 f"rpm={config.rpm}, spring={config.spring.name}, "
                                 f"all {len(reports)} starts failed")
    return min(ok, key=lambda r: r["cost"])


def _finish(method: str, config: PeriodicConfig, best: dict, reports: list[dict],
            theta: np.ndarray, omega: np.ndarray, torque: np.ndarray, duration: np.ndarray,
            setup: Setup) -> PeriodicResult:
    design = best["w"][:2].copy()
    amp, ph = resultant(design, config.spring)
    mech = float(np.sum(torque * np.diff(theta)))  # int T omega dt = sum u_i dtheta_i
    k2 = setup.motor.resistance / setup.motor.torque_constant ** 2
    cost = float(np.sum(torque ** 2 * duration))
    public = [{k: v for k, v in r.items() if k != "w"} for r in reports]
    return PeriodicResult(
        method=method, config=dataclasses.asdict(config), theta=theta, omega=omega,
        time=np.concatenate([[0.0], np.cumsum(duration)]), torque=torque, duration=duration,
        design=design, amplitude=amp, phase=ph, cost=cost,
        rms=float(np.sqrt(cost / config.cycle_time)), peak=metrics.peak(torque),
        energy=mech + k2 * cost, status=best["status"], iterations=best["iterations"],
        solve_time=float(sum(r["wall"] for r in reports)), starts=public)


def solve_grid(config: PeriodicConfig, setup: Setup | None = None,
               guess: PeriodicResult | None = None) -> PeriodicResult:
    """Solve the periodic cycle on the crank-angle grid (see the module doc) with
    IPOPT; multistart over the spring phase unless ``guess`` (a grid result with the
    same K) warm-starts a single solve. Raises :class:`PeriodicSolveError`."""
    check_instance("config", config, PeriodicConfig)
    check_instance("guess", guess, (PeriodicResult, type(None)))
    s = setup_or_default(setup)
    nodes, mids, h = grid_angles(config)
    k = config.points
    solver, n_w = grid_solver(k, h, config.spring, config.branch, config.direction, s)
    lo, hi = config.speed_band()
    lbw, ubw = np.full(n_w, -np.inf), np.full(n_w, np.inf)
    plb, pub, starts = design_space(config)
    lbw[:2], ubw[:2] = plb, pub
    ib, iu, it = 2 + 3 * np.arange(k), 3 + 3 * np.arange(k), 4 + 3 * np.arange(k)
    lbw[ib], ubw[ib] = lo ** 2, hi ** 2
    lbw[iu], ubw[iu] = -config.torque_limit, config.torque_limit
    lbw[it[0]] = ubw[it[0]] = 0.0
    lbw[-1] = ubw[-1] = config.cycle_time
    par = [config.theta_init, config.held_inertia(s)]
    w_mean = config.mean_speed
    if guess is not None and guess.torque.size == k:
        starts = [np.clip(guess.design, plb, pub)]
    reports = []
    for p0 in starts:
        w0 = np.zeros(n_w)
        w0[:2] = p0
        if guess is not None and guess.torque.size == k:
            w0[ib], w0[iu], w0[it] = guess.omega[:-1] ** 2, guess.torque, guess.time[:-1]
        else:
            mass, dmass, damp = path_terms(mids, config.theta_init, par[1], config.branch,
                                           config.direction, s)
            spring = np.asarray(config.spring.torque(mids, p0), float)
            w0[ib] = w_mean ** 2
            w0[iu] = np.clip(dmass * w_mean ** 2 / 2 + damp * w_mean - spring,
                             -config.torque_limit, config.torque_limit)
            w0[it] = nodes / w_mean
        w0[-1] = config.cycle_time
        reports.append(_run(solver, w0, lbw, ubw, par, p0))
    best = _best(reports, config)
    w = best["w"]
    b = w[ib]
    omega = np.sqrt(np.append(b, b[0]))
    duration = h / np.sqrt(0.5 * (b + np.roll(b, -1)))
    return _finish("grid", config, best, reports, np.append(nodes, 2 * np.pi * config.revolutions),
                   omega, w[iu], duration, s)


def solve_time_domain(config: PeriodicConfig, setup: Setup | None = None) -> PeriodicResult:
    """Solve the periodic cycle in the time domain (trapezoidal step of Eq. 7b, zero-
    order-hold torque, N = :attr:`PeriodicConfig.intervals`) with IPOPT and a
    multistart over the spring phase. Raises :class:`PeriodicSolveError`."""
    check_instance("config", config, PeriodicConfig)
    s = setup_or_default(setup)
    n = config.intervals
    ts = config.cycle_time / n
    solver, n_w = time_solver(n, ts, config.spring, config.branch, config.direction, s)
    lo, hi = config.speed_band()
    lbw, ubw = np.full(n_w, -np.inf), np.full(n_w, np.inf)
    plb, pub, starts = design_space(config)
    lbw[:2], ubw[:2] = plb, pub
    ith, iw, iu = 2 + 3 * np.arange(n), 3 + 3 * np.arange(n), 4 + 3 * np.arange(n)
    lbw[iw], ubw[iw] = lo, hi
    lbw[iu], ubw[iu] = -config.torque_limit, config.torque_limit
    end = 2 * np.pi * config.revolutions
    lbw[ith[0]] = ubw[ith[0]] = 0.0
    lbw[-1] = ubw[-1] = end
    par = [config.theta_init, config.held_inertia(s)]
    t = ts * np.arange(n)
    reports = []
    for p0 in starts:
        w0 = np.zeros(n_w)
        w0[:2] = p0
        w0[ith], w0[iw] = config.mean_speed * t, config.mean_speed
        w0[-1] = end
        reports.append(_run(solver, w0, lbw, ubw, par, p0))
    best = _best(reports, config)
    w = best["w"]
    theta = np.append(w[ith], end)
    omega = np.append(w[iw], w[iw][0])
    return _finish("time", config, best, reports, theta, omega, w[iu], np.full(n, ts), s)
