"""Torque on the rotor per metre of axial length (N m/m), by Arkkio's method and by the
Maxwell stress tensor on circles.

On a circle of radius ``r`` in the air gap the Maxwell stress gives the torque on all that
lies inside it::

    T(r) = (r^2 / mu0) int_0^{2 pi} B_r B_theta d theta,

independent of ``r`` in exact arithmetic. Arkkio's method averages this over the radii of
an air annulus ``r1 < r < r2`` and becomes an area integral::

    T = 1 / (mu0 (r2 - r1)) int_{annulus} r B_r B_theta dS,

which on first-order triangles is far less sensitive to the mesh than one circle. The paper
(Sec. 4.1, Eq. 10-12) uses the FE torque of a 1 mm slice times the axial length ``l``; here
:func:`scale_to_length` does that scaling. Positive torque turns the rotor counter-clockwise.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from ..core.checks import check_bool, check_finite, check_instance, check_integer, check_number
from .fields import grad_a
from .materials import MU0
from .mesh import rotation_steps
from .solver import Model, Solution, solve


def scale_to_length(torque_per_m: np.ndarray | float, length: float) -> np.ndarray | float:
    """Torque (N m) of a spring of axial ``length`` (m) from the 2D torque (N m/m).

    The paper's ``T_spring = l * T_FEM`` (Eq. 11), 2D end effects neglected.
    """
    torque_per_m = check_finite("torque_per_m (N m/m)", torque_per_m)
    check_number("length (m)", length, allow_zero=True)
    if not np.isfinite(length) or length <= 0:
        raise ValueError(f"axial length must be > 0 m, got {length}")
    return np.asarray(torque_per_m) * length


def arkkio(model: Model, sol: Solution, layers: np.ndarray | None = None) -> float:
    """Arkkio torque (N m/m) over air-gap ``layers`` (default: the whole air gap).

    ``layers`` must be contiguous layer ids inside the gap. The integrand ``r B_r B_theta``
    is averaged over the three edge midpoints of each triangle.
    """
    check_instance("model", model, Model)
    check_instance("sol", sol, Solution)
    mesh = model.mesh
    gap = mesh.gap_layers()
    layers = gap if layers is None else np.asarray(layers)
    if layers.size == 0 or layers.dtype.kind not in "iu":
        raise ValueError(f"layers must be air-gap layer numbers {gap.tolist()}, got {layers!r}")
    if not np.all(np.isin(layers, gap)) or np.any(np.diff(np.sort(layers)) != 1):
        raise ValueError(f"Arkkio layers must be contiguous air-gap layers {gap.tolist()}")
    sel = np.isin(mesh.layer, layers)
    g = grad_a(model, sol)[sel]
    bx, by = g[:, 1], -g[:, 0]
    p = mesh.xy[mesh.tri[sel]]
    mid = 0.5 * (p + np.roll(p, -1, axis=1))
    th = np.arctan2(mid[..., 1], mid[..., 0])
    r = np.hypot(mid[..., 0], mid[..., 1])
    brbt = (0.5 * (by * by - bx * bx))[:, None] * np.sin(2 * th) + (bx * by)[:, None] * np.cos(
        2 * th)
    integral = np.sum(model.area[sel] * np.mean(r * brbt, axis=1))
    r1, r2 = mesh.radii[layers.min()], mesh.radii[layers.max() + 1]
    return float(integral / (MU0 * (r2 - r1)))


def maxwell(model: Model, sol: Solution, radius: float, n_points: int | None = None) -> float:
    """Maxwell-stress torque (N m/m) on the circle of ``radius`` (m) inside the air gap.

    ``radius`` must lie strictly inside a gap layer (not on a node ring, where ``B`` jumps).
    ``n_points`` samples (default ``8 n_theta``) integrate the piecewise-constant field.
    """
    check_instance("model", model, Model)
    check_instance("sol", sol, Solution)
    check_number("radius (m)", radius)
    if n_points is not None:
        n_points = check_integer("n_points", n_points, low=3, high=10**6)
    mesh = model.mesh
    gap = mesh.gap_layers()
    ell = int(np.searchsorted(mesh.radii, radius)) - 1
    if ell not in gap or np.min(np.abs(mesh.radii - radius)) < 1e-9:
        raise ValueError(
            f"Maxwell circle radius {radius} m must lie strictly inside an air-gap layer "
            f"({mesh.radii[gap[0]]}..{mesh.radii[gap[-1] + 1]} m, not on a node ring)")
    n = mesh.n_theta
    m = n_points if n_points is not None else 8 * n
    phi = (np.arange(m) + 0.5) * (2 * np.pi / m)
    shift = sol.k * mesh.cell_angle if ell < mesh.band_layer else 0.0
    th = np.mod(phi - shift, 2 * np.pi)
    pts = radius * np.stack([np.cos(th), np.sin(th)], axis=1)
    j0 = np.floor(th / mesh.cell_angle).astype(np.int64)
    cand = []
    for dj in (-1, 0, 1):
        q = ell * n + np.mod(j0 + dj, n)
        cand += [2 * q, 2 * q + 1]
    cand = np.stack(cand, axis=1)  # (m, 6) triangle ids
    p = mesh.xy[mesh.tri[cand]]  # (m, 6, 3, 2)
    bary = _barycentric(p, pts[:, None, :])
    best = cand[np.arange(m), np.argmax(bary.min(axis=2), axis=1)]
    g = grad_a(model, sol)[best]
    bx, by = g[:, 1], -g[:, 0]
    brbt = 0.5 * (by * by - bx * bx) * np.sin(2 * th) + bx * by * np.cos(2 * th)
    return float(radius**2 / MU0 * np.mean(brbt) * 2 * np.pi)


def _barycentric(p: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Barycentric coordinates of points ``x`` (..., 2) in triangles ``p`` (..., 3, 2)."""
    a, b, c = p[..., 0, :], p[..., 1, :], p[..., 2, :]
    v0, v1, v2 = b - a, c - a, x - a
    den = v0[..., 0] * v1[..., 1] - v1[..., 0] * v0[..., 1]
    l1 = (v2[..., 0] * v1[..., 1] - v1[..., 0] * v2[..., 1]) / den
    l2 = (v0[..., 0] * v2[..., 1] - v2[..., 0] * v0[..., 1]) / den
    return np.stack([1 - l1 - l2, l1, l2], axis=-1)


@dataclass(frozen=True)
class TorqueCurve:
    """Torque (N m/m) at rotor ``angles`` (rad): Arkkio over the whole gap (``torque``) and
    Maxwell stress at mid-gap (``maxwell``); Newton ``iterations`` and wall time (s) per
    angle."""

    angles: np.ndarray
    torque: np.ndarray
    maxwell: np.ndarray
    iterations: np.ndarray
    seconds: np.ndarray


def torque_curve(model: Model, angles: np.ndarray, tol: float = 1e-6,
                 progress: bool = False, with_maxwell: bool = True) -> TorqueCurve:
    """Solve and compute the torque at each rotor angle (rad, multiples of the mesh cell),
    in the given order, each nonlinear solve warm-started from the previous angle.

    ``tol`` is the Newton tolerance (relative residual); ``with_maxwell=False`` skips the
    mid-gap Maxwell-stress check (``maxwell`` is then NaN), as a design loop may.
    """
    check_instance("model", model, Model)
    angles = check_finite("angles (rad)", angles)
    check_number("tol (-)", tol)
    check_bool("progress", progress)
    check_bool("with_maxwell", with_maxwell)
    from tqdm import tqdm

    angles = np.asarray(angles, dtype=float)
    for th in angles:
        rotation_steps(model.mesh, float(th))  # fail fast on an unrepresentable angle
    mesh = model.mesh
    gap = mesh.gap_layers()
    band = mesh.band_layer
    r_mid = 0.5 * (mesh.radii[band] + mesh.radii[band + 1])
    if band not in gap:
        r_mid = 0.5 * (mesh.radii[gap[0]] + mesh.radii[gap[0] + 1])
    t, mx, its, secs = [], [], [], []
    a = None
    for th in tqdm(angles, disable=not progress, desc="FE torque curve"):
        t0 = time.perf_counter()
        sol = solve(model, float(th), a0=a, tol=tol)
        a = sol.a if model.nonlinear else None
        t.append(arkkio(model, sol))
        secs.append(time.perf_counter() - t0)
        mx.append(maxwell(model, sol, r_mid) if with_maxwell else np.nan)
        its.append(sol.iterations)
    return TorqueCurve(angles, np.asarray(t), np.asarray(mx), np.asarray(its),
                       np.asarray(secs))


__all__ = ["TorqueCurve", "arkkio", "maxwell", "scale_to_length", "torque_curve"]
