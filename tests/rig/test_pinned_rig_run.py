"""One short open-loop rig run pinned by hand (no committed result): a constant
feed-forward torque from rest. The true speed starts at 0 and its integral times the
torque is the plant's motor work; the energy balance closes from the first sample on
(a balance from sample 1 misses the kinetic energy gained in the first sample, a
1/n^2 share here); the torque figures are the constant's."""

from __future__ import annotations

import numpy as np
import pytest

from ams.rig import model_link
from ams.rig.run import RigSettings, run_rig

N, T = 40, 3.0


def test_open_loop_constant_torque_from_rest() -> None:
    st = RigSettings()
    r = run_rig(np.zeros(N), np.full(N, T), model_link.MINIMAL_SETTING, st, feedback=False)
    np.testing.assert_allclose(r.time, np.arange(N + 1) * st.sample_time)
    assert r.omega_true[0] == 0.0 and np.all(np.diff(r.omega_true) > 0)
    # work of a held torque: T times the angle turned, the trapezoid of the speed
    trapz = float(np.sum(0.5 * (r.omega_true[1:] + r.omega_true[:-1])) * st.sample_time)
    assert r.work_true == pytest.approx(T * trapz, rel=1e-4)
    assert r.balance_error < 1e-9
    np.testing.assert_array_equal(r.torque, T)
    assert r.rms == pytest.approx(T) and r.peak == pytest.approx(T)
    assert r.saturation_fraction == 0.0
    np.testing.assert_array_equal(r.feedforward, T)
    # Eq. 9's mechanical term from the counts: the work to within a count per sample
    count = 2 * np.pi / st.cpr
    assert abs(r.energy_mechanical - r.work_true) <= T * count * 1.01
    assert r.energy == pytest.approx(r.energy_mechanical + r.energy_electrical)
