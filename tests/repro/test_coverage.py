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
    bad = (("Fig. 1", "x", "springs", "", "done", ""),)
    monkeypatch.setattr(coverage, "COVERAGE", bad)
    with pytest.raises(ValueError, match="status 'done'"):
        coverage.entries()


@pytest.mark.results
def test_every_off_scorecard_row_has_a_reason():
    from ams.repro.scorecard import scorecard

    off = [r.id for r in scorecard() if r.status == "off"]
    assert off, "expected some rows off the paper (Table 3 energies)"
    assert [rid for rid in off if coverage.off_reason(rid) is None] == []
