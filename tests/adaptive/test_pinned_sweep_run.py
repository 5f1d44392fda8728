"""A sweep's run on fake solves (no OCP solve, no committed result): chains as asked,
duplicates merged with a warning at the caller, warm sources, the guard's rounds,
rescue, tolerance and progress bar, and the typo guard on counts."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from ams.adaptive import sweep
from ams.adaptive.points import FailedPoint, GuardCheck, SolvedPoint
from ams.ocp import OcpConfig
from ams.ocp.problem import as_dict
from ams.springs.kinds import NoSpring

BASE = OcpConfig(rpm=600.0, revolutions=2.0, starts=1)
THETAS = (3.0, 3.3, 3.6, 3.9)


def _point(config: OcpConfig, cost: float, warm_from: dict | None = None) -> SolvedPoint:
    z = np.zeros(5)
    return SolvedPoint(
        config=as_dict(config), time=z, theta=z, omega=z, omega_lb=z, omega_ub=z,
        torque=np.full(4, cost), spring_torque=z, design=np.zeros(2), amplitude=0.0,
        phase=0.0, spring_inertia=0.0, rms=cost, peak=cost, energy=cost,
        energy_mechanical=cost, energy_electrical=0.0, cost=cost, status="Solve_Succeeded",
        iterations=1, solve_time=0.0, timing={}, starts=[], warm_from=warm_from)


def _configs(n: int = 4) -> list[OcpConfig]:
    return sweep.grid(BASE, theta_init=THETAS[:n], springs=[NoSpring()])


def _chain_fake(calls: list):
    """Each chain's first point cold, the others warm from the one before."""
    def fake(seed, items, setup, compile):
        calls.append((seed, [i for i, _, _ in items], compile))
        out, prev = [], seed
        for i, c, _ in items:
            rec = _point(c, 10.0, None if prev is None else prev.config)
            out.append((i, rec))
            prev = rec
        return out
    return fake


def test_chains_are_as_many_as_asked_and_warm_sources_name_the_point(
        tmp_path, monkeypatch) -> None:
    calls: list = []
    monkeypatch.setattr(sweep, "run_chain", _chain_fake(calls))
    out = sweep.run(_configs(), jobs=1, chains=2, root=tmp_path, progress=False)
    assert sorted(todo for _, todo, _ in calls) == [[0, 1], [2, 3]]
    assert all(compile for *_, compile in calls)  # compiled functions by default
    # -1: a cold multistart; otherwise the index of the point that started it
    assert out.table.warm_source.tolist() == [-1, 0, -1, 2]


def test_a_warm_start_from_outside_the_grid_is_minus_two(tmp_path, monkeypatch) -> None:
    outside = as_dict(OcpConfig(rpm=450.0, revolutions=2.0, starts=1))
    monkeypatch.setattr(sweep, "run_chain", lambda seed, items, setup, compile: [
        (i, _point(c, 1.0, outside)) for i, c, _ in items])
    out = sweep.run(_configs(2), jobs=1, root=tmp_path, progress=False)
    assert out.table.warm_source.tolist() == [-2, -2]


def test_repeats_are_merged_with_a_warning_at_the_caller(tmp_path, monkeypatch) -> None:
    calls: list = []
    monkeypatch.setattr(sweep, "run_chain", _chain_fake(calls))
    one = _configs(1)
    with pytest.warns(RuntimeWarning) as record:
        out = sweep.run(one * 7, jobs=1, root=tmp_path, progress=False)
    (w,) = record.list
    assert w.filename == __file__  # stacklevel: the line that called run
    text = str(w.message)
    assert text.startswith("6 duplicate sweep point(s) merged (point 1 = 0, 2 = 0, 3 = 0, "
                           "4 = 0, 5 = 0 ...)")
    assert out.solved == 1 and len(out.table) == 7


def _guarded(tmp_path, monkeypatch, first: dict, again, **kw):
    monkeypatch.setattr(sweep, "run_chain", lambda seed, items, setup, compile: [
        (i, first[c.theta_init](c)) for i, c, _ in items])
    calls: list = []

    def fake_guard(config, source, setup, compile):
        calls.append((config.theta_init, source.config["theta_init"]))
        cost = again(config, source, len(calls))
        return GuardCheck(True, cost, "Solve_Succeeded", 1, 0.0), _point(config, cost)

    monkeypatch.setattr(sweep, "guard_solve", fake_guard)
    return sweep.run(_configs(2), jobs=1, guard=True, root=tmp_path, **kw), calls


def test_the_guard_runs_three_rounds_by_default(tmp_path, monkeypatch) -> None:
    # every re-solve is cheaper than the last: only the round limit stops the guard
    first = {3.0: lambda c: _point(c, 100.0), 3.3: lambda c: _point(c, 100.0)}
    out, calls = _guarded(tmp_path, monkeypatch, first, lambda c, s, n: 100.0 - n,
                          progress=False)
    assert len(calls) == out.guard_solves == 3 * 2  # 3 rounds, both points each round


def test_the_guard_rescues_a_failed_point_with_a_nan_gain(tmp_path, monkeypatch) -> None:
    failed = lambda c: FailedPoint(as_dict(c), "OcpSolveError", "Restoration_Failed", "no",  # noqa: E731
                                   0.0, 0.0)
    first = {3.0: lambda c: _point(c, 5.0), 3.3: failed}
    out, _ = _guarded(tmp_path, monkeypatch, first,
                      lambda c, s, n: 4.0 if c.theta_init == 3.3 else 1e3, progress=False)
    assert out.table.success.tolist() == [True, True]
    assert out.table.cost.tolist() == [5.0, 4.0] and out.table.guard_source.tolist() == [-1, 0]
    assert np.isnan(out.table.guard_gain[1])


def test_a_gain_below_the_guard_tolerance_does_not_replace_a_point(
        tmp_path, monkeypatch) -> None:
    # cost 10: a re-solve cheaper by half the relative tolerance (5e-9 of 10) is no gain
    base = 10.0
    first = {3.0: lambda c: _point(c, base), 3.3: lambda c: _point(c, base)}
    small = base * (1 - 0.5 * sweep.GUARD_TOLERANCE)
    out, _ = _guarded(tmp_path, monkeypatch, first, lambda c, s, n: small, progress=False)
    assert out.table.cost.tolist() == [base, base]
    assert out.table.guard_source.tolist() == [-1, -1]


def test_the_guards_progress_bar_shows_only_when_asked_and_when_there_is_work(
        tmp_path, monkeypatch, capsys) -> None:
    first = {3.0: lambda c: _point(c, 5.0), 3.3: lambda c: _point(c, 5.0)}
    never = lambda c, s, n: 1e3  # noqa: E731
    _guarded(tmp_path / "a", monkeypatch, first, never, progress=False)
    assert "guard re-solves" not in capsys.readouterr().err
    _guarded(tmp_path / "b", monkeypatch, first, never, progress=True)
    assert "guard re-solves" in capsys.readouterr().err
    _guarded(tmp_path / "b", monkeypatch, first, never, progress=True)  # all cached
    assert "guard re-solves" not in capsys.readouterr().err


def test_counts_beyond_the_typo_guard_are_refused(tmp_path, monkeypatch) -> None:
    # a million is the most jobs, chains or guard rounds a sweep accepts
    def never(*args):
        raise AssertionError("refused before any solve")

    monkeypatch.setattr(sweep, "run_chain", never)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(ValueError, match="guard_rounds"):
            sweep.run(_configs(1), guard_rounds=10**6 + 1, root=tmp_path)
        with pytest.raises(ValueError, match="chains"):
            sweep.run(_configs(1), chains=10**6 + 1, root=tmp_path)
