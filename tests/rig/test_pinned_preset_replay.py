"""The pre-set manoeuvre replayed: its logged motor torque, applied open loop to the
documented equations of motion (:func:`ams.rig.preset.preset_dynamics`) over the five
equal moves -- brakes on, unit 1 released, brakes on, unit 2 released, brakes on -- with
the stators stopped by their brakes after each move, gives back the logged shaft and
stator angles (one simulator, so to rounding)."""

from __future__ import annotations

import numpy as np

from ams.core.params import default_setup
from ams.drivetrain import sim
from ams.rig import model_link, preset

START, TARGET = model_link.MINIMAL_SETTING, (-0.57, 0.25)
FREE = ((0.0, 0.0), (1.0, 0.0), (0.0, 0.0), (0.0, 1.0), (0.0, 0.0))


def test_logged_torque_replays_the_logged_motion() -> None:
    st = preset.PresetManoeuvre(duration=0.2)
    r = preset.simulate_preset(START, TARGET, st)
    rhs = preset.preset_dynamics(st, START, default_setup())
    steps = int(round(st.duration / 5 * st.rate))
    x = np.zeros(6)
    states = [x]
    for m, free in enumerate(FREE):
        out = sim.simulate(rhs, x, 1.0 / st.rate, r.torque[m * steps:(m + 1) * steps], free,
                           compile=False)
        states.extend(out.states[1:])
        x = out.states[-1].copy()
        x[3] = x[5] = 0.0
    states = np.array(states)
    np.testing.assert_allclose(states[:, 0], r.theta, rtol=0, atol=1e-9)
    np.testing.assert_allclose(states[:, [2, 4]], r.stators, rtol=0, atol=1e-9)
    assert np.ptp(r.stators[:, 0]) > 0.1 and np.ptp(r.stators[:, 1]) > 0.1
