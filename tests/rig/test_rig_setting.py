"""The rig's unit angles: the equivalent setting nearest to the minimal one."""

import numpy as np
import pytest

from ams.rig import experiment_ocp_config, run_rig
from ams.rig.model_link import MINIMAL_SETTING, nearest_setting
from ams.springs.prototype import PROTOTYPE_NPP, prototype_torque

THETA = np.linspace(0, 2 * np.pi, 181)


@pytest.mark.parametrize("design", [(-0.5706, 0.2466), (0.2466, 2.5710), (3.0, -4.0),
                                    (0.3, 0.3 + np.pi)])
def test_same_torque_and_least_travel(design):
    got = nearest_setting(design)
    # the same spring: Eq. 13's torque over a revolution is unchanged
    np.testing.assert_allclose(prototype_torque(THETA, *got),
                               prototype_torque(THETA, *design), atol=1e-9)
    # no equivalent setting (shifts by whole periods, swapped or not) travels less
    period = 2 * np.pi / PROTOTYPE_NPP
    travel = np.sum(np.abs(np.subtract(got, MINIMAL_SETTING)))
    for pair in (design, design[::-1]):
        for k1 in range(-3, 4):
            for k2 in range(-3, 4):
                other = np.array(pair) + period * np.array([k1, k2])
                assert travel <= np.sum(np.abs(other - MINIMAL_SETTING)) + 1e-12


def test_the_two_designs_of_one_spring_give_one_setting():
    # the 500 RPM co-design, returned once as each of these equal designs
    a = nearest_setting((-0.5705913, 0.24659083))
    b = nearest_setting((0.24659083, 2.57100135))
    np.testing.assert_allclose(a, b, atol=1e-7)
    np.testing.assert_allclose(a, (-0.5705913, 0.24659083), atol=1e-7)


def test_a_period_shift_of_the_torque_is_not_an_equivalent():
    # half a period changes the spring: the setting must differ from the design's
    d = (0.1, 0.5)
    shifted = nearest_setting((0.1 + np.pi / PROTOTYPE_NPP, 0.5))
    assert not np.allclose(shifted, nearest_setting(d))


def test_bad_design_is_refused_where_it_enters():
    """A design enters through the face (the OCP of the experiment, a rig run); the
    setting helper takes the checked one."""
    for bad in ((0.1, np.nan), (0.1, 0.2, 0.3)):
        with pytest.raises(ValueError, match="design"):
            experiment_ocp_config(600.0, bad)
        with pytest.raises(ValueError, match="design"):
            run_rig(np.full(4, 60.0), np.zeros(4), bad)
