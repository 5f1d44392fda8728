"""The polar mesh's radial rings, magnet ids and sliding band, on small meshes with known
ring counts."""

import numpy as np
import pytest

from ams.fem.geometry import Magnet, Part, SpringGeometry, reference_spring
from ams.fem.materials import linear_iron
from ams.fem.mesh import AIR, MAGNET, MeshSpec, build_mesh

GEOM = reference_spring(linear_iron())


def _rotor_body(mesh):
    """Ring radii (m) of the rotor ring itself (up to the air gap)."""
    return mesh.radii[:mesh.gap_rings[0] + 1]


def _stator_body(mesh):
    return mesh.radii[mesh.gap_rings[1]:]


def test_cells_larger_than_every_interval_leave_one_cell_per_interval():
    # h_r of 50 mm exceeds every gap between the geometry's circles: the rings are the
    # circles themselves
    mesh = build_mesh(GEOM, MeshSpec(36, 0.05, 0.0, 3))
    np.testing.assert_array_equal(_rotor_body(mesh), GEOM.rotor.breakpoints())
    np.testing.assert_array_equal(_stator_body(mesh), GEOM.stator.breakpoints())


def test_an_interval_of_a_whole_number_of_cells_gets_exactly_that_many():
    # uniform 1 mm cells: the rotor's iron 10-24 mm gets 14, its magnets 24-30 mm 6, the
    # stator's magnets 31-37 mm 6 and its iron 37-50 mm 13 (not one more from round-off)
    mesh = build_mesh(GEOM, MeshSpec(36, 1e-3, 0.0, 3))
    np.testing.assert_allclose(_rotor_body(mesh), np.linspace(0.010, 0.030, 21), atol=1e-15)
    np.testing.assert_allclose(_stator_body(mesh), np.linspace(0.031, 0.050, 20), atol=1e-15)


def test_graded_cells_grow_with_the_distance_from_the_gap_and_are_as_few_as_allowed():
    spec = MeshSpec(36, 0.5e-3, 0.3, 3)
    mesh = build_mesh(GEOM, spec)
    g1, g2 = GEOM.gap
    for body, bps, dist in ((_rotor_body(mesh), GEOM.rotor.breakpoints(), lambda r: g1 - r),
                            (_stator_body(mesh), GEOM.stator.breakpoints(), lambda r: r - g2)):
        for a, b in zip(bps[:-1], bps[1:], strict=True):
            rings = body[(body >= a - 1e-15) & (body <= b + 1e-15)]
            size = spec.h_r + spec.grading * min(dist(a), dist(b))  # the interval's cell
            n = rings.size - 1
            np.testing.assert_allclose(np.diff(rings), (b - a) / n, rtol=1e-9)
            assert (b - a) / n <= size * (1 + 1e-9) < (b - a) / (n - 1 if n > 1 else 0.5)


def test_the_default_mesh_is_360_cells_half_a_millimetre_at_the_gap_graded_by_a_tenth():
    # MeshSpec's documented defaults (its signature): n_theta 360, h_r 0.5 mm, grading
    # 0.1 mm per mm, 4 gap layers
    assert MeshSpec() == MeshSpec(360, 0.5e-3, 0.1, 4)
    default, spelled = build_mesh(GEOM), build_mesh(GEOM, MeshSpec(360, 0.5e-3, 0.1, 4))
    np.testing.assert_array_equal(default.radii, spelled.radii)
    assert default.n_theta == 360


def test_magnet_ids_are_minus_one_exactly_outside_the_magnets():
    mesh = build_mesh(GEOM, MeshSpec(36, 2e-3, 0.5, 3))
    inside = mesh.region == MAGNET
    assert np.all(mesh.magnet[~inside] == -1)
    assert set(np.unique(mesh.magnet[inside])) == set(range(len(GEOM.magnets())))


@pytest.mark.parametrize("n_gap", [3, 4, 5, 6, 7, 8])
def test_the_sliding_band_is_the_middle_gap_layer(n_gap):
    mesh = build_mesh(GEOM, MeshSpec(36, 4e-3, 0.5, n_gap))
    first, last = mesh.gap_rings
    assert last - first == n_gap
    position = mesh.band_layer - first  # 0 .. n_gap - 1
    assert abs(position - 0.5 * (n_gap - 1)) <= 0.5


def test_a_ring_magnet_short_of_a_full_turn_by_round_off_meshes_as_one_ring():
    # arc 2 pi (1 - 1e-11): its two edges are one line across 0 (copies 6e-11 rad apart),
    # merged before they are put on the node line
    ring = Magnet(np.pi, 2 * np.pi * (1 - 1e-11), 0.024, 0.030)
    assert not ring.full_ring
    geom = SpringGeometry(Part(0.010, 0.030, (ring,)), Part(0.031, 0.050))
    mesh = build_mesh(geom, MeshSpec(36, 2e-3, 0.5, 3))
    magnet_layers = np.unique(mesh.layer[mesh.region == MAGNET])
    layer_rings = 0.5 * (mesh.radii[magnet_layers] + mesh.radii[magnet_layers + 1])
    assert np.all((layer_rings > 0.024) & (layer_rings < 0.030)) and magnet_layers.size == 3
    in_layers = np.isin(mesh.layer, magnet_layers)
    assert np.all(mesh.region[in_layers] == MAGNET)
    assert np.all(mesh.region[~in_layers] == AIR)
