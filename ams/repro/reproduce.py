"""``python -m ams reproduce [--all] [chapter ...]``: bring the cached results of the
book's chapters up to date.

By default only what is missing, stale (other code or data) or damaged is computed; a
valid cached result is loaded (:func:`ams.repro.cache.incremental`). ``--all`` (``make
reproduce-all``) recomputes every result from scratch; a recomputed entry whose numbers
are those already stored leaves its files untouched, so a run that changes no number
changes no committed file. Each chapter's line says how many results it computed and
loaded, and how long it took.

A run removes only the entries it has itself replaced: for each result it computed,
an entry of the same result name and the same inputs under an older key (made by older
code or data) that was written before the run started. It never removes a file it did
not replace (another process's sweep points, a result of other inputs), so a sweep or a
second reproduce running at the same time loses nothing. After a run of every chapter,
the cached files of the result folders it used that no chapter read are counted; with
``prune`` (``--prune``) those written before the run started are removed.

Before each chapter the run prints how long that chapter took the last time it computed
anything on this machine (a record in the user cache, :func:`ams.repro.cache.user_cache`),
and before the first the sum of those times: a full recompute takes minutes (the
adaptive chapter alone about ten), a run that only loads takes seconds.
"""

from __future__ import annotations

import importlib
import json
import time
from collections.abc import Sequence
from contextlib import ExitStack
from pathlib import Path

from . import cache
from .scorecard import result_modules

PREFIX = "ams.results."


def _times_path() -> Path:
    return cache.user_cache() / "reproduce_times.json"


def _times() -> dict[str, float]:
    """Seconds each chapter took the last time it computed a result on this machine."""
    try:
        data = json.loads(_times_path().read_text())
    except (OSError, ValueError):
        return {}
    if not isinstance(data, dict):
        return {}
    return {k: float(v) for k, v in data.items() if isinstance(v, (int, float))}


def _remember(name: str, seconds: float) -> None:
    times = _times()
    times[name] = round(seconds, 1)
    try:
        _times_path().parent.mkdir(parents=True, exist_ok=True)
        _times_path().write_text(json.dumps(times, indent=1, sort_keys=True))
    except OSError:
        pass  # an estimate only: a read-only cache folder loses nothing else


def _estimate(seconds: float | None) -> str:
    if seconds is None:
        return "no earlier time on this machine"
    return f"up to {seconds / 60:.1f} min if it recomputes (last time on this machine)"


def _chosen(names: Sequence[str]) -> list[str]:
    modules = result_modules()
    known = [m.removeprefix(PREFIX) for m in modules]
    unknown = [n for n in names if n not in known]
    if unknown:
        raise ValueError(f"unknown chapter module(s) {unknown}; expected some of {known}")
    return [m for m in modules if not names or m.removeprefix(PREFIX) in names]


def _entries(folder: Path) -> list[tuple[Path, dict]]:
    """The ``(json path, metadata)`` of the readable entries of a result folder."""
    out = []
    for path in sorted(folder.glob("*.json")) if folder.is_dir() else []:
        try:
            meta = json.loads(path.read_text())
        except (OSError, ValueError):
            continue  # unreadable: not ours to judge
        if isinstance(meta, dict):
            out.append((path, meta))
    return out


def _pair(json_path: Path) -> list[Path]:
    return [json_path.with_suffix(s) for s in (".npz", ".json")
            if json_path.with_suffix(s).exists()]


def _replaced(events: Sequence[cache.CacheEvent], root: Path, before: float) -> list[Path]:
    """Files of entries that ``events`` replaced: same result name and inputs as a
    computed entry, another key, written before ``before`` (a ``time.time()``)."""
    computed: dict[str, dict[str, str]] = {}  # name -> {canonical inputs: new key}
    for e in events:
        if e.event == "computed" and e.root.resolve() == root.resolve():
            inputs = json.dumps(e.inputs, sort_keys=True)
            computed.setdefault(e.name, {})[inputs] = e.key
    out = []
    for name, new in computed.items():
        for path, meta in _entries(root / name):
            key = new.get(json.dumps(meta.get("inputs"), sort_keys=True))
            if (key is not None and path.stem != key and meta.get("name") == name
                    and path.stat().st_mtime < before):
                out += _pair(path)
    return out


def _unused(events: Sequence[cache.CacheEvent], root: Path, before: float) -> list[Path]:
    """Files of the result folders used by ``events`` whose key no event used, written
    before ``before``."""
    used: dict[str, set[str]] = {}
    for e in events:
        if e.root.resolve() == root.resolve():
            used.setdefault(e.name, set()).add(e.key)
    out = []
    for name, keys in used.items():
        folder = root / name
        if folder.is_dir():
            out += [p for p in sorted(folder.iterdir())
                    if p.is_file() and p.suffix in (".npz", ".json") and p.stem not in keys
                    and p.stat().st_mtime < before]
    return out


def reproduce(names: Sequence[str] = (), everything: bool = False,
              root: Path = cache.RESULTS, prune: bool = False) -> list[Path]:
    """Reproduce the chapters ``names`` (module names under ``ams.results``, e.g.
    ``"fixed_spring"`` or ``"rig.ilc"``; all if empty): only missing or stale results,
    or every result if ``everything``. Returns the files removed: those of the entries
    it replaced and, with ``prune`` on a run of every chapter, those no chapter read
    (see the module text). ``ValueError`` names an unknown chapter before anything runs."""
    chosen = _chosen(names)
    before = time.time()
    events: list[cache.CacheEvent] = []
    times = _times()
    known = [times[n] for n in chosen if n in times]
    if known:
        print(f"reproduce: {len(chosen)} chapter(s); recomputing all of them took "
              f"{sum(known) / 60:.1f} min the last time on this machine"
              + ("" if len(known) == len(chosen) else
                 f" ({len(chosen) - len(known)} without an earlier time)")
              + "; valid cached results load in seconds", flush=True)
    for name in chosen:
        print(f"== reproduce {name.removeprefix(PREFIX)} ({_estimate(times.get(name))})",
              flush=True)
        t0 = time.perf_counter()
        with ExitStack() as stack:
            if not everything:
                stack.enter_context(cache.incremental())
            mine = stack.enter_context(cache.record())
            importlib.import_module(name).reproduce()
        events += mine
        computed = sorted({e.name for e in mine if e.event == "computed"})
        if computed:
            _remember(name, time.perf_counter() - t0)
        loaded = sum(e.event == "loaded" for e in mine)
        print(f"   {sum(e.event == 'computed' for e in mine)} computed"
              f"{' (' + ', '.join(computed) + ')' if computed else ''}, {loaded} loaded, "
              f"{time.perf_counter() - t0:.1f} s", flush=True)
    removed = _remove(_replaced(events, root, before))
    if removed:
        print(f"removed {len(removed)} cached files this run replaced (same inputs, "
              "older code or data)")
    if names:
        return removed
    unused = [p for p in _unused(events, root, before) if p.exists()]
    if unused and prune:
        removed += _remove(unused)
        print(f"removed {len(unused)} cached files no chapter read (--prune)")
    elif unused:
        print(f"kept {len(unused)} cached files no chapter read (other inputs, or written "
              "by another process); `python -m ams reproduce --prune` removes them")
    return removed


def _remove(paths: Sequence[Path]) -> list[Path]:
    done = []
    for path in paths:
        try:
            path.unlink()
        except FileNotFoundError:
            continue
        done.append(path)
    return done
