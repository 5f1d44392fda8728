"""The adaptive spring (Sec. 2.2, Eq. 4): two equal sinusoidal units in series whose
phases are set, and its spring kind, :class:`AdaptiveSpring`.

Units as in :mod:`ams.springs.sine` (N m, J, rad, mechanical phases); numpy or CasADi,
unchecked except where noted.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..core import backend as bk
from ..core.angles import wrap
from ..core.checks import check_number
from ..core.limits import MAX_AMPLITUDE
from ..core.params import Setup
from .inertia import table1_inertia
from .sine import (
    check_order,
    design_of,
    phase_box,
    sine_unit_energy,
    sine_unit_torque,
    spread_phases,
)


def adaptive_spring_torque(theta: Any, amplitude: Any, npp: int, phi1: Any, phi2: Any) -> Any:
    """Torque in N m of two equal units with phases phi1, phi2 (rad), Eq. 4 (sum form).

    ``T = A sin(Npp (theta + phi1)) + A sin(Npp (theta + phi2))``.
    """
    return sine_unit_torque(theta, amplitude, npp, phi1) + sine_unit_torque(
        theta, amplitude, npp, phi2)


def adaptive_spring_energy(theta: Any, amplitude: Any, npp: int, phi1: Any, phi2: Any) -> Any:
    """Potential energy in J of the two units, the sum of the units' (Eq. 1)."""
    return sine_unit_energy(theta, amplitude, npp, phi1) + sine_unit_energy(
        theta, amplitude, npp, phi2)


def pair_coefficients(amplitude: Any, npp: int, phi1: Any, phi2: Any) -> list:
    """Fourier coefficients ``[a, b]`` (N m) of the two units' torque,
    ``A (cos n phi1 + cos n phi2, sin n phi1 + sin n phi2)``."""
    return [amplitude * (np.cos(npp * phi1) + np.cos(npp * phi2)),
            amplitude * (np.sin(npp * phi1) + np.sin(npp * phi2))]


def adaptive_signed_amplitude(amplitude: Any, npp: int, phi1: Any, phi2: Any) -> Any:
    """Signed resultant amplitude ``2A cos(Npp (phi2 - phi1)/2)`` in N m (Eq. 4).

    With it, ``T = c_s sin(Npp (theta + (phi1+phi2)/2))`` holds for *all* phases;
    it is smooth in the phases, which suits the optimiser.
    """
    return 2 * amplitude * bk.cos(npp * (phi2 - phi1) / 2)


def adaptive_amplitude_phase(amplitude: Any, npp: int, phi1: Any, phi2: Any) -> tuple[Any, Any]:
    """Resultant amplitude c >= 0 (N m) and phase psi (rad) of the adaptive spring (Eq. 4).

    ``c = sqrt(2 A^2 (1 + cos(Npp (phi2 - phi1))))``, as in the paper, with the factor
    Npp on the phase difference (without it the paper's own minimal setting
    ``phi = (0, pi/2)``, Npp = 2, would not cancel). The paper's phase
    ``(phi1+phi2)/2`` holds while ``cos(Npp (phi2-phi1)/2) >= 0``; otherwise the
    resultant is flipped, which this function folds into ``psi`` (adding pi/Npp),
    so that ``T = c sin(Npp (theta + psi))`` always.
    """
    signed = adaptive_signed_amplitude(amplitude, npp, phi1, phi2)
    c = bk.sqrt(2 * amplitude**2 * (1 + bk.cos(npp * (phi2 - phi1))))
    psi = (phi1 + phi2) / 2 + bk.where(signed < 0, np.pi / npp, 0.0)
    if not bk.is_symbolic(psi) and np.ndim(psi) == 0:
        psi = float(psi)
    return c, psi


def adaptive_phases(
    resultant: float, phase: float, amplitude: float, npp: int
) -> tuple[float, float]:
    """Inverse of Eq. 4: unit phases (phi1, phi2) in rad for a wanted resultant.

    Given the wanted amplitude ``resultant`` (N m, ``0 <= c <= 2A``) and phase psi
    (rad) of ``c sin(Npp (theta + psi))``, return ``phi1 = psi - d/2``,
    ``phi2 = psi + d/2`` with ``d = (2/Npp) arccos(c / 2A)`` in ``[0, pi/Npp]``.
    Raises ``ValueError`` if ``c > 2A`` (unreachable) or an input is invalid.
    """
    check_number("amplitude (N m)", amplitude, allow_zero=True)
    check_number("resultant (N m)", resultant, allow_zero=True)
    n = check_order(npp, "npp")
    check_number("phase (rad)", phase, positive=False)
    if resultant > 2 * amplitude * (1 + 1e-12):
        raise ValueError(
            f"resultant amplitude {resultant} N m is unreachable: two units of "
            f"amplitude {amplitude} N m reach at most {2 * amplitude} N m"
        )
    ratio = min(resultant / (2 * amplitude), 1.0) if amplitude > 0 else 1.0
    d = 2 / n * math.acos(ratio)
    return phase - d / 2, phase + d / 2


def two_unit_starts(count: int, order: int) -> list[np.ndarray]:
    """Unit phases an eighth of a period apart, centred on ``count`` phases spread
    over the whole period (rad)."""
    half = np.pi / (4 * order)
    return [np.array([ph - half / 2, ph + half / 2]) for ph in spread_phases(count, order)]


@dataclass(frozen=True)
class AdaptiveSpring:
    """Two units of amplitude ``unit_amplitude`` (N m) and order ``order`` in series
    (Eq. 4); ``p = (phi1, phi2)`` in rad; rotor inertia ``inertia`` in kg m^2 (None:
    Table 1's prototype value)."""

    order: int = 2
    unit_amplitude: float = 10.0
    rotor_inertia: float | None = None
    name = "adaptive"
    n_design = 2

    def __post_init__(self) -> None:
        check_order(self.order)
        check_number("unit_amplitude (N m)", self.unit_amplitude, allow_zero=True,
                     at_most=MAX_AMPLITUDE)
        if self.rotor_inertia is not None:
            check_number("rotor_inertia (kg m^2)", self.rotor_inertia, allow_zero=True,
                         at_most=1.0)

    @property
    def structure(self) -> AdaptiveSpring:
        """The kind whose NLP solves this one: itself."""
        return self

    @property
    def main_order(self) -> int:
        """Npp, the order of both units."""
        return self.order

    def coefficients(self, p: Any) -> np.ndarray:
        """Fourier coefficients ``(a, b)`` (N m) of the torque at the design p."""
        p = design_of(self, p)
        return np.array(pair_coefficients(self.unit_amplitude, self.order, p[0], p[1]))

    def torque(self, theta: Any, p: Any) -> Any:
        """Torque in N m, ``A sin(Npp (theta + phi1)) + A sin(Npp (theta + phi2))``."""
        p = design_of(self, p)
        return adaptive_spring_torque(theta, self.unit_amplitude, self.order, p[0], p[1])

    def energy(self, theta: Any, p: Any) -> Any:
        """Potential energy in J, the sum of the two units' (Eq. 1)."""
        p = design_of(self, p)
        return adaptive_spring_energy(theta, self.unit_amplitude, self.order, p[0], p[1])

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
        return two_unit_starts(count, self.order)

    def resultant(self, p: Any) -> tuple[float, float]:
        """Eq. 4: (c in N m, psi in rad wrapped to one period)."""
        p = design_of(self, p)
        a, ph = adaptive_amplitude_phase(self.unit_amplitude, self.order, float(p[0]),
                                         float(p[1]))
        return float(a), wrap(float(ph), 2 * np.pi / self.order)
