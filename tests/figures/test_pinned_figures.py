"""The book's figure helpers: the data drawn is the data given, fonts of at least 9 pt,
figures at most 7 in wide, axis labels with units, legends off the axes, texts and
drawings inside their axes, and the schematic drawings' geometry (centred on the shaft,
symmetric, nothing overlapping)."""

from __future__ import annotations

from types import SimpleNamespace

import matplotlib

matplotlib.use("Agg")

import matplotlib as mpl  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.patches import Arc, FancyBboxPatch, Rectangle  # noqa: E402

from ams.core.params import default_setup  # noqa: E402
from ams.drivetrain import linkage  # noqa: E402
from ams.figures import drawings, plots  # noqa: E402


@pytest.fixture
def ax(request):
    """An axes of the size the book draws the figure at (7 x 3 in unless marked)."""
    size = getattr(request, "param", (7.0, 3.0))
    fig, ax = plt.subplots(figsize=size)
    yield ax
    plt.close(fig)


def _texts(ax):
    return [t for t in ax.texts if t.get_text()]


def _inside_axes(ax, tol: float = 1.0, within: str = "axes") -> list[str]:
    """Texts whose drawn box leaves the axes (or the figure; pixels)."""
    fig = ax.figure
    fig.canvas.draw()
    box = ax.get_window_extent() if within == "axes" else fig.bbox
    out = []
    for t in _texts(ax):
        b = t.get_window_extent()
        if (b.x0 < box.x0 - tol or b.x1 > box.x1 + tol or b.y0 < box.y0 - tol
                or b.y1 > box.y1 + tol):
            out.append(t.get_text())
    return out


# --------------------------------------------------------------------------- style
def test_style_sizes():
    with mpl.rc_context():
        plots.use_style()
        assert mpl.rcParams["figure.figsize"][0] <= 7.0
        assert mpl.rcParams["font.size"] >= 9 and mpl.rcParams["legend.fontsize"] >= 9
        assert mpl.rcParams["axes.grid"] is True


def test_radian_ticks(ax):
    plots.radian_ticks(ax)
    assert ax.get_xticks() == pytest.approx(np.arange(5) * np.pi / 2)
    assert [t.get_text() for t in ax.get_xticklabels()] == ["0", "π/2", "π", "3π/2", "2π"]
    plots.radian_ticks(ax, hi=4 * np.pi, step=np.pi, axis="y")
    assert [t.get_text() for t in ax.get_yticklabels()] == ["0", "π", "2π", "3π", "4π"]


def test_mark_equilibria_positions_and_kinds(ax):
    """T = sin(theta - 0.3) N m: unstable (open) at 0.3, stable (filled) at 0.3 + pi."""
    theta = np.linspace(0, 2 * np.pi, 64)
    plots.mark_equilibria(ax, theta, np.sin(theta - 0.3))
    marks = sorted((float(line.get_xdata()[0]), line.get_markerfacecolor())
                   for line in ax.lines)
    assert [m[0] for m in marks] == pytest.approx([0.3, 0.3 + np.pi], abs=1e-4)
    assert [m[1] for m in marks] == ["w", "k"]
    assert all(line.get_ydata()[0] == 0.0 for line in ax.lines)


def test_table_markdown():
    text = plots.table([(1, "a|b")], ["x", "y"])
    assert text == "| x | y |\n|---|---|\n| 1 | a\\|b |"


# --------------------------------------------------------------------------- four-bar
def _lines_by_color(ax, color):
    return [line for line in ax.lines if mpl.colors.same_color(line.get_color(), color)]


def test_four_bar_draws_the_joints_and_links_of_the_linkage(ax):
    link = default_setup().linkage
    drawings.four_bar(ax, link, 3.3)
    j = {k: (1e3 * float(x), 1e3 * float(y))
         for k, (x, y) in linkage.joint_positions(3.3, link, 1).items()}
    joints = sorted((float(line.get_xdata()[0]), float(line.get_ydata()[0]))
                    for line in ax.lines if line.get_marker() == "o")
    assert np.ravel(joints) == pytest.approx(np.ravel(sorted(j.values())))
    segments = {tuple(np.round(np.r_[line.get_xdata(), line.get_ydata()], 9))
                for line in ax.lines if len(line.get_xdata()) == 2}
    for p, q in (("O2", "A"), ("A", "B"), ("B", "O4")):
        assert tuple(np.round([j[p][0], j[q][0], j[p][1], j[q][1]], 9)) in segments
    assert tuple(np.round([j["O2"][0], j["O4"][0], 0.0, 0.0], 9)) in segments  # ground
    labels = {t.get_text(): t.xy for t in ax.texts if " mm" in t.get_text()}
    mids = {"a": ("O2", "A"), "b": ("A", "B"), "c": ("B", "O4"), "d": ("O2", "O4")}
    lengths = {"a": link.crank_length, "b": link.coupler_length, "c": link.rocker_length,
               "d": link.ground_length}
    for name, (p, q) in mids.items():
        xy = labels[f"{name} = {1e3 * lengths[name]:.0f} mm"]
        assert xy == pytest.approx(((j[p][0] + j[q][0]) / 2, (j[p][1] + j[q][1]) / 2))
    (arc,) = [p for p in ax.patches if isinstance(p, Arc)]
    assert (arc.theta1, arc.theta2) == pytest.approx((0.0, np.degrees(3.3)))
    assert arc.width == pytest.approx(1e3 * link.crank_length)
    assert any("branch +1: rocker pin\nabove" in t.get_text() for t in ax.texts)
    assert ax.get_xlabel() == "x (mm)" and ax.get_ylabel() == "y (mm)"
    assert all(t.get_fontsize() >= 9 for t in ax.texts)
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    xs, ys = zip(*j.values(), strict=True)
    assert x0 < min(xs) and max(xs) < x1 and y0 < min(ys) and max(ys) < y1
    assert all(m < 100 for m in (min(xs) - x0, x1 - max(xs), min(ys) - y0, y1 - max(ys)))


def test_four_bar_ghosts_over_one_turn(ax):
    link = default_setup().linkage
    drawings.four_bar(ax, link, 3.3, branch=-1, ghosts=4)
    ghosts = _lines_by_color(ax, "0.8")
    assert len(ghosts) == 3
    for k, line in enumerate(ghosts, 1):
        g = linkage.joint_positions(3.3 + k * np.pi / 2, link, -1)
        want = [1e3 * float(g[n][0]) for n in ("O2", "A", "B", "O4")]
        assert list(line.get_xdata()) == pytest.approx(want)
    assert any("branch -1: rocker pin\nbelow" in t.get_text() for t in ax.texts)


# --------------------------------------------------------------------------- sketches
def _rects(ax):
    return [p for p in ax.patches if isinstance(p, Rectangle)]


def test_adaptive_spring_sketch_geometry(ax):
    """Each rotor and stator centred on the shaft, the stator the taller; the two brakes of
    a stator mirror each other about the shaft and touch its ends, beside it; nothing
    overlaps; every label inside the axes, at least 9 pt."""
    drawings.adaptive_spring_sketch(ax, 0.3, -0.3)
    rects = _rects(ax)
    assert len(rects) == 8
    for r in rects:
        x, y, w, h = r.get_x(), r.get_y(), r.get_width(), r.get_height()
        for other in rects:
            if other is r:
                continue
            ox, oy, ow, oh = (other.get_x(), other.get_y(), other.get_width(),
                              other.get_height())
            overlap = min(x + w, ox + ow) - max(x, ox) > 1e-9 and \
                min(y + h, oy + oh) - max(y, oy) > 1e-9
            assert not overlap
    for unit in range(2):
        rotor, stator, top, bottom = rects[4 * unit: 4 * unit + 4]
        for part in (rotor, stator):
            assert part.get_y() + part.get_height() / 2 == pytest.approx(0.0)
        assert stator.get_height() > rotor.get_height()
        assert stator.get_x() > rotor.get_x() + rotor.get_width()
        assert (top.get_x(), top.get_width()) == (bottom.get_x(), bottom.get_width())
        assert top.get_y() == pytest.approx(-(bottom.get_y() + bottom.get_height()))
        assert top.get_height() == pytest.approx(bottom.get_height())
        assert top.get_y() == pytest.approx(stator.get_y() + stator.get_height())
        gap = top.get_x() - (stator.get_x() + stator.get_width())
        assert 0 <= gap <= 0.2
        (label,) = [t for t in ax.texts if t.get_text() == "brake"
                    and top.get_x() <= t.get_position()[0] <= top.get_x() + 1.0
                    and abs(t.get_position()[1] - top.get_y() - top.get_height() / 2) < 0.5]
        assert label.get_position()[0] >= top.get_x()
    texts = [t.get_text() for t in _texts(ax)]
    assert "stator turned by φ1 = +0.30 rad" in texts
    assert "stator turned by φ2 = -0.30 rad" in texts
    assert all(t.get_fontsize() >= 9 for t in _texts(ax))
    assert _inside_axes(ax) == []
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    for r in rects:
        assert x0 <= r.get_x() and r.get_x() + r.get_width() <= x1
        assert y0 <= r.get_y() and r.get_y() + r.get_height() <= y1


def test_spring_outlines_draw_the_geometry(ax):
    """Circles at every nonzero radius (scaled), and each magnet's closed outline between
    its radii and its edges turned by the rotor angle."""
    class Magnet:
        def __init__(self, lo, hi):
            self.r_in, self.r_out, self._e = 0.02, 0.025, (lo, hi)

        def edges(self):
            return self._e

    rotor = SimpleNamespace(r_in=0.0, r_out=0.025, iron=None, magnets=[Magnet(0.1, 0.9)])
    stator = SimpleNamespace(r_in=0.026, r_out=0.04, iron="M-19", iron_r_in=0.035,
                             iron_r_out=0.04, magnets=[])
    drawings.spring_outlines(ax, SimpleNamespace(rotor=rotor, stator=stator), angle=0.5,
                             color="k")
    circles = sorted(round(float(np.max(line.get_xdata())), 9) for line in ax.lines
                     if len(line.get_xdata()) == 361)
    assert circles == pytest.approx([25.0, 26.0, 35.0, 40.0])
    for line in ax.lines:
        if len(line.get_xdata()) == 361:  # a whole circle about the axis
            radius = np.hypot(line.get_xdata(), line.get_ydata())
            assert radius == pytest.approx(np.full(361, radius[0]))
    (mag,) = [line for line in ax.lines if len(line.get_xdata()) != 361]
    x, y = np.asarray(mag.get_xdata()), np.asarray(mag.get_ydata())
    r, th = np.hypot(x, y), np.arctan2(y, x)
    assert r.min() == pytest.approx(20.0) and r.max() == pytest.approx(25.0)
    assert (th.min(), th.max()) == pytest.approx((0.6, 1.4))
    assert (x[0], y[0]) == pytest.approx((x[-1], y[-1]))  # closed


@pytest.mark.parametrize("ax", [(7.0, 2.3)], indirect=True)
def test_toolchain_layout(ax):
    """Four boxes left to right, texts at their centres, an arrow in each gap pointing to
    the next box, the hand-off labels above those gaps, everything inside the axes."""
    drawings.toolchain(ax, {"springs": "one", "rig": "four"})
    boxes = [p for p in ax.patches if isinstance(p, FancyBboxPatch)]
    assert len(boxes) == 4
    edges = [(b.get_x(), b.get_x() + b.get_width(), b.get_y(), b.get_y() + b.get_height())
             for b in boxes]
    for (_, r0, _, _), (l1, _, _, _) in zip(edges[:-1], edges[1:], strict=True):
        assert r0 < l1
    for (left, right, bottom, top), text in zip(edges, [t for t in ax.texts
                                                       if "(Sec." in t.get_text()],
                                                strict=True):
        assert text.get_position() == pytest.approx(((left + right) / 2, (bottom + top) / 2))
    arrows = [t for t in ax.texts if t.get_text() == ""]
    assert len(arrows) == 3
    for (_, r0, _, _), (l1, _, _, _), a in zip(edges[:-1], edges[1:], arrows, strict=True):
        start, end = a.xyann, a.xy
        assert r0 <= start[0] < end[0] <= l1
    handoffs = [t for t in ax.texts if t.get_text() in ("T(θ), inertia", "optimal A, φ",
                                                        "designed spring")]
    for (_, r0, _, top), (l1, _, _, _), t in zip(edges[:-1], edges[1:], handoffs,
                                                  strict=True):
        assert r0 < t.xy[0] < l1 and t.xy[1] > top
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    assert x0 < edges[0][0] - 0.05 and edges[-1][1] + 0.05 < x1
    assert x1 - edges[-1][1] < 0.5 and edges[0][0] - x0 < 0.5
    assert y0 < min(e[2] for e in edges) and max(e[3] for e in edges) < y1
    assert _inside_axes(ax) == []
    assert all(t.get_fontsize() >= 9 for t in _texts(ax))


@pytest.mark.parametrize("ax", [(7.0, 2.3)], indirect=True)
def test_toolchain_without_notes_keeps_its_boxes_inside(ax):
    drawings.toolchain(ax)
    boxes = [p for p in ax.patches if isinstance(p, FancyBboxPatch)]
    y0, y1 = ax.get_ylim()
    assert all(y0 < b.get_y() - 0.05 and b.get_y() + b.get_height() + 0.05 < y1 for b in boxes)
    assert _inside_axes(ax) == []


@pytest.mark.parametrize("ax", [(7.0, 1.2)], indirect=True)
def test_model_blocks_layout(ax):
    """Four blocks in a row inside the figure, an arrow from each block to the next."""
    drawings.model_blocks(ax)
    blocks = [t for t in ax.texts if t.get_text()]
    xs = [t.get_position()[0] for t in blocks]
    assert len(blocks) == 4 and xs == sorted(xs)
    arrows = [t for t in ax.texts if t.get_text() == ""]
    for left, right, a in zip(blocks[:-1], blocks[1:], arrows, strict=True):
        # from the right edge of a block's box to the left edge of the next one's
        assert a.anncoords is left and a.xycoords is right
        assert a.xyann == (1.0, 0.5) and a.xy == (0.0, 0.5)
    renderer = ax.figure.canvas.get_renderer()
    ax.figure.canvas.draw()
    boxes = [t.get_bbox_patch().get_window_extent(renderer) for t in blocks]
    assert all(a.x1 < b.x0 for a, b in zip(boxes[:-1], boxes[1:], strict=True)), \
        "the block boxes overlap"
    assert _inside_axes(ax, within="figure") == []


# --------------------------------------------------------------------------- rig traces
def _trace(k: float) -> SimpleNamespace:
    t = np.linspace(0, 1, 11)
    n = t[:-1]
    return SimpleNamespace(time=t, omega_ref=10 + k + 0 * n, omega_meas=10 + k + 0.1 * n,
                           lower=9 + k + 0 * n, upper=11 + k + 0 * n, torque=k * n,
                           energy_mechanical=k * n**2, energy_electrical=2 * k * n**2)


def test_rig_traces_plots_the_given_traces():
    names = ["benchmark", "OCP", "AMS", "OCP + AMS"]
    traces = {n: _trace(float(k + 1)) for k, n in enumerate(names)}
    fig = drawings.rig_traces(traces, names)
    try:
        axes = fig.axes
        assert len(axes) == 6 and fig.get_figwidth() <= 7.0
        for ax, name in zip(axes[:4], names, strict=True):
            assert ax.get_title() == name and ax.get_ylabel() == "rad/s"
            tr = traces[name]
            meas = [line for line in ax.lines if line.get_label() == "ω_meas"][0]
            assert meas.get_xdata() == pytest.approx(tr.time[:-1])
            assert meas.get_ydata() == pytest.approx(tr.omega_meas)
        torque_ax, energy_ax = axes[4], axes[5]
        assert torque_ax.get_ylabel() == "T_meas (N m)"
        assert energy_ax.get_ylabel() == "energy (J)"
        assert [line.get_label() for line in torque_ax.lines] == ["benchmark", "OCP + AMS"]
        assert torque_ax.lines[1].get_ydata() == pytest.approx(traces["OCP + AMS"].torque)
        assert energy_ax.lines[2].get_ydata() == pytest.approx(
            traces["OCP + AMS"].energy_mechanical)
        assert all(ax.get_xlabel() == "time (s)" for ax in (torque_ax, energy_ax))
        assert len(fig.legends) == 2 and all(ax.get_legend() is None for ax in axes)
        assert all(t.get_fontsize() >= 9 for lg in fig.legends for t in lg.get_texts())
        with pytest.raises(ValueError):
            drawings.rig_traces(traces, names[:3])
    finally:
        plt.close(fig)
