"""The report's figures show the run's numbers where a reader looks for them (no OCP):
the RMS bars of each point are the run's values, side by side, centred on the point's
tick and within its slot; the note of a given amplitude lies inside its axes."""

from __future__ import annotations

import dataclasses

import matplotlib.pyplot as plt
import numpy as np
import pytest

from ams.design import report
from ams.design.run import CASES, DesignRun


def _run(sized: bool, p: int = 3) -> DesignRun:
    """A made-up run of ``p`` points (sizing arrays empty unless ``sized``)."""
    rng = np.random.default_rng(5)
    values: dict = {}
    for f in dataclasses.fields(DesignRun):
        if f.name.endswith("_success"):
            values[f.name] = np.ones(p, bool)
        elif f.name.endswith("_message"):
            values[f.name] = ["ok"] * p
        elif f.name in ("unit_amplitude", "rotor_inertia", "preset_energy", "fe_length",
                        "fe_rotor_inertia"):
            values[f.name] = 2.5
        elif f.name == "sized":
            values[f.name] = sized
        elif f.name == "show":
            values[f.name] = 1
        elif f.name.startswith("sizing_"):
            values[f.name] = np.array([1.0, 2.0, 3.0]) if sized else np.zeros(0)
        elif f.name in ("angle", "load_inertia", "load_torque", "time", "omega") or \
                f.name.endswith("_torque"):
            values[f.name] = rng.uniform(0.1, 5, 12)
        else:
            values[f.name] = rng.uniform(0.1, 5, p)
    values["time"] = np.linspace(0.0, 0.1, 13)
    return DesignRun(**values)


def test_bars_and_note_are_the_runs_numbers_where_a_reader_looks() -> None:
    """One set of figures (they take most of a second): the RMS bars, then the note of
    the given amplitude in the sizing figure."""
    r = _run(False)
    figs = report.figures(r)
    try:
        (ax,) = figs["rms"].axes
        bars = ax.patches
        assert len(bars) == len(CASES) * r.rpm.size
        for k, c in enumerate(CASES):
            for i in range(r.rpm.size):
                bar = bars[k * r.rpm.size + i]
                assert bar.get_height() == pytest.approx(getattr(r, f"{c}_rms")[i])
        for i in range(r.rpm.size):
            group = [bars[k * r.rpm.size + i] for k in range(len(CASES))]
            left = [b.get_x() for b in group]
            right = [b.get_x() + b.get_width() for b in group]
            assert right[:-1] == pytest.approx(left[1:])  # touching, in the cases' order
            assert 0.5 * (left[0] + right[-1]) == pytest.approx(i)  # centred on its tick
            assert i - 0.5 < left[0] and right[-1] < i + 0.5  # within its slot
        np.testing.assert_array_equal(ax.get_xticks(), np.arange(r.rpm.size))
        fig = figs["sizing"]
        fig.canvas.draw()
        (ax,) = fig.axes
        (text,) = ax.texts
        assert text.get_text() == "unit amplitude given: 2.5 N m"
        box, frame = text.get_window_extent(), ax.get_window_extent()
        assert frame.x0 < box.x0 and box.x1 < frame.x1
        assert frame.y0 < box.y0 and box.y1 < frame.y1
    finally:
        for f in figs.values():
            plt.close(f)
