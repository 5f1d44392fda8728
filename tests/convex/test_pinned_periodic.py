"""The periodic cycle and its Level-2 bound pinned on small grids (K = 16 or 40, no
committed result): the grid solution satisfies the path dynamics written out with
numpy, its times and energy are those of its torque and speed, a warm start from it
is quick, the settings' edges, the multistart's start designs, the bound's retry with
widened bands, and bound tightening equal to its own convex solves."""

from __future__ import annotations

import cvxpy as cp
import numpy as np
import pytest

from ams.convex import feasible_sets as fsets
from ams.convex import path
from ams.convex import periodic as po
from ams.convex.periodic_nlp import path_terms
from ams.core.params import default_setup
from ams.ocp import OcpConfig
from ams.ocp.problem import MAX_INTERVALS
from ams.springs.kinds import AdaptiveSpring, NoSpring, SineSpring

SETUP = default_setup()
J_SINE = 1.5e-5
SMALL = po.PeriodicConfig(points=40, spring_inertia=J_SINE)
TINY = po.PeriodicConfig(points=16, spring_inertia=J_SINE)


@pytest.fixture(scope="module")
def grid() -> po.PeriodicResult:
    return po.solve_grid(SMALL)


def test_grid_solution_satisfies_the_path_dynamics(grid) -> None:
    """Per interval, M (b' - b) / (2 h) + M' (b + b') / 4 + C v = u + T_spring(theta_m)
    with v = sqrt((b + b') / 2) the interval's speed and h / v its duration."""
    cfg, r = SMALL, grid
    nodes, mids, h = po.grid_angles(cfg)
    b = r.omega[:-1] ** 2
    bn = np.roll(b, -1)
    v = np.sqrt(0.5 * (b + bn))
    mass, dmass, damp = path_terms(mids, cfg.theta_init, J_SINE, cfg.branch, cfg.direction,
                                   SETUP)
    spring = cfg.spring.torque(mids, r.design)
    res = mass * (bn - b) / (2 * h) + dmass * (b + bn) / 4 + damp * v - r.torque - spring
    assert np.max(np.abs(res)) < 1e-6 * np.max(np.abs(r.torque))
    np.testing.assert_allclose(r.duration, h / v, rtol=1e-12)
    np.testing.assert_allclose(r.theta, np.append(nodes, 2 * np.pi), atol=1e-15)
    assert r.time[0] == 0.0 and r.time[-1] == pytest.approx(cfg.cycle_time, rel=1e-8)
    np.testing.assert_allclose(np.diff(r.time), r.duration, rtol=1e-12)
    assert r.cost == pytest.approx(np.sum(r.torque**2 * r.duration), rel=1e-12)
    assert r.rms == pytest.approx(np.sqrt(r.cost / cfg.cycle_time), rel=1e-12)
    k2 = SETUP.motor.resistance / SETUP.motor.torque_constant**2
    assert r.energy == pytest.approx(np.sum(r.torque * h) + k2 * r.cost, rel=1e-12)
    # every start reported, without its solution vector
    assert len(r.starts) == cfg.starts
    for s in r.starts:
        assert {"design0", "status", "success", "iterations", "cost"} <= set(s) and "w" not in s


def test_warm_start_from_the_solution(grid) -> None:
    warm = po.solve_grid(SMALL, guess=grid)
    assert len(warm.starts) == 1
    assert warm.cost == pytest.approx(grid.cost, rel=1e-8)
    assert warm.iterations < min(s["iterations"] for s in grid.starts)


def test_start_designs() -> None:
    """The multistart's starts spread the phase evenly over [0, pi / n) (a sine at a
    quarter of the largest amplitude; two units pi / (4 n) apart)."""
    n = 2
    lb, ub, starts = po.design_space(po.PeriodicConfig(spring_inertia=J_SINE, starts=4,
                                                       amplitude_max=40.0))
    np.testing.assert_allclose([s[1] for s in starts], np.arange(4) * np.pi / (n * 4))
    np.testing.assert_allclose([s[0] for s in starts], 10.0)
    np.testing.assert_allclose(lb, [0.0, -np.inf]) and np.testing.assert_allclose(ub[0], 40.0)
    _, _, two = po.design_space(po.PeriodicConfig(spring=AdaptiveSpring(2, 5.0), starts=3))
    for k, s in enumerate(two):
        assert s[1] - s[0] == pytest.approx(np.pi / (4 * n), rel=1e-12)
        assert 0.5 * (s[0] + s[1]) == pytest.approx(k * np.pi / (n * 3), abs=1e-15)


def test_settings_edges() -> None:
    """The periodic problem has the OCP's torque limit by default; a time step that
    gives exactly the largest horizon is accepted, a smaller one is not."""
    assert po.PeriodicConfig(spring=NoSpring()).torque_limit == OcpConfig().torque_limit
    t = 60.0 / 100.0  # one turn at 100 RPM: T / (T / N_max) is N_max exactly
    ts = t / MAX_INTERVALS
    assert t / ts == MAX_INTERVALS
    po.PeriodicConfig(rpm=100.0, spring=NoSpring(), sample_time=ts)
    with pytest.raises(ValueError, match="sample_time"):
        po.PeriodicConfig(rpm=100.0, spring=NoSpring(), sample_time=ts * (1 - 1e-9))


def test_no_spring_bound_has_no_coefficients() -> None:
    cfg = po.PeriodicConfig(points=16, spring=NoSpring())
    b = path.solve_bound(cfg, fsets.spring_set(NoSpring()))
    assert b.coefficients.size == 0 and b.design.size == 0
    assert b.bound > 0


def test_bands_are_checked() -> None:
    sset = fsets.spring_set(SineSpring(polar=True))
    ones = np.ones(TINY.points)
    for lo, hi in ((1.1 * ones, ones), (0.0 * ones, ones), (ones[:3], ones[:3])):
        with pytest.raises(ValueError, match="beta_lo"):
            path.path_problem(TINY, sset, beta_lo=lo, beta_hi=hi)


def test_failed_solve_is_retried_with_bands_widened_within_the_speed_band(monkeypatch) -> None:
    """A solve with given bands that does not end "Solved" is retried with the bands
    widened by 1e-6, clipped to the speed band squared: here the first problem is
    made infeasible (a constant speed 10 % below the mean cannot close the cycle in
    time), and the retry gets the whole band and gives the plain bound."""
    sset = fsets.spring_set(TINY.spring)
    lo_w, hi_w = TINY.speed_band()
    glo, ghi = (lo_w / TINY.mean_speed) ** 2, (hi_w / TINY.mean_speed) ** 2
    k = TINY.points
    real = path.path_problem
    calls: list[tuple[np.ndarray, np.ndarray]] = []

    def recording(config, sset, surrogate="shared", beta_lo=None, beta_hi=None, setup=None):
        if not calls and beta_lo is not None:
            calls.append((np.asarray(beta_lo), np.asarray(beta_hi)))
            slow = np.full(k, 0.82)
            return real(config, sset, surrogate, slow, slow, setup)
        calls.append((np.asarray(beta_lo), np.asarray(beta_hi)))
        return real(config, sset, surrogate, beta_lo, beta_hi, setup)

    plain = path.solve_bound(TINY, sset)
    monkeypatch.setattr(path, "path_problem", recording)
    given_lo, given_hi = np.full(k, glo + 5e-7), np.full(k, ghi - 5e-7)
    b = path.solve_bound(TINY, sset, beta_lo=given_lo, beta_hi=given_hi)
    assert len(calls) == 2
    np.testing.assert_array_equal(calls[1][0], np.full(k, glo))
    np.testing.assert_array_equal(calls[1][1], np.full(k, ghi))
    assert b.status == "Solved"
    assert b.bound == pytest.approx(plain.bound, rel=1e-7)


def test_tightening_is_its_own_convex_solves() -> None:
    """Each tightened band edge is the least (largest) beta of the relaxation with the
    cost capped at feasible_cost (1 + margin), moved outwards by 1e-6."""
    sset = fsets.spring_set(TINY.spring)
    feasible = po.solve_grid(TINY).cost
    lo, hi = path.tighten(TINY, sset, feasible, margin=1e-3)
    lo_w, hi_w = TINY.speed_band()
    k = TINY.points
    lo0 = np.full(k, (lo_w / TINY.mean_speed) ** 2)
    hi0 = np.full(k, (hi_w / TINY.mean_speed) ** 2)
    pp = path.path_problem(TINY, sset, "shared", lo0, hi0)
    pp.cap.value = feasible * (1 + 1e-3)
    for i in (0, 1):
        e = np.zeros(k)
        e[i] = 1.0
        pp.weight.value = e
        pp.tightening.solve(solver=cp.CLARABEL)
        least = float(pp.tightening.value)
        pp.weight.value = -e
        pp.tightening.solve(solver=cp.CLARABEL)
        largest = -float(pp.tightening.value)
        assert lo0[i] < least - 1e-4 and largest + 1e-4 < hi0[i]  # both edges move
        assert lo[i] == pytest.approx(least - 1e-6, abs=2e-7)
        assert hi[i] == pytest.approx(largest + 1e-6, abs=2e-7)


def test_time_domain_solution_and_its_guess() -> None:
    """The time-domain cycle (40 samples, no spring): the trapezoid step holds for the
    angle, the speed closes on itself, each sample lasts T / N; IPOPT starts from the
    cycle at the mean speed, from which it needs few iterations (29 from a guess that
    leaves the crank at rest)."""
    cfg = po.PeriodicConfig(points=8, spring=NoSpring(), sample_time=1 / 400)
    r = po.solve_time_domain(cfg)
    n, ts = cfg.intervals, cfg.cycle_time / cfg.intervals
    assert n == 40 and r.torque.size == n
    np.testing.assert_allclose(np.diff(r.theta), ts * 0.5 * (r.omega[:-1] + r.omega[1:]),
                               rtol=1e-8, atol=1e-10)
    assert r.theta[0] == 0.0 and r.theta[-1] == pytest.approx(2 * np.pi, rel=1e-12)
    assert r.omega[-1] == r.omega[0]
    np.testing.assert_allclose(r.duration, ts, rtol=1e-12)
    assert r.iterations <= 20
