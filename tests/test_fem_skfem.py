"""Cross-check of ``ams.fem``'s assembly and linear solve against scikit-fem on the same mesh.

scikit-fem sees only the mesh (nodes in the global frame with the rotor turned, triangles
with the sliding band reconnected) and the geometry. Everything else on its side is computed
here, independently of ``ams.fem.assemble`` and of the :class:`~ams.fem.solve.Model`:

* per-element reluctivity ``nu`` (m/H), from each triangle's centroid and the geometry's
  radii and magnet arcs (rotor centroids turned back into the rotor frame), passed to a
  ``BilinearForm`` as a piecewise-constant (P0) field;
* the remanence ``B_r`` (T) at the quadrature points, in the global frame: the magnet's
  magnetisation angle at the point's polar angle in its own ring's frame, turned with the
  rotor;
* the Dirichlet nodes, as the mesh's boundary nodes (the inner and outer circles).

The quadrature is the three-point edge-midpoint rule (exact for the constant stiffness
integrand; for the load it is the rule ``ams`` uses for the mean remanence of a triangle),
so the two assemblies must agree to round-off. The rotor is turned by two angles, because the
band's connectivity and the frame of the rotor's remanence change with the angle.
"""

import numpy as np
import pytest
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

from ams.fem.geometry import Magnet, Part, SpringGeometry, halbach_magnets, pole_magnets
from ams.fem.materials import MU0, MagnetMaterial, linear_iron
from ams.fem.mesh import MeshSpec, build_mesh, global_xy, rotation_steps, triangles
from ams.fem.solve import _band_matrix, prepare, solve

#: Edge-midpoint quadrature on scikit-fem's reference triangle (0,0), (1,0), (0,1).
MIDPOINTS = (np.array([[0.5, 0.5, 0.0], [0.0, 0.5, 0.5]]), np.full(3, 1.0 / 6.0))
SPEC = MeshSpec(n_theta=180, h_r=1e-3, grading=0.3, n_gap=4)
ANGLES_DEG = (0.0, 38.0)  # 0 and 19 angular cells


def mixed_spring() -> SpringGeometry:
    """Linear iron of two permeabilities, magnets of two grades and all three patterns.

    Rotor (10-30 mm): iron 10-26 mm, four radial magnets 24-30 mm (pole arc 2/3, partly sunk
    into the iron, turned by 0.05 rad), one of them replaced by a Halbach-like magnet.
    Stator (31-50 mm): a segmented Halbach ring of 12 touching parallel magnets 31-36 mm,
    turned by 0.3 deg so that its edges are off the angular grid, on iron 37-50 mm (air
    36-37 mm). (Unturned, the shared edges fall at half cells of the 2-degree grid, where
    ``build_mesh`` currently moves two neighbouring node lines onto one edge and makes
    zero-area triangles; this cross-check is what found that.)
    """
    m_rot = MagnetMaterial("rotor grade", 1.30, 1.05)
    m_sta = MagnetMaterial("stator grade", 1.20, 1.10)
    rot = list(pole_magnets(2, 2 / 3, 0.024, 0.030, 0.05, "radial", m_rot))
    m0 = rot[0]
    rot[0] = Magnet(m0.center, m0.arc, m0.r_in, m0.r_out, 0.3, "halbach", -2.0, m_rot)
    rotor = Part(0.010, 0.030, tuple(rot), linear_iron(800.0), 0.010, 0.026)
    halbach = halbach_magnets(2, 3, 0.031, 0.036, offset=np.deg2rad(0.3), material=m_sta)
    stator = Part(0.031, 0.050, halbach, linear_iron(1500.0), 0.037, 0.050)
    return SpringGeometry(rotor, stator)


def element_materials(geom: SpringGeometry, centroid: np.ndarray, alpha: float):
    """Reluctivity (m/H) and magnet id (-1: none) of elements with ``centroid`` (2, n) in m
    (global frame), the rotor turned by ``alpha`` rad; magnets override the back iron."""
    r = np.hypot(centroid[0], centroid[1])
    th = np.arctan2(centroid[1], centroid[0])
    nu = np.full(r.size, 1.0 / MU0)
    mag = np.full(r.size, -1)
    first = 0
    g1, g2 = geom.gap
    for part, sel, turn in ((geom.rotor, r < g1, alpha), (geom.stator, r > g2, 0.0)):
        if part.iron is not None:
            nu[sel & (part.iron_r_in < r) & (r < part.iron_r_out)] = 1.0 / (MU0 * part.iron.mu_r)
        for i, m in enumerate(part.magnets):
            inside = sel & (m.r_in < r) & (r < m.r_out) & m.contains_angle(th - turn)
            nu[inside] = 1.0 / (MU0 * m.material.mu_r)
            mag[inside] = first + i
        first += len(part.magnets)
    return nu, mag


def remanence(geom: SpringGeometry, x: np.ndarray, mag: np.ndarray, alpha: float):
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


def skfem_problem(mesh, k: int):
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


def rel_diff(a, b) -> float:
    """``max |a - b| / max |b|`` for dense or sparse arrays."""
    d = a - b
    d = d.toarray() if hasattr(d, "toarray") else np.asarray(d)
    scale = b.toarray() if hasattr(b, "toarray") else np.asarray(b)
    return float(np.max(np.abs(d)) / np.max(np.abs(scale)))


@pytest.fixture(scope="module")
def mesh_and_model():
    """The mixed linear spring on ``SPEC`` and its prepared ``ams`` model."""
    mesh = build_mesh(mixed_spring(), SPEC)
    return mesh, prepare(mesh)


def test_band_connectivity_differs_between_the_two_angles(mesh_and_model):
    mesh, _ = mesh_and_model
    k0, k1 = (rotation_steps(mesh, np.deg2rad(a)) for a in ANGLES_DEG)
    assert k0 != k1
    assert np.any(triangles(mesh, k0) != triangles(mesh, k1))


@pytest.mark.parametrize("angle_deg", ANGLES_DEG)
def test_assembly_and_solution_match_scikit_fem(mesh_and_model, angle_deg):
    mesh, model = mesh_and_model
    angle = np.deg2rad(angle_deg)
    k = rotation_steps(mesh, angle)
    kmat, f, dnodes = skfem_problem(mesh, k)
    # same Dirichlet nodes; restrict scikit-fem's system to ams's free dofs, in ams's order
    np.testing.assert_array_equal(dnodes, np.sort(mesh.dirichlet_nodes()))
    node_of_dof = np.empty(model.n_dof, dtype=np.int64)
    free = np.flatnonzero(model.dof >= 0)
    node_of_dof[model.dof[free]] = free
    k_sk = kmat[node_of_dof][:, node_of_dof]
    k_ams = model.k_linear + _band_matrix(model, k)[0]
    assert rel_diff(k_ams, k_sk) < 1e-12
    assert rel_diff(model.f, f[node_of_dof]) < 1e-12
    # nonzero load, in every kind of magnet (a sign or frame error would not cancel)
    assert np.max(np.abs(f)) > 0
    # the solved potential with A_z = 0 on both circles
    a_sk = skfem_solve(*condense(kmat, f, D=dnodes))
    a_ams = solve(model, angle).a
    assert rel_diff(a_ams, a_sk) < 1e-10
