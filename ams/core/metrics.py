"""Figures of merit of a drive cycle (Sec. 3.3, Table 3, Eq. 9).

Torques in N m, speeds in rad/s, times in s, energies in J. The control is
zero-order hold: ``torque[k]`` acts on ``[t_k, t_k + Ts)``, k = 0..N-1, and the
state arrays have N + 1 samples.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .checks import check_choice, check_vector

OMEGA_SAMPLES = ("left", "mean")


@dataclass(frozen=True)
class Energy:
    """Eq. 9 energy in J and its two terms: mechanical ``Ts sum T omega`` and
    electrical (copper) ``Ts (R/K^2) sum T^2``."""

    total: float
    mechanical: float
    electrical: float


def rms(torque: np.ndarray) -> float:
    """Root mean square of the motor torque samples in N m (Table 3)."""
    t = check_vector("torque (N m)", torque)
    return float(np.sqrt(np.mean(t * t)))


def peak(torque: np.ndarray) -> float:
    """Largest absolute motor torque in N m (Table 3, "Max.")."""
    return float(np.max(np.abs(check_vector("torque (N m)", torque))))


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
    t, w = check_vector("torque (N m)", torque), check_vector("omega (rad/s)", omega)
    check_choice("omega_samples", omega_samples, OMEGA_SAMPLES)
    w = 0.5 * (w[:-1] + w[1:]) if omega_samples == "mean" else w[: t.size]
    if w.size != t.size:
        want = "N + 1" if omega_samples == "mean" else "N or N + 1"
        raise ValueError(f"omega (rad/s) must have {want} samples for the N = {t.size} torque "
                         f"samples (omega_samples = {omega_samples!r}), got {np.size(omega)}")
    k2 = torque_constant**2
    mech = float(sample_time * np.sum(t * w))
    elec = float(sample_time * resistance / k2 * np.sum(t * t))
    return Energy(total=mech + elec, mechanical=mech, electrical=elec)


def reduction(before: float, after: float) -> float:
    """Reduction in % from ``before`` to ``after``: ``100 (1 - after/before)``."""
    if before == 0:
        raise ValueError("a reduction relative to before = 0 is undefined")
    return float(100.0 * (1.0 - after / before))


def increase(before: float, after: float) -> float:
    """Increase in % from ``before`` to ``after``: ``100 (after/before - 1)``."""
    if before == 0:
        raise ValueError("an increase relative to before = 0 is undefined")
    return float(100.0 * (after / before - 1.0))
