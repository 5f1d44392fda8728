"""The design space's documented defaults and table, the symmetric start, the smallest
wanted profile, and the SciPy search's bookkeeping (wall time, log reuse, budget bound),
on a fake black box (no FE solve, no committed result)."""

from __future__ import annotations

import time

import numpy as np
import pytest

from ams.fem.design import search
from ams.fem.design import space as dsp
from ams.fem.design.cost import DesignProblem, Evaluation, symmetric_start
from ams.fem.materials import linear_iron

SPACE = dsp.DesignSpace(n_magnets=4, iron=linear_iron(1000.0))
WANTED = np.sin(2 * np.arange(8) * np.pi / 4)


def test_symmetric_start_alternates_polarity_on_both_rings():
    x = symmetric_start(SPACE).reshape(2, 4, 4)
    np.testing.assert_array_equal(x[:, :, 0], [[0, 1, 0, 1], [0, 1, 0, 1]])
    np.testing.assert_allclose(x[:, :, 1], 0.6)
    np.testing.assert_allclose(x[:, :, 3], 0.0)


def test_documented_base_and_table_types():
    assert dsp.DesignSpace(n_magnets=2).base == 0.0
    geom = dsp.to_geometry(SPACE, symmetric_start(SPACE))
    assert geom.rotor.magnets[0].center == pytest.approx(0.0)  # no shift, base 0
    rows = SPACE.table()
    kinds = {r["parameter"].split(" (")[0]: r["type"] for r in rows[1:]}
    assert kinds == {"polarity": "integer", "coverage": "real", "thickness": "real",
                     "shift": "real"}


def test_a_wanted_profile_of_two_angles_is_a_problem():
    assert DesignProblem(SPACE, [0.0, 1.0]).wanted.shape == (2,)
    with pytest.raises(ValueError, match="wanted"):
        DesignProblem(SPACE, [1.0])


@pytest.fixture
def fake(monkeypatch, tmp_path):
    seen: list[np.ndarray] = []

    def evaluate(problem, x):
        seen.append(np.array(x))
        c = float(np.sum((np.asarray(x)[1::4] - 0.7) ** 2))
        return Evaluation(tuple(map(float, x)), c, 100 * (1 - c), 0.05, (0.0,), "", 0.01,
                          1e-6, c)

    monkeypatch.setattr(search, "evaluate_in", evaluate)
    monkeypatch.setattr(search, "LOG_DIR", tmp_path)
    return seen


def test_powell_bookkeeping_time_log_and_budget(fake):
    x0 = symmetric_start(SPACE)
    t0 = time.perf_counter()
    first = search.run_scipy(SPACE, WANTED, x0, max_evals=12)
    wall = time.perf_counter() - t0
    assert 0.0 <= first.seconds <= wall
    n = len(fake)
    again = search.run_scipy(SPACE, WANTED, x0, max_evals=12)  # the log is kept by default
    assert len(fake) == n and again.n_cached >= 12 and again.n_evals == 0
    with pytest.raises(ValueError, match="max_evals"):
        search.run_scipy(SPACE, WANTED, x0, max_evals=10**7 + 1)
    search.run_scipy(SPACE, WANTED, x0, max_evals=10**7, max_seconds=0.05, log=False)


def test_the_log_folder_is_made_with_its_parents(monkeypatch, tmp_path, fake):
    monkeypatch.setattr(search, "LOG_DIR", tmp_path / "new" / "design_evals")
    search.run_scipy(SPACE, WANTED, symmetric_start(SPACE), max_evals=3)
    assert len(list((tmp_path / "new" / "design_evals").glob("*.jsonl"))) == 1


def test_nomad_reports_its_own_wall_time(fake):
    pytest.importorskip("PyNomad")
    t0 = time.perf_counter()
    res = search.run_nomad(SPACE, WANTED, symmetric_start(SPACE), max_evals=6, n_jobs=1,
                           log=False)
    assert 0.0 <= res.seconds <= time.perf_counter() - t0
