"""The magnetostatic field solver: linear direct solve or Newton with a line search.

:func:`~ams.fem.prepare` turns a mesh into a :class:`Model` (element geometry, materials, magnet
loads, the sparsity pattern of the fixed rotor and stator parts); :func:`solve` computes the
vector potential ``A_z`` (Wb/m) for one rotor angle. For nonlinear iron the Newton
iteration uses the exact tangent of ``H = nu(|B|^2) B``::

    J_e = area * (nu G^T G + 2 nu'(|B|^2) (G^T grad A)(G^T grad A)^T),

and a backtracking line search on the residual norm. Only the band triangles change with
the rotor angle; numbered in the rotor's turned frame the matrix keeps one of two sparsity
patterns, so the fill-reducing order and the symbolic analysis are done once per mesh and
every factorisation is numerical only (:mod:`ams.fem.factor`). Each angle
may start from the previous solution (warm start). A Newton iteration that does not reach
the tolerance raises :class:`ConvergenceError` carrying its residual history.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from ..core.checks import check_instance
from . import assemble, factor
from .materials import MU0, BHCurve, LinearMaterial, Reluctivity, reluctivity
from .mesh import BAND, IRON, MAGNET, PolarMesh, rotation_steps, triangles


class ConvergenceError(RuntimeError):
    """The Newton iteration did not converge; ``residuals`` is its history (relative)."""

    def __init__(self, message: str, residuals: list[float]):
        super().__init__(message)
        self.residuals = residuals


@dataclass
class Model:
    """A prepared field problem on a mesh (see :func:`~ams.fem.prepare`).

    Element arrays (over all triangles, geometry in each triangle's own frame): ``area``
    (m^2), ``grad`` (1/m), ``kloc`` (``area G^T G``), ``nu`` (reluctivity of linear
    elements, m/H; NaN for nonlinear ones), ``br`` (mean remanence vector, T), ``f`` (global
    load vector on the free dofs, A). ``curves`` and ``curve_id`` describe the nonlinear
    elements. ``dof`` maps node -> free dof (-1 on the Dirichlet boundary).
    """

    mesh: PolarMesh
    area: np.ndarray
    grad: np.ndarray
    kloc: np.ndarray
    nu: np.ndarray
    br: np.ndarray
    f: np.ndarray
    dof: np.ndarray
    n_dof: int
    fixed: np.ndarray  # ids of rotor and stator triangles
    band: np.ndarray  # ids of band triangles
    fixed_pattern: assemble.Pattern
    curves: list[Reluctivity]
    curve_id: np.ndarray  # per triangle: index into curves, -1 if linear
    k_linear: sp.csr_matrix  # the fixed parts' matrix of the linear elements
    iron: np.ndarray  # ids of the nonlinear (B-H curve) triangles
    ke_linear: np.ndarray  # nu * kloc, zero on the nonlinear triangles
    _band_cache: dict = field(default_factory=dict)
    _factors: factor.FactorCache = field(default_factory=factor.new_cache)

    @property
    def nonlinear(self) -> bool:
        """True if any element has a B-H curve."""
        return bool(np.any(self.curve_id >= 0))


@dataclass
class Solution:
    """A solved field: rotor ``angle`` (rad) = ``k`` cells, nodal potential ``a`` (Wb/m,
    node order of the mesh), Newton ``iterations``, relative ``residuals`` and the number
    of sparse LDL^T ``factorisations``."""

    angle: float
    k: int
    a: np.ndarray
    iterations: int
    residuals: list[float]
    factorisations: int = 1


def _element_materials(mesh: PolarMesh
                       ) -> tuple[np.ndarray, np.ndarray, list[Reluctivity], np.ndarray]:
    geom = mesh.geometry
    magnets = geom.magnets()
    n = mesh.tri.shape[0]
    nu = np.full(n, 1.0 / MU0)
    curve_id = np.full(n, -1, dtype=np.int64)
    curves: list[Reluctivity] = []
    is_rot = mesh.layer < mesh.band_layer
    for part, sel in ((geom.rotor, is_rot), (geom.stator, mesh.layer > mesh.band_layer)):
        iron = sel & (mesh.region == IRON)
        if part.iron is None or not np.any(iron):
            continue
        if isinstance(part.iron, LinearMaterial):
            nu[iron] = 1.0 / (MU0 * part.iron.mu_r)
        elif isinstance(part.iron, BHCurve):
            ids = [i for i, c in enumerate(curves) if c.curve == part.iron]
            if not ids:
                curves.append(reluctivity(part.iron))
                ids = [len(curves) - 1]
            curve_id[iron] = ids[0]
            nu[iron] = np.nan
    br = np.zeros((n, 2))
    mag = mesh.region == MAGNET
    p = mesh.xy[mesh.tri[mag]]
    mid = 0.5 * (p + np.roll(p, -1, axis=1))  # edge midpoints, (m, 3, 2)
    th = np.arctan2(mid[..., 1], mid[..., 0])
    for i, m in enumerate(magnets):
        sel = mesh.magnet[mag] == i
        if not np.any(sel):
            continue
        psi = m.magnetisation_angle(th[sel])
        br_i = m.material.br * np.stack([np.cos(psi).mean(1), np.sin(psi).mean(1)], axis=1)
        idx = np.flatnonzero(mag)[sel]
        br[idx] = br_i
        nu[idx] = 1.0 / (MU0 * m.material.mu_r)
    return nu, br, curves, curve_id


def prepare(mesh: PolarMesh) -> Model:
    """Element geometry, materials, magnet loads and the fixed sparsity pattern of ``mesh``."""
    check_instance("mesh", mesh, PolarMesh)
    return field_model(mesh)


def field_model(mesh: PolarMesh) -> Model:
    """:func:`~ams.fem.prepare` of a validated ``mesh`` (the package's own call, e.g. the design
    loop's): the same model, without the argument check."""
    area, grad = assemble.gradients(mesh.xy, mesh.tri)
    kloc = assemble.local_stiffness(area, grad)
    nu, br, curves, curve_id = _element_materials(mesh)
    dof = np.full(mesh.n_nodes, -1, dtype=np.int64)
    free = np.setdiff1d(np.arange(mesh.n_nodes), mesh.dirichlet_nodes())
    dof[free] = np.arange(free.size)
    n_dof = free.size
    nu_load = np.where(np.isnan(nu), 0.0, nu)
    fe = assemble.magnet_load(area, grad, nu_load, br)
    f = assemble.scatter(dof[mesh.tri], fe, n_dof)
    fixed = np.flatnonzero(mesh.side != BAND)
    band = np.flatnonzero(mesh.side == BAND)
    fixed_pattern = assemble.pattern(dof[mesh.tri[fixed]], n_dof)
    lin = np.where(np.isnan(nu), 0.0, nu)
    ke_linear = lin[:, None, None] * kloc
    return Model(mesh, area, grad, kloc, nu, br, f, dof, n_dof, fixed, band, fixed_pattern,
                 curves, curve_id, fixed_pattern.matrix(ke_linear[fixed]),
                 np.flatnonzero(curve_id >= 0), ke_linear)


def _band_matrix(model: Model, k: int) -> tuple[sp.csr_matrix, np.ndarray]:
    """The band's stiffness with the rotor turned by ``k`` cells, and its element dofs."""
    hit = model._band_cache.get(k)
    if hit is not None:
        return hit
    tri_b = triangles(model.mesh, k)[model.band]
    dofs = model.dof[tri_b]
    ke = model.nu[model.band, None, None] * model.kloc[model.band]
    rows = np.repeat(dofs, 3, axis=1).ravel()
    cols = np.tile(dofs, (1, 3)).ravel()
    keep = (rows >= 0) & (cols >= 0)
    mat = sp.csr_matrix((ke.ravel()[keep], (rows[keep], cols[keep])),
                        shape=(model.n_dof, model.n_dof))
    if len(model._band_cache) > 4:
        model._band_cache.clear()
    model._band_cache[k] = (mat, dofs)
    return mat, dofs


def _factor(model: Model, k: int, ke_iron: np.ndarray) -> factor.Factor:
    """LDL^T of the global matrix: element matrices ``ke_iron`` on the nonlinear triangles,
    the linear ones elsewhere, rotor turned by ``k`` cells (:mod:`ams.fem.factor`)."""
    ke = model.ke_linear.copy()
    ke[model.iron] = ke_iron
    return factor.factorise(model._factors, model.mesh, model.dof, model.n_dof, k, ke)


def _nonlinear_state(model: Model,
                     a_nodes: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``nu`` and ``dnu/db2`` of every nonlinear element and its ``grad A`` at nodal values."""
    ir = model.iron
    g = np.einsum("eki,ei->ek", model.grad[ir], a_nodes[model.mesh.tri[ir]])  # (n, 2)
    nu = np.empty(ir.size)
    dnu = np.empty(ir.size)
    cid = model.curve_id[ir]
    for i, curve in enumerate(model.curves):
        sel = cid == i
        nu[sel], dnu[sel] = curve(np.einsum("ek,ek->e", g[sel], g[sel]))
    return nu, dnu, g


def _residual(model: Model, a_nodes: np.ndarray, lin_mat: sp.csr_matrix,
              state: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
              ) -> tuple[np.ndarray, tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """Residual ``K(nu(a)) a - f`` on the free dofs (A), and the nonlinear elements' state;
    ``lin_mat`` is the matrix of all linear elements at this angle (band included)."""
    nu, dnu, g = state if state is not None else _nonlinear_state(model, a_nodes)
    ir = model.iron
    re = (model.area[ir] * nu)[:, None] * np.einsum("eki,ek->ei", model.grad[ir], g)
    r = assemble.scatter(model.dof[model.mesh.tri[ir]], re, model.n_dof)
    r += lin_mat @ to_dofs(model, a_nodes) - model.f
    return r, (nu, dnu, g)


def to_dofs(model: Model, a_nodes: np.ndarray) -> np.ndarray:
    """Nodal values (node order) -> the vector of free unknowns (the solver's order)."""
    x = np.empty(model.n_dof)
    free = model.dof >= 0
    x[model.dof[free]] = a_nodes[free]
    return x


def _to_nodes(model: Model, x: np.ndarray) -> np.ndarray:
    a = np.zeros(model.mesh.n_nodes)
    free = model.dof >= 0
    a[free] = x[model.dof[free]]
    return a


def solve(
    model: Model,
    angle: float = 0.0,
    a0: np.ndarray | None = None,
    tol: float = 1e-6,
    max_iter: int = 40,
) -> Solution:
    """Solve the field with the rotor turned by ``angle`` (rad, a multiple of the cell).

    Linear problems: one sparse LDL^T solve. Nonlinear: Newton from ``a0`` (nodal values, e.g.
    the previous angle's solution; default: the linear solve with the initial reluctivity)
    until the residual norm, relative to the magnet load, is below ``tol``; backtracking
    line search halves the step until the residual decreases. Raises
    :class:`ConvergenceError` (with the residual history) after ``max_iter`` iterations.
    """
    mesh = model.mesh
    k = rotation_steps(mesh, angle)
    band_mat, _ = _band_matrix(model, k)
    fnorm = float(np.linalg.norm(model.f)) or 1.0
    if not model.nonlinear:
        mat = model.k_linear + band_mat
        x = _factor(model, k, np.zeros((0, 3, 3))).solve(model.f)
        res = float(np.linalg.norm(mat @ x - model.f)) / fnorm
        return Solution(float(angle), k, _to_nodes(model, x), 1, [res], 1)
    ir = model.iron
    lin_mat = model.k_linear + band_mat
    if a0 is None:
        nu0 = np.empty(ir.size)
        for i, curve in enumerate(model.curves):
            nu0[model.curve_id[ir] == i] = curve(np.zeros(1))[0][0]
        a = _to_nodes(model, _factor(model, k, nu0[:, None, None] * model.kloc[ir]
                                     ).solve(model.f))
    else:
        a = np.array(a0, dtype=float)
    r, state = _residual(model, a, lin_mat)
    history = [float(np.linalg.norm(r)) / fnorm]
    lu, fresh, fresh_ok, n_lu = None, False, False, 0
    for it in range(max_iter):
        if history[-1] < tol:
            return Solution(float(angle), k, a, it, history, n_lu)
        if lu is None or not fresh_ok:
            nu, dnu, g = state
            gt = np.einsum("eki,ek->ei", model.grad[ir], g)  # G^T grad A, (n, 3)
            ke = nu[:, None, None] * model.kloc[ir] + (
                2.0 * model.area[ir] * dnu)[:, None, None] * gt[:, :, None] * gt[:, None, :]
            lu = _factor(model, k, ke)
            fresh, n_lu = True, n_lu + 1
        step = _to_nodes(model, lu.solve(-r))
        s, r0 = 1.0, history[-1]
        while True:
            a_try = a + s * step
            r_try, st_try = _residual(model, a_try, lin_mat)
            n_try = float(np.linalg.norm(r_try)) / fnorm
            if n_try < (1.0 - 1e-4 * s) * r0 or s < 1e-3:
                break
            s *= 0.5
        if n_try >= r0 and not fresh:  # a stale Jacobian failed: refresh and retry
            fresh_ok = False
            continue
        a, r, state = a_try, r_try, st_try
        history.append(n_try)
        # keep the factorisation (a chord step) while it still cuts the residual 5-fold
        fresh_ok = n_try < 0.2 * r0
        fresh = False
    if history[-1] < tol:
        return Solution(float(angle), k, a, max_iter, history, n_lu)
    raise ConvergenceError(
        f"Newton did not converge in {max_iter} iterations at rotor angle {float(angle)} rad: "
        f"relative residuals {', '.join(f'{h:.3e}' for h in history)}", history)
