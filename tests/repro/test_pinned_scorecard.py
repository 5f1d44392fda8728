"""The scorecard's rules on hand-made rows: a row's status at its tolerance's edge, the
tolerance text, the table, the split by role, the reference comparison of missing values,
and the coverage list's counts (a small list in place of the paper's)."""

import dataclasses

import pytest

from ams.repro import coverage
from ams.repro import reference as ref
from ams.repro import scorecard as sc


def _ref(tol_kind, value, tol, role="result", kind="paper"):
    return sc.Reference("a.x", "d", value, "N m", "Table 9", tol_kind, tol, "why", kind, role)


def test_status_at_the_edge_of_each_tolerance():
    assert sc.status(_ref("abs", 1.0, 0.5), 1.5) == "ok"
    assert sc.status(_ref("abs", 1.0, 0.5), 0.5) == "ok"
    assert sc.status(_ref("abs", 1.0, 0.5), 1.625) == "off"
    assert sc.status(_ref("pp", 10.0, 0.5), 9.5) == "ok"
    assert sc.status(_ref("rel", 4.0, 0.25), 5.0) == "ok"  # |dev| = tol |value| exactly
    assert sc.status(_ref("rel", -4.0, 0.25), -3.0) == "ok"
    assert sc.status(_ref("rel", 4.0, 0.25), 5.25) == "off"
    assert sc.status(_ref("le", 2.0, 0.5), 2.5) == "ok"
    assert sc.status(_ref("le", 2.0, 0.5), 2.625) == "off"
    assert sc.status(_ref("ge", 2.0, 0.5), 1.5) == "ok"
    assert sc.status(_ref("ge", 2.0, 0.5), 1.375) == "off"
    assert sc.status(_ref("abs", 1.0, 0.5), None) == "missing"
    assert sc.status(_ref("abs", 1.0, 0.5), float("nan")) == "missing"


def test_tolerance_text():
    assert sc.tolerance_text(_ref("rel", 4.0, 0.05)) == "±5 %"
    assert sc.tolerance_text(_ref("abs", 4.0, 0.5)) == "±0.5 N m"
    assert sc.tolerance_text(_ref("pp", 4.0, 2.0)) == "±2 pp"
    assert sc.tolerance_text(_ref("le", 4.0, 0.0)) == "≤ 4"
    assert sc.tolerance_text(_ref("ge", 4.0, 0.0)) == "≥ 4"


def test_a_reference_is_frozen_and_checked():
    r = _ref("abs", 1.0, 0.5)
    with pytest.raises(dataclasses.FrozenInstanceError):
        r.value = 2.0  # type: ignore[misc]
    with pytest.raises(ValueError, match="tol_kind"):
        _ref("near", 1.0, 0.5)


def test_reference_files_missing_and_malformed(tmp_path):
    assert sc.load_references(tmp_path / "none.toml", "paper") == []
    good = ('[a.x]\ndescription = "d"\nvalue = 1.0\nunit = "N m"\nsource = "s"\n'
            'tol_kind = "abs"\ntol = 0.5\nwhy = "w"\n')
    path = tmp_path / "p.toml"
    path.write_text(good)
    (row,) = sc.load_references(path, "target")
    assert (row.id, row.value, row.kind, row.role) == ("a.x", 1.0, "target", "result")
    path.write_text(good.replace('"abs"', '"near"'))
    with pytest.raises(ValueError, match="row a.x has tol_kind 'near'"):
        sc.load_references(path, "paper")
    path.write_text(good + 'role = "guess"\n')
    with pytest.raises(ValueError, match="row a.x has role 'guess'"):
        sc.load_references(path, "paper")
    path.write_text(good + 'role = "input"\n')
    assert sc.load_references(path, "paper")[0].role == "input"


def _row(rid, ours, status="ok", kind="paper", role="result"):
    return sc.Row(rid, "d", 1.0, ours, "N m", "s", "±1 N m", status, kind, role)


def test_the_scorecard_reads_the_cache_without_recomputing(monkeypatch):
    seen = []
    monkeypatch.setattr(sc, "our_values", lambda recompute: seen.append(recompute) or {})
    monkeypatch.setattr(sc, "references", lambda: [_ref("abs", 1.0, 0.5)])
    (row,) = sc.scorecard()
    assert seen == [False] and row.ours is None and row.status == "missing"
    sc.scorecard(recompute=True)
    assert seen == [False, True]


def test_table_and_split():
    rows = [_row("a.x", 1.25), _row("b.y", None, "missing", "target"),
            _row("c.z", 2.0, "off", "paper", "input")]
    assert sc.format_table(rows).splitlines() == [
        "id   paper  ours  unit  tolerance  status ",
        "---  -----  ----  ----  ---------  -------",
        "a.x  1      1.25  N m   ±1 N m     ok     ",
        "b.y  1      —     N m   ±1 N m     missing",
        "c.z  1      2     N m   ±1 N m     off    ",
        "",
        "1 ok, 1 off, 1 missing"]
    split = sc.split_rows(rows)
    assert [r.id for r in split["inputs"]] == ["c.z"]
    assert [r.id for r in split["paper"]] == ["a.x"]
    assert [r.id for r in split["target"]] == ["b.y"]
    assert sc.status_counts(rows) == {"ok": 1, "off": 1, "missing": 1}


def test_missing_values_in_the_reference_comparison():
    assert ref.differences([_row("a.x", None)], {"a.x": None}) == []
    assert ref.differences([_row("a.x", None)], {"a.x": 1.0}) == [
        "a.x: ours = None, reference = 1.0"]
    assert ref.differences([_row("a.x", 1.0)], {"a.x": None}) == [
        "a.x: ours = 1.0, reference = None"]
    assert ref.differences([_row("a.x", 3.0)], {"a.x": 2.5}) == [
        "a.x: ours = 3.0, reference = 2.5"]
    assert ref.differences([_row("a.x", 3.0)], {}) == [
        "a.x: new row, ours = 3.0 (not in the reference)"]
    assert ref.reference_values([_row("a.x", 3.0), _row("a.seconds", 2.0)]) == {"a.x": 3.0}


def test_coverage_counts_on_a_small_list(monkeypatch):
    cov = (("Table 1", "a", "springs", "", "reproduced", "", "a.*"),
           ("Fig. 2", "b", "fourier", "", "reproduced", "", "b.x"),
           ("Fig. 3", "c", "fem", "", "reproduced", "", "c.x"),
           ("Sec. 4", "d", "springs", "", "not yet", ""),
           ("(beyond the paper)", "e", "springs", "", "reproduced", "", "e.*"))
    monkeypatch.setattr(coverage, "COVERAGE", cov)
    with pytest.raises(dataclasses.FrozenInstanceError):
        coverage.entries()[0].status = "partly"  # type: ignore[misc]
    rows = [_row("a.1", 1.0), _row("b.x", 1.0, "off"), _row("c.x", 1.0)]
    assert [coverage.status(e, rows) for e in coverage.entries()] == [
        "reproduced", "partly", "reproduced", "not yet", "reproduced"]
    assert coverage.scope() == {"tables": 1, "figures": 2, "numbers": 1}
    notes = coverage.stage_notes(rows)
    assert notes["springs"] == "1 of 3\nreproduced\n1 partly"
    assert notes["fem"] == "1 of 1\nreproduced\n0 partly"
