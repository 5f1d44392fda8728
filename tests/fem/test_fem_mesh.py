"""Geometry validation, the polar mesh with exact magnet edges and the sliding band."""

import numpy as np
import pytest

from ams.fem.geometry import (
    Magnet,
    Part,
    SpringGeometry,
    halbach_magnets,
    pole_magnets,
    reference_spring,
)
from ams.fem.materials import linear_iron
from ams.fem.mesh import (
    BAND,
    IRON,
    MAGNET,
    MeshSpec,
    build_mesh,
    global_xy,
    rotation_steps,
    triangles,
)


def _areas(p):
    u, v = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
    return 0.5 * (u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0])


def test_bad_geometry_raises_naming_the_problem():
    mags = pole_magnets(2, 2 / 3, 0.024, 0.030)
    with pytest.raises(ValueError, match="out of order"):
        Part(0.030, 0.010, mags)
    with pytest.raises(ValueError, match="outside its ring"):
        Part(0.010, 0.028, mags)
    with pytest.raises(ValueError, match="overlap"):
        Part(0.010, 0.030, (Magnet(0.0, 1.0, 0.024, 0.030), Magnet(0.9, 1.0, 0.025, 0.029)))
    with pytest.raises(ValueError, match="back iron"):
        Part(0.010, 0.030, mags, linear_iron(), 0.020, 0.040)
    with pytest.raises(ValueError, match="rings overlap"):
        SpringGeometry(Part(0.010, 0.032, ()), Part(0.031, 0.050, ()))
    with pytest.raises(ValueError, match="radii out of order"):
        Magnet(0.0, 1.0, 0.03, 0.02)
    with pytest.raises(ValueError, match="pole arc"):
        Magnet(0.0, 7.0, 0.02, 0.03)
    with pytest.raises(ValueError, match="pattern"):
        Magnet(0.0, 1.0, 0.02, 0.03, pattern="spiral")


def test_touching_magnets_are_not_overlapping():
    mags = pole_magnets(2, 1.0, 0.024, 0.030)  # full pole coverage: neighbours touch
    assert len(Part(0.010, 0.030, mags).magnets) == 4


def test_every_circle_and_magnet_edge_is_a_mesh_line():
    # an asymmetric rotor with off-grid edges: nodes must move onto them, not snap
    rot = Part(0.010, 0.030, (Magnet(0.1234, 0.9, 0.024, 0.030), Magnet(2.5, 1.3, 0.026, 0.030,
                                                                          np.pi)),
               linear_iron(), 0.010, 0.026)
    sta = Part(0.031, 0.050, pole_magnets(2, 0.7, 0.031, 0.036, 0.05), linear_iron(), 0.036,
               0.050)
    geom = SpringGeometry(rot, sta)
    mesh = build_mesh(geom, MeshSpec(120, 1e-3, 0.1, 3))
    for r in list(rot.breakpoints()) + list(sta.breakpoints()):
        assert np.min(np.abs(mesh.radii - r)) < 1e-15
    for part, rings in ((rot, range(mesh.gap_rings[0] + 1)),
                        (sta, range(mesh.gap_rings[1], mesh.radii.size))):
        for e in part.edge_angles():
            for i in rings:
                d = np.abs(np.mod(mesh.theta[i] - e + np.pi, 2 * np.pi) - np.pi)
                assert d.min() < 1e-12
    # the regions' areas converge to the exact sector areas (chords vs arcs: O(h^2))
    area = _areas(mesh.xy[mesh.tri])
    m0 = rot.magnets[0]
    exact = 0.5 * m0.arc * (m0.r_out**2 - m0.r_in**2)
    assert area[mesh.magnet == 0].sum() == pytest.approx(exact, rel=1e-3)
    iron_rot = (mesh.region == IRON) & (mesh.layer < mesh.band_layer)
    exact_iron = np.pi * (0.026**2 - 0.010**2) - 0.5 * 0.9 * (0.026**2 - 0.024**2)  # sunk
    assert area[iron_rot].sum() == pytest.approx(exact_iron, rel=1e-3)
    assert np.sum(mesh.region == MAGNET) > 0


def test_edges_in_one_cell_raise():
    rot = Part(0.010, 0.030, (Magnet(0.0, 0.01, 0.024, 0.030),))
    geom = SpringGeometry(rot, Part(0.031, 0.050, ()))
    with pytest.raises(ValueError, match="one angular cell"):
        build_mesh(geom, MeshSpec(36, 1e-3, 0.1, 3))


def test_sliding_band_rotation_is_exact_and_unrepresentable_angles_raise():
    mesh = build_mesh(reference_spring(), MeshSpec(72, 2e-3, 0.1, 3))
    cell = 2 * np.pi / 72
    assert rotation_steps(mesh, 5 * cell) == 5
    assert rotation_steps(mesh, -cell) == 71
    with pytest.raises(ValueError, match="not a multiple"):
        rotation_steps(mesh, 0.5 * cell)
    with pytest.raises(ValueError, match="not a multiple"):
        rotation_steps(mesh, np.deg2rad(1.0))
    # after rotation the band triangles join rotor nodes that sit exactly where the
    # unrotated band expects them: the band's shape does not change
    for k in (0, 1, 17, 71):
        xy = global_xy(mesh, k)
        tri = triangles(mesh, k)[mesh.side == BAND]
        np.testing.assert_allclose(xy[tri], mesh.xy[mesh.tri[mesh.side == BAND]], atol=1e-15)
    # every node is used and the triangles tile the annulus
    xy = global_xy(mesh, 9)
    p = xy[triangles(mesh, 9)]
    area = _areas(p)
    assert np.all(area > 0)
    chord = 0.5 * 72 * np.sin(cell) * (mesh.radii[-1] ** 2 - mesh.radii[0] ** 2)
    assert area.sum() == pytest.approx(chord, rel=1e-12)


def test_bad_mesh_spec_raises():
    with pytest.raises(ValueError, match="n_gap"):
        MeshSpec(n_gap=2)
    with pytest.raises(ValueError, match="h_r"):
        MeshSpec(h_r=0.0)
    with pytest.raises(ValueError, match="n_theta"):
        MeshSpec(n_theta=10.5)


def test_outward_halbach_ring_has_its_strong_side_outside():
    from ams.fem.exact import exact_solution, exact_torque
    from ams.fem.geometry import halbach_magnets

    stator = Part(0.031, 0.050, pole_magnets(2, 1.0, 0.031, 0.037), linear_iron(), 0.037, 0.05)
    angles = np.deg2rad(np.arange(0.0, 91.0, 6.0))
    amp = {}
    for outward in (True, False):
        rotor = Part(0.010, 0.030, halbach_magnets(2, 3, 0.024, 0.030, outward))
        torque = exact_torque(exact_solution(SpringGeometry(rotor, stator)), angles)
        amp[outward] = np.max(np.abs(torque))
    assert amp[True] > 3 * amp[False]


def test_shared_magnet_edges_on_half_cells_make_no_degenerate_triangles():
    """Touching magnets whose shared edge falls on half a cell: the two floating-point
    copies of the edge must land on one node line (regression)."""
    geometry = SpringGeometry(Part(0.01, 0.03),
                              Part(0.031, 0.05, halbach_magnets(2, 3, 0.031, 0.036)))
    mesh = build_mesh(geometry, MeshSpec(180, 1e-3, 0.3, 4))
    p = mesh.xy[mesh.tri]
    area = 0.5 * ((p[:, 1, 0] - p[:, 0, 0]) * (p[:, 2, 1] - p[:, 0, 1])
                  - (p[:, 2, 0] - p[:, 0, 0]) * (p[:, 1, 1] - p[:, 0, 1]))
    assert area.min() > 1e-3 * np.median(area)
