"""The stage-wise NLP of a three-stage toy problem against CasADi's own derivatives of the
same problem written on the whole vector (two methods, one problem), its argument checks,
and the C compilation of one tiny function (ams.core.jit)."""

import shutil

import casadi as ca
import numpy as np
import pytest

from ams.core import jit, stagewise

# w = (x0, x1, x2, x3, p): stage k sees (x_k, x_{k+1}, p), data d_k, parameter P
N, N_W = 3, 5
INDEX = np.array([[k, k + 1, 4] for k in range(N)])
DATA = np.array([[0.5, -1.0, 2.0]])


def _stage() -> ca.Function:
    v, d, par = ca.SX.sym("v", 3), ca.SX.sym("d", 1), ca.SX.sym("P", 1)
    cost = par[0] * v[0] ** 2 * v[2] + ca.sin(v[1]) * v[2]
    g = ca.vertcat(v[1] - v[0] * v[2] - d[0], v[0] * v[1] ** 2)
    return ca.Function("toy", [v, d, par], [cost, g])


def _whole(w, par):
    stage, f, gs = _stage(), 0, []
    for k in range(N):
        lk, gk = stage(w[INDEX[k].tolist()], DATA[:, k], par)
        f, gs = f + lk, [*gs, gk]
    return f, ca.vertcat(*gs)


def _objective(w, par):
    return 3.0 * w[4] ** 2 + par[0] * w[0] * w[3]


def _dense(x):
    return np.asarray(ca.densify(x), dtype=float)


@pytest.mark.parametrize("with_objective", [False, True])
def test_derivatives_equal_those_of_the_whole_problem(with_objective):
    objective = _objective if with_objective else None
    nlp = stagewise.build(_stage(), INDEX, N_W, DATA, 1, objective=objective)
    assert (nlp.n_w, nlp.n_g, nlp.n_par, nlp.compiled, nlp.library) == (5, 6, 1, "none", "")
    # the functions' names are the symbols a compiled horizon library is loaded by
    assert str(nlp.nlp["f"]).startswith("ams_nlp_f(") and str(nlp.nlp["g"]).startswith(
        "ams_nlp_g(")
    assert [fn.name() for fn in (nlp.grad_f, nlp.jac_g, nlp.hess_lag)] == [
        "ams_grad_f", "ams_jac_g", "ams_hess_lag"]
    w, par = ca.SX.sym("w", N_W), ca.SX.sym("P", 1)
    sigma, lam = ca.SX.sym("s"), ca.SX.sym("l", 2 * N)
    f, g = _whole(w, par)
    if with_objective:
        f = f + _objective(w, par)
    ref = ca.Function("ref", [w, par, sigma, lam],
                      [f, g, ca.gradient(f, w), ca.jacobian(g, w),
                       ca.triu(ca.hessian(sigma * f + ca.dot(lam, g), w)[0])])
    rng = np.random.default_rng(3)
    wv, pv, sv, lv = rng.normal(size=N_W), np.array([1.7]), 0.7, rng.normal(size=2 * N)
    f_ref, g_ref, grad_ref, jac_ref, hess_ref = (_dense(x) for x in ref(wv, pv, sv, lv))
    fg = ca.Function("fg", [nlp.nlp["x"], nlp.nlp["p"]], [nlp.nlp["f"], nlp.nlp["g"]])
    f_v, g_v = (_dense(x) for x in fg(wv, pv))
    f_g, grad_v = (_dense(x) for x in nlp.grad_f(wv, pv))
    zero_g, jac_v = (_dense(x) for x in nlp.jac_g(wv, pv))
    hess_v = _dense(nlp.hess_lag(wv, pv, sv, lv))
    assert f_v == pytest.approx(f_ref, abs=1e-12) and f_g == pytest.approx(f_ref, abs=1e-12)
    assert g_v == pytest.approx(g_ref, abs=1e-12)
    assert grad_v == pytest.approx(grad_ref, abs=1e-12)
    assert jac_v == pytest.approx(jac_ref, abs=1e-12) and not zero_g.any()
    assert hess_v == pytest.approx(hess_ref, abs=1e-12)


def test_a_stage_without_cost_and_a_single_variable():
    v, d, par = ca.SX.sym("v", 1), ca.SX.sym("d", 1), ca.SX.sym("P", 0)
    stage = ca.Function("lone", [v, d, par], [ca.SX(0), v[0] ** 2 - d[0]])
    nlp = stagewise.build(stage, np.array([[0]]), 1, np.array([[4.0]]), 0)
    assert _dense(nlp.grad_f(3.0, [])[1]).tolist() == [[0.0]]
    assert _dense(nlp.jac_g(3.0, [])[1]).tolist() == [[6.0]]
    assert _dense(nlp.hess_lag(3.0, [], 1.0, 2.0)).tolist() == [[4.0]]


def test_bad_arguments_are_named():
    stage = _stage()
    with pytest.raises(ValueError, match=r"n_w must be an integer in \[1, 100000000\]"):
        stagewise.build(stage, INDEX[:, :2], 10**8 + 1, DATA, 1)  # n_w is checked first
    with pytest.raises(ValueError, match=r"n_par must be an integer in \[0, 1000000\]"):
        stagewise.build(stage, INDEX, N_W, DATA, 10**6 + 1)
    with pytest.raises(ValueError, match="n_par = 61 must be the stage's parameter count 1"):
        stagewise.build(stage, INDEX, N_W, DATA, 61)
    assert stagewise.build(stage, INDEX, 100, DATA, 1).n_w == 100
    for index in (INDEX + 2, INDEX - 1, INDEX[:, :2], INDEX + 0.5, INDEX[None]):
        with pytest.raises(ValueError, match=r"index must be an \(N, 3\) array"):
            stagewise.build(stage, index, N_W, DATA, 1)


need_cc = pytest.mark.skipif(shutil.which("gcc") is None and shutil.which("cc") is None,
                             reason="no C compiler")


@need_cc
def test_a_compiled_function_and_its_reverse_derivative(tmp_path, monkeypatch):
    x = ca.SX.sym("x", 2)
    fn = ca.Function("pinned_sq", [x], [x[0] ** 2 + 3 * x[1]])
    deep = tmp_path / "a" / "b"  # made on the way
    lib = jit.function_library(fn, deep, reverse=True, key="k1")
    assert lib == jit.library_path("pinned_sq", "k1 reverse=True", deep) and lib.exists()
    assert lib.with_suffix(".c").exists() and sorted(p.suffix for p in deep.iterdir()) == [
        ".c", ".so"]  # no temporary left
    out = ca.external("pinned_sq", str(lib))
    assert float(out([2.0, 1.0])) == 7.0
    rev = ca.external("adj1_pinned_sq", str(lib))  # the reverse derivative, compiled with it
    assert _dense(rev([2.0, 1.0], 7.0, 1.0)).ravel().tolist() == [4.0, 3.0]
    assert jit.function_library(fn, deep, reverse=True, key="k1") == lib  # cached
    fns = jit.compile_library([fn], "pinned_lib", "k2", deep)
    assert float(fns[0]([1.0, 1.0])) == 4.0
    assert jit.compile_library([fn], "pinned_lib", "k2", deep)[0].name() == "pinned_sq"
    assert jit.load_library(deep / "none.so", ["pinned_sq"]) is None
    # only gcc on the path: still compiled; no compiler: the function itself
    real = shutil.which
    monkeypatch.setattr(jit.shutil, "which", lambda n: real(n) if n == "gcc" else None)
    plain = jit.function_library(fn, tmp_path / "c")  # no key: named by its source
    assert plain.name.startswith("pinned_sq_") and plain.exists()
    assert "adj1_pinned_sq" not in plain.with_suffix(".c").read_text()  # no reverse asked
    assert jit.compile_function(fn, tmp_path / "c") is not fn
    monkeypatch.setattr(jit.shutil, "which", lambda n: None)
    assert jit.compile_function(fn, tmp_path / "d") is fn
    assert jit.function_library(fn, tmp_path / "d") is None
    assert jit.compile_library([fn], "x", "k", tmp_path / "d") is None


def test_a_fresh_claim_holds_and_is_released_by_its_owner(tmp_path):
    lib = tmp_path / "sub" / "x.so"
    assert jit.claim(lib) is True
    assert jit.claim(lib) is False  # a live claim (just made) is not broken
    lib.with_suffix(".claim").unlink()
    assert jit.claim(lib) is True

