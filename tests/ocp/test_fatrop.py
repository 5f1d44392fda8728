"""The fatrop solver of the co-design OCP: its stage form is the transcription's
problem (same rows and cost at corresponding points), both solvers reach the same
optimum from the same start, and a failed fatrop solve is a failed solve (or falls
back to IPOPT), never its last iterate."""

from __future__ import annotations

import dataclasses

import casadi as ca
import numpy as np
import pytest

from ams import ocp
from ams.core import stagewise
from ams.core.params import default_setup
from ams.ocp import OcpConfig, OcpSolveError, fatrop, guess, stages, transcription
from ams.ocp import bounds as ocp_bounds
from ams.ocp import solver as ocp_solver

SETUP = default_setup()
SMALL = OcpConfig(rpm=600.0, revolutions=1.0, starts=2)


def _rows_and_cost(config: OcpConfig, w: np.ndarray) -> tuple[np.ndarray, np.ndarray,
                                                                float, float]:
    """(transcription rows at w, stage-form rows at its image, the two costs)."""
    basis = config.bounds.basis
    dconf = dataclasses.replace(config.drivetrain(), theta_init=0.0)
    layout = transcription.Layout(config.n, dconf.spring.n_design)
    form = stages.StageLayout(config.n, dconf.spring.n_design)
    par = transcription.nlp_parameters(config)
    out = []
    for stage, index, n_w, cost, x in (
            (transcription.stage_function(dconf, SETUP, config.sample_time, basis),
             layout.stage_index(), layout.n_w,
             transcription.objective(layout, config.sample_time), w),
            (stages.stage_form_function(dconf, SETUP, config.sample_time, basis),
             form.stage_index(), form.n_w, stages.objective(form, config.sample_time),
             form.from_layout(layout, w))):
        nlp = stagewise.build(stage, index, n_w, np.zeros((1, config.n)), len(par),
                              objective=cost).nlp
        f, g = ca.Function("fg", [nlp["x"], nlp["p"]], [nlp["f"], nlp["g"]])(x, par)
        out.append((np.asarray(g).ravel(), float(f)))
    (g_t, f_t), (g_s, f_s) = out
    return g_t, g_s, f_t, f_s


@pytest.mark.parametrize("basis", ["time", "angle"])
def test_stage_form_is_the_transcriptions_problem(basis: str) -> None:
    """At the image of any transcription point the stage form's gap rows vanish, its
    other rows are the transcription's rows and its cost is the transcription's cost;
    the layouts map back and forth exactly."""
    config = OcpConfig(rpm=600.0, revolutions=0.5, intervals=40,
                       bounds=ocp.SpeedBounds(basis=basis))
    rng = np.random.default_rng(3)
    w = guess.inverse_dynamics_guess(config, np.array([4.0, -1.0]), SETUP)
    w = w + 0.05 * rng.standard_normal(w.size)  # off the dynamics: rows are not zero
    g_t, g_s, f_t, f_s = _rows_and_cost(config, w)
    form = stages.StageLayout(config.n, 2)
    rows = g_s.reshape(config.n, -1)
    np.testing.assert_allclose(rows[:, :form.n_x], 0.0, atol=1e-12)
    np.testing.assert_allclose(rows[:, form.n_x:].ravel(), g_t, rtol=1e-12, atol=1e-9)
    assert abs(g_t).max() > 1.0
    assert f_s == pytest.approx(f_t, rel=1e-13)
    layout = transcription.Layout(config.n, 2)
    np.testing.assert_array_equal(form.to_layout(layout, form.from_layout(layout, w)), w)


def _same_optimum(config: OcpConfig, design0: np.ndarray) -> tuple[np.ndarray, dict]:
    """Both solvers from one start: same cost and design (1e-6 relative), fatrop's
    solution within the bounds; returns fatrop's (w, stats)."""
    w0 = guess.inverse_dynamics_guess(config, design0, SETUP)
    w_i, s_i = ocp_solver.solver_for(config).solve(config, w0)
    w_f, s_f = fatrop.fatrop_solver_for(config).solve(config, w0)
    assert s_f["cost"] == pytest.approx(s_i["cost"], rel=1e-6)
    np.testing.assert_allclose(w_f[:2], w_i[:2], rtol=1e-6)
    layout = transcription.Layout(config.n, 2)
    lbw, ubw = transcription.variable_bounds(config, layout)
    assert np.all(w_f >= lbw) and np.all(w_f <= ubw)
    return w_f, s_f


@pytest.mark.parametrize("basis", ["time", "angle"])
def test_same_optimum_small(basis: str) -> None:
    config = dataclasses.replace(SMALL, bounds=ocp.SpeedBounds(basis=basis))
    for d0 in guess.start_designs(config):
        _same_optimum(config, d0)


@pytest.mark.results
def test_same_optimum_paper_size() -> None:
    """The paper's problem (600 RPM, N = 2100; Table 3's spring case), read from the
    cache: from each of the multistart's starts fatrop reaches IPOPT's cost and design
    from the same start (1e-6 relative), so both multistarts have the same best."""
    from ams.results import fixed_spring
    from ams.results.fixed_spring import solvers

    ipopt, fat = fixed_spring.table3()[1], solvers.table3_fatrop()
    assert fat.config == ipopt.config
    assert len(fat.starts) == len(ipopt.starts) == len(guess.start_designs(OcpConfig()))
    for s_i, s_f in zip(ipopt.starts, fat.starts, strict=True):
        assert s_f["design0"] == s_i["design0"]
        assert s_f["success"] and s_i["success"] and s_f["solver"] == "fatrop"
        assert s_f["cost"] == pytest.approx(s_i["cost"], rel=1e-6)
        np.testing.assert_allclose(s_f["design"], s_i["design"], rtol=1e-6)
    assert fat.cost == pytest.approx(ipopt.cost, rel=1e-6)
    np.testing.assert_allclose(fat.design, ipopt.design, rtol=1e-6)
    scale = np.abs(ipopt.torque).max()
    np.testing.assert_allclose(fat.torque, ipopt.torque, rtol=0, atol=1e-4 * scale)


def test_fixed_design_stays_fixed() -> None:
    """A design fixed by its bounds (on p_0 only) stays fixed along the stages."""
    config = dataclasses.replace(SMALL, design=(5.0, 1.0))
    w_f, _ = _same_optimum(config, np.array([5.0, 1.0]))
    np.testing.assert_array_equal(w_f[:2], [5.0, 1.0])


def test_failed_fatrop_solve_raises_and_falls_back(monkeypatch) -> None:
    config = SMALL
    w0 = guess.inverse_dynamics_guess(config, guess.start_designs(config)[0], SETUP)
    with pytest.raises(OcpSolveError, match="fatrop failed") as err:
        fatrop.fatrop_solver_for(config).solve(config, w0, max_iter=3)
    assert "fatrop" in err.value.status
    reference = ocp.solve(config)

    def fail(self, config, guess, max_iter=None):  # noqa: ANN001, ANN202
        raise OcpSolveError("fatrop return status 1", "planted", solver="fatrop")

    monkeypatch.setattr(fatrop.FatropSolver, "solve", fail)
    with pytest.raises(OcpSolveError, match="all 2 starts failed"):
        ocp.solve(config, solver="fatrop")
    assert ocp.solve_starts(config, solver="fatrop") == [None, None]
    fallback = ocp.solve(config, solver="fatrop+ipopt")
    assert fallback.cost == reference.cost
    np.testing.assert_array_equal(fallback.design, reference.design)
    assert [s["solver"] for s in fallback.starts] == ["ipopt", "ipopt"]
    assert all(s["fatrop_status"] == "fatrop return status 1" for s in fallback.starts)
    assert "solver" not in reference.starts[0]  # the reference's reports are unchanged
    with pytest.raises(ValueError, match="solver"):
        ocp.solve(config, solver="hpipm")


def test_multistart_with_fatrop_finds_the_ipopt_best() -> None:
    config = SMALL
    ref, fat = ocp.solve(config), ocp.solve(config, solver="fatrop")
    assert fat.cost == pytest.approx(ref.cost, rel=1e-6)
    np.testing.assert_allclose(fat.design, ref.design, rtol=1e-6)
    assert all(s["success"] and s["solver"] == "fatrop" for s in fat.starts)
    assert ocp_bounds.design_bounds(config)[0].size == fat.design.size
