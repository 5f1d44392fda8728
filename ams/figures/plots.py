"""One plotting style for the book: every chapter calls ``use_style()`` and these
small helpers, so figures look alike. Angles on axes are shown in rad."""

from __future__ import annotations

from collections.abc import Sequence

import matplotlib as mpl
import matplotlib.pyplot as plt
import numpy as np

#: Colours for "paper" (grey), "ours without spring" and "ours with spring".
COLORS = {"paper": "0.55", "none": "#1f77b4", "spring": "#d62728", "aux": "#2ca02c"}


def use_style() -> None:
    """Set the book's matplotlib style (sizes, grid, fonts)."""
    mpl.rcParams.update({
        "figure.figsize": (7.0, 3.6),
        "figure.dpi": 150,
        "savefig.dpi": 150,
        "axes.grid": True,
        "grid.alpha": 0.3,
        "axes.spines.top": False,
        "axes.spines.right": False,
        "font.size": 10,
        "legend.fontsize": 9,
        "legend.frameon": False,
        "lines.linewidth": 1.6,
    })


def radian_ticks(ax: plt.Axes, lo: float = 0.0, hi: float = 2 * np.pi, step: float = np.pi / 2,
                 axis: str = "x") -> None:
    """Label an angle axis (rad) in multiples of pi."""
    ticks = np.arange(lo, hi + 1e-9, step)

    def label(t: float) -> str:
        k = t / np.pi
        if abs(k) < 1e-9:
            return "0"
        frac = {0.25: "π/4", 0.5: "π/2", 0.75: "3π/4", 1.0: "π", 1.5: "3π/2", 2.0: "2π"}
        sign = "−" if k < 0 else ""
        return sign + frac.get(round(abs(k), 4), f"{abs(k):g}π")

    labels = [label(t) for t in ticks]
    if axis == "x":
        ax.set_xticks(ticks, labels)
    else:
        ax.set_yticks(ticks, labels)


def mark_equilibria(ax: plt.Axes, theta: np.ndarray, torque: np.ndarray) -> None:
    """Mark the zeros of a spring torque: stable (dT/dtheta < 0, filled) and unstable
    (dT/dtheta > 0, open) equilibria, including zeros at the ends of the range."""
    theta, torque = np.asarray(theta, dtype=float), np.asarray(torque, dtype=float)
    tiny = 1e-9 * np.max(np.abs(torque))
    slope = np.gradient(torque, theta)
    points = [(theta[i], slope[i]) for i in np.flatnonzero(np.abs(torque) <= tiny)]
    s = np.sign(torque)
    for i in np.flatnonzero(s[:-1] * s[1:] < 0):
        k = (torque[i + 1] - torque[i]) / (theta[i + 1] - theta[i])
        points.append((theta[i] - torque[i] / k, k))
    for t0, k in points:
        ax.plot(t0, 0.0, "o", ms=7, mfc="k" if k < 0 else "w", mec="k", zorder=5)


def table(rows: Sequence[Sequence], header: Sequence[str]) -> str:
    """A Markdown table (for ``IPython.display.Markdown``); a ``|`` inside a cell is
    escaped, so it neither splits the row nor drops the cells after it."""
    def cell(x: object) -> str:
        return str(x).replace("|", "\\|")

    lines = ["| " + " | ".join(cell(h) for h in header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(cell(x) for x in row) + " |" for row in rows]
    return "\n".join(lines)
