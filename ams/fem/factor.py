"""Sparse LDL^T factorisation of the field matrices, with the symbolic work done once per mesh.

The rotor turning by ``k`` angular cells changes which rotor nodes the sliding band
connects to, so the sparsity pattern of the global matrix changes with the angle. Number
the rotor nodes in the rotor's turned frame instead (node ``j`` of a rotor ring becomes
label ``j + k``): the band then connects the same labels at every angle, and the rotor's
own triangles are the pattern of the unturned rotor shifted by ``k`` cells. The structured
mesh alternates its diagonals from cell to cell, so for an even ``n_theta`` every even
``k`` gives one and the same pattern and every odd ``k`` another. For these two patterns the
fill-reducing order (AMD) and the elimination tree are computed once (QDLDL, the
factorisation inside OSQP, Stellato et al. 2020); each factorisation is then numerical
only. The matrices are symmetric positive definite (the Newton tangent of a monotone B-H
curve is), so no pivoting is needed.

:func:`factorise` takes element matrices (n_triangles, 3, 3) in the mesh's element order
and returns a :class:`Factor` whose :meth:`Factor.solve` works in the solver's dof order.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import qdldl
import scipy.sparse as sp

from .mesh import PolarMesh, triangles


@dataclass
class _Pattern:
    indptr: np.ndarray
    rows: np.ndarray
    keys: np.ndarray  # sorted keys col * n_dof + row of the upper triangle
    solver: qdldl.Solver | None = None  # set when the first matrix is factorised


@dataclass
class FactorCache:
    """Patterns per class of rotor angle, and the scatter maps of the last few angles."""

    patterns: dict
    positions: dict


def new_cache() -> FactorCache:
    """An empty cache (one per prepared model)."""
    return FactorCache({}, {})


def _labels(mesh: PolarMesh, k: int) -> np.ndarray:
    """Node label of every node with the rotor numbered in its turned frame."""
    n = mesh.n_theta
    lab = np.arange(mesh.n_nodes)
    nr = mesh.n_rotor_rings * n
    ring, j = np.divmod(lab[:nr], n)
    lab[:nr] = ring * n + np.mod(j + k, n)
    return lab


@dataclass(frozen=True)
class Factor:
    """A numerical LDL^T factorisation; ``perm`` maps the solver's dof ``d`` to the
    factorised matrix's row ``perm[d]``. The factors live in a solver shared by all
    angles of one pattern class: a later :func:`factorise` of that class overwrites them."""

    solver: qdldl.Solver
    perm: np.ndarray

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        """``x`` (Wb/m) with ``K x = rhs`` (A), both in the solver's dof order."""
        b = np.empty_like(rhs)
        b[self.perm] = rhs
        return self.solver.solve(b)[self.perm]


def _class_positions(cache: FactorCache, mesh: PolarMesh, dof: np.ndarray, n_dof: int,
                     k: int):
    """Pattern and scatter map (n_triangles * 9 positions, -1: dropped) of angle ``k``
    computed from scratch; the pattern is stored under ``k``'s class."""
    lab = _labels(mesh, k)
    d = dof[lab[triangles(mesh, k)]]  # (n, 3) dofs in the turned numbering
    rows = np.repeat(d, 3, axis=1).reshape(-1)
    cols = np.tile(d, (1, 3)).reshape(-1)
    keep = (rows >= 0) & (rows <= cols)
    key = cols * n_dof + rows
    uniq = np.unique(key[keep])
    col = uniq // n_dof
    indptr = np.zeros(n_dof + 1, dtype=np.int64)
    np.add.at(indptr, col + 1, 1)
    pat = _Pattern(np.cumsum(indptr), (uniq % n_dof).astype(np.int32), uniq)
    pos = np.full(rows.size, -1, dtype=np.int64)
    pos[keep] = np.searchsorted(uniq, key[keep])
    return pat, pos.reshape(-1, 9)


def _positions(cache: FactorCache, mesh: PolarMesh, dof: np.ndarray, n_dof: int, k: int):
    """Pattern, scatter map and dof permutation of angle ``k``. For an even ``n_theta`` the
    map of ``k`` is that of its class representative ``p = k mod 2`` with the rotor
    triangles renumbered: rotor triangle ``(layer, cell j)`` at ``k`` has the labels of
    triangle ``(layer, j + k - p)`` at ``p``; band and stator triangles keep theirs."""
    hit = cache.positions.get(k)
    if hit is not None:
        return hit
    n = mesh.n_theta
    cls = k % 2 if n % 2 == 0 else k
    if cls not in cache.patterns:
        cache.patterns[cls] = _class_positions(cache, mesh, dof, n_dof, cls)
    pat, pos0 = cache.patterns[cls]
    pos = pos0
    if k != cls:
        n_rot = (mesh.n_rotor_rings - 1) * 2 * n  # rotor triangles come first
        e = np.arange(n_rot)
        layer, rest = np.divmod(e, 2 * n)
        cell, half = np.divmod(rest, 2)
        src = layer * 2 * n + 2 * np.mod(cell + k - cls, n) + half
        pos = pos0.copy()
        pos[:n_rot] = pos0[src]
    lab = _labels(mesh, k)
    free = dof >= 0
    perm = np.empty(n_dof, dtype=np.int64)
    perm[dof[free]] = dof[lab[free]]
    if len(cache.positions) > 4:
        cache.positions.clear()
    cache.positions[k] = (pat, pos.reshape(-1), perm)
    return pat, pos.reshape(-1), perm


def factorise(cache: FactorCache, mesh: PolarMesh, dof: np.ndarray, n_dof: int, k: int,
              ke: np.ndarray) -> Factor:
    """Factorise the global matrix of element matrices ``ke`` (all triangles, mesh order;
    in m/H: reluctivity times the dimensionless ``area G^T G``) with the rotor turned by
    ``k`` cells; ``dof`` maps node -> free dof (-1: Dirichlet)."""
    pat, pos, perm = _positions(cache, mesh, dof, n_dof, k)
    flat = pos >= 0
    data = np.bincount(pos[flat], weights=ke.reshape(-1)[flat], minlength=pat.keys.size)
    mat = sp.csc_matrix((data, pat.rows, pat.indptr), shape=(n_dof, n_dof))
    if pat.solver is None:
        pat.solver = qdldl.Solver(mat, upper=True)
    else:
        pat.solver.update(mat, upper=True)
    return Factor(pat.solver, perm)
