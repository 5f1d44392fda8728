"""The pre-setting manoeuvre (Sec. 5.3) pinned without a committed result: its equations
of motion at one state by hand (each unit's torque at its stator's angle, the free
flags that let only the released stator move), and the simulated manoeuvre's sequence:
the shaft first turns to the unit's stable rest angle with both brakes on, only the
released stator moves, the reached phases are the start minus the stators' turns."""

from __future__ import annotations

import numpy as np
import pytest

from ams.core.params import default_setup
from ams.drivetrain import model as drivetrain
from ams.rig import model_link, preset
from ams.springs.prototype import PROTOTYPE_AMPLITUDES

START, TARGET = model_link.MINIMAL_SETTING, (-0.57, 0.25)


def test_rhs_by_hand() -> None:
    st, s = preset.PresetManoeuvre(), default_setup()
    rhs = preset.preset_dynamics(st, START, s)
    x = np.array([0.4, 3.0, 0.1, -0.5, -0.2, 0.7])
    u = 2.0
    mass, q = drivetrain.reduced_terms(0.4, 3.0, np.zeros(2),
                                       model_link.linkage_config(model_link.EXPERIMENT_THETA_INIT),
                                       s)
    mass = float(mass) + s.spring.prototype_rotor_inertia
    units = [sum(a * np.sin(n * (0.4 + START[i] - x[2 + 2 * i]))
                 for a, n in zip(PROTOTYPE_AMPLITUDES, (2, 4), strict=True)) for i in range(2)]
    for free in ((0.0, 0.0), (1.0, 0.0), (0.0, 1.0)):
        d = np.array(rhs(x, u, free)).ravel()
        acc = [free[i] * (-units[i] - st.stator_damping * x[3 + 2 * i]) / st.stator_inertia
               for i in range(2)]
        np.testing.assert_allclose(d, [3.0, (u + units[0] + units[1] + float(q)) / mass,
                                       -0.5, acc[0], 0.7, acc[1]], rtol=1e-12, atol=1e-12)
    assert abs(units[0]) > 1 and abs(units[1]) > 1


def test_manoeuvre_sequence() -> None:
    st = preset.PresetManoeuvre(duration=1.0)
    r = preset.simulate_preset(START, TARGET, st)
    steps = int(round(st.duration / 5 * st.rate))
    assert r.torque.size == 5 * steps and r.duration == pytest.approx(st.duration)
    np.testing.assert_allclose(r.time, np.arange(5 * steps + 1) / st.rate)
    # move 1: both brakes on, the shaft to unit 0's stable rest, Npp (theta + phi) = pi
    assert not np.any(r.stators[: steps + 1])
    rest = preset.stable_shaft_angle(START[0], 0.0)
    assert r.theta[steps] == pytest.approx(rest, abs=2e-3)
    assert np.cos(2 * (rest + START[0])) == pytest.approx(-1.0)
    # move 2: only stator 0 moves; moves 3-5: stator 0 braked, stator 1 moves in move 4
    assert np.ptp(r.stators[: 2 * steps + 1, 1]) == 0 and np.ptp(r.stators[steps:, 0]) > 0.1
    assert np.ptp(r.stators[2 * steps:, 0]) == 0
    assert np.ptp(r.stators[2 * steps: 3 * steps + 1, 1]) == 0
    assert np.ptp(r.stators[3 * steps:, 1]) > 0.1 and np.ptp(r.stators[4 * steps:, 1]) == 0
    np.testing.assert_allclose(r.phases, np.array(START) - r.stators[-1], rtol=0, atol=1e-15)
    np.testing.assert_allclose(r.phases, TARGET, atol=0.01)
    assert r.phase_error == pytest.approx(np.max(np.abs(r.phases - TARGET)), abs=1e-12)
    assert abs(r.theta[-1]) < 0.01
    assert r.energy == pytest.approx(r.energy_mechanical + r.energy_electrical)
    assert r.peak == pytest.approx(np.max(np.abs(r.torque)))


@pytest.mark.parametrize("name", ["duration", "stator_inertia", "bandwidth", "rate"])
def test_settings_refuse_zero(name: str) -> None:
    with pytest.raises(ValueError, match=name):
        preset.PresetManoeuvre(**{name: 0.0})
    assert preset.PresetManoeuvre(stator_damping=0.0).stator_damping == 0.0
