"""The design space's geometry pinned by hand (no FE solve, no committed result): the
radii of every magnet and of both back irons, flush and with the magnets sunk into the
iron (Sec. 4.2), and the magnets' angles and directions."""

from __future__ import annotations

import numpy as np
import pytest

from ams.fem.design import space as dsp
from ams.fem.materials import linear_iron

IRON = linear_iron(1000.0)


@pytest.mark.parametrize("sink", [0.0, 0.5e-3])
def test_radii_flush_and_sunk(sink: float) -> None:
    lim = dsp.GeometryLimits(sink=sink)
    space = dsp.DesignSpace(n_magnets=4, base=0.1, limits=lim, iron=IRON)
    thick = np.array([[2e-3, 3e-3, 2.5e-3, 4e-3], [1e-3, 2e-3, 3e-3, 1.5e-3]])
    x = dsp.make_vector(space, polarity=np.array([[0, 1, 0, 1], [1, 1, 0, 0]]), coverage=0.5,
                        thickness=thick, shift=np.array([[0.0, 0.1, -0.1, 0.0], [0.2, 0, 0, 0]]))
    g = dsp.to_geometry(space, x)
    # the rings keep the fixed radii of the limits
    assert (g.rotor.r_in, g.rotor.r_out) == (0.010, 0.030)
    assert (g.stator.r_in, g.stator.r_out) == (0.031, 0.050)
    # rotor magnets stand on the rotor iron, stator magnets hang from the stator iron
    for i, m in enumerate(g.rotor.magnets):
        assert (m.r_in, m.r_out) == pytest.approx((0.024, 0.024 + thick[0, i]), abs=1e-15)
    for i, m in enumerate(g.stator.magnets):
        assert (m.r_in, m.r_out) == pytest.approx((0.037 - thick[1, i], 0.037), abs=1e-15)
    # the iron between the magnets rises by the sink depth towards the air gap
    assert (g.rotor.iron_r_in, g.rotor.iron_r_out) == pytest.approx((0.010, 0.024 + sink))
    assert (g.stator.iron_r_in, g.stator.iron_r_out) == pytest.approx((0.037 - sink, 0.050))
    pitch = 2 * np.pi / 4
    np.testing.assert_allclose([m.center for m in g.rotor.magnets],
                               0.1 + (np.arange(4) + [0.0, 0.1, -0.1, 0.0]) * pitch)
    np.testing.assert_allclose([m.arc for m in g.stator.magnets], 0.5 * pitch)
    np.testing.assert_allclose([m.direction for m in g.rotor.magnets], [0, np.pi, 0, np.pi])
    np.testing.assert_allclose(dsp.from_geometry(space, g), x, atol=1e-15)
    assert dsp.magnet_area(g) == pytest.approx(
        sum(0.5 * 0.5 * pitch * ((0.024 + t) ** 2 - 0.024**2) for t in thick[0])
        + sum(0.5 * 0.5 * pitch * (0.037**2 - (0.037 - t) ** 2) for t in thick[1]))


def test_a_sink_deeper_than_the_thinnest_magnet_is_refused() -> None:
    space = dsp.DesignSpace(n_magnets=4, limits=dsp.GeometryLimits(sink=1.5e-3), iron=IRON)
    x = dsp.make_vector(space, 0, 0.5, np.array([2e-3, 2e-3, 1e-3, 2e-3]), 0.0)
    with pytest.raises(dsp.InfeasibleDesign, match="sink depth"):
        dsp.to_geometry(space, x)
    assert dsp.GeometryLimits().max_thickness == pytest.approx(0.006)


def test_neighbour_gap_by_hand() -> None:
    """Coverage 0.5, magnets 0 and 1 shifted towards each other by 0.24 pitch: edge to
    edge 0.52 - 0.5 = 0.02 pitch = 1.8 deg, below the default 1.5 cells of 2.5 deg."""
    space = dsp.DesignSpace(n_magnets=4, iron=IRON, coverage=(0.5, 0.5))
    assert space.min_gap == pytest.approx(np.deg2rad(1.5 * 2.5))
    shift = np.array([[0.24, -0.24, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0]])
    x = dsp.make_vector(space, 0, 0.5, 2e-3, shift)
    with pytest.raises(dsp.InfeasibleDesign, match="rotor magnets 0 and 1 are 1.80 deg apart"):
        dsp.to_geometry(space, x)
    ok = dsp.make_vector(space, 0, 0.5, 2e-3, 0.5 * shift)  # 0.26 pitch = 23.4 deg apart
    assert len(dsp.to_geometry(space, ok).rotor.magnets) == 4
    last = np.array([[0.0, 0.0, 0.0, 0.24], [0.0, 0.0, 0.0, 0.0]])
    last[0, 0] = -0.24  # magnets 3 and 0, across the wrap-around
    with pytest.raises(dsp.InfeasibleDesign, match="rotor magnets 3 and 0 are 1.80 deg apart"):
        dsp.to_geometry(space, dsp.make_vector(space, 0, 0.5, 2e-3, last))
