"""Load tables of the shipped example machines (``examples/*.csv``), generated from
their kinematics: a slider-crank press with a forming-force pulse, a cam-driven
pick-and-place arm (cycloidal cam law), and the paper's four-bar (to check the table
load against the four-bar model). Each returns the columns of a
:class:`~ams.core.loads.TableLoad` on the grid ``2 pi k / n`` (rad, kg m^2, N m,
N m s/rad); ``examples/make_tables.py`` writes them, and the machine file's reader
checks what they wrote (:func:`ams.design.machine.read_table`).

Slider-crank (crank radius R, rod length L, ram mass m, vertical stroke, ram up at
theta = 0): ram height ``x = R cos theta + sqrt(L^2 - R^2 sin^2 theta)``, ``J = m
x'^2``; the ram's weight gives ``-m g x'`` and the forming force F (upwards on the ram,
over the last ``press_angle`` before bottom dead centre, a sin^2 pulse of peak
``force``) gives ``F x'`` (negative: it resists the downstroke).

Cam pick-and-place: an arm of inertia ``J_f`` swings by ``psi(theta)``: a cycloidal
rise of ``stroke`` over ``2 pi/3``, a dwell to ``pi``, a cycloidal return over ``2 pi/3``
and a dwell (cycloidal law ``h (u - sin(2 pi u) / (2 pi))``, u the fraction of the
segment); ``J = J_f psi'^2 + J_cam`` (the cam disc's own inertia); a return spring
of stiffness ``k`` on the arm gives ``-k psi psi'``; a viscous arm bearing ``c_f``
gives ``c = c_f psi'^2``.
"""

from __future__ import annotations

import numpy as np

from ..core import loads as mech
from ..core.params import Setup
from ..drivetrain import linkage as lk

#: Standard gravity in m/s^2.
G = 9.80665


def slider_crank_table(n: int = 360, crank: float = 0.05, rod: float = 0.2, mass: float = 20.0,
                       force: float = 800.0, press_angle: float = np.pi / 6,
                       ) -> dict[str, np.ndarray]:
    """Press table: crank and rod in m, ram mass in kg, peak forming force in N over the
    last ``press_angle`` rad before bottom dead centre (theta = pi)."""
    th = mech.grid(n)
    root = np.sqrt(rod**2 - (crank * np.sin(th)) ** 2)
    dx = -crank * np.sin(th) - crank**2 * np.sin(th) * np.cos(th) / root
    u = (th - (np.pi - press_angle)) / press_angle
    pulse = np.where((u >= 0) & (u <= 1), force * np.sin(np.pi * u) ** 2, 0.0)
    return {"angle": th, "inertia": mass * dx**2, "torque": -mass * G * dx + pulse * dx,
            "damping": np.zeros(n)}


def _cycloid(u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Cycloidal law on u in [0, 1]: value and derivative per unit u."""
    return u - np.sin(2 * np.pi * u) / (2 * np.pi), 1 - np.cos(2 * np.pi * u)


def cam_table(n: int = 360, arm_inertia: float = 0.05, stroke: float = 1.2,
              stiffness: float = 2.0, bearing: float = 0.01, cam_inertia: float = 2e-3
              ) -> dict[str, np.ndarray]:
    """Pick-and-place table: arm and cam inertia in kg m^2, stroke in rad, return-spring
    stiffness in N m/rad, arm bearing viscous friction in N m s/rad."""
    th = mech.grid(n)
    beta = 2 * np.pi / 3
    psi, dpsi = np.zeros(n), np.zeros(n)
    rise = th < beta
    v, d = _cycloid(th[rise] / beta)
    psi[rise], dpsi[rise] = stroke * v, stroke * d / beta
    psi[(th >= beta) & (th < np.pi)] = stroke
    back = (th >= np.pi) & (th < np.pi + beta)
    v, d = _cycloid((th[back] - np.pi) / beta)
    psi[back], dpsi[back] = stroke * (1 - v), -stroke * d / beta
    return {"angle": th, "inertia": arm_inertia * dpsi**2 + cam_inertia,
            "torque": -stiffness * psi * dpsi, "damping": bearing * dpsi**2}


def fourbar_table(setup: Setup, n: int = 256, branch: int = 1) -> dict[str, np.ndarray]:
    """The paper's four-bar as a table over the linkage angle: ``J = J_l r^2``, ``c =
    c_l r^2``, no process torque."""
    th = mech.grid(n)
    r = lk.transmission_ratio(th, setup.linkage, branch)
    return {"angle": th, "inertia": setup.load.inertia * r * r, "torque": np.zeros(n),
            "damping": setup.load.damping * r * r}


def write_table(path, table: dict[str, np.ndarray]) -> None:
    """Write a table as the CSV a machine file names (header ``angle,inertia,torque,
    damping``; rad, kg m^2, N m, N m s/rad)."""
    cols = np.column_stack([table[k] for k in ("angle", "inertia", "torque", "damping")])
    np.savetxt(path, cols, delimiter=",", header="angle,inertia,torque,damping", comments="",
               fmt="%.12g")
