"""The committed reference of the scorecard: every ``ours`` value as last accepted.

``data/scorecard_reference.json`` holds ``{row_id: value}`` (``null`` for a missing row)
for every scorecard row except wall-clock timings (rows whose id ends in ``seconds``, such
as ``fem.nonlinear_solve_seconds`` and ``design.seconds``: they vary from machine to
machine). A test compares the computed scorecard with it,
so a change of any number fails until the reference is rewritten, visibly, in the same
commit: ``python -m ams scorecard --update-reference``.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable, Mapping
from pathlib import Path

from ..core.params import DATA
from .scorecard import Row

REFERENCE = DATA / "scorecard_reference.json"
#: Relative tolerance of the comparison: only the last bits of a double may differ.
REL_TOL = 1e-12


def is_timing(row_id: str) -> bool:
    """True for a wall-clock timing row: its id ends in ``seconds`` (``..._seconds`` or a
    last part ``seconds``, as ``design.seconds``)."""
    return row_id.endswith("seconds")


def reference_values(rows: Iterable[Row]) -> dict[str, float | None]:
    """``{row_id: ours}`` of the rows that the reference holds (timings left out)."""
    return {r.id: r.ours for r in rows if not is_timing(r.id)}


def write_reference(rows: Iterable[Row], path: Path = REFERENCE) -> None:
    """Write the reference file from computed scorecard rows."""
    body = {"note": "scorecard 'ours' values, rewritten by "
                    "`python -m ams scorecard --update-reference`; timing rows excluded",
            "rows": dict(sorted(reference_values(rows).items()))}
    Path(path).write_text(json.dumps(body, indent=1) + "\n")


def load_reference(path: Path = REFERENCE) -> dict[str, float | None]:
    """The committed ``{row_id: value}``; ``ValueError`` if the file is malformed."""
    body = json.loads(Path(path).read_text())
    rows = body.get("rows") if isinstance(body, dict) else None
    if not isinstance(rows, dict) or not all(
            v is None or isinstance(v, int | float) for v in rows.values()):
        raise ValueError(f"{path}: expected {{'rows': {{id: number or null}}}}")
    return rows


def differences(rows: Iterable[Row], reference: Mapping[str, float | None]) -> list[str]:
    """One line per row whose value differs from the reference (beyond :data:`REL_TOL`),
    and per row that one side has and the other lacks; timing rows are skipped on both
    sides (an older reference may still hold one)."""
    ours = reference_values(rows)
    out = []
    for rid in sorted(set(ours) | {rid for rid in reference if not is_timing(rid)}):
        if rid not in reference:
            out.append(f"{rid}: new row, ours = {ours[rid]!r} (not in the reference)")
        elif rid not in ours:
            out.append(f"{rid}: in the reference ({reference[rid]!r}) but no longer a row")
        else:
            a, b = ours[rid], reference[rid]
            same = (a is None and b is None) or (
                a is not None and b is not None
                and (a == b or math.isclose(a, b, rel_tol=REL_TOL, abs_tol=0.0)))
            if not same:
                out.append(f"{rid}: ours = {a!r}, reference = {b!r}")
    return out
