"""Four-bar crank-rocker kinematics by loop closure (Sec. 2.3, 3.1, Table 1).

Frame: the crank pivot O2 is the origin, the rocker pivot O4 sits at
``(d, 0)`` on the positive x axis (d = ground length). Angles are measured
counter-clockwise from the ground line O2->O4, in rad:

* ``theta`` -- crank angle (the paper's linkage input angle ``theta_linkage``),
* ``theta3`` -- coupler angle (direction of crank pin A -> rocker pin B),
* ``psi`` -- rocker angle (direction O4 -> B, the paper's ``theta_rocker``).

Loop closure: ``a e^{i theta} + b e^{i theta3} = d + c e^{i psi}`` with crank
a, coupler b, rocker c. Two explicit choices (see the book, drivetrain chapter):

* ``branch`` (+1 or -1): which of the two assemblies (mirror images about the
  line A-O4) is used. +1 puts the rocker pin B on the counter-clockwise side
  of the line from A to O4, ``psi = beta + acos(K/R)``; -1 the other one.
* the direction of rotation is not a kinematic choice but a drivetrain one
  (``theta_linkage = theta_init + direction * theta_motor``), see
  :mod:`ams.drivetrain.model`.

Every function works on numpy arrays and on CasADi symbols (via ``ams.core.backend``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..core import backend as bk
from ..core.checks import check_choice, check_finite, check_instance
from ..core.params import Linkage


@dataclass(frozen=True)
class Kinematics:
    """Loop-closure solution at one crank angle (arrays or CasADi symbols).

    psi: rocker angle (rad); theta3: coupler angle (rad); ratio: r = dpsi/dtheta (-);
    ratio_slope: dr/dtheta (1/rad).
    """

    psi: Any
    theta3: Any
    ratio: Any
    ratio_slope: Any


def _floats(theta: Any) -> Any:
    """A numeric angle as a float array (a CasADi symbol as it is)."""
    return theta if bk.is_symbolic(theta) else np.asarray(theta, dtype=float)


def _acos(x: Any) -> Any:
    return bk.atan2(bk.sqrt(1 - x * x), x)


def rocker_angle(theta: Any, linkage: Linkage, branch: int = 1) -> Any:
    """Rocker angle psi (rad) at crank angle theta (rad), by loop closure (Sec. 3.1).

    With ``D = O4 - A = (d - a cos theta, -a sin theta)``, ``|D + c e^{i psi}| = b``
    gives ``Dx cos psi + Dy sin psi = K = (b^2 - c^2 - |D|^2) / (2c)`` so
    ``psi = atan2(Dy, Dx) + branch * acos(K / |D|)`` (a :class:`~ams.core.params.Linkage`
    is a crank-rocker, checked when it is built).
    """
    theta = _floats(theta)
    a, b, c, d = (linkage.crank_length, linkage.coupler_length,
                  linkage.rocker_length, linkage.ground_length)
    dx = d - a * bk.cos(theta)
    dy = -a * bk.sin(theta)
    r2 = dx * dx + dy * dy
    k = (b * b - c * c - r2) / (2 * c)
    return bk.atan2(dy, dx) + branch * _acos(k / bk.sqrt(r2))


def kinematics(theta: Any, linkage: Linkage, branch: int = 1) -> Kinematics:
    """Position, velocity and acceleration kinematics of the crank-rocker (Sec. 3.1).

    theta in rad. Differentiating the loop closure once and twice with respect to
    theta (dtheta/dtheta = 1):

    * ``q = dtheta3/dtheta = a sin(theta - psi) / (b sin(psi - theta3))``,
    * ``r = dpsi/dtheta = a sin(theta - theta3) / (c sin(psi - theta3))``,
    * ``dr/dtheta = (a cos(theta - theta3) + b q^2 - c r^2 cos(psi - theta3))
      / (c sin(psi - theta3))``.

    r is the transmission ratio (rocker speed / crank speed) of the reduced model.
    The one function of the module a user calls (the face :mod:`ams.drivetrain`): it
    checks its arguments; the others take checked ones.
    """
    check_instance("linkage", linkage, Linkage)
    check_choice("branch", branch, (1, -1))
    if not bk.is_symbolic(theta):
        check_finite("theta (rad)", theta)
    return loop_closure(theta, linkage, branch)


def loop_closure(theta: Any, linkage: Linkage, branch: int = 1) -> Kinematics:
    """:func:`~ams.drivetrain.kinematics` (theta in rad, Sec. 3.1) without the argument checks,
    for the
    package's models (their arguments are checked where they enter)."""
    psi = rocker_angle(theta, linkage, branch)
    theta = _floats(theta)
    a, b, c = linkage.crank_length, linkage.coupler_length, linkage.rocker_length
    d = linkage.ground_length
    bx = d + c * bk.cos(psi) - a * bk.cos(theta)
    by = c * bk.sin(psi) - a * bk.sin(theta)
    theta3 = bk.atan2(by, bx)
    s_tr = bk.sin(psi - theta3)
    q = a * bk.sin(theta - psi) / (b * s_tr)
    r = a * bk.sin(theta - theta3) / (c * s_tr)
    dr = (a * bk.cos(theta - theta3) + b * q * q - c * r * r * bk.cos(psi - theta3)) / (c * s_tr)
    return Kinematics(psi=psi, theta3=theta3, ratio=r, ratio_slope=dr)


def transmission_ratio(theta: Any, linkage: Linkage, branch: int = 1) -> Any:
    """Transmission ratio ``r = dpsi/dtheta`` (-) at crank angle theta (rad), Sec. 3.1."""
    return loop_closure(theta, linkage, branch).ratio


def transmission_ratio_slope(theta: Any, linkage: Linkage, branch: int = 1) -> Any:
    """Derivative of the transmission ratio ``dr/dtheta`` (1/rad) at theta (rad), Sec. 3.1."""
    return loop_closure(theta, linkage, branch).ratio_slope


def transmission_angle(theta: Any, linkage: Linkage, branch: int = 1) -> Any:
    """Transmission angle ``mu = psi - theta3`` (rad): the angle between coupler and
    rocker; the linkage locks (r undefined) where ``sin mu = 0`` (Sec. 2.3)."""
    k = loop_closure(theta, linkage, branch)
    return k.psi - k.theta3


def joint_positions(theta: Any, linkage: Linkage, branch: int = 1) -> dict[str, Any]:
    """Joint coordinates in m for drawing: O2 (crank pivot), A (crank pin),
    B (rocker pin), O4 (rocker pivot), each an ``(x, y)`` pair (Figure 4)."""
    psi = rocker_angle(theta, linkage, branch)
    theta = _floats(theta)
    a, c, d = linkage.crank_length, linkage.rocker_length, linkage.ground_length
    return {
        "O2": (0 * theta, 0 * theta),
        "A": (a * bk.cos(theta), a * bk.sin(theta)),
        "B": (d + c * bk.cos(psi), c * bk.sin(psi)),
        "O4": (0 * theta + d, 0 * theta),
    }
