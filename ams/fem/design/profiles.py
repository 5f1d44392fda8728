"""Performance and data profiles of optimisers (Moré and Wild, SIAM J. Optim. 20(1), 2009).

A benchmark runs every solver ``s`` on every problem ``p`` (here: a start or a seed of the
component design) and records the best cost so far after each evaluation, ``h[p][s]``.
With ``f0`` the cost of the start and ``fL`` the best cost any solver found on ``p``, a
solver has *solved* ``p`` to tolerance ``tau`` after the first evaluation ``k`` with::

    h_k <= fL + tau (f0 - fL)                                   (Moré-Wild Eq. 2.2)

``t[p, s]`` is that ``k`` (1-based; ``inf`` if never). Then:

* the performance profile ``rho_s(alpha) = |{p : t[p, s] <= alpha min_s t[p, s]}| / |P|``
  (the share of problems a solver solves within ``alpha`` times the fastest solver's
  evaluations, Eq. 2.1);
* the data profile ``d_s(kappa) = |{p : t[p, s] <= kappa (n_p + 1)}| / |P|`` (the share
  solved within ``kappa`` simplex gradients of ``n_p + 1`` evaluations, Eq. 2.3).
"""

from __future__ import annotations

import numpy as np


def solve_times(histories: np.ndarray, f0: np.ndarray, tau: float) -> np.ndarray:
    """``t[p, s]`` (evaluations, ``inf`` if never) of best-so-far cost ``histories``
    ``(n_problems, n_solvers, n_evals)`` with start costs ``f0`` ``(n_problems,)`` at
    tolerance ``tau`` (0 < tau < 1); ``fL`` is the best cost of each problem over all
    solvers and evaluations."""
    h = np.minimum.accumulate(np.asarray(histories, dtype=float), axis=2)
    f_low = np.min(h, axis=(1, 2))
    target = f_low + tau * (np.asarray(f0, dtype=float) - f_low)
    ok = h <= target[:, None, None]
    first = np.argmax(ok, axis=2) + 1.0
    return np.where(ok.any(axis=2), first, np.inf)


def performance_profile(t: np.ndarray, alphas: np.ndarray) -> np.ndarray:
    """``rho[s, i]``: share of problems solver ``s`` solves within ``alphas[i]`` times the
    evaluations of the fastest solver on that problem (problems no solver solves count
    as unsolved for every solver)."""
    t = np.asarray(t, dtype=float)
    best = np.min(t, axis=1, keepdims=True)
    with np.errstate(invalid="ignore"):
        ratio = np.where(np.isfinite(best), t / best, np.inf)
    return np.mean(ratio[:, :, None] <= np.asarray(alphas)[None, None, :], axis=0)


def data_profile(t: np.ndarray, n_params: int, kappas: np.ndarray) -> np.ndarray:
    """``d[s, i]``: share of problems solver ``s`` solves within ``kappas[i]`` simplex
    gradients (``n_params + 1`` evaluations each)."""
    t = np.asarray(t, dtype=float)
    budget = np.asarray(kappas, dtype=float) * (n_params + 1)
    return np.mean(t[:, :, None] <= budget[None, None, :], axis=0)
