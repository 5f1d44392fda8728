"""Test-wide rules: the committed results in ``data/results`` are only ever loaded.

The whole test process runs in the cache's load-only mode for ``data/results``, set when
pytest starts, before any fixture of any scope: a test or fixture that needs a result
that is missing or stale fails with a message naming it (run ``make reproduce``) instead
of recomputing it silently. A test that reads committed results, directly or through a
fixture of any scope, must carry the marker ``@pytest.mark.results`` (deselect them
with ``-m "not results"``); an unmarked test that reads one fails. Results under other
roots (``tmp_path``) compute as usual.
"""

from contextlib import ExitStack

import pytest

from ams.repro import cache

COMMITTED = cache.RESULTS.resolve()
_SCOPE = ExitStack()


def pytest_configure(config: pytest.Config) -> None:
    _SCOPE.enter_context(cache.load_only(COMMITTED))


def pytest_unconfigure(config: pytest.Config) -> None:
    _SCOPE.close()


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """Tests that need no committed result run first (fast feedback), then the ``results``
    tests; each group keeps its collection order."""
    items.sort(key=lambda item: item.get_closest_marker("results") is not None)


def _check_marker(item: pytest.Item, events: list[cache.CacheEvent]) -> None:
    used = sorted({e.name for e in events if e.root.resolve() == COMMITTED})
    if used and item.get_closest_marker("results") is None:
        pytest.fail(f"{item.nodeid} reads committed results ({', '.join(used)}) "
                    "but is not marked @pytest.mark.results")


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_setup(item: pytest.Item):
    """Fixtures of every scope are set up here: what they read counts for the test."""
    with cache.record() as events:
        yield
    _check_marker(item, events)


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_call(item: pytest.Item):
    with cache.record() as events:
        yield
    _check_marker(item, events)
