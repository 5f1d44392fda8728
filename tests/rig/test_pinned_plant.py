"""The rig plant's spring pinned against the spring package (no run): with equal units it
is Eq. 13 of :func:`ams.springs.prototype.prototype_torque`; with the amplitude spread
each unit is half of a prototype whose two units sit at that unit's angle, scaled by
its factor; its torque is minus the derivative of its energy. And the coupling's
lifted model tends to the rigid one as the coupling stiffens."""

from __future__ import annotations

import numpy as np

from ams.rig import ilc, model_link, plant
from ams.rig.plant import Mismatches
from ams.rig.run import RigSettings, run_rig
from ams.springs.prototype import prototype_torque

THETA = np.linspace(-np.pi, np.pi, 181)
DESIGN = (-0.57, 0.25)


def test_spring_is_eq13_and_each_unit_carries_its_own_amplitudes() -> None:
    par = plant.plant_parameters(DESIGN, Mismatches())
    np.testing.assert_allclose(plant.spring_torque(THETA, par), prototype_torque(THETA, *DESIGN),
                               rtol=1e-12, atol=1e-12)
    m = Mismatches(amplitude_spread=True, unit_scale=(1.07, 0.9), phase_error=(0.02, -0.03))
    par = plant.plant_parameters(DESIGN, m)
    p1, p2 = DESIGN[0] + 0.02, DESIGN[1] - 0.03
    expected = 0.5 * (1.07 * prototype_torque(THETA, p1, p1)
                      + 0.9 * prototype_torque(THETA, p2, p2))
    np.testing.assert_allclose(plant.spring_torque(THETA, par), expected, rtol=1e-12, atol=1e-12)
    h = 1e-6
    derivative = (plant.spring_energy(THETA + h, par)
                  - plant.spring_energy(THETA - h, par)) / (2 * h)
    np.testing.assert_allclose(plant.spring_torque(THETA, par), -derivative, atol=1e-7)


def test_the_coupling_closes_the_energy_balance() -> None:
    """A spin-up through the compliant coupling (3000 N m/rad; damper 0.5 and 0 N m s/rad):
    the motor's work is the stored energy's change (kinetic, spring, coupling) plus every
    loss integrated by the plant, the coupling damper's c (w_m - w_c)^2 included."""
    n = 400
    ref = 40.0 * (1 - np.exp(-np.arange(n) / (4000.0 * 0.02)))
    runs = [run_rig(ref, np.zeros(n), model_link.MINIMAL_SETTING,
                    RigSettings(mismatches=Mismatches(compliance=True, coupling_damping=c)))
            for c in (0.5, 0.0)]
    for r in runs:
        assert r.balance_error < 1e-8 and r.work_true > 1.0


def test_a_stiff_coupling_lifts_like_the_rigid_plant() -> None:
    """The lifted map of a spin-up with a 1e5 N m/rad coupling (linearised with the crank
    at the motor's angle and speed) is the rigid plant's to a few per cent."""
    st = RigSettings()
    n = 160
    t = st.sample_time * np.arange(n)
    ref = 60.0 * (1 - np.exp(-t / 0.02))
    theta = np.concatenate([[0.0], np.cumsum(ref[:-1]) * st.sample_time])
    ff = np.full(n, 2.0)
    rigid = ilc.lifted_model(theta, ref, ff, model_link.MINIMAL_SETTING, st, 8)
    stiff = ilc.lifted_model(theta, ref, ff, model_link.MINIMAL_SETTING, st, 8,
                             Mismatches(compliance=True, stiffness=1e5), substeps=8)
    assert np.linalg.norm(stiff - rigid) < 0.05 * np.linalg.norm(rigid)
    soft = ilc.lifted_model(theta, ref, ff, model_link.MINIMAL_SETTING, st, 8,
                            Mismatches(compliance=True), substeps=8)
    assert np.linalg.norm(soft - rigid) > 0.2 * np.linalg.norm(rigid)  # 3000 N m/rad: it shows
