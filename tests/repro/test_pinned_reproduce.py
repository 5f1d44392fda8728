"""``reproduce`` on stand-in chapters in a temporary cache: which chapters run, which
entries it removes (only the replaced one, by its inputs; nothing written at or after
the start), what each line says, and where the time record goes."""

import dataclasses
import json
import os
import sys
import types

import numpy as np
import pytest

from ams.repro import cache
from ams.repro import reproduce as repro
from ams.repro import scorecard as sc

START = 1_000_000_000.0  # the run's start, time.time() (exact in a float and in ns)


@dataclasses.dataclass
class Value:
    x: np.ndarray


@pytest.fixture(autouse=True)
def user_cache(tmp_path, monkeypatch):
    folder = tmp_path / "a" / "b" / "user"  # its parents do not exist yet
    monkeypatch.setenv(cache.CACHE_DIR_ENV, str(folder))
    return folder


def chapters(monkeypatch, **bodies):
    """Stand-in chapter modules ``name -> reproduce()``; the known ones, in this order."""
    for name, body in bodies.items():
        module = types.ModuleType(name)
        module.reproduce = body  # type: ignore[attr-defined]
        monkeypatch.setitem(sys.modules, name, module)
    monkeypatch.setattr(repro, "result_modules", lambda: list(bodies))


def put(root, inputs, value, module, mtime):
    """A stored entry of result ``r``; returns its key (file stem)."""
    cache.get_or_compute("r", lambda: Value(np.full(2, value)), inputs, Value, root=root,
                         module=module)
    key = cache.cache_key("r", inputs, module)
    for suffix in (".npz", ".json"):
        os.utime(root / "r" / f"{key}{suffix}", (mtime, mtime))
    return key


def test_only_the_named_chapters_run_and_an_unknown_one_is_refused_first(monkeypatch, capsys):
    ran = []
    chapters(monkeypatch, one=lambda: ran.append("one"), two=lambda: ran.append("two"))
    with pytest.raises(ValueError, match=r"unknown chapter module\(s\) \['three'\]"):
        repro.reproduce(["two", "three"])
    assert ran == []
    repro.reproduce(["two"])
    assert ran == ["two"]
    repro.reproduce()
    assert ran == ["two", "one", "two"]


def test_it_removes_the_replaced_entry_by_its_inputs(tmp_path, monkeypatch):
    root = tmp_path / "cache"
    old = put(root, {"a": 1}, 0.0, "ams.core.angles", START - 10)  # older code, same inputs
    other = put(root, {"a": 2}, 1.0, "ams.core.angles", START - 10)  # other inputs
    at_start = put(root, {"a": 1}, 5.0, "ams.core.checks", START)  # written as the run began
    monkeypatch.setattr(repro.time, "time", lambda: START)
    chapters(monkeypatch, ch=lambda: cache.get_or_compute(
        "r", lambda: Value(np.full(2, 3.0)), {"a": 1}, Value, root=root,
        module="ams.core.backend"))
    removed = repro.reproduce(root=root)
    assert sorted(p.name for p in removed) == [f"{old}.json", f"{old}.npz"]
    assert {p.stem for p in (root / "r").glob("*.json")} == {
        other, at_start, cache.cache_key("r", {"a": 1}, "ams.core.backend")}


def test_a_loaded_result_replaces_nothing(tmp_path, monkeypatch, capsys):
    root = tmp_path / "cache"
    old = put(root, {"a": 1}, 0.0, "ams.core.angles", START - 10)
    put(root, {"a": 1}, 3.0, "ams.core.backend", START - 5)  # the current entry: loaded
    monkeypatch.setattr(repro.time, "time", lambda: START)

    def chapter():
        cache.get_or_compute("r", lambda: Value(np.full(2, 3.0)), {"a": 1}, Value, root=root,
                             module="ams.core.backend")
        for name in ("q", "s"):
            cache.get_or_compute(name, lambda: Value(np.zeros(1)), {"b": 1}, Value, root=root,
                                 module="ams.core.angles")

    chapters(monkeypatch, ch=chapter)
    assert repro.reproduce(["ch"], root=root) == []
    assert (root / "r" / f"{old}.json").exists()
    out = capsys.readouterr().out
    assert "   2 computed (q, s), 1 loaded, " in out


def test_prune_removes_unread_files_written_before_the_start_only(tmp_path, monkeypatch,
                                                                  capsys):
    root = tmp_path / "cache"
    before = put(root, {"a": 2}, 1.0, "ams.core.angles", START - 10)
    at_start = put(root, {"a": 3}, 1.0, "ams.core.angles", START)
    monkeypatch.setattr(repro.time, "time", lambda: START)
    chapters(monkeypatch, ch=lambda: cache.get_or_compute(
        "r", lambda: Value(np.zeros(2)), {"a": 1}, Value, root=root, module="ams.core.angles"))
    repro.reproduce(root=root)
    assert "kept 2 cached files no chapter read" in capsys.readouterr().out
    removed = repro.reproduce(root=root, prune=True)
    assert sorted(p.name for p in removed) == [f"{before}.json", f"{before}.npz"]
    assert (root / "r" / f"{at_start}.json").exists()


def test_the_time_record_and_the_estimate_lines(user_cache, monkeypatch, capsys):
    chapters(monkeypatch, one=lambda: None, two=lambda: None)
    record = user_cache / "reproduce_times.json"
    repro.reproduce()
    assert "reproduce: " not in capsys.readouterr().out  # no earlier time of any chapter
    record.parent.mkdir(parents=True)
    record.write_text(json.dumps({"one": 120.0}))
    repro.reproduce()
    out = capsys.readouterr().out
    assert ("reproduce: 2 chapter(s); recomputing all of them took 2.0 min the last time "
            "on this machine (1 without an earlier time); valid cached results load in "
            "seconds\n") in out
    record.write_text(json.dumps({"one": 120.0, "two": 60.0}))
    repro.reproduce()
    assert ("took 3.0 min the last time on this machine; valid cached results load in "
            "seconds\n") in capsys.readouterr().out


def test_a_chapter_that_computes_is_timed_into_a_new_folder(tmp_path, user_cache, monkeypatch):
    root = tmp_path / "cache"
    chapters(monkeypatch, ch=lambda: cache.get_or_compute(
        "r", lambda: Value(np.zeros(1)), {"a": 1}, Value, root=root, module="ams.core.angles"))
    repro.reproduce(root=root)
    times = json.loads((user_cache / "reproduce_times.json").read_text())
    assert list(times) == ["ch"] and times["ch"] >= 0
    chapters(monkeypatch, more=lambda: cache.get_or_compute(
        "r", lambda: Value(np.zeros(1)), {"a": 2}, Value, root=root, module="ams.core.angles"))
    repro.reproduce(root=root)  # the folder exists now: the record grows
    assert sorted(json.loads((user_cache / "reproduce_times.json").read_text())) == [
        "ch", "more"]


def test_a_row_is_frozen():
    row = sc.Row("a.x", "d", 1.0, 2.0, "N m", "s", "t", "ok", "paper", "result")
    with pytest.raises(dataclasses.FrozenInstanceError):
        row.ours = 3.0  # type: ignore[misc]
