"""Desired spring torques to decompose (Sec. 2.1): the torque a spring would have to
supply so that the motor sees no inertial ripple.

At constant crank speed omega, a load whose position depends on the crank angle
theta through x(theta) has kinetic energy ``E = m x'(theta)^2 omega^2 / 2``, and the
crank must supply ``dE/dtheta = m x' x'' omega^2``. A spring that supplies this
torque leaves the motor only the losses. Its mean over a revolution is zero, as a
spring's must be.
"""

from __future__ import annotations

import numpy as np


def slider_crank_position(theta, crank: float, rod: float) -> np.ndarray:
    """Slider position x in m of a centred slider-crank, ``r cos(theta) +
    sqrt(l^2 - r^2 sin^2(theta))``, for crank angle theta (rad), crank r and rod
    l in m (``0 < r < l``)."""
    theta = np.asarray(theta, dtype=float)
    return crank * np.cos(theta) + np.sqrt(rod**2 - (crank * np.sin(theta)) ** 2)


def _slider_crank_derivatives(theta, crank: float, rod: float):
    th = np.asarray(theta, dtype=float)
    sn, cs = np.sin(th), np.cos(th)
    s = np.sqrt(rod**2 - (crank * sn) ** 2)
    dx = -crank * sn - crank**2 * sn * cs / s
    ddx = -crank * cs - crank**2 * np.cos(2 * th) / s - crank**4 * sn**2 * cs**2 / s**3
    return dx, ddx


def slider_crank_velocity_ratio(theta, crank: float, rod: float) -> np.ndarray:
    """dx/dtheta in m/rad of a centred slider-crank (see ``slider_crank_position``):
    ``x' = -r sin - r^2 sin cos / sqrt(l^2 - r^2 sin^2)``."""
    return _slider_crank_derivatives(theta, crank, rod)[0]


def slider_crank_inertial_torque(theta, crank: float, rod: float, mass: float,
                                 speed: float) -> np.ndarray:
    """Crank torque in N m that drives a slider of mass m (kg) at constant crank speed
    omega (rad/s): ``m x' x'' omega^2``, with x from ``slider_crank_position``.

    The derivatives are analytic: with ``s = sqrt(l^2 - r^2 sin^2)``,
    ``x' = -r sin - r^2 sin cos / s`` and
    ``x'' = -r cos - r^2 cos(2 theta)/s - r^4 sin^2 cos^2 / s^3``.
    """
    dx, ddx = _slider_crank_derivatives(theta, crank, rod)
    return mass * dx * ddx * speed**2


def fourbar_load_torque(theta, speed: float, setup=None, branch: int = 1,
                        damping: bool = True) -> np.ndarray:
    """Crank torque in N m that the rocker load of the paper's four-bar (Table 1)
    demands at constant crank speed omega (rad/s), at crank angle theta (rad from
    the ground line, ``ams.drivetrain.linkage``).

    With transmission ratio ``r = dpsi/dtheta``, the load's kinetic energy is
    ``J_l r^2 omega^2 / 2`` and its viscous loss ``c_l r^2 omega`` (as crank torque),
    so the crank supplies ``J_l r r' omega^2 + c_l r^2 omega``. The first term is what
    a spring can take over; the second, if ``damping``, has a mean no spring delivers.
    """
    from ..core.params import setup_or_default
    from .linkage import loop_closure

    setup = setup_or_default(setup)
    k = loop_closure(np.asarray(theta, dtype=float), setup.linkage, branch)
    torque = setup.load.inertia * k.ratio * k.ratio_slope * speed**2
    if damping:
        torque = torque + setup.load.damping * k.ratio**2 * speed
    return torque
