"""``python -m ams``: each command reaches its function with the parsed flags, and the
scorecard command's exit code and output follow its flags; the scorecard is replaced by
two hand-made rows, so no committed result is read. Also :func:`ams.lazy_exports`."""

import json
import sys
import types

import pytest

import ams
import ams.results
from ams import __main__ as cli
from ams.repro import reference as ref
from ams.repro import scorecard as sc

ROWS = [sc.Row("a.x", "a number", 1.0, 2.5, "N m", "Table 9", "rel 1 %", "off", "paper",
               "result"),
        sc.Row("a.solve_seconds", "a timing", 3.0, 0.2, "s", "Sec. 9", "le", "ok", "target",
               "result")]


@pytest.fixture(autouse=True)
def calls(monkeypatch):
    """Every call of the scorecard and of the reference functions, in order."""
    seen: list[tuple] = []

    def scorecard(recompute=False):
        seen.append(("scorecard", recompute))
        return ROWS

    monkeypatch.setattr(sc, "scorecard", scorecard)
    monkeypatch.setattr(ref, "write_reference", lambda rows: seen.append(("write", rows)))
    monkeypatch.setattr(ref, "load_reference", lambda: seen.append(("load",)) or {"a.x": 2.5})
    return seen


def test_scorecard_prints_the_table_and_exits_0(calls, capsys):
    assert cli.main(["scorecard"]) == 0
    out = capsys.readouterr()
    assert out.out == sc.format_table(ROWS) + "\n"
    assert calls == [("scorecard", False)]


def test_scorecard_json_and_recompute(calls, capsys):
    assert cli.main(["scorecard", "--json", "--recompute"]) == 0
    out = capsys.readouterr().out
    assert json.loads(out) == sc.as_dicts(ROWS)
    assert out == json.dumps(sc.as_dicts(ROWS), indent=1) + "\n"  # one space per level
    assert calls == [("scorecard", True)]


def test_update_reference_writes_the_rows(calls, capsys):
    assert cli.main(["scorecard", "--update-reference"]) == 0
    assert calls == [("scorecard", False), ("write", ROWS)]
    assert f"wrote {ref.REFERENCE}" in capsys.readouterr().err


def test_check_reference_exits_0_when_equal_and_1_when_a_number_moved(calls, monkeypatch,
                                                                      capsys):
    assert cli.main(["scorecard", "--check-reference"]) == 0
    out = capsys.readouterr()
    assert f"all rows match {ref.REFERENCE.name}" in out.err
    assert out.out == sc.format_table(ROWS) + "\n"
    monkeypatch.setattr(ref, "load_reference", lambda: {"a.x": 2.0})
    assert cli.main(["scorecard", "--check-reference", "--json"]) == 1
    out = capsys.readouterr()
    assert "a.x: ours = 2.5, reference = 2.0" in out.err
    assert out.out == ""  # a failed check prints no table


def test_reproduce_passes_its_modules_and_flags(calls, monkeypatch):
    seen = []
    monkeypatch.setattr(cli, "reproduce", lambda mods, everything, prune: seen.append(
        (mods, everything, prune)))
    assert cli.main(["reproduce"]) == 0
    assert cli.main(["reproduce", "rig.ilc", "fourier", "--all", "--prune"]) == 0
    assert seen == [([], False, False), (["rig.ilc", "fourier"], True, True)]
    assert calls == []  # no scorecard


def test_reproduce_of_an_unknown_module_exits_2_naming_it(monkeypatch, capsys):
    def refuse(mods, everything, prune):
        raise ValueError(f"no chapter module {mods[0]!r}")

    monkeypatch.setattr(cli, "reproduce", refuse)
    with pytest.raises(SystemExit) as exc:
        cli.main(["reproduce", "nowhere"])
    assert exc.value.code == 2
    assert "no chapter module 'nowhere'" in capsys.readouterr().err


def test_sweep_and_design_go_to_their_commands(calls, monkeypatch, tmp_path):
    """``design`` hands the chapter's FE-designed unit to the design command (a stand-in
    module here: the real one imports the FE chapter)."""
    seen = []
    unit = types.ModuleType("ams.results.component_design")
    unit.fe_unit = lambda amplitude: (amplitude, 1.0)
    monkeypatch.setitem(sys.modules, unit.__name__, unit)
    monkeypatch.setattr(ams.results, "component_design", unit, raising=False)
    monkeypatch.setattr(cli.sweep_cli, "run_command",
                        lambda args, parser: seen.append(("sweep", args.command)) or 5)
    monkeypatch.setattr(cli.design_cli, "run_command",
                        lambda args, parser, fe_unit: seen.append(("design", fe_unit)) or 6)
    assert cli.main(["sweep", "--cache", str(tmp_path)]) == 5
    machine = tmp_path / "m.toml"
    machine.write_text("")
    assert cli.main(["design", str(machine)]) == 6
    assert seen == [("sweep", "sweep"), ("design", unit.fe_unit)]
    assert calls == []


def test_a_command_is_required(capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main([])
    assert exc.value.code == 2
    assert "required" in capsys.readouterr().err


def test_lazy_exports_import_on_first_use_and_list_their_names():
    getattr_, dir_ = ams.lazy_exports("ams.core", {"wrap": "angles", "nothing": "angles"})
    from ams.core import angles

    assert getattr_("wrap") is angles.wrap
    with pytest.raises(AttributeError, match="'ams.core' has no attribute 'absent'"):
        getattr_("absent")
    names = dir_()
    assert {"wrap", "nothing", "__name__"} <= set(names) and names == sorted(names)
    assert len(names) == len(set(names))
    assert ams.default_setup is ams.core.params.default_setup
