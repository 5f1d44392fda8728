"""The mutation tool of ``make mutate`` (tools/mutate.py): which mutants it makes of a
module, that a mutant changes exactly one node, and its per-sub-package settings."""

import ast
import sys

import pytest

from ams.core.params import ROOT

sys.path.insert(0, str(ROOT / "tools"))
import mutate  # noqa: E402

SOURCE = '''"""A module docstring: not mutated."""

__all__ = ["f"]


def f(x: float = 2.0) -> float:
    """Its docstring: not mutated."""
    if x < 0 and not x == -1:
        raise ValueError(f"x = {x} < 0")
    y = -x * 3 + 1e-9
    return y ** 2 if True else y // 4 % 5
'''


@pytest.fixture()
def module(tmp_path):
    path = tmp_path / "m.py"
    path.write_text(SOURCE)
    return path


def test_the_mutants_of_a_module(module):
    got = sorted((m.line, m.what) for m in mutate.file_mutants(module))
    assert got == sorted([
        (6, "2.0 -> 4.0"),  # the default argument (its annotation is left alone)
        (8, "and -> or"), (8, "< -> <="), (8, "0 -> 1"), (8, "drop not"), (8, "== -> !="),
        (8, "drop unary -"), (8, "1 -> 2"),  # the raise below is not mutated
        (10, "+ -> -"), (10, "* -> /"), (10, "drop unary -"), (10, "3 -> 4"),  # 1e-9: a tolerance
        (11, "** -> *"), (11, "2 -> 3"), (11, "True -> False"), (11, "% -> //"),
        (11, "// -> /"), (11, "4 -> 5"), (11, "5 -> 6")])
    assert all(m.file == str(module) for m in mutate.file_mutants(module))


def test_a_mutant_changes_one_node(module):
    original = ast.dump(ast.parse(SOURCE))
    for m in mutate.file_mutants(module):
        new = mutate.mutated_source(m)
        assert ast.dump(ast.parse(new)) != original, m.what
        # the rest of the module is untouched: mutating the same node back is impossible,
        # but every other line keeps its text
        lines_old = ast.unparse(ast.parse(SOURCE)).splitlines()
        lines_new = new.splitlines()
        assert len(lines_old) == len(lines_new)
        assert sum(a != b for a, b in zip(lines_old, lines_new, strict=True)) == 1, m.what
    swapped = [m for m in mutate.file_mutants(module) if m.what == "< -> <="][0]
    assert "if x <= 0 and (not x == -1):" in mutate.mutated_source(swapped)


def test_every_settings_file_names_existing_tests_and_valid_equivalents():
    packages = {"top": "."} | {
        str(d.relative_to(ROOT / "ams")).replace("/", "_"): str(d.relative_to(ROOT / "ams"))
        for d in (ROOT / "ams").rglob("*") if d.is_dir() and any(d.glob("*.py"))}
    kinds: dict[tuple[str, str], set[str]] = {}  # (file, stripped line) -> its mutants
    for path in sorted(mutate.CONFIG.glob("*.toml")):
        assert path.stem in packages, f"{path.name}: no sub-package of ams by that name"
        settings = mutate.config(packages[path.stem])
        assert settings.get("tests"), f"{path.name}: no tests"
        for test in settings["tests"]:
            assert (ROOT / test.split("::")[0]).is_file(), f"{path.name}: no test file {test}"
        for e in settings.get("equivalent", []):
            assert set(e) == {"file", "source", "what", "why"} and e["why"].strip(), e
            if not any(f == e["file"] for f, _ in kinds):
                lines = [ln.strip() for ln in (ROOT / e["file"]).read_text().splitlines()]
                for m in mutate.file_mutants(ROOT / e["file"]):
                    kinds.setdefault((e["file"], lines[m.line - 1]), set()).add(m.what)
            found = kinds.get((e["file"], e["source"]))
            assert found is not None, f"{path.name}: {e['file']} has no line {e['source']!r}"
            assert e["what"] in found, f"{path.name}: no mutant {e['what']!r} of {e['source']!r}"


def test_a_failure_counts_as_stale_only_when_a_committed_result_was_refused():
    assert mutate.from_committed_result(
        "ams.repro.cache.StaleResult: cached result fem_x/abc is needed but missing")
    assert mutate.from_committed_result(
        "Failed: tests/x.py::test_y reads committed results (fem_x) but is not marked")
    # a real kill whose traceback or message merely mentions the word
    assert not mutate.from_committed_result(
        "AssertionError: assert 'except cache.StaleResult' in text")
    assert not mutate.from_committed_result("ValueError: load-only folder refused")
