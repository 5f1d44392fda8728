"""The springs that can sit on the crank axle, one small frozen class per kind.

Every kind answers the same questions about a design vector ``p`` (its meaning
depends on the kind):

* ``torque(theta, p)`` -- torque on the shaft in N m at shaft angle theta (rad),
  numpy or CasADi (Eq. 1, 4, 13);
* ``energy(theta, p)`` -- potential energy in J with ``torque = -d energy/d theta``,
  zero at each unit's stable equilibria;
* ``inertia(p, setup)`` -- spring-rotor inertia in kg m^2 (Eq. 6 or Table 1);
* ``coefficients(p)`` -- the Fourier coefficients ``(a_n, b_n)`` (N m) of the torque
  ``sum a_n sin(n theta) + b_n cos(n theta)`` over the kind's orders;
* ``n_design``, ``design_bounds(amplitude_max)``, ``start_designs(count,
  amplitude_max)`` -- the design vector, its box and the multistart's initial
  designs (Sec. 3.2.1);
* ``resultant(p)`` -- amplitude (N m, >= 0) and mechanical phase (rad, wrapped to
  one period ``2 pi / n``) of the main order, ``c sin(n (theta + psi))``;
* ``structure`` -- the kind whose NLP solves this one (no spring is the sine spring
  with its design fixed to zero, so both share one solver).

Kinds: :class:`NoSpring` and :class:`SineSpring` (Eq. 1; its formulas are in
:mod:`ams.springs.sine`) are defined here;
:class:`~ams.springs.adaptive.AdaptiveSpring` (Eq. 4),
:class:`~ams.springs.prototype.PrototypeSpring` (Eq. 13) and
:class:`~ams.springs.series.FourierSeriesSpring` (any set of orders) beside their
formulas. All are importable from here. A kind checks its fields when it is built; its
methods take the design p as given. SI units, angles in rad.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..core.angles import wrap
from ..core.checks import check_choice, check_instance, check_integer, check_number, check_vector
from ..core.params import Setup, setup_or_default
from . import inertia
from .adaptive import AdaptiveSpring
from .prototype import PrototypeSpring
from .series import FourierSeriesSpring
from .sine import (
    check_order,
    coefficient_energy,
    coefficient_torque,
    design_of,
    phase_box,
    sine_unit_energy,
    sine_unit_torque,
    spread_phases,
)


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
    energy_reading: str = inertia.DEFAULT_ENERGY_READING
    polar: bool = False
    name = "sine"
    n_design = 2

    def __post_init__(self) -> None:
        check_order(self.order)
        check_choice("energy_reading", self.energy_reading, tuple(inertia.MAGNET_ENERGY_READINGS))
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

    def coefficients(self, p: Any) -> np.ndarray:
        """Fourier coefficients ``(a, b)`` (N m) of the torque at the design p."""
        p = design_of(self, p)
        if self.polar:
            n = self.order
            return np.array([p[0] * np.cos(n * p[1]), p[0] * np.sin(n * p[1])])
        return np.array([p[0], p[1]], dtype=float)

    def torque(self, theta: Any, p: Any) -> Any:
        """Torque in N m at theta (rad), Eq. 1: ``a sin(n theta) + b cos(n theta)`` (or
        ``A sin(n (theta + phi))`` if ``polar``)."""
        p = design_of(self, p)
        if self.polar:
            return sine_unit_torque(theta, p[0], self.order, p[1])
        return coefficient_torque(theta, p[0], p[1], self.order)

    def energy(self, theta: Any, p: Any) -> Any:
        """Potential energy in J, ``(A/n)(1 + cos(n (theta + phi)))``, zero at the stable
        equilibria (``(A + a cos(n theta) - b sin(n theta)) / n`` in coefficients)."""
        p = design_of(self, p)
        if self.polar:
            return sine_unit_energy(theta, p[0], self.order, p[1])
        return coefficient_energy(theta, p[0], p[1], self.order)

    def inertia(self, p: Any, setup: Setup | None = None) -> Any:
        """Rotor inertia in kg m^2, Eq. 6, smoothed at A = 0
        (:func:`ams.springs.inertia.smoothed_rotor_inertia`)."""
        squared = p[0] ** 2 if self.polar else p[0] ** 2 + p[1] ** 2
        return inertia.smoothed_rotor_inertia(squared, self.order, self.energy_reading,
                                              setup_or_default(setup).magnet)

    def design_bounds(self, amplitude_max: float) -> tuple[np.ndarray, np.ndarray]:
        """Box of p: ``|a|, |b| <= amplitude_max / sqrt(2)`` (N m), so that ``A <=
        amplitude_max`` always (the disk of radius ``amplitude_max / sqrt(2)`` is
        reachable in every phase); polar: ``0 <= A <= amplitude_max``, the phase within
        two periods of 0 (:func:`.phase_box`)."""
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
        p = design_of(self, p)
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
        check_order(self.order)

    @property
    def structure(self) -> SineSpring:
        """The sine spring whose NLP solves this one (design fixed to zero)."""
        return SineSpring(self.order)

    @property
    def main_order(self) -> int:
        """Order of the sine spring that stands in for it."""
        return self.order

    def coefficients(self, p: Any) -> np.ndarray:
        """No coefficients (an empty array)."""
        return np.zeros(0)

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


SpringKind = NoSpring | SineSpring | AdaptiveSpring | PrototypeSpring | FourierSeriesSpring
KINDS_TUPLE = (NoSpring, SineSpring, AdaptiveSpring, PrototypeSpring, FourierSeriesSpring)
#: The kinds by name.
KINDS: dict[str, type] = {k.name: k for k in KINDS_TUPLE}


def to_dict(kind: SpringKind) -> dict:
    """A JSON-able dict of a spring kind, ``{"kind": name, **fields}``."""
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


def preset_energy(kind: SpringKind, p: Any, samples: int = 4096) -> float:
    """Minimum pre-set energy in J (Sec. 5.3) of a spring kind at the design p: the work
    to move the spring from its deepest stable equilibrium over its highest barrier,
    ``max U - min U`` over a revolution (sampled on ``samples`` angles, 16 to 10^7)."""
    samples = check_integer("samples", samples, 16, 10**7)
    p = check_vector("p", p, size=kind.n_design)
    theta = np.linspace(0, 2 * np.pi, samples, endpoint=False)
    u = kind.energy(theta, p)
    return float(np.max(u) - np.min(u))
