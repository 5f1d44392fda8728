"""A stand-in for the result cache: the chapter modules' scorecard rows and tables are
pinned on small hand-made results, without a recompute and without reading a committed
result. ``fake_cache`` replaces :func:`ams.repro.cache.get_or_compute`: each call is
recorded (name, inputs, code, recompute) and answered from ``fake_cache.results``
(name -> object, or a callable of the inputs), or by running the compute function when
``fake_cache.run`` is set (for code whose solvers a test has replaced)."""

from __future__ import annotations

from types import SimpleNamespace

import pytest

from ams.repro import cache


class FakeCache:
    def __init__(self) -> None:
        self.calls: list[SimpleNamespace] = []
        self.results: dict = {}
        self.run = False

    def __call__(self, name, fn, inputs, result_type, code=(), recompute=False, **kw):
        self.calls.append(SimpleNamespace(name=name, fn=fn, inputs=inputs, type=result_type,
                                          code=code, recompute=recompute))
        if self.run:
            return fn()
        r = self.results[name]
        return r(inputs) if callable(r) else r

    def named(self, name: str) -> list[SimpleNamespace]:
        return [c for c in self.calls if c.name == name]


@pytest.fixture
def fake_cache(monkeypatch) -> FakeCache:
    fake = FakeCache()
    monkeypatch.setattr(cache, "get_or_compute", fake)
    return fake
