"""What a solve reports about itself, pinned on one revolution (N = 300, no committed
result): the solve and build times are durations of the call, for IPOPT and fatrop."""

from __future__ import annotations

import dataclasses
import time

import numpy as np
import pytest

from ams import ocp
from ams.core.params import default_setup
from ams.ocp import OcpConfig, fatrop, guess, stages, transcription
from ams.ocp import solver as ocp_solver
from ams.springs.kinds import NoSpring, SineSpring

SETUP = default_setup()
ONE_TURN = OcpConfig(rpm=600.0, revolutions=1.0, starts=1, spring=NoSpring())


@pytest.mark.parametrize("name", ["ipopt", "fatrop"])
def test_times_are_durations_of_the_call(name: str) -> None:
    t0 = time.perf_counter()
    built = (fatrop.fatrop_solver_for(ONE_TURN) if name == "fatrop"
             else ocp_solver.solver_for(ONE_TURN))
    r = ocp.solve(ONE_TURN, solver=name)
    elapsed = time.perf_counter() - t0
    assert 0.0 < r.solve_time <= elapsed
    assert r.starts[0]["wall"] == pytest.approx(r.solve_time)
    # the solver may have been built (and timed) earlier in this process
    assert 0.0 < built.build_time < 600.0


def test_shared_multistart_gives_the_sequential_reports(monkeypatch) -> None:
    """n_jobs = 2 with two starts shares them between this process (the first) and a
    worker (the second); with the worker replaced by a thread of this process the
    reports are the sequential multistart's, start by start, in the starts' order
    (the solver's calls are serialised: one CasADi solver is not shared by threads)."""
    import threading
    from concurrent.futures import ThreadPoolExecutor

    import joblib.executor

    cfg = dataclasses.replace(ONE_TURN, spring=SineSpring(), starts=2, sample_time=2e-3)
    sequential = ocp.solve(cfg)
    pools: list[ThreadPoolExecutor] = []

    def threads(n: int) -> ThreadPoolExecutor:
        pools.append(ThreadPoolExecutor(n))
        return pools[-1]

    lock = threading.Lock()
    solve = ocp_solver.OcpSolver.solve

    def serialised(self, *args, **kwargs):  # noqa: ANN001, ANN002, ANN003, ANN202
        with lock:
            return solve(self, *args, **kwargs)

    monkeypatch.setattr(joblib.executor, "get_memmapping_executor", threads)
    monkeypatch.setattr(ocp_solver.OcpSolver, "solve", serialised)
    shared = ocp.solve(cfg, n_jobs=2)
    for pool in pools:
        pool.shutdown()
    assert len(pools) == 1
    assert [s["design0"] for s in shared.starts] == [s["design0"] for s in sequential.starts]
    for a, b in zip(shared.starts, sequential.starts, strict=True):
        assert a["cost"] == pytest.approx(b["cost"], rel=1e-9)
    assert shared.cost == pytest.approx(sequential.cost, rel=1e-9)


def test_solver_state_after_a_solve() -> None:
    """The CPU time counted towards the per-horizon library is that of the solves with
    the per-stage library only, and only the default build (compile=True) can
    upgrade itself; the layouts are immutable values, by default of the sine's design."""
    dconf = dataclasses.replace(ONE_TURN.drivetrain(), theta_init=0.0)
    w0 = guess.inverse_dynamics_guess(ONE_TURN, np.zeros(2))
    for mode in (False, "stage"):
        s = ocp_solver.build_solver(ONE_TURN.n, ONE_TURN.sample_time, dconf, SETUP, mode)
        assert s.upgrade is None and s.compiled == ("none" if mode is False else "stage")
        before, c0 = s.mapped_time, time.process_time()
        s.solve(ONE_TURN, w0)
        cpu = time.process_time() - c0
        if mode is False:
            assert s.mapped_time == before
        else:
            assert 0.0 < s.mapped_time - before <= cpu
    assert ocp_solver.solver_for(ONE_TURN).upgrade is not None
    for layout in (transcription.Layout(4), stages.StageLayout(4)):
        assert layout.n_p == SineSpring().n_design  # the default design: a sine's (a, b)
        assert hash(layout) == hash(dataclasses.replace(layout))
        with pytest.raises(dataclasses.FrozenInstanceError):
            layout.n = 5  # type: ignore[misc]


def test_stage_form_bounds_the_design_on_its_first_stage_only() -> None:
    """The design's bounds sit on p_0 (the gaps carry them along), s_0 = 0, and the
    stage copies p_k (k >= 1), the z_k and s_k (k >= 1) are free."""
    cfg = dataclasses.replace(ONE_TURN, spring=SineSpring(), intervals=4)
    layout, form = transcription.Layout(4), stages.StageLayout(4)
    lbw, ubw = transcription.variable_bounds(cfg, layout)
    lo, hi = form.bounds_from_layout(layout, lbw, ubw)
    np.testing.assert_array_equal(lo[form.design(0)], lbw[layout.design()])
    np.testing.assert_array_equal(hi[form.design(0)], ubw[layout.design()])
    assert np.all(np.isfinite(lbw[layout.design()][:1]))
    for k in range(1, 5):
        assert np.all(lo[form.design(k)] == -np.inf) and np.all(hi[form.design(k)] == np.inf)
    s = form.previous_torque()
    assert lo[s[0]] == hi[s[0]] == 0.0 and np.all(np.isinf(lo[s[1:]]))
    np.testing.assert_array_equal(lo[form.torque()], lbw[layout.torque()])
    np.testing.assert_array_equal(hi[form.omega()], ubw[layout.omega()])
    assert np.all(np.isinf(lo[form.next_node()]))
