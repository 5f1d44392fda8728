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
:func:`.scale_to_length` does that scaling. Positive torque turns the rotor counter-clockwise.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from ..core.checks import check_bool, check_finite, check_instance, check_integer, check_number
from .fields import grad_a
from .materials import MU0
from .mesh import PolarMesh, rotation_steps
from .solver import Model, Solution, solve


def scale_to_length(torque_per_m: np.ndarray | float, length: float) -> np.ndarray | float:
    """Torque (N m) of a spring of axial ``length`` (m) from the 2D torque (N m/m).

    The paper's ``T_spring = l * T_FEM`` (Eq. 11), 2D end effects neglected.
    """
    torque_per_m = check_finite("torque_per_m (N m/m)", torque_per_m)
    check_number("axial length (m)", length)
    return np.asarray(torque_per_m) * length


def arkkio(model: Model, sol: Solution, layers: np.ndarray | None = None) -> float:
    """Arkkio torque (N m/m) over air-gap ``layers`` (default: the whole air gap).

    ``layers`` must be contiguous layer ids inside the gap. The integrand ``r B_r B_theta``
    is averaged over the three edge midpoints of each triangle.
    """
    for name, value, kind in (("model", model, Model), ("sol", sol, Solution)):
        check_instance(name, value, kind)
    gap = model.mesh.gap_layers()
    if layers is None:
        return _arkkio(model, sol, gap)
    layers = np.asarray(layers)
    if layers.size == 0 or layers.dtype.kind not in "iu":
        raise ValueError(f"layers must be air-gap layer numbers {gap.tolist()}, got {layers!r}")
    if not np.all(np.isin(layers, gap)) or np.any(np.diff(np.sort(layers)) != 1):
        raise ValueError(f"Arkkio layers must be contiguous air-gap layers {gap.tolist()}")
    return _arkkio(model, sol, layers)


def _arkkio(model: Model, sol: Solution, layers: np.ndarray) -> float:
    """:func:`arkkio` over checked, contiguous air-gap ``layers``."""
    mesh = model.mesh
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
    for name, value, kind in (("model", model, Model), ("sol", sol, Solution)):
        check_instance(name, value, kind)
    check_number("radius (m)", radius)
    if n_points is not None:
        n_points = check_integer("n_points", n_points, low=3, high=10**6)
    mesh = model.mesh
    gap = mesh.gap_layers()
    if _gap_layer(mesh, radius) not in gap or np.min(np.abs(mesh.radii - radius)) < 1e-9:
        raise ValueError(
            f"Maxwell circle radius {radius} m must lie strictly inside an air-gap layer "
            f"({mesh.radii[gap[0]]}..{mesh.radii[gap[-1] + 1]} m, not on a node ring)")
    return _maxwell(model, sol, radius, n_points if n_points is not None else 8 * mesh.n_theta)


def _gap_layer(mesh: PolarMesh, radius: float) -> int:
    """The layer whose rings enclose ``radius`` (m)."""
    return int(np.searchsorted(mesh.radii, radius)) - 1


def _maxwell(model: Model, sol: Solution, radius: float, m: int) -> float:
    """:func:`maxwell` on a checked circle inside the air gap, with ``m`` samples."""
    mesh = model.mesh
    ell = _gap_layer(mesh, radius)
    n = mesh.n_theta
    phi = (np.arange(m) + 0.5) * (2 * np.pi / m)
    shift = sol.k * mesh.cell_angle if ell < mesh.band_layer else 0.0
    th = np.mod(phi - shift, 2 * np.pi)
    pts = radius * np.stack([np.cos(th), np.sin(th)], axis=1)
    j0 = np.floor(th / mesh.cell_angle).astype(np.int64)
    near = []
    for dj in (-1, 0, 1):
        q = ell * n + np.mod(j0 + dj, n)
        near += [2 * q, 2 * q + 1]
    cand = np.stack(near, axis=1)  # (m, 6) triangle ids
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
    for name, value in (("progress", progress), ("with_maxwell", with_maxwell)):
        check_bool(name, value)
    for th in angles:
        rotation_steps(model.mesh, float(th))  # fail fast on an unrepresentable angle
    return torque_sweep(model, angles, tol, progress, with_maxwell)


def torque_sweep(model: Model, angles: np.ndarray, tol: float = 1e-6, progress: bool = False,
                 with_maxwell: bool = True) -> TorqueCurve:
    """:func:`.torque_curve` of validated arguments (the package's own call, e.g. the design
    loop's): rotor ``angles`` (rad) on the mesh's grid, Newton tolerance ``tol`` (-); the
    same curve, without the argument checks."""
    from tqdm import tqdm

    angles = np.asarray(angles, dtype=float)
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
        t.append(_arkkio(model, sol, gap))
        secs.append(time.perf_counter() - t0)
        mx.append(_maxwell(model, sol, r_mid, 8 * mesh.n_theta) if with_maxwell else np.nan)
        its.append(sol.iterations)
    return TorqueCurve(angles, np.asarray(t), np.asarray(mx), np.asarray(its),
                       np.asarray(secs))


