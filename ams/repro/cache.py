"""Content-addressed cache of computed results in ``data/results``.

A result is a plain dataclass whose fields are numpy arrays or JSON-able values
(numbers, strings, booleans, lists, dicts, None). It is stored as two files,
``data/results/<name>/<key>.npz`` (the arrays) and ``<key>.json`` (the other fields,
the inputs that made it, its dependencies and provenance). No pickle is used anywhere
(``np.load(..., allow_pickle=False)``).

The key hashes the result's name, its canonical inputs, :data:`FORMAT` and the
dependencies of the module that produces it (:func:`ams.repro.dependencies.dependencies`:
the source of every ``ams`` module it imports, transitively, and the data files in
``data/params`` and ``data/materials`` those modules name). The producing module is
the one that defines ``fn`` (or ``module=``), so no list of modules is kept by hand.

On reading, an entry is used only if all of these hold; otherwise it is *corrupt*,
recomputed with a ``RuntimeWarning``: both files can be read (a truncated, empty or
bad-CRC ``.npz``, or a ``.json`` that is not JSON, is corrupt); the ``.json`` matches
the SHA-256 of its own content stored in it (an edited number or input is caught);
the ``.npz`` matches the SHA-256 stored in the ``.json``; name, key, format, type and
inputs are those asked for; the fields are exactly those of the dataclass.

User-generated caches (sweeps and design runs started by hand, :func:`user_cache`) live
outside ``data/results``, which holds only what the book and the scorecard read: by
default ``.cache/ams`` beside ``data``, or the folder named by the environment variable
``AMS_CACHE_DIR``.

Load-only mode (:func:`.load_only`, or the environment variable ``AMS_CACHE_LOAD_ONLY=1``)
never computes: a missing, stale or corrupt entry raises :class:`StaleResult` naming the
result, what changed since it was computed, and ``make reproduce``. The tests run in it.
"""

from __future__ import annotations

import dataclasses
import hashlib
import io
import json
import math
import os
import time
import uuid
import warnings
from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from pathlib import Path
from types import ModuleType
from typing import Any, TypeVar

import numpy as np

from ..core.params import DATA, ROOT
from .dependencies import dependencies

RESULTS = DATA / "results"
#: Version of the stored layout (2: content hashes and dependencies in the ``.json``).
FORMAT = 2
#: Set to 1 (or true/yes) for load-only mode in a whole process.
LOAD_ONLY_ENV = "AMS_CACHE_LOAD_ONLY"
#: Names the folder of user-generated caches (sweeps, design runs); see :func:`user_cache`.
CACHE_DIR_ENV = "AMS_CACHE_DIR"

#: Longest list of numbers an entry's inputs hold as such (longer ones are hashed).
LARGE = 4096

R = TypeVar("R")


def user_cache() -> Path:
    """The folder of user-generated caches (a sweep or design run started by hand):
    ``$AMS_CACHE_DIR`` if set, else ``.cache/ams`` beside ``data``. Never ``data/results``,
    which the book and the scorecard read and ``reproduce`` keeps."""
    chosen = os.environ.get(CACHE_DIR_ENV, "").strip()
    return Path(chosen).expanduser() if chosen else ROOT / ".cache" / "ams"


class StaleResult(LookupError):
    """Load-only mode met a cached result that is missing, stale or corrupt."""


@dataclasses.dataclass(frozen=True)
class CacheEvent:
    """One lookup: result ``name``, ``key``, ``root`` folder, ``event`` ("loaded",
    "computed" or "refused" in load-only mode) and the canonical ``inputs``."""

    name: str
    key: str
    root: Path
    event: str
    inputs: Any = None


_LOAD_ONLY: list[Path | None] = []  # active load_only() scopes (None: every root)
_INCREMENTAL: list[bool] = []  # active incremental() scopes
_RECORDERS: list[list[CacheEvent]] = []


def canonical(obj: Any) -> Any:
    """A JSON-able, canonical form of ``obj`` for hashing: dataclasses become dicts,
    arrays lists, tuples lists, floats keep their full ``repr`` precision; a list of more
    than :data:`LARGE` numbers (a load table, a long array) becomes its SHA-256 and
    length, so a cache entry never copies a large input."""
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return {"__type__": type(obj).__name__, **{
            f.name: canonical(getattr(obj, f.name)) for f in dataclasses.fields(obj)
        }}
    if isinstance(obj, Mapping):
        return {str(k): canonical(v) for k, v in sorted(obj.items(), key=lambda kv: str(kv[0]))}
    if isinstance(obj, np.ndarray):
        return {"__array__": obj.dtype.str, "shape": list(obj.shape),
                "data": canonical(obj.ravel().tolist())}
    if isinstance(obj, list | tuple):
        items = [canonical(v) for v in obj]
        if len(items) > LARGE and all(isinstance(v, int | float | str) for v in items):
            text = json.dumps(items).encode()  # a large table: its hash, not a copy
            return {"__sha256__": hashlib.sha256(text).hexdigest(), "length": len(items)}
        return items
    if isinstance(obj, bool | None | str):
        return obj
    if isinstance(obj, int | np.integer):
        return int(obj)
    if isinstance(obj, float | np.floating):
        value = float(obj)
        return repr(value) if not math.isfinite(value) else value
    raise TypeError(f"cannot hash an input of type {type(obj).__name__}: {obj!r}")


# ------------------------------------------------------------------------- modes
@contextmanager
def load_only(root: Path | None = None) -> Iterator[None]:
    """Within this block, never compute: a result of ``root`` (every root if None) that
    is not in the cache raises :class:`StaleResult`."""
    _LOAD_ONLY.append(None if root is None else Path(root).resolve())
    try:
        yield
    finally:
        _LOAD_ONLY.pop()


@contextmanager
def incremental() -> Iterator[None]:
    """Within this block, ``recompute=True`` is ignored: a valid cached result is loaded and
    only a missing, stale or corrupt one is computed (``make reproduce``)."""
    _INCREMENTAL.append(True)
    try:
        yield
    finally:
        _INCREMENTAL.pop()


def is_load_only(root: Path = RESULTS) -> bool:
    """True if results under ``root`` may only be loaded (:func:`.load_only` or the
    environment variable :data:`LOAD_ONLY_ENV`)."""
    if os.environ.get(LOAD_ONLY_ENV, "").strip().lower() in ("1", "true", "yes"):
        return True
    resolved = Path(root).resolve()
    return any(r is None or r == resolved for r in _LOAD_ONLY)


@contextmanager
def record() -> Iterator[list[CacheEvent]]:
    """Collect a :class:`CacheEvent` for every lookup made within this block."""
    events: list[CacheEvent] = []
    _RECORDERS.append(events)
    try:
        yield events
    finally:
        # by identity: list.remove compares by value and would drop an enclosing
        # recorder that holds the same events
        del _RECORDERS[next(i for i, r in enumerate(_RECORDERS) if r is events)]


def _note(name: str, key: str, root: Path, event: str, inputs: Any = None) -> None:
    for events in _RECORDERS:
        events.append(CacheEvent(name, key, Path(root), event, inputs))


# ----------------------------------------------------------------------- the key
def producer(fn: Callable, module: str | ModuleType | Path | None = None
             ) -> str | ModuleType | Path:
    """The module that produces a result: ``module`` if given, else the one defining
    ``fn`` (through ``functools.partial``)."""
    if module is not None:
        return module
    while hasattr(fn, "func"):  # functools.partial
        fn = fn.func
    name = getattr(fn, "__module__", None)
    if not name:
        raise ValueError(f"cannot tell which module defines {fn!r}; pass module=...")
    return name


def _key(name: str, inputs: Any, depends: Mapping[str, str]) -> str:
    payload = json.dumps({"name": name, "inputs": inputs, "depends": dict(depends),
                          "format": FORMAT}, sort_keys=True)
    return hashlib.sha256(payload.encode()).hexdigest()[:20]


def cache_key(name: str, inputs: Mapping, module: str | ModuleType | Path,
              code: Sequence[str | ModuleType] = ()) -> str:
    """The key of result ``name`` for ``inputs`` when produced by ``module`` (plus any
    extra modules in ``code``): a hash of name, canonical inputs, format and the
    dependencies of those modules."""
    return _key(name, canonical(inputs), dependencies([module, *code]))


# ---------------------------------------------------------------------- storage
def _paths(name: str, key: str, root: Path) -> tuple[Path, Path]:
    folder = Path(root) / name
    return folder / f"{key}.npz", folder / f"{key}.json"


def _write(path: Path, data: bytes) -> None:
    """Write atomically, with the permissions of an ordinary new file (umask applies)."""
    tmp = path.with_name(f".{path.name}.{os.getpid()}.{uuid.uuid4().hex}.tmp")
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def _checksum(meta: Mapping) -> str:
    body = {k: v for k, v in meta.items() if k != "sha256"}
    return hashlib.sha256(json.dumps(body, sort_keys=True).encode()).hexdigest()


def save(result: Any, name: str, key: str, inputs: Mapping, root: Path = RESULTS,
         depends: Mapping[str, str] | None = None) -> None:
    """Write a result dataclass to ``<root>/<name>/<key>.npz`` and ``.json`` atomically,
    with the SHA-256 of the ``.npz`` and of the ``.json``'s own content in the ``.json``."""
    if not dataclasses.is_dataclass(result):
        raise TypeError("a cached result must be a dataclass instance")
    arrays: dict[str, Any] = {}  # name -> np.ndarray (Any: np.savez's keyword typing)
    scalars: dict[str, Any] = {}
    for f in dataclasses.fields(result):
        value = getattr(result, f.name)
        if isinstance(value, np.ndarray):
            if value.dtype == object:
                raise TypeError(f"field {f.name!r} is an object array; store plain arrays")
            arrays[f.name] = value
        else:
            scalars[f.name] = canonical(value)
    buffer = io.BytesIO()
    np.savez_compressed(buffer, **arrays)
    npz = buffer.getvalue()
    meta = {
        "format": FORMAT, "name": name, "key": key, "type": type(result).__name__,
        "inputs": canonical(inputs), "fields": scalars, "arrays": sorted(arrays),
        "depends": dict(depends or {}), "npz_sha256": hashlib.sha256(npz).hexdigest(),
        "created": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
    }
    meta["sha256"] = _checksum(meta)
    npz_path, json_path = _paths(name, key, root)
    if _same_but_timings(meta, arrays, npz_path, json_path):
        return  # the stored entry holds the same numbers: keep its files (and timings)
    npz_path.parent.mkdir(parents=True, exist_ok=True)
    _write(npz_path, npz)
    _write(json_path, json.dumps(meta, indent=1).encode())


#: Keys of what a run measures rather than computes (wall-clock and process times, peak
#: memory, a note of when and where, the write time): they differ from run to run, so a
#: recomputed entry that differs only in them is not rewritten.
TIMING_KEYS = frozenset({"created", "sha256", "npz_sha256", "wall", "cpu", "solve_time",
                         "nlp_time", "build_time", "resolve_time", "time_bound", "time_grid",
                         "time_time", "seconds", "peak_mb", "machine_note"})


def is_timing_key(key: str) -> bool:
    """True for the name of a measurement of the run: :data:`TIMING_KEYS`, ``*_seconds``,
    and IPOPT's wall-clock and process times (``t_wall_*``, ``t_proc_*``)."""
    return key in TIMING_KEYS or key.endswith("_seconds") or key.startswith(("t_wall_", "t_proc_"))


def _without_timings(obj: Any) -> Any:
    if isinstance(obj, dict):
        return {k: _without_timings(v) for k, v in obj.items() if not is_timing_key(k)}
    if isinstance(obj, list):
        return [_without_timings(v) for v in obj]
    return obj


def _same_but_timings(meta: Mapping, arrays: Mapping[str, np.ndarray], npz_path: Path,
                      json_path: Path) -> bool:
    """True if a valid stored entry at these paths holds exactly the numbers of ``meta``
    and ``arrays``, measured times aside (bitwise, NaNs equal)."""
    try:
        old = _read_meta(json_path)
        data = npz_path.read_bytes()
        if hashlib.sha256(data).hexdigest() != old["npz_sha256"]:
            return False
        with np.load(io.BytesIO(data), allow_pickle=False) as npz:
            stored = {k: npz[k] for k in npz.files}
    except Exception:  # noqa: BLE001 - a missing or damaged entry is simply rewritten
        return False
    if _without_timings(dict(old)) != _without_timings(dict(meta)) or set(stored) != set(arrays):
        return False
    return all(is_timing_key(k) or _same_array(stored[k], arrays[k]) for k in arrays)


def _same_array(a: np.ndarray, b: np.ndarray) -> bool:
    if a.dtype != b.dtype or a.shape != b.shape:
        return False
    return bool(np.array_equal(a, b, equal_nan=a.dtype.kind in "fc"))


def _read_meta(path: Path) -> dict:
    meta = json.loads(path.read_text())
    if not isinstance(meta, dict) or meta.get("sha256") != _checksum(meta):
        raise ValueError(f"{path.name} does not match its content hash (edited or damaged)")
    return meta


def load(result_type: type[R], name: str, key: str, root: Path = RESULTS,
         inputs: Mapping | None = None) -> R:
    """Read a result written by :func:`save`. ``FileNotFoundError`` if either file is
    missing; ``ValueError`` naming the reason if it is corrupt (see the module text);
    with ``inputs``, the stored inputs must be those."""
    npz_path, json_path = _paths(name, key, root)
    if not (npz_path.exists() and json_path.exists()):
        raise FileNotFoundError(f"no cached result {name}/{key}")
    try:
        meta = _read_meta(json_path)
        expect = {"format": FORMAT, "name": name, "key": key, "type": result_type.__name__}
        wrong = sorted(k for k, v in expect.items() if meta.get(k) != v)
        if inputs is not None and meta.get("inputs") != canonical(inputs):
            wrong.append("inputs")
        if wrong:
            raise ValueError(f"stored {', '.join(wrong)} differ from those asked for")
        data = npz_path.read_bytes()
        if hashlib.sha256(data).hexdigest() != meta["npz_sha256"]:
            raise ValueError(f"{npz_path.name} does not match the hash in {json_path.name}")
        with np.load(io.BytesIO(data), allow_pickle=False) as npz:
            arrays = {k: npz[k] for k in npz.files}
        if sorted(arrays) != meta["arrays"]:
            raise ValueError(f"arrays {sorted(arrays)} differ from {meta['arrays']}")
        names = {f.name for f in dataclasses.fields(result_type)}  # type: ignore[arg-type]
        values = {**meta["fields"], **arrays}
        if set(values) != names:
            raise ValueError(f"fields {sorted(values)} do not match {sorted(names)}")
        return result_type(**values)
    except Exception as exc:  # every read failure of either file means corrupt
        raise ValueError(f"cached result {name}/{key} is corrupt: "
                         f"{type(exc).__name__}: {exc}") from exc


def _why_missing(name: str, key: str, inputs: Any, depends: Mapping[str, str],
                 root: Path) -> str:
    """Say why no usable entry exists: corrupt, stale (which files changed) or missing."""
    folder = Path(root) / name
    for path in sorted(folder.glob("*.json")) if folder.is_dir() else []:
        try:
            meta = json.loads(path.read_text())
            if meta.get("inputs") == inputs and meta.get("format") != FORMAT:
                return f"stale: cache format {meta.get('format')} ({path.stem}), now {FORMAT}"
            meta = _read_meta(path)
        except Exception:  # noqa: BLE001 - an unreadable neighbour says nothing
            continue
        if meta.get("inputs") == inputs and isinstance(meta.get("depends"), dict):
            old = meta["depends"]
            changed = sorted(f for f in set(old) | set(depends) if old.get(f) != depends.get(f))
            return (f"stale: {', '.join(changed) or 'the cache format'} changed since it "
                    f"was computed ({path.stem})")
    return "missing: no entry was computed for these inputs with this code and data"


def get_or_compute(
    name: str,
    fn: Callable[[], R],
    inputs: Mapping,
    result_type: type[R],
    code: Sequence[str | ModuleType] = (),
    recompute: bool = False,
    root: Path = RESULTS,
    module: str | ModuleType | Path | None = None,
) -> R:
    """Return the cached result ``name`` for ``inputs``, computing it with ``fn()`` if it
    is missing, stale (other inputs, code or data) or corrupt (with a warning).

    The key covers the dependencies of the module that defines ``fn`` (or ``module``)
    and of any extra modules in ``code``. ``recompute=True`` ignores any cached file. In
    load-only mode nothing is computed: :class:`StaleResult` says what is missing.
    """
    canon = canonical(inputs)
    depends = dependencies([producer(fn, module), *code])
    key = _key(name, canon, depends)
    frozen = is_load_only(root)
    problem = "recompute was asked for"
    if not recompute or _INCREMENTAL:
        try:
            result = load(result_type, name, key, root, inputs)
            _note(name, key, root, "loaded", canon)
            return result
        except FileNotFoundError:
            problem = _why_missing(name, key, canon, depends, root)
        except ValueError as exc:
            problem = str(exc)
            if not frozen:
                warnings.warn(f"{exc}; recomputing", RuntimeWarning, stacklevel=2)
    if frozen:
        _note(name, key, root, "refused", canon)
        source = producer(fn, module)
        chapter = source if isinstance(source, str) else getattr(source, "__name__", "")
        only = chapter.removeprefix("ams.results.") if chapter.startswith("ams.results.") else ""
        raise StaleResult(
            f"cached result {name}/{key} is needed but {problem}. Load-only mode computes "
            f"nothing: run `make reproduce` (or `python -m ams reproduce {only}`) and "
            "commit data/results."
        )
    result = fn()
    if not isinstance(result, result_type):
        raise TypeError(f"{name}: fn returned {type(result).__name__}, not {result_type.__name__}")
    try:
        save(result, name, key, inputs, root, depends)
    except OSError as exc:  # a read-only or misplaced folder: keep the value, say so
        warnings.warn(f"cannot store the computed result {name}/{key} in {root} "
                      f"({type(exc).__name__}: {exc}); it is used but not kept",
                      RuntimeWarning, stacklevel=2)
    _note(name, key, root, "computed", canon)
    return result
