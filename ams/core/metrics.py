"""Figures of merit of a drive cycle (Sec. 3.3, Table 3, Eq. 9).

Torques in N m, speeds in rad/s, times in s, energies in J. The control is
zero-order hold: ``torque[k]`` acts on ``[t_k, t_k + Ts)``, k = 0..N-1, and the
state arrays have N + 1 samples.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .checks import check_choice, check_finite, check_number

__all__ = ["OMEGA_SAMPLES", "Energy", "energy", "increase", "peak", "reduction", "rms"]

OMEGA_SAMPLES = ("left", "mean")


def _samples(values: np.ndarray, name: str) -> np.ndarray:
    arr = check_finite(name, values)
    if arr.size == 0:
        raise ValueError(f"{name} has no samples")
    return arr


@dataclass(frozen=True)
class Energy:
    """Eq. 9 energy in J and its two terms: mechanical ``Ts sum T omega`` and
    electrical (copper) ``Ts (R/K^2) sum T^2``."""

    total: float
    mechanical: float
    electrical: float


def rms(torque: np.ndarray) -> float:
    """Root mean square of the motor torque samples in N m (Table 3)."""
    t = _samples(torque, "torque (N m)")
    return float(np.sqrt(np.mean(t * t)))


def peak(torque: np.ndarray) -> float:
    """Largest absolute motor torque in N m (Table 3, "Max.")."""
    return float(np.max(np.abs(_samples(torque, "torque (N m)"))))


def energy(torque: np.ndarray, omega: np.ndarray, sample_time: float, resistance: float,
           torque_constant: float, omega_samples: str = "left") -> Energy:
    """Energy consumed over the cycle in J, Eq. 9 with Ts on both terms:

    ``E = Ts sum_k T_k omega_k + Ts (R / K^2) sum_k T_k^2``.

    torque: (N,) N m; omega: (N+1,) or (N,) rad/s; sample_time Ts in s; resistance R
    in ohm; torque_constant K in N m/A. ``omega_samples``: "left" uses omega_k at the
    start of each interval (Eq. 9 as printed); "mean" uses ``(omega_k +
    omega_{k+1})/2``, which makes the mechanical term the exact work of the
    zero-order-hold torque on the trapezoidal trajectory.
    """
    t = _samples(torque, "torque (N m)")
    w = _samples(omega, "omega (rad/s)")
    check_number("sample_time (s)", sample_time)
    check_number("resistance (ohm)", resistance, allow_zero=True)
    check_number("torque_constant (N m/A)", torque_constant)
    check_choice("omega_samples", omega_samples, OMEGA_SAMPLES)
    if t.ndim != 1 or w.ndim != 1:
        raise ValueError(f"torque and omega must be 1-D, got shapes {t.shape} and {w.shape}")
    if omega_samples == "mean":
        if w.size != t.size + 1:
            raise ValueError("omega_samples='mean' needs N + 1 speed samples")
        w = 0.5 * (w[:-1] + w[1:])
    else:
        w = w[: t.size]
    if w.size != t.size:
        raise ValueError(f"need {t.size} speed samples, got {w.size}")
    k2 = torque_constant**2
    if not (np.isfinite(k2) and k2 > 0):
        raise ValueError(f"torque_constant (N m/A) = {torque_constant!r} has no finite, "
                         f"non-zero square; expected a motor constant of order 0.1-10 N m/A")
    mech = float(sample_time * np.sum(t * w))
    elec = float(sample_time * resistance / k2 * np.sum(t * t))
    if not (np.isfinite(mech) and np.isfinite(elec)):
        raise ValueError(f"the Eq. 9 energy overflows (mechanical {mech!r} J, electrical "
                         f"{elec!r} J): check the units of the arguments")
    return Energy(total=mech + elec, mechanical=mech, electrical=elec)


def _finite_percent(value: float, before: float, after: float) -> float:
    if not np.isfinite(value):
        raise ValueError(f"the change from before = {before!r} to after = {after!r} is not "
                         f"a finite percentage")
    return float(value)


def reduction(before: float, after: float) -> float:
    """Reduction in % from ``before`` to ``after``: ``100 (1 - after/before)``."""
    check_number("before", before, positive=False)
    check_number("after", after, positive=False)
    if before == 0:
        raise ValueError("a reduction relative to before = 0 is undefined")
    return _finite_percent(100.0 * (1.0 - after / before), before, after)


def increase(before: float, after: float) -> float:
    """Increase in % from ``before`` to ``after``: ``100 (after/before - 1)``."""
    check_number("before", before, positive=False)
    check_number("after", after, positive=False)
    if before == 0:
        raise ValueError("an increase relative to before = 0 is undefined")
    return _finite_percent(100.0 * (after / before - 1.0), before, after)
