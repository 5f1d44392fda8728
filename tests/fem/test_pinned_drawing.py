"""The drawings of a spring (book figures) put every part where the geometry has it, in mm."""

import matplotlib

matplotlib.use("Agg")  # drawn into memory only

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.colors import same_color  # noqa: E402
from matplotlib.patches import Wedge  # noqa: E402

from ams.fem.drawing import IN_COLOR, IRON_COLOR, OUT_COLOR, draw_field, draw_geometry  # noqa: E402
from ams.fem.geometry import reference_spring  # noqa: E402
from ams.fem.materials import linear_iron  # noqa: E402
from ams.fem.mesh import MeshSpec, build_mesh  # noqa: E402

GEOM = reference_spring(linear_iron())


@pytest.fixture
def ax():
    fig, axis = plt.subplots()
    yield axis
    plt.close(fig)


def _wedges(axis):
    return [p for p in axis.patches if isinstance(p, Wedge)]


def test_irons_magnets_and_boundary_circles_are_drawn_to_scale_in_mm(ax):
    draw_geometry(ax, GEOM)
    wedges = _wedges(ax)
    for w in wedges:
        assert tuple(w.center) == (0.0, 0.0)
    irons = [w for w in wedges if same_color(w.get_facecolor(), IRON_COLOR)]
    got = sorted((w.r, w.width, w.theta1, w.theta2) for w in irons)
    want = sorted((1e3 * p.iron_r_out, 1e3 * (p.iron_r_out - p.iron_r_in), 0, 360)
                  for p in (GEOM.rotor, GEOM.stator))
    np.testing.assert_allclose(got, want, rtol=1e-12)
    # magnets: outward (direction 0) red, inward (pi) blue, each on its own arc and radii
    mags = GEOM.magnets()
    drawn = [w for w in wedges if w not in irons and w.width]
    assert len(drawn) == len(mags)
    for w, m in zip(drawn, mags, strict=True):
        colour = OUT_COLOR if np.cos(m.direction) > 0 else IN_COLOR
        assert same_color(w.get_facecolor(), colour)
        np.testing.assert_allclose([w.r, w.width, w.theta1, w.theta2],
                                   [1e3 * m.r_out, 1e3 * (m.r_out - m.r_in),
                                    *np.rad2deg(m.edges())], rtol=1e-12, atol=1e-12)
    # the two boundary circles: full circles of zero width at the problem's radii
    circles = [w for w in wedges if not w.width]
    assert sorted((w.r, w.theta1, w.theta2, w.width) for w in circles) == [
        pytest.approx((1e3 * r, 0, 360, 0), abs=1e-12)
        for r in (GEOM.rotor.r_in, GEOM.stator.r_out)]
    lim = 1.05e3 * GEOM.stator.r_out
    assert ax.get_xlim() == pytest.approx((-lim, lim)) and ax.get_ylim() == pytest.approx(
        (-lim, lim))


def test_magnetisation_arrows_span_eight_tenths_of_the_magnet_along_its_centre_line(ax):
    draw_geometry(ax, GEOM)
    arrows = ax.texts
    mags = GEOM.magnets()
    assert len(arrows) == len(mags)
    for a, m in zip(arrows, mags, strict=True):
        head, tail = np.asarray(a.xy), np.asarray(a.xyann)
        out = 1.0 if np.cos(m.direction) > 0 else -1.0
        u = np.array([np.cos(m.center), np.sin(m.center)])
        # the arrow points along the magnetisation, centred on the magnet's mid radius
        np.testing.assert_allclose(head - tail, out * 0.8e3 * (m.r_out - m.r_in) * u,
                                   atol=1e-9)
        np.testing.assert_allclose(0.5 * (head + tail), 0.5e3 * (m.r_in + m.r_out) * u,
                                   atol=1e-9)


def test_outlines_only_draw_no_fill_and_no_arrows(ax):
    draw_geometry(ax, GEOM, filled=False, arrows=False)
    assert not ax.texts
    assert all(w.get_facecolor()[3] == 0.0 for w in _wedges(ax))


def test_field_colours_run_from_zero_to_the_995_per_mille_point_of_the_flux_density(ax):
    mesh = build_mesh(GEOM, MeshSpec(36, 4e-3, 0.5, 3))
    b = np.linspace(0.0, 2.0, mesh.tri.shape[0]) ** 2
    picture = {"xy": mesh.xy, "tri": mesh.tri, "b": b, "a": mesh.xy[:, 0],
               "geometry": GEOM}
    pc = draw_field(ax, picture, n_lines=5)
    assert pc.get_clim() == pytest.approx((0.0, np.percentile(b, 99.5)), rel=1e-12)
