"""The prototype spring (Sec. 4.2, Eq. 13): two adaptive units of pole-pair number 2
with a parasitic, phase-locked 4th order, and its spring kind, :class:`PrototypeSpring`.

``T = sum_j A_j [sin(j Npp (theta+phi1)) + sin(j Npp (theta+phi2))]`` with
``A = (8.8, 1.8)`` N m for the 2nd and the 4th order (Npp = 2); the 4th order comes
from magnets sunk in the back iron and cannot be steered away. Units and phases as in
:mod:`ams.springs.sine`; numpy or CasADi, unchecked except where noted.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..core.angles import wrap
from ..core.checks import check_number
from ..core.params import Setup
from .adaptive import (
    adaptive_amplitude_phase,
    adaptive_phases,
    adaptive_signed_amplitude,
    adaptive_spring_torque,
    pair_coefficients,
    two_unit_starts,
)
from .inertia import table1_inertia
from .series import FourierSeriesSpring
from .sine import design_of, phase_box, sine_unit_energy

#: Amplitudes of the prototype's 2nd- and 4th-order terms, N m (Eq. 13).
PROTOTYPE_AMPLITUDES = (8.8, 1.8)
#: Pole-pair number of each prototype unit (Sec. 4.2).
PROTOTYPE_NPP = 2


def prototype_torque(theta: Any, phi1: Any, phi2: Any,
                     amplitudes: tuple = PROTOTYPE_AMPLITUDES, npp: int = PROTOTYPE_NPP) -> Any:
    """Torque in N m of the prototype spring with unit phases phi1, phi2 (rad), Eq. 13;
    ``amplitudes`` (N m) of the orders ``Npp, 2 Npp, ...`` of each unit."""
    total = 0
    for j, a in enumerate(amplitudes, start=1):
        total = total + adaptive_spring_torque(theta, a, j * npp, phi1, phi2)
    return total


def prototype_energy(theta: Any, phi1: Any, phi2: Any,
                     amplitudes: tuple = PROTOTYPE_AMPLITUDES, npp: int = PROTOTYPE_NPP) -> Any:
    """Potential energy in J of :func:`prototype_torque` (same arguments), the sum over
    both orders and both units, each zero at its stable equilibria."""
    total = 0 * theta
    for j, a in enumerate(amplitudes, start=1):
        n = j * npp
        total = total + sine_unit_energy(theta, a, n, phi1) + sine_unit_energy(theta, a, n, phi2)
    return total


def prototype_harmonics(phi1: float, phi2: float, amplitudes: tuple = PROTOTYPE_AMPLITUDES,
                        npp: int = PROTOTYPE_NPP) -> tuple[FourierSeriesSpring, np.ndarray]:
    """The prototype at (phi1, phi2) as a polar Fourier series of orders Npp and 2 Npp:
    the spring kind and its design ``(c_1, psi_1, c_2, psi_2)`` (N m, rad). Each order's
    resultant follows Eq. 4 with that order."""
    orders, design = [], []
    for j, a in enumerate(amplitudes, start=1):
        c, psi = adaptive_amplitude_phase(a, j * npp, phi1, phi2)
        orders.append(j * npp)
        design += [float(c), float(psi)]
    return FourierSeriesSpring(tuple(orders), polar=True), np.array(design)


def prototype_reachable(difference: Any, amplitudes: tuple = PROTOTYPE_AMPLITUDES,
                        npp: int = PROTOTYPE_NPP) -> dict[str, np.ndarray]:
    """Reachable set of the prototype over the phase difference d = phi2 - phi1 (rad).

    Returns arrays (N m) of the main-order amplitude ``2 A_1 |cos(Npp d/2)|``, the
    parasitic amplitude ``2 A_2 |cos(Npp d)|`` that comes with it, and the peak
    torque over a revolution (sampled on 721 angles). Only the main order can be
    steered: the 4th order is phase locked to it.
    """
    d = np.atleast_1d(np.asarray(difference, dtype=float))
    theta = np.linspace(0, 2 * np.pi, 721)
    torque = prototype_torque(theta[None, :], 0.0, d[:, None], amplitudes, npp)
    return {
        "difference": d,
        "main": np.abs(adaptive_signed_amplitude(amplitudes[0], npp, 0.0, d)),
        "parasitic": np.abs(adaptive_signed_amplitude(amplitudes[1], 2 * npp, 0.0, d)),
        "peak": np.max(np.abs(torque), axis=1),
    }


def prototype_phases(resultant: float, phase: float, amplitudes: tuple = PROTOTYPE_AMPLITUDES,
                     npp: int = PROTOTYPE_NPP) -> tuple[float, float]:
    """Unit phases (rad) that give the prototype a main-order resultant ``c`` (N m)
    at phase psi (rad); the parasitic 4th order then follows (see
    :func:`prototype_harmonics`). Raises ``ValueError`` if ``c > 2 A_1`` (the inputs
    are checked as in :func:`~ams.springs.adaptive.adaptive_phases`)."""
    return adaptive_phases(resultant, phase, amplitudes[0], npp)


@dataclass(frozen=True)
class PrototypeSpring:
    """The prototype of Eq. 13 (2nd and locked 4th order); ``p = (phi1, phi2)`` in rad;
    rotor inertia ``rotor_inertia`` in kg m^2 (None: Table 1's 5.18e-5)."""

    rotor_inertia: float | None = None
    name = "prototype"
    n_design = 2

    def __post_init__(self) -> None:
        if self.rotor_inertia is not None:
            check_number("rotor_inertia (kg m^2)", self.rotor_inertia, allow_zero=True,
                         at_most=1.0)

    @property
    def structure(self) -> PrototypeSpring:
        """The kind whose NLP solves this one: itself."""
        return self

    @property
    def main_order(self) -> int:
        """Npp = 2."""
        return PROTOTYPE_NPP

    @property
    def orders(self) -> tuple[int, int]:
        """The orders of the torque, (2, 4)."""
        return PROTOTYPE_NPP, 2 * PROTOTYPE_NPP

    def coefficients(self, p: Any) -> np.ndarray:
        """Fourier coefficients ``(a_2, b_2, a_4, b_4)`` (N m) of the torque at p."""
        p = design_of(self, p)
        out: list = []
        for n, a in zip(self.orders, PROTOTYPE_AMPLITUDES, strict=True):
            out += pair_coefficients(a, n, p[0], p[1])
        return np.array(out)

    def torque(self, theta: Any, p: Any) -> Any:
        """Torque in N m, Eq. 13."""
        p = design_of(self, p)
        return prototype_torque(theta, p[0], p[1])

    def energy(self, theta: Any, p: Any) -> Any:
        """Potential energy in J, the sum over both orders and both units."""
        p = design_of(self, p)
        return prototype_energy(theta, p[0], p[1])

    def inertia(self, p: Any, setup: Setup | None = None) -> float:
        """Rotor inertia in kg m^2 (``rotor_inertia`` or Table 1)."""
        return table1_inertia(self.rotor_inertia, setup)

    def design_bounds(self, amplitude_max: float) -> tuple[np.ndarray, np.ndarray]:
        """Unit phases within two periods of 0 (rad, :func:`~ams.springs.sine.phase_box`)."""
        box = phase_box(self.main_order)
        return np.full(2, -box), np.full(2, box)

    def start_designs(self, count: int, amplitude_max: float) -> list[np.ndarray]:
        """Units an eighth of a period apart around ``count`` phases spread over the
        period."""
        return two_unit_starts(count, PROTOTYPE_NPP)

    def resultant(self, p: Any) -> tuple[float, float]:
        """Main-order (Npp = 2) resultant of Eq. 4 with ``A = 8.8`` N m."""
        p = design_of(self, p)
        n = PROTOTYPE_NPP
        a, ph = adaptive_amplitude_phase(PROTOTYPE_AMPLITUDES[0], n, float(p[0]), float(p[1]))
        return float(a), wrap(float(ph), 2 * np.pi / n)
