"""The sweep engine on small problems (2 revolutions at 600 RPM, one horizon N):
warm and cold starts reach the same optimum, a re-run solves nothing, failed points
stay in the table, the Dask backend gives the same table, the guard never worsens a
point. Every cache lives in a temporary folder."""

from __future__ import annotations

import csv
import dataclasses
import json
import math

import numpy as np
import pytest

from ams import ocp
from ams.__main__ import main
from ams.adaptive import grid as sweep_grid
from ams.adaptive import sweep
from ams.adaptive.points import SolvedPoint
from ams.ocp import OcpConfig
from ams.springs.kinds import AdaptiveSpring, NoSpring, SineSpring

SMALL = OcpConfig(rpm=600.0, revolutions=2.0, starts=2)
THETAS = (3.0, 3.3, 3.6)


@pytest.fixture(scope="module")
def root(tmp_path_factory):
    return tmp_path_factory.mktemp("sweep_cache")


@pytest.fixture(scope="module")
def warm(root) -> sweep.Sweep:
    """A theta_init sweep without and with a sine spring, one chain per spring."""
    configs = sweep.grid(SMALL, theta_init=THETAS, springs=[NoSpring(), SineSpring()])
    return sweep.run(configs, jobs=1, root=root, progress=False)


def test_grid_and_chains() -> None:
    configs = sweep.grid(SMALL, rpm=[500, 600], theta_init=[1.0, 2.0],
                         springs=[NoSpring(), SineSpring()])
    assert len(configs) == 8
    assert [c.rpm for c in configs[:4]] == [500, 600, 600, 500]  # a serpentine
    assert [c.theta_init for c in configs[:4]] == [1.0, 1.0, 2.0, 2.0]
    assert [c.spring.name for c in configs] == ["none"] * 4 + ["sine"] * 4
    assert all(c.revolutions == 2.0 for c in configs)
    # cut where the spring kind or a fixed design changes, then into `count` chains
    assert sweep.split_chains(configs, 1) == [[0, 1, 2, 3], [4, 5, 6, 7]]
    assert sweep.split_chains(configs, 3) == [[0, 1], [2], [3], [4, 5], [6], [7]]
    fixed = [configs[4], dataclasses.replace(configs[5], design=(10.0, 0.0)), configs[6]]
    assert sweep.split_chains(fixed, 1) == [[0], [1], [2]]
    assert sweep.split_chains(configs[:2], 5) == [[0], [1]]
    # the sine chains (2 starts a point) are dispatched before the no-spring ones
    tasks = sweep_grid.chain_tasks(configs, [False] * 8, [True] * 8, 2)
    assert tasks == [(None, [4, 5]), (None, [6, 7]), (None, [0, 1]), (None, [2, 3])]


def test_neighbours() -> None:
    """Grid neighbours: one step in rpm or theta_init, a closed ring of angles."""
    configs = sweep.grid(SMALL, rpm=[400, 500, 600], theta_init=[1.0, 2.0])
    near = sweep.neighbours(configs)  # rows (1.0: 400 500 600), (2.0: 600 500 400)
    assert near[0] == [1, 5] and near[1] == [0, 2, 4] and near[3] == [2, 4]
    ring = sweep.grid(SMALL, theta_init=np.arange(8) * np.pi / 4)
    assert sweep.neighbours(ring)[0] == [1, 7] and sweep.neighbours(ring)[7] == [0, 6]
    arc = sweep.grid(SMALL, theta_init=THETAS)  # an arc, not a ring
    assert sweep.neighbours(arc) == [[1], [0, 2], [1]]
    mixed = sweep.grid(SMALL, theta_init=THETAS[:2], springs=[NoSpring(), SineSpring()])
    assert sweep.neighbours(mixed) == [[1], [0], [3], [2]]
    # every point of a grid is a neighbour of the one before it (warm-start chains)
    assert all(i - 1 in near[i] for i in range(1, len(configs)))


def test_bad_arguments_raise(root) -> None:
    with pytest.raises(ValueError, match="rpm"):
        sweep.grid(SMALL, rpm=[])
    with pytest.raises(ValueError, match="configs"):
        sweep.run([], root=root)
    with pytest.raises(ValueError, match="jobs"):
        sweep.run([SMALL], jobs=0, root=root)
    with pytest.raises(ValueError, match="chains"):
        sweep.run([SMALL], chains=1.5, root=root)


def test_warm_and_cold_starts_reach_the_same_optimum(warm, root) -> None:
    """Warm along the chain (each point from the previous one) and all cold
    (a multistart per point): the same cost within 1e-6, fewer iterations warm."""
    t = warm.table
    assert list(t.warm_source) == [-1, 0, 1, -1, 3, 4]
    assert t.success.all() and warm.solved == 6
    cold = sweep.run(warm.configs, jobs=1, chains=len(warm.configs), recompute=True,
                     root=root / "cold", progress=False)
    assert list(cold.table.warm_source) == [-1] * 6 and cold.solved == 6
    np.testing.assert_allclose(t.cost, cold.table.cost, rtol=1e-6)
    np.testing.assert_allclose(t.rms, cold.table.rms, rtol=1e-4)
    sine = t.spring == "sine"
    assert t.iterations[sine][1:].sum() < cold.table.iterations[sine][1:].sum()
    # the table's figures are those of the per-point results
    for k, r in enumerate(warm.results):
        assert r.rms == t.rms[k] and r.energy == t.energy[k]
        assert np.array_equal(r.design, t.design[k])
    assert np.all(t.amplitude[~sine] == 0) and np.all(t.amplitude[sine] > 1)


def test_second_run_does_no_solve(warm, root, monkeypatch) -> None:
    def no_solve(*args, **kwargs):
        raise AssertionError("a cached point was solved again")

    monkeypatch.setattr(ocp, "solve", no_solve)
    again = sweep.run(warm.configs, jobs=1, root=root, progress=False)
    assert again.solved == 0 and again.table.cached.all()
    assert again.table.solution_equal(warm.table)
    assert np.array_equal(again.table.wall, warm.table.wall)  # read back, not re-timed
    # a grid that adds one point solves only that one, warm from its neighbour
    monkeypatch.undo()
    more = sweep.grid(SMALL, theta_init=[*THETAS, 3.9], springs=[SineSpring()])
    grown = sweep.run(more, jobs=1, root=root, progress=False)
    assert grown.solved == 1 and list(grown.table.cached) == [True, True, True, False]
    assert grown.table.warm_source[3] == 2


def test_failed_points_stay_in_the_table(tmp_path) -> None:
    """A torque limit found infeasible before solving, and one IPOPT fails on: both
    rows keep their status and NaN figures; the other points are solved, the point
    after a failure warm-started from the last solved one."""
    none = dataclasses.replace(SMALL, spring=NoSpring())
    configs = [dataclasses.replace(none, theta_init=3.0),
               dataclasses.replace(none, theta_init=3.3, torque_limit=0.5),
               dataclasses.replace(none, theta_init=3.3, torque_limit=8.0),
               dataclasses.replace(none, theta_init=3.6)]
    root = tmp_path / "cache"
    result = sweep.run(configs, jobs=1, root=root, progress=False)
    t = result.table
    assert list(t.success) == [True, False, False, True]
    assert t.status[1] == "torque_limit" and "torque_limit" in t.message[1]
    assert t.status[2] not in ("", "Solve_Succeeded") and "IPOPT" in t.message[2]
    assert np.isnan(t.rms[1:3]).all() and np.isnan(t.energy[1:3]).all()
    assert result.results[1] is None and result.results[2] is None
    assert t.warm_source[3] == 0
    # written with gaps, never zeros
    rows = list(csv.DictReader(t.to_csv(tmp_path / "s.csv").open()))
    assert rows[1]["rms"] == "" and rows[1]["status"] == "torque_limit"
    assert json.loads(t.to_json(tmp_path / "s.json").read_text())[2]["rms"] is None
    # failures are cached too: a re-run solves nothing, unless told to recompute
    assert sweep.run(configs, jobs=1, root=root, progress=False).solved == 0
    again = sweep.run(configs, jobs=1, root=root, recompute=True, progress=False)
    assert again.solved == 4 and not again.table.cached.any()
    assert again.table.solution_equal(t)


def test_table_writers(warm, tmp_path) -> None:
    t = warm.table
    rows = list(csv.DictReader(t.to_csv(tmp_path / "t.csv").open()))
    assert len(rows) == len(t)
    assert float(rows[4]["rms"]) == t.rms[4] and float(rows[4]["design_1"]) == t.design[4, 1]
    assert rows[0]["spring"] == "none" and rows[0]["fixed_design"] == "False"
    data = json.loads(t.to_json(tmp_path / "t.json").read_text())
    assert data[4]["design"] == list(t.design[4]) and data[4]["iterations"] == t.iterations[4]
    assert str(len(t) - 1) in t.format().splitlines()[-2]
    sine = t.subset(t.spring == "sine")
    assert len(sine) == 3 and np.array_equal(sine.rms, t.rms[3:])
    assert np.array_equal(sine.design, t.design[3:])


def test_guard_never_worsens_a_point(warm, root) -> None:
    """After the guard no neighbour's solution, as a warm start, beats a point by more
    than 0.1 %; and no point got worse."""
    guarded = sweep.run(warm.configs, jobs=1, guard=True, root=root, progress=False)
    assert guarded.solved == 0 and guarded.guard_solves >= 8
    assert np.all(guarded.table.cost <= warm.table.cost)
    assert np.all(guarded.table.guard_gain >= 0)
    for i, config in enumerate(guarded.configs):
        for j in (i - 1, i + 1):
            if 0 <= j < len(guarded.configs) and sweep.compatible(config, guarded.configs[j]):
                r = ocp.solve(config, warm_start=guarded.results[j])
                assert r.cost >= guarded.table.cost[i] * (1 - 1e-3)
    # the guard's re-solves are cached
    assert sweep.run(warm.configs, jobs=1, guard=True, root=root,
                     progress=False).guard_solves == 0


def test_fixed_design_and_adaptive_points(root) -> None:
    """A fixed design is kept as given (also when warm-started from a neighbour with
    another design); two-unit springs report their Eq. 4 resultant."""
    fixed = [dataclasses.replace(SMALL, theta_init=t, design=(a, -0.05))
             for t, a in zip(THETAS, (15.0, 14.0, 13.0), strict=True)]
    r = sweep.run(fixed, jobs=1, root=root, progress=False)
    assert r.table.fixed_design.all() and list(r.table.warm_source) == [-1, 0, 1]
    np.testing.assert_allclose(r.table.design, [[15.0, -0.05], [14.0, -0.05], [13.0, -0.05]])
    adaptive = sweep.grid(dataclasses.replace(SMALL, spring=AdaptiveSpring()),
                          theta_init=THETAS[:2])
    a = sweep.run(adaptive, jobs=1, root=root, progress=False)
    assert a.table.success.all() and np.all(a.table.amplitude <= 20.0 + 1e-9)
    assert isinstance(a.results[0], ocp.OcpResult) and not isinstance(a.results[0], SolvedPoint)


def test_dask_cluster_gives_the_same_table(warm, tmp_path) -> None:
    """The same call under joblib's Dask backend on a LocalCluster of 2 worker
    processes (solving afresh, in its own cache) gives the local table exactly."""
    distributed = pytest.importorskip("dask.distributed")
    import joblib

    with (distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                   dashboard_address=None) as cluster,
          distributed.Client(cluster), joblib.parallel_config(backend="dask")):
        remote = sweep.run(warm.configs, jobs=2, chains=1, root=tmp_path, progress=False)
    assert remote.solved == len(warm.configs)
    assert remote.table.solution_equal(warm.table)


def test_cli(tmp_path, capsys) -> None:
    out = tmp_path / "out"
    argv = ["sweep", "--theta-init", "3.0,3.3", "--spring", "none", "--revolutions", "2",
            "--starts", "2", "--out", str(out), "--cache", str(tmp_path / "c"), "--quiet"]
    assert main(argv) == 0
    printed = capsys.readouterr().out
    assert "Solve_Succeeded" in printed and "3.300" in printed
    rows = json.loads((out / "sweep.json").read_text())
    assert [r["theta_init"] for r in rows] == [3.0, 3.3]
    assert len(list(csv.DictReader((out / "sweep.csv").open()))) == 2


@pytest.mark.parametrize("argv, flag", [
    (["--rpm", "600:300:25"], "--rpm"),
    (["--rpm", "abc"], "--rpm"),
    (["--rpm", "-5"], "--rpm"),
    (["--theta-init", "0:1:0"], "--theta-init"),
    (["--theta-init", "nan"], "--theta-init"),
    (["--spring", "coil"], "--spring"),
    (["--spring", "sine", "--unit-amplitude", "5"], "--unit-amplitude"),
    (["--jobs", "0"], "--jobs"),
])
def test_cli_bad_flags_name_the_flag(argv, flag, capsys) -> None:
    with pytest.raises(SystemExit) as info:
        main(["sweep", *argv])
    assert info.value.code == 2
    assert flag in capsys.readouterr().err


def test_cli_ranges() -> None:
    from ams.adaptive.cli import parse_values

    assert parse_values("300:600:25", "step") == [300.0 + 25 * k for k in range(13)]
    assert parse_values("400,600", "step") == [400.0, 600.0]
    theta = parse_values("0:2pi:4", "count")
    np.testing.assert_allclose(theta, [0, math.pi / 2, math.pi, 3 * math.pi / 2])
    assert parse_values("3.3", "count") == [3.3]


def test_a_parallel_multistart_leaves_joblib_usable() -> None:
    """A multistart in worker processes, then joblib in the same process (as a design
    run or `make reproduce` does): the second must not fail on the first's executor."""
    from joblib import Parallel, delayed

    cfg = OcpConfig(rpm=600.0, revolutions=2.0, starts=2)
    r = ocp.solve(cfg, n_jobs=2, compile=False)
    assert np.isfinite(r.cost)
    assert Parallel(n_jobs=2)(delayed(abs)(-i) for i in range(3)) == [0, 1, 2]
