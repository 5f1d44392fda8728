"""Rotor inertia of a spring (Sec. 3.1, Eq. 6): the magnet energy a unit needs, and
the inertia of the rotor that carries those magnets.

The formulas work on numbers and CasADi symbols alike, so that the OCP can carry the
inertia of a spring it is sizing; numbers are checked by :func:`magnet_energy`.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..core import backend as bk
from ..core.checks import check_choice, check_instance
from ..core.params import Magnet, Setup, default_setup, setup_or_default
from .sine import check_amplitude, check_order

#: Readings of the paper's flattened ``E_magnet`` (Sec. 3.1), in J, for amplitude A
#: (N m) and order n. "A/n" is the amplitude of the unit's potential; "2A/n" its
#: stable-to-unstable barrier; "2nA" the text as printed.
MAGNET_ENERGY_READINGS = {
    "A/n": lambda a, n: a / n,
    "2A/n": lambda a, n: 2 * a / n,
    "2nA": lambda a, n: 2 * n * a,
}
#: The reading used by default: it reproduces the paper's 1.47e-5 kg m^2 at
#: A = 18.7 N m, n = 2 to 3 % (the other two miss by factors of 3 and 33).
DEFAULT_ENERGY_READING = "A/n"
#: Smoothing amplitude (N m) of the Eq. 6 power law ``J ~ A^(5/3)`` near A = 0,
#: whose second derivative is infinite at 0. The change is below 3e-7 relative
#: for A >= 1 N m.
INERTIA_SMOOTHING = 1e-4


def magnet_energy(amplitude: Any, order: int, reading: str = DEFAULT_ENERGY_READING) -> Any:
    """``E_magnet`` in J of a unit of amplitude A (N m) and order n, Eq. 6."""
    check_choice("reading", reading, MAGNET_ENERGY_READINGS)
    return MAGNET_ENERGY_READINGS[reading](check_amplitude(amplitude), check_order(order))


def rotor_inertia_from_energy(energy: Any, magnet: Magnet | None = None) -> Any:
    """Spring-rotor inertia in kg m^2 from the magnet energy ``E`` in J (Eq. 6a-e).

    ``m_magnet = rho E / (eta E_rho)``, ``V_rotor = (1.9/2) m_magnet / rho``,
    ``m_rotor = rho V_rotor``, ``r_rotor = (V_rotor / (3 pi))^(1/3)``,
    ``J_rotor = m_rotor r_rotor^2 / 2`` (a cylinder of length 3 r). Works on CasADi
    symbols, so the OCP can carry the inertia of a spring it is sizing.
    """
    energy = check_amplitude(energy, "energy")
    m = check_instance("magnet", magnet, Magnet) if magnet is not None else default_setup().magnet
    m_magnet = m.density * energy / (m.utilisation * m.energy_density)
    v_rotor = 1.9 / 2 * m_magnet / m.density
    m_rotor = m.density * v_rotor
    r_rotor = (v_rotor / (3 * np.pi)) ** (1 / 3)
    inertia = 0.5 * m_rotor * r_rotor**2
    if not bk.is_symbolic(inertia) and not np.all(np.isfinite(inertia)):
        raise ValueError(f"the rotor inertia overflows for energy = {energy!r} J and {m!r}")
    return inertia


def rotor_inertia(amplitude: Any, order: int, reading: str = DEFAULT_ENERGY_READING,
                  magnet: Magnet | None = None) -> Any:
    """Spring-rotor inertia in kg m^2 of a unit of amplitude A (N m), order n (Eq. 6)."""
    return rotor_inertia_from_energy(magnet_energy(amplitude, order, reading), magnet)


def smoothed_rotor_inertia(squared: Any, order: int, reading: str = DEFAULT_ENERGY_READING,
                           magnet: Magnet | None = None) -> Any:
    """Eq. 6 of a unit whose squared amplitude is ``squared`` (N^2 m^2): ``J(1 N m)
    A^(5/3)``, evaluated as ``J(1) ((A^2 + eps^2)^(5/6) - eps^(5/3))`` (eps =
    :data:`INERTIA_SMOOTHING`) so that the optimiser's Hessian stays finite at A = 0."""
    unit = float(rotor_inertia(1.0, order, reading, magnet))
    eps = INERTIA_SMOOTHING
    return unit * ((squared + eps**2) ** (5 / 6) - eps ** (5 / 3))


def table1_inertia(value: float | None, setup: Setup | None = None) -> float:
    """A held rotor inertia in kg m^2: ``value``, or Table 1's prototype value if None."""
    return value if value is not None else setup_or_default(setup).spring.prototype_rotor_inertia
