"""``python -m ams sweep`` on a fake solver (no OCP solve, no committed result): counts
at their bounds, the speed flag's zero, the documented default multistart, the progress
bar and a nested output folder."""

from __future__ import annotations

import numpy as np
import pytest

from ams.__main__ import main
from ams.adaptive import sweep
from ams.adaptive.points import SolvedPoint
from ams.ocp import OcpConfig
from ams.ocp.problem import as_dict


def _point(config: OcpConfig, cost: float) -> SolvedPoint:
    z = np.zeros(5)
    return SolvedPoint(
        config=as_dict(config), time=z, theta=z, omega=z, omega_lb=z, omega_ub=z,
        torque=np.full(4, cost), spring_torque=z, design=np.zeros(2), amplitude=0.0,
        phase=0.0, spring_inertia=0.0, rms=cost, peak=cost, energy=cost,
        energy_mechanical=cost, energy_electrical=0.0, cost=cost, status="Solve_Succeeded",
        iterations=1, solve_time=0.0, timing={}, starts=[])


@pytest.fixture
def seen(monkeypatch) -> list[OcpConfig]:
    out: list[OcpConfig] = []

    def fake_chain(seed, items, setup, compile):
        out.extend(c for _, c, _ in items)
        return [(i, _point(c, 2.0)) for i, c, _ in items]

    monkeypatch.setattr(sweep, "run_chain", fake_chain)
    return out


def _argv(tmp_path, *extra: str) -> list[str]:
    return ["sweep", "--spring", "none", "--revolutions", "2", "--cache", str(tmp_path / "c"),
            "--out", str(tmp_path / "out"), *extra]


def test_counts_of_one_are_accepted_and_the_default_multistart_is_the_ocps(
        tmp_path, seen, capsys) -> None:
    assert main(_argv(tmp_path, "--starts", "1", "--jobs", "1", "--quiet")) == 0
    assert [c.starts for c in seen] == [1]
    assert main(_argv(tmp_path, "--quiet", "--recompute")) == 0
    assert seen[-1].starts == OcpConfig().starts == 5  # help: "(default 5)"


@pytest.mark.parametrize(("flag", "value"), [("--starts", "two"), ("--jobs", "1.5"),
                                              ("--rpm", "0,600"), ("--chains", "0")])
def test_a_count_that_is_not_a_whole_number_or_a_zero_speed_is_refused(
        flag, value, tmp_path, seen, capsys) -> None:
    with pytest.raises(SystemExit):
        main(_argv(tmp_path, flag, value))
    assert f"argument {flag}:" in capsys.readouterr().err and seen == []  # the flag's check


def test_the_progress_bar_shows_unless_quiet(tmp_path, seen, capsys) -> None:
    assert main(_argv(tmp_path, "--quiet")) == 0
    assert "sweep points" not in capsys.readouterr().err
    assert main(_argv(tmp_path, "--recompute")) == 0
    assert "sweep points" in capsys.readouterr().err


def test_a_nested_output_folder_is_made(tmp_path, seen, capsys) -> None:
    out = tmp_path / "a" / "b" / "c"
    argv = _argv(tmp_path, "--quiet")
    argv[argv.index("--out") + 1] = str(out)
    assert main(argv) == 0
    assert (out / "sweep.csv").is_file() and (out / "sweep.json").is_file()
