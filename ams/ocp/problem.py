"""The co-design OCP's settings, its result and its errors (Sec. 3.2-3.3, Eq. 7-9).

:class:`OcpConfig` holds everything that defines one problem and checks it when it
is made; :class:`OcpResult` is one solved problem (trajectories, design, Table 3
figures of merit, solver statistics and the settings that made it).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from ..core import limits
from ..core.checks import (
    check_choice,
    check_finite,
    check_instance,
    check_integer,
    check_number,
    check_vector,
)
from ..drivetrain.model import DrivetrainConfig
from ..springs import kinds as spring_kinds
from ..springs.kinds import NoSpring, PrototypeSpring, SineSpring, SpringKind
from .bounds import SpeedBounds

#: The paper's horizon: N = 2100 samples at 600 RPM (Sec. 3.3).
REFERENCE_INTERVALS = 2100
REFERENCE_RPM = 600.0
#: ... for 10 revolutions, i.e. 10.5 periods of the mean speed (see ``OcpConfig.n``).
REFERENCE_CYCLES = 10.5
#: ... at the paper's sample time (s).
REFERENCE_SAMPLE_TIME = 5e-4
#: Default weight of the torque-rate regulariser of Eq. 8a, in s^2 (the paper gives
#: no value; the sensitivity section shows the results do not depend on it).
DEFAULT_ALPHA = 1e-7
#: Largest horizon N accepted (a typo in rpm or revolutions would otherwise build an
#: NLP with millions of variables).
MAX_INTERVALS = 200_000


class OcpSolveError(RuntimeError):
    """IPOPT (or ``solver``) did not solve the OCP; ``status`` is its return status."""

    def __init__(self, status: str, message: str = "", solver: str = "IPOPT") -> None:
        super().__init__(f"{solver} failed: {status}{'; ' + message if message else ''}")
        self.status = status


class OcpInfeasibleError(ValueError):
    """The OCP cannot have a solution, as seen before solving; ``setting`` names the
    limit that binds (``"torque_limit"``, ``"speed bounds"``, ``"intervals"``)."""

    def __init__(self, setting: str, message: str) -> None:
        super().__init__(f"infeasible OCP ({setting}): {message}")
        self.setting = setting


@dataclass(frozen=True)
class OcpConfig:
    """Everything that defines one co-design OCP (SI units, angles in rad).

    rpm: mean crank speed (RPM); theta_init: crank angle at t = 0 (rad); spring: the
    spring kind (:mod:`ams.springs.kinds`); design: fixed design vector p (None:
    optimise it; ignored for :class:`~ams.springs.kinds.NoSpring`); revolutions: total
    crank revolutions (Eq. 8d); sample_time: Ts (s); intervals: N (None: ``round(2100
    (600 / rpm) (revolutions + 1/2) / 10.5 (5e-4 s / Ts))``, the paper's N = 2100 at
    600 RPM, 10 revolutions and Ts = 0.5 ms, scaled to the same drive cycle in crank
    angle, i.e. a horizon of revolutions + 1/2 mean-speed periods); torque_limit: bound
    on abs(T_motor) (N m, Eq. 8c); alpha: regulariser weight (s^2, Eq. 8a); bounds:
    speed bounds (Eq. 8b); branch, direction: linkage assembly and rotation sense
    (+-1); amplitude_max: upper bound on the sine amplitude (N m); starts: multistart
    count over the spring phase.
    """

    rpm: float = 600.0
    theta_init: float = 3.3
    spring: SpringKind = field(default_factory=SineSpring)
    design: tuple[float, ...] | None = None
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
        for name, kw in (("rpm", {}), ("sample_time", {}), ("torque_limit", {}),
                         ("revolutions", {}), ("amplitude_max", {}),
                         ("theta_init", {"positive": False}), ("alpha", {"allow_zero": True})):
            check_number(name, getattr(self, name), **kw)
        for name, kind in (("spring", spring_kinds.KINDS_TUPLE), ("bounds", SpeedBounds),
                           ("intervals", (int, np.integer, type(None))),
                           ("starts", (int, np.integer))):
            check_instance(name, getattr(self, name), kind)
        for name, low in (("intervals", 2), ("starts", 1)):
            if getattr(self, name) is not None:
                check_integer(name, getattr(self, name), low)
        for name in ("branch", "direction"):
            check_choice(name, getattr(self, name), (1, -1))
        limits.check_count("starts", self.starts, limits.MAX_STARTS,
                           "each start is a full NLP solve")
        check_number("amplitude_max", self.amplitude_max, at_most=limits.MAX_AMPLITUDE)
        if self.design is not None:
            check_vector("design", self.design, size=self.spring.n_design)
        if not isinstance(self.spring, NoSpring):  # the sampling of the spring's harmonics
            top = max(getattr(self.spring, "orders", None) or (self.spring.main_order,))
            if isinstance(self.spring, PrototypeSpring):
                top = 2 * self.spring.main_order  # its phase-locked parasitic order
            limits.check_sampling(self.rpm, self.sample_time, [("spring order", top)])
        if not 2 <= self.n <= MAX_INTERVALS:
            raise ValueError(f"the horizon N = {self.n} (from rpm = {self.rpm!r}, revolutions ="
                             f" {self.revolutions!r}, sample_time = {self.sample_time!r}, "
                             f"intervals = {self.intervals!r}) must be in [2, {MAX_INTERVALS}]")

    @property
    def n(self) -> int:
        """Number of intervals N."""
        if self.intervals is not None:
            return int(self.intervals)
        # the paper's 1.05 s at 600 RPM is the time of the revolutions at the mean
        # speed plus one half-period ramp: (revolutions + 1/2) periods
        scale = (REFERENCE_RPM / self.rpm) * (self.revolutions + 0.5) / REFERENCE_CYCLES
        return int(round(REFERENCE_INTERVALS * scale * REFERENCE_SAMPLE_TIME / self.sample_time))

    @property
    def mean_speed(self) -> float:
        """Mean crank speed in rad/s."""
        return self.rpm * 2 * np.pi / 60.0

    @property
    def structure(self) -> SpringKind:
        """The spring kind of the NLP (no spring is the sine with A fixed to 0)."""
        return self.spring.structure

    def drivetrain(self) -> DrivetrainConfig:
        """The drivetrain modelling choices of this OCP."""
        return DrivetrainConfig(theta_init=self.theta_init, branch=self.branch,
                                direction=self.direction, spring=self.structure)

    def without_spring(self) -> OcpConfig:
        """The same OCP without a spring (the sine structure of the same order)."""
        return dataclasses.replace(self, spring=NoSpring(order=self.spring.main_order),
                                   design=None)


@dataclass
class OcpResult:
    """One solved OCP: trajectories, design, figures of merit, solver statistics and
    the inputs that made it (``config``, as a dict). Arrays: ``time``, ``theta``,
    ``omega``, ``omega_lb``, ``omega_ub`` (the bounds at the nodes; for the angle
    basis at the solution's crank angles), ``spring_torque`` (N+1,) in s, rad,
    rad/s, N m; ``torque`` (N,) in N m; ``design`` (n_design,)."""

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


def as_dict(config: OcpConfig) -> dict:
    """The JSON-able dict form of an :class:`OcpConfig` (``OcpResult.config``)."""
    d = dataclasses.asdict(config)
    d["spring"] = spring_kinds.to_dict(config.spring)
    d["design"] = None if config.design is None else [float(x) for x in config.design]
    return d


def config_from_dict(d: dict) -> OcpConfig:
    """Rebuild an :class:`OcpConfig` (Eq. 7-8 settings, SI units) from
    ``OcpResult.config`` (its dict form, :func:`.as_dict`)."""
    check_instance("d", d, dict)
    d = dict(d)
    for name in ("spring", "bounds"):
        check_instance(name, d.get(name), dict)
    d["spring"] = spring_kinds.from_dict(d["spring"])
    d["bounds"] = SpeedBounds(**d["bounds"])
    if d.get("design") is not None:
        d["design"] = tuple(check_finite("design", d["design"]).ravel().tolist())
    return OcpConfig(**d)
