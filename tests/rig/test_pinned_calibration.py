"""The calibration's least squares pinned on a linear rig with known answers (no rig run,
no OCP): the rig study is replaced by statements linear in the scaled parameters, so
that the fit is the closed-form weighted least squares with the pull to nominal, the
Jacobians are the known sensitivities, and the leave-one-out predictions are exact
refits without each statement; a quadratic statement pins the forward-difference step."""

from __future__ import annotations

import numpy as np
import pytest

from ams.rig import calibration, uncertain

W = calibration.PRIOR_WEIGHT
FITTED = ("bandwidth", "cutoff")
ICOL = [uncertain.NAMES.index(n) for n in FITTED]
Z0 = (uncertain.NOMINAL - uncertain.LOW) / (uncertain.HIGH - uncertain.LOW)
#: Sensitivities (per full range) of three calibration statements and one prediction to
#: every parameter; the fitted columns first, the others small.
RNG = np.random.default_rng(3)
A = np.zeros((4, len(uncertain.NAMES)))
A[:, ICOL] = [[1.0, 0.0], [0.0, 0.8], [0.6, 0.6], [2.0, -1.0]]
A[:, [2, 4, 9]] = RNG.uniform(-0.3, 0.3, (4, 3))
OFFSET = np.array([5.0, -2.0, 1.0, 0.5])
KEYS = ["s0", "s1", "s2", "p"]


def _statements(z: np.ndarray, preset: float) -> dict[str, float]:
    """A linear rig (statements per unit of scaled parameter) plus two quadratic ones."""
    s = {k: float(v) for k, v in zip(KEYS, A @ z + OFFSET, strict=True)}
    s["q0"], s["q1"] = float(z[0] ** 2), float(z[1] ** 2)
    return s


@pytest.fixture
def linear_rig(monkeypatch):
    """The rig study replaced: run_speed returns the parameters, outcome scales them to
    [0, 1] of their ranges, statements are :func:`_statements`."""
    monkeypatch.setattr(uncertain, "run_speed", lambda x, pair: np.asarray(x, float))
    monkeypatch.setattr(uncertain, "outcome",
                        lambda x, per, rpm: (per[0] - uncertain.LOW)
                        / (uncertain.HIGH - uncertain.LOW))
    monkeypatch.setattr(uncertain, "statements", _statements)


def test_forward_differences_step_inward_at_the_upper_bound(linear_rig) -> None:
    """d(z^2)/dz by a forward step h is 2 z + h: h = STEP = 3 % of the range, and -STEP
    where z + STEP would leave the range; each rig is run once per speed and case."""
    ev = calibration.Evaluator([None, None], np.array([400.0, 500.0]), 1.0, n_jobs=1)
    z = Z0.copy()
    z[0], z[1] = 0.4, 0.99
    f0, jac = ev.jacobian(z, ["q0", "q1"], [0, 1])
    np.testing.assert_allclose(f0, [0.16, 0.99**2], rtol=1e-12)
    np.testing.assert_allclose(jac, [[0.8 + 0.03, 0.0], [0.0, 1.98 - 0.03]], atol=1e-12)
    assert ev.runs == 3 * 2 * 4  # three rigs, two speeds, the four cases of Table 5
    ev.jacobian(z, ["q0", "q1"], [0, 1])
    assert ev.runs == 24  # remembered, not run again
    _, full = ev.jacobian(Z0, KEYS)
    np.testing.assert_allclose(full, A, atol=1e-9)  # exact on a linear rig


def _weighted_fit(rows: list[int], paper: np.ndarray, tol: np.ndarray) -> np.ndarray:
    """Closed form: min sum_i ((s_i - paper_i) / tol_i)^2 + w^2 |y - y0|^2 over the fitted
    columns y (the others nominal)."""
    m = A[np.ix_(rows, ICOL)] / tol[rows, None]
    b = (paper[rows] - A[rows] @ Z0 - OFFSET[rows]) / tol[rows] + m @ Z0[ICOL]
    return np.linalg.solve(m.T @ m + W**2 * np.eye(len(ICOL)), m.T @ b + W**2 * Z0[ICOL])


def test_calibration_is_the_weighted_least_squares_with_a_pull_to_nominal(linear_rig) -> None:
    y_true = Z0[ICOL] + np.array([0.15, -0.12])
    z_true = Z0.copy()
    z_true[ICOL] = y_true
    paper = A @ z_true + OFFSET + np.array([0.05, -0.04, 0.03, 0.0])
    tol = np.array([0.5, 0.4, 0.8, 1.0])
    targets = {k: (float(p), float(t)) for k, p, t in zip(KEYS, paper, tol, strict=True)}
    cal_keys = ("s0", "s1", "s2")
    c = calibration.calibrate([None], np.array([450.0]), 2.0, targets, cal_keys, FITTED,
                              n_jobs=1)
    y = _weighted_fit([0, 1, 2], paper, tol)
    assert np.all((y > 0.05) & (y < 0.95))  # an interior optimum
    z = (c.fitted - uncertain.LOW) / (uncertain.HIGH - uncertain.LOW)
    np.testing.assert_allclose(z[ICOL], y, atol=2e-4)
    others = np.ones(z.size, bool)
    others[ICOL] = False
    np.testing.assert_array_equal(c.fitted[others], uncertain.NOMINAL[others])
    assert c.keys == KEYS and c.calibrated.tolist() == [True, True, True, False]
    assert c.fitted_mask.tolist() == [n in FITTED for n in uncertain.NAMES]
    np.testing.assert_allclose(c.at_nominal, A @ Z0 + OFFSET, rtol=1e-12)
    np.testing.assert_allclose(c.at_fit, A @ z + OFFSET, rtol=1e-12)
    np.testing.assert_allclose(c.jac_nominal, A, atol=1e-9)
    np.testing.assert_allclose(c.jac_fit, A, atol=1e-9)
    resid = (c.at_fit[:3] - paper[:3]) / tol[:3]
    prior = W * (z[ICOL] - Z0[ICOL])
    assert c.cost == pytest.approx(0.5 * (resid @ resid + prior @ prior), rel=1e-6)
    w_cal = A[np.ix_([0, 1, 2], ICOL)] / tol[:3, None]
    np.testing.assert_allclose(c.singular_values, np.linalg.svd(w_cal, compute_uv=False),
                               rtol=1e-9)
    np.testing.assert_allclose(c.std_ratio, calibration.std_ratio(A[:3] / tol[:3, None]),
                               rtol=1e-9)
    np.testing.assert_allclose(c.std_ratio_all, calibration.std_ratio(A / tol[:, None]),
                               rtol=1e-9)
    # leave-one-out on a linear rig: one Gauss-Newton step is the exact refit without i
    for i in range(3):
        keep = [j for j in range(3) if j != i]
        zi = Z0.copy()
        zi[ICOL] = _weighted_fit(keep, paper, tol)
        exact = (A[i] @ zi + OFFSET[i] - paper[i]) / tol[i]
        assert c.loo_error[i] == pytest.approx(exact, abs=2e-4)
        assert c.loo_prediction[i] == pytest.approx(A[i] @ zi + OFFSET[i], abs=2e-4 * tol[i])
    assert c.rig_runs > 0 and c.iterations >= 1


def test_calibration_refuses_unknown_keys_and_parameters(linear_rig) -> None:
    targets = {"s0": (1.0, 0.1)}
    with pytest.raises(ValueError, match="no target"):
        calibration.calibrate([None], np.array([450.0]), 2.0, targets, ("s9",), n_jobs=1)
    with pytest.raises(ValueError, match="mass"):
        calibration.calibrate([None], np.array([450.0]), 2.0, targets, ("s0",), ("mass",),
                              n_jobs=1)


def test_leave_one_out_pulls_to_nominal_not_to_zero() -> None:
    """One parameter, two statements of sensitivity 1 with residuals +0.2 and -0.2 at a
    fit z = 0.6 away from nominal z0 = 0.4: without row i the refit solves
    min (r_j + dz)^2 + w^2 (z + dz - z0)^2, dz = -(r_j + w^2 (z - z0)) / (1 + w^2)."""
    w, z, z0 = 0.5, np.array([0.6]), np.array([0.4])
    resid = np.array([0.2, -0.2])
    out = calibration.loo(np.array([[1.0], [1.0]]), resid, z, z0, weight=w)
    for i, j in ((0, 1), (1, 0)):
        dz = -(resid[j] + w**2 * (z[0] - z0[0])) / (1 + w**2)
        assert out[i] == pytest.approx(resid[i] + dz, rel=1e-12)
