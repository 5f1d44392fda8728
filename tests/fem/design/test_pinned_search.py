"""The design searches' bookkeeping and optimiser loops on a fake black box (no FE solve,
no committed result): a quadratic bowl with a known minimum stands in for
:func:`~ams.fem.design.cost.evaluate_in`; wide magnets are "infeasible". The evaluator's
cache, counts, best-so-far history and log read back; Powell and NOMAD reach the bowl's
bottom from the start, the budget stops them, the polarities stay as they were."""

from __future__ import annotations

import numpy as np
import pytest
from fake_design import CONT, HI, LO, SPACE, TARGET, WANTED, X0, bowl, install

from ams.fem.design import search
from ams.fem.design import space as dsp
from ams.fem.design.cost import DesignProblem


@pytest.fixture
def calls(monkeypatch, tmp_path) -> list[np.ndarray]:
    return install(monkeypatch, tmp_path, too_wide=0.9)  # any coverage above 0.9: refused


def test_evaluator_counts_history_and_log(calls) -> None:
    problem = DesignProblem(SPACE, WANTED)
    wide = X0.copy()
    wide[1] = 0.95
    near = X0 + 0.5 * (TARGET - X0)
    with search.Evaluator(problem, n_jobs=1) as ev:
        out = ev.batch([wide, X0, wide])
        assert len(calls) == 2 and out[0] is out[2] and out[0].reason == "too wide"
        assert ev.n_new == 2 and ev.n_failed == 1
        assert np.isnan(ev.history[0]) and ev.history[1] == pytest.approx(bowl(X0))
        ev.batch([X0, near])
        assert len(calls) == 3 and ev.n_cached == 1
        np.testing.assert_allclose(ev.history, [np.nan, bowl(X0), bowl(near)])
        np.testing.assert_allclose(ev.costs, [np.inf, bowl(X0), bowl(near)])
        assert bowl(near) < bowl(X0)
        res = ev.result("fake", 1.0, "done")
    assert res.n_distinct == 3 and res.n_evals == 3 and res.n_failed == 1
    assert res.eval_seconds == pytest.approx(0.25 + 0.5 + 0.5)
    assert res.best.x == tuple(near)
    # a second session reads every candidate back from the log: no new evaluation
    with search.Evaluator(problem, n_jobs=1) as again:
        back = again.batch([near, wide, X0])
    assert len(calls) == 3 and again.n_new == 0 and again.n_cached == 3
    assert back[0].cost == pytest.approx(bowl(near))
    assert back[0].match == pytest.approx(100.0 * (1 - bowl(near)))
    assert back[1].reason == "too wide" and back[1].mismatch == np.inf and np.isnan(back[1].match)
    np.testing.assert_allclose(again.costs, [bowl(near)] * 3)
    # fresh: the log is dropped and everything is solved again
    with search.Evaluator(problem, n_jobs=1, fresh=True) as anew:
        anew.batch([X0])
    assert len(calls) == 4 and anew.n_new == 1


def test_powell_reaches_the_bottom_and_keeps_the_polarities(calls) -> None:
    res = search.run_scipy(SPACE, WANTED, X0, max_evals=2000, log=False)
    np.testing.assert_allclose(calls[0], X0)  # the start first
    assert res.stop.startswith("converged")
    assert res.best.cost < 1e-6 < bowl(X0)
    np.testing.assert_allclose(np.array(res.best.x)[CONT], TARGET[CONT],
                               atol=2e-3 * np.max(HI - LO))
    assert all(np.array_equal(c[~CONT], X0[~CONT]) for c in calls)
    assert np.all(np.diff(res.costs) <= 0)
    few = search.run_scipy(SPACE, WANTED, X0, max_evals=5, log=False)
    assert few.stop == "evaluation or time budget" and few.n_distinct == 5


def test_nomad_descends_within_its_budget(calls) -> None:
    pytest.importorskip("PyNomad")
    x0 = X0.copy()
    x0[0] = 0.0  # a polarity NOMAD may flip: integers only
    res = search.run_nomad(SPACE, WANTED, x0, max_evals=100, n_jobs=1, log=False)
    np.testing.assert_allclose(calls[0], x0)
    assert res.n_distinct <= 101 and res.best.cost < 0.5 * bowl(x0)  # told the costs, not -cost
    assert all(np.array_equal(c[~CONT], np.round(c[~CONT])) for c in calls)
    with pytest.raises(dsp.InfeasibleDesign, match="x0"):
        search.run_nomad(SPACE, WANTED, x0 * 0 - 1.0, log=False)
