"""A sweep point's record on a fake solver, its fingerprint, the grid's ring rule and
one-point chains, and the table's comparison and text summary (no OCP solve, no
committed result)."""

from __future__ import annotations

import dataclasses
import hashlib
import time

import numpy as np
import pytest

from ams import ocp
from ams.adaptive import grid, points, sweep
from ams.adaptive.table import SweepTable
from ams.core.params import default_setup
from ams.ocp import OcpConfig
from ams.ocp.problem import as_dict
from ams.springs.kinds import NoSpring

SETUP = default_setup()
ONE = OcpConfig(rpm=600.0, revolutions=2.0, starts=1)  # a single start design


def _result(config: OcpConfig, cost: float, starts: list) -> ocp.OcpResult:
    z = np.zeros(5)
    return ocp.OcpResult(
        config=as_dict(config), time=z, theta=z, omega=z + cost, omega_lb=z, omega_ub=z,
        torque=np.full(4, cost), spring_torque=z, design=np.array([3.0, 0.1]), amplitude=3.0,
        phase=0.1, spring_inertia=0.0, rms=cost, peak=cost, energy=cost,
        energy_mechanical=cost, energy_electrical=0.0, cost=cost, status="Solve_Succeeded",
        iterations=7, solve_time=0.0, timing={}, starts=starts)


@pytest.fixture
def jobs(monkeypatch) -> list[int]:
    """A fake ``ocp.solve`` that records its n_jobs; a warm start reports one start from
    the warm design (here: the single start design itself)."""
    seen: list[int] = []
    design = points.start_designs(ONE)[0]

    def fake(config, setup=None, n_jobs=None, warm_start=None, compile=True):
        seen.append(n_jobs)
        time.sleep(0.01)
        return _result(config, 2.0, [{"design0": design, "iterations": 3}])

    monkeypatch.setattr(ocp, "solve", fake)
    return seen


def test_a_point_solves_its_ocp_in_one_process_and_times_itself(jobs) -> None:
    t0 = time.perf_counter()
    cold = points.solve_point(ONE, None, SETUP, False)
    wall = time.perf_counter() - t0
    assert jobs == [1]  # inside a sweep task the multistart runs serially
    assert 0.01 <= cold.wall <= wall and 0.0 <= cold.cpu


def test_with_one_start_design_a_warm_start_counts_as_warm(jobs) -> None:
    # the warm solve's single start is the multistart's single design: counted as warm
    assert len(points.start_designs(ONE)) == 1
    cold = points.solve_point(ONE, None, SETUP, False)
    warm = points.solve_point(ONE, cold, SETUP, False)
    assert warm.warm_from == cold.config and not warm.cold_retry


def test_fingerprint_is_the_first_20_hex_digits_of_the_solutions_sha256() -> None:
    r = _result(ONE, 2.0, [])
    h = hashlib.sha256()
    for a in (r.design, r.torque, r.omega):
        h.update(np.ascontiguousarray(a, dtype=float).tobytes())
    assert points.fingerprint(r) == h.hexdigest()[:20]
    assert points.fingerprint(r) != points.fingerprint(_result(ONE, 2.5, []))


def test_guard_inputs_name_both_solutions(tmp_path) -> None:
    store = points.PointStore(SETUP, tmp_path)
    src, base = _result(ONE, 2.0, []), _result(ONE, 3.0, [])
    without = store.guard_inputs(ONE, src, None)
    assert without["base"] is None and without["source"] == points.fingerprint(src)
    assert store.guard_inputs(ONE, src, base)["base"] == points.fingerprint(base)


def test_a_chain_of_one_point_is_a_task() -> None:
    configs = sweep.grid(ONE, theta_init=[3.3], springs=[NoSpring()])
    assert grid.chain_tasks(configs, [False], [True], 4) == [(None, [0])]


def test_angles_close_a_ring_only_when_the_wrap_gap_is_at_most_one_and_a_half_steps() -> None:
    # 1-rad steps: from 5 rad the wrap is 1.28 rad (a ring), from 4 rad 2.28 rad (an arc)
    ring = sweep.neighbours(sweep.grid(ONE, theta_init=[0.0, 1.0, 2.0, 3.0, 4.0, 5.0]))
    assert ring[0] == [1, 5] and ring[5] == [0, 4]
    arc = sweep.neighbours(sweep.grid(ONE, theta_init=[0.0, 1.0, 2.0, 3.0, 4.0]))
    assert arc[0] == [1] and arc[4] == [3]


def _table(n: int = 2) -> SweepTable:
    rows = []
    for k in range(n):
        rows.append({"rpm": 600.0, "theta_init": 3.3 + k, "spring": "none",
                     "fixed_design": False, "intervals": 40, "torque_limit": 20.0,
                     "status": "Solve_Succeeded", "success": True, "message": "",
                     "rms": 1.5, "peak": 2.0, "energy": 3.0, "energy_mechanical": 3.0,
                     "energy_electrical": 0.0, "cost": 4, "amplitude": 0.0, "phase": 0.0,
                     "design": [0.0, 0.0], "iterations": 5, "wall": 0.25, "cpu": 0.25,
                     "warm_source": -1, "cached": False, "guard_source": -1,
                     "guard_gain": 0.0})
    return SweepTable.from_rows(rows)


def test_an_integer_column_compares_as_numbers_with_a_float_one() -> None:
    t = _table()
    assert t.cost.dtype.kind == "i"
    close = dataclasses.replace(t, cost=t.cost * (1 + 1e-12))
    assert t.solution_equal(close, rtol=1e-9) and not t.solution_equal(close)


def test_the_text_summary_lines_up_under_its_header() -> None:
    t = _table(3)
    t = dataclasses.replace(t, rms=np.array([1.5, np.nan, 12.25]))
    lines = t.format().splitlines()
    head, rule, body = lines[0], lines[1], lines[2:-1]
    assert len(rule) == len(head) and len(body) == 3
    assert all(len(line) == len(head) for line in body)
    rms_end = head.index("RMS") + 3  # right-aligned under its header
    assert body[0][rms_end - 5:rms_end] == "1.500" and body[1][rms_end - 1] == "-"
