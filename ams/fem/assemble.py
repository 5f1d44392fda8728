"""Vectorised assembly of first-order triangle elements for the 2D ``A_z`` problem.

Weak form (magnetostatics, no currents): find ``A_z`` with ``A_z = 0`` on the boundary and::

    sum_e  int_e  nu(|B|^2) grad A . grad v  dS  =  sum_e  int_e  nu_m (Br_x dv/dy - Br_y dv/dx) dS

for all test functions ``v``, with ``B = (dA/dy, -dA/dx)`` and, in magnets,
``H = nu_m (B - Br)``, ``nu_m = 1/(mu0 mu_r)``. On first-order triangles ``grad A`` is
constant per element, so every element matrix is ``area * nu * G^T G`` with ``G`` the 2x3
matrix of shape-function gradients. Everything here works on arrays of all elements at
once; global sparse matrices are built through a precomputed CSR pattern (a scatter map from
element entries to the positions of the CSR data), so re-assembly costs one ``bincount``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp


def gradients(xy: np.ndarray, tri: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Areas (m^2) and shape-function gradients (1/m) of triangles.

    ``xy`` (n_nodes, 2) in m, ``tri`` (n, 3) counter-clockwise node ids. Returns ``area``
    (n,) and ``grad`` (n, 2, 3) with ``grad[e, :, i]`` the gradient of the hat function of
    local node ``i``.
    """
    p = xy[tri]  # (n, 3, 2)
    x, y = p[..., 0], p[..., 1]
    # gradient of phi_i = (y_j - y_k, x_k - x_j) / (2 area), (i, j, k) cyclic
    b = np.stack([y[:, 1] - y[:, 2], y[:, 2] - y[:, 0], y[:, 0] - y[:, 1]], axis=1)
    c = np.stack([x[:, 2] - x[:, 1], x[:, 0] - x[:, 2], x[:, 1] - x[:, 0]], axis=1)
    area2 = x[:, 0] * b[:, 0] + x[:, 1] * b[:, 1] + x[:, 2] * b[:, 2]
    grad = np.stack([b, c], axis=1) / area2[:, None, None]
    return 0.5 * area2, grad


def local_stiffness(area: np.ndarray, grad: np.ndarray) -> np.ndarray:
    """Element matrices ``area * G^T G`` (n, 3, 3), dimensionless (multiply by ``nu``)."""
    return area[:, None, None] * np.einsum("eki,ekj->eij", grad, grad)


def magnet_load(area: np.ndarray, grad: np.ndarray, nu: np.ndarray, br: np.ndarray) -> np.ndarray:
    """Element load vectors (n, 3) in A: ``area * nu * (Br_x dphi/dy - Br_y dphi/dx)``.

    ``br`` (n, 2) is the element's mean remanence vector (T), ``nu`` (n,) its reluctivity.
    """
    rot = br[:, 0, None] * grad[:, 1, :] - br[:, 1, None] * grad[:, 0, :]
    return (area * nu)[:, None] * rot


@dataclass(frozen=True)
class Pattern:
    """A CSR sparsity pattern for element matrices on ``dofs`` (n, 3) (-1: eliminated).

    ``pos`` (n, 9) maps each element entry to its place in ``data`` (-1 if dropped).
    """

    n_dof: int
    indptr: np.ndarray
    indices: np.ndarray
    pos: np.ndarray

    def matrix(self, ke: np.ndarray) -> sp.csr_matrix:
        """Sum element matrices ``ke`` (n, 3, 3) into the global CSR matrix."""
        flat = ke.reshape(-1)
        keep = self.pos.reshape(-1) >= 0
        data = np.bincount(self.pos.reshape(-1)[keep], weights=flat[keep],
                           minlength=self.indices.size)
        return sp.csr_matrix((data, self.indices, self.indptr), shape=(self.n_dof, self.n_dof))


def pattern(dofs: np.ndarray, n_dof: int) -> Pattern:
    """Build the CSR pattern and scatter map of element matrices on ``dofs`` (n, 3) (integer
    ids, no units; the entries keep the units of the element matrices summed later)."""
    rows = np.repeat(dofs, 3, axis=1).reshape(-1)
    cols = np.tile(dofs, (1, 3)).reshape(-1)
    keep = (rows >= 0) & (cols >= 0)
    key = rows[keep] * n_dof + cols[keep]
    uniq, inv = np.unique(key, return_inverse=True)
    pos = np.full(rows.size, -1, dtype=np.int64)
    pos[keep] = inv
    urow = uniq // n_dof
    indptr = np.zeros(n_dof + 1, dtype=np.int64)
    np.add.at(indptr, urow + 1, 1)
    indptr = np.cumsum(indptr)
    return Pattern(n_dof, indptr, (uniq % n_dof).astype(np.int32), pos.reshape(-1, 9))


def scatter(dofs: np.ndarray, fe: np.ndarray, n_dof: int) -> np.ndarray:
    """Sum element vectors ``fe`` (n, 3) into a global vector on ``dofs`` (-1: dropped); the
    result has the units of ``fe`` (A for loads and residuals)."""
    d = dofs.reshape(-1)
    keep = d >= 0
    return np.bincount(d[keep], weights=fe.reshape(-1)[keep], minlength=n_dof)
