"""The opening page's coverage list and off-row reasons stay true to the book."""

from pathlib import Path

import pytest

from ams.repro import coverage
from ams.repro.scorecard import references

BOOK = Path(__file__).resolve().parents[2] / "book"


def book_text() -> str:
    return "\n".join(p.read_text() for p in BOOK.glob("*.md"))


def test_every_paper_table_and_figure_is_listed_once():
    items = [e.item for e in coverage.entries()]
    expected = [f"Table {i}" for i in range(1, 6)] + [f"Fig. {i}" for i in range(1, 17)]
    for item in expected:
        assert items.count(item) == 1, item
    beyond = sum(i.startswith("(") for i in items)
    assert coverage.scope() == {"tables": 5, "figures": 16,
                                "numbers": len(items) - 21 - beyond}


def test_linked_entries_point_at_existing_chapters_and_labels():
    text = book_text()
    for e in coverage.entries():
        if e.status in ("reproduced", "partly") and e.chapter:
            assert (BOOK / f"{e.chapter}.md").exists(), e
        if e.label:
            assert f"name: {e.label}" in text, f"{e.item}: no figure named {e.label}"
        if e.status == "not yet":
            assert coverage.where(e) == "—"


def test_every_off_reason_names_a_section_and_a_row():
    text = book_text()
    ids = {r.id for r in references()}
    for rid, (reason, label) in coverage.OFF_REASONS.items():
        assert rid in ids
        assert reason
        assert f"({label})=" in text, f"{rid}: no section label {label}"


def test_unknown_status_is_refused(monkeypatch):
    bad = (("Fig. 1", "x", "springs", "", "done", "", ""),)
    monkeypatch.setattr(coverage, "COVERAGE", bad)
    with pytest.raises(ValueError, match="status 'done'"):
        coverage.entries()


@pytest.mark.results
def test_every_off_scorecard_row_has_a_reason():
    from ams.repro.scorecard import scorecard

    off = [r.id for r in scorecard() if r.status == "off"]
    assert off, "expected some rows off the paper (Table 3 energies)"
    assert [rid for rid in off if coverage.off_reason(rid) is None] == []


class _Row:
    def __init__(self, id, status, kind="paper", role="result"):
        self.id, self.status, self.kind, self.role = id, status, kind, role


def test_an_item_with_an_off_row_is_not_reproduced(monkeypatch):
    cov = (("Fig. 1", "a", "springs", "", "reproduced", "", "a.*"),
           ("Fig. 2", "b", "springs", "", "reproduced", "", "b.x"),
           ("Fig. 3", "photo", "", "", "not applicable", ""),
           ("(beyond the paper)", "c", "convex", "", "reproduced", "", "c.*"))
    monkeypatch.setattr(coverage, "COVERAGE", cov)
    rows = [_Row("a.1", "ok"), _Row("a.2", "off"), _Row("b.x", "ok"), _Row("c.1", "ok"),
            _Row("d.1", "ok")]
    es = coverage.entries()
    assert [coverage.status(e, rows) for e in es] == [
        "partly", "reproduced", "not applicable", "reproduced"]
    # the extra is not counted among the paper's items
    assert coverage.counts(rows) == {"reproduced": 1, "partly": 1, "not yet": 0,
                                     "not applicable": 1}
    assert [e.what for e in coverage.extras()] == ["c"]
    assert coverage.unlisted(rows) == ["d.1"]
    notes = coverage.stage_notes(rows)
    assert notes["springs"] == "1 of 2\nreproduced\n1 partly"


def test_units_and_names_are_typeset():
    assert coverage.typeset("kg m^2") == "kg m²"
    assert coverage.typeset("largest rise of |phi2 - phi1| at theta_init = pi") == \
        "largest rise of |φ2 - φ1| at θ_init = π"
    assert coverage.typeset("N^2 m^2 s") == "N² m² s"


def test_every_chapter_has_a_title():
    import yaml
    toc = yaml.safe_load((BOOK / "_toc.yml").read_text())
    files = [c["file"] for part in toc["parts"] for c in part["chapters"]]
    missing = [f for f in files if f not in coverage.CHAPTER_TITLES
               and f not in ("api", "exec_stats")]
    assert missing == []


@pytest.mark.results
def test_every_scorecard_row_is_listed_and_no_item_contradicts_it():
    from ams.repro.scorecard import scorecard

    rows = scorecard()
    assert coverage.unlisted(rows) == []
    for e in coverage.entries():
        if coverage.status(e, rows) == "reproduced":
            assert all(r.status == "ok" for r in coverage.rows_of(e, rows)), e.item


def test_no_row_uses_project_internal_wording():
    import re
    for r in references():
        for text in (r.description, r.source, r.why):
            assert not re.search(r"\bissue \d", text), (r.id, text)
