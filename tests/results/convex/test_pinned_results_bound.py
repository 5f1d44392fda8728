"""The Level-2 chapter's rows, tables and bookkeeping, pinned on stand-in solves and
hand-made results (no IPOPT, no conic solve, no committed result)."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from ams.convex import feasible_sets, path
from ams.convex import periodic as periodic_ocp
from ams.results.convex import bound
from ams.springs.kinds import AdaptiveSpring, NoSpring, PrototypeSpring, SineSpring


@pytest.fixture
def held(monkeypatch):
    monkeypatch.setattr(bound, "sine_inertia", lambda: 1.5e-4)


def test_sine_inertia_is_the_spring_solutions(monkeypatch):
    monkeypatch.setattr(bound.fixed_spring, "table3", lambda recompute=False: (
        SimpleNamespace(spring_inertia=0.0), SimpleNamespace(spring_inertia=2e-4)))
    assert bound.sine_inertia() == 2e-4


def test_instances(held):
    """Seven instances on K = 500 intervals: the sine at 600 and 400 RPM and two other
    initial angles (with the held inertia), no spring, the 2 x 10 N m adaptive disk and
    the prototype's hull."""
    inst = bound.instances()
    assert len(inst) == 7 and all(c.points == 500 for c in inst.values())
    a, b, c, d, none, ad, proto = inst.values()
    assert [x.rpm for x in inst.values()] == [600.0, 400.0] + [600.0] * 5
    assert (a.theta_init, c.theta_init, d.theta_init) == (3.3, np.pi, 1.0)
    assert all(x.spring_inertia == 1.5e-4 and isinstance(x.spring, SineSpring)
               for x in (a, b, c, d))
    assert isinstance(none.spring, NoSpring) and isinstance(proto.spring, PrototypeSpring)
    assert isinstance(ad.spring, AdaptiveSpring)
    assert (ad.spring.order, ad.spring.unit_amplitude) == (2, 10.0)


def _stand_in_solvers(monkeypatch, size: int = 2):
    calls = SimpleNamespace(tighten=[], bound=[])
    monkeypatch.setattr(feasible_sets, "spring_set", lambda spring, a_max=40.0:
                        SimpleNamespace(size=size))

    def grid(cfg):
        cost = 11.0 if cfg.design is not None else 10.0 * cfg.points / 500
        return SimpleNamespace(cost=cost, rms=2.0, amplitude=15.0, phase=0.3, solve_time=1.0)

    monkeypatch.setattr(periodic_ocp, "solve_grid", grid)
    monkeypatch.setattr(periodic_ocp, "solve_time_domain", lambda cfg: SimpleNamespace(
        cost=12.0 * cfg.sample_time * 2000, rms=2.1, amplitude=16.0, phase=0.4,
        solve_time=3.0))
    monkeypatch.setattr(periodic_ocp, "resultant", lambda design, spring: (17.0, 0.5))

    def solve_bound(cfg, sset, surrogate="tight", beta_lo=None, beta_hi=None):
        calls.bound.append((cfg.points, surrogate, beta_lo))
        value = 7.0 if surrogate == "free" else (9.5 if beta_lo is not None else 8.0)
        return SimpleNamespace(bound=value * cfg.points / 500, design=(3.0, 4.0),
                               solve_time=0.25)

    monkeypatch.setattr(path, "solve_bound", solve_bound)

    def tighten(cfg, sset, cost, margin, progress):
        calls.tighten.append((cost, margin, progress))
        return np.zeros(3), np.ones(3)

    monkeypatch.setattr(path, "tighten", tighten)
    return calls


def test_level2_rows_on_stand_in_solves(monkeypatch, fake_cache, held):
    """Bound 8, same-grid cost 10: gap 20 %; the relaxation's spring re-solved: 11; with
    no spring set (size 0) no spring is recovered (amplitude and phase 0)."""
    _stand_in_solvers(monkeypatch)
    fake_cache.run = True
    rows = bound.level2_rows()
    assert len(rows) == 7 and all(c.recompute is False for c in fake_cache.calls)
    assert [c.inputs["label"] for c in fake_cache.calls] == list(bound.instances())
    r = rows[0]
    assert (r.bound, r.bound_free, r.grid, r.time_domain, r.recovered) == (
        8.0, 7.0, 10.0, 12.0, 11.0)
    assert r.gap == pytest.approx(20.0)
    assert (r.amplitude_relaxed, r.phase_relaxed) == (17.0, 0.5)
    assert (r.rms_grid, r.rms_time, r.rpm) == (2.0, 2.1, 600.0)
    assert (r.time_bound, r.time_grid, r.time_time) == (0.25, 1.0, 3.0)
    _stand_in_solvers(monkeypatch, size=0)
    empty = bound.level2_rows()[4]
    assert (empty.amplitude_relaxed, empty.phase_relaxed) == (0.0, 0.0)
    assert empty.recovered == 10.0


def test_tightened_bound_on_stand_in_solves(monkeypatch, fake_cache, held):
    """The cap is the same-grid cost with margin 1e-4; re-bounded at 9.5 of 10: gap 5 %;
    the wall time is that of the tightening solves."""
    calls = _stand_in_solvers(monkeypatch)
    ticks = iter([1.0, 3.5])
    monkeypatch.setattr(bound.time, "perf_counter", lambda: next(ticks))
    fake_cache.run = True
    t = bound.tightened_bound()
    (c,) = fake_cache.calls
    assert c.recompute is False and c.inputs["margin"] == 1e-4
    assert c.inputs["label"] == "sine, 600 RPM"
    assert calls.tighten == [(10.0, 1e-4, True)]
    assert (t.bound, t.feasible_cost, t.margin) == (9.5, 10.0, 1e-4)
    assert t.gap == pytest.approx(5.0) and t.wall == pytest.approx(2.5)


def test_refinement_and_cost_curve_inputs(monkeypatch, fake_cache, held):
    """K = 125 .. 2000 (doubling), Ts = 1/1000 .. 1/8000 s (halving); A = 0, 2, .., 24 N m."""
    _stand_in_solvers(monkeypatch)
    fake_cache.run = True
    r = bound.refinement()
    (c,) = fake_cache.calls
    assert c.recompute is False
    assert c.inputs["points"] == (125, 250, 500, 1000, 2000)
    assert c.inputs["sample_times"] == pytest.approx((1e-3, 5e-4, 2.5e-4, 1.25e-4))
    assert r.bound == pytest.approx(8.0 * r.points / 500)
    assert r.grid == pytest.approx(10.0 * r.points / 500)
    assert r.time_domain == pytest.approx(12.0 * r.sample_time * 2000)
    fake_cache.calls.clear()
    curve = bound.cost_curve()
    (c,) = fake_cache.calls
    assert c.recompute is False
    assert c.inputs["amps"] == pytest.approx(tuple(2.0 * k for k in range(13)))
    assert curve.amplitude == pytest.approx(np.arange(13) * 2.0)


def test_flat_range():
    rms = np.array([9.0, (1 + 0.02) * 5.0, 5.0, 5.08, 5.15])
    curve = bound.CostCurve(np.array([0.0, 4.0, 8.0, 12.0, 16.0]), rms**2, rms, np.zeros(5))
    assert bound.flat_range(curve) == (4.0, 12.0)
    assert bound.flat_range(curve, tolerance=0.04) == (4.0, 16.0)


def test_table3_cost_split_by_hand(monkeypatch):
    """Three revolutions in quarter turns, u = 1 .. 12: the first revolution has u = 1..4
    (30 of 650), the last u = 10..12 (365), the middle u = 5..9 (255; RMS sqrt(51))."""
    theta = np.arange(13) * np.pi / 2
    r = SimpleNamespace(theta=theta, torque=np.arange(1.0, 13.0), config={"revolutions": 3})
    monkeypatch.setattr(bound.fixed_spring, "table3", lambda recompute=False: (r, r))
    out = bound.table3_cost_split()
    for name in ("no spring", "spring"):
        assert out[name] == pytest.approx({"first": 30 / 650, "middle": 255 / 650,
                                           "last": 365 / 650, "rms_middle": np.sqrt(51.0)})
    monkeypatch.setattr(bound.fixed_spring, "table3", lambda recompute=False: (r, r, r))
    with pytest.raises(ValueError):
        bound.table3_cost_split()


def test_periodic_rms():
    """sqrt(cost / T): 8 N^2 m^2 s over one 0.1 s turn at 600 RPM is sqrt(80) N m."""
    assert bound.periodic_rms(8.0, 600.0) == pytest.approx(np.sqrt(80.0))
    assert bound.periodic_rms(8.0, 600.0, revolutions=2) == pytest.approx(np.sqrt(40.0))


def test_scorecard_rows_and_reproduce(monkeypatch):
    rows = [SimpleNamespace(gap=10.0, bound=9.0, grid=10.0),
            SimpleNamespace(gap=2.0, bound=19.8, grid=20.0),
            SimpleNamespace(gap=1.0, bound=4.0, grid=5.0)]
    seen = []
    monkeypatch.setattr(bound, "level2_rows", lambda recompute=False: seen.append(
        ("rows", recompute)) or rows)
    monkeypatch.setattr(bound, "tightened_bound", lambda recompute=False: seen.append(
        ("tight", recompute)) or SimpleNamespace(gap=0.5))
    assert bound.scorecard_values() == pytest.approx({
        "convex.gap_600": 10.0, "convex.gap_600_tightened": 0.5,
        "convex.bound_excess": -1.0})
    assert seen == [("rows", False), ("tight", False)]
    seen.clear()
    for name in ("refinement", "cost_curve"):
        monkeypatch.setattr(bound, name, lambda recompute=False, _n=name: seen.append(
            (_n, recompute)))
    bound.reproduce()
    assert sorted(seen) == sorted((n, True) for n in ("rows", "refinement", "cost_curve",
                                                      "tight"))
