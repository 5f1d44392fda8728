"""Angle helpers (radians)."""

from __future__ import annotations

from .checks import check_number

__all__ = ["wrap"]


def wrap(angle: float, period: float) -> float:
    """``angle`` (rad) wrapped into ``[-period/2, period/2)``."""
    check_number("angle (rad)", angle, positive=False)
    check_number("period (rad)", period)
    return float((angle + period / 2) % period - period / 2)
