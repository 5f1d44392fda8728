"""The sinusoidal unit (Sec. 2.1, Eq. 1-3); its spring kind is
:class:`ams.springs.kinds.SineSpring`.

Every torque here is the torque the spring exerts on its shaft, in N m, as a
function of the shaft angle theta in rad. The potential energy U(theta), in J,
satisfies ``T = -dU/dtheta`` and is zero at the unit's stable equilibria.

Phase convention: a unit of order n with phase phi gives
``T = A sin(n (theta + phi))`` (phase in mechanical radians, as in Eq. 4 and
Eq. 13). The paper's Eq. 1 prints ``A sin(n theta + phi)``; the two differ only
by the factor n on the phase, and :func:`electrical_phase` converts. In Fourier
coefficients the unit is ``a sin(n theta) + b cos(n theta)`` with
``(a, b) = A (cos n phi, sin n phi)``.

The formulas are written once, on numpy arrays and CasADi symbols alike (via
:mod:`ams.core.backend`), and do not check their arguments: the spring kinds check
theirs when they are built, and call these with checked numbers.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..core import backend as bk
from ..core.checks import MAX_ORDER, check_finite, check_integer


def check_amplitude(value: Any, name: str = "amplitude") -> Any:
    """Raise ``ValueError`` if a numeric amplitude (N m) is negative, not finite or an
    empty array (``TypeError`` if it is not a number); return it (a float, an array or
    a CasADi symbol, which is not checked)."""
    if bk.is_symbolic(value):
        return value
    arr = check_finite(f"{name} (N m)", value, non_negative=True)
    if arr.size == 0:
        raise ValueError(f"{name} (N m) must not be empty")
    return arr if arr.ndim else float(arr)


def design_of(kind: Any, p: Any) -> Any:
    """``p`` (the kind's design: phases in radians, amplitudes in N m), refused
    (``ValueError``) unless it has the ``kind.n_design`` entries the kind reads along
    its first axis (a stack of designs, one per column, passes): a shorter design would
    fail deep inside, a longer one be cut silently. Works on numbers and on CasADi
    symbols alike."""
    shape = getattr(p, "shape", None)
    if shape is not None and len(shape) >= 1:
        size = int(shape[0])
    else:
        size = len(p) if isinstance(p, list | tuple) else 1
    if size != kind.n_design:
        raise ValueError(f"design p of the {kind.name} spring must have {kind.n_design} "
                         f"entries, got {size}: {p!r}")
    return p


def check_order(order: Any, name: str = "order") -> int:
    """Return ``order`` (dimensionless) as a positive int (at most ``MAX_ORDER``);
    raise ``ValueError`` otherwise (``TypeError`` for a non-number)."""
    return check_integer(name, order, 1, MAX_ORDER)


def electrical_phase(phase: Any, order: int) -> Any:
    """Convert a mechanical phase phi (rad) of ``sin(n(theta+phi))`` to the
    electrical phase n*phi of the paper's printed Eq. 1, ``sin(n theta + phi_e)``."""
    return order * phase


def sine_unit_torque(theta: Any, amplitude: Any, order: int, phase: Any = 0.0) -> Any:
    """Torque of one sinusoidal unit, ``A sin(n (theta + phi))`` in N m (Eq. 1).

    theta, phase in rad; amplitude A >= 0 in N m; order n a positive integer.
    The unstable equilibria sit where ``n(theta+phi) = 2 pi k`` and the stable ones
    half a period further (Fig. 1).
    """
    return amplitude * bk.sin(order * (theta + phase))


def sine_unit_energy(theta: Any, amplitude: Any, order: int, phase: Any = 0.0) -> Any:
    """Potential energy of one unit in J, zero at its stable equilibria (Eq. 1).

    ``U = (A/n) (1 + cos(n (theta + phi)))``, so ``-dU/dtheta`` is the unit's torque;
    U runs from 0 (stable) to ``2A/n`` (unstable).
    """
    return amplitude / order * (1 + bk.cos(order * (theta + phase)))


def coefficient_torque(theta: Any, a: Any, b: Any, order: int, plus: Any = None) -> Any:
    """The unit in Fourier coefficients (N m): ``a sin(n theta) + b cos(n theta)``, added
    term by term to ``plus`` if given (the running sum of a series)."""
    sine = a * bk.sin(order * theta)
    return (sine if plus is None else plus + sine) + b * bk.cos(order * theta)


def coefficient_energy(theta: Any, a: Any, b: Any, order: int) -> Any:
    """Energy in J of :func:`coefficient_torque`, zero at the stable equilibria:
    ``(sqrt(a^2 + b^2) + a cos(n theta) - b sin(n theta)) / n``."""
    return (bk.sqrt(a * a + b * b) + a * bk.cos(order * theta) - b * bk.sin(order * theta)) / order


def energy_barrier(amplitude: Any, order: int) -> Any:
    """Work in J to move a unit from a stable to an unstable equilibrium: ``2A/n``.

    This is the energy the magnets of the unit exchange over one stroke (Sec. 3.1,
    Sec. 5.3).
    """
    return 2 * amplitude / order


def sum_of_sines(a: Any, theta_a: Any, b: Any, theta_b: Any) -> tuple[Any, Any]:
    """Amplitude c and phase phi with ``a sin(x+theta_a) + b sin(x+theta_b) = c sin(x+phi)``.

    Eq. 3: ``c^2 = a^2 + b^2 + 2ab cos(theta_a - theta_b)`` and
    ``tan phi = (a sin theta_a + b sin theta_b)/(a cos theta_a + b cos theta_b)``;
    the quadrant of phi comes from ``atan2``. Amplitudes in any unit, angles in rad.
    """
    c = bk.sqrt(a**2 + b**2 + 2 * a * b * bk.cos(theta_a - theta_b))
    phi = bk.atan2(
        a * bk.sin(theta_a) + b * bk.sin(theta_b), a * bk.cos(theta_a) + b * bk.cos(theta_b)
    )
    return c, phi


def spread_phases(count: int, order: int) -> np.ndarray:
    """``count`` phases (rad) spread evenly over one whole period ``2 pi / order`` of
    a unit of that order (with A >= 0 the phase repeats only every period), centred
    on 0: ``-pi/n + (i + 1/2) 2 pi / (n count)``."""
    count = check_integer("count", count, 1, 10**6)
    period = 2 * np.pi / check_order(order)
    return -period / 2 + (np.arange(count) + 0.5) * period / count


def phase_box(order: int) -> float:
    """Half-width (rad) of the box that keeps a unit phase of that order: two whole
    periods ``2 (2 pi / n)``. The starts lie in the middle period, so a start must
    drift by more than one and a half periods to meet an edge, and none can wander
    off over many periods."""
    return 4 * np.pi / check_order(order)
