"""Moré-Wild profiles by hand on 3 problems x 2 solvers (more problems than solvers):
solve times at tau = 0.1, the performance profile against the fastest solver per
problem (a problem nobody solves counts as unsolved for both), the data profile in
simplex gradients of n + 1 evaluations."""

from __future__ import annotations

import numpy as np

from ams.fem.design.profiles import data_profile, performance_profile, solve_times

INF = np.inf


def test_profiles_by_hand() -> None:
    h = np.array([[[8, 5, 2, 1], [9, 9, 1.5, 1.2]],       # f0 10, fL 1: target 1.9
                  [[3, 5, 3, 3], [4, 2, 0, 0]],           # f0 4, fL 0: target 0.4
                  [[1, 1, 1, 1], [2, 1, 1, 1]]], float)   # f0 0.5 < fL 1: nobody
    t = solve_times(h, np.array([10.0, 4.0, 0.5]), 0.1)
    np.testing.assert_array_equal(t, [[4, 3], [INF, 3], [INF, INF]])
    rho = performance_profile(t, np.array([1.0, 4 / 3, 10.0]))
    np.testing.assert_allclose(rho, [[0, 1 / 3, 1 / 3], [2 / 3, 2 / 3, 2 / 3]])
    d = data_profile(t, 1, np.array([1.0, 1.5, 2.0]))  # budgets 2, 3, 4 evaluations
    np.testing.assert_allclose(d, [[0, 0, 1 / 3], [0, 2 / 3, 2 / 3]])
