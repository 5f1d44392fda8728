"""``python -m ams reproduce [--all] [chapter ...]``: bring the cached results of the
book's chapters up to date.

By default only what is missing, stale (other code or data) or damaged is computed; a
valid cached result is loaded (:func:`ams.repro.cache.incremental`). ``--all`` (``make
reproduce-all``) recomputes every result from scratch; a recomputed entry whose numbers
are those already stored leaves its files untouched, so a run that changes no number
changes no committed file. Each chapter's line says how many results it computed and
loaded, and how long it took.

After a run of every chapter, a cached file of ``data/results`` that no chapter used is
removed, but only in a result folder the run used: it was made by older code or data.
A run of some chapters removes nothing.
"""

from __future__ import annotations

import importlib
import time
from collections.abc import Sequence
from contextlib import ExitStack
from pathlib import Path

from . import cache
from .scorecard import result_modules

PREFIX = "ams.results."


def _chosen(names: Sequence[str]) -> list[str]:
    modules = result_modules()
    known = [m.removeprefix(PREFIX) for m in modules]
    unknown = [n for n in names if n not in known]
    if unknown:
        raise ValueError(f"unknown chapter module(s) {unknown}; expected some of {known}")
    return [m for m in modules if not names or m.removeprefix(PREFIX) in names]


def _unused(events: Sequence[cache.CacheEvent], root: Path) -> list[Path]:
    """Files of the result folders used by ``events`` whose key no event used."""
    used: dict[str, set[str]] = {}
    for e in events:
        if e.root.resolve() == root.resolve():
            used.setdefault(e.name, set()).add(e.key)
    out = []
    for name, keys in used.items():
        folder = root / name
        if folder.is_dir():
            out += [p for p in sorted(folder.iterdir())
                    if p.is_file() and p.suffix in (".npz", ".json") and p.stem not in keys]
    return out


def reproduce(names: Sequence[str] = (), everything: bool = False,
              root: Path = cache.RESULTS) -> list[Path]:
    """Reproduce the chapters ``names`` (module names under ``ams.results``, e.g.
    ``"fixed_spring"`` or ``"rig.ilc"``; all if empty): only missing or stale results,
    or every result if ``everything``. Returns the stale files removed (see the module
    text). ``ValueError`` names an unknown chapter before anything runs."""
    chosen = _chosen(names)
    events: list[cache.CacheEvent] = []
    for name in chosen:
        print(f"== reproduce {name.removeprefix(PREFIX)}", flush=True)
        t0 = time.perf_counter()
        with ExitStack() as stack:
            if not everything:
                stack.enter_context(cache.incremental())
            mine = stack.enter_context(cache.record())
            importlib.import_module(name).reproduce()
        events += mine
        computed = sorted({e.name for e in mine if e.event == "computed"})
        loaded = sum(e.event == "loaded" for e in mine)
        print(f"   {sum(e.event == 'computed' for e in mine)} computed"
              f"{' (' + ', '.join(computed) + ')' if computed else ''}, {loaded} loaded, "
              f"{time.perf_counter() - t0:.1f} s", flush=True)
    if names:
        return []
    stale = _unused(events, root)
    for path in stale:
        path.unlink()
    if stale:
        print(f"removed {len(stale)} cached files no chapter uses any more")
    return stale
