"""Angle helpers (radians)."""

from __future__ import annotations


def wrap(angle: float, period: float) -> float:
    """``angle`` (rad) wrapped into ``[-period/2, period/2)``."""
    return float((angle + period / 2) % period - period / 2)
