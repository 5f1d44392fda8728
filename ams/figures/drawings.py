"""Pictures of the machine for the book: the four-bar drawn from :mod:`ams.drivetrain.linkage`, a
sketch of the adaptive spring, the outlines of a spring geometry on a field plot and an
overview of the toolchain. Lengths in m (drawn in mm where stated); angles in rad."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Arc, FancyBboxPatch, Rectangle

from ..core.params import Linkage
from ..drivetrain import linkage
from .plots import COLORS


def _mid(p, q):
    return 0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1])


def four_bar(ax: plt.Axes, link: Linkage, theta_init: float, branch: int = 1,
             ghosts: int = 0) -> None:
    """Draw the four-bar of Table 1 at crank angle ``theta_init`` (rad, from the ground line
    O2-O4, counter-clockwise) on ``branch`` (+1: rocker pin above the ground line), with the
    joints, the link lengths, the angle and where motor, spring and load sit (Figure 4);
    ``ghosts`` further positions over one crank turn in light grey."""
    for th in theta_init + np.linspace(0, 2 * np.pi, ghosts + 1)[1:-1] if ghosts else ():
        g = linkage.joint_positions(th, link, branch)
        ax.plot([1e3 * float(g[k][0]) for k in ("O2", "A", "B", "O4")],
                [1e3 * float(g[k][1]) for k in ("O2", "A", "B", "O4")], color="0.8", lw=0.8,
                zorder=0)
    j = {k: (float(x), float(y)) for k, (x, y) in
         linkage.joint_positions(theta_init, link, branch).items()}
    mm = {k: (1e3 * x, 1e3 * y) for k, (x, y) in j.items()}
    o2, a, b, o4 = mm["O2"], mm["A"], mm["B"], mm["O4"]
    ax.plot([o2[0], o4[0]], [0, 0], color="0.6", lw=5, solid_capstyle="round", zorder=1)
    for (p, q), color in (((o2, a), COLORS["spring"]), ((a, b), "0.25"), ((b, o4), COLORS["none"])):
        ax.plot([p[0], q[0]], [p[1], q[1]], color=color, lw=3, solid_capstyle="round", zorder=2)
    for p in mm.values():
        ax.plot(*p, "o", ms=7, mfc="w", mec="k", zorder=3)
    offsets = {"O2": (4, -16), "A": (-14, 8), "B": (6, 8), "O4": (6, -14)}
    for name, p in mm.items():
        ax.annotate(name, p, xytext=offsets[name], textcoords="offset points", fontsize=10,
                    fontweight="bold")
    lengths = {"a": ((o2, a), link.crank_length), "b": ((a, b), link.coupler_length),
               "c": ((b, o4), link.rocker_length), "d": ((o2, o4), link.ground_length)}
    for name, ((p, q), value) in lengths.items():
        x, y = _mid(p, q)
        off = {"a": (-30, -18), "b": (-20, 12), "d": (4, -14)}.get(name, (4, 5))
        ax.annotate(f"{name} = {1e3 * value:.0f} mm", (x, y), xytext=off,
                    textcoords="offset points", fontsize=9)
    r = 0.5 * 1e3 * link.crank_length
    ax.add_patch(Arc(o2, 2 * r, 2 * r, theta1=0.0, theta2=np.degrees(theta_init % (2 * np.pi)),
                     color="k", lw=0.8))
    ax.annotate(f"θ_init = {theta_init:g} rad", (0, r), xytext=(-20, 6), textcoords="offset points",
                fontsize=9)
    ax.annotate("motor + spring\non the crank axle", o2, xytext=(-75, -55),
                textcoords="offset points", fontsize=9, color=COLORS["spring"],
                arrowprops={"arrowstyle": "->", "color": COLORS["spring"]})
    ax.annotate("load J_l on\nthe rocker", o4, xytext=(-60, -48), textcoords="offset points",
                fontsize=9, color=COLORS["none"],
                arrowprops={"arrowstyle": "->", "color": COLORS["none"]})
    ax.text(0.99, 0.99, f"branch {branch:+d}: rocker pin\n{'above' if branch > 0 else 'below'} "
            "the ground line", transform=ax.transAxes, ha="right", va="top", fontsize=9)
    ax.set_aspect("equal")
    ax.set_xlim(-80, 1e3 * link.ground_length + 40)
    ax.set_ylim(-85, 1e3 * link.rocker_length + 40)
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")


def adaptive_spring_sketch(ax: plt.Axes, phi1: float = 0.3, phi2: float = -0.3) -> None:
    """Sketch of the adaptive spring (Figure 2, bottom): two rotor-stator pairs in series on
    one shaft; each stator can turn (by ``phi1``, ``phi2``, rad) and is held by a brake."""
    ax.set_axis_off()
    ax.plot([0, 10], [0, 0], color="0.3", lw=6, solid_capstyle="butt", zorder=1)
    ax.text(8.3, 0.35, "shaft θ\n(crank axle)", fontsize=9)
    for x0, phi, name in ((2.0, phi1, "1"), (6.0, phi2, "2")):
        ax.add_patch(Rectangle((x0, -1.2), 0.7, 2.4, fc=COLORS["spring"], ec="k", zorder=2))
        ax.add_patch(Rectangle((x0 + 0.8, -2.0), 0.7, 4.0, fc=COLORS["none"], ec="k", zorder=2))
        ax.add_patch(Rectangle((x0 + 1.6, 2.0), 0.5, 0.8, fc="0.7", ec="k", hatch="//"))
        ax.add_patch(Rectangle((x0 + 1.6, -2.8), 0.5, 0.8, fc="0.7", ec="k", hatch="//"))
        ax.text(x0 + 0.35, -1.6, f"rotor {name}", ha="center", va="top", fontsize=9)
        ax.text(x0 + 1.15, 2.4, f"stator {name}", ha="center", va="bottom", fontsize=9)
        ax.text(x0 + 2.2, 2.4, "brake", ha="left", va="center", fontsize=9)
        ax.text(x0 + 1.15, -3.3, f"stator turned by φ{name} = {phi:+.2f} rad", ha="center",
                va="top", fontsize=9)
    ax.text(5.0, 4.0, "T = A sin(n(θ+φ1)) + A sin(n(θ+φ2))  (Eq. 2-4)", ha="center",
            fontsize=9)
    ax.set_xlim(-0.2, 10.2)
    ax.set_ylim(-4.2, 4.6)


def spring_outlines(ax: plt.Axes, geometry, angle: float = 0.0, scale: float = 1e3,
                    color: str = "w") -> None:
    """Outline the rings, back irons and magnets of an ``ams.fem`` spring geometry on
    ``ax`` (coordinates in m times ``scale``), the rotor turned by ``angle`` (rad)."""
    t = np.linspace(0, 2 * np.pi, 361)
    for part, turn in ((geometry.rotor, angle), (geometry.stator, 0.0)):
        radii = {part.r_in, part.r_out}
        if part.iron is not None:
            radii |= {part.iron_r_in, part.iron_r_out}
        for r in radii:
            if r > 0:
                ax.plot(scale * r * np.cos(t), scale * r * np.sin(t), color=color, lw=0.6)
        for m in part.magnets:
            lo, hi = (e + turn for e in m.edges())
            th = np.linspace(lo, hi, 60)
            xs = np.concatenate([m.r_in * np.cos(th), m.r_out * np.cos(th[::-1]),
                                 [m.r_in * np.cos(lo)]])
            ys = np.concatenate([m.r_in * np.sin(th), m.r_out * np.sin(th[::-1]),
                                 [m.r_in * np.sin(lo)]])
            ax.plot(scale * xs, scale * ys, color=color, lw=0.9)


def toolchain(ax: plt.Axes, chapters: dict[str, str] | None = None) -> None:
    """The reproduction's toolchain as one picture: spring model -> co-design OCP -> FE
    component design -> test rig, each box naming what it computes. ``chapters`` maps a
    box's key (``springs``, ``ocp``, ``fem``, ``rig``) to a note shown under it."""
    ax.set_axis_off()
    boxes = [
        ("springs", "spring model\nunits, adaptive\nspring (Sec. 2)"),
        ("ocp", "co-design OCP\nfour-bar, spring\n(Sec. 3)"),
        ("fem", "FE component\ndesign, 2D\n(Sec. 4)"),
        ("rig", "test rig\nclosed loop\n(Sec. 5)"),
    ]
    w, h, gap = 2.6, 1.5, 0.8
    for i, (key, text) in enumerate(boxes):
        x = i * (w + gap)
        ax.add_patch(FancyBboxPatch((x, 0), w, h, boxstyle="round,pad=0.05",
                                    fc="#eef3fb", ec=COLORS["none"], lw=1.2))
        ax.text(x + w / 2, h / 2, text, ha="center", va="center", fontsize=9)
        if chapters and key in chapters:
            ax.text(x + w / 2, -0.2, chapters[key], ha="center", va="top", fontsize=9,
                    color="0.35", linespacing=1.1)
        if i:
            ax.annotate("", (x - 0.05, h / 2), (x - gap + 0.05, h / 2),
                        arrowprops={"arrowstyle": "-|>", "color": "0.3", "lw": 1.4})
    ax.annotate("T(θ), inertia", (w + gap / 2, h + 0.1), ha="center",
                fontsize=9, color="0.35")
    ax.annotate("optimal A, φ", (2 * w + 1.5 * gap, h + 0.1), ha="center", fontsize=9,
                color="0.35")
    ax.annotate("designed spring", (3 * w + 2.5 * gap, h + 0.1), ha="center", fontsize=9,
                color="0.35")
    ax.set_xlim(-0.2, 4 * w + 3 * gap + 0.2)
    ax.set_ylim(-1.5 if chapters else -0.9, h + 0.6)


def model_blocks(ax: plt.Axes) -> None:
    """The structure of the drivetrain model (Eq. 5) as four blocks in a row, motor to
    load."""
    ax.set_axis_off()
    blocks = ["motor\nideal torque\nsource T_motor",
              "crank axle\nJ_motor + J_crank\n+ J_spring, c_crank,\nT_spring(θ_motor)",
              "four-bar\n(massless)\nω_rocker =\nr(θ) ω_motor",
              "rocker\nload J_load,\nc_load"]
    xs = [0.11, 0.38, 0.65, 0.89]
    texts = [ax.text(x, 0.5, text, ha="center", va="center", fontsize=9,
                     bbox={"boxstyle": "round", "fc": "w", "ec": "0.3"})
             for x, text in zip(xs, blocks, strict=True)]
    for left, right in zip(texts[:-1], texts[1:], strict=True):  # box edge to box edge
        ax.annotate("", (0.0, 0.5), (1.0, 0.5), xycoords=right, textcoords=left,
                    arrowprops={"arrowstyle": "->", "color": "0.3", "shrinkA": 2,
                                "shrinkB": 2})
    ax.set_xlim(0, 1)
    ax.set_ylim(0, 1)


#: Colours of the four cases of Table 5 in the rig chapter's figures.
CASE_COLORS = {"benchmark": "0.45", "OCP": COLORS["none"], "AMS": COLORS["aux"],
               "OCP + AMS": COLORS["spring"]}


def rig_traces(traces: dict, names: list[str]) -> plt.Figure:
    """Figures 15 and 16 of the paper from the rig's traces (``name -> RigTrace`` of
    ``ams.results.rig.trace``): reference and measured speed (rad/s) with the bounds
    for each case, measured torque (N m) and cumulative Eq. 9 energies (J) of the
    benchmark and OCP + AMS, against time (s)."""
    fig, axes = plt.subplots(3, 2, figsize=(6.8, 8.0), sharex=True, layout="constrained")
    for ax, name in zip(axes[:2].ravel(), names, strict=True):
        tr = traces[name]
        t = tr.time[:-1]
        ax.fill_between(t, tr.lower, tr.upper, color=COLORS["paper"], alpha=0.25,
                        label="bounds")
        ax.plot(t, tr.omega_ref, color="k", lw=0.8, label="ω_ref")
        ax.plot(t, tr.omega_meas, color=CASE_COLORS[name], lw=0.8, label="ω_meas")
        ax.set_title(name, fontsize=10)
        ax.set_ylabel("rad/s")
    fig.legend(*axes[0, 0].get_legend_handles_labels(), loc="outside upper center", ncol=3,
               fontsize=9)
    for name in ("benchmark", "OCP + AMS"):
        tr = traces[name]
        t = tr.time[:-1]
        axes[2, 0].plot(t, tr.torque, color=CASE_COLORS[name], lw=0.7, label=name)
        axes[2, 1].plot(t, tr.energy_mechanical, color=CASE_COLORS[name], lw=1.2,
                        label=f"{name}, mechanical")
        axes[2, 1].plot(t, tr.energy_electrical, color=CASE_COLORS[name], lw=1.2, ls="--",
                        label=f"{name}, electrical")
    axes[2, 0].set_ylabel("T_meas (N m)")
    axes[2, 1].set_ylabel("energy (J)")
    for ax in axes[2]:
        ax.set_xlabel("time (s)")
    handles, labels = axes[2, 1].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=2, fontsize=9)
    return fig
