"""Cross-check of ``ams.fem``'s assembly and linear solve against scikit-fem on the same mesh.

scikit-fem sees only the mesh (nodes in the global frame with the rotor turned, triangles
with the sliding band reconnected) and the geometry. Everything else on its side is computed
here, independently of ``ams.fem.solver``'s element data:

* per-element reluctivity ``nu`` (m/H), from each triangle's centroid and the geometry's
  radii and magnet arcs (rotor centroids turned back into the rotor frame), passed to a
  ``BilinearForm`` as a piecewise-constant (P0) field;
* the remanence ``B_r`` (T) at the quadrature points, in the global frame: the magnet's
  magnetisation angle at the point's polar angle in its own ring's frame, turned with the
  rotor;
* the Dirichlet nodes, as the mesh's boundary nodes (the inner and outer circles).

The quadrature is the three-point edge-midpoint rule (exact for the constant stiffness
integrand; for the load it is the rule ``ams`` uses for the mean remanence of a triangle),
so the two assemblies must agree to round-off. Used by the FE chapter and by
``tests/test_fem_skfem.py``. Linear materials only (scikit-fem gets ``mu_r`` of the iron).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from skfem import (
    Basis,
    BilinearForm,
    ElementTriP0,
    ElementTriP1,
    LinearForm,
    MeshTri,
    asm,
    condense,
)
from skfem import solve as skfem_solve
from skfem.helpers import dot, grad

from . import assemble
from .geometry import SpringGeometry
from .materials import MU0, LinearMaterial
from .mesh import PolarMesh, global_xy, rotation_steps, triangles
from .solver import Model, solve

#: Edge-midpoint quadrature on scikit-fem's reference triangle (0,0), (1,0), (0,1).
MIDPOINTS = (np.array([[0.5, 0.5, 0.0], [0.0, 0.5, 0.5]]), np.full(3, 1.0 / 6.0))


def element_materials(geom: SpringGeometry, centroid: np.ndarray, alpha: float
                      ) -> tuple[np.ndarray, np.ndarray]:
    """Reluctivity (m/H) and magnet id (-1: none) of elements with ``centroid`` (2, n) in m
    (global frame), the rotor turned by ``alpha`` rad; magnets override the back iron.
    Linear iron only (``ValueError`` for a B-H curve)."""
    r = np.hypot(centroid[0], centroid[1])
    th = np.arctan2(centroid[1], centroid[0])
    nu = np.full(r.size, 1.0 / MU0)
    mag = np.full(r.size, -1)
    first = 0
    g1, g2 = geom.gap
    for part, sel, turn in ((geom.rotor, r < g1, alpha), (geom.stator, r > g2, 0.0)):
        if part.iron is not None:
            if not isinstance(part.iron, LinearMaterial):
                raise ValueError("the scikit-fem cross-check needs linear iron, got "
                                 f"{part.iron.name!r}")
            nu[sel & (part.iron_r_in < r) & (r < part.iron_r_out)] = 1.0 / (MU0 * part.iron.mu_r)
        for i, m in enumerate(part.magnets):
            inside = sel & (m.r_in < r) & (r < m.r_out) & m.contains_angle(th - turn)
            nu[inside] = 1.0 / (MU0 * m.material.mu_r)
            mag[inside] = first + i
        first += len(part.magnets)
    return nu, mag


def remanence(geom: SpringGeometry, x: np.ndarray, mag: np.ndarray, alpha: float) -> np.ndarray:
    """Remanence (T), shape (2, n_elements, n_points), at quadrature points ``x`` (2, n, q)
    in m (global frame) of elements with magnet ids ``mag``, rotor turned by ``alpha``."""
    th = np.arctan2(x[1], x[0])
    br = np.zeros_like(x)
    n_rot = len(geom.rotor.magnets)
    for i, m in enumerate(geom.magnets()):
        sel = mag == i
        turn = alpha if i < n_rot else 0.0
        psi = m.magnetisation_angle(th[sel] - turn) + turn
        br[0, sel] = m.material.br * np.cos(psi)
        br[1, sel] = m.material.br * np.sin(psi)
    return br


@BilinearForm
def stiffness(u, v, w):
    """``nu grad u . grad v``: ``nu`` in m/H, so the matrix is in m/H (= A m/Wb)."""
    return w.nu * dot(grad(u), grad(v))


@LinearForm
def magnet_load(v, w):
    """``nu_m (B_rx dv/dy - B_ry dv/dx)``: ``nu`` in m/H, ``B_r`` in T, the vector in A."""
    return w.nu * (w.brx * v.grad[1] - w.bry * v.grad[0])


def skfem_problem(mesh: PolarMesh, k: int) -> tuple[sp.csr_matrix, np.ndarray, np.ndarray]:
    """scikit-fem's stiffness (A/Wb), load (A) and Dirichlet nodes for ``mesh`` with the
    rotor turned by ``k`` cells, in ``mesh``'s node order."""
    geom = mesh.geometry
    alpha = k * mesh.cell_angle
    m = MeshTri(np.ascontiguousarray(global_xy(mesh, k).T),
                np.ascontiguousarray(triangles(mesh, k).T))
    basis = Basis(m, ElementTriP1(), quadrature=MIDPOINTS)
    nu, mag = element_materials(geom, m.p[:, m.t].mean(axis=1), alpha)
    nu_q = basis.with_element(ElementTriP0()).interpolate(nu)
    br = remanence(geom, np.asarray(basis.global_coordinates()), mag, alpha)
    kmat = asm(stiffness, basis, nu=nu_q)
    f = asm(magnet_load, basis, nu=nu_q, brx=br[0], bry=br[1])
    return kmat, f, m.boundary_nodes()


def rel_diff(a: np.ndarray | sp.spmatrix | float,
             b: np.ndarray | sp.spmatrix | float) -> float:
    """``max |a - b| / max |b|`` (-) for dense or sparse arrays (``b`` not all zero)."""
    if not hasattr(a, "toarray"):
        a = np.asarray(a, dtype=float)
    if not hasattr(b, "toarray"):
        b = np.asarray(b, dtype=float)
    d = a - b
    d = d.toarray() if hasattr(d, "toarray") else np.asarray(d)
    scale = b.toarray() if hasattr(b, "toarray") else np.asarray(b)
    return float(np.max(np.abs(d)) / np.max(np.abs(scale)))


@dataclass(frozen=True)
class Crosscheck:
    """``ams`` against scikit-fem at one rotor ``angle`` (rad): largest relative differences
    (-) of the stiffness matrix, the magnet load and the solved ``A_z``; whether the
    Dirichlet nodes agree; the largest load entry (A), nonzero when magnets are loaded."""

    angle: float
    n_dof: int
    stiffness: float
    load: float
    potential: float
    same_dirichlet: bool
    max_load: float


def crosscheck(model: Model, angles: tuple[float, ...]) -> list[Crosscheck]:
    """Assemble and solve ``model`` (linear materials) with ``ams`` and with scikit-fem at
    each rotor angle in ``angles`` (rad, whole cells) and compare (see the module text)."""
    angles = tuple(np.asarray(angles, dtype=float).ravel())
    if model.nonlinear:
        raise ValueError("crosscheck: model has B-H iron; expected linear materials only")
    mesh = model.mesh
    node_of_dof = np.empty(model.n_dof, dtype=np.int64)
    free = np.flatnonzero(model.dof >= 0)
    node_of_dof[model.dof[free]] = free
    out = []
    for angle in angles:
        k = rotation_steps(mesh, angle)
        kmat, f, dnodes = skfem_problem(mesh, k)
        same = np.array_equal(dnodes, np.sort(mesh.dirichlet_nodes()))
        # ams's own assembly of the whole system at this angle (fixed parts + band)
        k_ams = assemble.pattern(model.dof[triangles(mesh, k)], model.n_dof).matrix(
            model.nu[:, None, None] * model.kloc)
        a_sk = skfem_solve(*condense(kmat, f, D=dnodes))
        out.append(Crosscheck(
            angle=float(angle), n_dof=int(model.n_dof),
            stiffness=rel_diff(k_ams, kmat[node_of_dof][:, node_of_dof]),
            load=rel_diff(model.f, f[node_of_dof]),
            potential=rel_diff(solve(model, angle).a, a_sk),
            same_dirichlet=bool(same), max_load=float(np.max(np.abs(f)))))
    return out
