"""The compiled NLP functions of one horizon (ams.core.stagewise, ams.core.jit): the same
numbers as the mapped per-stage functions, loaded from the disk cache on a second
build, and swapped in by a solver without changing its optimum."""

from __future__ import annotations

import dataclasses
import os
import time

import casadi as ca
import numpy as np
import pytest

from ams.core import jit, stagewise
from ams.core.params import default_setup
from ams.ocp import OcpConfig, SpeedBounds, guess, transcription
from ams.ocp import solver as ocp_solver

SETUP = default_setup()
SMALL = OcpConfig(rpm=600.0, revolutions=2.0, starts=2)


def _pieces(n: int, basis: str = "time") -> tuple:
    cfg = dataclasses.replace(SMALL, intervals=n, bounds=SpeedBounds(basis=basis))
    layout = transcription.Layout(n)
    dconf = dataclasses.replace(cfg.drivetrain(), theta_init=0.0)
    stage = transcription.stage_function(dconf, SETUP, cfg.sample_time, basis)
    return (cfg, layout, (stage, layout.stage_index(), layout.n_w, np.zeros((1, n)),
                          stage.size1_in(2)), transcription.objective(layout, cfg.sample_time))


def _values(nlp: stagewise.StagewiseNlp, w: np.ndarray, p: np.ndarray, lam_g: np.ndarray
            ) -> list[np.ndarray]:
    fg = ca.Function("fg", [nlp.nlp["x"], nlp.nlp["p"]], [nlp.nlp["f"], nlp.nlp["g"]])
    out = [*fg(w, p), *nlp.grad_f(w, p), *nlp.jac_g(w, p), nlp.hess_lag(w, p, 0.7, lam_g)]
    return [np.asarray(ca.densify(v)) for v in out]


@pytest.mark.parametrize("basis", ["time", "angle"])
def test_horizon_library_equals_mapped_functions(basis: str, tmp_path, monkeypatch) -> None:
    """f, g, the gradient, the Jacobian and the Lagrangian Hessian of the per-horizon
    C library equal those of the per-stage functions mapped by CasADi (to 1e-12
    relative: the same operations, compiled once more)."""
    monkeypatch.setenv("AMS_JIT_DIR", str(tmp_path))
    cfg, layout, args, cost = _pieces(16, basis)
    mapped = stagewise.build(*args, compile=False, objective=cost)
    whole = stagewise.build(*args, compile="horizon", objective=cost)
    assert (mapped.compiled, whole.compiled) == ("none", "horizon")
    assert whole.library.startswith(str(tmp_path))
    rng = np.random.default_rng(3)
    w = rng.normal(size=layout.n_w)
    w[:2] = (9.0, -4.0)
    w[layout.theta()] = np.linspace(0.0, 2 * np.pi * cfg.revolutions, cfg.n + 1) + 0.01
    w[layout.omega()] = rng.uniform(0.0, 1.2 * cfg.mean_speed, cfg.n + 1)
    p = np.array(transcription.nlp_parameters(dataclasses.replace(cfg, alpha=1e-3)))
    lam_g = rng.normal(size=mapped.n_g)
    for a, b in zip(_values(whole, w, p, lam_g), _values(mapped, w, p, lam_g), strict=True):
        assert a.shape == b.shape
        np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-12 * max(1.0, np.max(np.abs(b))))


def test_second_build_loads_the_cached_library(tmp_path, monkeypatch) -> None:
    """A second build of the same horizon finds its library on disk (no C source is
    generated or compiled again); another horizon N has another library; without a
    cached library ``compile=True`` falls back to the per-stage functions."""
    monkeypatch.setenv("AMS_JIT_DIR", str(tmp_path))
    _, _, args, cost = _pieces(14)
    assert stagewise.build(*args, compile=True, objective=cost).compiled == "stage"
    first = stagewise.build(*args, compile="horizon", objective=cost)
    libs = sorted(tmp_path.glob(f"{stagewise.HORIZON_LIBRARY}_*.so"))
    assert [str(x) for x in libs] == [first.library]

    def no_compile(*a, **k):
        raise AssertionError("compiled again")

    monkeypatch.setattr(jit, "_compile_source", no_compile)
    for mode in (True, "horizon"):
        again = stagewise.build(*args, compile=mode, objective=cost)
        assert again.compiled == "horizon" and again.library == first.library
    _, _, other, cost15 = _pieces(15)
    assert stagewise.build(*other, compile=True, objective=cost15).library != first.library


def test_solver_switches_to_the_horizon_library(tmp_path, monkeypatch) -> None:
    """A solver built without the horizon's library compiles it in the background once
    its solves have taken UPGRADE_AFTER s (here 0), then solves with it: the same
    optimum (cost to 1e-12 relative, same iterations)."""
    monkeypatch.setenv("AMS_JIT_DIR", str(tmp_path))
    monkeypatch.setattr(ocp_solver, "UPGRADE_AFTER", 0.0)
    cfg = dataclasses.replace(SMALL, intervals=503)  # a horizon no other test builds
    solver = ocp_solver.solver_for(cfg)
    assert solver.compiled == "stage" and solver.library.startswith(str(tmp_path))
    w0 = guess.inverse_dynamics_guess(cfg, guess.start_designs(cfg)[0])
    _, before = solver.solve(cfg, w0)
    deadline = time.time() + 120
    while solver.compiled != "horizon" and time.time() < deadline:
        if solver.pending is not None:
            solver.pending.result(timeout=120)
        _, after = solver.solve(cfg, w0)
    assert solver.compiled == "horizon" and os.path.exists(solver.library)
    assert abs(after["cost"] / before["cost"] - 1) < 1e-12
    assert after["iter_count"] == before["iter_count"]


def test_build_claims(tmp_path) -> None:
    """Only one process claims a library's background build; a stale claim is broken."""
    lib = tmp_path / "x.so"
    assert jit.claim(lib) and not jit.claim(lib)
    old = time.time() - 2 * jit.STALE_CLAIM
    os.utime(lib.with_suffix(".claim"), (old, old))
    assert jit.claim(lib)


def test_jit_dir_from_environment(tmp_path, monkeypatch) -> None:
    monkeypatch.delenv("AMS_JIT_DIR", raising=False)
    assert jit.jit_dir() == jit.JIT_DIR
    monkeypatch.setenv("AMS_JIT_DIR", str(tmp_path))
    assert jit.jit_dir() == tmp_path
    assert jit.library_path("f", "k").parent == tmp_path


def test_bad_compile_mode() -> None:
    _, _, args, cost = _pieces(4)
    with pytest.raises(ValueError, match="compile"):
        stagewise.build(*args, compile="fast", objective=cost)
