"""What the adaptive-spring chapter reads off its theta_init sweep, on hand-made sweeps:
the phase fit and the points where both units are aligned."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from ams.results import adaptive_spring as ad
from ams.results.adaptive_spring import analysis


def _wrap(phase: np.ndarray) -> np.ndarray:
    """Into one period of the n = 2 resultant, [-pi/2, pi/2)."""
    return (phase + np.pi / 2) % np.pi - np.pi / 2


def test_phase_follows_theta_init_one_for_one(monkeypatch):
    """A phase of theta_init + 0.2 rad, stored wrapped to one period (pi): the unwrapped
    fit has slope 1, offset 0.2 and no deviation."""
    x = np.linspace(0.0, 6.0, 13)
    monkeypatch.setattr(ad, "theta_sweep", lambda: SimpleNamespace(x=x, phase=_wrap(x + 0.2)))
    out = analysis.phase_tracking()
    assert out["slope"] == pytest.approx(1.0)
    assert out["offset"] == pytest.approx(0.2)
    assert out["deviation"] == pytest.approx(0.0, abs=1e-9)
    assert out["period"] == pytest.approx(np.pi)


def test_phase_deviation_of_one_bump(monkeypatch):
    """A bump of 0.05 rad on one of nine points of a line: the line fit leaves the
    largest deviation at the bump, 0.05 x (1 - the bump's leverage)."""
    x = np.linspace(0.0, 4.0, 9)
    phase = 0.5 * x + 0.1
    phase[4] += 0.05
    monkeypatch.setattr(ad, "theta_sweep", lambda: SimpleNamespace(x=x, phase=_wrap(phase)))
    out = analysis.phase_tracking()
    # the middle point's leverage in a line fit of 9 equally spaced points is 1/9
    assert out["deviation"] == pytest.approx(0.05 * (1 - 1 / 9))
    assert out["slope"] == pytest.approx(0.5)
    assert out["offset"] == pytest.approx(0.1 + 0.05 / 9)


def test_saturated_points(monkeypatch):
    """At the reach 2 A within 1e-3 relative, the boundary included."""
    a = ad.UNIT_AMPLITUDE
    amp = np.array([2 * a, 2 * a * (1 - 0.5e-3), 2 * a * (1 - 1e-3), 2 * a * (1 - 1.5e-3), a])
    x = np.arange(5.0)
    monkeypatch.setattr(ad, "theta_sweep", lambda: SimpleNamespace(x=x, amplitude=amp))
    assert analysis.saturated_points() == [0.0, 1.0, 2.0]
    assert analysis.saturated_points(within=2e-3) == [0.0, 1.0, 2.0, 3.0]
    monkeypatch.setattr(ad, "theta_sweep", lambda: SimpleNamespace(x=x, amplitude=amp[:4]))
    with pytest.raises(ValueError):
        analysis.saturated_points()
