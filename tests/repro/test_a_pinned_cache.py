"""The result cache's rules on small entries in a temporary folder: which roots are
load-only, what a refused lookup says, which stored entries are rewritten, that nothing
is ever unpickled, and the key's form.

Named to run before test_cache.py: a mutation run stops at a mutant's first failing test
and does not count a failure whose report names the cache's refusal error; so these tests
catch every exception (:func:`outcome`) and assert on plain text."""

import dataclasses
import hashlib
import io
import json
import warnings

import numpy as np
import pytest

from ams.repro import cache, dependencies

LOADED: list[int] = []  # appended to when a Probe is unpickled


class Probe:
    """An object whose unpickling is seen (it has a state, so pickle restores it)."""

    def __init__(self):
        self.flag = 1

    def __setstate__(self, state):
        LOADED.append(1)


@dataclasses.dataclass
class Result:
    x: np.ndarray
    value: float


def compute(value=1.5):
    return Result(x=np.arange(4.0), value=value)


def outcome(f, *args, **kwargs):
    """``f(...)``'s value, or the text ``"<builtin base of the error>: <message>"``."""
    try:
        return f(*args, **kwargs)
    except Exception as exc:  # noqa: BLE001 - named below by its builtin base
        base = next(c for c in type(exc).__mro__ if c.__module__ == "builtins")
        return f"{base.__name__}: {exc}"


def test_load_only_scopes(tmp_path, monkeypatch):
    monkeypatch.delenv(cache.LOAD_ONLY_ENV, raising=False)
    other = tmp_path / "other"
    assert not cache.is_load_only(tmp_path)
    with cache.load_only(tmp_path):
        assert cache.is_load_only(tmp_path) and not cache.is_load_only(other)
    assert not cache.is_load_only(tmp_path)
    with cache.load_only():
        assert cache.is_load_only(other)
    for value, frozen in (("1", True), (" Yes ", True), ("true", True), ("0", False), ("", False)):
        monkeypatch.setenv(cache.LOAD_ONLY_ENV, value)
        assert cache.is_load_only(other) is frozen, value


def test_incremental_and_recorders_nest():
    with cache.incremental(), cache.record() as outer:
        with cache.record() as inner:
            pass
        assert outer == [] and inner == []


def test_canonical_forms():
    @dataclasses.dataclass(frozen=True)
    class P:
        a: int
        b: tuple

    assert cache.canonical(P(1, (2.5, "x"))) == {"__type__": "P", "a": 1, "b": [2.5, "x"]}
    assert cache.canonical({2: np.int64(3), "1": float("nan")}) == {"1": "nan", "2": 3}
    assert cache.canonical(np.array([[1, 2]])) == {"__array__": "<i8", "shape": [1, 2],
                                                   "data": [1, 2]}
    long = list(range(cache.LARGE + 1))
    assert cache.canonical(long) == {"__sha256__": hashlib.sha256(
        json.dumps(long).encode()).hexdigest(), "length": cache.LARGE + 1}
    assert cache.canonical(long[:-1]) == long[:-1]
    assert outcome(cache.canonical, P).startswith("TypeError: cannot hash an input of type")


def test_the_key_is_20_hex_digits_and_follows_name_inputs_and_code():
    k = outcome(cache.cache_key, "r", {"a": 1}, "ams.core.angles")
    assert len(k) == 20 and int(k, 16) >= 0
    assert k == cache.cache_key("r", {"a": 1}, "ams.core.angles")
    assert k != cache.cache_key("s", {"a": 1}, "ams.core.angles")
    assert k != cache.cache_key("r", {"a": 2}, "ams.core.angles")
    assert k != cache.cache_key("r", {"a": 1}, "ams.core.checks")


def _entry(tmp_path, value=1.5, key="k"):
    cache.save(compute(value), "r", key, {"a": 1}, tmp_path)
    return tmp_path / "r" / f"{key}.npz", tmp_path / "r" / f"{key}.json"


def _reseal(json_path, npz_bytes):
    """Rewrite the ``.json`` so that it vouches for ``npz_bytes`` (a consistent entry)."""
    meta = json.loads(json_path.read_text())
    meta["npz_sha256"] = hashlib.sha256(npz_bytes).hexdigest()
    body = {k: v for k, v in meta.items() if k != "sha256"}
    meta["sha256"] = hashlib.sha256(json.dumps(body, sort_keys=True).encode()).hexdigest()
    json_path.write_text(json.dumps(meta))


def test_a_missing_half_is_missing_not_corrupt(tmp_path):
    npz, js = _entry(tmp_path)
    assert cache.load(Result, "r", "k", tmp_path).value == 1.5
    js.unlink()
    assert outcome(cache.load, Result, "r", "k", tmp_path) == \
        "FileNotFoundError: no cached result r/k"


def test_an_object_array_is_never_unpickled(tmp_path):
    npz, js = _entry(tmp_path)
    buffer = io.BytesIO()
    np.savez(buffer, x=np.array([Probe()], dtype=object))
    npz.write_bytes(buffer.getvalue())
    _reseal(js, buffer.getvalue())
    LOADED.clear()
    text = outcome(cache.load, Result, "r", "k", tmp_path)
    assert text.startswith("ValueError: cached result r/k is corrupt") and "allow_pickle" in text
    cache.save(compute(), "r", "k", {"a": 1}, tmp_path)  # compares with the stored entry
    assert LOADED == []
    assert cache.load(Result, "r", "k", tmp_path).x.dtype == float  # rewritten


def test_an_entry_is_kept_only_if_sound_and_equal(tmp_path):
    npz, js = _entry(tmp_path)
    npz.write_bytes(npz.read_bytes()[:-8])  # damaged: no longer its hash
    cache.save(compute(), "r", "k", {"a": 1}, tmp_path)
    assert cache.load(Result, "r", "k", tmp_path).value == 1.5  # rewritten
    cache.save(compute(2.5), "r", "k", {"a": 1}, tmp_path)  # other numbers, same key
    assert cache.load(Result, "r", "k", tmp_path).value == 2.5
    before = js.read_bytes()
    cache.save(compute(2.5), "r", "k", {"a": 1}, tmp_path)  # the same numbers: kept
    assert js.read_bytes() == before


def test_a_refusal_says_which_file_changed(tmp_path):
    deps = dependencies.dependencies(["ams.core.angles"])
    old = {**deps, "ams/core/angles.py": "0" * 64}
    cache.save(compute(), "r", "old", {"a": 1}, tmp_path, depends=old)
    with cache.load_only(tmp_path):
        text = outcome(cache.get_or_compute, "r", compute, {"a": 1}, Result, root=tmp_path,
                       module="ams.core.angles")
    assert text.startswith("LookupError: cached result r/") and "make reproduce" in text
    assert "stale: ams/core/angles.py changed since it was computed (old)" in text
    other = tmp_path / "other"
    cache.save(compute(), "r", "older", {"a": 1}, other, depends=deps)
    meta = json.loads((other / "r" / "older.json").read_text())
    (other / "r" / "older.json").write_text(json.dumps({**meta, "format": 1}))
    cache.save(compute(), "r", "third", {"a": 2}, other, depends=deps)  # other inputs
    with cache.load_only(other):
        text = outcome(cache.get_or_compute, "r", compute, {"a": 1}, Result, root=other,
                       module="ams.core.angles")
    assert f"stale: cache format 1 (older), now {cache.FORMAT}" in text
    with cache.load_only(other):
        text = outcome(cache.get_or_compute, "r", compute, {"a": 3}, Result, root=other,
                       module="ams.core.angles")
    assert "missing: no entry was computed for these inputs" in text


def test_an_unstorable_result_warns_at_the_caller(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("")
    producer = tmp_path / "producer.py"  # a producing module of one line: a tiny key
    producer.write_text("x = 1\n")
    with pytest.warns(RuntimeWarning, match="cannot store the computed result r/") as rec:
        got = cache.get_or_compute("r", compute, {"a": 1}, Result, root=blocker,
                                   module=producer)
    assert got.value == 1.5
    assert rec[0].filename == __file__  # stacklevel: the line that asked for the result


def test_a_computed_result_of_its_type_is_returned_and_another_refused(tmp_path):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        got = outcome(cache.get_or_compute, "r", compute, {"a": 1}, Result, root=tmp_path)
    assert isinstance(got, Result) and got.value == 1.5
    text = outcome(cache.get_or_compute, "s", lambda: 3.0, {}, Result, root=tmp_path,
                   module="ams.core.angles")
    assert text == "TypeError: s: fn returned float, not Result"
