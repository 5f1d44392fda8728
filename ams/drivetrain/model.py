"""Drivetrain model of the four-bar test setup (Sec. 3.1, Eq. 5, Tables 1-2).

The motor (ideal torque source), the crank and the spring rotor share the crank
axle, so ``theta_spring = theta_motor``; the load inertia and its damper sit on
the rocker. The linkage input angle is ``theta_linkage = theta_init + direction *
theta_motor`` (``theta_motor(0) = 0``; ``direction`` = +1 turns the crank
counter-clockwise in the frame of :mod:`ams.drivetrain.linkage`).

Two equivalent forms are offered:

* the DAE of Table 2 (Eq. 5): 6 differential states ``x = (theta_motor,
  omega_motor, omega_rocker, theta_linkage, theta_rocker, theta_spring)``, 3
  algebraic states ``z = (T_linkage, T_rocker, T_spring)``, 1 input
  ``u = T_motor`` and 3 outputs ``y = (theta_motor, omega_motor, theta_linkage)``;
* the reduced 1-DOF ODE in ``x = (theta_motor, omega_motor)`` obtained by
  eliminating the rocker with the kinematic constraint ``omega_rocker =
  direction * r(theta_linkage) * omega_motor``:

  ``(J_c + J_l r^2) domega = T_motor + T_spring(theta) - c_c omega - c_l r^2 omega
  - direction * J_l r r' omega^2``

  with ``J_c`` = motor + crank + spring-rotor inertia, ``r = dpsi/dtheta`` and
  ``r' = dr/dtheta`` of the linkage.

A setup with a general periodic load (``setup.table``, :mod:`ams.core.loads`) has the
reduced ODE only, with the load's reflected inertia ``J``, process torque ``T_load``
and reflected viscous friction ``c`` at ``theta_linkage`` (the table's shaft angle):

  ``(J_c + J) domega = T_motor + T_spring + T_load - c_c omega - c omega
  - direction * J' omega^2 / 2``

(``J' = dJ/dtheta_linkage``; for the four-bar ``J = J_l r^2``, ``J'/2 = J_l r r'``).
``setup.coulomb`` adds ``-T_c tanh(omega / omega_s)`` to either form's reduced ODE.

The spring torque is the torque the spring exerts on its shaft (``-dU/dtheta``,
see :mod:`ams.springs.sine`), so it enters with a plus sign. The spring design vector
``p`` is the spring's design vector; its meaning depends on the spring kind
(:mod:`ams.springs.kinds`).
SI units throughout, angles in rad.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cache
from typing import Any

import casadi as ca
import numpy as np

from ..core import backend as bk
from ..core import loads as mech
from ..core.checks import check_number, check_vector
from ..core.params import Setup, setup_or_default
from ..springs.kinds import KINDS_TUPLE, SineSpring, SpringKind
from . import linkage as lk

STATE_NAMES = ("theta_motor", "omega_motor", "omega_rocker", "theta_linkage",
               "theta_rocker", "theta_spring")
STATE_UNITS = ("rad", "rad/s", "rad/s", "rad", "rad", "rad")
ALG_NAMES = ("T_linkage", "T_rocker", "T_spring")
ALG_UNITS = ("N m", "N m", "N m")
INPUT_NAMES = ("T_motor",)
INPUT_UNITS = ("N m",)
OUTPUT_NAMES = ("theta_motor", "omega_motor", "theta_linkage")
OUTPUT_UNITS = ("rad", "rad/s", "rad")


@dataclass(frozen=True)
class DrivetrainConfig:
    """Modelling choices of the drivetrain: ``theta_init`` (rad, crank angle from
    the ground line at t = 0), assembly ``branch`` (+1: rocker pin above the
    ground line), ``direction`` of crank rotation (+1: counter-clockwise) and the
    spring."""

    theta_init: float = 3.3
    branch: int = 1
    direction: int = 1
    spring: SpringKind = field(default_factory=SineSpring)

    def __post_init__(self) -> None:
        if self.branch not in (1, -1):
            raise ValueError(f"branch must be +1 or -1, got {self.branch!r}")
        if self.direction not in (1, -1):
            raise ValueError(f"direction must be +1 or -1, got {self.direction!r}")
        check_number("theta_init (rad)", self.theta_init, positive=False)
        if not isinstance(self.spring, KINDS_TUPLE):
            raise TypeError(f"spring must be a spring kind of ams.springs.kinds, got "
                            f"{self.spring!r}")


# ------------------------------------------------------------------------- spring
def crank_axle_inertia(p: Any, spring: SpringKind, setup: Setup | None = None) -> Any:
    """``J_c`` in kg m^2: motor + crank + spring rotor, all on the crank axle (Table 1)."""
    s = setup_or_default(setup)
    return s.motor.inertia + s.linkage.crank_inertia + spring.inertia(p, s)


# ---------------------------------------------------------------------- reduced ODE
def linkage_angle(theta_motor: Any, config: DrivetrainConfig, theta_init: Any = None) -> Any:
    """``theta_linkage = theta_init + direction * theta_motor`` in rad, Eq. 8e and
    Table 2 (``theta_init`` defaults to ``config.theta_init``; pass a symbol to make it
    a parameter)."""
    theta_motor = _floats(theta_motor)
    t0 = config.theta_init if theta_init is None else theta_init
    return t0 + config.direction * theta_motor


def reduced_terms(theta: Any, omega: Any, p: Any, config: DrivetrainConfig,
                  setup: Setup | None = None, theta_init: Any = None) -> tuple[Any, Any]:
    """Mass ``M(theta)`` (kg m^2) and the torque ``Q`` (N m) of everything but the
    motor in the reduced model, ``M domega = T_motor + Q`` (Eq. 5 reduced), at motor
    angle theta (rad) and speed omega (rad/s)."""
    theta, omega, p = _floats(theta), _floats(omega), _floats(p)
    s = setup_or_default(setup)
    if s.table is not None:
        load = mech.evaluate(s.table, linkage_angle(theta, config, theta_init))
        mass = crank_axle_inertia(p, config.spring, s) + load.inertia
        q = (config.spring.torque(theta, p) + load.torque - s.linkage.crank_damping * omega
             - load.damping * omega - config.direction * 0.5 * load.slope * omega * omega)
    else:
        kin = lk.loop_closure(linkage_angle(theta, config, theta_init), s.linkage,
                              config.branch)
        r, dr = kin.ratio, kin.ratio_slope
        jl, cl = s.load.inertia, s.load.damping
        mass = crank_axle_inertia(p, config.spring, s) + jl * r * r
        q = (config.spring.torque(theta, p) - s.linkage.crank_damping * omega
             - cl * r * r * omega - config.direction * jl * r * dr * omega * omega)
    if s.coulomb is not None:
        q = q + mech.coulomb_torque(omega, s.coulomb)
    return mass, q


def load_inertia(theta: Any, config: DrivetrainConfig, setup: Setup | None = None) -> Any:
    """The load's inertia reflected to the crank axle in kg m^2 at motor angle theta
    (rad): ``J_l r^2`` for the four-bar, ``J(theta_linkage)`` for a table load."""
    theta = _floats(theta)
    s = setup_or_default(setup)
    if s.table is not None:
        return mech.evaluate(s.table, linkage_angle(theta, config)).inertia
    r = lk.transmission_ratio(linkage_angle(theta, config), s.linkage, config.branch)
    return s.load.inertia * r * r


def reduced_rhs(x: Any, u: Any, p: Any, config: DrivetrainConfig,
                setup: Setup | None = None, theta_init: Any = None) -> Any:
    """Right-hand side ``(dtheta, domega)`` in (rad/s, rad/s^2) of the reduced ODE
    for ``x = (theta_motor, omega_motor)`` and motor torque u in N m (Eq. 5a)."""
    x, u = _floats(x), _floats(u)
    mass, q = reduced_terms(x[0], x[1], p, config, setup, theta_init)
    domega = (u + q) / mass
    if bk.is_symbolic(x, u, domega):
        return ca.vertcat(x[1], domega)
    return np.array([x[1], domega])


def kinetic_energy(x: Any, p: Any, config: DrivetrainConfig, setup: Setup | None = None) -> Any:
    """Kinetic energy in J, ``(J_c + J_l r^2) omega^2 / 2``, of the reduced state
    ``x = (theta_motor [rad], omega_motor [rad/s])`` (Eq. 5, Table 1 inertias)."""
    x = _floats(x)
    s = setup_or_default(setup)
    return 0.5 * (crank_axle_inertia(p, config.spring, s)
                  + load_inertia(x[0], config, s)) * x[1] ** 2


def dissipated_power(x: Any, config: DrivetrainConfig, setup: Setup | None = None) -> Any:
    """Power loss in W, ``c_c omega^2 + c_l (r omega)^2`` (Table 1; a table load's
    ``c(theta) omega^2`` instead of the rocker's), plus the Coulomb friction's
    ``T_c tanh(omega / omega_s) omega`` if the setup has one."""
    x = _floats(x)
    s = setup_or_default(setup)
    if s.table is not None:
        c = mech.evaluate(s.table, linkage_angle(x[0], config)).damping
        power = (s.linkage.crank_damping + c) * x[1] ** 2
    else:
        r = lk.transmission_ratio(linkage_angle(x[0], config), s.linkage, config.branch)
        power = (s.linkage.crank_damping + s.load.damping * r * r) * x[1] ** 2
    if s.coulomb is not None:
        power = power - mech.coulomb_torque(x[1], s.coulomb) * x[1]
    return power


# --------------------------------------------------------------------- DAE (Table 2)
def _four_bar_only(s: Setup, what: str) -> None:
    if s.table is not None or s.coulomb is not None:
        raise ValueError(f"{what} is the four-bar's without Coulomb friction; this setup has "
                         f"table = {'set' if s.table is not None else None}, coulomb = "
                         f"{s.coulomb!r}: use the reduced ODE")


def dae_expressions(x: Any, z: Any, u: Any, p: Any, config: DrivetrainConfig,
                    setup: Setup | None = None) -> tuple[Any, Any, Any]:
    """``(f_ode, f_alg, h)`` of Eq. 5 for the Table 2 states (CasADi symbols).

    Differential: motor angle and speed, rocker speed, linkage angle, rocker angle,
    spring angle. Algebraic: ``T_linkage`` (torque the linkage draws from the crank),
    ``T_rocker`` (torque the coupler applies to the rocker) and ``T_spring``.
    Algebraic equations: the spring law, the power balance of the massless linkage
    ``T_linkage = direction r T_rocker``, and the kinematic constraint at
    acceleration level ``domega_rocker = direction r domega_motor + r' omega_motor^2``
    (index 1).
    """
    x, z, u, p = _floats(x), _floats(z), _floats(u), _floats(p)
    s = setup_or_default(setup)
    _four_bar_only(s, "the DAE of Table 2")
    th_m, w_m, w_r, th_l, th_r, th_s = (x[i] for i in range(6))
    t_link, t_rock, t_spr = z[0], z[1], z[2]
    d = config.direction
    kin = lk.loop_closure(th_l, s.linkage, config.branch)
    jc = crank_axle_inertia(p, config.spring, s)
    dw_m = (u + t_spr - s.linkage.crank_damping * w_m - t_link) / jc
    dw_r = (t_rock - s.load.damping * w_r) / s.load.inertia
    f_ode = ca.vertcat(w_m, dw_m, dw_r, d * w_m, w_r, w_m)
    f_alg = ca.vertcat(
        t_spr - config.spring.torque(th_s, p),
        t_link - d * kin.ratio * t_rock,
        dw_r - (d * kin.ratio * dw_m + kin.ratio_slope * w_m * w_m),
    )
    h = ca.vertcat(th_m, w_m, th_l)
    return f_ode, f_alg, h


@dataclass(frozen=True)
class ModelFunctions:
    """CasADi functions of the model, built once per (config, setup).

    f_ode, f_alg, h: ``(x[6], z[3], u, p) -> ...`` (Eq. 5, Table 2; None for a setup
    with a table load or Coulomb friction, which has the reduced ODE only);
    f_red: ``(x[2], u, p) -> dx[2]`` (reduced ODE).
    """

    f_ode: ca.Function | None
    f_alg: ca.Function | None
    h: ca.Function | None
    f_red: ca.Function


@cache
def model_functions(config: DrivetrainConfig, setup: Setup | None = None) -> ModelFunctions:
    """Build (once, then cached) the CasADi functions ``f_ode``, ``f_alg``, ``h`` of
    the Table 2 DAE (Eq. 5a-c) and ``f_red`` of the reduced ODE; SI units."""
    s = setup_or_default(setup)
    x = ca.SX.sym("x", 6)
    z = ca.SX.sym("z", 3)
    u = ca.SX.sym("u")
    p = ca.SX.sym("p", config.spring.n_design)
    xr = ca.SX.sym("x", 2)
    f_red = ca.Function("f_red", [xr, u, p], [reduced_rhs(xr, u, p, config, s)],
                        ["x", "u", "p"], ["dx"])
    if s.table is not None or s.coulomb is not None:
        return ModelFunctions(f_ode=None, f_alg=None, h=None, f_red=f_red)
    f_ode, f_alg, h = dae_expressions(x, z, u, p, config, s)
    names = ["x", "z", "u", "p"]
    return ModelFunctions(
        f_ode=ca.Function("f_ode", [x, z, u, p], [f_ode], names, ["dx"]),
        f_alg=ca.Function("f_alg", [x, z, u, p], [f_alg], names, ["res"]),
        h=ca.Function("h", [x, z, u, p], [h], names, ["y"]),
        f_red=f_red,
    )


def consistent_dae_state(x_reduced: Any, config: DrivetrainConfig,
                         setup: Setup | None = None) -> np.ndarray:
    """Table 2 state (6,) in rad and rad/s consistent with a reduced state
    ``(theta_motor, omega_motor)`` (Eq. 5b holds):
    ``theta_linkage = theta_init + direction theta_motor``, ``theta_rocker =
    psi(theta_linkage)``, ``omega_rocker = direction r omega_motor``, ``theta_spring =
    theta_motor``."""
    s = setup_or_default(setup)
    _four_bar_only(s, "the Table 2 state")
    th, w = float(x_reduced[0]), float(x_reduced[1])
    th_l = linkage_angle(th, config)
    kin = lk.loop_closure(th_l, s.linkage, config.branch)
    return np.array([th, w, config.direction * kin.ratio * w, th_l, kin.psi, th])


def algebraic_states(x: np.ndarray, u: float, p: Any, config: DrivetrainConfig,
                     setup: Setup | None = None) -> np.ndarray:
    """Solve ``f_alg = 0`` (Eq. 5b) for z (3,) in N m at DAE state x (6,) and input u
    (N m);
    ``f_alg`` is linear in z, so one Newton step from z = 0 is exact."""
    x, u, p = _floats(x), float(u), _floats(p)
    f_alg = model_functions(config, setup_or_default(setup)).f_alg
    assert f_alg is not None, "the DAE of Table 2 is the four-bar's (see consistent_dae_state)"
    z0 = np.zeros(3)
    res = np.asarray(f_alg(x, z0, u, np.asarray(p, float))).ravel()
    jac = _alg_jacobian(config, setup_or_default(setup))
    jz = np.asarray(jac(x, z0, u, np.asarray(p, float)))
    return np.linalg.solve(jz, -res)


@cache
def _alg_jacobian(config: DrivetrainConfig, setup: Setup) -> ca.Function:
    x = ca.SX.sym("x", 6)
    z = ca.SX.sym("z", 3)
    u = ca.SX.sym("u")
    p = ca.SX.sym("p", config.spring.n_design)
    _, f_alg, _ = dae_expressions(x, z, u, p, config, setup)
    return ca.Function("jac_alg_z", [x, z, u, p], [ca.jacobian(f_alg, z)])


# ------------------------------------------------------------------ simulation
def _design(design: Any, config: DrivetrainConfig) -> np.ndarray:
    """The design vector, of the length the spring kind reads (never truncated)."""
    return check_vector(f"design (of the {config.spring.name} spring: {config.spring.n_design} "
                        "values)", design, size=config.spring.n_design, min_size=0)


def simulate_reduced(torque: np.ndarray, design: Any, config: DrivetrainConfig,
                     sample_time: float, setup: Setup | None = None,
                     x0: Any = (0.0, 0.0), substeps: int = 16) -> np.ndarray:
    """Simulate the reduced ODE (Eq. 5a, reduced) with zero-order-hold torque
    ``torque[k]`` (N m) on ``[k Ts, (k+1) Ts)`` (Ts = ``sample_time`` in s) with the
    package's simulator (:func:`~ams.drivetrain.simulate`, RK4 with ``substeps`` substeps per
    sample); returns the states (N+1, 2) in rad, rad/s."""
    from . import sim

    design = _design(design, config)
    fn = model_functions(config, setup_or_default(setup))
    run = sim.simulate(fn.f_red, x0, sample_time, np.asarray(torque, dtype=float)[:, None],
                       np.asarray(design, dtype=float), substeps=substeps)
    return run.states


def simulate_dae(torque: np.ndarray, design: Any, config: DrivetrainConfig, sample_time: float,
                 setup: Setup | None = None, x0: Any = (0.0, 0.0), tol: float = 1e-10
                 ) -> tuple[np.ndarray, np.ndarray]:
    """Simulate the Table 2 DAE (Eq. 5a-b) with CasADi's IDAS and zero-order-hold
    torque (N m) over intervals of ``sample_time`` s;
    returns the differential states (N+1, 6) and algebraic states (N+1, 3), starting
    from the state consistent with the reduced state ``x0``."""
    design = _design(design, config)
    s = setup_or_default(setup)
    fn = model_functions(config, s)
    f_ode, f_alg = fn.f_ode, fn.f_alg
    assert f_ode is not None and f_alg is not None, "the DAE of Table 2 is the four-bar's"
    x = ca.SX.sym("x", 6)
    z = ca.SX.sym("z", 3)
    q = ca.SX.sym("q", 1 + config.spring.n_design)  # (u, p)
    dae = {"x": x, "z": z, "p": q, "ode": f_ode(x, z, q[0], q[1:]),
           "alg": f_alg(x, z, q[0], q[1:])}
    step = ca.integrator("dae_step", "idas", dae, 0.0, sample_time,
                         {"abstol": tol, "reltol": tol})
    p = np.asarray(design, dtype=float)
    u_all = np.asarray(torque, dtype=float)
    xd = consistent_dae_state(x0, config, s)
    zd = algebraic_states(xd, u_all[0], p, config, s)
    xs, zs = [xd], [zd]
    for k, u in enumerate(u_all):
        try:
            res = step(x0=xd, z0=zd, p=np.concatenate([[u], p]))
        except RuntimeError as exc:
            raise ValueError(f"IDAS failed at sample {k} (torque {u:g} N m, design {p}, x0 "
                             f"{x0!r}, sample_time {sample_time!r} s, tol {tol!r}): inputs too "
                             f"large or tolerance too tight") from exc
        xd = np.asarray(res["xf"]).ravel()
        zd = np.asarray(res["zf"]).ravel()
        xs.append(xd)
        zs.append(zd)
    return np.array(xs), np.array(zs)


def _floats(value: Any) -> Any:
    """A numeric argument as a float array (a CasADi symbol as it is)."""
    return value if bk.is_symbolic(value) else np.asarray(value, dtype=float)
