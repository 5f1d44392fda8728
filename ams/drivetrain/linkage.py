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

from ..core import backend as bk
from ..core.checks import ArgumentTypeError, check_finite
from ..core.params import Linkage

__all__ = ["Kinematics", "check_crank_rocker", "joint_positions", "kinematics",
           "rocker_angle", "transmission_angle", "transmission_ratio",
           "transmission_ratio_slope"]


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


def check_crank_rocker(linkage: Linkage) -> None:
    """Raise ``ValueError`` (naming the lengths) unless the linkage is a Grashof
    crank-rocker whose crank is the shortest link (Sec. 2.3).

    Grashof: ``s + l < p + q`` (strict; equality is a change-point linkage that
    folds flat). The crank must be the shortest link so that it turns fully while
    the rocker oscillates. Lengths in m.
    """
    if not isinstance(linkage, Linkage):
        raise ArgumentTypeError(f"linkage must be a params.Linkage, got {linkage!r}")
    a, b, c, d = (linkage.crank_length, linkage.coupler_length,
                  linkage.rocker_length, linkage.ground_length)
    names = (f"crank {a} m, coupler {b} m, rocker {c} m, ground {d} m")
    check_finite(f"link lengths ({names})", (a, b, c, d))
    lengths = sorted((a, b, c, d))
    if min(lengths) <= 0:
        raise ValueError(f"link lengths must be positive: {names}")
    s, p, q, ll = lengths
    if ll >= s + p + q:
        raise ValueError(f"linkage cannot assemble (longest link >= sum of others): {names}")
    if s + ll >= p + q:
        raise ValueError(
            f"not a Grashof linkage (s + l = {s + ll:g} m >= p + q = {p + q:g} m), "
            f"no link turns fully: {names}"
        )
    if a != s:
        raise ValueError(
            f"Grashof, but the crank is not the shortest link, so this is not a "
            f"crank-rocker: {names}"
        )


def _check_branch(branch: int) -> int:
    if isinstance(branch, bool) or branch not in (1, -1):
        raise ValueError(f"branch must be +1 or -1, got {branch!r}")
    return branch


def _as_angle(theta: Any) -> Any:
    return theta if bk.is_symbolic(theta) else check_finite("theta (rad)", theta)


def _acos(x: Any) -> Any:
    return bk.atan2(bk.sqrt(1 - x * x), x)


def rocker_angle(theta: Any, linkage: Linkage, branch: int = 1) -> Any:
    """Rocker angle psi (rad) at crank angle theta (rad), by loop closure (Sec. 3.1).

    With ``D = O4 - A = (d - a cos theta, -a sin theta)``, ``|D + c e^{i psi}| = b``
    gives ``Dx cos psi + Dy sin psi = K = (b^2 - c^2 - |D|^2) / (2c)`` so
    ``psi = atan2(Dy, Dx) + branch * acos(K / |D|)``. Raises ``ValueError`` (see
    :func:`check_crank_rocker`) for lengths that do not form a crank-rocker.
    """
    _check_branch(branch)
    check_crank_rocker(linkage)
    theta = _as_angle(theta)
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
    """
    psi = rocker_angle(theta, linkage, branch)  # checks the arguments
    theta = _as_angle(theta)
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
    return kinematics(theta, linkage, branch).ratio


def transmission_ratio_slope(theta: Any, linkage: Linkage, branch: int = 1) -> Any:
    """Derivative of the transmission ratio ``dr/dtheta`` (1/rad) at theta (rad), Sec. 3.1."""
    return kinematics(theta, linkage, branch).ratio_slope


def transmission_angle(theta: Any, linkage: Linkage, branch: int = 1) -> Any:
    """Transmission angle ``mu = psi - theta3`` (rad): the angle between coupler and
    rocker; the linkage locks (r undefined) where ``sin mu = 0`` (Sec. 2.3)."""
    k = kinematics(theta, linkage, branch)
    return k.psi - k.theta3


def joint_positions(theta: Any, linkage: Linkage, branch: int = 1) -> dict[str, Any]:
    """Joint coordinates in m for drawing: O2 (crank pivot), A (crank pin),
    B (rocker pin), O4 (rocker pivot), each an ``(x, y)`` pair (Figure 4)."""
    psi = rocker_angle(theta, linkage, branch)  # checks the arguments
    theta = _as_angle(theta)
    a, c, d = linkage.crank_length, linkage.rocker_length, linkage.ground_length
    return {
        "O2": (0 * theta, 0 * theta),
        "A": (a * bk.cos(theta), a * bk.sin(theta)),
        "B": (d + c * bk.cos(psi), c * bk.sin(psi)),
        "O4": (0 * theta + d, 0 * theta),
    }
