"""``reproduce`` never loses a result: it removes only the entries it replaced (same
result name and inputs, older key), never another process's entries, even when a sweep
writes into the same folder at the same time; the user's caches live outside
``data/results``. Every cache lives in a temporary folder; the chapters are stand-ins."""

from __future__ import annotations

import dataclasses
import json
import os
import subprocess
import sys
import time
import types
import warnings
from pathlib import Path

import numpy as np
import pytest

from ams.__main__ import main
from ams.core.params import ROOT
from ams.repro import cache
from ams.repro import reproduce as repro

SWEEP = ["sweep", "--theta-init", "3.0,3.3,3.6", "--spring", "none", "--revolutions", "2",
         "--starts", "2", "--quiet"]


@dataclasses.dataclass
class Value:
    x: np.ndarray


def _chapter(monkeypatch, name: str, body) -> None:
    """Register a stand-in chapter module ``name`` whose ``reproduce()`` is ``body``."""
    module = types.ModuleType(name)
    module.reproduce = body  # type: ignore[attr-defined]
    monkeypatch.setitem(sys.modules, name, module)
    monkeypatch.setattr(repro, "result_modules", lambda: [name])


@pytest.fixture(autouse=True)
def _own_user_cache(tmp_path, monkeypatch):
    """The run-time record of ``reproduce`` goes to a temporary user cache."""
    monkeypatch.setenv(cache.CACHE_DIR_ENV, str(tmp_path / "user"))


def _entries(folder: Path) -> set[str]:
    return {p.stem for p in folder.glob("*.json")}


def test_a_sweep_and_a_reproduce_at_once_lose_nothing(tmp_path, monkeypatch, capsys):
    root = tmp_path / "cache"
    sweep = subprocess.Popen([sys.executable, "-m", "ams", *SWEEP, "--cache", str(root),
                              "--out", str(tmp_path / "out")], cwd=ROOT,
                             stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)

    def chapter() -> None:
        # A chapter result in the sweep's own folder, computed while the sweep writes.
        cache.get_or_compute("sweep_point", lambda: Value(np.arange(3.0)), {"mine": 1}, Value,
                             root=root, module="ams.core.angles")
        deadline = time.monotonic() + 120
        while sweep.poll() is None and time.monotonic() < deadline:
            time.sleep(0.05)

    _chapter(monkeypatch, "stand_in_chapter", chapter)
    removed = repro.reproduce(root=root, everything=True)  # a run of every chapter
    assert sweep.wait(timeout=60) == 0, sweep.stderr.read() if sweep.stderr else ""
    assert removed == []
    assert len(_entries(root / "sweep_point")) == 4  # three sweep points and the chapter's
    capsys.readouterr()
    # Every sweep point is still valid: a second sweep solves nothing.
    assert main([*SWEEP, "--cache", str(root), "--out", str(tmp_path / "out2")]) == 0
    assert "(0 solved, 3 from the cache" in capsys.readouterr().out


def test_reproduce_removes_only_what_it_replaced(tmp_path, monkeypatch):
    root = tmp_path / "cache"
    # The same result of the same inputs made by other ("older") code, another result of
    # other inputs, and a foreign file.
    cache.get_or_compute("r", lambda: Value(np.zeros(2)), {"a": 1}, Value, root=root,
                         module="ams.core.angles")
    cache.get_or_compute("r", lambda: Value(np.ones(2)), {"a": 2}, Value, root=root,
                         module="ams.core.angles")
    (root / "r" / "notes.txt").write_text("mine")
    old = _entries(root / "r")
    time.sleep(0.05)

    def chapter() -> None:
        cache.get_or_compute("r", lambda: Value(np.full(2, 3.0)), {"a": 1}, Value, root=root,
                             module="ams.core.backend")

    _chapter(monkeypatch, "stand_in_chapter", chapter)
    removed = repro.reproduce(root=root, everything=True)
    (replaced,) = {p.stem for p in removed}
    assert {p.suffix for p in removed} == {".npz", ".json"}
    new = _entries(root / "r")
    assert replaced in old and replaced not in new and len(new) == 2  # other inputs kept
    assert (root / "r" / "notes.txt").read_text() == "mine"
    # --prune removes what no chapter read (written before the run), foreign files kept.
    removed = repro.reproduce(root=root, everything=True, prune=True)
    assert len(_entries(root / "r")) == 1 and len(removed) == 2
    assert (root / "r" / "notes.txt").exists()


def test_user_caches_live_outside_data_results(tmp_path, monkeypatch):
    monkeypatch.delenv(cache.CACHE_DIR_ENV, raising=False)
    assert cache.RESULTS not in cache.user_cache().parents
    assert cache.user_cache() != cache.RESULTS
    monkeypatch.setenv(cache.CACHE_DIR_ENV, str(tmp_path / "mine"))
    assert cache.user_cache() == tmp_path / "mine"
    from ams.adaptive import cli

    parser = __import__("argparse").ArgumentParser()
    cli.add_parser(parser.add_subparsers())
    args = parser.parse_args(["sweep"])
    assert args.cache is None  # resolved to user_cache() when run, never data/results
    import inspect

    from ams.adaptive import envelope, sweep
    from ams.design import run

    for fn in (sweep.run, envelope.size_amplitude, run.run_design):
        assert inspect.signature(fn).parameters["root"].default is None, fn


def test_a_result_that_cannot_be_stored_is_still_returned(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    with pytest.warns(RuntimeWarning, match="cannot store.*used but not kept"):
        out = cache.get_or_compute("r", lambda: Value(np.arange(2.0)), {"a": 1}, Value,
                                   root=blocker / "under")
    assert np.array_equal(out.x, [0.0, 1.0])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert cache.get_or_compute("r", lambda: Value(np.arange(2.0)), {"a": 1}, Value,
                                    root=tmp_path / "ok").x.size == 2


def test_reproduce_says_how_long_a_chapter_took_before_it_starts(tmp_path, monkeypatch,
                                                                 capsys):
    root = tmp_path / "cache"
    calls = []

    def chapter() -> None:
        calls.append(1)
        cache.get_or_compute("t", lambda: Value(np.zeros(1)), {"n": len(calls)}, Value,
                             root=root, module="ams.core.angles")
        time.sleep(0.2)

    _chapter(monkeypatch, "stand_in_chapter", chapter)
    repro.reproduce(root=root)
    first = capsys.readouterr().out
    assert "no earlier time on this machine" in first
    record = Path(os.environ[cache.CACHE_DIR_ENV]) / "reproduce_times.json"
    recorded = json.loads(record.read_text())["stand_in_chapter"]
    assert 0.2 <= recorded < 30
    repro.reproduce(root=root)  # computes again (new inputs): the estimate is printed first
    out = capsys.readouterr().out
    assert out.index("took") < out.index("== reproduce")
    assert f"up to {recorded / 60:.1f} min" in out
