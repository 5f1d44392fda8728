"""A candidate that could not be solved has no torque match: NaN in the evaluation and in
the search's best-so-far history until a candidate is solved, never a 0 % that reads as a
scored design (a failed evaluation counted as 0 % hid failures among real zero matches)."""

from __future__ import annotations

import numpy as np

from ams.fem.design import search
from ams.fem.design.cost import Evaluation


def _ev(x: float, mismatch: float | None) -> Evaluation:
    if mismatch is None:  # failed: as evaluate_in returns it
        return Evaluation((x,), np.inf, np.nan, np.nan, (), "refused", 0.0)
    return Evaluation((x,), mismatch, 100 * (1 - mismatch), 0.01, (1.0,), "", 0.0,
                      1e-6, mismatch)


def test_failed_candidates_have_no_match_in_the_history(monkeypatch) -> None:
    outcomes = {1.0: _ev(1.0, None), 2.0: _ev(2.0, None), 3.0: _ev(3.0, 0.25),
                4.0: _ev(4.0, None), 5.0: _ev(5.0, 0.1)}
    monkeypatch.setattr(search, "evaluate_in", lambda problem, x: outcomes[float(x[0])])
    ev = search.Evaluator(problem=None, n_jobs=1, log=False)  # type: ignore[arg-type]
    with ev:
        for x in (1.0, 2.0, 3.0, 4.0, 5.0):
            ev.batch([np.array([x])])
    h = np.asarray(ev.history)
    assert np.isnan(h[:2]).all()  # nothing solved yet: no match, not 0 %
    np.testing.assert_allclose(h[2:], [0.25, 0.25, 0.1])  # best so far, failures skipped
    assert ev.n_failed == 3 and ev.best is not None and ev.best.mismatch == 0.1

