"""The sweep's guard pinned on fake solves (no OCP solve, no committed result): a
point re-solved from a neighbour is replaced only if it gets cheaper, and its gain
is counted against the point as it was before the guard round, whichever neighbour
improved it last."""

from __future__ import annotations

import numpy as np

from ams.adaptive import sweep
from ams.adaptive.points import FailedPoint, GuardCheck, SolvedPoint
from ams.ocp import OcpConfig
from ams.ocp.problem import as_dict
from ams.springs.kinds import NoSpring

THETAS = (3.0, 3.3, 3.6)


def _point(config: OcpConfig, cost: float) -> SolvedPoint:
    n = 4
    z = np.zeros(n + 1)
    return SolvedPoint(
        config=as_dict(config), time=np.arange(n + 1) * 0.01, theta=z, omega=z + cost,
        omega_lb=z, omega_ub=z + 100.0, torque=np.full(n, cost), spring_torque=z,
        design=np.zeros(2), amplitude=0.0, phase=0.0, spring_inertia=0.0, rms=cost,
        peak=cost, energy=cost, energy_mechanical=cost, energy_electrical=0.0, cost=cost,
        status="Solve_Succeeded", iterations=1, solve_time=0.0, timing={}, starts=[])


def test_guard_gain_is_against_the_point_before_the_round(tmp_path, monkeypatch) -> None:
    configs = sweep.grid(OcpConfig(rpm=600.0, revolutions=2.0, starts=1),
                         theta_init=(*THETAS, 3.9), springs=[NoSpring()])
    first = {3.0: 10.0, 3.3: 8.0, 3.6: 9.0, 3.9: 9.5}
    # cost of point i re-solved from neighbour j (by theta_init): point 1 improves from
    # both neighbours (6, then 5), point 0 from point 1 (7.5), point 2 from point 1 (7)
    # and less from point 3 (8, which must not replace the 7); point 3 does not improve
    again = {(3.0, 3.3): 7.5, (3.3, 3.0): 6.0, (3.3, 3.6): 5.0, (3.6, 3.3): 7.0,
             (3.6, 3.9): 8.0}

    def fake_chain(seed, items, setup, compile):
        return [(i, _point(c, first[c.theta_init])) for i, c, _ in items]

    def fake_guard(config, source, setup, compile):
        key = (config.theta_init, source.config["theta_init"])
        cost = again.get(key, 1e3)
        return GuardCheck(True, cost, "Solve_Succeeded", 1, 0.0), _point(config, cost)

    monkeypatch.setattr(sweep, "run_chain", fake_chain)
    monkeypatch.setattr(sweep, "guard_solve", fake_guard)
    out = sweep.run(configs, jobs=1, guard=True, guard_rounds=1, root=tmp_path, progress=False)
    t = out.table
    np.testing.assert_allclose(t.cost, [7.5, 5.0, 7.0, 9.5])
    np.testing.assert_allclose(t.guard_gain, [(10.0 - 7.5) / 10.0, (8.0 - 5.0) / 8.0,
                                              (9.0 - 7.0) / 9.0, 0.0])
    assert t.guard_source.tolist() == [1, 2, 1, -1]
    assert out.guard_solves == 6 and out.solved == 4
    # more rounds: the second re-checks only the neighbours of the points that changed
    # (0, 1 and 2: five pairs), improves nothing, and there is no third
    more = sweep.run(configs, jobs=1, guard=True, guard_rounds=3, root=tmp_path / "more",
                     progress=False)
    assert more.guard_solves == 6 + 5
    np.testing.assert_allclose(more.table.cost, [7.5, 5.0, 7.0, 9.5])
    # without the guard, the first solutions stand
    plain = sweep.run(configs, jobs=1, root=tmp_path, progress=False)
    np.testing.assert_allclose(plain.table.cost, [10.0, 8.0, 9.0, 9.5])
    assert np.all(plain.table.guard_gain == 0) and np.all(plain.table.guard_source == -1)
    assert plain.solved == 0  # from the cache


def test_a_failed_point_is_cached_as_failed(tmp_path, monkeypatch) -> None:
    configs = sweep.grid(OcpConfig(rpm=600.0, revolutions=2.0, starts=1), theta_init=THETAS,
                         springs=[NoSpring()])

    def fake_chain(seed, items, setup, compile):
        return [(i, _point(c, 1.0) if c.theta_init != 3.3 else FailedPoint(
            as_dict(c), "OcpSolveError", "Maximum_Iterations_Exceeded", "no", 0.0, 0.0))
            for i, c, _ in items]

    monkeypatch.setattr(sweep, "run_chain", fake_chain)
    first = sweep.run(configs, jobs=1, root=tmp_path, progress=False)
    again = sweep.run(configs, jobs=1, root=tmp_path, progress=False)
    assert first.solved == 3 and again.solved == 0
    for out in (first, again):
        assert out.table.success.tolist() == [True, False, True]
        assert out.table.status[1] == "Maximum_Iterations_Exceeded"
        assert out.results[1] is None and np.isnan(out.table.cost[1])
