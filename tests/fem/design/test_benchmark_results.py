"""The cached optimiser benchmark (``ams.results.design_benchmark``) against independent
checks: NOMAD from the smart start with seed 0 is the design run of Figure 10 (the same
search, cached separately), every run's best-so-far curve is what its best candidate
scores when solved again, and the profiles agree with the solve times they count."""

from __future__ import annotations

import numpy as np
import pytest

from ams.fem.design import benchmark as bench
from ams.fem.design import cost as dc
from ams.results import component_design as cd
from ams.results import design_benchmark as db

pytestmark = pytest.mark.results


def test_every_run_is_complete_and_monotone():
    for r in db.runs():
        assert r.costs.shape == r.matches.shape == (db.EVALS,)
        assert np.all(r.costs[1:] <= r.costs[:-1]), (r.method, r.seed)  # inf until scored
        # the budget is spent (NOMAD's count of evaluations includes points it asked for
        # twice, which the log answers) or the method stopped on its own criterion
        assert (r.n_distinct >= db.EVALS or "blackbox evaluations" in r.stop
                or r.stop.startswith("converged")), (r.method, r.stop)
        scored = np.isfinite(r.matches)  # NaN until the first candidate is solved
        assert np.all(scored[np.argmax(scored):]) and scored[-1]
        assert np.all((r.matches[scored] >= 0) & (r.matches[scored] <= 100))


def test_nomad_smart_seed_0_is_the_design_run():
    """Two cached results of one search: the benchmark's NOMAD run from the smart start
    with seed 0 and the chapter's design run (250 evaluations) agree evaluation by
    evaluation, up to the shorter one's end."""
    run = db.run("NOMAD smart", 0)
    design = cd.design()
    n = min(design.history.size, db.EVALS)
    np.testing.assert_allclose(run.matches[:n], design.history[:n], rtol=0, atol=1e-9)


@pytest.mark.parametrize("method", bench.METHODS)
def test_the_best_candidate_scores_its_cost_again(method):
    r = db.run(method, 1)
    space, wanted = cd.sine_space()
    ev = dc.evaluate(space, wanted, r.x)
    assert ev.cost == pytest.approx(r.costs[-1], rel=1e-9)
    assert ev.match == pytest.approx(r.matches[-1], rel=1e-9)


def test_profiles_count_the_solve_times():
    s = db.summary()
    solved = np.isfinite(s.solve)
    # the data profile at the last kappa counts the seeds solved within the whole budget
    budget = s.kappas[-1] * (cd.sine_space()[0].size + 1)
    np.testing.assert_allclose(s.data[:, -1], np.mean(s.solve <= budget, axis=0))
    # a performance profile reaches the share of seeds a method solves at all
    assert np.all(s.performance[:, -1] <= np.mean(solved, axis=0) + 1e-12)
    assert np.all(np.diff(s.performance, axis=1) >= 0) and np.all(np.diff(s.data, axis=1) >= 0)
    # at alpha = 1, every seed some method solves counts for its fastest method
    assert np.sum(s.performance[:, 0]) * len(db.SEEDS) >= np.sum(solved.any(axis=1))
