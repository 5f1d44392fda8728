"""Moré-Wild performance and data profiles on small benchmarks with known answers."""

import numpy as np
import pytest

from ams.fem.design.profiles import data_profile, performance_profile, solve_times


def _bench():
    # two problems, two solvers, five evaluations; start cost 1, best found 0
    h = np.array([[[1.0, 0.5, 0.2, 0.0, 0.0],    # problem 0, solver A: solves at 4
                   [1.0, 0.05, 0.05, 0.05, 0.05]],  # solver B: within 10 % at 2
                  [[2.0, 2.0, 2.0, 2.0, 2.0],    # problem 1 (start 2, best 1), A: never
                   [1.9, 1.0, 1.0, 1.0, 1.0]]])  # solver B: at 2
    return h, np.array([1.0, 2.0])


def test_solve_times_follow_the_convergence_test():
    h, f0 = _bench()
    np.testing.assert_array_equal(solve_times(h, f0, 0.1), [[4, 2], [np.inf, 2]])
    # an exact test (tau -> 0): only the solver that reaches fL solves problem 0
    np.testing.assert_array_equal(solve_times(h, f0, 1e-9), [[4, np.inf], [np.inf, 2]])
    # histories need not be monotone: the best so far counts
    bumpy = h.copy()
    bumpy[0, 0, 4] = 0.7
    np.testing.assert_array_equal(solve_times(bumpy, f0, 0.1), solve_times(h, f0, 0.1))


def test_profiles_count_problems_solved_within_a_ratio_and_a_budget():
    h, f0 = _bench()
    t = solve_times(h, f0, 0.1)
    rho = performance_profile(t, np.array([1.0, 2.0, 10.0]))
    np.testing.assert_allclose(rho, [[0.0, 0.5, 0.5], [1.0, 1.0, 1.0]])
    d = data_profile(t, n_params=1, kappas=np.array([0.5, 1.0, 2.0]))  # 2 evals per kappa
    np.testing.assert_allclose(d, [[0.0, 0.0, 0.5], [0.0, 1.0, 1.0]])
    # the best solver's profile starts at the share of problems it is fastest on
    assert rho[:, 0].sum() == pytest.approx(1.0)
