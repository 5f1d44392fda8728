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

from ..core.checks import check_number
from .encoder import Encoder, SpeedEstimator


@dataclass(frozen=True)
class PIGains:
    """Discrete PI speed-loop gains: ``kp`` (N m s/rad), ``ki`` (N m/rad) and the
    anti-windup tracking time ``tracking_time`` (s, back-calculation)."""

    kp: float
    ki: float
    tracking_time: float = 0.01

    def __post_init__(self) -> None:
        for name, value, allow_zero in (("kp (N m s/rad)", self.kp, True),
                                        ("ki (N m/rad)", self.ki, True),
                                        ("tracking_time (s)", self.tracking_time, False)):
            check_number(name, value, allow_zero=allow_zero)


def design_gains(bandwidth: float, inertia: float, ratio: float = 4.0) -> PIGains:
    """PI gains for a speed loop of crossover ``bandwidth`` Hz on an inertia (kg m^2):
    ``Kp = J omega_c``, integral corner a factor ``ratio`` below the crossover
    (``Ki = Kp omega_c / ratio``), anti-windup tracking time ``T_i = Kp / Ki``."""
    for name, value in (("bandwidth (Hz)", bandwidth), ("inertia (kg m^2)", inertia),
                        ("ratio (-)", ratio)):
        check_number(name, value)
    wc = 2 * math.pi * bandwidth
    kp = inertia * wc
    ki = kp * wc / ratio
    return PIGains(kp=kp, ki=ki, tracking_time=kp / ki)


class SpeedController:
    """PI speed loop + feed-forward torque with saturation and anti-windup.

    ``reference`` and ``feedforward``: (steps,) arrays at the controller rate (rad/s,
    N m). The logs ``torque`` (the command after saturation, what the drive reports
    as measured torque), ``speed`` (the estimate) and ``saturated`` fill as it runs.
    Built by :func:`.run_rig` from checked settings and signals.
    """

    def __init__(self, gains: PIGains, reference: np.ndarray, feedforward: np.ndarray,
                 sample_time: float, torque_limit: float, encoder: Encoder | None = None,
                 cutoff: float = 150.0) -> None:
        ref = np.asarray(reference, dtype=float)
        ff = np.asarray(feedforward, dtype=float)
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
