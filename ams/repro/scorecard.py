"""The scorecard: every number the paper reports, beside ours.

Rows are defined in ``data/paper_values.toml`` (the paper's numbers, used only for
comparison) and ``data/verification_targets.toml`` (targets that are not from the
paper, such as the FE solver's accuracy). Our values come from the modules of the
package :mod:`ams.results`: each defines ``scorecard_values(recompute=False)``
returning ``{row_id: value}`` from cached results, and ``reproduce()``. A row that
no module fills is ``missing``; nothing is ever filled in by hand.
"""

from __future__ import annotations

import importlib
import math
import pkgutil
import tomllib
from dataclasses import asdict, dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any

from ..core.checks import check_choice, check_number
from ..core.params import DATA

PAPER_VALUES = DATA / "paper_values.toml"
VERIFICATION_TARGETS = DATA / "verification_targets.toml"
TOL_KINDS = ("abs", "rel", "pp", "le", "ge")
ROLES = ("result", "input", "calibration", "prediction")


@dataclass(frozen=True)
class Reference:
    """One reported (or required) number: value in ``unit``, with its tolerance."""

    id: str
    description: str
    value: float
    unit: str
    source: str
    tol_kind: str
    tol: float
    why: str
    kind: str  # "paper" or "target"
    role: str = "result"  # "result", "input" (a setting the model reads), or for a fitted
    # model: "calibration" (a number it was fitted to) or "prediction" (one it was not)

    def __post_init__(self) -> None:
        check_number(f"{self.id}: value", self.value, positive=False)
        check_number(f"{self.id}: tol", self.tol, allow_zero=True)
        for name, options in (("tol_kind", TOL_KINDS), ("kind", ("paper", "target")),
                              ("role", ROLES)):
            check_choice(f"{self.id}: {name}", getattr(self, name), options)


@dataclass(frozen=True)
class Row:
    """A scorecard row: the reference, our value (None if missing) and the status."""

    id: str
    description: str
    paper: float
    ours: float | None
    unit: str
    source: str
    tolerance: str
    status: str  # "ok" | "off" | "missing"
    kind: str
    role: str


def _flatten(table: dict[str, Any], prefix: str = "") -> dict[str, dict[str, Any]]:
    out: dict[str, dict[str, Any]] = {}
    for key, value in table.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict) and "value" in value:
            out[name] = value
        elif isinstance(value, dict):
            out.update(_flatten(value, name + "."))
        else:
            raise ValueError(f"{name}: expected a table with a 'value', got {value!r}")
    return out


def load_references(path: Path, kind: str) -> list[Reference]:
    """Read the rows of a reference TOML file; ``ValueError`` for a malformed row."""
    if not path.exists():
        return []
    with open(path, "rb") as fh:
        raw = tomllib.load(fh)
    refs = []
    for rid, row in _flatten(raw).items():
        missing = {"description", "value", "unit", "source", "tol_kind", "tol", "why"} - row.keys()
        if missing:
            raise ValueError(f"{path.name}: row {rid} lacks {sorted(missing)}")
        if row["tol_kind"] not in TOL_KINDS:
            raise ValueError(f"{path.name}: row {rid} has tol_kind {row['tol_kind']!r}")
        if row.get("role", "result") not in ROLES:
            raise ValueError(f"{path.name}: row {rid} has role {row['role']!r}")
        refs.append(Reference(
            id=rid, description=row["description"], value=float(row["value"]),
            unit=row["unit"], source=row["source"], tol_kind=row["tol_kind"],
            tol=float(row["tol"]), why=row["why"], kind=kind,
            role=row.get("role", "result"),
        ))
    return refs


def _mtime(path: Path) -> float:
    return path.stat().st_mtime if path.exists() else -1.0


@lru_cache(maxsize=4)
def _references(paper_mtime: float, target_mtime: float) -> tuple[Reference, ...]:
    refs = load_references(PAPER_VALUES, "paper") + load_references(VERIFICATION_TARGETS, "target")
    ids = [r.id for r in refs]
    dupes = {i for i in ids if ids.count(i) > 1}
    if dupes:
        raise ValueError(f"duplicate scorecard ids: {sorted(dupes)}")
    return tuple(refs)


def references() -> list[Reference]:
    """All rows: the paper's values, then the verification targets (the files are
    parsed once, and again only when they change)."""
    return list(_references(_mtime(PAPER_VALUES), _mtime(VERIFICATION_TARGETS)))


def paper_value(row_id: str) -> float:
    """The paper's (or the target's) value of one row, for a chapter's comparison."""
    for ref in references():
        if ref.id == row_id:
            return ref.value
    raise KeyError(f"no scorecard row {row_id!r}")


def status(ref: Reference, ours: float | None) -> str:
    """``ok`` if ours is within the row's tolerance, ``off`` if not, ``missing`` if None."""
    if ours is None or not math.isfinite(ours):
        return "missing"
    dev = ours - ref.value
    ok = {
        "abs": abs(dev) <= ref.tol,
        "pp": abs(dev) <= ref.tol,
        "rel": abs(dev) <= ref.tol * abs(ref.value),
        "le": ours <= ref.value + ref.tol,
        "ge": ours >= ref.value - ref.tol,
    }[ref.tol_kind]
    return "ok" if ok else "off"


def tolerance_text(ref: Reference) -> str:
    """Human-readable tolerance, e.g. ``±5 %`` or ``<= 0.5``."""
    if ref.tol_kind == "rel":
        return f"±{100 * ref.tol:g} %"
    if ref.tol_kind in ("abs", "pp"):
        unit = " pp" if ref.tol_kind == "pp" else f" {ref.unit}"
        return f"±{ref.tol:g}{unit}"
    return f"{'≤' if ref.tol_kind == 'le' else '≥'} {ref.value:g}"


def result_modules() -> list[str]:
    """Names of the chapter modules under :mod:`ams.results`, sub-packages included: those
    that define ``scorecard_values`` (each also defines ``reproduce``). The package is
    found by name at run time, as a registry: the chapters import the scorecard, never the
    other way round."""
    results = importlib.import_module("ams.results")
    names = []
    for info in pkgutil.walk_packages(results.__path__, prefix=f"{results.__name__}."):
        if hasattr(importlib.import_module(info.name), "scorecard_values"):
            names.append(info.name)
    return sorted(names)


def our_values(recompute: bool = False) -> dict[str, float]:
    """Collect ``{row_id: value}`` from every results module (reading the cache)."""
    values: dict[str, float] = {}
    for name in result_modules():
        mod = importlib.import_module(name)
        for rid, value in mod.scorecard_values(recompute=recompute).items():
            if rid in values:
                raise ValueError(f"row {rid} is filled by two modules")
            values[rid] = float(value)
    return values


def scorecard(recompute: bool = False) -> list[Row]:
    """The scorecard rows, paper (or target) vs ours, with their status."""
    ours = our_values(recompute=recompute)
    refs = references()
    unknown = set(ours) - {r.id for r in refs}
    if unknown:
        raise ValueError(f"results modules fill rows that no reference defines: {sorted(unknown)}")
    rows = []
    for ref in refs:
        value = ours.get(ref.id)
        rows.append(Row(
            id=ref.id, description=ref.description, paper=ref.value, ours=value,
            unit=ref.unit, source=ref.source, tolerance=tolerance_text(ref),
            status=status(ref, value), kind=ref.kind, role=ref.role,
        ))
    return rows


def as_dicts(rows: list[Row]) -> list[dict[str, Any]]:
    """Rows as plain dicts (for ``--json``)."""
    return [asdict(r) for r in rows]


def _fmt(x: float | None) -> str:
    if x is None:
        return "—"
    return f"{x:.4g}"


def format_table(rows: list[Row]) -> str:
    """A plain-text table of the rows, with a summary line."""
    header = ("id", "paper", "ours", "unit", "tolerance", "status")
    body = [(r.id, _fmt(r.paper), _fmt(r.ours), r.unit, r.tolerance, r.status) for r in rows]
    widths = [max(len(str(x)) for x in col) for col in zip(header, *body, strict=True)]
    lines = ["  ".join(str(x).ljust(w) for x, w in zip(line, widths, strict=True))
             for line in [header, *body]]
    lines.insert(1, "  ".join("-" * w for w in widths))
    counts = {s: sum(r.status == s for r in rows) for s in ("ok", "off", "missing")}
    lines.append(f"\n{counts['ok']} ok, {counts['off']} off, {counts['missing']} missing")
    return "\n".join(lines)


def format_value(x: float | None) -> str:
    """A value as the scorecard prints it (4 significant digits, ``—`` if missing)."""
    return _fmt(x)


def status_counts(rows: list[Row]) -> dict[str, int]:
    """Number of rows per status (``ok``, ``off``, ``missing``)."""
    return {s: sum(r.status == s for r in rows) for s in ("ok", "off", "missing")}


def split_rows(rows: list[Row]) -> dict[str, list[Row]]:
    """Rows by role and kind: ``inputs`` (settings the model reads), ``paper`` (the
    paper's results) and ``target`` (our own verification targets)."""
    return {"inputs": [r for r in rows if r.role == "input"],
            "paper": [r for r in rows if r.role != "input" and r.kind == "paper"],
            "target": [r for r in rows if r.role != "input" and r.kind == "target"]}
