"""The experiment's drive cycle (Sec. 5.1): ramp from rest to the regime speed
within a quarter rotation, run at that speed, ramp down likewise; eight rotations
in all; +-10 % speed band.

The non-optimised reference of the benchmark is the cycle's "linear segments":
constant acceleration over the ramp time ``t_r = 2 ramp_angle / omega`` (a ramp at
constant acceleration to omega covers ``omega t_r / 2`` of crank angle), constant
speed, constant deceleration. The whole cycle then lasts ``2 t_r + (E - 2
ramp_angle) / omega`` with ``E = 2 pi revolutions``: for a quarter-rotation ramp
exactly the OCP's horizon of (revolutions + 1/2) periods. SI units, angles in rad.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..core.checks import check_number


@dataclass(frozen=True)
class DriveCycle:
    """Regime speed ``rpm``, ``revolutions`` in all, ramps within ``ramp_fraction`` of
    a rotation, speed band +-``tolerance`` (fraction of the regime speed)."""

    rpm: float
    revolutions: float = 8.0
    ramp_fraction: float = 0.25
    tolerance: float = 0.1

    def __post_init__(self) -> None:
        for name, value, allow_zero in (("rpm (RPM)", self.rpm, False),
                                        ("revolutions", self.revolutions, False),
                                        ("ramp_fraction (of a rotation)", self.ramp_fraction,
                                         False),
                                        ("tolerance (fraction)", self.tolerance, True)):
            check_number(name, value, allow_zero=allow_zero)
        if not self.revolutions > 2 * self.ramp_fraction:
            raise ValueError(f"revolutions = {self.revolutions!r} is shorter than the two ramps "
                             f"(2 x ramp_fraction = 2 x {self.ramp_fraction} rotation): the "
                             "cycle must be longer")
        if not 0 <= self.tolerance < 1:
            raise ValueError(f"tolerance must be in [0, 1), got {self.tolerance!r}")

    @property
    def mean_speed(self) -> float:
        """Regime speed in rad/s."""
        return self.rpm * 2 * math.pi / 60.0

    @property
    def ramp_angle(self) -> float:
        """Crank angle of one ramp in rad."""
        return 2 * math.pi * self.ramp_fraction

    @property
    def ramp_time(self) -> float:
        """Duration of one ramp in s (constant acceleration)."""
        return 2 * self.ramp_angle / self.mean_speed

    @property
    def duration(self) -> float:
        """Duration of the whole cycle in s."""
        end = 2 * math.pi * self.revolutions
        return 2 * self.ramp_time + (end - 2 * self.ramp_angle) / self.mean_speed

    def linear_reference(self, time: np.ndarray) -> np.ndarray:
        """The linear-segment speed reference (rad/s) at ``time`` (s)."""
        t = np.asarray(time, dtype=float)
        shape = np.minimum.reduce([np.ones_like(t), t / self.ramp_time,
                                   (self.duration - t) / self.ramp_time])
        return self.mean_speed * np.clip(shape, 0.0, 1.0)
