"""The summary table of a sweep of operating points (one row per point), with CSV
and JSON writers.

Columns (SI units, angles in rad): the inputs ``rpm``, ``theta_init``, ``spring``
(kind name), ``fixed_design``, ``intervals`` (N), ``torque_limit`` (N m); the
outcome ``status`` (IPOPT's return status, or the error of a failed point),
``success`` and ``message``; the Table 3 figures of merit ``rms``, ``peak`` (N m),
``energy``, ``energy_mechanical``, ``energy_electrical`` (Eq. 9, J), ``cost``
(Eq. 8a); the resultant ``amplitude`` (N m) and ``phase`` (rad) of the main order
(Eq. 4 for two units); the design vector ``design`` (one row per point, NaN-padded
to the longest); the solver effort ``iterations`` (all IPOPT iterations of the
point: every start of a multistart), ``wall`` and ``cpu`` (s, the point's solve
time, wall-clock and CPU of its process, when it was computed); ``warm_source``
(index of the point whose solution started this one; -1: cold multistart, -2: a
point outside this grid); ``cached`` (read from the cache in this run);
``guard_source`` (index of the neighbour whose solution, used as a warm start, gave
the kept result; -1: the chain's own) and ``guard_gain`` (its relative cost
improvement; NaN where it rescued a failed point). The solver columns describe the
kept solution (after a guard pass, the guard's re-solve). A failed point keeps its
row with NaN figures of merit (a gap in any plot, never a zero).
"""

from __future__ import annotations

import csv
import dataclasses
import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

#: Column names in table order (``design`` is written as design_0, design_1, ...).
COLUMNS = (
    "rpm", "theta_init", "spring", "fixed_design", "intervals", "torque_limit", "status",
    "success", "message", "rms", "peak", "energy", "energy_mechanical", "energy_electrical",
    "cost", "amplitude", "phase", "design", "iterations", "wall", "cpu", "warm_source", "cached",
    "guard_source", "guard_gain",
)
#: Columns that describe how and when a point was computed, not its solution.
RUN_COLUMNS = ("wall", "cpu", "cached")


@dataclass(frozen=True)
class SweepTable:
    """One row per operating point; every field is a column array of the same length
    (``design`` is 2-D, points x design entries)."""

    rpm: np.ndarray
    theta_init: np.ndarray
    spring: np.ndarray
    fixed_design: np.ndarray
    intervals: np.ndarray
    torque_limit: np.ndarray
    status: np.ndarray
    success: np.ndarray
    message: np.ndarray
    rms: np.ndarray
    peak: np.ndarray
    energy: np.ndarray
    energy_mechanical: np.ndarray
    energy_electrical: np.ndarray
    cost: np.ndarray
    amplitude: np.ndarray
    phase: np.ndarray
    design: np.ndarray
    iterations: np.ndarray
    wall: np.ndarray
    cpu: np.ndarray
    warm_source: np.ndarray
    cached: np.ndarray
    guard_source: np.ndarray
    guard_gain: np.ndarray

    @classmethod
    def from_rows(cls, rows: list[dict]) -> SweepTable:
        """Build the table from one dict per point (keys: :data:`.COLUMNS`)."""
        width = max((len(r["design"]) for r in rows), default=0)
        design = np.full((len(rows), width), np.nan)
        for k, r in enumerate(rows):
            design[k, :len(r["design"])] = r["design"]
        cols = {}
        for f in dataclasses.fields(cls):
            if f.name == "design":
                cols[f.name] = design
                continue
            values = [r[f.name] for r in rows]
            kind = type(values[0]) if values else float
            dtype = {bool: bool, int: int, str: object}.get(kind, float)
            cols[f.name] = np.array(values, dtype=dtype)
        return cls(**cols)

    def __len__(self) -> int:
        return len(self.rpm)

    def subset(self, mask: np.ndarray) -> SweepTable:
        """The rows selected by a boolean mask or an index array (e.g. the rows of one
        spring kind); indices in ``warm_source`` and ``guard_source`` still refer to the
        full table."""
        return SweepTable(**{f.name: getattr(self, f.name)[mask]
                             for f in dataclasses.fields(self)})

    def rows(self) -> list[dict]:
        """One JSON-able dict per point (NaN as None)."""
        out = []
        for k in range(len(self)):
            row = {}
            for name in COLUMNS:
                value = getattr(self, name)[k]
                if name == "design":
                    value = [_plain(v) for v in value if not math.isnan(v)]
                row[name] = _plain(value)
            out.append(row)
        return out

    def to_json(self, path: str | Path) -> Path:
        """Write the rows as a JSON list; returns the path."""
        path = Path(path)
        path.write_text(json.dumps(self.rows(), indent=1) + "\n")
        return path

    def to_csv(self, path: str | Path) -> Path:
        """Write the table as CSV (empty cells for NaN; design as design_0, ...)."""
        path = Path(path)
        width = self.design.shape[1]
        header = [c for c in COLUMNS if c != "design"]
        header[header.index("phase") + 1:header.index("phase") + 1] = [
            f"design_{j}" for j in range(width)]
        with path.open("w", newline="") as fh:
            writer = csv.writer(fh)
            writer.writerow(header)
            for k in range(len(self)):
                cells = []
                for name in header:
                    if name.startswith("design_"):
                        value = self.design[k, int(name.split("_")[1])]
                    else:
                        value = getattr(self, name)[k]
                    value = _plain(value)
                    cells.append("" if value is None else value)
                writer.writerow(cells)
        return path

    def solution_equal(self, other: SweepTable, rtol: float = 0.0) -> bool:
        """True if both tables hold the same points and solutions (every column except
        :data:`.RUN_COLUMNS`), numbers equal within ``rtol`` (NaN equals NaN)."""
        if len(self) != len(other):
            return False
        for name in COLUMNS:
            if name in RUN_COLUMNS:
                continue
            a, b = getattr(self, name), getattr(other, name)
            if a.dtype.kind == "f" or b.dtype.kind == "f":
                if a.shape != b.shape or not np.allclose(a, b, rtol=rtol, atol=0.0,
                                                         equal_nan=True):
                    return False
            elif not np.array_equal(a, b):
                return False
        return True

    def format(self) -> str:
        """A plain-text summary (one line per point)."""
        head = (f"{'#':>3} {'rpm':>7} {'theta0':>7} {'spring':>9} {'fix':>3} {'status':>22}"
                f" {'RMS':>7} {'peak':>7} {'E':>8} {'A':>7} {'phase':>7} {'it':>5}"
                f" {'wall':>6} {'warm':>4}")
        lines = [head, "-" * len(head)]
        for k in range(len(self)):
            status = str(self.status[k])[:22]
            lines.append(
                f"{k:>3} {self.rpm[k]:>7.1f} {self.theta_init[k]:>7.3f} {self.spring[k]:>9}"
                f" {'y' if self.fixed_design[k] else 'n':>3} {status:>22}"
                f" {_num(self.rms[k], 3)} {_num(self.peak[k], 3)} {_num(self.energy[k], 2, 8)}"
                f" {_num(self.amplitude[k], 3)} {_num(self.phase[k], 3)}"
                f" {self.iterations[k]:>5} {self.wall[k]:>6.2f} {self.warm_source[k]:>4}")
        units = "RMS, peak, A in N m; E (Eq. 9) in J; theta0, phase in rad; wall in s"
        return "\n".join([*lines, units])


def _num(value: float, digits: int, width: int = 7) -> str:
    return f"{'-':>{width}}" if math.isnan(value) else f"{value:>{width}.{digits}f}"


def _plain(value: object) -> object:
    """A JSON-able Python scalar (NaN -> None)."""
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value
