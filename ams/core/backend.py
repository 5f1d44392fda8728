"""A tiny numpy/CasADi switch, so that every model is written once.

Each function dispatches on its arguments: if any is a CasADi symbol or matrix
(``SX``, ``MX``, ``DM``) it uses the CasADi operation, otherwise numpy's. These are the
hot path of every model: they take numbers already checked where they entered the
package and check nothing themselves.
"""

from __future__ import annotations

from typing import Any

import casadi as ca
import numpy as np

_CASADI_TYPES = (ca.SX, ca.MX, ca.DM)


def is_symbolic(*args: Any) -> bool:
    """True if any argument is a CasADi SX/MX/DM object."""
    return any(isinstance(a, _CASADI_TYPES) for a in args)


def sin(x: Any) -> Any:
    """Sine of x (radians), numpy or CasADi."""
    return ca.sin(x) if is_symbolic(x) else np.sin(x)


def cos(x: Any) -> Any:
    """Cosine of x (radians), numpy or CasADi."""
    return ca.cos(x) if is_symbolic(x) else np.cos(x)


def tanh(x: Any) -> Any:
    """Hyperbolic tangent of x, numpy or CasADi."""
    return ca.tanh(x) if is_symbolic(x) else np.tanh(x)


def sqrt(x: Any) -> Any:
    """Square root, numpy or CasADi."""
    return ca.sqrt(x) if is_symbolic(x) else np.sqrt(x)


def atan2(y: Any, x: Any) -> Any:
    """Four-quadrant arctangent of y/x in radians, numpy or CasADi."""
    return ca.atan2(y, x) if is_symbolic(y, x) else np.arctan2(y, x)


def fabs(x: Any) -> Any:
    """Absolute value, numpy or CasADi."""
    return ca.fabs(x) if is_symbolic(x) else np.abs(x)


def where(condition: Any, if_true: Any, if_false: Any) -> Any:
    """Elementwise ``if_true`` where ``condition`` else ``if_false``, numpy or CasADi."""
    if is_symbolic(condition, if_true, if_false):
        return ca.if_else(condition, if_true, if_false)
    return np.where(condition, if_true, if_false)
