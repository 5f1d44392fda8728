"""The sweep's guard pinned on fake solves (no OCP solve, no committed result): a
point re-solved from a neighbour is replaced only if it gets cheaper, and its gain
is counted against the point as it was before the guard round, whichever neighbour
improved it last."""

from __future__ import annotations

import argparse
import csv
import dataclasses
import json
import math

import numpy as np
import pytest

from ams.__main__ import main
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
        assert out.table.iterations[1] == 0 and out.table.warm_source[1] == -1
    # the writers: NaN as an empty CSV cell and as JSON null, design columns by index
    t = first.table
    rows = list(csv.DictReader(t.to_csv(tmp_path / "t.csv").open()))
    header = (tmp_path / "t.csv").read_text().splitlines()[0].split(",")
    assert header[header.index("phase") + 1:header.index("phase") + 3] == ["design_0", "design_1"]
    assert [r["cost"] for r in rows] == ["1.0", "", "1.0"]
    assert [r["design_1"] for r in rows] == ["0.0", "", "0.0"] and "design" not in rows[0]
    data = json.loads(t.to_json(tmp_path / "t.json").read_text())
    assert data[1]["cost"] is None and data[1]["design"] == [] and data[0]["design"] == [0, 0]
    assert data[0]["rms"] == 1.0 and data[2]["theta_init"] == 3.6
    # solution_equal: the same solutions, whatever the run's timing; not another cost
    assert t.solution_equal(again.table)
    other = dataclasses.replace(t, cost=t.cost * (1 + 1e-12))
    assert not t.solution_equal(other) and t.solution_equal(other, rtol=1e-9)
    assert not t.solution_equal(t.subset(t.success))


def test_cli_builds_the_grid_it_is_asked_for(tmp_path, monkeypatch, capsys) -> None:
    seen = []

    def fake_chain(seed, items, setup, compile):
        seen.extend(c for _, c, _ in items)
        return [(i, _point(c, 2.0)) for i, c, _ in items]

    monkeypatch.setattr(sweep, "run_chain", fake_chain)
    out = tmp_path / "out"
    argv = ["sweep", "--rpm", "300,600", "--theta-init", "3.0:3.4:2", "--spring", "none,adaptive",
            "--unit-amplitude", "4", "--revolutions", "2", "--starts", "3", "--torque-limit",
            "15", "--out", str(out), "--cache", str(tmp_path / "c"), "--quiet"]
    assert main(argv) == 0
    assert len(seen) == 8
    assert sorted({(c.rpm, c.theta_init) for c in seen}) == [
        (300.0, 3.0), (300.0, 3.2), (600.0, 3.0), (600.0, 3.2)]
    assert all(c.revolutions == 2.0 and c.starts == 3 and c.torque_limit == 15.0 for c in seen)
    assert sorted(c.spring.name for c in seen) == ["adaptive"] * 4 + ["none"] * 4
    assert {c.spring.unit_amplitude for c in seen if c.spring.name == "adaptive"} == {4.0}
    printed = capsys.readouterr().out
    assert "8 points (8 solved, 0 from the cache, 0 failed)" in printed
    assert len(json.loads((out / "sweep.json").read_text())) == 8
    assert main(argv) == 0 and "8 points (0 solved, 8 from the cache" in capsys.readouterr().out
    (tmp_path / "file").write_text("")
    for bad in (["--out", str(tmp_path / "file")], ["--revolutions", "0"], ["--starts", "0"]):
        with pytest.raises(SystemExit):
            main(["sweep", "--spring", "none", "--cache", str(tmp_path / "c"), *bad])
        assert bad[0] in capsys.readouterr().err


def test_cli_values_at_their_bounds() -> None:
    from ams.adaptive.cli import parse_values

    assert parse_values("pi", "count") == [math.pi]
    assert parse_values("-pi/2", "count") == [-math.pi / 2]
    assert parse_values("+2pi", "count") == [2 * math.pi]
    assert parse_values("600:600:50", "step") == [600.0]  # a == b: one value
    from ams.adaptive.cli import positive

    assert positive()("0.5") == 0.5  # any number > 0, not only those >= 1
    with pytest.raises(argparse.ArgumentTypeError):
        parse_values("600:700:0", "step")


@pytest.mark.parametrize(("flag", "value"), [("--rpm", "0"), ("--revolutions", "0"),
                                              ("--torque-limit", "-1")])
def test_cli_refuses_zero_and_negative(flag, value, capsys) -> None:
    with pytest.raises(SystemExit):
        main(["sweep", flag, value])
    assert flag in capsys.readouterr().err


def test_solution_equal_compares_every_column(tmp_path, monkeypatch) -> None:
    configs = sweep.grid(OcpConfig(rpm=600.0, revolutions=2.0, starts=1), theta_init=THETAS,
                         springs=[NoSpring()])
    monkeypatch.setattr(sweep, "run_chain", lambda seed, items, setup, compile: [
        (i, _point(c, 1.0)) for i, c, _ in items])
    t = sweep.run(configs, jobs=1, root=tmp_path, progress=False).table
    other = dataclasses.replace(t, status=np.array(["Solved_To_Acceptable_Level"] * 3))
    assert t.solution_equal(t) and not t.solution_equal(other)
    timing = dataclasses.replace(t, wall=t.wall + 1.0)
    assert t.solution_equal(timing)  # the run's timing is not part of the solution
