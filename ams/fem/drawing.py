"""Drawings of a spring geometry and its field (for the book's figures; lengths in mm).

:func:`draw_geometry` draws back irons, magnets (coloured by polarity, with magnetisation
arrows) and the air gap to scale; :func:`draw_field` a colour map of ``|B|`` (T) with flux
lines (contours of ``A_z``) and the geometry's outlines on top.
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Wedge
from matplotlib.tri import Triangulation

from .geometry import SpringGeometry

IRON_COLOR = "0.72"
OUT_COLOR, IN_COLOR = "#d62728", "#1f77b4"


def draw_geometry(ax: plt.Axes, geometry: SpringGeometry, filled: bool = True,
                  arrows: bool = True) -> None:
    """Draw ``geometry`` into ``ax`` (mm): irons grey, magnets red (magnetised outward) or
    blue (inward) with arrows; ``filled=False`` draws outlines only."""
    kw = {"lw": 0.8, "ec": "k"}
    for part in (geometry.rotor, geometry.stator):
        if part.iron is not None:
            ax.add_patch(Wedge((0, 0), 1e3 * part.iron_r_out, 0, 360,
                               width=1e3 * (part.iron_r_out - part.iron_r_in),
                               fc=IRON_COLOR if filled else "none", **kw))
        for m in part.magnets:
            out = np.cos(m.direction) > 0
            a0, a1 = np.rad2deg(m.edges())
            fc = (OUT_COLOR if out else IN_COLOR) if filled else "none"
            ax.add_patch(Wedge((0, 0), 1e3 * m.r_out, a0, a1, width=1e3 * (m.r_out - m.r_in),
                               fc=fc, **kw))
            if arrows:
                rm, t = 0.5e3 * (m.r_in + m.r_out), m.center
                d = 0.4e3 * (m.r_out - m.r_in) * (1 if out else -1)
                ax.annotate("", xy=((rm + d) * np.cos(t), (rm + d) * np.sin(t)),
                            xytext=((rm - d) * np.cos(t), (rm - d) * np.sin(t)),
                            arrowprops={"arrowstyle": "->", "color": "w" if filled else "k",
                                        "lw": 1.2})
    for r in (geometry.rotor.r_in, geometry.stator.r_out):
        ax.add_patch(Wedge((0, 0), 1e3 * r, 0, 360, width=0, fc="none", ec="k", lw=0.5))
    lim = 1.05e3 * geometry.stator.r_out
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    ax.set_aspect("equal")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")


def draw_field(ax: plt.Axes, picture: dict, n_lines: int = 24) -> object:
    """``|B|`` colour map and flux lines of a field ``picture`` (keys ``xy``, ``tri``, ``b``,
    ``a``, ``geometry``, as from ``ams.results.component_design.field_picture``); returns
    the colour map's mappable (for a colour bar)."""
    xy = 1e3 * np.asarray(picture["xy"])
    tri = Triangulation(xy[:, 0], xy[:, 1], picture["tri"])
    pc = ax.tripcolor(tri, facecolors=picture["b"], cmap="magma", vmin=0.0,
                      vmax=float(np.percentile(picture["b"], 99.5)))
    ax.tricontour(tri, picture["a"], levels=n_lines, colors="w", linewidths=0.5)
    draw_geometry(ax, picture["geometry"], filled=False, arrows=False)
    ax.grid(False)
    return pc


