"""Magnetic spring models (Sec. 2.1-2.2, 3.1, 4.2 and 5.3 of the paper).

Every torque here is the torque the spring exerts on its shaft, in N m, as a
function of the shaft angle theta in rad. The potential energy U(theta), in J,
satisfies ``T = -dU/dtheta`` and is zero at the deepest stable equilibrium.

Phase convention: a unit of order n with phase phi gives
``T = A sin(n (theta + phi))`` (phase in mechanical radians, as in Eq. 4 and
Eq. 13). The paper's Eq. 1 prints ``A sin(n theta + phi)``; the two differ only
by the factor n on the phase, and ``electrical_phase`` converts.

All torque and energy functions accept numpy arrays *or* CasADi symbols for
theta and the phases (and for the amplitudes where noted), so that the optimal
control problem reuses the same definitions. Parameter checks run on numeric
inputs only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..core import backend as bk
from ..core.checks import (
    MAX_ORDER,
    ArgumentTypeError,
    check_choice,
    check_finite,
    check_integer,
    check_number,
)
from ..core.params import Magnet, default_setup

__all__ = ["DEFAULT_ENERGY_READING", "MAGNET_ENERGY_READINGS", "PROTOTYPE_AMPLITUDES",
           "PROTOTYPE_NPP", "FourierSpring", "adaptive_amplitude_phase", "adaptive_phases",
           "adaptive_signed_amplitude", "adaptive_spring_torque", "check_amplitude",
           "check_order", "electrical_phase", "energy_barrier", "fourier_spring_energy",
           "fourier_spring_torque", "magnet_energy", "preset_energy", "prototype_harmonics",
           "prototype_phases", "prototype_reachable", "prototype_torque",
           "rotor_inertia", "rotor_inertia_from_energy", "sine_unit_energy",
           "sine_unit_torque", "sum_of_sines"]

#: Amplitudes of the prototype's 2nd- and 4th-order terms, N m (Eq. 13).
PROTOTYPE_AMPLITUDES = (8.8, 1.8)
#: Pole-pair number of each prototype unit (Sec. 4.2).
PROTOTYPE_NPP = 2


# --------------------------------------------------------------------------- checks
def _numeric(x: Any) -> bool:
    return not bk.is_symbolic(x)


def check_amplitude(value: Any, name: str = "amplitude") -> Any:
    """Raise ``ValueError`` if a numeric amplitude (N m) is negative, not finite or an
    empty array (``TypeError`` if it is not a number); return it (a float, an array or
    a CasADi symbol, which is not checked)."""
    if not _numeric(value):
        return value
    arr = check_finite(f"{name} (N m)", value, non_negative=True)
    if arr.size == 0:
        raise ValueError(f"{name} (N m) must not be empty")
    return arr if arr.ndim else float(arr)


def check_order(order: Any, name: str = "order") -> int:
    """Return ``order`` (dimensionless) as a positive int (at most ``MAX_ORDER``);
    raise ``ValueError`` otherwise (``TypeError`` for a non-number)."""
    return check_integer(name, order, 1, MAX_ORDER)


def _check_finite(value: Any, name: str) -> Any:
    """A numeric ``value`` checked finite and made an array (a symbol is passed on)."""
    if _numeric(value):
        arr = check_finite(name, value)
        if arr.size == 0 and name != "theta":
            raise ValueError(f"{name} must not be empty")
        return arr if arr.ndim else float(arr)
    return value


def _check_amplitudes(amplitudes: Any, name: str = "amplitudes") -> tuple[float, ...]:
    if isinstance(amplitudes, str | bytes) or not hasattr(amplitudes, "__len__"):
        raise ArgumentTypeError(f"{name} must be a sequence of amplitudes (N m), "
                                f"got {amplitudes!r}")
    arr = check_finite(f"{name} (N m)", amplitudes, non_negative=True)
    if arr.ndim != 1 or arr.size == 0:
        raise ValueError(f"{name} must be a non-empty 1-D sequence, got {amplitudes!r}")
    return tuple(float(a) for a in arr)


def electrical_phase(phase: float, order: int) -> float:
    """Convert a mechanical phase phi (rad) of ``sin(n(theta+phi))`` to the
    electrical phase n*phi of the paper's printed Eq. 1, ``sin(n theta + phi_e)``."""
    phase = _check_finite(phase, "phase")
    return check_order(order) * phase


# ------------------------------------------------------------------ sinusoidal unit
def sine_unit_torque(theta: Any, amplitude: Any, order: int, phase: Any = 0.0) -> Any:
    """Torque of one sinusoidal unit, ``A sin(n (theta + phi))`` in N m (Eq. 1).

    theta, phase in rad; amplitude A >= 0 in N m; order n a positive integer.
    The unstable equilibria sit where ``n(theta+phi) = 2 pi k`` and the stable ones
    half a period further (Fig. 1).
    """
    amplitude = check_amplitude(amplitude)
    n = check_order(order)
    theta = _check_finite(theta, "theta")
    phase = _check_finite(phase, "phase")
    return amplitude * bk.sin(n * (theta + phase))


def sine_unit_energy(theta: Any, amplitude: Any, order: int, phase: Any = 0.0) -> Any:
    """Potential energy of one unit in J, zero at its stable equilibria (Eq. 1).

    ``U = (A/n) (1 + cos(n (theta + phi)))``, so ``-dU/dtheta`` is the unit's torque;
    U runs from 0 (stable) to ``2A/n`` (unstable).
    """
    amplitude = check_amplitude(amplitude)
    n = check_order(order)
    theta = _check_finite(theta, "theta")
    phase = _check_finite(phase, "phase")
    return amplitude / n * (1 + bk.cos(n * (theta + phase)))


def energy_barrier(amplitude: Any, order: int) -> Any:
    """Work in J to move a unit from a stable to an unstable equilibrium: ``2A/n``.

    This is the energy the magnets of the unit exchange over one stroke (Sec. 3.1,
    Sec. 5.3).
    """
    amplitude = check_amplitude(amplitude)
    return 2 * amplitude / check_order(order)


# ---------------------------------------------------------- sum of two sines (Eq. 2-3)
def sum_of_sines(a: Any, theta_a: Any, b: Any, theta_b: Any) -> tuple[Any, Any]:
    """Amplitude c and phase phi with ``a sin(x+theta_a) + b sin(x+theta_b) = c sin(x+phi)``.

    Eq. 3: ``c^2 = a^2 + b^2 + 2ab cos(theta_a - theta_b)`` and
    ``tan phi = (a sin theta_a + b sin theta_b)/(a cos theta_a + b cos theta_b)``;
    the quadrant of phi comes from ``atan2``. Amplitudes in any unit, angles in rad.
    """
    a = check_amplitude(a, "a")
    b = check_amplitude(b, "b")
    theta_a = _check_finite(theta_a, "theta_a")
    theta_b = _check_finite(theta_b, "theta_b")
    c = bk.sqrt(a**2 + b**2 + 2 * a * b * bk.cos(theta_a - theta_b))
    phi = bk.atan2(
        a * bk.sin(theta_a) + b * bk.sin(theta_b), a * bk.cos(theta_a) + b * bk.cos(theta_b)
    )
    return c, phi


# ------------------------------------------------------------ adaptive spring (Eq. 4)
def adaptive_spring_torque(theta: Any, amplitude: Any, npp: int, phi1: Any, phi2: Any) -> Any:
    """Torque in N m of two equal units with phases phi1, phi2 (rad), Eq. 4 (sum form).

    ``T = A sin(Npp (theta + phi1)) + A sin(Npp (theta + phi2))``.
    """
    check_order(npp, "npp")
    phi1 = _check_finite(phi1, "phi1")
    phi2 = _check_finite(phi2, "phi2")
    return sine_unit_torque(theta, amplitude, npp, phi1) + sine_unit_torque(
        theta, amplitude, npp, phi2
    )


def adaptive_signed_amplitude(amplitude: Any, npp: int, phi1: Any, phi2: Any) -> Any:
    """Signed resultant amplitude ``2A cos(Npp (phi2 - phi1)/2)`` in N m (Eq. 4).

    With it, ``T = c_s sin(Npp (theta + (phi1+phi2)/2))`` holds for *all* phases;
    it is smooth in the phases, which suits the optimiser.
    """
    amplitude = check_amplitude(amplitude)
    n = check_order(npp, "npp")
    phi1 = _check_finite(phi1, "phi1")
    phi2 = _check_finite(phi2, "phi2")
    return 2 * amplitude * bk.cos(n * (phi2 - phi1) / 2)


def adaptive_amplitude_phase(amplitude: Any, npp: int, phi1: Any, phi2: Any) -> tuple[Any, Any]:
    """Resultant amplitude c >= 0 (N m) and phase psi (rad) of the adaptive spring (Eq. 4).

    ``c = sqrt(2 A^2 (1 + cos(Npp (phi2 - phi1))))``, as in the paper, with the factor
    Npp on the phase difference (without it the paper's own minimal setting
    ``phi = (0, pi/2)``, Npp = 2, would not cancel). The paper's phase
    ``(phi1+phi2)/2`` holds while ``cos(Npp (phi2-phi1)/2) >= 0``; otherwise the
    resultant is flipped, which this function folds into ``psi`` (adding pi/Npp),
    so that ``T = c sin(Npp (theta + psi))`` always.
    """
    n = check_order(npp, "npp")
    signed = adaptive_signed_amplitude(amplitude, n, phi1, phi2)
    c = bk.sqrt(2 * amplitude**2 * (1 + bk.cos(n * (phi2 - phi1))))
    psi = (phi1 + phi2) / 2 + bk.where(signed < 0, np.pi / n, 0.0)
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


# ------------------------------------------------------------ prototype (Eq. 13)
def prototype_torque(
    theta: Any,
    phi1: Any,
    phi2: Any,
    amplitudes: tuple[float, float] = PROTOTYPE_AMPLITUDES,
    npp: int = PROTOTYPE_NPP,
) -> Any:
    """Torque in N m of the prototype spring with unit phases phi1, phi2 (rad), Eq. 13.

    ``T = sum_j A_j [sin(j Npp (theta+phi1)) + sin(j Npp (theta+phi2))]`` with
    ``A = (8.8, 1.8)`` N m for the 2nd and the parasitic 4th order (Npp = 2). The
    4th order comes from magnets sunk in the back iron and cannot be steered away.
    """
    n = check_order(npp, "npp")
    amplitudes = _check_amplitudes(amplitudes)
    check_order(len(amplitudes) * n, "npp * len(amplitudes)")
    total = 0
    for j, a in enumerate(amplitudes, start=1):
        total = total + adaptive_spring_torque(theta, a, j * n, phi1, phi2)
    return total


def prototype_harmonics(
    phi1: float,
    phi2: float,
    amplitudes: tuple[float, float] = PROTOTYPE_AMPLITUDES,
    npp: int = PROTOTYPE_NPP,
) -> FourierSpring:
    """The prototype at (phi1, phi2) written as a Fourier spring of orders Npp and 2 Npp.

    Each order's resultant follows Eq. 4 with that order; amplitudes in N m, phases
    in rad (mechanical).
    """
    n = check_order(npp, "npp")
    amplitudes = _check_amplitudes(amplitudes)
    check_order(len(amplitudes) * n, "npp * len(amplitudes)")
    phi1 = _check_finite(phi1, "phi1")
    phi2 = _check_finite(phi2, "phi2")
    orders, amps, phases = [], [], []
    for j, a in enumerate(amplitudes, start=1):
        c, psi = adaptive_amplitude_phase(a, j * n, phi1, phi2)
        orders.append(j * n)
        amps.append(float(c))
        phases.append(float(psi))
    return FourierSpring(tuple(orders), tuple(amps), tuple(phases))


def prototype_reachable(
    difference: Any,
    amplitudes: tuple[float, float] = PROTOTYPE_AMPLITUDES,
    npp: int = PROTOTYPE_NPP,
) -> dict[str, np.ndarray]:
    """Reachable set of the prototype over the phase difference d = phi2 - phi1 (rad).

    Returns arrays (N m) of the main-order amplitude ``2 A_1 |cos(Npp d/2)|``, the
    parasitic amplitude ``2 A_2 |cos(Npp d)|`` that comes with it, and the peak
    torque over a revolution (sampled on 721 angles). Only the main order can be
    steered: the 4th order is phase locked to it.
    """
    d = np.atleast_1d(check_finite("difference (rad)", difference))
    if d.size == 0:
        raise ValueError("difference (rad) must not be empty")
    amplitudes = _check_amplitudes(amplitudes)
    if len(amplitudes) != 2:
        raise ValueError(f"amplitudes must hold the main and the parasitic amplitude, "
                         f"got {amplitudes!r}")
    check_order(2 * check_order(npp, "npp"), "2 npp")
    if d.ndim != 1:
        raise ValueError(f"difference must be a number or a 1-D array, got shape {d.shape}")
    theta = np.linspace(0, 2 * np.pi, 721)
    torque = prototype_torque(theta[None, :], 0.0, d[:, None], amplitudes, npp)
    return {
        "difference": d,
        "main": np.abs(adaptive_signed_amplitude(amplitudes[0], npp, 0.0, d)),
        "parasitic": np.abs(adaptive_signed_amplitude(amplitudes[1], 2 * npp, 0.0, d)),
        "peak": np.max(np.abs(torque), axis=1),
    }


def prototype_phases(
    resultant: float,
    phase: float,
    amplitudes: tuple[float, float] = PROTOTYPE_AMPLITUDES,
    npp: int = PROTOTYPE_NPP,
) -> tuple[float, float]:
    """Unit phases (rad) that give the prototype a main-order resultant ``c`` (N m)
    at phase psi (rad); the parasitic 4th order then follows (see
    ``prototype_harmonics``). Raises ``ValueError`` if ``c > 2 A_1``."""
    return adaptive_phases(resultant, phase, _check_amplitudes(amplitudes)[0], npp)


# --------------------------------------------------------------- Fourier spring
@dataclass(frozen=True)
class FourierSpring:
    """A spring built from sinusoidal units: ``T = sum_k A_k sin(n_k (theta + phi_k))``.

    orders: positive integers; amplitudes: N m, >= 0; phases: rad (mechanical).
    """

    orders: tuple[int, ...]
    amplitudes: tuple[float, ...]
    phases: tuple[float, ...]

    def __post_init__(self) -> None:
        for name in ("orders", "amplitudes", "phases"):
            value = getattr(self, name)
            if isinstance(value, str | bytes) or not hasattr(value, "__len__"):
                raise ArgumentTypeError(f"{name} must be a sequence, got {value!r}")
        if not (len(self.orders) == len(self.amplitudes) == len(self.phases)):
            raise ValueError("orders, amplitudes and phases must have the same length")
        for n in self.orders:
            check_order(n, "orders")
        check_finite("amplitudes (N m)", self.amplitudes, non_negative=True)
        check_finite("phases (rad)", self.phases)


def _check_spring(spring: Any) -> None:
    if not isinstance(spring, FourierSpring):
        raise ArgumentTypeError(f"spring must be a FourierSpring, got {spring!r}")


def fourier_spring_torque(theta: Any, spring: FourierSpring) -> Any:
    """Torque in N m of a Fourier spring at shaft angle theta (rad)."""
    _check_spring(spring)
    theta = _check_finite(theta, "theta")
    total = 0 * theta
    for n, a, p in zip(spring.orders, spring.amplitudes, spring.phases, strict=True):
        total = total + sine_unit_torque(theta, a, n, p)
    return total


def fourier_spring_energy(theta: Any, spring: FourierSpring) -> Any:
    """Potential energy in J of a Fourier spring, ``U(theta) = -int T dtheta``,
    with the constant chosen so that each unit's term is zero at its own stable
    equilibrium (so U >= 0; its minimum is 0 only if the units share one)."""
    _check_spring(spring)
    theta = _check_finite(theta, "theta")
    total = 0 * theta
    for n, a, p in zip(spring.orders, spring.amplitudes, spring.phases, strict=True):
        total = total + sine_unit_energy(theta, a, n, p)
    return total


def preset_energy(spring: FourierSpring, samples: int = 4096) -> float:
    """Minimum pre-set energy in J (Sec. 5.3): the work to move the spring from its
    deepest stable equilibrium over its highest barrier, ``max U - min U`` over a
    revolution (sampled on ``samples`` angles, 16 to 10^7)."""
    _check_spring(spring)
    samples = check_integer("samples", samples, 16, 10**7)
    theta = np.linspace(0, 2 * np.pi, samples, endpoint=False)
    u = fourier_spring_energy(theta, spring)
    return float(np.max(u) - np.min(u))


# ------------------------------------------------------ inertia scaling law (Eq. 6)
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


def magnet_energy(amplitude: Any, order: int, reading: str = DEFAULT_ENERGY_READING) -> Any:
    """``E_magnet`` in J of a unit of amplitude A (N m) and order n, Eq. 6."""
    amplitude = check_amplitude(amplitude)
    n = check_order(order)
    check_choice("reading", reading, MAGNET_ENERGY_READINGS)
    return MAGNET_ENERGY_READINGS[reading](amplitude, n)


def rotor_inertia_from_energy(energy: Any, magnet: Magnet | None = None) -> Any:
    """Spring-rotor inertia in kg m^2 from the magnet energy ``E`` in J (Eq. 6a-e).

    ``m_magnet = rho E / (eta E_rho)``, ``V_rotor = (1.9/2) m_magnet / rho``,
    ``m_rotor = rho V_rotor``, ``r_rotor = (V_rotor / (3 pi))^(1/3)``,
    ``J_rotor = m_rotor r_rotor^2 / 2`` (a cylinder of length 3 r). Works on CasADi
    symbols, so the OCP can carry the inertia of a spring it is sizing.
    """
    energy = check_amplitude(energy, "energy")
    if magnet is not None and not isinstance(magnet, Magnet):
        raise ArgumentTypeError(f"magnet must be a params.Magnet, got {magnet!r}")
    m = magnet if magnet is not None else default_setup().magnet
    m_magnet = m.density * energy / (m.utilisation * m.energy_density)
    v_rotor = 1.9 / 2 * m_magnet / m.density
    m_rotor = m.density * v_rotor
    r_rotor = (v_rotor / (3 * np.pi)) ** (1 / 3)
    inertia = 0.5 * m_rotor * r_rotor**2
    if _numeric(inertia) and not np.all(np.isfinite(inertia)):
        raise ValueError(f"the rotor inertia overflows for energy = {energy!r} J and {m!r}")
    return inertia


def rotor_inertia(
    amplitude: Any,
    order: int,
    reading: str = DEFAULT_ENERGY_READING,
    magnet: Magnet | None = None,
) -> Any:
    """Spring-rotor inertia in kg m^2 of a unit of amplitude A (N m), order n (Eq. 6)."""
    return rotor_inertia_from_energy(magnet_energy(amplitude, order, reading), magnet)
