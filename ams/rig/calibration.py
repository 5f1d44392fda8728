"""Calibrating the uncertain rig (:mod:`ams.rig.uncertain`) on a declared few of the
paper's Sec. 5 statements, predicting the rest.

Parameters are fitted in units of their physical range, ``z = (x - low) / (high -
low)`` in [0, 1], by ``scipy.optimize.least_squares`` (trust-region reflective, bounds
= the physical ranges) on the residuals

    r_i = (s_i(x) - paper_i) / tol_i        (i in the calibration set)
    r_j = w (z_j - z0_j)                    (every parameter: a weak pull to nominal),

``tol_i`` the statement's tolerance in data/paper_values.toml and ``w`` =
:data:`PRIOR_WEIGHT`, so that a parameter the statements do not determine stays at its
nominal value. The Jacobian is by forward differences of :data:`STEP` of each range,
all columns run in parallel.

Identifiability: the singular values of the weighted Jacobian of the calibration
statements, and per parameter the ratio of its posterior to its prior standard
deviation in the linearised problem, ``sqrt(diag((J'J + w^2 I)^-1)) w`` (1: the
statements say nothing about it; near 0: determined). Cross-validation: each
calibration statement left out in turn, the others refit (one Gauss-Newton step from
the fit, within bounds) and the left-out statement predicted. SI units.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from joblib import Parallel, delayed
from scipy.optimize import least_squares

from ..ocp import OcpResult
from . import uncertain

#: Weight of the pull to nominal per full range (residual units: tolerances).
PRIOR_WEIGHT = 0.3
#: Forward-difference step, fraction of each parameter's range.
STEP = 0.03
#: Largest number of least-squares iterations (each: one rig study and one Jacobian).
MAX_NFEV = 6


def _z(x: np.ndarray) -> np.ndarray:
    return (x - uncertain.LOW) / (uncertain.HIGH - uncertain.LOW)


def _x(z: np.ndarray) -> np.ndarray:
    return uncertain.LOW + np.clip(z, 0.0, 1.0) * (uncertain.HIGH - uncertain.LOW)


def _run_rigs(xs: list[np.ndarray], pair: tuple[OcpResult, OcpResult]) -> list[np.ndarray]:
    return [uncertain.run_speed(x, pair) for x in xs]


class Evaluator:
    """Runs the experiment on rigs of parameters ``z`` (fraction of each range), in
    parallel over speeds, remembering every rig it ran: :meth:`many` -> the statements
    of :func:`ams.rig.uncertain.statements` (their SI units)."""

    def __init__(self, pairs: list[tuple[OcpResult, OcpResult]], rpm: np.ndarray,
                 preset_energy: float, n_jobs: int = 2) -> None:
        self.pairs, self.rpm, self.preset = pairs, np.asarray(rpm, dtype=float), preset_energy
        self.n_jobs = n_jobs
        self.memo: dict[bytes, dict[str, float]] = {}
        self.runs = 0

    def many(self, zs: list[np.ndarray]) -> list[dict[str, float]]:
        """Statements of each rig in ``zs``."""
        todo = [z for z in zs if np.asarray(z).tobytes() not in self.memo]
        if todo:
            xs = [_x(np.asarray(z)) for z in todo]
            # one task per speed (its OCP pair sent once), every rig in it
            outs = Parallel(n_jobs=self.n_jobs)(
                delayed(_run_rigs)(xs, pair) for pair in self.pairs)
            self.runs += len(xs) * len(self.pairs) * 4
            for i, z in enumerate(todo):
                o = uncertain.outcome(xs[i], [per[i] for per in outs], self.rpm)
                self.memo[np.asarray(z).tobytes()] = uncertain.statements(o, self.preset)
        return [self.memo[np.asarray(z).tobytes()] for z in zs]

    def jacobian(self, z: np.ndarray, keys: list[str], columns: list[int] | None = None
                 ) -> tuple[np.ndarray, np.ndarray]:
        """Values (k,) of ``keys`` at ``z`` and their forward-difference Jacobian (k,
        columns) per unit of scaled parameter (steps inward at the upper bound)."""
        steps = []
        for j in (range(z.size) if columns is None else columns):
            h = STEP if z[j] + STEP <= 1.0 else -STEP
            e = z.copy()
            e[j] += h
            steps.append((e, h))
        res = self.many([z] + [e for e, _ in steps])
        f0 = np.array([res[0][k] for k in keys])
        jac = np.column_stack([(np.array([r[k] for k in keys]) - f0) / h
                               for r, (_, h) in zip(res[1:], steps, strict=True)])
        return f0, jac


@dataclass
class Calibration:
    """The calibration (SI units: each statement in its unit, each parameter in that of
    ``ams.rig.uncertain.PARAMETERS``): statement ``keys`` (all), which were fitted
    (``calibrated``, bool per key), paper values and tolerances per key; parameter
    ``names``, which were fitted (``fitted_mask``), nominal and fitted values and
    bounds; statements at nominal and at the fit; the Jacobians (keys x parameters, per
    full range) at nominal and at the fit (the parameters not fitted: their nominal
    columns); the singular values of the weighted calibration Jacobian of the fitted
    parameters; the posterior / prior standard deviation per parameter at nominal (of
    the calibration set, and of every quantitative statement); the leave-one-out
    predictions and their errors (in tolerances) per calibration statement; the least-
    squares cost, iterations and rig runs."""

    keys: list
    calibrated: np.ndarray
    paper: np.ndarray
    tol: np.ndarray
    names: list
    fitted_mask: np.ndarray
    nominal: np.ndarray
    fitted: np.ndarray
    low: np.ndarray
    high: np.ndarray
    at_nominal: np.ndarray
    at_fit: np.ndarray
    jac_nominal: np.ndarray
    jac_fit: np.ndarray
    singular_values: np.ndarray
    std_ratio: np.ndarray
    std_ratio_all: np.ndarray
    loo_prediction: np.ndarray
    loo_error: np.ndarray
    cost: float
    iterations: int
    rig_runs: int


def std_ratio(jac: np.ndarray, weight: float = PRIOR_WEIGHT) -> np.ndarray:
    """Posterior over prior standard deviation per parameter (dimensionless) of the
    linearised problem with weighted Jacobian ``jac`` (rows in tolerances, columns per
    full range)."""
    n = jac.shape[1]
    cov = np.linalg.inv(jac.T @ jac + weight**2 * np.eye(n))
    return np.sqrt(np.diag(cov)) * weight


def loo(jac: np.ndarray, resid: np.ndarray, z: np.ndarray, z0: np.ndarray,
        weight: float = PRIOR_WEIGHT) -> np.ndarray:
    """Leave-one-out: for each row i, the change of row i's residual (tolerances) when
    the fit is redone without it (one Gauss-Newton step from ``z``, clipped to [0, 1])."""
    out = np.zeros(resid.size)
    n = z.size
    for i in range(resid.size):
        keep = np.arange(resid.size) != i
        a = np.vstack([jac[keep], weight * np.eye(n)])
        b = -np.concatenate([resid[keep], weight * (z - z0)])
        dz = np.linalg.lstsq(a, b, rcond=None)[0]
        dz = np.clip(z + dz, 0.0, 1.0) - z
        out[i] = resid[i] + jac[i] @ dz
    return out


#: The parameters fitted (the others stay nominal): the speed loop's authority over the
#: benchmark's peak, and what the measured energies are most sensitive to -- the
#: resistance at temperature, the speed filter and each unit's setting error.
FITTED = ("bandwidth", "cutoff", "resistance", "phi1_error", "phi2_error")


def calibrate(pairs: list[tuple[OcpResult, OcpResult]], rpm: np.ndarray, preset_energy: float,
              targets: dict[str, tuple[float, float]], calibration_keys: tuple[str, ...],
              fitted: tuple[str, ...] = FITTED, n_jobs: int = 2,
              progress: Callable[[str], None] | None = None) -> Calibration:
    """Fit the parameters ``fitted`` of the rig on ``calibration_keys`` of ``targets``
    (key -> (paper value, tolerance in the statement's unit)); every key of ``targets``
    is predicted. The Jacobian at nominal covers every parameter."""
    for k in calibration_keys:
        if k not in targets:
            raise ValueError(f"calibration statement {k!r} has no target; known: {sorted(targets)}")
    for n in fitted:
        if n not in uncertain.NAMES:
            raise ValueError(f"fitted parameter {n!r} is not one of {uncertain.NAMES}")
    ev = Evaluator(pairs, rpm, preset_energy, n_jobs)
    keys = list(targets)
    cal = list(calibration_keys)
    icol = [uncertain.NAMES.index(n) for n in fitted]
    irow = [keys.index(k) for k in cal]
    paper = np.array([targets[k][0] for k in keys])
    tol = np.array([targets[k][1] for k in keys])
    cal_paper, cal_tol = paper[irow], tol[irow]
    z0 = _z(uncertain.NOMINAL)
    say = progress or (lambda _: None)

    f_nom, j_nom = ev.jacobian(z0, keys)
    say("Jacobian at nominal")
    iterations = [0]

    def full(y: np.ndarray) -> np.ndarray:
        z = z0.copy()
        z[icol] = y
        return z

    def fun(y: np.ndarray) -> np.ndarray:
        st = ev.many([full(y)])[0]
        return np.concatenate([(np.array([st[k] for k in cal]) - cal_paper) / cal_tol,
                               PRIOR_WEIGHT * (y - z0[icol])])

    def jac(y: np.ndarray) -> np.ndarray:
        iterations[0] += 1
        _, j = ev.jacobian(full(y), cal, icol)
        say(f"Jacobian {iterations[0]}")
        return np.vstack([j / cal_tol[:, None], PRIOR_WEIGHT * np.eye(y.size)])

    fit = least_squares(fun, z0[icol], jac=jac, bounds=(0.0, 1.0), method="trf",
                        x_scale=1.0, max_nfev=MAX_NFEV, xtol=1e-3, ftol=1e-3)
    z = full(np.clip(fit.x, 0.0, 1.0))
    f_fit, j_sub = ev.jacobian(z, keys, icol)
    j_fit = j_nom.copy()
    j_fit[:, icol] = j_sub
    w_fit = j_sub[irow] / cal_tol[:, None]
    resid = (f_fit[irow] - cal_paper) / cal_tol
    finite = np.all(np.isfinite(j_nom), axis=1) & np.isfinite(tol) & (tol > 0)
    loo_err = loo(w_fit, resid, z[icol], z0[icol])
    return Calibration(
        keys=keys, calibrated=np.array([k in cal for k in keys]), paper=paper, tol=tol,
        names=list(uncertain.NAMES), fitted_mask=np.array([n in fitted for n in uncertain.NAMES]),
        nominal=uncertain.NOMINAL.copy(), fitted=_x(z), low=uncertain.LOW.copy(),
        high=uncertain.HIGH.copy(), at_nominal=f_nom, at_fit=f_fit, jac_nominal=j_nom,
        jac_fit=j_fit, singular_values=np.linalg.svd(w_fit, compute_uv=False),
        std_ratio=std_ratio(j_nom[irow] / cal_tol[:, None]),
        std_ratio_all=std_ratio(j_nom[finite] / tol[finite, None]),
        loo_prediction=cal_paper + loo_err * cal_tol, loo_error=loo_err,
        cost=float(fit.cost), iterations=int(iterations[0]), rig_runs=ev.runs)
