"""Content-addressed cache of computed results in ``data/results``.

A result is a plain dataclass whose fields are numpy arrays or JSON-able values
(numbers, strings, booleans, lists, dicts, None). It is stored as two files,
``data/results/<name>/<key>.npz`` (the arrays) and ``<key>.json`` (the other
fields, the inputs that made it and provenance). The key is a hash of the
result's name, its inputs and the source code of the modules that compute it, so
a change of model or input never shows a stale result: it is recomputed. A file
that cannot be read, or whose content does not match its key, is recomputed with
a warning. No pickle is used anywhere: ``np.load(..., allow_pickle=False)``.
"""

from __future__ import annotations

import dataclasses
import hashlib
import inspect
import json
import math
import os
import tempfile
import time
import warnings
from collections.abc import Callable, Mapping, Sequence
from functools import lru_cache
from pathlib import Path
from types import ModuleType
from typing import Any, TypeVar

import numpy as np

from .params import DATA

RESULTS = DATA / "results"
FORMAT = 1

R = TypeVar("R")


def canonical(obj: Any) -> Any:
    """A JSON-able, canonical form of ``obj`` for hashing: dataclasses become dicts,
    arrays lists, tuples lists, floats keep their full ``repr`` precision."""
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
        return [canonical(v) for v in obj]
    if isinstance(obj, bool | None | str):
        return obj
    if isinstance(obj, int | np.integer):
        return int(obj)
    if isinstance(obj, float | np.floating):
        value = float(obj)
        return repr(value) if not math.isfinite(value) else value
    raise TypeError(f"cannot hash an input of type {type(obj).__name__}: {obj!r}")


@lru_cache(maxsize=256)
def _source(name: str, path: str | None, mtime: float, module: ModuleType) -> str:
    return inspect.getsource(module)


def code_fingerprint(modules: Sequence[ModuleType]) -> str:
    """SHA-256 of the source of the given modules (sorted by name). Each module's source
    is read once and again only when its file changes."""
    h = hashlib.sha256()
    for mod in sorted(modules, key=lambda m: m.__name__):
        path = getattr(mod, "__file__", None)
        mtime = os.path.getmtime(path) if path and os.path.exists(path) else -1.0
        h.update(mod.__name__.encode())
        h.update(_source(mod.__name__, path, mtime, mod).encode())
    return h.hexdigest()


def cache_key(name: str, inputs: Mapping, code: Sequence[ModuleType]) -> str:
    """The key of a result: hash of its name, canonical inputs and code fingerprint."""
    payload = json.dumps(
        {"name": name, "inputs": canonical(inputs), "code": code_fingerprint(code),
         "format": FORMAT},
        sort_keys=True,
    )
    return hashlib.sha256(payload.encode()).hexdigest()[:20]


def _paths(name: str, key: str, root: Path) -> tuple[Path, Path]:
    folder = root / name
    return folder / f"{key}.npz", folder / f"{key}.json"


def save(result: Any, name: str, key: str, inputs: Mapping, root: Path = RESULTS) -> None:
    """Write a result dataclass to ``<root>/<name>/<key>.npz`` and ``.json`` atomically."""
    if not dataclasses.is_dataclass(result):
        raise TypeError("a cached result must be a dataclass instance")
    arrays: dict[str, np.ndarray] = {}
    scalars: dict[str, Any] = {}
    for f in dataclasses.fields(result):
        value = getattr(result, f.name)
        if isinstance(value, np.ndarray):
            if value.dtype == object:
                raise TypeError(f"field {f.name!r} is an object array; store plain arrays")
            arrays[f.name] = value
        else:
            scalars[f.name] = canonical(value)
    npz_path, json_path = _paths(name, key, root)
    npz_path.parent.mkdir(parents=True, exist_ok=True)
    meta = {
        "format": FORMAT,
        "name": name,
        "key": key,
        "type": type(result).__name__,
        "inputs": canonical(inputs),
        "fields": scalars,
        "arrays": sorted(arrays),
        "created": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
    }
    for path, writer in (
        (npz_path, lambda fh: np.savez_compressed(fh, **arrays)),
        (json_path, lambda fh: fh.write(json.dumps(meta, indent=1).encode())),
    ):
        fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".tmp")
        with os.fdopen(fd, "wb") as fh:
            writer(fh)
        os.replace(tmp, path)


def load(result_type: type[R], name: str, key: str, root: Path = RESULTS) -> R:
    """Read a result written by ``save``; raise ``ValueError`` if missing or corrupt."""
    npz_path, json_path = _paths(name, key, root)
    if not (npz_path.exists() and json_path.exists()):
        raise FileNotFoundError(f"no cached result {name}/{key}")
    try:
        meta = json.loads(json_path.read_text())
        if meta.get("key") != key or meta.get("format") != FORMAT:
            raise ValueError("key or format mismatch")
        with np.load(npz_path, allow_pickle=False) as npz:
            arrays = {k: npz[k] for k in npz.files}
        names = {f.name for f in dataclasses.fields(result_type)}
        values = {**meta["fields"], **arrays}
        if set(values) != names:
            raise ValueError(f"fields {sorted(values)} do not match {sorted(names)}")
        return result_type(**values)
    except (ValueError, KeyError, TypeError, OSError, json.JSONDecodeError) as exc:
        raise ValueError(f"cached result {name}/{key} is corrupt: {exc}") from exc


def get_or_compute(
    name: str,
    fn: Callable[[], R],
    inputs: Mapping,
    result_type: type[R],
    code: Sequence[ModuleType] = (),
    recompute: bool = False,
    root: Path = RESULTS,
) -> R:
    """Return the cached result ``name`` for ``inputs``, computing it with ``fn()`` if
    it is missing, stale (other inputs or code) or corrupt (with a warning).

    ``code`` lists the modules whose source the result depends on; their text is
    part of the key. ``recompute=True`` ignores any cached file.
    """
    key = cache_key(name, inputs, code)
    if not recompute:
        try:
            return load(result_type, name, key, root)
        except FileNotFoundError:
            pass
        except ValueError as exc:
            warnings.warn(f"{exc}; recomputing", RuntimeWarning, stacklevel=2)
    result = fn()
    if not isinstance(result, result_type):
        raise TypeError(f"{name}: fn returned {type(result).__name__}, not {result_type.__name__}")
    save(result, name, key, inputs, root)
    return result

