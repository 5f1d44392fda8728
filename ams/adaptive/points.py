"""One operating point of a sweep: its cached records (solved or failed, and the
guard's re-solves), solving it from a neighbour's solution, and the cache store.

A point is cached through :func:`~ams.repro.get_or_compute` under ``sweep_point``
(a failed point under ``sweep_point_failed``), keyed by its
:class:`~ams.ocp.OcpConfig`, the :class:`~ams.core.params.Setup` and the source of the
model code (:data:`MODEL_CODE`); a guard re-solve under ``sweep_guard`` (its
solution, when it beats the point's, under ``sweep_guard_point``), keyed also by
fingerprints of the two solutions involved.
"""

from __future__ import annotations

import dataclasses
import hashlib
import importlib
import pkgutil
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType

import numpy as np

from .. import ocp
from ..core import angles, backend, metrics, stagewise
from ..core.params import Setup
from ..core.workers import die_with_parent
from ..drivetrain import linkage
from ..drivetrain import model as drivetrain
from ..ocp import OcpConfig, OcpInfeasibleError, OcpResult, OcpSolveError
from ..ocp.guess import start_designs
from ..ocp.problem import as_dict
from ..repro import cache
from ..springs import kinds as spring_kinds


def _ocp_modules() -> tuple:
    return tuple(importlib.import_module(f"ams.ocp.{m.name}")
                 for m in pkgutil.iter_modules(ocp.__path__))


#: Modules whose source is part of every point's cache key: the OCP package, the
#: models it solves and this module (how a point is solved from a neighbour).
MODEL_CODE = (*_ocp_modules(), angles, backend, drivetrain, linkage, metrics, spring_kinds,
              stagewise, sys.modules[__name__])


@dataclass
class SolvedPoint(OcpResult):
    """An :class:`~ams.ocp.OcpResult` as the sweep caches it, with how it was found:
    ``warm_from`` (the configuration dict of the warm start's point, None for a cold
    multistart), ``wall`` and ``cpu`` (s, wall-clock and process CPU time of all
    attempts, solver builds included), ``total_iterations`` (every start) and
    ``cold_retry`` (the warm start failed and the multistart solved it)."""

    warm_from: dict | None = None
    wall: float = 0.0
    cpu: float = 0.0
    total_iterations: int = 0
    cold_retry: bool = False


@dataclass
class FailedPoint:
    """A point that has no solution: ``error`` is ``"OcpSolveError"`` (IPOPT failed;
    ``status`` its return status) or ``"OcpInfeasibleError"`` (found before solving;
    ``status`` the binding setting); ``wall``, ``cpu``: wall-clock and CPU time in s."""

    config: dict
    error: str
    status: str
    message: str
    wall: float
    cpu: float


@dataclass
class GuardCheck:
    """One guard re-solve: a point warm-started from a neighbour's solution. ``cost``
    is None if it failed; ``wall`` in s."""

    success: bool
    cost: float | None
    status: str
    iterations: int
    wall: float


def _warm_result(config: OcpConfig, prev: SolvedPoint) -> OcpResult:
    """``prev`` with its design replaced by ``config``'s fixed design, if any."""
    if config.design is None:
        return prev
    return dataclasses.replace(prev, design=np.asarray(config.design, float))


def solve_point(config: OcpConfig, prev: SolvedPoint | None, setup: Setup,
                compile: bool) -> SolvedPoint | FailedPoint:
    """Solve one point (warm from ``prev`` if given, cold if that fails)."""
    t0, c0 = time.perf_counter(), time.process_time()
    retry = False
    try:
        try:
            warm = None if prev is None else _warm_result(config, prev)
            result = ocp.solve(config, setup, n_jobs=1, warm_start=warm, compile=compile)
        except OcpSolveError:
            if prev is None:
                raise
            retry = True
            result = ocp.solve(config, setup, n_jobs=1, compile=compile)
    except (OcpSolveError, OcpInfeasibleError) as exc:
        status = exc.status if isinstance(exc, OcpSolveError) else exc.setting
        return FailedPoint(config=as_dict(config), error=type(exc).__name__, status=status,
                           message=str(exc), wall=time.perf_counter() - t0,
                           cpu=time.process_time() - c0)
    fields = {f.name: getattr(result, f.name) for f in dataclasses.fields(OcpResult)}
    iterations = sum(int(s.get("iterations", 0)) for s in result.starts)
    used = prev is not None and not retry and not _multistart_ran(config, result)
    return SolvedPoint(**fields, warm_from=prev.config if prev is not None and used else None,
                       wall=time.perf_counter() - t0, cpu=time.process_time() - c0,
                       total_iterations=iterations,
                       cold_retry=retry)


def _multistart_ran(config: OcpConfig, result: OcpResult) -> bool:
    """True if ``result`` came from the multistart (a warm start ``ocp.solve`` did not
    use counts as cold). With a single start design the two cannot be told apart:
    counted as warm."""
    designs = start_designs(config)
    return len(designs) > 1 and len(result.starts) == len(designs) and all(
        np.allclose(s["design0"], d) for s, d in zip(result.starts, designs, strict=True))


def run_chain(seed: SolvedPoint | None, items: list, setup: Setup,
              compile: bool) -> list[tuple[int, SolvedPoint | FailedPoint]]:
    """Solve the missing points of one chain in order; ``items`` are (index, config,
    cached record or None); each point starts from the last solved one."""
    die_with_parent()  # a worker never outlives the sweep
    prev, out = seed, []
    for i, config, record in items:
        if record is None:
            record = solve_point(config, prev, setup, compile)
            out.append((i, record))
        if isinstance(record, SolvedPoint):
            prev = record
    return out


def guard_solve(config: OcpConfig, source: SolvedPoint, setup: Setup,
                compile: bool) -> tuple[GuardCheck, SolvedPoint | None]:
    """Re-solve ``config`` warm-started from a neighbour's solution ``source``:
    the check and, if it succeeded, the solution."""
    die_with_parent()
    record = solve_point(config, source, setup, compile)
    if isinstance(record, FailedPoint):
        return GuardCheck(False, None, record.status, 0, record.wall), None
    return (GuardCheck(True, record.cost, record.status, record.total_iterations, record.wall),
            record)


def fingerprint(result: OcpResult) -> str:
    """A short hash of a solution (design, torque and speed arrays)."""
    h = hashlib.sha256()
    for a in (result.design, result.torque, result.omega):
        h.update(np.ascontiguousarray(a, dtype=float).tobytes())
    return h.hexdigest()[:20]


class PointStore:
    """The sweep's cache entries under ``root`` for one ``setup``, keyed with the
    source of ``code`` (read and written by the calling process only, so that workers
    need no access to the cache folder)."""

    def __init__(self, setup: Setup, root: Path,
                 code: Sequence[ModuleType] = MODEL_CODE) -> None:
        self.setup, self.root, self.code = setup, Path(root), tuple(code)

    def get(self, name: str, inputs: dict, kind: type):
        """The cached record ``name`` of ``inputs`` (of type ``kind``), or None."""
        def missing():
            raise LookupError
        try:
            return cache.get_or_compute(name, missing, inputs, kind, code=self.code,
                                        root=self.root)
        except LookupError:
            return None

    def put(self, name: str, inputs: dict, record) -> None:
        """Cache ``record`` as ``name`` of ``inputs``."""
        cache.get_or_compute(name, lambda: record, inputs, type(record), code=self.code,
                             recompute=True, root=self.root)

    def _forget(self, name: str, inputs: dict) -> None:
        key = cache.cache_key(name, inputs, sys.modules[__name__], self.code)
        for suffix in (".npz", ".json"):
            (self.root / name / f"{key}{suffix}").unlink(missing_ok=True)

    def point(self, config: OcpConfig) -> SolvedPoint | FailedPoint | None:
        """The cached record of a point, or None."""
        inputs = {"config": config, "setup": self.setup}
        return (self.get("sweep_point", inputs, SolvedPoint)
                or self.get("sweep_point_failed", inputs, FailedPoint))

    def save_point(self, config: OcpConfig, record: SolvedPoint | FailedPoint) -> None:
        """Cache a point's record (and drop a record of the other kind)."""
        inputs = {"config": config, "setup": self.setup}
        ok = isinstance(record, SolvedPoint)
        self._forget("sweep_point_failed" if ok else "sweep_point", inputs)
        self.put("sweep_point" if ok else "sweep_point_failed", inputs, record)

    def guard_inputs(self, config: OcpConfig, source: SolvedPoint,
                     base: SolvedPoint | None) -> dict:
        """The cache inputs of re-solving ``config`` from ``source`` when its own
        solution is ``base``."""
        return {"config": config, "setup": self.setup, "source": fingerprint(source),
                "base": None if base is None else fingerprint(base)}

    def guard(self, inputs: dict) -> tuple[GuardCheck | None, SolvedPoint | None]:
        """The cached guard check and its improving solution (None if missing)."""
        check = self.get("sweep_guard", inputs, GuardCheck)
        better = self.get("sweep_guard_point", inputs, SolvedPoint) if check else None
        return check, better

    def save_guard(self, inputs: dict, check: GuardCheck, better: SolvedPoint | None) -> None:
        """Cache a guard check (and its solution if it improves the point)."""
        if better is not None:
            self.put("sweep_guard_point", inputs, better)
        self.put("sweep_guard", inputs, check)


def as_result(record: SolvedPoint) -> OcpResult:
    """The plain :class:`~ams.ocp.OcpResult` of a solved point."""
    return OcpResult(**{f.name: getattr(record, f.name) for f in dataclasses.fields(OcpResult)})
