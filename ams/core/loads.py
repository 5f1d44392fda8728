"""A general one-degree-of-freedom periodic load on the drive shaft (the machine
design tool's mechanism), and smooth Coulomb friction.

A reciprocating machine driven by one shaft (a slider-crank press, a cam follower,
a four-bar) reduces, with its kinematics eliminated, to what the shaft feels over
one of its revolutions at shaft angle ``theta`` (rad):

* the reflected inertia ``J(theta)`` in kg m^2 (the load's kinetic energy is
  ``J(theta) omega^2 / 2``),
* a process torque ``T_load(theta)`` in N m, exerted by the load on the shaft,
  positive in the sense of rotation (a press's forming force gives a negative pulse),
* a reflected viscous friction ``c(theta)`` in N m s/rad.

Lagrange's equation of the shaft then holds the term ``-J'(theta) omega^2 / 2``
(the reduced drivetrain model, :func:`ams.drivetrain.model.reduced_terms`); for the
four-bar ``J = J_l r^2`` and it is the paper's ``-J_l r r' omega^2``.

:class:`TableLoad` holds the three quantities sampled on a uniform grid
``theta_k = 2 pi k / n`` (k = 0..n-1); :func:`evaluate` is its truncated Fourier
series with ``harmonics`` terms (the least-squares fit on the grid, exact
periodicity, and ``J'`` differentiated from the same series), written once for
numpy and CasADi (the cosines and sines of k theta by the Chebyshev recurrence,
two trigonometric calls per evaluation). SI units, angles in rad.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from . import backend as bk
from . import limits
from .checks import ArgumentTypeError, check_finite, check_integer, check_number

#: Fewest samples of one revolution a table may have.
MIN_SAMPLES = 16


def grid(n: int) -> np.ndarray:
    """The table's shaft angles ``2 pi k / n``, k = 0..n-1 (rad)."""
    return 2 * np.pi * np.arange(n) / n


@dataclass(frozen=True)
class TableLoad:
    """A periodic load over one shaft revolution on the grid :func:`.loads.grid`: ``inertia``
    J (kg m^2, >= 0; a slider's is 0 at its dead centres), ``torque`` T_load (N m),
    ``damping`` c (N m s/rad, >= 0), each a tuple of n samples (at most
    :data:`~ams.core.limits.MAX_TABLE_ROWS`); ``harmonics`` of the Fourier fit (1 <=
    harmonics < n/2), which must follow every column within
    :data:`~ams.core.limits.FIT_RESIDUAL_SHARE` of its range
    (:func:`~ams.core.limits.check_fit`: the load is periodic and the harmonics suffice)."""

    inertia: tuple[float, ...]
    torque: tuple[float, ...]
    damping: tuple[float, ...]
    harmonics: int

    def __post_init__(self) -> None:
        for name in ("inertia", "torque", "damping"):
            value = getattr(self, name)
            if not isinstance(value, tuple | list | np.ndarray):
                raise ArgumentTypeError(f"table {name} must be a tuple of samples, got {value!r}")
        n = len(self.inertia)
        limits.check_count("table samples", n, limits.MAX_TABLE_ROWS,
                           "the OCP sees only the Fourier fit; resample the table")
        if n < MIN_SAMPLES:
            raise ValueError(f"table: inertia has {n} samples, need at least {MIN_SAMPLES} "
                             "over one revolution")
        for name in ("torque", "damping"):
            if len(getattr(self, name)) != n:
                raise ValueError(f"table: {name} has {len(getattr(self, name))} samples, "
                                 f"inertia has {n}")
        for name, value, non_negative in (("inertia (kg m^2)", self.inertia, True),
                                          ("torque (N m)", self.torque, False),
                                          ("damping (N m s/rad)", self.damping, True)):
            _name_bad_row(f"table {name}", value)
            check_finite(f"table {name}", value, non_negative)
        check_integer("harmonics", self.harmonics, 1, (n - 1) // 2)
        theta = grid(n)
        for name, value in (("inertia", self.inertia), ("torque", self.torque),
                            ("damping", self.damping)):
            ((fit, _),) = _series(theta, [fourier_coefficients(value, self.harmonics)])
            limits.check_fit(name, np.asarray(value, dtype=float), fit, self.harmonics)

    @property
    def samples(self) -> int:
        """Number of samples n."""
        return len(self.inertia)


def _name_bad_row(name: str, value: Any) -> None:
    """``ValueError`` naming the first sample (row, from 0) that is not a finite number."""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        return  # check_finite names the type
    bad = np.flatnonzero(~np.isfinite(arr.ravel()))
    if bad.size:
        k = int(bad[0])
        raise ValueError(f"{name}: row {k} (angle {2 * np.pi * k / arr.size:.4g} rad) is "
                         f"{float(arr.ravel()[k])!r}, not a finite number ({bad.size} such rows)")


@dataclass(frozen=True)
class Coulomb:
    """Smooth Coulomb friction on the drive shaft, ``-torque tanh(omega / speed)``:
    ``torque`` in N m (>= 0), ``speed`` the smoothing speed in rad/s (> 0)."""

    torque: float
    speed: float

    def __post_init__(self) -> None:
        check_number("coulomb torque (N m)", self.torque, allow_zero=True)
        check_number("coulomb speed (rad/s)", self.speed)


def coulomb_torque(omega: Any, friction: Coulomb | None) -> Any:
    """Friction torque on the shaft in N m at speed omega (rad/s): ``-T_c tanh(omega /
    omega_s)`` (0 if ``friction`` is None)."""
    if friction is None:
        return 0.0 * omega
    return -friction.torque * bk.tanh(omega / friction.speed)


@dataclass(frozen=True)
class LoadTerms:
    """The load at some shaft angles: ``inertia`` J (kg m^2), ``slope`` dJ/dtheta
    (kg m^2/rad), ``torque`` T_load (N m), ``damping`` c (N m s/rad)."""

    inertia: Any
    slope: Any
    torque: Any
    damping: Any


def fourier_coefficients(samples: Any, harmonics: int) -> tuple[float, np.ndarray, np.ndarray]:
    """``(a0, a, b)`` of ``a0 + sum_k a_k cos(k theta) + b_k sin(k theta)``, k = 1..
    harmonics, fitted by least squares to samples on :func:`.loads.grid` (the truncated DFT;
    the coefficients have the samples' unit, theta in rad)."""
    y = np.asarray(samples, dtype=float)
    c = np.fft.rfft(y) / y.size
    return float(c[0].real), 2 * c[1:harmonics + 1].real, -2 * c[1:harmonics + 1].imag


def _series(theta: Any, coefficients: list[tuple[float, np.ndarray, np.ndarray]]
            ) -> list[tuple[Any, Any]]:
    """Value and derivative (per rad) at theta of each Fourier series."""
    c1, s1 = bk.cos(theta), bk.sin(theta)
    m = coefficients[0][1].size
    out = [[a0 + 0.0 * theta, 0.0 * theta] for a0, _, _ in coefficients]
    c_prev, s_prev, c_k, s_k = 1.0 + 0.0 * theta, 0.0 * theta, c1, s1
    for k in range(1, m + 1):
        for (_, a, b), acc in zip(coefficients, out, strict=True):
            acc[0] = acc[0] + a[k - 1] * c_k + b[k - 1] * s_k
            acc[1] = acc[1] + k * (b[k - 1] * c_k - a[k - 1] * s_k)
        c_prev, s_prev, c_k, s_k = c_k, s_k, 2 * c1 * c_k - c_prev, 2 * c1 * s_k - s_prev
    return [(v, d) for v, d in out]


def evaluate(table: TableLoad, theta: Any) -> LoadTerms:
    """J, dJ/dtheta, T_load and c of the table's Fourier fit at shaft angle theta (rad;
    numpy array or CasADi symbol)."""
    m = table.harmonics
    coefs = [fourier_coefficients(v, m) for v in (table.inertia, table.torque, table.damping)]
    (j, dj), (t, _), (c, _) = _series(theta, coefs)
    return LoadTerms(inertia=j, slope=dj, torque=t, damping=c)
