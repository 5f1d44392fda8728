"""Three-dimensional cross-check of the spring's magnets without iron (magpylib).

A 2D model (ours, and FEMM's in the paper) treats the spring as infinitely long and scales
its torque per metre by the axial length ``l`` (Eq. 10-12): the field that leaks out of
the two end faces is ignored. Here the rotor and stator magnets of a geometry are built in
3D with magpylib (Ortner and Coliado Bandeira 2020) as ring segments of height ``l``
centred on ``z = 0``, without the back irons (magpylib computes the fields of magnets in
free space), and the torque about the axis on the rotor's magnets is compared with the
2D torque of the same magnets without iron times ``l``:

    end-effect factor = T_3D(l) / (l T_2D),

fitted over several rotor angles (least squares, :func:`end_effect`).

Model choices, all stated: a radially magnetised arc is split into ``n_sub`` segments, each
magnetised homogeneously along its centre radius (magpylib's segments are homogeneous);
magpylib's magnets have no recoil permeability, so the 2D reference uses ``mu_r = 1``
magnets too (:func:`ironless_2d`, the exact harmonic solution of :mod:`ams.fem.exact`, with
its two boundary circles moved far from the magnets to approach free space). The torque
on the rotor is the moment of the stator field's forces on the rotor pieces' surface
charges (:func:`torque_3d`), the field from magpylib's closed-form segment solution.
Lengths m, angles rad, torques N m (2D: N m/m).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from types import ModuleType

import numpy as np

from .exact import exact_solution, exact_torque
from .geometry import Magnet, Part, SpringGeometry
from .materials import MU0


def _magpylib() -> ModuleType:
    """The magpylib module (an optional extra)."""
    try:
        import magpylib
    except ImportError as exc:  # an optional extra
        raise ImportError('the 3D cross-check needs magpylib: pip install "ams[magnets3d]"'
                          ) from exc
    return magpylib


def segments(magnet: Magnet, length: float, n_sub: int = 8) -> list:
    """magpylib ``CylinderSegment`` pieces of ``magnet`` (height ``length``, m): its arc cut
    into ``n_sub`` pieces, each polarised (T) along the magnetisation at its centre angle."""
    magpy = _magpylib()

    lo = magnet.center - 0.5 * magnet.arc
    edges = lo + magnet.arc * np.arange(n_sub + 1) / n_sub
    out = []
    for a, b in zip(edges[:-1], edges[1:], strict=True):
        psi = float(magnet.magnetisation_angle(np.array([0.5 * (a + b)]))[0])
        j = magnet.material.br * np.array([np.cos(psi), np.sin(psi), 0.0])
        out.append(magpy.magnet.CylinderSegment(
            polarization=j, dimension=(magnet.r_in, magnet.r_out, length, np.rad2deg(a),
                                       np.rad2deg(b))))
    return out


def _gauss(a: float, b: float, n: int) -> tuple[np.ndarray, np.ndarray]:
    x, w = np.polynomial.legendre.leggauss(n)
    return 0.5 * (a + b) + 0.5 * (b - a) * x, 0.5 * (b - a) * w


def _charges(magnet: Magnet, length: float, n_sub: int, n_q: int,
             n_z: int) -> tuple[np.ndarray, np.ndarray]:
    """Surface-charge quadrature of the magnet's homogeneous pieces: points (m), charge
    weights ``sigma dA`` (A m, ``sigma = J.n / mu0``)."""
    lo = magnet.center - 0.5 * magnet.arc
    edges = lo + magnet.arc * np.arange(n_sub + 1) / n_sub
    # z: composite Gauss, cells crowded towards the end faces where the field bends
    zc = 0.5 * length * np.sin(0.5 * np.pi * np.linspace(-1.0, 1.0, 5))
    zs, wz = zip(*(_gauss(a, b, n_z) for a, b in zip(zc[:-1], zc[1:], strict=True)),
                 strict=True)
    z, wz = np.concatenate(zs), np.concatenate(wz)
    pts, q = [], []
    for a, b in zip(edges[:-1], edges[1:], strict=True):
        psi = float(magnet.magnetisation_angle(np.array([0.5 * (a + b)]))[0])
        m = magnet.material.br / MU0 * np.array([np.cos(psi), np.sin(psi)])
        phi, wphi = _gauss(a, b, n_q)
        for r, sign in ((magnet.r_out, 1.0), (magnet.r_in, -1.0)):  # curved faces
            n = sign * np.stack([np.cos(phi), np.sin(phi)], axis=1)
            sig = n @ m
            P, Z = np.meshgrid(phi, z, indexing="ij")
            pts.append(np.stack([r * np.cos(P), r * np.sin(P), Z], -1).reshape(-1, 3))
            q.append((sig[:, None] * r * wphi[:, None] * wz[None, :]).ravel())
        rr, wr = _gauss(magnet.r_in, magnet.r_out, n_q)
        for ang, sign in ((b, 1.0), (a, -1.0)):  # flat side faces, normal +- e_phi
            n = sign * np.array([-np.sin(ang), np.cos(ang)])
            R, Z = np.meshgrid(rr, z, indexing="ij")
            pts.append(np.stack([R * np.cos(ang), R * np.sin(ang), Z], -1).reshape(-1, 3))
            q.append((float(n @ m) * wr[:, None] * wz[None, :]).ravel())
    return np.concatenate(pts), np.concatenate(q)


def torque_3d(geometry: SpringGeometry, angles: np.ndarray, length: float, n_sub: int = 8,
              n_q: int = 4, n_z: int = 6) -> np.ndarray:
    """Axial torque (N m) on the rotor's magnets from the stator's, in 3D without iron, at
    rotor ``angles`` (rad) for an axial ``length`` (m).

    magpylib gives the stator's flux density ``B`` (T) on the surfaces of the rotor's
    homogeneous pieces; the torque is the moment of the surface-charge forces,
    ``T_z = sum sigma dA (r x B)_z`` with ``sigma = J.n / mu0`` (the charge picture of a
    rigid magnet; it contains the ``m x B`` couple). Quadrature: ``n_q`` Gauss points per
    piece and face direction, ``4 n_z`` along the height (denser near the end faces)."""
    magpy = _magpylib()

    sta = [s for m in geometry.stator.magnets for s in segments(m, length, n_sub)]
    coll = magpy.Collection(*sta)
    out = []
    for th in np.asarray(angles, dtype=float):
        g = geometry.rotated(float(th))
        pq = [_charges(m, length, n_sub, n_q, n_z) for m in g.rotor.magnets]
        p = np.concatenate([a for a, _ in pq])
        q = np.concatenate([b for _, b in pq])
        b = np.asarray(magpy.getB(coll, p))
        out.append(float(np.sum(q * (p[:, 0] * b[:, 1] - p[:, 1] * b[:, 0]))))
    return np.asarray(out)


def _vacuum_magnets(part: Part) -> tuple[Magnet, ...]:
    return tuple(replace(m, material=replace(m.material, mu_r=1.0)) for m in part.magnets)


def ironless_2d(geometry: SpringGeometry, angles: np.ndarray, r_far: float = 1.0,
                n_harmonics: int = 400) -> np.ndarray:
    """2D torque (N m/m) of the geometry's magnets alone (no iron, ``mu_r = 1``) at rotor
    ``angles`` (rad): the exact solution with the boundary circles at ``r_far`` (m) and
    at ``1/r_far`` of the rotor's magnet radius, far from the magnets (free space)."""
    rot, sta = geometry.rotor, geometry.stator
    r_min = min(m.r_in for m in rot.magnets)
    bare = SpringGeometry(Part(r_min / 10.0, rot.r_out, _vacuum_magnets(rot)),
                          Part(sta.r_in, max(r_far, 10 * sta.r_out), _vacuum_magnets(sta)))
    return exact_torque(exact_solution(bare, n_harmonics), np.asarray(angles, dtype=float))


@dataclass(frozen=True)
class EndEffect:
    """The 3D cross-check at rotor ``angles`` (rad): 3D torque ``t3d`` (N m) at axial
    ``length`` (m), 2D ironless torque ``t2d`` (N m/m), the end-effect ``factor`` (-), and
    the 3D torque per metre ``t3d_long`` (N m/m) of a ``long_length`` (m) spring at the
    first angle (the check that the 3D model tends to the 2D one)."""

    angles: np.ndarray
    length: float
    t3d: np.ndarray
    t2d: np.ndarray
    factor: float
    long_length: float
    t3d_long: np.ndarray


def fit_factor(t3d: np.ndarray, t2d_scaled: np.ndarray) -> float:
    """Least-squares factor ``f`` (-) with ``t3d ~ f * t2d_scaled`` (both N m; ``t2d_scaled``
    not all zero)."""
    t3d = np.asarray(t3d, dtype=float)
    t2d_scaled = np.asarray(t2d_scaled, dtype=float)
    return float(np.dot(t3d, t2d_scaled) / np.dot(t2d_scaled, t2d_scaled))


def end_effect(geometry: SpringGeometry, length: float, angles: np.ndarray,
               long_factor: float = 100.0, n_sub: int = 8) -> EndEffect:
    """The end-effect factor of ``geometry`` at axial ``length`` (m), over rotor ``angles``
    (rad), with the long-spring check at ``long_factor * length`` (first angle only)."""
    angles = np.asarray(angles, dtype=float)
    t2d = ironless_2d(geometry, angles)
    t3d = torque_3d(geometry, angles, length, n_sub)
    long_l = long_factor * length
    t_long = torque_3d(geometry, angles[:1], long_l, n_sub) / long_l
    return EndEffect(angles, float(length), t3d, t2d, fit_factor(t3d, length * t2d),
                     float(long_l), t_long)



