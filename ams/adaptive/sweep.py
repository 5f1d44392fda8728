"""Sweeps of the co-design OCP over operating points (rpm, theta_init, spring kind,
fixed design or not): cached per point, warm-started along chains, parallel
through joblib (so a Dask cluster runs it unchanged), guarded against local optima.

:func:`~ams.adaptive.run` takes any sequence of :class:`~ams.ocp.OcpConfig`
(:func:`.grid.grid` builds
the usual ones) and returns a :class:`Sweep`: the summary table
(:class:`~ams.adaptive.table.SweepTable`) and the per-point results.

* **Cache.** Each point is cached through :func:`~ams.repro.get_or_compute` under
  ``sweep_point`` (a failed point under ``sweep_point_failed``), keyed by its
  configuration, the setup and the source of the model code and of the sweep's
  point solver and chains (:mod:`ams.adaptive.points`, :mod:`ams.adaptive.grid`); a re-run
  solves only the points that are missing, ``recompute=True`` solves all.
* **Warm starts, deterministic.** The list is cut wherever the spring kind or the
  fixed-or-free design changes, and each run of points into ``chains`` contiguous
  chains (:func:`~ams.adaptive.grid.split_chains`). In a chain each point is
  warm-started from the last solved point before it (``ams.ocp.solve(config,
  warm_start=...)``); the first point of a chain is solved cold (the multistart).
  A warm start that fails is retried cold. Which point started which is thus fixed
  by the grid and ``chains``, never by timing.
* **Parallel.** Chains are joblib tasks (the OCP's own multistart runs with
  ``n_jobs=1`` inside a task). Under ``joblib.parallel_config(backend="dask")`` with
  a ``dask.distributed.Client`` the chains run on the cluster's workers. The cache is
  read and written by the calling process only.
* **Duplicates.** A point given twice is solved once: the repeats are merged (a
  ``RuntimeWarning`` names them) and their rows repeat the first's (the table keeps one
  row per point given, so it lines up with ``configs``).
* **Guard.** ``guard=True`` re-solves each point warm-started from each neighbour's
  solution (:func:`~ams.adaptive.grid.neighbours`: the next speed up and down, the next
  initial angle either side, round the circle when the angles close it) and keeps
  the lowest cost, repeated while that improves a point (at most ``guard_rounds``
  rounds). The checks are cached too (``sweep_guard``; an improving solution under
  ``sweep_guard_point``).
"""

from __future__ import annotations

import json
import time
import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from joblib import Parallel, delayed
from tqdm import tqdm

from ..core.checks import check_bool, check_instance, check_integer, check_sequence
from ..core.files import worker_count
from ..core.params import Setup, setup_or_default
from ..ocp import OcpConfig, OcpResult
from ..ocp.problem import as_dict
from ..repro import cache
from . import grid as sweep_grid
from .grid import chain_tasks, neighbours
from .grid import compatible as compatible
from .grid import grid as grid
from .grid import split_chains as split_chains
from .points import (
    MODEL_CODE,
    FailedPoint,
    PointStore,
    SolvedPoint,
    as_result,
    guard_solve,
    run_chain,
)
from .table import SweepTable

#: Relative cost decrease below which a guard re-solve does not replace a point.
GUARD_TOLERANCE = 1e-9
#: Largest count of parallel jobs, chains or guard rounds accepted (a typo guard).
MAX_TASKS = 10**6


@dataclass(frozen=True)
class Sweep:
    """A sweep's outcome: ``configs`` (the grid), ``table`` (one row per point),
    ``results`` (the kept solution per point, None where it failed), ``solved``
    (points solved in this run, the rest came from the cache), ``guard_solves``
    (guard re-solves run in this run), ``wall`` (s, this run)."""

    configs: tuple[OcpConfig, ...]
    table: SweepTable
    results: tuple[OcpResult | None, ...]
    solved: int
    guard_solves: int
    wall: float


def run(configs: Sequence[OcpConfig], setup: Setup | None = None, jobs: int = 1,
        chains: int | None = None, guard: bool = False, guard_rounds: int = 3,
        recompute: bool = False, root: Path | None = None, compile: bool = True,
        progress: bool = True) -> Sweep:
    """Solve every point of ``configs`` (see the module docstring) and return the
    :class:`Sweep`. ``jobs``: parallel joblib tasks (the active
    ``joblib.parallel_config`` backend, e.g. Dask, runs them); ``chains``: warm-start
    chains per spring kind (default ``jobs``; the results depend on it, never on
    timing);
    ``guard``: re-solve each point from its neighbours' solutions and keep the best;
    ``recompute``: ignore cached points; ``root``: the cache folder (default
    :func:`ams.repro.cache.user_cache`, never ``data/results``)."""
    check_sequence("configs", configs, OcpConfig)
    jobs, guard_rounds = (check_integer(name, value, low=1, high=MAX_TASKS)
                          for name, value in (("jobs", jobs), ("guard_rounds", guard_rounds)))
    if chains is not None:
        chains = check_integer("chains", chains, low=1, high=MAX_TASKS)
    for name, flag in (("guard", guard), ("recompute", recompute)):
        check_bool(name, flag)
    root = cache.user_cache() if root is None else root
    check_instance("root", root, (str, Path))
    chains = jobs if chains is None else chains  # the results depend on it, never on the cap
    jobs = worker_count("jobs", jobs)
    t_start = time.perf_counter()
    everything = tuple(configs)
    source = _merge_duplicates(everything)  # each point's first occurrence
    configs = tuple(everything[i] for i in sorted(set(source)))
    s = setup_or_default(setup)
    store = PointStore(s, Path(root), (*MODEL_CODE, sweep_grid))
    records = [None if recompute else store.point(c) for c in configs]
    cached = [r is not None for r in records]
    solved_ok = [isinstance(r, SolvedPoint) for r in records]
    tasks = [(None if seed is None else records[seed], [(i, configs[i], records[i]) for i in todo])
             for seed, todo in chain_tasks(configs, solved_ok, [r is None for r in records],
                                           chains or jobs)]
    bar = tqdm(total=len(configs), desc="sweep points", disable=not progress,
               initial=sum(cached))
    solved = 0
    parallel = Parallel(n_jobs=jobs, return_as="generator_unordered")
    for out in parallel(delayed(run_chain)(seed, items, s, compile) for seed, items in tasks):
        for i, record in out:
            store.save_point(configs[i], record)
            records[i] = record
            solved += 1
        bar.update(len(out))
    bar.close()
    kept, sources, gains, guard_solves = list(records), [-1] * len(configs), [0.0] * len(
        configs), 0
    if guard:
        guard_solves = _guard(configs, kept, sources, gains, store, jobs, guard_rounds,
                              compile, progress, recompute)
    if len(configs) < len(everything):  # a repeated point shares its first's solution
        at = {i: k for k, i in enumerate(sorted(set(source)))}
        back = [at[i] for i in source]
        kept, cached = [kept[k] for k in back], [cached[k] for k in back]
        gains = [gains[k] for k in back]
        sources = [-1 if sources[k] < 0 else sorted(set(source))[sources[k]] for k in back]
        configs = everything
    table = _table(configs, kept, cached, sources, gains)
    results = tuple(as_result(r) if isinstance(r, SolvedPoint) else None for r in kept)
    return Sweep(configs=configs, table=table, results=results, solved=solved,
                 guard_solves=guard_solves, wall=time.perf_counter() - t_start)


def _merge_duplicates(configs: tuple[OcpConfig, ...]) -> list[int]:
    """For each point of ``configs``, the index of its first occurrence; a warning names
    the repeats (solved once: a point solved twice would be its own warm start)."""
    first: dict[str, int] = {}
    source = [first.setdefault(_key(as_dict(c)), i) for i, c in enumerate(configs)]
    repeats = [(i, j) for i, j in enumerate(source) if i != j]
    if repeats:
        shown = ", ".join(f"{i} = {j}" for i, j in repeats[:5]) + (
            " ..." if len(repeats) > 5 else "")
        warnings.warn(f"{len(repeats)} duplicate sweep point(s) merged (point {shown}): each "
                      "is solved once and its row repeats the first's", RuntimeWarning,
                      stacklevel=3)
    return source


def _guard(configs, kept, sources, gains, store, jobs, rounds, compile, progress,
           recompute) -> int:
    """Guard rounds (in place on ``kept``, ``sources``, ``gains``); returns the number
    of re-solves run."""
    changed = set(range(len(configs)))
    near = neighbours(configs)
    done = 0
    for _ in range(rounds):
        pairs = [(i, j) for i in range(len(configs)) for j in near[i]
                 if j in changed and isinstance(kept[j], SolvedPoint)]
        if not pairs:
            break
        checks: dict = {}
        todo = []
        for i, j in pairs:
            base = kept[i] if isinstance(kept[i], SolvedPoint) else None
            inputs = store.guard_inputs(configs[i], kept[j], base)
            check, better = (None, None) if recompute else store.guard(inputs)
            if check is None:
                todo.append((i, j, inputs))
            else:
                checks[(i, j)] = (check, better)
        parallel = Parallel(n_jobs=jobs, return_as="generator")
        outs = tqdm(parallel(delayed(guard_solve)(configs[i], kept[j], store.setup, compile)
                             for i, j, _ in todo),
                    total=len(todo), desc="guard re-solves", disable=not progress or not todo)
        for (i, j, inputs), (check, candidate) in zip(todo, outs, strict=True):
            base = kept[i] if isinstance(kept[i], SolvedPoint) else None
            better = candidate if _improves(candidate, base) else None
            store.save_guard(inputs, check, better)
            checks[(i, j)] = (check, better)
        done += len(todo)
        snapshot = list(kept)
        changed = set()
        for (i, j), (_, better) in sorted(checks.items()):
            if better is not None and _improves(better, kept[i]):
                base = snapshot[i]
                gains[i] = float("nan") if not isinstance(base, SolvedPoint) else (
                    (base.cost - better.cost) / abs(base.cost))
                kept[i], sources[i] = better, j
                changed.add(i)
        if not changed:
            break
    return done


def _improves(candidate: SolvedPoint | None, base: SolvedPoint | FailedPoint | None) -> bool:
    if candidate is None:
        return False
    if not isinstance(base, SolvedPoint):
        return True
    return candidate.cost < base.cost - GUARD_TOLERANCE * abs(base.cost)


def _key(config_dict: dict) -> str:
    return json.dumps(cache.canonical(config_dict), sort_keys=True)


def _table(configs, kept, cached, sources, gains) -> SweepTable:
    index: dict[str, int] = {}
    for i, c in enumerate(configs):
        index.setdefault(_key(as_dict(c)), i)  # a repeated point's first occurrence
    rows = []
    for i, (config, record) in enumerate(zip(configs, kept, strict=True)):
        row = {"rpm": float(config.rpm), "theta_init": float(config.theta_init),
               "spring": config.spring.name, "fixed_design": config.design is not None,
               "intervals": int(config.n), "torque_limit": float(config.torque_limit),
               "cached": bool(cached[i]), "guard_source": int(sources[i]),
               "guard_gain": float(gains[i]), "wall": float(record.wall),
               "cpu": float(record.cpu)}
        if isinstance(record, SolvedPoint):
            warm = -1 if record.warm_from is None else index.get(_key(record.warm_from), -2)
            row.update(status=record.status, success=True, message="",
                       rms=record.rms, peak=record.peak, energy=record.energy,
                       energy_mechanical=record.energy_mechanical,
                       energy_electrical=record.energy_electrical, cost=record.cost,
                       amplitude=record.amplitude, phase=record.phase,
                       design=[float(x) for x in record.design],
                       iterations=int(record.total_iterations), warm_source=warm)
        else:
            nan = float("nan")
            row.update(status=record.status, success=False, message=record.message,
                       rms=nan, peak=nan, energy=nan, energy_mechanical=nan,
                       energy_electrical=nan, cost=nan, amplitude=nan, phase=nan,
                       design=[nan] * config.spring.n_design, iterations=0, warm_source=-1)
        rows.append(row)
    return SweepTable.from_rows(rows)
