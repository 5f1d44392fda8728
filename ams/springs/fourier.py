"""Fourier decomposition of a desired spring torque into sinusoidal units (Sec. 2.1).

The paper shapes a spring by "Fourier decomposition of the desired
characteristic, combining several springs with sinusoidal characteristics into a
single assembly". Given samples of a periodic torque over one revolution, this
module finds the units ``A_n sin(n (theta + phi_n))`` that realise it, by
weighted least squares on the Fourier basis. The weights are the periodic
trapezoid rule, so non-uniform samples give the L2 projection, and uniform ones
reproduce the discrete Fourier transform exactly.

A spring is conservative: over a revolution it cannot deliver a mean torque.
The mean of the target is therefore reported as ``mean`` (and warned about when
it is not negligible), never dropped silently.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from ..core.checks import MAX_ORDER, check_finite, check_integer, check_number
from .inertia import DEFAULT_ENERGY_READING, magnet_energy, rotor_inertia
from .series import FourierSeriesSpring
from .sine import check_order

TWO_PI = 2 * np.pi
#: Largest design matrix :func:`basis` builds (entries).
MAX_BASIS_ENTRIES = 10**8


class MeanTorqueWarning(UserWarning):
    """The target torque has a mean that no spring can deliver."""


@dataclass(frozen=True)
class FourierDecomposition:
    """Sinusoidal units of a periodic torque.

    orders: 1..K; amplitudes: N m (>= 0); phases: rad, mechanical, so that unit n is
    ``A_n sin(n (theta + phi_n))`` with ``phi_n`` in ``[-pi/n, pi/n)``; mean: N m, the
    part no spring can deliver; period: rad of shaft angle (2 pi for a revolution);
    residual_rms: N m, RMS misfit of mean + all K units on the samples.
    """

    orders: np.ndarray
    amplitudes: np.ndarray
    phases: np.ndarray
    mean: float
    period: float
    residual_rms: float


def _prepare(theta, torque, period: float) -> tuple[np.ndarray, np.ndarray]:
    theta = check_finite("theta (rad)", theta)
    torque = check_finite("torque (N m)", torque)
    check_number("period (rad)", period)
    if theta.ndim != 1 or torque.ndim != 1 or theta.shape != torque.shape:
        raise ValueError(
            f"theta and torque must be 1-D of equal length, got {theta.shape} and {torque.shape}"
        )
    if theta.size == 0:
        raise ValueError("theta is empty: give samples over one revolution")
    if not (np.all(np.isfinite(theta)) and np.all(np.isfinite(torque))):
        raise ValueError("theta and torque must be finite")
    if not (np.isfinite(period) and period > 0):
        raise ValueError(f"period must be positive and finite, got {period!r}")
    span = theta.max() - theta.min()
    tol = 1e-9 * period
    if span > period + tol:
        raise ValueError(
            f"theta spans {span:.6g} rad, more than one period ({period:.6g} rad)"
        )
    wrapped = np.mod(theta - theta.min(), period)
    wrapped[wrapped > period - tol] = 0.0
    order = np.argsort(wrapped, kind="stable")
    wrapped, values = wrapped[order], torque[order]
    keep = np.ones(wrapped.size, dtype=bool)
    same = np.diff(wrapped) <= tol
    scale = max(np.max(np.abs(torque)), 1e-300)
    for i in np.flatnonzero(same):
        if abs(values[i + 1] - values[i]) > 1e-6 * scale:
            raise ValueError(
                "torque samples are not periodic: the same angle (mod the period) "
                f"carries {values[i]:.6g} and {values[i + 1]:.6g} N m"
            )
        keep[i + 1] = False
    return wrapped[keep] + theta.min(), values[keep]


def _weights(theta: np.ndarray, period: float) -> tuple[np.ndarray, float]:
    gaps = np.diff(np.append(theta, theta[0] + period))
    weights = 0.5 * (gaps + np.roll(gaps, 1))
    return weights / period, float(gaps.max())


def max_resolvable_order(theta, period: float = TWO_PI) -> int:
    """Highest order the samples resolve: the largest K with ``max gap < period / (2K)``
    (angles and period in rad; for N uniform samples, ``floor((N-1)/2)``)."""
    return _max_order(_prepare(theta, np.zeros(np.size(theta)), period)[0], period)


def _max_order(th: np.ndarray, period: float) -> int:
    _, gap = _weights(th, period)
    k = int(np.floor(period / (2 * gap)))
    if period / (2 * gap) - k < 1e-9:
        k -= 1
    return max(k, 0)


def basis(theta, max_order: int) -> np.ndarray:
    """Design matrix ``[1, cos(theta), sin(theta), ..., cos(K theta), sin(K theta)]``
    at shaft angles theta (rad), shape (len(theta), 2K + 1)."""
    theta = check_finite("theta (rad)", theta)
    max_order = check_integer("max_order", max_order, 0, MAX_ORDER)
    if theta.size * (2 * max_order + 1) > MAX_BASIS_ENTRIES:
        raise ValueError(f"basis of {theta.size} x {2 * max_order + 1} entries is too large "
                         f"(max_order = {max_order})")
    n = np.arange(1, max_order + 1)
    arg = theta[:, None] * n[None, :]
    cols = np.empty((theta.size, 2 * max_order + 1))
    cols[:, 0] = 1.0
    cols[:, 1::2] = np.cos(arg)
    cols[:, 2::2] = np.sin(arg)
    return cols


def decompose(
    theta,
    torque,
    max_order: int | None = None,
    period: float = TWO_PI,
    warn_mean: float = 0.01,
) -> FourierDecomposition:
    """Decompose a periodic torque (N m) sampled at shaft angles theta (rad) into
    sinusoidal units of orders 1..max_order (Sec. 2.1; each unit is Eq. 1).

    Samples may be non-uniform and in any order; a duplicate closing sample
    (``theta + period``) is dropped if it carries the same torque and rejected
    otherwise. ``max_order`` defaults to the highest order the largest gap
    safely resolves (``max_resolvable_order``); a higher one is accepted while the
    least-squares problem stays well conditioned.
    A mean larger than ``warn_mean`` times the peak absolute torque triggers a
    ``MeanTorqueWarning``: it is kept in the result, since no spring delivers it.
    Raises ``ValueError`` for empty, non-finite or non-periodic samples, or an order
    the samples cannot resolve.
    """
    th, values = _prepare(theta, torque, period)
    check_number("warn_mean", warn_mean, allow_zero=True)
    k_max = _max_order(th, period)
    if max_order is None:
        max_order = k_max
        if max_order < 1:
            _, gap = _weights(th, period)
            if th.size >= 3:
                raise ValueError(
                    f"the samples leave a gap of {gap:.4g} rad of the {period:.4g} rad period "
                    f"uncovered (they span {period - gap:.4g} rad): no order can be "
                    "resolved; give samples over the whole revolution")
            raise ValueError("too few samples: at least 3 distinct angles are needed")
    max_order = check_order(max_order, "max_order")
    if th.size < 2 * max_order + 1:
        raise ValueError(
            f"max_order {max_order} needs at least {2 * max_order + 1} distinct samples, "
            f"got {th.size}"
        )
    weights, _ = _weights(th, period)
    scale = TWO_PI / period
    design = basis(scale * th, max_order)
    root_w = np.sqrt(weights)
    q, r = np.linalg.qr(design * root_w[:, None])
    singular = np.linalg.svd(r, compute_uv=False)  # same as those of the weighted design
    if singular[-1] < 1e-8 * singular[0]:
        raise ValueError(
            f"these samples do not resolve order {max_order} over the period {period:g} rad "
            f"(the least-squares problem is singular); give more samples, a lower order "
            f"(at most {k_max} is safe) or the right period"
        )
    coef = np.linalg.solve(r, q.T @ (values * root_w))
    a, b = coef[1::2], coef[2::2]
    orders = np.arange(1, max_order + 1)
    amplitudes = np.hypot(a, b)
    electrical = np.arctan2(a, b)  # A sin(n x + e) = A sin e cos nx + A cos e sin nx
    # Mechanical phase in units of the shaft angle, wrapped to [-p/n, p/n) of the period.
    phases = electrical / (orders * scale)
    half = period / (2 * orders)
    phases = np.mod(phases + half, 2 * half) - half
    residual = values - design @ coef
    mean = float(coef[0])
    peak = float(np.max(np.abs(values)))
    if peak > 0 and abs(mean) > warn_mean * peak:
        warnings.warn(
            f"the target has a mean torque of {mean:.4g} N m ({100 * abs(mean) / peak:.1f} % "
            "of its peak); a spring cannot deliver it over a revolution (kept as .mean)",
            MeanTorqueWarning,
            stacklevel=2,
        )
    return FourierDecomposition(
        orders=orders,
        amplitudes=amplitudes,
        phases=phases,
        mean=mean,
        period=float(period),
        residual_rms=float(np.sqrt(np.sum(weights * residual**2))),
    )


def ranked_orders(decomposition: FourierDecomposition) -> np.ndarray:
    """Indices of the units, largest amplitude (N m) first (ties: lower order first)."""
    return _ranked(decomposition)


def _ranked(decomposition: FourierDecomposition, n_units: int | None = None) -> np.ndarray:
    idx = np.lexsort((decomposition.orders, -decomposition.amplitudes))
    return idx if n_units is None else idx[:check_integer("n_units", n_units, 0, idx.size)]


def units(decomposition: FourierDecomposition, n_units: int | None = None
          ) -> tuple[FourierSeriesSpring, np.ndarray]:
    """The ``n_units`` largest units (all if None), by order, as a polar Fourier series:
    the spring kind and its design ``(A_1, phi_1, A_2, phi_2, ...)`` (N m, rad).

    Keeping the largest amplitudes minimises the L2 truncation error (Parseval).
    Only defined for a period of 2 pi (one revolution of the shaft); at least one unit.
    """
    if not np.isclose(decomposition.period, TWO_PI):
        raise ValueError("units() needs a decomposition over one revolution (period 2 pi)")
    idx = np.sort(_ranked(decomposition, n_units))
    if idx.size == 0:
        raise ValueError("n_units must be at least 1 for a spring, got 0")
    design = np.ravel(np.column_stack([decomposition.amplitudes[idx],
                                       decomposition.phases[idx]]))
    orders = tuple(int(n) for n in decomposition.orders[idx])
    return FourierSeriesSpring(orders, polar=True), design


def reconstruct(
    theta, decomposition: FourierDecomposition, n_units: int | None = None,
    include_mean: bool = True,
) -> np.ndarray:
    """Torque in N m at theta (rad) of the ``n_units`` largest units (all if None),
    plus the mean if ``include_mean``."""
    theta = check_finite("theta (rad)", theta)
    return _reconstruct(theta, decomposition, n_units, include_mean)


def _reconstruct(theta: np.ndarray, decomposition: FourierDecomposition, n_units: int | None,
                 include_mean: bool = True) -> np.ndarray:
    idx = _ranked(decomposition, n_units)
    scale = TWO_PI / decomposition.period
    n = decomposition.orders[idx]
    arg = scale * n[None, :] * (theta.reshape(-1, 1) + decomposition.phases[idx][None, :])
    total = np.sin(arg) @ decomposition.amplitudes[idx]
    total = total.reshape(theta.shape)
    return total + decomposition.mean if include_mean else total


def truncation_error(decomposition: FourierDecomposition, theta, torque) -> np.ndarray:
    """RMS error in N m of the mean plus the k largest units against the target,
    for k = 0..K (quadrature-weighted over the samples); entry k is k units."""
    th, values = _prepare(theta, torque, decomposition.period)
    weights, _ = _weights(th, decomposition.period)
    k_all = decomposition.orders.size
    errors = np.empty(k_all + 1)
    for k in range(k_all + 1):
        misfit = values - _reconstruct(th, decomposition, k)
        errors[k] = np.sqrt(np.sum(weights * misfit**2))
    return errors


def unit_energies(
    decomposition: FourierDecomposition, reading: str | None = None
) -> dict[str, np.ndarray]:
    """Magnet energy (J, Eq. 6's ``E_magnet``) and rotor inertia (kg m^2, Eq. 6) that
    each unit would need, by order."""
    reading = DEFAULT_ENERGY_READING if reading is None else reading
    energy = np.array([
        magnet_energy(a, int(n), reading)
        for n, a in zip(decomposition.orders, decomposition.amplitudes, strict=True)
    ])
    inertia = np.array([
        rotor_inertia(a, int(n), reading)
        for n, a in zip(decomposition.orders, decomposition.amplitudes, strict=True)
    ])
    return {"orders": decomposition.orders.copy(), "energy": energy, "inertia": inertia}
