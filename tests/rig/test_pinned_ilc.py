"""The rig's ILC and mismatches pinned on small inputs (no OCP solve, no committed
result): one noise-free, mismatch-free learning trial reduces the block error by the
factor the lifted model predicts, ``e_1 = (I - P L) e_0``; each mismatch switched on
alone changes the plant by exactly its own term."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from ams.rig import ilc, model_link, plant
from ams.rig.plant import MISMATCH_NAMES, Mismatches
from ams.rig.run import RigSettings, run_rig
from ams.springs.prototype import PROTOTYPE_AMPLITUDES
from ams.springs.sine import sine_unit_torque

DESIGN = model_link.MINIMAL_SETTING


@pytest.fixture(scope="module")
def spin_up():
    """A 0.2 s spin-up to 30 rad/s; the feed-forward is 90 % of the torque a first
    closed-loop run needed (a fine encoder: nearly no quantisation)."""
    st = RigSettings(cpr=2**24)
    n = 800
    t = st.sample_time * np.arange(n)
    ref = 30.0 * (1 - np.exp(-t / 0.03))
    theta = np.concatenate([[0.0], np.cumsum(ref[:-1]) * st.sample_time])
    ff = 0.9 * run_rig(ref, np.full(n, 0.5), DESIGN, st).torque
    return st, ref, theta, ff


def test_one_trial_reduces_the_error_by_the_predicted_factor(spin_up) -> None:
    st, ref, theta, ff = spin_up
    c = ilc.IlcSettings(iterations=1, q_cutoff=1e9, block=8)  # Q = I to 1e-30
    h = ilc.run_ilc(ref, ff, theta, DESIGN, st, c)
    p = ilc.lifted_model(theta, ref, ff, DESIGN, st, c.block)
    gain = ilc.learning_gain(p, c.weight)
    nb = ref.size // c.block
    e0 = h.error_first[: nb * c.block].reshape(nb, c.block)[:, -1]
    e1 = h.error_last[: nb * c.block].reshape(nb, c.block)[:, -1]
    np.testing.assert_allclose(e0, ref[c.block - 1::c.block] - run_rig(ref, ff, DESIGN, st)
                               .omega_meas[c.block - 1::c.block], rtol=1e-12, atol=1e-12)
    predicted = e0 - p @ (gain @ e0)
    factor = np.linalg.norm(predicted) / np.linalg.norm(e0)
    assert factor < 0.2  # a strong first step on this loop
    assert np.linalg.norm(e1) / np.linalg.norm(e0) == pytest.approx(factor, rel=0.15)
    assert np.linalg.norm(e1 - predicted) < 0.06 * np.linalg.norm(e0)
    # the learned feed-forward is the update L e_0, block by block
    np.testing.assert_allclose(h.feedforward[: nb * c.block] - ff[: nb * c.block],
                               np.repeat(gain @ e0, c.block), rtol=1e-9, atol=1e-9)


def _rhs(m: Mismatches, theta_init: float = model_link.EXPERIMENT_THETA_INIT):
    f = plant.plant_rhs(False)
    par = plant.plant_parameters(DESIGN, m, theta_init)

    def dw(th: float, w: float, u: float) -> float:
        return float(f(np.array([th, w, 0.0, 0.0]), u, par)[1])
    return dw


@pytest.mark.parametrize("name", [n for n in MISMATCH_NAMES if n != "compliance"])
def test_each_mismatch_alone_adds_exactly_its_term(name: str) -> None:
    """The acceleration at a state, times the plant's inertia there (1 / d(dw)/du),
    changes by the mismatch's torque: Coulomb ``-T_c tanh(w / w_c)``, ripple ``a sin(n
    theta)``, the spread the units' amplitudes scaled once; the theta offset is the
    nominal plant with the shifted theta_init; the other parameters stay."""
    m = Mismatches().only(name)
    nominal, shifted = _rhs(Mismatches()), _rhs(m)
    th, w = 0.7, 5.0
    inertia = 1.0 / (nominal(th, w, 1.0) - nominal(th, w, 0.0))
    delta = (shifted(th, w, 0.3) - nominal(th, w, 0.3)) * inertia
    par0 = plant.plant_parameters(DESIGN, Mismatches())
    par1 = plant.plant_parameters(DESIGN, m)
    if name == "coulomb":
        expected = -m.coulomb_torque * np.tanh(w / m.coulomb_speed)
        moved = [7]
    elif name == "ripple":
        expected = m.ripple_amplitude * np.sin(m.ripple_order * th)
        moved = [9]
    elif name == "amplitude_spread":
        expected = sum((s - 1) * sine_unit_torque(th, a, n, DESIGN[unit])
                       for unit, s in enumerate(m.unit_scale)
                       for a, n in zip(PROTOTYPE_AMPLITUDES, plant.ORDERS, strict=True))
        moved = [2, 3, 4, 5]
    else:
        true = _rhs(Mismatches(), model_link.EXPERIMENT_THETA_INIT + m.theta_init_error)
        expected = (true(th, w, 0.3) - nominal(th, w, 0.3)) * inertia
        assert abs(expected) > 1e-3 and shifted(th, w, -2.0) == true(th, w, -2.0)
        moved = [6]
    assert delta == pytest.approx(expected, rel=1e-9, abs=1e-12)
    assert np.flatnonzero(par1 != par0).tolist() == moved
    # the inertia is unchanged by any of them but the offset (the load's lever moves)
    if name != "theta_offset":
        assert 1.0 / (shifted(th, w, 1.0) - shifted(th, w, 0.0)) == pytest.approx(inertia,
                                                                                   rel=1e-12)
    assert dataclasses.replace(m, **{name: False}) == Mismatches()


def test_kinetic_energy_substep_and_switches_by_hand() -> None:
    """The rigid plant's kinetic energy at speed is half its inertia (from the
    acceleration per torque) times omega^2; the RK4 substep rule; the switches."""
    m = Mismatches()
    par = plant.plant_parameters(DESIGN, m)
    dw = _rhs(m)
    th, w = 0.7, 5.0
    inertia = 1.0 / (dw(th, w, 1.0) - dw(th, w, 0.0))
    assert float(plant.kinetic_energy(np.array([[th, w]]), par)[0]) == pytest.approx(
        0.5 * inertia * w * w, rel=1e-9)
    assert plant.max_substep(m, 10.0) == pytest.approx(0.3 / 80.0)
    stiff = Mismatches(compliance=True)
    assert plant.max_substep(stiff, 10.0) < 0.3 / 80.0
    assert plant.ALL_MISMATCHES.active == MISMATCH_NAMES and Mismatches().active == ()
    assert Mismatches(ripple_order=1).ripple_order == 1
    with pytest.raises(ValueError, match="cutoff"):
        RigSettings(rate=4000.0, cutoff=2000.0)  # at Nyquist
    assert model_link.experiment_ocp_config(600.0).bounds.tolerance == 0.1  # Sec. 5.1: +-10 %
