"""The drive's controller at 4 kHz (Sec. 2.3, 5.1), kept apart from the plant: it
sees only the encoder count and returns the torque command, so the same object
could drive a real drive (:class:`SpeedController`, ``controller(k, measurement)
-> torque``).

Per sample k: speed estimate from the count (:class:`ams.rig.encoder.SpeedEstimator`),
error ``e = omega_ref[k] - omega_est``, command

    u = T_ff[k] + Kp e + I,      T = clip(u, -T_max, T_max),

and the integrator with back-calculation anti-windup (Astrom and Hagglund):
``I <- I + Ts (Ki e + (T - u) / T_t)``, so that while the command saturates the
integrator is pulled back instead of winding up. Torques in N m, speeds in
rad/s, gains in N m s/rad (Kp) and N m/rad (Ki), times in s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..core.checks import check_instance, check_number, check_vector
from .encoder import Encoder, SpeedEstimator

__all__ = ["PIGains", "SpeedController", "design_gains"]


@dataclass(frozen=True)
class PIGains:
    """Discrete PI speed-loop gains: ``kp`` (N m s/rad), ``ki`` (N m/rad) and the
    anti-windup tracking time ``tracking_time`` (s, back-calculation)."""

    kp: float
    ki: float
    tracking_time: float = 0.01

    def __post_init__(self) -> None:
        check_number("kp (N m s/rad)", self.kp, allow_zero=True)
        check_number("ki (N m/rad)", self.ki, allow_zero=True)
        check_number("tracking_time (s)", self.tracking_time)
        for name in ("kp", "ki"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v >= 0):
                raise ValueError(f"{name} must be a finite gain >= 0, got {v!r}")
        if not (np.isfinite(self.tracking_time) and self.tracking_time > 0):
            raise ValueError(f"tracking_time must be positive (s), got {self.tracking_time!r}")


def design_gains(bandwidth: float, inertia: float, ratio: float = 4.0) -> PIGains:
    """PI gains for a speed loop of crossover ``bandwidth`` Hz on an inertia (kg m^2):
    ``Kp = J omega_c``, integral corner a factor ``ratio`` below the crossover
    (``Ki = Kp omega_c / ratio``), anti-windup tracking time ``T_i = Kp / Ki``."""
    check_number("bandwidth (Hz)", bandwidth)
    check_number("inertia (kg m^2)", inertia)
    check_number("ratio (-)", ratio)
    if not (np.isfinite(bandwidth) and bandwidth > 0):
        raise ValueError(f"bandwidth must be positive (Hz), got {bandwidth!r}")
    if not (np.isfinite(inertia) and inertia > 0):
        raise ValueError(f"inertia must be positive (kg m^2), got {inertia!r}")
    if not (np.isfinite(ratio) and ratio > 0):
        raise ValueError(f"ratio must be positive, got {ratio!r}")
    wc = 2 * math.pi * bandwidth
    kp = inertia * wc
    ki = kp * wc / ratio
    return PIGains(kp=kp, ki=ki, tracking_time=kp / ki)


class SpeedController:
    """PI speed loop + feed-forward torque with saturation and anti-windup.

    ``reference`` and ``feedforward``: (steps,) arrays at the controller rate (rad/s,
    N m). The logs ``torque`` (the command after saturation, what the drive reports
    as measured torque), ``speed`` (the estimate) and ``saturated`` fill as it runs.
    """

    def __init__(self, gains: PIGains, reference: np.ndarray, feedforward: np.ndarray,
                 sample_time: float, torque_limit: float, encoder: Encoder | None = None,
                 cutoff: float = 150.0) -> None:
        check_instance("gains", gains, PIGains)
        reference = check_vector("reference (rad/s)", reference)
        feedforward = check_vector("feedforward (N m)", feedforward, size=reference.size)
        check_number("sample_time (s)", sample_time)
        check_number("torque_limit (N m)", torque_limit)
        if encoder is not None:
            check_instance("encoder", encoder, Encoder)
        ref = np.asarray(reference, dtype=float)
        ff = np.asarray(feedforward, dtype=float)
        if ref.ndim != 1 or ff.shape != ref.shape:
            raise ValueError(f"reference and feedforward must be equal-length vectors, got "
                             f"{ref.shape} and {ff.shape}")
        if not (np.all(np.isfinite(ref)) and np.all(np.isfinite(ff))):
            raise ValueError("reference and feedforward must be finite")
        if not (np.isfinite(torque_limit) and torque_limit > 0):
            raise ValueError(f"torque_limit must be positive (N m), got {torque_limit!r}")
        self.gains = gains
        self.estimator = SpeedEstimator(encoder or Encoder(), sample_time, cutoff)
        self.sample_time = float(sample_time)
        self.torque_limit = float(torque_limit)
        self._ref = ref.tolist()
        self._ff = ff.tolist()
        self.steps = ref.size
        self.reset()

    def reset(self) -> None:
        """Zero the integrator, the estimator and the logs."""
        self.estimator.reset()
        self.integral = 0.0
        self.torque = np.zeros(self.steps)
        self.speed = np.zeros(self.steps)
        self.saturated = np.zeros(self.steps, dtype=bool)

    def __call__(self, k: int, measurement: np.ndarray) -> float:
        """Torque command (N m) at sample k from the encoder count ``measurement[0]``."""
        w = self.estimator.update(float(measurement[0]))
        e = self._ref[k] - w
        g, lim = self.gains, self.torque_limit
        u = self._ff[k] + g.kp * e + self.integral
        t = lim if u > lim else (-lim if u < -lim else u)
        self.integral += self.sample_time * (g.ki * e + (t - u) / g.tracking_time)
        self.torque[k] = t
        self.speed[k] = w
        self.saturated[k] = t != u
        return t
