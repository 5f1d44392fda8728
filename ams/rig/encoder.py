"""The rig's position sensor and the drive's speed estimate (Sec. 2.3: an
incremental encoder of 8192 counts per revolution read at 4 kHz).

:class:`Encoder` quantises the motor angle to whole counts (what the drive reads);
:class:`SpeedEstimator` turns the counts into a speed as a drive does: the
backward difference of the count over one sample, low-pass filtered by a
first-order (exponential) filter of cutoff ``cutoff`` Hz, discretised exactly
(``a = 1 - exp(-2 pi f_c Ts)``). Angles in rad, speeds in rad/s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

DEFAULT_CPR = 8192


@dataclass(frozen=True)
class Encoder:
    """Incremental encoder with ``cpr`` counts per revolution, zeroed at t = 0 (built by
    :func:`.run_rig` from the checked :class:`~ams.rig.run.RigSettings`)."""

    cpr: int = DEFAULT_CPR

    @property
    def resolution(self) -> float:
        """Angle of one count in rad."""
        return 2 * math.pi / self.cpr

    def count(self, theta: float) -> float:
        """Whole counts (as a float) at motor angle theta (rad): floor(theta / resolution)."""
        return float(math.floor(theta / self.resolution))

    def counts(self, theta: np.ndarray) -> np.ndarray:
        """Vectorised :meth:`count`."""
        return np.floor(np.asarray(theta, dtype=float) / self.resolution)


@dataclass
class SpeedEstimator:
    """Speed from encoder counts: difference over one sample of ``sample_time`` s,
    then a first-order low-pass of ``cutoff`` Hz. Call :meth:`update` once per
    sample with the count; :meth:`reset` before a run. Built by the controller from
    checked settings (:class:`ams.rig.run.RigSettings` keeps ``cutoff`` below the
    Nyquist frequency ``0.5 / sample_time``)."""

    encoder: Encoder
    sample_time: float
    cutoff: float = 150.0

    def __post_init__(self) -> None:
        self.gain = 1.0 - math.exp(-2 * math.pi * self.cutoff * self.sample_time)
        self._scale = self.encoder.resolution / self.sample_time
        self.reset()

    def reset(self, count: float = 0.0, speed: float = 0.0) -> None:
        """Start from ``count`` at ``speed`` rad/s."""
        self._last = count
        self.speed = speed

    def update(self, count: float) -> float:
        """The filtered speed estimate (rad/s) after reading ``count``."""
        raw = (count - self._last) * self._scale
        self._last = count
        self.speed += self.gain * (raw - self.speed)
        return self.speed
