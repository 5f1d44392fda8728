"""The argument checks, the file and folder checks, the angle wrap and the worker guard
on hand-picked values at their edges (each bound itself, just past it, each type)."""

import ctypes
import multiprocessing
import os
import types

import numpy as np
import pytest

from ams.core import angles, checks, files, workers
from ams.core.checks import ArgumentTypeError


def test_wrap_into_the_half_open_period():
    assert angles.wrap(0.75, 1.0) == -0.25
    assert angles.wrap(-0.5, 1.0) == -0.5
    assert angles.wrap(0.5, 1.0) == -0.5
    assert angles.wrap(2.25, 2.0) == 0.25


def test_a_long_value_is_shown_cut_to_80_characters():
    with pytest.raises(ArgumentTypeError) as exc:
        checks.check_number("x", "a" * 78)  # repr: 80 characters, shown whole
    assert str(exc.value) == f"x must be a number, got '{'a' * 78}'"
    with pytest.raises(ArgumentTypeError) as exc:
        checks.check_number("x", "a" * 79)  # 81 characters: 77 and "..."
    assert str(exc.value) == f"x must be a number, got '{'a' * 76}..."


def test_check_number_edges():
    assert checks.check_number("x", 2) == 2.0 and checks.check_number("x", np.float32(0.5)) == 0.5
    for bad in (True, "1", None, [1.0]):
        with pytest.raises(ArgumentTypeError):
            checks.check_number("x", bad)
    with pytest.raises(ValueError, match="x must be positive, got -1.0"):
        checks.check_number("x", -1.0)
    with pytest.raises(ValueError, match="must be positive, got 0"):
        checks.check_number("x", 0)
    assert checks.check_number("x", 0.0, allow_zero=True) == 0.0
    with pytest.raises(ValueError, match="x must be non-negative, got -1"):
        checks.check_number("x", -1, allow_zero=True)
    assert checks.check_number("x", -3.0, positive=False) == -3.0
    assert checks.check_number("x", 1.0, at_most=1.0) == 1.0
    with pytest.raises(ValueError, match="x must be at most 1, got 1.5"):
        checks.check_number("x", 1.5, at_most=1.0)
    with pytest.raises(ValueError, match="finite"):
        checks.check_number("x", float("inf"))


def test_check_integer_edges():
    assert checks.check_integer("n", 3.0) == 3 and checks.check_integer("n", np.int64(4)) == 4
    assert checks.check_integer("n", 2, low=2, high=2) == 2
    for bad in (True, "2"):
        with pytest.raises(ArgumentTypeError):
            checks.check_integer("n", bad)
    with pytest.raises(ValueError, match="n must be an integer, got 2.5"):
        checks.check_integer("n", 2.5)
    with pytest.raises(ValueError, match="n must be an integer, got nan"):
        checks.check_integer("n", float("nan"))
    with pytest.raises(ValueError, match=r"n must be an integer in \[2, inf\], got 1"):
        checks.check_integer("n", 1, low=2)
    with pytest.raises(ValueError, match=r"n must be an integer in \[-inf, 5\], got 6"):
        checks.check_integer("n", 6, high=5)
    assert checks.check_integer("n", -7) == -7  # no bounds
    assert checks.check_integer("order", checks.MAX_ORDER, 1, checks.MAX_ORDER) == 10**6


def test_check_choice_bool_and_instance():
    assert checks.check_choice("c", "a", ("a", "b")) == "a"
    with pytest.raises(ValueError, match=r"c must be one of \['a', 'b'\], got 'z'"):
        checks.check_choice("c", "z", ("a", "b"))
    with pytest.raises(ValueError):
        checks.check_choice("c", True, (1, 0))  # a bool is not taken for 1
    assert checks.check_choice("c", True, (True, "x")) is True
    with pytest.raises(ValueError):
        checks.check_choice("c", [1], ("a",))  # unhashable in a set: refused, not TypeError
    assert checks.check_bool("b", np.bool_(False)) is False
    with pytest.raises(ArgumentTypeError, match="b must be True or False, got 1"):
        checks.check_bool("b", 1)
    with pytest.raises(ArgumentTypeError, match="k must be a int or float, got 'x'"):
        checks.check_instance("k", "x", (int, float))
    assert checks.check_instance("k", 2, int) == 2


def test_check_vector_edges():
    assert checks.check_vector("v", [1.0, -2.0], size=2).tolist() == [1.0, -2.0]
    assert checks.check_vector("v", [3.0], min_size=1).tolist() == [3.0]
    with pytest.raises(ValueError, match=r"v must be a vector of 3 entries, got shape \(2,\)"):
        checks.check_vector("v", [1.0, 2.0], size=3)
    with pytest.raises(ValueError, match=r"at least 3 entries, got shape \(2,\)"):
        checks.check_vector("v", [1.0, 2.0], min_size=3)
    with pytest.raises(ValueError, match=r"shape \(1, 2\)"):
        checks.check_vector("v", [[1.0, 2.0]])
    assert checks.check_vector("v", [2.0, -2.0], bound=2.0).tolist() == [2.0, -2.0]
    with pytest.raises(ValueError, match=r"within \+-2, got a largest \|value\| of 2.5"):
        checks.check_vector("v", [1.0, -2.5], bound=2.0)
    with pytest.raises(ValueError, match="non-negative"):
        checks.check_vector("v", [1.0, -1.0], non_negative=True)
    assert checks.check_finite("v", [0.0, 1.0], non_negative=True).tolist() == [0.0, 1.0]


def test_check_sequence_edges():
    assert checks.check_sequence("s", (1, 2), int, min_size=2) == [1, 2]
    with pytest.raises(ArgumentTypeError, match="s must be a list or tuple"):
        checks.check_sequence("s", "ab", str)
    with pytest.raises(ValueError, match="s must hold at least 2 entries, got 1"):
        checks.check_sequence("s", [1], int, min_size=2)
    with pytest.raises(ArgumentTypeError, match=r"s\[1\] must be a int"):
        checks.check_sequence("s", [1, "x"], int)


def test_an_output_folder_may_be_new_under_a_writable_folder(tmp_path):
    deep = tmp_path / "a" / "b"
    assert files.check_output_folder("--out", deep) == deep
    (tmp_path / "f").write_text("")
    with pytest.raises(ValueError, match="is a file, not a folder"):
        files.check_output_folder("--out", tmp_path / "f")
    with pytest.raises(ValueError, match="which is a file"):
        files.check_output_folder("--out", tmp_path / "f" / "sub")


def _armed_twice(conn) -> None:
    conn.send((workers.die_with_parent(), workers.die_with_parent(), os.getpid()))
    conn.close()


def test_a_worker_arms_its_parent_death_signal_once_and_the_main_process_not_at_all():
    assert workers.die_with_parent() is False  # the main process has no parent to follow
    ctx = multiprocessing.get_context("fork")
    here, there = ctx.Pipe()
    child = ctx.Process(target=_armed_twice, args=(there,))
    child.start()
    first, second, pid = here.recv()
    child.join(10)
    assert (first, second) == (True, True) and child.exitcode == 0 and pid == child.pid


def test_arming_in_this_process_as_if_it_were_a_worker(monkeypatch):
    """The same in this process, with a stand-in for its multiprocessing parent (its real
    parent); the parent-death signal is cleared again afterwards."""
    parent = types.SimpleNamespace(pid=os.getppid())
    monkeypatch.setattr(workers.multiprocessing, "parent_process", lambda: parent)
    try:
        assert workers.die_with_parent() is True
        assert workers.die_with_parent() is True  # already armed: at once
    finally:
        ctypes.CDLL(None).prctl(workers.PR_SET_PDEATHSIG, 0, 0, 0, 0)
