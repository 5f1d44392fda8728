"""A spring of several sinusoidal units (Sec. 2.1), the shape a Fourier decomposition
(:mod:`ams.springs.fourier`) or a convex sizing returns: :class:`FourierSeriesSpring`."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..core.angles import wrap
from ..core.checks import check_bool, check_finite, check_number
from ..core.params import Setup
from .inertia import table1_inertia
from .sine import (
    check_order,
    coefficient_energy,
    coefficient_torque,
    phase_box,
    sine_unit_energy,
    sine_unit_torque,
    spread_phases,
)


@dataclass(frozen=True)
class FourierSeriesSpring:
    """A spring of several orders, ``T = sum_j a_j sin(n_j theta) + b_j cos(n_j theta)``;
    ``p = (a_1, b_1, a_2, b_2, ...)`` in N m for ``orders = (n_1, n_2, ...)``, or with
    ``polar=True`` the units ``A_j sin(n_j (theta + phi_j))`` with ``p = (A_1, phi_1,
    A_2, phi_2, ...)`` (N m, rad). Rotor inertia ``rotor_inertia`` in kg m^2 (None:
    Table 1's prototype value). The first order is the main one."""

    orders: tuple[int, ...] = (2,)
    rotor_inertia: float | None = None
    polar: bool = False
    name = "fourier"

    def __post_init__(self) -> None:
        if not isinstance(self.orders, tuple) or not self.orders:
            raise ValueError(f"orders must be a non-empty tuple of positive integers, "
                             f"got {self.orders!r}")
        for n in self.orders:
            check_order(n, "orders")
        check_finite("orders", self.orders)
        if len(set(self.orders)) != len(self.orders):
            raise ValueError(f"orders must be distinct, got {self.orders!r}")
        if self.rotor_inertia is not None:
            check_number("rotor_inertia (kg m^2)", self.rotor_inertia, allow_zero=True,
                         at_most=1.0)
        check_bool("polar", self.polar)

    @property
    def n_design(self) -> int:
        """Two numbers per order."""
        return 2 * len(self.orders)

    @property
    def structure(self) -> FourierSeriesSpring:
        """The kind whose NLP solves this one: itself."""
        return self

    @property
    def main_order(self) -> int:
        """The first order."""
        return self.orders[0]

    def coefficients(self, p: Any) -> np.ndarray:
        """Fourier coefficients ``(a_1, b_1, ...)`` (N m) of the torque at p."""
        p = np.asarray(p, dtype=float)
        if not self.polar:
            return p.copy()
        n, a, ph = np.asarray(self.orders), p[0::2], p[1::2]
        return np.ravel(np.column_stack([a * np.cos(n * ph), a * np.sin(n * ph)]))

    def torque(self, theta: Any, p: Any) -> Any:
        """Torque in N m at theta (rad)."""
        total = 0 * theta
        for j, n in enumerate(self.orders):
            a, b = p[2 * j], p[2 * j + 1]
            total = (total + sine_unit_torque(theta, a, n, b) if self.polar
                     else coefficient_torque(theta, a, b, n, plus=total))
        return total

    def energy(self, theta: Any, p: Any) -> Any:
        """Potential energy in J, each order's term zero at its stable equilibrium:
        ``sum_j (r_j + a_j cos(n_j theta) - b_j sin(n_j theta)) / n_j``,
        ``r_j = sqrt(a_j^2 + b_j^2)`` (``sum_j A_j/n_j (1 + cos(n_j (theta + phi_j)))``
        if polar)."""
        total = 0 * theta
        for j, n in enumerate(self.orders):
            a, b = p[2 * j], p[2 * j + 1]
            total = total + (sine_unit_energy(theta, a, n, b) if self.polar
                             else coefficient_energy(theta, a, b, n))
        return total

    def inertia(self, p: Any, setup: Setup | None = None) -> float:
        """Rotor inertia in kg m^2 (``rotor_inertia`` or Table 1)."""
        return table1_inertia(self.rotor_inertia, setup)

    def design_bounds(self, amplitude_max: float) -> tuple[np.ndarray, np.ndarray]:
        """Each coefficient in ``[-amplitude_max, amplitude_max]`` (N m); polar: each
        amplitude in ``[0, amplitude_max]``, each phase within two periods of 0."""
        if not self.polar:
            return np.full(self.n_design, -amplitude_max), np.full(self.n_design, amplitude_max)
        box = np.array([phase_box(n) for n in self.orders])
        lo = np.ravel(np.column_stack([np.zeros(len(box)), -box]))
        hi = np.ravel(np.column_stack([np.full(len(box), float(amplitude_max)), box]))
        return lo, hi

    def start_designs(self, count: int, amplitude_max: float) -> list[np.ndarray]:
        """The main order at ``amplitude_max / 4`` with ``count`` spread phases."""
        n = self.main_order
        out = []
        for ph in spread_phases(count, n):
            p = np.zeros(self.n_design)
            if self.polar:
                p[0], p[1] = amplitude_max / 4, ph
            else:
                p[0], p[1] = amplitude_max / 4 * np.cos(n * ph), amplitude_max / 4 * np.sin(n * ph)
            out.append(p)
        return out

    def resultant(self, p: Any) -> tuple[float, float]:
        """Main order: ``a sin(n theta) + b cos(n theta) = c sin(n (theta + psi))``."""
        n = self.main_order
        if self.polar:
            a, ph = float(p[0]), float(p[1])
            if a < 0:
                a, ph = -a, ph + np.pi / n
            return a, wrap(ph, 2 * np.pi / n)
        a, b = float(p[0]), float(p[1])
        return float(np.hypot(a, b)), wrap(float(np.arctan2(b, a)) / n, 2 * np.pi / n)
