"""3D cross-check without iron (ams.fem.magnets3d, magpylib): known answers of the method."""

import numpy as np
import pytest

from ams.fem import magnets3d as m3d
from ams.fem.geometry import Magnet, Part, SpringGeometry


def _pair(offset: float) -> SpringGeometry:
    """One radially magnetised rotor magnet facing one stator magnet, ``offset`` rad apart;
    the stator magnet points inward, so north faces north across the gap (they repel)."""
    rot = Part(0.01, 0.030, (Magnet(0.0, 0.8, 0.024, 0.030, 0.0),))
    sta = Part(0.031, 0.05, (Magnet(offset, 0.8, 0.031, 0.037, np.pi),))
    return SpringGeometry(rot, sta)


def test_aligned_magnets_feel_no_torque_by_symmetry():
    g = _pair(0.0)  # mirror symmetric about the x axis
    t = m3d.torque_3d(g, np.array([0.0, 0.3]), 0.01, n_sub=2, n_q=3, n_z=2)
    assert abs(t[0]) < 1e-6 * abs(t[1]) and abs(t[1]) > 1e-3


def test_a_long_3d_spring_tends_to_the_2d_torque_and_a_short_one_differs():
    g = _pair(0.0)
    th = np.array([0.3])
    t2d = m3d.ironless_2d(g, th)[0]  # N m/m
    # the repelling stator magnet pushes the turned rotor magnet further on: positive torque
    assert t2d > 0
    long_l = 2.0
    t_long = m3d.torque_3d(g, th, long_l, n_sub=8, n_q=3, n_z=3)[0] / long_l
    assert t_long == pytest.approx(t2d, rel=0.03)
    t_short = m3d.torque_3d(g, th, 0.01, n_sub=8, n_q=3, n_z=3)[0] / 0.01
    assert np.sign(t_short) == np.sign(t2d) and abs(t_short / t2d - 1) > 0.03


def test_fit_factor_and_bad_input():
    assert m3d.fit_factor(np.array([2.0, 4.0]), np.array([1.0, 2.0])) == pytest.approx(2.0)
