"""Angle axes in multiples of pi (``ams.figures.plots.radian_ticks``), negative ones too."""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ams.figures.plots import radian_ticks  # noqa: E402


def test_radian_ticks_label_multiples_of_pi_with_their_sign():
    fig, ax = plt.subplots()
    radian_ticks(ax, -np.pi, 2 * np.pi, np.pi / 2)
    labels = [t.get_text() for t in ax.get_xticklabels()]
    assert labels == ["−π", "−π/2", "0", "π/2", "π", "3π/2", "2π"]
    radian_ticks(ax, -3 * np.pi, 0.0, 3 * np.pi, axis="y")
    assert [t.get_text() for t in ax.get_yticklabels()] == ["−3π", "0"]
    plt.close(fig)
