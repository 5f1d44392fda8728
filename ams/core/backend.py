"""A tiny numpy/CasADi switch, so that every model is written once.

Each function dispatches on its arguments: if any is a CasADi symbol or matrix
(``SX``, ``MX``, ``DM``) it uses the CasADi operation, otherwise numpy's.
"""

from __future__ import annotations

from typing import Any

import casadi as ca
import numpy as np

from .checks import check_finite

__all__ = [
    "atan2", "cos", "fabs", "is_symbolic", "sin", "sqrt", "tanh", "where",
]

_CASADI_TYPES = (ca.SX, ca.MX, ca.DM)


def is_symbolic(*args: Any) -> bool:
    """True if any argument is a CasADi SX/MX/DM object."""
    return any(isinstance(a, _CASADI_TYPES) for a in args)


def sin(x: Any) -> Any:
    """Sine of x (radians), numpy or CasADi."""
    return ca.sin(x) if is_symbolic(x) else np.sin(_finite(x, "x"))


def cos(x: Any) -> Any:
    """Cosine of x (radians), numpy or CasADi."""
    return ca.cos(x) if is_symbolic(x) else np.cos(_finite(x, "x"))


def tanh(x: Any) -> Any:
    """Hyperbolic tangent of x, numpy or CasADi."""
    return ca.tanh(x) if is_symbolic(x) else np.tanh(_finite(x, "x"))


def sqrt(x: Any) -> Any:
    """Square root, numpy or CasADi (numbers must be >= 0)."""
    return ca.sqrt(x) if is_symbolic(x) else np.sqrt(_finite(x, "x", non_negative=True))


def atan2(y: Any, x: Any) -> Any:
    """Four-quadrant arctangent of y/x in radians, numpy or CasADi."""
    return ca.atan2(y, x) if is_symbolic(y, x) else np.arctan2(_finite(y, "y"), _finite(x, "x"))


def fabs(x: Any) -> Any:
    """Absolute value, numpy or CasADi."""
    return ca.fabs(x) if is_symbolic(x) else np.abs(_finite(x, "x"))


def where(condition: Any, if_true: Any, if_false: Any) -> Any:
    """Elementwise ``if_true`` where ``condition`` else ``if_false``, numpy or CasADi."""
    if is_symbolic(condition, if_true, if_false):
        return ca.if_else(condition, if_true, if_false)
    try:
        return np.where(condition, _finite(if_true, "if_true"), _finite(if_false, "if_false"))
    except ValueError as exc:
        raise ValueError(f"condition, if_true and if_false must broadcast together: {exc}") from exc


def _finite(x: Any, name: str, non_negative: bool = False) -> Any:
    """``x`` itself, after checking that its numbers are finite (and non-negative)."""
    check_finite(name, x, non_negative)
    return x
