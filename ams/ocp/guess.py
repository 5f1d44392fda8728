"""Initial guesses of the co-design OCP (Sec. 3.2.1): the multistart's designs and a
trajectory that satisfies the discrete dynamics exactly."""

from __future__ import annotations

import dataclasses

import numpy as np

from ..core.params import Setup, setup_or_default
from ..drivetrain import model as drivetrain
from ..springs.kinds import NoSpring
from .bounds import design_bounds, speed_bounds
from .problem import OcpConfig
from .transcription import Layout


def inverse_dynamics_guess(config: OcpConfig, design: np.ndarray,
                           setup: Setup | None = None) -> np.ndarray:
    """Initial guess w0 (rad, rad/s, N m) for Eq. 7-8: a trapezoidal speed profile
    (the middle of the bounds, scaled so that the trapezoid integral reaches the end
    angle) and the motor torque that makes the discrete dynamics hold exactly along
    it (clipped). For the angle basis the profile is that of the time basis with the
    same ramp: its constant-acceleration ramp is the middle of the angle-basis tube."""
    design = np.asarray(design, dtype=float)
    s = setup_or_default(setup)
    n, ts = config.n, config.sample_time
    lb, ub = speed_bounds(dataclasses.replace(
        config, bounds=dataclasses.replace(config.bounds, basis="time")))
    shape = 0.5 * (lb + ub)
    target = config.revolutions * 2 * np.pi
    shape_int = ts * np.sum(0.5 * (shape[:-1] + shape[1:]))
    omega = shape * target / shape_int
    theta = np.concatenate([[0.0], np.cumsum(ts * 0.5 * (omega[:-1] + omega[1:]))])
    mass, q = drivetrain.reduced_terms(theta, omega, design, config.drivetrain(), s)
    rate = np.diff(omega) / ts - 0.5 * (q[:-1] / mass[:-1] + q[1:] / mass[1:])
    torque = rate / (0.5 * (1 / mass[:-1] + 1 / mass[1:]))
    layout = Layout(n, config.structure.n_design)
    return layout.pack(design, theta, omega,
                       np.clip(torque, -config.torque_limit, config.torque_limit))


def start_designs(config: OcpConfig) -> list[np.ndarray]:
    """Initial designs p0 of the multistart (Sec. 3.2.1): the fixed design, or the
    spring kind's ``config.starts`` designs spread over its phase (see
    :mod:`ams.springs.kinds`)."""
    if isinstance(config.spring, NoSpring) or config.design is not None:
        lo, _ = design_bounds(config)
        return [lo]
    return config.structure.start_designs(config.starts, config.amplitude_max)


def warm_guess(config: OcpConfig, design: np.ndarray, theta: np.ndarray, omega: np.ndarray,
               torque: np.ndarray) -> np.ndarray:
    """w0 for ``config`` from a previous solution's design and trajectories (rad,
    rad/s, N m). On the same horizon they are used as they are; on another horizon N'
    (an rpm sweep changes N) they are interpolated onto the new grid in normalised time
    ``k / N``, which maps ramp onto ramp: the angle is rescaled to the new end angle,
    the speed by the ratio of the cycle times and the torque by its square (inertial
    torque scales with the speed squared)."""
    design = np.asarray(design, dtype=float)
    theta, omega = np.asarray(theta, dtype=float), np.asarray(omega, dtype=float)
    torque = np.asarray(torque, dtype=float)
    n_old = np.asarray(torque).size
    n = config.n
    if n_old != n:
        end = config.revolutions * 2 * np.pi
        old_end = float(theta[-1]) if float(theta[-1]) > 0 else end
        speed = (n_old / n) * (end / old_end)
        s_old, s_new = np.linspace(0, 1, n_old + 1), np.linspace(0, 1, n + 1)
        mid_old, mid_new = s_old[:-1] + 0.5 / n_old, s_new[:-1] + 0.5 / n
        theta = np.interp(s_new, s_old, theta) * (end / old_end)
        omega = np.interp(s_new, s_old, omega) * speed
        torque = np.interp(mid_new, mid_old, torque) * speed**2
    return Layout(n, config.structure.n_design).pack(design, theta, omega, torque)
