"""Pre-setting the prototype spring (Sec. 5.3): the energy it costs against the
savings it brings, and a simulated pre-setting manoeuvre.

Break-even (our reading of Sec. 5.3): the spring pays back its pre-set energy
``E_preset`` after ``E_preset / dE`` cycles, ``dE`` the energy one cycle of OCP +
AMS saves over OCP; in time, ``t = (E_preset / dE) T_cycle``.

The manoeuvre: each stator has a brake. To move unit i from phase phi_i to its
target, release its brake and turn the shaft by ``-(target - phi_i)``: the free
stator is dragged along by its own magnets (it stays near the relative stable
equilibrium of its unit) while the motor works against the locked unit; brake it
again. After both units, the shaft returns to its start angle with both brakes
on. The motor follows a minimum-jerk angle profile under a stiff PID position loop
(torque-limited); the shaft carries the whole drivetrain (Eq. 5). Stator inertia
and bearing friction are not in Table 1: assumed values, stated in
:class:`PresetManoeuvre`. SI units, angles in rad.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..core import metrics
from ..core.checks import check_instance, check_number, check_vector
from ..core.params import Setup, default_setup
from ..drivetrain import model as drivetrain
from ..drivetrain import sim
from ..springs import kinds as spring_kinds
from ..springs.prototype import PROTOTYPE_AMPLITUDES, PROTOTYPE_NPP, prototype_harmonics
from .model_link import EXPERIMENT_THETA_INIT, EXPERIMENT_TORQUE_LIMIT, linkage_config

ORDERS = tuple(j * PROTOTYPE_NPP for j in (1, 2))


def preset_energy() -> float:
    """Minimum pre-set energy of the prototype in J, both units aligned (Sec. 5.3):
    the spring's largest potential difference over a revolution (Eq. 13)."""
    return spring_kinds.preset_energy(*prototype_harmonics(0.0, 0.0))


def breakeven_time(preset: float, saving_per_cycle: float, cycle_time: float) -> float:
    """Operating time in s after which a per-cycle saving (J) over cycles of
    ``cycle_time`` s has paid back the pre-set energy (J)."""
    for name, value, allow_zero in (("preset (J)", preset, True),
                                    ("saving_per_cycle (J)", saving_per_cycle, False),
                                    ("cycle_time (s)", cycle_time, False)):
        check_number(name, value, allow_zero=allow_zero)
    return preset / saving_per_cycle * cycle_time


def phase_step(start: float, target: float) -> float:
    """Smallest shaft turn (rad) that moves a unit's phase from ``start`` to
    ``target`` modulo the unit's period pi (Npp = 2)."""
    period = 2 * np.pi / PROTOTYPE_NPP
    return float((target - start + period / 2) % period - period / 2)


@dataclass(frozen=True)
class PresetManoeuvre:
    """Settings of the manoeuvre: total ``duration`` (s) split equally over the three
    moves; stator ``stator_inertia`` (kg m^2, assumed: a brake disc and housing ring)
    and ``stator_damping`` (N m s/rad, bearing); PID position loop of ``bandwidth``
    Hz (conditional integration); controller ``rate`` (Hz)."""

    duration: float = 0.24
    stator_inertia: float = 5e-4
    stator_damping: float = 0.05
    bandwidth: float = 30.0
    rate: float = 4000.0

    def __post_init__(self) -> None:
        for name, value, allow_zero, at_most in (
                ("duration (s)", self.duration, False, 60.0),
                ("stator_inertia (kg m^2)", self.stator_inertia, False, None),
                ("stator_damping (N m s/rad)", self.stator_damping, True, None),
                ("bandwidth (Hz)", self.bandwidth, False, None),
                ("rate (Hz)", self.rate, False, 1e6)):
            check_number(name, value, allow_zero=allow_zero, at_most=at_most)


@dataclass
class PresetResult:
    """One manoeuvre: time (k+1,) s, shaft angle (k+1,), stator angles (k+1, 2) rad,
    torque (k,) N m; Eq. 9 energy (J) and its terms; peak torque (N m); reached
    phases and their errors (rad); duration (s)."""

    time: np.ndarray
    theta: np.ndarray
    stators: np.ndarray
    torque: np.ndarray
    energy: float
    energy_mechanical: float
    energy_electrical: float
    peak: float
    phases: np.ndarray
    phase_error: float
    duration: float


def preset_dynamics(settings: PresetManoeuvre, start: tuple[float, float],
                    setup: Setup) -> ca.Function:
    """The pre-set manoeuvre's equations of motion (Sec. 5.3): ``f(x, u, p) = dx/dt`` with
    the state ``x`` = (crank angle (rad), crank speed (rad/s), stator 1 angle (rad) and
    speed (rad/s), stator 2 angle and speed), the motor torque ``u`` (N m) and the free
    flags ``p`` (1: that stator is released, 0: braked); ``start``: the units' settings
    (rad) at the start; the crank's reduced inertia includes the spring rotor (Eq. 6)."""
    x, u, p = ca.SX.sym("x", 6), ca.SX.sym("u"), ca.SX.sym("p", 2)  # p: stator free flags
    th, w = x[0], x[1]
    mass, q = drivetrain.reduced_terms(th, w, np.zeros(2), linkage_config(EXPERIMENT_THETA_INIT),
                                       setup)
    mass = mass + setup.spring.prototype_rotor_inertia
    units = []
    for i in range(2):
        units.append(sum(a * ca.sin(n * (th + start[i] - x[2 + 2 * i]))
                         for a, n in zip(PROTOTYPE_AMPLITUDES, ORDERS, strict=True)))
    dw = (u + units[0] + units[1] + q) / mass
    dst = [p[i] * (-units[i] - settings.stator_damping * x[3 + 2 * i]) / settings.stator_inertia
           for i in range(2)]
    return ca.Function("preset_rhs", [x, u, p], [ca.vertcat(w, dw, x[3], dst[0], x[5], dst[1])])


def _min_jerk(t: np.ndarray, a: float, b: float, duration: float) -> tuple[np.ndarray, np.ndarray]:
    s = np.clip(t / duration, 0.0, 1.0)
    pos = a + (b - a) * (10 * s**3 - 15 * s**4 + 6 * s**5)
    vel = (b - a) / duration * (30 * s**2 - 60 * s**3 + 30 * s**4)
    return pos, vel


def stable_shaft_angle(phase: float, near: float) -> float:
    """Shaft angle nearest ``near`` (rad) at which a unit of phase ``phase`` sits in
    a stable equilibrium (``Npp (theta + phi) = pi`` mod 2 pi; its 4th order vanishes
    there too and the stiffness stays positive, Eq. 13)."""
    n = PROTOTYPE_NPP
    base = np.pi / n - phase
    return float(near + phase_step(near, base))


def simulate_preset(start: tuple[float, float], target: tuple[float, float],
                    settings: PresetManoeuvre | None = None, setup: Setup | None = None
                    ) -> PresetResult:
    """Simulate the manoeuvre from unit phases ``start`` to ``target`` (rad): for each
    unit, turn the shaft (brakes on) to where that unit is at rest in a stable
    equilibrium, release its brake, turn by the phase step (the stator follows),
    dwell a fifth of the move for the stator to settle, brake; finally return the
    shaft to 0. Five moves share ``settings.duration`` equally."""
    start, target = (tuple(check_vector(name, value, size=2))
                     for name, value in (("start (rad)", start), ("target (rad)", target)))
    for name, value, kind in (("settings", settings, PresetManoeuvre), ("setup", setup, Setup)):
        if value is not None:
            check_instance(name, value, kind)
    st = settings if settings is not None else PresetManoeuvre()
    s = setup if setup is not None else default_setup()
    rhs = preset_dynamics(st, (float(start[0]), float(start[1])), s)
    ts = 1.0 / st.rate
    steps = int(round(st.duration / 5 * st.rate))
    j_nom = float(drivetrain.reduced_terms(0.0, 0.0, np.zeros(2), linkage_config(), s)[0])
    wn = 2 * np.pi * st.bandwidth
    kp, kd, ki = j_nom * wn**2, 2 * 0.9 * j_nom * wn, j_nom * wn**3 / 4
    lim = EXPERIMENT_TORQUE_LIMIT
    x = np.zeros(6)
    xs: list[np.ndarray] = [x]
    us: list[float] = []

    def move(x: np.ndarray, goal: float, free: tuple[float, float], dwell: float) -> np.ndarray:
        t = np.arange(steps) * ts
        pos, vel = _min_jerk(t, float(x[0]), goal, (1 - dwell) * steps * ts)

        integral = [0.0]

        def pd(k: int, y: np.ndarray) -> float:
            e = pos[k] - y[0]
            u = kp * e + kd * (vel[k] - y[1]) + integral[0]
            t = float(np.clip(u, -lim, lim))
            integral[0] += ts * ki * e if t == u else 0.0  # conditional integration
            return t

        out = sim.simulate(rhs, x, ts, p=free, steps=steps, controller=pd, compile=False)
        xs.extend(out.states[1:])
        us.extend(out.controls)
        x = out.states[-1].copy()
        x[3] = x[5] = 0.0  # the brakes stop the stators
        return x

    for i, free in ((0, (1.0, 0.0)), (1, (0.0, 1.0))):
        phase_now = start[i] - x[2 + 2 * i]
        x = move(x, stable_shaft_angle(phase_now, float(x[0])), (0.0, 0.0), 0.0)
        x = move(x, float(x[0]) - phase_step(phase_now, target[i]), free, 0.2)
    x = move(x, 0.0, (0.0, 0.0), 0.0)
    states, torque = np.array(xs), np.array(us)
    en = metrics.energy(torque, states[:, 1], ts, s.motor.resistance, s.motor.torque_constant)
    reached = np.array([start[0] - x[2], start[1] - x[4]])
    error = max(abs(phase_step(reached[i], target[i])) for i in range(2))
    return PresetResult(time=np.arange(len(states)) * ts, theta=states[:, 0],
                        stators=states[:, [2, 4]], torque=torque, energy=en.total,
                        energy_mechanical=en.mechanical, energy_electrical=en.electrical,
                        peak=metrics.peak(torque), phases=reached, phase_error=float(error),
                        duration=float(len(torque) * ts))
