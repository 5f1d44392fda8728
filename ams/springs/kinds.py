"""The springs that can sit on the crank axle, one small frozen class per kind.

Every kind answers the same questions about a design vector ``p`` (its meaning
depends on the kind):

* ``torque(theta, p)`` -- torque on the shaft in N m at shaft angle theta (rad),
  numpy or CasADi (Eq. 1, 4, 13);
* ``energy(theta, p)`` -- potential energy in J with ``torque = -d energy/d theta``,
  zero at each unit's stable equilibria;
* ``inertia(p, setup)`` -- spring-rotor inertia in kg m^2 (Eq. 6 or Table 1);
* ``n_design``, ``design_bounds(amplitude_max)``, ``start_designs(count,
  amplitude_max)`` -- the design vector, its box and the multistart's initial
  designs (Sec. 3.2.1);
* ``resultant(p)`` -- amplitude (N m, >= 0) and mechanical phase (rad, wrapped to
  one period ``2 pi / n``) of the main order, ``c sin(n (theta + psi))``;
* ``structure`` -- the kind whose NLP solves this one (no spring is the sine spring
  with its design fixed to zero, so both share one solver).

Kinds: :class:`NoSpring`, :class:`SineSpring` (Eq. 1), :class:`AdaptiveSpring`
(Eq. 4), :class:`PrototypeSpring` (Eq. 13) and :class:`FourierSeriesSpring` (any
set of orders, ``sum a_n sin(n theta) + b_n cos(n theta)``). SI units, angles in rad.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..core import backend as bk
from ..core.angles import wrap
from ..core.checks import check_choice, check_finite, check_instance, check_integer, check_number
from ..core.params import Setup, setup_or_default
from . import models as springs

__all__ = [
    "INERTIA_SMOOTHING",
    "KINDS",
    "KINDS_TUPLE",
    "AdaptiveSpring",
    "FourierSeriesSpring",
    "NoSpring",
    "PrototypeSpring",
    "SineSpring",
    "SpringKind",
    "from_dict",
    "phase_box",
    "spread_phases",
    "to_dict",
]

#: Smoothing amplitude (N m) of the Eq. 6 power law ``J ~ A^(5/3)`` near A = 0,
#: whose second derivative is infinite at 0. The change is below 3e-7 relative
#: for A >= 1 N m.
INERTIA_SMOOTHING = 1e-4


def _check_inertia(value: float | None) -> None:
    if value is not None:
        check_number("rotor_inertia (kg m^2)", value, allow_zero=True, at_most=1.0)


def _table1_inertia(value: float | None, setup: Setup | None) -> float:
    return value if value is not None else setup_or_default(setup).spring.prototype_rotor_inertia


def spread_phases(count: int, order: int) -> np.ndarray:
    """``count`` phases (rad) spread evenly over one whole period ``2 pi / order`` of
    a unit of that order (with A >= 0 the phase repeats only every period), centred
    on 0: ``-pi/n + (i + 1/2) 2 pi / (n count)``."""
    count = check_integer("count", count, 1, 10**6)
    springs.check_order(order)
    period = 2 * np.pi / order
    return -period / 2 + (np.arange(count) + 0.5) * period / count


def phase_box(order: int) -> float:
    """Half-width (rad) of the box that keeps a unit phase of that order: two whole
    periods ``2 (2 pi / n)``. The starts lie in the middle period, so a start must
    drift by more than one and a half periods to meet an edge, and none can wander
    off over many periods."""
    springs.check_order(order)
    return 4 * np.pi / order


def _two_unit_starts(count: int, order: int) -> list[np.ndarray]:
    """Unit phases an eighth of a period apart, centred on ``count`` phases spread
    over the whole period (rad)."""
    half = np.pi / (4 * order)
    return [np.array([ph - half / 2, ph + half / 2]) for ph in spread_phases(count, order)]


@dataclass(frozen=True)
class SineSpring:
    """One sinusoidal unit ``A sin(n (theta + phi))`` (Eq. 1, mechanical phase).

    By default the design is the coefficients ``p = (a, b)`` in N m of ``a sin(n theta)
    + b cos(n theta)``, so that ``A = hypot(a, b)`` and ``n phi = atan2(b, a)``
    (:meth:`design` and :meth:`resultant` convert): the optimiser sees no phase and no
    periodicity, and a start cannot wander over many periods. With ``polar=True`` the
    design is ``p = (A [N m], phi [rad])`` itself, for problems that box the amplitude
    (a cost against a fixed A). Rotor inertia from Eq. 6 under ``energy_reading``."""

    order: int = 2
    energy_reading: str = springs.DEFAULT_ENERGY_READING
    polar: bool = False
    name = "sine"
    n_design = 2

    def __post_init__(self) -> None:
        springs.check_order(self.order)
        check_choice("energy_reading", self.energy_reading,
                     tuple(springs.MAGNET_ENERGY_READINGS))
        check_choice("polar", self.polar, (True, False))

    @property
    def structure(self) -> SineSpring:
        """The kind whose NLP solves this one: itself."""
        return self

    @property
    def main_order(self) -> int:
        """Order n of the main harmonic."""
        return self.order

    def design(self, amplitude: float, phase: float) -> np.ndarray:
        """p of amplitude A (N m, >= 0) and mechanical phase phi (rad): ``(a, b)``, or
        ``(A, phi)`` if ``polar``."""
        check_number("amplitude (N m)", amplitude, allow_zero=True)
        check_number("phase (rad)", phase, positive=False)
        if self.polar:
            return np.array([float(amplitude), float(phase)])
        n = self.order
        return np.array([amplitude * np.cos(n * phase), amplitude * np.sin(n * phase)])

    def torque(self, theta: Any, p: Any) -> Any:
        """Torque in N m at theta (rad), Eq. 1: ``a sin(n theta) + b cos(n theta)`` (or
        ``A sin(n (theta + phi))`` if ``polar``)."""
        n = self.order
        if self.polar:
            return p[0] * bk.sin(n * (theta + p[1]))
        return p[0] * bk.sin(n * theta) + p[1] * bk.cos(n * theta)

    def energy(self, theta: Any, p: Any) -> Any:
        """Potential energy in J, ``(A/n)(1 + cos(n (theta + phi)))``, zero at the stable
        equilibria (``(A + a cos(n theta) - b sin(n theta)) / n`` in coefficients)."""
        n = self.order
        if self.polar:
            return p[0] / n * (1 + bk.cos(n * (theta + p[1])))
        amp = bk.sqrt(p[0] * p[0] + p[1] * p[1])
        return (amp + p[0] * bk.cos(n * theta) - p[1] * bk.sin(n * theta)) / n

    def inertia(self, p: Any, setup: Setup | None = None) -> Any:
        """Rotor inertia in kg m^2, Eq. 6: ``J(1 N m) A^(5/3)``, evaluated as
        ``J(1) ((A^2 + eps^2)^(5/6) - eps^(5/3))`` (eps = ``INERTIA_SMOOTHING``) so
        that the optimiser's Hessian stays finite at A = 0."""
        s = setup_or_default(setup)
        unit = float(springs.rotor_inertia(1.0, self.order, self.energy_reading, s.magnet))
        eps = INERTIA_SMOOTHING
        squared = p[0] ** 2 if self.polar else p[0] ** 2 + p[1] ** 2
        return unit * ((squared + eps**2) ** (5 / 6) - eps ** (5 / 3))

    def design_bounds(self, amplitude_max: float) -> tuple[np.ndarray, np.ndarray]:
        """Box of p: ``|a|, |b| <= amplitude_max / sqrt(2)`` (N m), so that ``A <=
        amplitude_max`` always (the disk of radius ``amplitude_max / sqrt(2)`` is
        reachable in every phase); polar: ``0 <= A <= amplitude_max``, the phase within
        two periods of 0 (:func:`phase_box`)."""
        if self.polar:
            box = phase_box(self.order)
            return np.array([0.0, -box]), np.array([amplitude_max, box])
        half = amplitude_max / np.sqrt(2)
        return np.array([-half, -half]), np.array([half, half])

    def start_designs(self, count: int, amplitude_max: float) -> list[np.ndarray]:
        """``count`` phases spread over the whole period ``2 pi / n`` at ``A0 =
        amplitude_max / 4`` (N m)."""
        return [self.design(amplitude_max / 4, ph) for ph in spread_phases(count, self.order)]

    def resultant(self, p: Any) -> tuple[float, float]:
        """(A in N m, phi in rad wrapped to ``[-pi/n, pi/n)``)."""
        n = self.order
        if self.polar:
            a, ph = float(p[0]), float(p[1])
            if a < 0:
                a, ph = -a, ph + np.pi / n
            return a, wrap(ph, 2 * np.pi / n)
        a, b = float(p[0]), float(p[1])
        return float(np.hypot(a, b)), wrap(float(np.arctan2(b, a)) / n, 2 * np.pi / n)


@dataclass(frozen=True)
class NoSpring:
    """No spring. Solved as the :class:`SineSpring` of ``order`` with ``p = 0``."""

    order: int = 2
    name = "none"
    n_design = 2

    def __post_init__(self) -> None:
        springs.check_order(self.order)

    @property
    def structure(self) -> SineSpring:
        """The sine spring whose NLP solves this one (design fixed to zero)."""
        return SineSpring(self.order)

    @property
    def main_order(self) -> int:
        """Order of the sine spring that stands in for it."""
        return self.order

    def torque(self, theta: Any, p: Any) -> Any:
        """Zero torque (N m)."""
        return 0 * theta

    def energy(self, theta: Any, p: Any) -> Any:
        """Zero energy (J)."""
        return 0 * theta

    def inertia(self, p: Any, setup: Setup | None = None) -> float:
        """No rotor: 0 kg m^2."""
        return 0.0

    def design_bounds(self, amplitude_max: float) -> tuple[np.ndarray, np.ndarray]:
        """p fixed to zero."""
        return np.zeros(2), np.zeros(2)

    def start_designs(self, count: int, amplitude_max: float) -> list[np.ndarray]:
        """One start, p = 0."""
        return [np.zeros(2)]

    def resultant(self, p: Any) -> tuple[float, float]:
        """(0 N m, 0 rad)."""
        return 0.0, 0.0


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
        springs.check_order(self.order)
        check_number("unit_amplitude (N m)", self.unit_amplitude, allow_zero=True)
        _check_inertia(self.rotor_inertia)

    @property
    def structure(self) -> AdaptiveSpring:
        """The kind whose NLP solves this one: itself."""
        return self

    @property
    def main_order(self) -> int:
        """Npp, the order of both units."""
        return self.order

    def torque(self, theta: Any, p: Any) -> Any:
        """Torque in N m, ``A sin(Npp (theta + phi1)) + A sin(Npp (theta + phi2))``."""
        a, n = self.unit_amplitude, self.order
        return a * bk.sin(n * (theta + p[0])) + a * bk.sin(n * (theta + p[1]))

    def energy(self, theta: Any, p: Any) -> Any:
        """Potential energy in J, the sum of the two units' (Eq. 1)."""
        a, n = self.unit_amplitude, self.order
        return a / n * (1 + bk.cos(n * (theta + p[0]))) + a / n * (1 + bk.cos(n * (theta + p[1])))

    def inertia(self, p: Any, setup: Setup | None = None) -> float:
        """Rotor inertia in kg m^2 (``rotor_inertia`` or Table 1)."""
        return _table1_inertia(self.rotor_inertia, setup)

    def design_bounds(self, amplitude_max: float) -> tuple[np.ndarray, np.ndarray]:
        """Unit phases within one period of 0 (rad, :func:`phase_box`)."""
        box = phase_box(self.main_order)
        return np.full(2, -box), np.full(2, box)

    def start_designs(self, count: int, amplitude_max: float) -> list[np.ndarray]:
        """Units an eighth of a period apart around ``count`` phases spread over the
        period."""
        return _two_unit_starts(count, self.order)

    def resultant(self, p: Any) -> tuple[float, float]:
        """Eq. 4: (c in N m, psi in rad wrapped to one period)."""
        a, ph = springs.adaptive_amplitude_phase(self.unit_amplitude, self.order,
                                                 float(p[0]), float(p[1]))
        return float(a), wrap(float(ph), 2 * np.pi / self.order)


@dataclass(frozen=True)
class PrototypeSpring:
    """The prototype of Eq. 13 (2nd and locked 4th order); ``p = (phi1, phi2)`` in rad;
    rotor inertia ``rotor_inertia`` in kg m^2 (None: Table 1's 5.18e-5)."""

    rotor_inertia: float | None = None
    name = "prototype"
    n_design = 2

    def __post_init__(self) -> None:
        _check_inertia(self.rotor_inertia)

    @property
    def structure(self) -> PrototypeSpring:
        """The kind whose NLP solves this one: itself."""
        return self

    @property
    def main_order(self) -> int:
        """Npp = 2."""
        return springs.PROTOTYPE_NPP

    def torque(self, theta: Any, p: Any) -> Any:
        """Torque in N m, Eq. 13."""
        return springs.prototype_torque(theta, p[0], p[1])

    def energy(self, theta: Any, p: Any) -> Any:
        """Potential energy in J, the sum over both orders and both units."""
        total = 0 * theta
        for j, a in enumerate(springs.PROTOTYPE_AMPLITUDES, start=1):
            n = j * springs.PROTOTYPE_NPP
            total = (total + a / n * (1 + bk.cos(n * (theta + p[0])))
                     + a / n * (1 + bk.cos(n * (theta + p[1]))))
        return total

    def inertia(self, p: Any, setup: Setup | None = None) -> float:
        """Rotor inertia in kg m^2 (``rotor_inertia`` or Table 1)."""
        return _table1_inertia(self.rotor_inertia, setup)

    def design_bounds(self, amplitude_max: float) -> tuple[np.ndarray, np.ndarray]:
        """Unit phases within one period of 0 (rad, :func:`phase_box`)."""
        box = phase_box(self.main_order)
        return np.full(2, -box), np.full(2, box)

    def start_designs(self, count: int, amplitude_max: float) -> list[np.ndarray]:
        """Units an eighth of a period apart around ``count`` phases spread over the
        period."""
        return _two_unit_starts(count, springs.PROTOTYPE_NPP)

    def resultant(self, p: Any) -> tuple[float, float]:
        """Main-order (Npp = 2) resultant of Eq. 4 with ``A = 8.8`` N m."""
        n = springs.PROTOTYPE_NPP
        a, ph = springs.adaptive_amplitude_phase(springs.PROTOTYPE_AMPLITUDES[0], n,
                                                 float(p[0]), float(p[1]))
        return float(a), wrap(float(ph), 2 * np.pi / n)


@dataclass(frozen=True)
class FourierSeriesSpring:
    """A spring of several orders, ``T = sum_j a_j sin(n_j theta) + b_j cos(n_j theta)``;
    ``p = (a_1, b_1, a_2, b_2, ...)`` in N m for ``orders = (n_1, n_2, ...)``; rotor
    inertia ``rotor_inertia`` in kg m^2 (None: Table 1's prototype value). The general
    shape a convex sizing returns; the first order is the main one."""

    orders: tuple[int, ...] = (2,)
    rotor_inertia: float | None = None
    name = "fourier"

    def __post_init__(self) -> None:
        if not isinstance(self.orders, tuple) or not self.orders:
            raise ValueError(f"orders must be a non-empty tuple of positive integers, "
                             f"got {self.orders!r}")
        for n in self.orders:
            springs.check_order(n, "orders")
        check_finite("orders", self.orders)
        if len(set(self.orders)) != len(self.orders):
            raise ValueError(f"orders must be distinct, got {self.orders!r}")
        _check_inertia(self.rotor_inertia)

    @property
    def n_design(self) -> int:
        """Two coefficients per order."""
        return 2 * len(self.orders)

    @property
    def structure(self) -> FourierSeriesSpring:
        """The kind whose NLP solves this one: itself."""
        return self

    @property
    def main_order(self) -> int:
        """The first order."""
        return self.orders[0]

    def torque(self, theta: Any, p: Any) -> Any:
        """Torque in N m at theta (rad)."""
        total = 0 * theta
        for j, n in enumerate(self.orders):
            total = total + p[2 * j] * bk.sin(n * theta) + p[2 * j + 1] * bk.cos(n * theta)
        return total

    def energy(self, theta: Any, p: Any) -> Any:
        """Potential energy in J, each order's term zero at its stable equilibrium:
        ``sum_j (r_j + a_j cos(n_j theta) - b_j sin(n_j theta)) / n_j``,
        ``r_j = sqrt(a_j^2 + b_j^2)``."""
        total = 0 * theta
        for j, n in enumerate(self.orders):
            a, b = p[2 * j], p[2 * j + 1]
            total = total + (bk.sqrt(a * a + b * b) + a * bk.cos(n * theta)
                             - b * bk.sin(n * theta)) / n
        return total

    def inertia(self, p: Any, setup: Setup | None = None) -> float:
        """Rotor inertia in kg m^2 (``rotor_inertia`` or Table 1)."""
        return _table1_inertia(self.rotor_inertia, setup)

    def design_bounds(self, amplitude_max: float) -> tuple[np.ndarray, np.ndarray]:
        """Each coefficient in ``[-amplitude_max, amplitude_max]`` (N m)."""
        return np.full(self.n_design, -amplitude_max), np.full(self.n_design, amplitude_max)

    def start_designs(self, count: int, amplitude_max: float) -> list[np.ndarray]:
        """The main order at ``amplitude_max / 4`` with ``count`` spread phases."""
        n = self.main_order
        out = []
        for ph in spread_phases(count, n):
            p = np.zeros(self.n_design)
            p[0], p[1] = amplitude_max / 4 * np.cos(n * ph), amplitude_max / 4 * np.sin(n * ph)
            out.append(p)
        return out

    def resultant(self, p: Any) -> tuple[float, float]:
        """Main order: ``a sin(n theta) + b cos(n theta) = c sin(n (theta + psi))``."""
        a, b, n = float(p[0]), float(p[1]), self.main_order
        return float(np.hypot(a, b)), wrap(float(np.arctan2(b, a)) / n, 2 * np.pi / n)


SpringKind = NoSpring | SineSpring | AdaptiveSpring | PrototypeSpring | FourierSeriesSpring
#: The kinds by name.
KINDS_TUPLE = (NoSpring, SineSpring, AdaptiveSpring, PrototypeSpring, FourierSeriesSpring)
KINDS: dict[str, type] = {k.name: k for k in KINDS_TUPLE}


def to_dict(kind: SpringKind) -> dict:
    """A JSON-able dict of a spring kind, ``{"kind": name, **fields}``."""
    check_instance("kind", kind, KINDS_TUPLE)
    fields = dataclasses.asdict(kind)
    if "orders" in fields:
        fields["orders"] = list(fields["orders"])
    return {"kind": kind.name, **fields}


def from_dict(d: dict) -> SpringKind:
    """The spring kind of a dict written by :func:`to_dict`."""
    check_instance("d", d, dict)
    d = dict(d)
    name = d.pop("kind", None)
    if not isinstance(name, str) or name not in KINDS:
        raise ValueError(f"spring kind must be one of {sorted(KINDS)}, got {name!r}")
    if "orders" in d:
        check_instance("orders", d["orders"], (list, tuple))
        d["orders"] = tuple(check_integer("orders", n) for n in d["orders"])
    return KINDS[name](**d)
