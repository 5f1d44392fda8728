"""How the chapters print numbers and scorecard rows in their prose and tables (no result
is computed here): signed differences, a general number, a phase in the paper's
convention, a run's best match after k evaluations, and the scorecard's row tables."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..core.angles import wrap
from ..repro import coverage, scorecard
from .plots import table


def signed(x: float, digits: int) -> str:
    """``x`` with its sign and ``digits`` decimals, a typographic minus, and never
    ``-0.00`` (a value that rounds to zero prints as ``+0.00``); in the units of ``x``
    (N m, %, pp or rad in the chapters)."""
    text = f"{x:+.{digits}f}"
    return text.replace("-", "+", 1) if float(text) == 0 else text.replace("-", "−")


def general(x: float) -> str:
    """Three significant digits, ``∞`` for an infinite value; in the units of ``x`` (N m,
    kg m^2 or s in the chapters)."""
    return "∞" if not np.isfinite(x) else f"{x:.3g}"


def paper_phase(phi: float, order: int) -> float:
    """The phase compared with the paper, ``phi_e = -n phi`` wrapped to ``[-pi, pi)``
    (rad), for a spring of ``order`` n and our phase ``phi`` (rad)."""
    return wrap(-order * phi, 2 * np.pi)


def match_after(history: np.ndarray, k: int) -> str:
    """A run's best match after ``k`` evaluations (its last if it ran fewer), in %."""
    h = np.asarray(history)
    return f"{h[min(k, h.size) - 1]:.2f} %"


def entry_beside(entry: coverage.Entry, rows: Sequence[scorecard.Row]) -> str:
    """The paper's number beside ours for the rows of a coverage ``entry`` (units of the
    rows), or how many of them are ok when there are more than two."""
    rs = coverage.rows_of(entry, rows)
    if not rs:
        return "—"
    if len(rs) <= 2:
        return "; ".join(coverage.paper_beside_ours(r) for r in rs)
    ok = sum(r.status == "ok" for r in rs)
    return f"{ok} of {len(rs)} rows ok"


def claim(row: scorecard.Row) -> str:
    """``paper value (ours: our value)`` of one row, each with the row's unit."""
    unit = (" " + coverage.unit_text(row.unit)).rstrip()
    return f"{coverage.paper_text(row)}{unit} (ours: {scorecard.format_value(row.ours)}{unit})"


def rows_table(rows: Sequence[scorecard.Row], with_tolerance: bool = True) -> str:
    """A Markdown table of scorecard rows, one line each: what (where), the paper's number
    or the target, ours, the unit, the tolerance (unless ``with_tolerance`` is false) and
    the status (with the role of a fitted model's row)."""
    fmt, ts = scorecard.format_value, coverage.typeset
    return table(
        [(f"{ts(r.description)} ({ts(r.source)})", fmt(r.paper), fmt(r.ours), ts(r.unit))
         + ((r.tolerance,) if with_tolerance else ())
         + (f"**{r.status}**" + (f" ({r.role})" if r.role in ("calibration", "prediction")
                                  else ""),) for r in rows],
        ["what (where)", "paper", "ours", "unit"] + (["tolerance"] if with_tolerance else [])
        + ["status (role of a fitted model's row)"])


def counts_line(rows: Sequence[scorecard.Row]) -> str:
    """``N rows: a ok, b off, c missing.`` for a group of scorecard rows (counts, no
    units)."""
    n = scorecard.status_counts(list(rows))
    return f"{len(rows)} rows: {n['ok']} ok, {n['off']} off, {n['missing']} missing."
