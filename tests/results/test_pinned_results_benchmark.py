"""The optimiser benchmark's results module on hand-made runs (no FE solve, no committed
result): a run's record from a search result, the cached run's inputs, the summary's
arrays and profiles, the scorecard rows and the reasons of rows that are off."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from ams.fem.design import benchmark as bench
from ams.results import design_benchmark as db


def _run(method: str, seed: int, best: float) -> db.BenchmarkRun:
    """A run whose best cost falls from 1 to ``best`` at evaluation 100 (match 100 (1 - cost)),
    two candidates at 0.5 s each per evaluation."""
    costs = np.where(np.arange(db.EVALS) < 99, 1.0, best)
    costs[0] = 2.0 + seed  # the start
    return db.BenchmarkRun(method, seed, costs, 100 * np.maximum(0, 1 - costs), np.zeros(32),
                           db.EVALS, 7, 3, 10.0, 0.5 * db.EVALS, "evaluation budget")


def _runs(smart: float = 0.05, other: float = 0.9) -> list[db.BenchmarkRun]:
    return [_run(m, s, smart if m == "NOMAD smart" else other)
            for m in bench.METHODS for s in db.SEEDS]


def test_a_run_record_from_a_search(monkeypatch, fake_cache):
    history = np.array([0.5, 0.2, 0.2, 0.1])
    found = SimpleNamespace(history=history, costs=np.array([0.6, 0.3, 0.3, 0.15]),
                            best=SimpleNamespace(x=(1.0, 2.0)), n_distinct=4, n_evals=3,
                            n_failed=1, seconds=2.0, eval_seconds=1.5, stop="done")
    seen = {}

    def fake(method, space, wanted, seed, max_evals, n_jobs, progress):
        seen.update(method=method, seed=seed, max_evals=max_evals, n_jobs=n_jobs)
        return found

    monkeypatch.setattr(db.bench, "run_method", fake)
    fake_cache.run = True  # the cached run's compute function, called
    r = db.run("DE", 3)
    assert seen == {"method": "DE", "seed": 3, "max_evals": db.EVALS, "n_jobs": db.N_PROCESSES}
    assert r.costs.shape == r.matches.shape == (db.EVALS,)
    np.testing.assert_allclose(r.costs[:5], [0.6, 0.3, 0.3, 0.15, 0.15])
    np.testing.assert_allclose(r.matches[:5], [50.0, 80.0, 80.0, 90.0, 90.0])
    assert r.matches[-1] == 90.0 and np.array_equal(r.x, [1.0, 2.0])
    assert (r.n_distinct, r.n_new, r.n_failed, r.stop) == (4, 3, 1, "done")


def test_a_cached_run_names_its_inputs(fake_cache):
    fake_cache.results["design_bench"] = "a run"
    assert db.run("CMA-ES", 2, recompute=True) == "a run"
    (call,) = fake_cache.named("design_bench")
    assert call.inputs["method"] == "CMA-ES" and call.inputs["seed"] == 2
    assert call.inputs["evals"] == db.EVALS and call.recompute is True
    assert len(db.runs()) == len(bench.METHODS) * len(db.SEEDS)


def test_summary_rows_and_reasons(monkeypatch):
    monkeypatch.setattr(db, "runs", lambda recompute=False: _runs())
    s = db.summary()
    assert s.methods == tuple(bench.METHODS)
    assert s.costs.shape == s.matches.shape == (5, 5, db.EVALS)
    np.testing.assert_allclose(s.f0, 2.0 + np.arange(5))  # the random start's cost
    # only NOMAD smart closes 90 % of the gap (the others stay at 0.9, above every target)
    assert np.all(s.solve[:, 0] == 100) and np.all(np.isinf(s.solve[:, 1:]))
    assert s.seconds == pytest.approx(25 * 0.5 * db.EVALS / db.N_PROCESSES)
    np.testing.assert_allclose(s.data[0], [0, 0, 0, 1, 1])  # 100 evaluations = 3.03 gradients
    np.testing.assert_allclose(s.performance[0], 1.0)
    rows = db.scorecard_values()
    assert rows["design.bench_smart_advantage_100"] == pytest.approx(85.0)
    assert rows["design.bench_smart_advantage_300"] == pytest.approx(85.0)
    assert rows["design.bench_smart_wins_100"] == pytest.approx(100.0)
    assert rows["design.bench_seconds"] == pytest.approx(s.seconds)
    why = db.off_reasons()
    assert why["design.bench_seconds"][0] == (
        f"{25 * db.EVALS} candidates at 0.50 s each on 2 processes; the goal needs "
        f"{2 * db.GOAL_SECONDS / (25 * db.EVALS):.3f} s per candidate")
    assert why["design.bench_smart_advantage_100"][0].startswith(
        "after 100 evaluations NOMAD symmetric reaches a median 10.00 % (10.00-10.00 %)")
    assert why["design.bench_smart_wins_100"][0].endswith("seeds won: NOMAD smart 5")
    assert all(label == "design-benchmark" for _, label in why.values())


def test_a_failed_random_start_takes_the_worst_cost(monkeypatch):
    rs = _runs()
    for r in rs:
        if r.method == "NOMAD random" and r.seed == 1:
            r.costs[0] = np.inf
    monkeypatch.setattr(db, "runs", lambda recompute=False: rs)
    s = db.summary()
    assert s.f0[1] == pytest.approx(np.max([r.costs[0] for r in rs if r.seed == 1
                                            and np.isfinite(r.costs[0])]))
    assert np.isfinite(s.f0).all()


def test_profile_grids_and_defaults(monkeypatch, fake_cache):
    runs = db.runs
    monkeypatch.setattr(db, "runs", lambda recompute=False: _runs())
    s = db.summary()
    assert s.alphas[0] == 1.0 and s.alphas[-1] == 10.0 and np.all(np.diff(s.alphas) > 0)
    assert s.kappas[0] == 1.0 and np.all(np.diff(s.kappas) > 0)
    assert s.kappas[-1] * (32 + 1) == pytest.approx(db.EVALS)  # the whole budget, 32 variables
    monkeypatch.setattr(db, "runs", runs)
    fake_cache.results["design_bench"] = lambda inputs: _run(inputs["method"], inputs["seed"],
                                                             0.05)
    db.scorecard_values()
    assert fake_cache.calls and not any(c.recompute for c in fake_cache.calls)


def test_verdict_on_a_tied_median():
    """Medians equal (advantage exactly 0) but the smart start lowest on one seed of three:
    it wins on the median but not on most seeds."""
    c = np.full((5, 3, 4), 0.5)
    c[0, :, 3] = [0.1, 0.2, 0.3]
    c[3, :, 3] = [0.05, 0.2, 0.25]
    s = db.Summary(tuple(bench.METHODS), c, 100 * (1 - c), c[2, :, 0], np.full((3, 5), np.inf),
                   np.ones(1), np.zeros((5, 1)), np.ones(1), np.zeros((5, 1)), 1.0)
    assert s.smart_advantage(4) == 0.0
    assert db.verdict(s, 4).startswith("wins on the median but not on most seeds: its median "
                                       "match is 0.00 percentage points above")


def test_rows_read_100_evaluations_and_reasons_count_seed_winners(monkeypatch):
    rs = _runs()
    for r in rs:
        if r.method == "DE":
            r.costs[100:] = 0.01  # DE overtakes at evaluation 101, on every seed
        if r.method == "DE" and r.seed == 4:
            r.costs[99:] = 0.01  # and on seed 4 already at evaluation 100
    monkeypatch.setattr(db, "runs", lambda recompute=False: rs)
    assert db.scorecard_values()["design.bench_smart_wins_100"] == pytest.approx(80.0)
    assert db.off_reasons()["design.bench_smart_wins_100"][0].endswith(
        "seeds won: NOMAD smart 4, DE 1")
    asked = []
    monkeypatch.setattr(db, "runs", lambda recompute=False: asked.append(recompute))
    db.reproduce()
    assert asked == [True]


def test_verdict_needs_more_than_half_the_seeds():
    c = np.full((5, 4, 4), 0.5)
    c[0, :, 3] = [0.1, 0.1, 0.3, 0.3]  # NOMAD smart: median 0.2
    c[3, :, 3] = [0.2, 0.2, 0.2, 0.2]  # DE: median 0.2, lower on seeds 2 and 3
    s = db.Summary(tuple(bench.METHODS), c, 100 * (1 - c), c[2, :, 0], np.full((4, 5), np.inf),
                   np.ones(1), np.zeros((5, 1)), np.ones(1), np.zeros((5, 1)), 1.0)
    assert s.smart_wins(4) == 0.5
    assert db.verdict(s, 4).startswith("wins on the median but not on most seeds")
