"""The 3D end-effect factor ``T_3D(l) / (l T_2D)`` pinned (no committed result): it
tends to 1 for a long unit and is below 1 for a short one (the field leaks out at the
magnets' ends), and the fit is exact on a curve that is a multiple of the 2D one."""

from __future__ import annotations

import numpy as np
import pytest

from ams.fem import magnets3d as m3d
from ams.fem.geometry import Magnet, Part, SpringGeometry


def _pair() -> SpringGeometry:
    """One rotor magnet facing one stator magnet (no iron), radially magnetised."""
    rot = Part(0.01, 0.030, (Magnet(0.0, 0.8, 0.024, 0.030, 0.0),))
    sta = Part(0.031, 0.05, (Magnet(0.0, 0.8, 0.031, 0.037, np.pi),))
    return SpringGeometry(rot, sta)


def test_factor_tends_to_one_long_and_is_below_one_short() -> None:
    g = _pair()
    angles = np.array([0.3])
    long = m3d.end_effect(g, 2.0, angles, long_factor=2.0, n_sub=3)
    short = m3d.end_effect(g, 0.01, angles, long_factor=2.0, n_sub=3)
    assert long.factor == pytest.approx(1.0, abs=0.03)
    assert 0.3 < short.factor < 0.97
    for e in (long, short):
        np.testing.assert_allclose(e.t2d, m3d.ironless_2d(g, angles))
        assert e.factor == pytest.approx(np.dot(e.t3d, e.length * e.t2d)
                                         / np.dot(e.length * e.t2d, e.length * e.t2d))
    assert short.long_length == pytest.approx(0.02) and short.t3d_long.shape == (1,)
    assert m3d.fit_factor(0.5 * np.array([1.0, -2.0, 3.0]), np.array([1.0, -2.0, 3.0])) == 0.5
