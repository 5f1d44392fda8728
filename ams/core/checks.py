"""Argument checks of the functions a user calls: each raises an error that names the
parameter, its value and what was expected, before any work is done. Every check takes
``(name, value, ...)`` in that order.

Numbers outside their domain (not finite, wrong sign, out of range, not an integer)
raise ``ValueError``; a value of the wrong type raises :class:`ArgumentTypeError`, which
is both a ``TypeError`` and a ``ValueError`` (so ``except ValueError`` catches every bad
input).
"""

from __future__ import annotations

import math
from collections.abc import Collection
from typing import Any

import numpy as np

#: Largest harmonic order or pole-pair number accepted (a typo guard; far above any spring).
MAX_ORDER = 10**6


class ArgumentTypeError(TypeError, ValueError):
    """An argument of the wrong type (not a number where a number is needed, ...)."""


def _show(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


def check_finite(name: str, value: Any, non_negative: bool = False) -> np.ndarray:
    """``value`` (a number or an array of numbers) as a float array; ``TypeError`` if it
    is not numeric, ``ValueError`` if an entry is not finite (or negative, when
    ``non_negative``)."""
    if isinstance(value, bool | str | bytes) or value is None:
        raise ArgumentTypeError(f"{name} must be a number or an array of numbers, "
                                f"got {_show(value)}")
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ArgumentTypeError(f"{name} must be a number or an array of numbers, "
                        f"got {_show(value)}") from exc
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite, got {_show(value)}")
    if non_negative and np.any(arr < 0):
        raise ValueError(f"{name} must be non-negative, got {_show(value)}")
    return arr


def check_number(name: str, value: Any, positive: bool = True, at_most: float | None = None,
                 allow_zero: bool = False) -> float:
    """``value`` as a float; ``TypeError`` unless it is a real number, ``ValueError``
    unless it is finite, positive (or non-negative with ``allow_zero`` or ``positive``
    False) and, if given, at most ``at_most``."""
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
        raise ArgumentTypeError(f"{name} must be a number, got {_show(value)}")
    x = float(value)
    if not math.isfinite(x):
        raise ValueError(f"{name} must be finite, got {_show(value)}")
    if positive and (x < 0 or (x == 0 and not allow_zero)):
        expected = "non-negative" if allow_zero else "positive"
        raise ValueError(f"{name} must be {expected}, got {_show(value)}")
    if at_most is not None and x > at_most:
        raise ValueError(f"{name} must be at most {at_most:g}, got {_show(value)}")
    return x


def check_integer(name: str, value: Any, low: int | None = None, high: int | None = None) -> int:
    """``value`` as an int; ``TypeError`` unless it is a real number, ``ValueError``
    unless it is a finite integer in ``[low, high]``."""
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
        raise ArgumentTypeError(f"{name} must be an integer, got {_show(value)}")
    if not math.isfinite(value) or value != int(value):
        raise ValueError(f"{name} must be an integer, got {_show(value)}")
    n = int(value)
    if (low is not None and n < low) or (high is not None and n > high):
        span = f"in [{low if low is not None else '-inf'}, {high if high is not None else 'inf'}]"
        raise ValueError(f"{name} must be an integer {span}, got {_show(value)}")
    return n


def check_choice(name: str, value: Any, options: Collection) -> Any:
    """``value`` if it is one of ``options``; ``ValueError`` otherwise (a bool is not taken
    for 1 or 0 unless ``options`` hold a bool)."""
    try:
        ok = value in options and (not isinstance(value, bool | np.bool_)
                                   or any(isinstance(o, bool | np.bool_) for o in options))
    except TypeError:
        ok = False
    if not ok:
        raise ValueError(f"{name} must be one of {sorted(map(str, options))}, got {_show(value)}")
    return value


def check_instance(name: str, value: Any, kind: type | tuple[type, ...]) -> Any:
    """``value`` if it is an instance of ``kind``; :class:`ArgumentTypeError` otherwise."""
    if not isinstance(value, kind):
        names = " or ".join(k.__name__ for k in (kind if isinstance(kind, tuple) else (kind,)))
        raise ArgumentTypeError(f"{name} must be a {names}, got {_show(value)}")
    return value


def check_bool(name: str, value: Any) -> bool:
    """``value`` if it is a bool (or numpy bool); :class:`ArgumentTypeError` otherwise."""
    if not isinstance(value, bool | np.bool_):
        raise ArgumentTypeError(f"{name} must be True or False, got {_show(value)}")
    return bool(value)


def check_vector(name: str, value: Any, size: int | None = None, min_size: int = 1,
                 non_negative: bool = False, bound: float | None = None) -> np.ndarray:
    """``value`` as a finite 1-D float array (of ``size`` entries, if given, else at
    least ``min_size``; within +-``bound``, if given: a guard against unit slips); errors
    as :func:`check_finite`, and ``ValueError`` naming the shape or the bound expected."""
    arr = check_finite(name, value, non_negative)
    if arr.ndim != 1 or (size is not None and arr.size != size) or arr.size < min_size:
        want = f"{size} entries" if size is not None else f"at least {min_size} entries"
        raise ValueError(f"{name} must be a vector of {want}, got shape {arr.shape}")
    if bound is not None and np.max(np.abs(arr)) > bound:
        raise ValueError(f"{name} must stay within +-{bound:g}, got a largest |value| of "
                         f"{np.max(np.abs(arr)):.3g}")
    return arr


def check_sequence(name: str, value: Any, kind: type | tuple[type, ...],
                   min_size: int = 1) -> list:
    """``value`` as a list of at least ``min_size`` instances of ``kind`` (a list or
    tuple); :class:`ArgumentTypeError` naming ``name`` otherwise."""
    if not isinstance(value, list | tuple):
        raise ArgumentTypeError(f"{name} must be a list or tuple, got {_show(value)}")
    if len(value) < min_size:
        raise ValueError(f"{name} must hold at least {min_size} entries, got {len(value)}")
    for i, item in enumerate(value):
        check_instance(f"{name}[{i}]", item, kind)
    return list(value)
