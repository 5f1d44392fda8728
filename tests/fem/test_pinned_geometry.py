"""The verification spring's documented radii, the Halbach ring's numbering with an offset,
the linear iron's documented default and the 3D pieces of a magnet."""

import inspect

import numpy as np
import pytest

from ams.fem import magnets3d as m3d
from ams.fem.geometry import Magnet, halbach_magnets, reference_spring
from ams.fem.materials import LinearMaterial, linear_iron


def _radii(part):
    return (part.r_in, part.r_out, part.iron_r_in, part.iron_r_out,
            sorted({(m.r_in, m.r_out) for m in part.magnets}))


def test_reference_spring_has_the_documented_radii():
    # reference_spring's docstring, mm: rotor ring 10-30 (back iron 10-24, magnets 24-30),
    # air gap 30-31, stator ring 31-50 (magnets 31-37, back iron 37-50)
    iron = linear_iron()
    ironless, backed, sunk = (reference_spring(), reference_spring(iron),
                              reference_spring(iron, sunk=True))
    assert _radii(ironless.rotor) == (0.010, 0.030, 0.0, 0.0, [(0.024, 0.030)])
    assert _radii(ironless.stator) == (0.031, 0.050, 0.0, 0.0, [(0.031, 0.037)])
    assert _radii(backed.rotor) == (0.010, 0.030, 0.010, 0.024, [(0.024, 0.030)])
    assert _radii(backed.stator) == (0.031, 0.050, 0.037, 0.050, [(0.031, 0.037)])
    # sunk: the iron fills the rings up to the air gap between the magnets
    assert _radii(sunk.rotor) == (0.010, 0.030, 0.010, 0.030, [(0.024, 0.030)])
    assert _radii(sunk.stator) == (0.031, 0.050, 0.031, 0.050, [(0.031, 0.037)])
    for g in (ironless, backed, sunk):
        assert g.gap == (0.030, 0.031)


@pytest.mark.parametrize("outward", [True, False])
def test_halbach_segments_count_up_from_the_offset(outward):
    # segment i is centred at t_i = offset + i 2 pi / n and magnetised at the angle
    # offset + (1 -+ p)(t_i - offset) from the x axis (p pole pairs)
    p, per_pole, offset = 2, 3, 0.4
    mags = halbach_magnets(p, per_pole, 0.024, 0.030, outward, offset)
    n = 2 * p * per_pole
    w = 2 * np.pi / n
    assert len(mags) == n
    s = 1 - p if outward else 1 + p
    for i, m in enumerate(mags):
        assert m.center == pytest.approx(offset + i * w, abs=1e-12)
        assert m.arc == pytest.approx(w, abs=1e-12)
        psi = m.magnetisation_angle(np.array([m.center]))[0]
        assert np.cos(psi - (offset + s * i * w)) == pytest.approx(1.0, abs=1e-12)
    # with an offset the ring is the ring without one, turned by the offset
    plain = halbach_magnets(p, per_pole, 0.024, 0.030, outward)
    for a, b in zip(mags, plain, strict=True):
        assert (a.center, a.direction) == pytest.approx((b.center + offset, b.direction),
                                                        abs=1e-12)


def test_linear_iron_defaults_to_the_documented_relative_permeability_1000():
    iron = linear_iron()
    assert iron == LinearMaterial("linear iron (mu_r=1000)", 1000.0)
    assert iron == linear_iron(1000.0)


def test_a_magnets_3d_pieces_tile_its_arc_and_carry_its_magnetisation():
    magnet = Magnet(0.3, 0.8, 0.024, 0.030, np.pi)  # radial, magnetised inward
    length = 0.02
    pieces = m3d.segments(magnet, length)
    # the default cut is the one the 3D torque uses by default
    assert len(pieces) == inspect.signature(m3d.torque_3d).parameters["n_sub"].default == 8
    edges = np.array([p.dimension[3:] for p in pieces])
    lo, hi = np.rad2deg(magnet.edges())
    np.testing.assert_allclose(edges.ravel()[[0, -1]], [lo, hi], atol=1e-12)
    np.testing.assert_allclose(edges[1:, 0], edges[:-1, 1], atol=1e-12)  # no gap, no overlap
    np.testing.assert_allclose(np.diff(edges, axis=1), (hi - lo) / 8, rtol=1e-12)
    for p, (a, b) in zip(pieces, np.deg2rad(edges), strict=True):
        np.testing.assert_allclose(p.dimension[:3], (0.024, 0.030, length))
        mid = 0.5 * (a + b)  # inward: minus the radial unit vector at the piece's centre
        np.testing.assert_allclose(p.polarization, -magnet.material.br * np.array(
            [np.cos(mid), np.sin(mid), 0.0]), atol=1e-12)
