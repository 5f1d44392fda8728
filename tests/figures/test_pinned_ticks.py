"""Angle axes in multiples of pi (``ams.figures.plots.radian_ticks``), negative ones too."""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from ams.figures.plots import radian_ticks  # noqa: E402


def test_radian_ticks_label_multiples_of_pi_with_their_sign():
    fig, ax = plt.subplots()
    radian_ticks(ax, -np.pi, 2 * np.pi, np.pi / 2)
    labels = [t.get_text() for t in ax.get_xticklabels()]
    assert labels == ["−π", "−π/2", "0", "π/2", "π", "3π/2", "2π"]
    radian_ticks(ax, -3 * np.pi, 0.0, 3 * np.pi, axis="y")
    assert [t.get_text() for t in ax.get_yticklabels()] == ["−3π", "0"]
    plt.close(fig)


def test_quarter_turn_labels():
    fig, ax = plt.subplots()
    radian_ticks(ax, 0.0, np.pi, np.pi / 4)
    assert [t.get_text() for t in ax.get_xticklabels()] == ["0", "π/4", "π/2", "3π/4", "π"]
    plt.close(fig)


def test_equilibria_of_a_steep_linear_torque_and_of_a_sampled_zero():
    """T = -4 (theta - 1.1) N m: one stable zero at 1.1 rad, found by linear interpolation
    between samples (exact for a line); a zero that is a sample is marked once."""
    from ams.figures.plots import mark_equilibria

    fig, ax = plt.subplots()
    theta = np.linspace(0.0, 2.0, 9)  # 1.1 lies between samples 4 and 5
    mark_equilibria(ax, theta, -4.0 * (theta - 1.1))
    assert [float(line.get_xdata()[0]) for line in ax.lines] == [pytest.approx(1.1, abs=1e-12)]
    assert ax.lines[0].get_markerfacecolor() == "k"
    ax.cla()
    with np.errstate(divide="ignore", invalid="ignore"):
        mark_equilibria(ax, theta, 3.0 * (theta - theta[3]))
    assert [float(line.get_xdata()[0]) for line in ax.lines] == [pytest.approx(theta[3])]
    assert ax.lines[0].get_markerfacecolor() == "w"
    plt.close(fig)
