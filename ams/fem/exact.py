"""Exact (per-harmonic) field and torque of concentric annuli with linear materials.

If the permeability is uniform in each annulus ``R_j < r < R_{j+1}`` and the remanence's
polar components depend on the angle only (radial, parallel or Halbach-like magnets that
are annular sectors), the vector potential is a Fourier series
``A = sum_k A_k(r) exp(i k theta)`` and in each annulus::

    A_k'' + A_k'/r - k^2 A_k / r^2 = S_k / r,     S_k = i k b_{r,k} - b_{theta,k},

(from ``curl(nu (B - Br)) = 0``), with the solution::

    A_k = alpha_j (r/R_{j+1})^k + beta_j (R_j/r)^k + P_k(r),
    P_k = S_k r / (1 - k^2)  (k != 1),   P_1 = (S_1/2) r ln r.

``A`` and ``H_theta = -nu (A' + b_theta)`` are continuous across the circles and
``A = 0`` on the two boundary circles (as in the FE model): a ``2m x 2m`` linear system per
harmonic, solved for all harmonics at once. The torque then follows from the Maxwell stress
on a circle in an air annulus, ``T = (2 pi r^2/mu0) sum_k 2 Re(B_{r,k} conj(B_{theta,k}))``
(N m/m). Rotating the rotor by ``theta`` multiplies its sources by ``exp(-i k theta)``.
This is the verification reference of :mod:`ams.fem`; it raises ``ValueError`` if
the geometry is not made of such annuli (mixed permeability in one annulus, B-H iron).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .geometry import Magnet, Part, SpringGeometry, unique_radii
from .materials import MU0, BHCurve, LinearMaterial


@dataclass(frozen=True)
class Annuli:
    """The geometry as annuli: ``radii`` (m+1,) in m, ``mu_r`` (m,), and for each annulus the
    rotor's and the stator's magnets inside it (``rotor_mag``, ``stator_mag``)."""

    radii: np.ndarray
    mu_r: np.ndarray
    rotor_mag: tuple[tuple[Magnet, ...], ...]
    stator_mag: tuple[tuple[Magnet, ...], ...]


def _annulus_mu(part: Part, r1: float, r2: float) -> tuple[float, tuple[Magnet, ...]]:
    rm = 0.5 * (r1 + r2)
    iron = part.iron is not None and part.iron_r_in < rm < part.iron_r_out
    if iron and isinstance(part.iron, BHCurve):
        raise ValueError("the exact solution needs linear materials; the iron has a B-H curve")
    fill = part.iron.mu_r if iron and isinstance(part.iron, LinearMaterial) else 1.0
    mags = tuple(m for m in part.magnets if m.r_in < rm < m.r_out)
    cover = sum(m.arc for m in mags)
    mus = {m.material.mu_r for m in mags}
    if len(mus) > 1:
        raise ValueError(f"annulus {r1}..{r2} m: magnets of different permeability")
    if mags and cover >= 2 * np.pi * (1 - 1e-12):
        return mags[0].material.mu_r, mags
    if mags and abs(mags[0].material.mu_r - fill) > 1e-12:
        raise ValueError(
            f"annulus {r1}..{r2} m mixes magnets (mu_r={mags[0].material.mu_r}) and a filler of "
            f"mu_r={fill}: no exact per-harmonic solution (use mu_r = filler or full rings)")
    return fill, mags


def annuli(geometry: SpringGeometry) -> Annuli:
    """Split ``geometry`` into annuli of uniform permeability (``ValueError`` if it can't)."""
    rot, sta = geometry.rotor, geometry.stator
    radii = unique_radii(list(rot.breakpoints()) + list(sta.breakpoints()))
    mu: list[float] = []
    rm: list[tuple[Magnet, ...]] = []
    sm: list[tuple[Magnet, ...]] = []
    for r1, r2 in zip(radii[:-1], radii[1:], strict=True):
        if r2 <= rot.r_out + 1e-12:
            m, mags = _annulus_mu(rot, r1, r2)
            rm.append(mags)
            sm.append(())
        elif r1 >= sta.r_in - 1e-12:
            m, mags = _annulus_mu(sta, r1, r2)
            rm.append(())
            sm.append(mags)
        else:
            m = 1.0
            rm.append(())
            sm.append(())
        mu.append(m)
    return Annuli(radii, np.asarray(mu), tuple(rm), tuple(sm))


def _arc_integral(q: np.ndarray, t1: float, t2: float) -> np.ndarray:
    """``(1/2 pi) int_{t1}^{t2} exp(i q t) dt`` for an array of (real) ``q``."""
    small = np.abs(q) < 1e-12
    qs = np.where(small, 1.0, q)
    val = (np.exp(1j * qs * t2) - np.exp(1j * qs * t1)) / (2j * np.pi * qs)
    return np.where(small, (t2 - t1) / (2 * np.pi), val)


def source_coefficients(mags: tuple[Magnet, ...], k: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Fourier coefficients ``b_{r,k}``, ``b_{theta,k}`` (T) of the remanence of ``mags``.

    Inside a magnet the remanence angle is ``phi0 + (s-1) theta`` relative to the radius
    (``s`` from ``Magnet.slope``), so both components are sums of
    exponentials.
    """
    k = np.asarray(k, dtype=float)
    br = np.zeros(k.shape, dtype=complex)
    bt = np.zeros(k.shape, dtype=complex)
    for m in mags:
        s = m.slope
        mm = s - 1.0
        t1, t2 = m.edges() if not m.full_ring else (m.center - np.pi, m.center + np.pi)
        phi0 = m.direction + m.center * (1.0 - s)
        # relative angle phi0 + mm*theta holds for theta within (center - pi, center + pi]
        ep = np.exp(1j * phi0) * _arc_integral(mm - k, t1, t2)
        em = np.exp(-1j * phi0) * _arc_integral(-mm - k, t1, t2)
        br += 0.5 * m.material.br * (ep + em)
        bt += 0.5 / 1j * m.material.br * (ep - em)
    return br, bt


@dataclass(frozen=True)
class HarmonicSolution:
    """Per-harmonic coefficients for ``k`` (K,): ``alpha``, ``beta`` (K, m) and source terms
    ``s``, ``bt`` (K, m), for one set of sources. See the module docstring."""

    k: np.ndarray
    radii: np.ndarray
    alpha: np.ndarray
    beta: np.ndarray
    s: np.ndarray
    bt: np.ndarray


def _particular(k: np.ndarray, s: np.ndarray, r: float | np.ndarray):
    """``P_k(r)`` and ``P_k'(r)`` for sources ``s`` (K, ...) (broadcast over the last axes)."""
    kk = k.reshape((-1,) + (1,) * (s.ndim - 1))
    one = kk == 1
    denom = np.where(one, 1.0, 1.0 - kk * kk)
    p = np.where(one, 0.5 * s * r * np.log(r), s * r / denom)
    dp = np.where(one, 0.5 * s * (np.log(r) + 1.0), s / denom)
    return p, dp


def solve_harmonics(radii: np.ndarray, mu_r: np.ndarray, br_k: np.ndarray, bt_k: np.ndarray,
                    k: np.ndarray) -> HarmonicSolution:
    """Solve the interface system for harmonics ``k >= 1`` (K,), sources (K, m) in T;
    ``radii`` (m+1,) increasing (m), ``mu_r`` (m,) positive."""
    radii = np.asarray(radii, dtype=float)
    mu_r = np.asarray(mu_r, dtype=float)
    k = np.asarray(k, dtype=float)
    m = mu_r.size
    nu = 1.0 / (MU0 * mu_r)
    s = 1j * k[:, None] * br_k - bt_k
    kf = k.astype(float)
    n_k = k.size
    mat = np.zeros((n_k, 2 * m, 2 * m), dtype=complex)
    rhs = np.zeros((n_k, 2 * m), dtype=complex)

    def basis(j: int, r: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Values and derivatives of the two homogeneous solutions of annulus j at r."""
        u = (r / radii[j + 1]) ** kf
        v = (radii[j] / r) ** kf
        return u, v, kf / r * u, -kf / r * v

    # boundary: A(R_0) = 0 and A(R_m) = 0
    u, v, _, _ = basis(0, radii[0])
    p, _ = _particular(k, s[:, 0], radii[0])
    mat[:, 0, 0], mat[:, 0, 1], rhs[:, 0] = u, v, -p
    u, v, _, _ = basis(m - 1, radii[m])
    p, _ = _particular(k, s[:, m - 1], radii[m])
    mat[:, 1, 2 * m - 2], mat[:, 1, 2 * m - 1], rhs[:, 1] = u, v, -p
    row = 2
    for j in range(1, m):
        r = radii[j]
        ua, va, dua, dva = basis(j - 1, r)
        ub, vb, dub, dvb = basis(j, r)
        pa, dpa = _particular(k, s[:, j - 1], r)
        pb, dpb = _particular(k, s[:, j], r)
        # A continuous
        mat[:, row, 2 * j - 2], mat[:, row, 2 * j - 1] = ua, va
        mat[:, row, 2 * j], mat[:, row, 2 * j + 1] = -ub, -vb
        rhs[:, row] = pb - pa
        # nu (A' + b_theta) continuous
        mat[:, row + 1, 2 * j - 2], mat[:, row + 1, 2 * j - 1] = nu[j - 1] * dua, nu[j - 1] * dva
        mat[:, row + 1, 2 * j], mat[:, row + 1, 2 * j + 1] = -nu[j] * dub, -nu[j] * dvb
        rhs[:, row + 1] = nu[j] * (dpb + bt_k[:, j]) - nu[j - 1] * (dpa + bt_k[:, j - 1])
        row += 2
    x = np.linalg.solve(mat, rhs[..., None])[..., 0]
    return HarmonicSolution(k, radii, x[:, 0::2], x[:, 1::2], s, bt_k)


def potential_coefficients(sol: HarmonicSolution, r: float) -> tuple[np.ndarray, np.ndarray]:
    """``A_k(r)`` (Wb/m) and ``A_k'(r)`` (T) for all harmonics at radius ``r`` (m, inside the
    annuli)."""
    j = int(np.clip(np.searchsorted(sol.radii, r) - 1, 0, sol.radii.size - 2))
    kf = sol.k.astype(float)
    u = (r / sol.radii[j + 1]) ** kf
    v = (sol.radii[j] / r) ** kf
    p, dp = _particular(sol.k, sol.s[:, j], r)
    a = sol.alpha[:, j] * u + sol.beta[:, j] * v + p
    da = sol.alpha[:, j] * kf / r * u - sol.beta[:, j] * kf / r * v + dp
    return a, da


@dataclass(frozen=True)
class ExactSpring:
    """Harmonic solutions of the rotor's and the stator's magnets alone (superposition)."""

    geometry: SpringGeometry
    rotor: HarmonicSolution
    stator: HarmonicSolution


def exact_solution(geometry: SpringGeometry, n_harmonics: int = 600) -> ExactSpring:
    """Per-harmonic solution for ``k = 1..n_harmonics`` (``ValueError`` if not exact-able).

    The ``k = 0`` (rotationally symmetric) part carries no torque and is omitted.
    """
    ann = annuli(geometry)
    k = np.arange(1, n_harmonics + 1)
    m = ann.mu_r.size
    parts = []
    for mags in (ann.rotor_mag, ann.stator_mag):
        br = np.zeros((k.size, m), dtype=complex)
        bt = np.zeros((k.size, m), dtype=complex)
        for j in range(m):
            if mags[j]:
                br[:, j], bt[:, j] = source_coefficients(mags[j], k)
        parts.append(solve_harmonics(ann.radii, ann.mu_r, br, bt, k))
    return ExactSpring(geometry, parts[0], parts[1])


def exact_torque(exact: ExactSpring, angles: np.ndarray, radius: float | None = None) -> np.ndarray:
    """Exact torque on the rotor (N m/m) at rotor ``angles`` (rad), from the Maxwell stress
    on the circle ``radius`` (m, inside the air gap; default mid air gap)."""
    g1, g2 = exact.geometry.gap
    r = 0.5 * (g1 + g2) if radius is None else float(radius)
    ar, dar = potential_coefficients(exact.rotor, r)
    as_, das = potential_coefficients(exact.stator, r)
    k = exact.rotor.k.astype(float)
    rot = np.exp(-1j * np.outer(np.asarray(angles, dtype=float), k))  # (n_angles, K)
    a = rot * ar + as_
    da = rot * dar + das
    b_r = 1j * k * a / r
    b_t = -da
    return (2 * np.pi * r * r / MU0) * 2.0 * np.sum(np.real(b_r * np.conj(b_t)), axis=1)


def exact_flux_density(exact: ExactSpring, angle: float, r: np.ndarray,
                       theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Exact ``(B_r, B_theta)`` (T) at points ``(r, theta)`` (m, rad; global frame) with the
    rotor turned by ``angle`` (rad); the ``k = 0`` part is omitted (it vanishes for
    alternating magnets); ``r`` and ``theta`` of one shape, ``r`` inside the spring."""
    r = np.asarray(r, dtype=float)
    theta = np.asarray(theta, dtype=float)
    k = exact.rotor.k.astype(float)
    out_r = np.zeros(r.shape)
    out_t = np.zeros(r.shape)
    for ru in np.unique(r):
        sel = r == ru
        ar, dar = potential_coefficients(exact.rotor, ru)
        as_, das = potential_coefficients(exact.stator, ru)
        a = np.exp(-1j * k * angle) * ar + as_
        da = np.exp(-1j * k * angle) * dar + das
        e = np.exp(1j * np.outer(theta[sel], k))
        out_r[sel] = 2 * np.real(e @ (1j * k * a / ru))
        out_t[sel] = 2 * np.real(e @ (-da))
    return out_r, out_t
