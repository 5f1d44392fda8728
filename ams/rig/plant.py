"""The simulated rig's plant: the four-bar drivetrain of Sec. 2.3 / 3.1 with the
prototype spring of Eq. 13 on the motor shaft, and the mismatches a real rig has
against the OCP model (Sec. 5.2 names them), each with a switch.

Mismatches (:class:`Mismatches`; all off reproduces the reduced model of Eq. 5
exactly):

* ``compliance`` -- a torsional spring-damper between the motor (with the spring
  rotor, which sits on the motor side) and the crank: unmodelled flexibility. Adds
  the crank angle and speed as states.
* ``coulomb`` -- friction beyond the viscous terms of Table 1: dry friction on the
  crank axle, ``T_c tanh(omega / omega_c)``, and on the rocker axle, ``T_l r
  tanh(r omega / omega_c)`` through the transmission ratio r, and the viscous
  coefficients of Table 1 scaled by ``viscous_scale``.
* ``amplitude_spread`` -- the two units' amplitudes of Eq. 13 off by a few per cent
  (one unit stronger, the other weaker), and each unit's angle off its setting by
  ``phase_error``.
* ``theta_offset`` -- the true theta_init a little off pi.
* ``ripple`` -- motor torque ripple ``a sin(n theta_motor)`` (cogging, position
  locked) plus white torque noise of standard deviation ``noise_std`` per sample.

States: rigid ``(theta_motor, omega_motor, W, L)``; with compliance
``(theta_motor, omega_motor, theta_crank, omega_crank, W, L)``, where ``W`` is the
work of the motor torque on the motor shaft (J) and ``L`` the energy dissipated by
all friction (J), integrated along with the motion so that every run can be
checked against the energy balance ``W = dE_kin + dU_spring + dU_coupling + L``.
Input: the torque the motor applies (N m). SI units, angles in rad. The settings are
checked where they are built (:class:`Mismatches`, :func:`plant_parameters`); the
functions of the plant take what those return as given.
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace
from functools import cache
from typing import Any

import casadi as ca
import numpy as np

from ..core.checks import (
    MAX_ORDER,
    check_bool,
    check_instance,
    check_integer,
    check_number,
    check_vector,
)
from ..core.params import Setup, default_setup
from ..drivetrain import linkage as lk
from ..drivetrain import model as drivetrain
from ..springs.prototype import PROTOTYPE_AMPLITUDES, PROTOTYPE_NPP, PrototypeSpring
from ..springs.sine import sine_unit_energy, sine_unit_torque
from .model_link import EXPERIMENT_THETA_INIT, linkage_config

MISMATCH_NAMES = ("compliance", "coulomb", "amplitude_spread", "theta_offset", "ripple")
#: Length of the plant's parameter vector (see :func:`plant_parameters`).
N_PARAMS = 15
ORDERS = tuple(j * PROTOTYPE_NPP for j in (1, 2))


@dataclass(frozen=True)
class Mismatches:
    """Which mismatches are on, and their sizes (defaults: plausible for a lab rig
    of this size; none is measured). Stiffness in N m/rad, damping in N m s/rad,
    torques in N m, speeds in rad/s, angles in rad; ``unit_scale`` multiplies each
    unit's two amplitudes of Eq. 13; ``seed`` seeds the torque noise."""

    compliance: bool = False
    coulomb: bool = False
    amplitude_spread: bool = False
    theta_offset: bool = False
    ripple: bool = False
    stiffness: float = 3000.0
    coupling_damping: float = 0.5
    coulomb_torque: float = 0.2
    coulomb_speed: float = 0.5
    load_coulomb_torque: float = 0.0
    viscous_scale: float = 1.0
    unit_scale: tuple[float, float] = (1.05, 0.98)
    phase_error: tuple[float, float] = (0.0, 0.0)
    theta_init_error: float = 0.03
    ripple_amplitude: float = 0.15
    ripple_order: int = 12
    noise_std: float = 0.1
    seed: int = 0

    def __post_init__(self) -> None:
        for name in MISMATCH_NAMES:
            check_bool(name, getattr(self, name))
        for name in ("stiffness", "coulomb_speed", "viscous_scale"):
            check_number(name, getattr(self, name))
        for name in ("coupling_damping", "coulomb_torque", "load_coulomb_torque",
                     "ripple_amplitude", "noise_std"):
            check_number(name, getattr(self, name), allow_zero=True)
        check_vector("unit_scale", self.unit_scale, size=2)
        check_vector("phase_error (rad)", self.phase_error, size=2, bound=0.5)
        check_number("theta_init_error (rad)", self.theta_init_error, positive=False)
        check_integer("ripple_order", self.ripple_order, low=1, high=MAX_ORDER)
        check_integer("seed", self.seed, low=0, high=2**63)
        if not all(s > 0 for s in self.unit_scale):
            raise ValueError(f"unit_scale must be two positive factors, got {self.unit_scale!r}")

    def only(self, name: str) -> Mismatches:
        """These sizes with only mismatch ``name`` switched on."""
        if name not in MISMATCH_NAMES:
            raise ValueError(f"mismatch must be one of {MISMATCH_NAMES}, got {name!r}")
        switches: dict[str, Any] = {n: n == name for n in MISMATCH_NAMES}
        return replace(self, **switches)

    def without(self, name: str) -> Mismatches:
        """These settings with mismatch ``name`` switched off."""
        if name not in MISMATCH_NAMES:
            raise ValueError(f"mismatch must be one of {MISMATCH_NAMES}, got {name!r}")
        off: dict[str, Any] = {name: False}
        return replace(self, **off)

    @property
    def active(self) -> tuple[str, ...]:
        """Names of the mismatches that are on."""
        return tuple(n for n in MISMATCH_NAMES if getattr(self, n))

    def as_dict(self) -> dict:
        """Plain dict (for cache keys and results)."""
        return {f.name: getattr(self, f.name) for f in fields(self)}


NO_MISMATCHES = Mismatches()
ALL_MISMATCHES = Mismatches(compliance=True, coulomb=True, amplitude_spread=True,
                            theta_offset=True, ripple=True)


def plant_parameters(design: tuple[float, float], mismatches: Mismatches,
                     theta_init: float = EXPERIMENT_THETA_INIT) -> np.ndarray:
    """The plant's parameter vector (15,): unit angles phi1, phi2 (rad, with their
    setting errors); amplitudes (A2, A4) of unit 1 and of unit 2 (N m, Eq. 13); true
    theta_init (rad); crank Coulomb torque (N m) and smoothing speed (rad/s); ripple
    amplitude (N m) and order; coupling stiffness (N m/rad) and damping (N m s/rad);
    rocker Coulomb torque (N m); factor on Table 1's viscous coefficients (-)."""
    phases = check_vector("design (rad)", design, size=2)
    check_instance("mismatches", mismatches, Mismatches)
    check_number("theta_init (rad)", theta_init, positive=False)
    m = mismatches
    a2, a4 = PROTOTYPE_AMPLITUDES
    s1, s2 = m.unit_scale if m.amplitude_spread else (1.0, 1.0)
    e1, e2 = m.phase_error if m.amplitude_spread else (0.0, 0.0)
    return np.array([
        float(phases[0]) + e1, float(phases[1]) + e2, a2 * s1, a4 * s1, a2 * s2, a4 * s2,
        theta_init + (m.theta_init_error if m.theta_offset else 0.0),
        m.coulomb_torque if m.coulomb else 0.0, m.coulomb_speed,
        m.ripple_amplitude if m.ripple else 0.0, float(m.ripple_order),
        m.stiffness, m.coupling_damping, m.load_coulomb_torque if m.coulomb else 0.0,
        m.viscous_scale if m.coulomb else 1.0])


def spring_torque(theta: Any, par: Any) -> Any:
    """Spring torque on the motor shaft in N m, numpy or CasADi: Eq. 13 with the
    amplitudes of each unit (the sine units of :mod:`ams.springs.sine`, summed unit by
    unit)."""
    total = 0 * theta
    for unit in range(2):
        for j, n in enumerate(ORDERS):
            total = total + sine_unit_torque(theta, par[2 + 2 * unit + j], n, par[unit])
    return total


def spring_energy(theta: Any, par: Any) -> Any:
    """Spring potential energy in J (-dU/dtheta = :func:`spring_torque`)."""
    total = 0 * theta
    for unit in range(2):
        for j, n in enumerate(ORDERS):
            total = total + sine_unit_energy(theta, par[2 + 2 * unit + j], n, par[unit])
    return total


def _crank_terms(theta: Any, omega: Any, par: Any, setup: Setup) -> tuple:
    """Mass (motor + crank + load through the linkage, kg m^2) and torque of the
    linkage and its viscous friction (N m) at crank angle/speed, no spring (Eq. 5)."""
    return drivetrain.reduced_terms(theta, omega, np.zeros(2), linkage_config(), setup,
                            theta_init=par[6])


def _ratio(theta: Any, par: Any, setup: Setup) -> Any:
    cfg = linkage_config()
    return lk.transmission_ratio(drivetrain.linkage_angle(theta, cfg, par[6]), setup.linkage,
                                 cfg.branch)


def _viscous_power(theta: Any, omega: Any, par: Any, setup: Setup) -> Any:
    r = _ratio(theta, par, setup)
    return (setup.linkage.crank_damping + setup.load.damping * r * r) * omega * omega


@cache
def plant_rhs(compliance: bool, setup: Setup | None = None) -> ca.Function:
    """CasADi ``(x, u, p) -> dx`` of the rig plant (module doc), rigid or with the
    motor-crank compliance; p from :func:`plant_parameters`."""
    s = setup if setup is not None else default_setup()
    nx = 6 if compliance else 4
    x, u, par = ca.SX.sym("x", nx), ca.SX.sym("u"), ca.SX.sym("p", N_PARAMS)
    th_m, w_m = x[0], x[1]
    motor = u + par[9] * ca.sin(par[10] * th_m)
    j_spring = PrototypeSpring().inertia(par, s)
    if compliance:
        th_c, w_c = x[2], x[3]
    else:
        th_c, w_c = th_m, w_m
    mass, q = _crank_terms(th_c, w_c, par, s)
    r = _ratio(th_c, par, s)
    # dry friction of both axles, and the viscous torque beyond Table 1's (factor par[14])
    damping = s.linkage.crank_damping + s.load.damping * r * r
    coulomb = (par[7] * ca.tanh(w_c / par[8]) + par[13] * r * ca.tanh(r * w_c / par[8])
               + (par[14] - 1) * damping * w_c)
    loss = _viscous_power(th_c, w_c, par, s) + coulomb * w_c
    if compliance:
        coupling = par[11] * (th_m - th_c) + par[12] * (w_m - w_c)
        dw_m = (motor + spring_torque(th_m, par) - coupling) / (s.motor.inertia + j_spring)
        dw_c = (coupling + q - coulomb) / (mass - s.motor.inertia)
        dx = ca.vertcat(w_m, dw_m, w_c, dw_c, motor * w_m, loss + par[12] * (w_m - w_c) ** 2)
    else:
        dw = (motor + spring_torque(th_m, par) + q - coulomb) / (mass + j_spring)
        dx = ca.vertcat(w_m, dw, motor * w_m, loss)
    name = "rig_flexible" if compliance else "rig_rigid"
    return ca.Function(name, [x, u, par], [dx], ["x", "u", "p"], ["dx"])


def initial_state(compliance: bool) -> np.ndarray:
    """Rest at theta_motor = 0 rad (speeds 0 rad/s), undeflected coupling, zero work
    and loss (J): the plant's state vector, 4 entries rigid, 6 with compliance."""
    return np.zeros(6 if compliance else 4)


def kinetic_energy(states: np.ndarray, par: np.ndarray, setup: Setup | None = None
                   ) -> np.ndarray:
    """Kinetic energy in J of mechanical states (k, 2) rigid ``(theta, omega)`` or
    (k, 4) with compliance ``(theta_m, omega_m, theta_c, omega_c)``."""
    s = setup if setup is not None else default_setup()
    x = np.atleast_2d(states)
    j_spring = PrototypeSpring().inertia(par, s)
    if x.shape[1] == 4:
        mass, _ = _crank_terms(x[:, 2], x[:, 3], par, s)
        return (0.5 * (s.motor.inertia + j_spring) * x[:, 1] ** 2
                + 0.5 * (mass - s.motor.inertia) * x[:, 3] ** 2)
    if x.shape[1] != 2:
        raise ValueError(f"states must have 2 or 4 columns, got {x.shape[1]}")
    mass, _ = _crank_terms(x[:, 0], x[:, 1], par, s)
    return 0.5 * (mass + j_spring) * x[:, 1] ** 2


def stored_energy(states: np.ndarray, par: np.ndarray, setup: Setup | None = None
                  ) -> np.ndarray:
    """Kinetic + spring + coupling energy in J of mechanical states (k, 2) or (k, 4)
    (the plant states without the work and loss columns)."""
    x = np.atleast_2d(states)
    e = kinetic_energy(x, par, setup) + spring_energy(x[:, 0], par)
    if x.shape[1] == 4:
        e = e + 0.5 * par[11] * (x[:, 0] - x[:, 2]) ** 2
    return e


def max_substep(mismatches: Mismatches, max_speed: float, setup: Setup | None = None
                ) -> float:
    """Largest RK4 substep (s) that resolves the plant: 0.3 / lambda with lambda the
    coupling's natural frequency (rad/s) with compliance, else eight times the
    largest crank speed (the 4th spring order, twice over)."""
    s = setup if setup is not None else default_setup()
    lam = 8.0 * max_speed
    if mismatches.compliance:
        j_m = s.motor.inertia + PrototypeSpring().inertia(None, s)
        j_c = s.linkage.crank_inertia
        lam = max(lam, float(np.sqrt(mismatches.stiffness * (1 / j_m + 1 / j_c))))
    return 0.3 / lam
