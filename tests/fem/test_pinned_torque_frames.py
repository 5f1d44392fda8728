"""Fields and torques of a turned rotor in the global frame: element fields against their own
polar components, the Maxwell-stress samples against an independent point location, and the
torque sweep quiet by default."""

import dataclasses

import numpy as np
import pytest
from matplotlib.tri import Triangulation

from ams.fem.fields import element_field
from ams.fem.geometry import reference_spring
from ams.fem.materials import MU0, MagnetMaterial, linear_iron
from ams.fem.mesh import MeshSpec, build_mesh, global_xy, triangles
from ams.fem.solver import prepare, solve
from ams.fem.torque import maxwell, torque_curve, torque_sweep

GEOM = reference_spring(linear_iron(1000.0), magnet=MagnetMaterial("m", 1.3, 1.0))
MODEL = prepare(build_mesh(GEOM, MeshSpec(72, 2e-3, 0.5, 6)))  # band: the 3rd of 6 gap layers
K = 5  # rotor turned by 5 cells (25 degrees)
SOL = solve(MODEL, K * MODEL.mesh.cell_angle)


def test_global_field_of_every_triangle_has_the_polar_components_of_its_own_frame():
    f = element_field(MODEL, SOL)
    phi = np.arctan2(f.y, f.x)  # global polar angle of the centroid
    np.testing.assert_allclose(f.bx * np.cos(phi) + f.by * np.sin(phi), f.br, atol=1e-9)
    np.testing.assert_allclose(-f.bx * np.sin(phi) + f.by * np.cos(phi), f.bt, atol=1e-9)
    # the centroids of the turned mesh are those of the global-frame triangles
    xy = global_xy(MODEL.mesh, K)[triangles(MODEL.mesh, K)].mean(axis=1)
    np.testing.assert_allclose(np.stack([f.x, f.y], axis=1), xy, atol=1e-15)
    assert np.max(np.hypot(f.bx, f.by)) > 0.3  # a real field
    with pytest.raises(dataclasses.FrozenInstanceError):
        f.bx = f.by


def _maxwell_by_point_location(radius, n):
    """The Maxwell-stress torque (N m/m) from ``n`` samples of the global field on the
    circle, each found in the turned mesh by matplotlib's triangle finder."""
    mesh = MODEL.mesh
    xy = global_xy(mesh, K)
    find = Triangulation(xy[:, 0], xy[:, 1], triangles(mesh, K)).get_trifinder()
    phi = (np.arange(n) + 0.5) * 2 * np.pi / n
    x, y = radius * np.cos(phi), radius * np.sin(phi)
    f = element_field(MODEL, SOL)
    e = find(x, y)
    assert np.all(e >= 0)
    b_r = f.bx[e] * np.cos(phi) + f.by[e] * np.sin(phi)
    b_t = -f.bx[e] * np.sin(phi) + f.by[e] * np.cos(phi)
    return radius**2 / MU0 * 2 * np.pi * np.mean(b_r * b_t)


@pytest.mark.parametrize("n", [8, 16])
def test_maxwell_samples_the_global_field_on_both_sides_of_the_band(n):
    # few samples, at (2i + 1) 180/n degrees: never on a node line of the 5-degree grid,
    # and at 0.3 of the layer's depth, never on a diagonal; so each sample lies inside
    # one triangle and the torque depends on where the samples are
    mesh = MODEL.mesh
    for ell in mesh.gap_layers():  # rotor-side layers, the band and stator-side layers
        radius = 0.7 * mesh.radii[ell] + 0.3 * mesh.radii[ell + 1]
        got = maxwell(MODEL, SOL, radius, n)
        assert got == pytest.approx(_maxwell_by_point_location(radius, n), rel=1e-9)
    assert mesh.gap_layers()[0] < mesh.band_layer < mesh.gap_layers()[-1]


def test_torque_sweeps_show_no_progress_bar_unless_asked(capsys):
    angles = np.array([0.0, K * MODEL.mesh.cell_angle])
    a = torque_sweep(MODEL, angles)
    b = torque_curve(MODEL, angles)
    out = capsys.readouterr()
    assert out.err == "" and out.out == ""
    np.testing.assert_allclose(a.torque, b.torque, rtol=1e-12)
    torque_sweep(MODEL, angles, progress=True)
    assert "FE torque curve" in capsys.readouterr().err
