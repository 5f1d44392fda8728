"""Machinery of the property tests of the public entry points (``test_fuzz_*.py``).

A table lists, per public function (or dataclass), an :class:`Entry`: a valid call and
the arguments to fuzz. An argument is named ``x`` (replaced; in an array its first entry
is replaced), ``x[i]`` (entry i of a tuple) or ``x.f`` / ``x.f.g`` (a field of a
dataclass argument, replaced with ``dataclasses.replace``). :func:`call` makes one fuzzed
call: it must either raise ``ValueError`` or ``TypeError`` whose message names the
argument, or return a result whose every number is finite, within a time bound.
:func:`uncovered` lists the public callables of some modules that a table misses.
"""

from __future__ import annotations

import dataclasses
import functools
import inspect
import signal
import warnings
from collections.abc import Callable
from contextlib import contextmanager
from types import ModuleType
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

__all__ = ["BAD", "HUGE", "VALUES", "Entry", "call", "entry_id", "entry_id_of", "table_tests",
           "public_names", "uncovered"]

#: The values every numeric argument meets, besides random ones.
BAD = (np.nan, np.inf, -np.inf, -1.0, -1e15, 0.0, 1e15, 0, -3, 2.5, "x", None, True, [], ())
#: Bound on the size of random numbers ("huge" is 1e15: beyond it, a product of two
#: legitimate inputs may overflow a double, which is not a defect of the check).
HUGE = 1e15


@dataclasses.dataclass(frozen=True)
class Entry:
    """A valid call of ``fn`` (``args``, or a function building them once) and the
    arguments to fuzz (all, if empty: see the module text for the naming); ``names``
    lists other words an error may use for an argument; ``seconds`` bounds one call;
    ``errors``: other exception classes that are a clear answer for some values (for
    example a solver's "infeasible" for a torque limit too low), if they name the
    argument too."""

    fn: Callable
    args: dict[str, Any] | Callable[[], dict[str, Any]]
    fuzz: tuple[str, ...] = ()
    names: dict[str, tuple[str, ...]] = dataclasses.field(default_factory=dict)
    seconds: float = 10.0
    errors: tuple[type[Exception], ...] = ()

    @property
    def id(self) -> str:
        return entry_id(self.fn)

    def arguments(self) -> dict[str, Any]:
        """The valid call's arguments (built on first use when given as a function)."""
        return _built(self.args) if callable(self.args) else self.args

    def targets(self) -> tuple[str, ...]:
        return self.fuzz or tuple(self.arguments())


@functools.cache
def _built(factory: Callable[[], dict[str, Any]]) -> dict[str, Any]:
    return factory()


def entry_id_of(entry: Entry) -> str:
    """The test id of an entry (:attr:`Entry.id`)."""
    return entry.id


def entry_id(fn: Callable) -> str:
    """``module.name`` of a public callable, the module without its ``ams.`` prefix."""
    return f"{fn.__module__.removeprefix('ams.')}.{fn.__name__}"


def _replace(obj: Any, path: list[str], value: Any) -> Any:
    """``obj`` with the field/entry at ``path`` replaced by ``value``."""
    head, rest = path[0], path[1:]
    if head.endswith("]"):
        name, index = head[:-1].split("[")
        seq = list(obj[name]) if isinstance(obj, dict) else list(getattr(obj, name))
        seq[int(index)] = value
        new = tuple(seq)
        head = name
    else:
        current = obj[head] if isinstance(obj, dict) else getattr(obj, head)
        if rest:
            new = _replace(current, rest, value)
        elif isinstance(current, np.ndarray) and isinstance(value, int | float) \
                and not isinstance(value, bool):
            new = current.astype(float)
            new.flat[0] = value
        else:
            new = value
    if isinstance(obj, dict):
        return {**obj, head: new}
    return dataclasses.replace(obj, **{head: new})


def _finite(result: Any, depth: int = 0) -> bool:
    """Every number in ``result`` (records, containers and, two levels deep, the
    attributes of other objects) is finite."""
    if result is None or isinstance(result, str | bool | np.bool_) or depth > 4 \
            or callable(result):
        return True
    if dataclasses.is_dataclass(result):
        return all(_finite(getattr(result, f.name), depth + 1)
                   for f in dataclasses.fields(result))
    if isinstance(result, dict):
        return all(_finite(v, depth + 1) for v in result.values())
    if isinstance(result, list | tuple):
        return all(_finite(v, depth + 1) for v in result)
    try:
        arr = np.asarray(result, dtype=float)
    except (TypeError, ValueError):
        if depth < 2 and hasattr(result, "__dict__"):
            return all(_finite(v, depth + 1) for v in vars(result).values())
        return True
    return bool(np.all(np.isfinite(arr)))


@contextmanager
def _time_limit(seconds: float):
    def stop(signum, frame):
        raise TimeoutError(f"no answer within {seconds} s")
    old = signal.signal(signal.SIGALRM, stop)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


def call(entry: Entry, target: str | None, value: Any) -> None:
    """One call of ``entry`` with ``target`` (None: the valid call) set to ``value``."""
    words = (target,) if target else ()
    if target:
        last = target.split(".")[-1].split("[")[0]
        words = (target, last, *entry.names.get(target, ()))
    with _time_limit(entry.seconds), warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            base = entry.arguments()
            args = _replace(base, target.split("."), value) if target else base
            result = entry.fn(**args)
        except (ValueError, TypeError, *entry.errors) as exc:
            assert target, f"{entry.id}: the valid call raised {exc!r}"
            assert any(w in str(exc) for w in words), (
                f"{entry.id}({target}={value!r}): the error does not name {words}: {exc!r}")
            return
    assert _finite(result), f"{entry.id}({target}={value!r}) returned a non-finite result"


VALUES = st.one_of(st.sampled_from(BAD), st.floats(-HUGE, HUGE),
                   st.integers(-10**6, 10**6))




def public_names(module: ModuleType) -> list[str]:
    """The names a module or face offers: its ``__all__`` (a face), else every name that
    does not start with an underscore."""
    names = getattr(module, "__all__", None)
    return list(names) if names is not None else [n for n in vars(module) if not n.startswith("_")]


def uncovered(modules: tuple[ModuleType, ...], table: list[Entry],
              exempt: dict[str, str]) -> list[str]:
    """Public functions and classes defined in ``modules`` without an entry in
    ``table`` or a reason in ``exempt``."""
    covered = {e.id for e in table}
    public = set()
    for module in modules:
        for name in public_names(module):
            obj = getattr(module, name)
            if (inspect.isfunction(obj) or inspect.isclass(obj)) and \
                    getattr(obj, "__module__", None) == module.__name__:
                public.add(entry_id(obj))
    return sorted(public - covered - set(exempt))


def table_tests(table: list[Entry], modules: tuple[ModuleType, ...], exempt: dict[str, str],
                examples: int = 10, ids: Callable[[Entry], str] = entry_id_of) -> tuple:
    """The three tests of a fuzz table, to assign to ``test_*`` names in its module: every
    bad value at every argument, ``examples`` random values per entry, and that every
    public callable of ``modules`` has an entry (or a reason in ``exempt``)."""
    @pytest.mark.parametrize("entry", table, ids=ids)
    def bad_values(entry: Entry) -> None:
        call(entry, None, None)
        for target in entry.targets():
            for value in BAD:
                call(entry, target, value)

    @pytest.mark.parametrize("entry", [e for e in table if e.targets()], ids=ids)
    @settings(max_examples=examples, deadline=None, derandomize=True,
              suppress_health_check=[HealthCheck.too_slow,
                                     HealthCheck.function_scoped_fixture])
    @given(data=st.data())
    def random_values(entry: Entry, data: st.DataObject) -> None:
        target = data.draw(st.sampled_from(entry.targets()))
        call(entry, target, data.draw(VALUES))

    def complete() -> None:
        missing = uncovered(modules, table, exempt)
        assert not missing, f"public functions without a fuzz entry: {missing}"

    return bad_values, random_values, complete
