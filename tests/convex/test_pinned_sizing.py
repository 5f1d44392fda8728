"""Level 1 and the convex sets pinned on a small motion (50 samples, no committed
result): the cycle of constant_speed_motion, the exact disk of the adaptive spring
(radius 2A, reached by the recovered phases), the magnet-energy budget, a torque
limit that binds, a setup other than the default, and the way back from the
prototype's hull to its unit phases."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from ams.convex import feasible_sets as fsets
from ams.convex import fixed_motion as fm
from ams.core.params import default_setup
from ams.springs.kinds import AdaptiveSpring, NoSpring, PrototypeSpring, SineSpring

SETUP = default_setup()
SINE = fsets.spring_set(SineSpring(polar=True))
_W, _TS = 20 * np.pi, 2e-3  # 600 RPM, one revolution in 50 samples
_T = _TS * np.arange(51)
BASE = fm.Motion(theta=_W * _T + 0.1 * np.sin(_W * _T), omega=_W * (1 + 0.1 * np.cos(_W * _T)),
                 sample_time=_TS)
INERTIA = 0.01  # kg m^2 held


def rms_cost(u: np.ndarray, ts: float = _TS) -> float:
    return float(ts * np.sum(u**2))


def test_constant_speed_motion_is_one_cycle_at_the_speed() -> None:
    m = fm.constant_speed_motion(600.0, revolutions=2.0, sample_time=5e-4)
    assert m.n == 400  # 2 turns of 0.1 s at 0.5 ms
    assert m.theta[-1] == pytest.approx(4 * np.pi, rel=1e-12)
    np.testing.assert_allclose(m.omega, 20 * np.pi, rtol=1e-12)
    np.testing.assert_allclose(np.diff(m.theta), 20 * np.pi * 5e-4, rtol=1e-9)


def test_adaptive_disk_is_exact_and_binds_at_twice_the_unit() -> None:
    """The unbounded sine optimum on BASE has an amplitude of 14.4 N m; two units of
    5 N m reach exactly the disk of radius 10 N m: the optimum sits on its rim and
    the recovered phases give back the relaxed coefficients and cost."""
    free = fm.size_spring(BASE, SINE, inertia=INERTIA)
    assert free.amplitude > 12.0
    r = fm.size_spring(BASE, fsets.spring_set(AdaptiveSpring(2, 5.0)), inertia=INERTIA)
    assert np.hypot(*r.coefficients) == pytest.approx(10.0, rel=1e-7)
    np.testing.assert_allclose(r.design_coefficients, r.coefficients, atol=1e-8)
    assert r.cost == pytest.approx(r.relaxed_cost, rel=1e-9)
    assert r.cost > free.cost
    torque = AdaptiveSpring(2, 5.0).torque(BASE.theta, r.design)
    np.testing.assert_allclose(torque, fsets.coefficient_basis(BASE.theta, (2,))
                               @ r.coefficients, atol=1e-7)


def test_no_spring_design_is_empty() -> None:
    zero = fsets.spring_set(NoSpring())
    assert fsets.design_coefficients(np.zeros(0), zero).size == 0
    r = fm.size_spring(BASE, zero, inertia=INERTIA, torque_limit=100.0)
    u0, _ = fm.torque_map(BASE, (), INERTIA)
    assert r.coefficients.size == 0 and r.design.size == 0
    assert r.cost == pytest.approx(rms_cost(u0), rel=1e-12)


def test_magnet_energy_budget() -> None:
    """A free shape over orders 2 and 4 under a magnet-energy budget (Eq. 6's
    E_magnet, linear in the amplitude): budget 0 is no spring, the budget holds, and
    more budget never costs more."""
    free = fsets.SpringSet("orders", (2, 4), (None, None), budget=True)
    w = free.energy_weights()
    u0, _ = fm.torque_map(BASE, (2, 4), INERTIA)
    costs = []
    for budget in (0.0, 1.0, 4.0):
        r = fm.size_spring(BASE, free, inertia=INERTIA, budget=budget, torque_limit=100.0)
        used = w[0] * np.hypot(*r.coefficients[:2]) + w[1] * np.hypot(*r.coefficients[2:])
        assert used <= budget + 1e-6
        costs.append(r.cost)
    assert costs[0] == pytest.approx(rms_cost(u0), rel=1e-6)
    assert costs[2] < costs[1] < costs[0]


def test_binding_torque_limit() -> None:
    """With the limit 1 % above the least peak a sine spring can give, the limit binds
    for the RMS optimum: the solution is accepted (its peak at the limit up to the
    solver's tolerance) and costs more than the free RMS optimum."""
    least = fm.size_spring(BASE, SINE, inertia=INERTIA, objective="peak")
    free = fm.size_spring(BASE, SINE, inertia=INERTIA)
    limit = 1.01 * least.peak
    assert free.peak > limit
    r = fm.size_spring(BASE, SINE, inertia=INERTIA, torque_limit=limit)
    assert r.peak == pytest.approx(limit, rel=1e-7)
    assert np.isfinite(r.relaxed_cost) and r.relaxed_cost == pytest.approx(r.cost, rel=1e-9)
    assert r.cost > free.cost * (1 + 1e-6)


def test_another_setup_is_used() -> None:
    """A setup with twice the load inertia changes the torque map, and the problem
    and the sizing use the setup given, not the default."""
    heavy = dataclasses.replace(SETUP, load=dataclasses.replace(SETUP.load,
                                                                inertia=2 * SETUP.load.inertia))
    u0, g = fm.torque_map(BASE, SINE.orders, INERTIA, heavy)
    u0_default, _ = fm.torque_map(BASE, SINE.orders, INERTIA, SETUP)
    assert np.max(np.abs(u0 - u0_default)) > 0.1
    sp = fm.sizing_problem(BASE, SINE, INERTIA, "rms", heavy)
    np.testing.assert_allclose(sp.u0, u0, rtol=1e-12)
    r = fm.size_spring(BASE, SINE, inertia=INERTIA, setup=heavy, torque_limit=100.0)
    np.testing.assert_allclose(r.torque, u0 + g @ r.design_coefficients, rtol=1e-10, atol=1e-10)


def test_prototype_recovery_is_the_nearest_setting() -> None:
    """The way back from the hull to the prototype's unit phases, in the torque metric
    of the sizing (W = G^T G): no setting of the torus grid is nearer to c than the
    recovered one, and a point of the curve is recovered exactly."""
    sset = fsets.spring_set(PrototypeSpring())
    _, g = fm.torque_map(BASE, (2, 4), 1e-4)
    weight = g.T @ g
    c = np.array([0.0, 6.5, -12.9, 4.0])
    design, coef = fsets.recover(c, sset, weight=weight)
    np.testing.assert_allclose(coef, fsets.design_coefficients(design, sset), rtol=1e-12)
    p1, p2 = fsets.unit_phases_grid(121)
    grid = np.stack([fsets.design_coefficients(np.array([a, b]), sset)
                     for a, b in zip(p1, p2, strict=True)]) - c
    nearest_on_grid = np.min(np.einsum("ij,jk,ik->i", grid, weight, grid))
    assert (coef - c) @ weight @ (coef - c) <= nearest_on_grid * (1 + 1e-9)
