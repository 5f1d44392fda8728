"""Cross-check of ``ams.fem``'s assembly and linear solve against scikit-fem on the same mesh.

The comparison itself is :func:`ams.fem.crosscheck.crosscheck` (the FE chapter shows it on a
smaller spring): scikit-fem sees only the mesh and the geometry and computes reluctivities,
remanence and Dirichlet nodes on its own. Here it runs on a spring with all three
magnetisation patterns and two magnet grades. The rotor is turned by two angles, because the
band's connectivity and the frame of the rotor's remanence change with the angle.
"""

import numpy as np
import pytest

from ams.fem.crosscheck import crosscheck
from ams.fem.geometry import Magnet, Part, SpringGeometry, halbach_magnets, pole_magnets
from ams.fem.materials import MagnetMaterial, linear_iron
from ams.fem.mesh import MeshSpec, build_mesh, rotation_steps, triangles
from ams.fem.solver import prepare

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
    _, model = mesh_and_model
    (check,) = crosscheck(model, (np.deg2rad(angle_deg),))
    assert check.same_dirichlet
    assert check.stiffness < 1e-12
    assert check.load < 1e-12
    # nonzero load, in every kind of magnet (a sign or frame error would not cancel)
    assert check.max_load > 0
    # the solved potential with A_z = 0 on both circles
    assert check.potential < 1e-10
