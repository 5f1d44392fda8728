"""The optimiser benchmark's methods and summary on a fake black box (no FE solve, no
committed result): a quadratic bowl with a known minimum stands in for
:func:`~ams.fem.design.cost.evaluate_in`, wide magnets are "infeasible". DE and CMA-ES keep
their budget of distinct candidates, propose integer polarities within the bounds and go
down the bowl; the summary's medians, spreads, wins and profiles have hand-known values."""

from __future__ import annotations

import numpy as np
import pytest
from fake_design import CONT, HI, LO, SPACE, WANTED, bowl, install

from ams.fem.design import benchmark as bench
from ams.fem.design import space as dsp
from ams.results import design_benchmark as rb


@pytest.fixture
def calls(monkeypatch, tmp_path) -> list[np.ndarray]:
    return install(monkeypatch, tmp_path, too_wide=0.95)  # any coverage above 0.95: refused


def _check_candidates(calls: list[np.ndarray]) -> None:
    xs = np.array(calls)
    assert np.all(xs >= LO - 1e-12) and np.all(xs <= HI + 1e-12)
    pol = xs[:, ~CONT]
    assert np.array_equal(pol, np.round(pol)), "a polarity that is not 0 or 1"


@pytest.mark.parametrize("evals", [7, 17, 40])  # 17: one left after a generation of 16
def test_de_keeps_its_budget_and_goes_down_the_bowl(calls, evals) -> None:
    r = bench.run_de(SPACE, WANTED, seed=3, max_evals=evals, n_jobs=1, log=False)
    assert r.n_distinct == evals == len(calls) and r.stop == "evaluation budget"
    _check_candidates(calls)
    assert np.all(np.diff(r.costs) <= 0)
    assert r.best.cost == pytest.approx(min(bowl(x) for x in calls if max(x[1::4]) <= 0.95))


def test_de_and_cma_reach_the_bottom_with_a_budget_and_are_seeded(calls) -> None:
    de = bench.run_de(SPACE, WANTED, seed=1, max_evals=1000, n_jobs=1, log=False)
    assert de.best.cost < 2e-3  # from a Latin-hypercube population of costs about 0.5
    assert de.stop == "evaluation budget"  # 63 generations: no generation cap before it
    x0 = dsp.make_vector(SPACE, 1.0, 0.5, 3.0e-3, 0.0)
    n = len(calls)
    cma = bench.run_cma(SPACE, WANTED, x0, seed=1, max_evals=600, n_jobs=1, log=False)
    np.testing.assert_allclose(calls[n], x0)  # the start is the first candidate
    # CMA-ES with integer variables is slow on a bowl that ignores them (16 dimensions):
    # 0.085 from 0.48 after 600 candidates; a wrong map from its unit box does not descend
    assert cma.best.cost < 0.2 * bowl(x0)
    _check_candidates(calls)
    again = bench.run_cma(SPACE, WANTED, x0, seed=1, max_evals=50, n_jobs=1, log=False)
    other = bench.run_cma(SPACE, WANTED, x0, seed=2, max_evals=50, n_jobs=1, log=False)
    np.testing.assert_array_equal(again.costs, cma.costs[:50])
    assert not np.array_equal(other.costs, again.costs)


def test_start_of_each_method() -> None:
    np.testing.assert_array_equal(bench.start_of("NOMAD random", SPACE, WANTED, 4),
                                  bench.start_of("CMA-ES", SPACE, WANTED, 4))
    assert not np.array_equal(bench.start_of("CMA-ES", SPACE, WANTED, 4),
                              bench.start_of("CMA-ES", SPACE, WANTED, 5))
    with pytest.raises(ValueError, match="method must be one of"):
        bench.run_method("Powell", SPACE, WANTED, 0, 10)
    with pytest.raises(ValueError, match="seed"):
        bench.run_method("DE", SPACE, WANTED, -1, 10)
    with pytest.raises(ValueError, match="seed"):  # numpy's and cma's seeds are 32-bit
        bench.run_method("DE", SPACE, WANTED, 2**31 - 1, 10)


@pytest.mark.parametrize(("name", "kwargs"), [
    ("seed", {"seed": -1}), ("seed", {"seed": 2**31 - 1}), ("max_evals", {"max_evals": 0}),
    ("n_jobs", {"n_jobs": 0}),
    ("log", {"log": "yes"}), ("wanted", {"wanted": [np.nan, 1.0]})])
def test_bad_settings_are_refused_before_any_evaluation(calls, name, kwargs) -> None:
    args = {"space": SPACE, "wanted": WANTED, "seed": 0, "max_evals": 5, **kwargs}
    with pytest.raises(ValueError, match=name):
        bench.run_de(**args)
    with pytest.raises(ValueError, match=name):
        bench.run_cma(x0=dsp.make_vector(SPACE, 1.0, 0.5, 3.0e-3, 0.0), **args)
    assert not calls
    with pytest.raises(ValueError, match="x0"):
        bench.run_cma(SPACE, WANTED, np.zeros(3), 0, 5)


def test_padded_best_so_far() -> None:
    np.testing.assert_array_equal(bench.padded(np.array([3.0, 1.0, 2.0]), 5),
                                  [3.0, 1.0, 1.0, 1.0, 1.0])
    np.testing.assert_array_equal(bench.padded(np.array([np.inf, 4.0, 5.0, 1.0]), 3),
                                  [np.inf, 4.0, 4.0])
    np.testing.assert_array_equal(bench.padded(np.array([3.0, 2.0, 1.0]), 4),
                                  [3.0, 2.0, 1.0, 1.0])  # padded with the last, the best
    assert np.all(bench.padded(np.array([]), 2) == np.inf)


def _summary(costs: np.ndarray) -> rb.Summary:
    """A summary of 5 methods x 3 seeds x 4 evaluations, match = 100 (1 - cost)."""
    return rb.Summary(tuple(bench.METHODS), costs, 100 * (1 - costs), costs[2, :, 0],
                      np.full((3, 5), np.inf), np.ones(1), np.zeros((5, 1)), np.ones(1),
                      np.zeros((5, 1)), 1.0)


def test_summary_medians_spread_and_wins() -> None:
    c = np.full((5, 3, 4), 0.5)
    c[0, :, 3] = [0.01, 0.02, 0.30]  # NOMAD smart: best on seeds 0 and 1 only
    c[3, :, 3] = [0.10, 0.10, 0.05]  # DE
    s = _summary(c)
    assert s.median_match("NOMAD smart", 4) == pytest.approx(98.0)
    assert s.spread("NOMAD smart", 4) == pytest.approx((70.0, 99.0))
    assert s.median_match("DE", 4) == pytest.approx(90.0)
    assert s.smart_advantage(4) == pytest.approx(8.0)
    assert s.smart_wins(4) == pytest.approx(2 / 3)
    assert s.smart_advantage(1) == pytest.approx(0.0) and s.smart_wins(1) == 1.0  # all tied
    c[3, :, 3] = 0.0
    assert _summary(c).smart_advantage(4) == pytest.approx(-2.0)
    assert _summary(c).smart_wins(4) == 0.0


def test_table_and_verdict_read_the_summary() -> None:
    c = np.full((5, 3, 300), 0.5)
    c[0, :, 99:] = [[0.01], [0.02], [0.30]]  # NOMAD smart after 100 evaluations
    c[3, :, 49:] = [[0.10], [0.10], [0.05]]  # DE after 50
    s = _summary(c)
    s = rb.Summary(s.methods, s.costs, s.matches, s.f0, np.array(
        [[1.0, np.inf, np.inf, 60.0, np.inf], [1.0, np.inf, np.inf, np.inf, np.inf],
         [np.inf, np.inf, np.inf, 70.0, np.inf]]), s.alphas, s.performance, s.kappas,
        s.data, s.seconds)
    rows = {r["method"]: r for r in rb.table(s)}
    assert list(rows) == list(bench.METHODS)
    assert rows["NOMAD smart"]["50"] == pytest.approx((50.0, 50.0, 50.0))
    assert rows["NOMAD smart"]["100"] == pytest.approx((98.0, 70.0, 99.0))
    assert rows["DE"]["50"] == pytest.approx((90.0, 90.0, 95.0))
    assert rows["NOMAD smart"]["solved"] == pytest.approx(2 / 3)
    assert rows["DE"]["solved"] == pytest.approx(2 / 3) and rows["CMA-ES"]["solved"] == 0.0
    assert rb.verdict(s, 100).startswith("wins, as the paper says: its median match is 8.00 "
                                         "percentage points above the best other method's (DE)")
    assert rb.verdict(s, 100).endswith("it has the lowest cost on 2 of 3 seeds")
    assert rb.verdict(s, 50).startswith("does not win on our solver: its median match is "
                                        "40.00 percentage points below")


def test_solved_text_counts_the_seeds() -> None:
    s = _summary(np.full((5, 3, 4), 0.5))
    solve = np.full((3, 5), np.inf)
    solve[:, 0] = 1.0
    solve[1, 3] = 3.0
    s = rb.Summary(s.methods, s.costs, s.matches, s.f0, solve, s.alphas, s.performance,
                   s.kappas, s.data, s.seconds)
    assert rb.solved_text(s) == (
        f"seeds solved to τ = {rb.TAU:g} within 4 evaluations: NOMAD smart 3 of 3, "
        "NOMAD symmetric 0 of 3, NOMAD random 0 of 3, DE 1 of 3, CMA-ES 0 of 3; NOMAD smart "
        "already at the first evaluation (the start)")
    solve[2, 0] = 2.0
    assert "first evaluation" not in rb.solved_text(s)
