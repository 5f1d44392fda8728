"""``python -m ams design`` on a fake design run (no OCP solve, no committed result): the
exit status is 0 when every point was solved, 1 naming each point that cannot be driven
(the report of the others is still written), 2 for a malformed file; the report lands in
``--out``, the points' cache in ``DIR/cache`` unless ``--cache`` is given."""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

import numpy as np
import pytest

from ams.design import cli
from ams.design.run import DesignRun

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def _result(failed: bool) -> DesignRun:
    values: dict = {}
    for f in dataclasses.fields(DesignRun):
        if f.name.endswith("_success"):
            values[f.name] = np.array([True, not failed])
        elif f.name.endswith("_message"):
            values[f.name] = ["ok", "torque limit" if failed else "ok"]
        elif f.name in ("unit_amplitude", "rotor_inertia", "preset_energy", "fe_length",
                        "fe_rotor_inertia"):
            values[f.name] = 1.0
        elif f.name == "sized":
            values[f.name] = False
        elif f.name == "show":
            values[f.name] = 0
        elif f.name.startswith("sizing_"):
            values[f.name] = np.zeros(0)
        elif f.name in ("angle", "load_inertia", "load_torque", "omega") or \
                f.name.endswith("_torque"):
            values[f.name] = np.linspace(0.1, 1.0, 12)
        else:
            values[f.name] = np.array([1.0, 2.0])
    values["time"] = np.linspace(0.0, 0.1, 13)
    values["weights"] = np.array([0.5, 0.5])
    return DesignRun(**values)


def _cli(argv: list[str]) -> tuple[argparse.Namespace, argparse.ArgumentParser]:
    top = argparse.ArgumentParser()
    p = cli.add_parser(top.add_subparsers())
    return top.parse_args(["design", *argv]), p


@pytest.mark.parametrize("failed, status", [(False, 0), (True, 1)])
def test_status_report_and_cache_folder(tmp_path, monkeypatch, capsys, failed, status) -> None:
    seen = {}

    def fake(machine, jobs, root, progress, fe_unit):
        seen.update(jobs=jobs, root=root, progress=progress)
        return _result(failed), {}

    monkeypatch.setattr(cli, "run_design", fake)
    out = tmp_path / "out"
    args, p = _cli([str(EXAMPLES / "press.toml"), "--out", str(out), "--quiet"])
    assert cli.run_command(args, p) == status
    assert seen == {"jobs": 1, "root": out / "cache", "progress": False}
    assert (out / "report.html").exists() or any(out.glob("*.html"))
    err = capsys.readouterr().err
    assert ("cannot be driven: point 1" in err) == failed
    args, p = _cli([str(EXAMPLES / "press.toml"), "--out", str(out), "--cache",
                    str(tmp_path / "c"), "--jobs", "1"])
    cli.run_command(args, p)
    assert seen["root"] == tmp_path / "c" and seen["progress"] is True


def test_bad_jobs_and_a_malformed_file(tmp_path, capsys) -> None:
    args, p = _cli([str(EXAMPLES / "press.toml"), "--jobs", "0", "--out", str(tmp_path / "o")])
    with pytest.raises(SystemExit) as exc:
        cli.run_command(args, p)
    assert exc.value.code == 2 and "--jobs" in capsys.readouterr().err
    bad = tmp_path / "bad.toml"
    bad.write_text("[machine]\nname = 1\n")
    args, p = _cli([str(bad), "--out", str(tmp_path / "o2")])
    assert cli.run_command(args, p) == 2
    assert "error:" in capsys.readouterr().err
