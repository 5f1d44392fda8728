"""How the chapters print numbers and scorecard rows (``ams.figures.text``), on
hand-known values."""

from __future__ import annotations

import numpy as np
import pytest

from ams.figures import text
from ams.repro import coverage, scorecard


def _row(rid: str, paper: float, ours: float | None, status: str = "ok", unit: str = "N m",
         tolerance: str = "± 1 N m", role: str = "") -> scorecard.Row:
    return scorecard.Row(rid, f"row {rid} of theta_init", paper, ours, unit, "Sec. 1",
                         tolerance, status, "paper", role)


def test_signed_general_phase_and_match() -> None:
    assert text.signed(1.234, 2) == "+1.23"
    assert text.signed(-1.234, 1) == "−1.2"
    assert text.signed(-0.004, 2) == "+0.00"  # never a negative zero
    assert text.signed(0.0, 3) == "+0.000"
    assert text.general(np.inf) == "∞" and text.general(-np.inf) == "∞"
    assert text.general(12345.0) == "1.23e+04" and text.general(0.5) == "0.5"
    assert text.paper_phase(0.1, 2) == pytest.approx(-0.2)
    assert text.paper_phase(-2.0, 2) == pytest.approx(4.0 - 2 * np.pi)
    assert text.paper_phase(-0.25, 4) == pytest.approx(1.0)
    assert text.match_after(np.array([90.0, 91.5, 95.25]), 2) == "91.50 %"
    assert text.match_after(np.array([90.0, 91.5, 95.25]), 10) == "95.25 %"


def test_claims_tables_and_counts_of_rows() -> None:
    a = _row("a.x", 10.0, 10.25)
    b = _row("a.y", 95.0, 94.0, "off", "%", "≥ 95")
    c = _row("a.z", 2.0, None, "missing", "-", role="prediction")
    assert text.claim(a) == "10 N m (ours: 10.25 N m)"
    assert text.claim(b) == "≥ 95 % (ours: 94 %)"  # a one-sided row shows its bound
    assert text.counts_line([a, b, c]) == "3 rows: 1 ok, 1 off, 1 missing."
    lines = text.rows_table([a, b, c]).splitlines()
    assert len(lines) == 5 and lines[0].count("|") == 7  # header, rule, three rows
    assert "row a.x of θ_init (Sec. 1) | 10 | 10.25 | N m | ± 1 N m | **ok** |" in lines[2]
    assert lines[4].endswith("| **missing** (prediction) |")
    short = text.rows_table([a], with_tolerance=False).splitlines()
    assert short[0].count("|") == 6 and "± 1 N m" not in short[2]
    entry = coverage.Entry("Table 9", "two rows", "springs", "", "reproduced", "", "a.*")
    assert text.entry_beside(entry, [a, b]) == "10 / 10.25 N m; ≥ 95 / 94 %"
    assert text.entry_beside(entry, [a, b, c]) == "1 of 3 rows ok"
    assert text.entry_beside(coverage.Entry("Fig. 1", "none", "springs", "", "reproduced",
                                            "", "q.*"), [a]) == "—"
