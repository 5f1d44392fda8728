"""Packaging: ``pyproject.toml`` declares every distribution the package imports.

Read statically from the ``import`` statements of every module of ``ams`` (imports inside
functions included): each third-party module maps to its distribution (through the
installed metadata) and that distribution must be a dependency of the project, or of one
of its optional extras. An extra's module may only be imported inside a function (so that
``import ams...`` works without it), and the module that does so names the extra in the
error it raises when the module is missing.
"""

from __future__ import annotations

import ast
import importlib.metadata
import re
import sys
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "ams"


def _name(requirement: str) -> str:
    """The normalised distribution name of a requirement string (PEP 503)."""
    return re.sub(r"[-_.]+", "-", re.split(r"[\s\[<>=!~;]", requirement, maxsplit=1)[0]).lower()


def _declared() -> tuple[set[str], dict[str, str]]:
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    required = {_name(r) for r in project["dependencies"]}
    extras = {_name(r): extra for extra, reqs in project["optional-dependencies"].items()
              for r in reqs if not r.startswith("ams[")}
    return required, extras


def _imports() -> dict[str, list[tuple[Path, bool]]]:
    """Top-level module name -> [(file, imported at module level)]."""
    found: dict[str, list[tuple[Path, bool]]] = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        tree = ast.parse(path.read_text())
        top_level = {id(n) for n in tree.body}
        top_level |= {id(n) for t in tree.body if isinstance(t, ast.If | ast.Try)
                      for n in ast.walk(t)}
        for node in ast.walk(tree):
            names: list[str] = []
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and not node.level and node.module:
                names = [node.module]
            for name in names:
                found.setdefault(name.split(".")[0], []).append((path, id(node) in top_level))
    return found


def _third_party() -> dict[str, list[tuple[Path, bool]]]:
    stdlib = set(sys.stdlib_module_names) | {"__future__", "ams"}
    return {m: uses for m, uses in _imports().items() if m not in stdlib}


def test_every_imported_distribution_is_declared() -> None:
    required, extras = _declared()
    dists = importlib.metadata.packages_distributions()
    missing = []
    for module in sorted(_third_party()):
        names = {_name(d) for d in dists.get(module, [])}
        assert names, f"{module} is imported by ams but not installed"
        if not names & (required | set(extras)):
            missing.append(f"{module} ({', '.join(sorted(names))})")
    assert not missing, f"imported but not declared in pyproject.toml: {missing}"


def test_optional_modules_are_imported_lazily_and_name_their_extra() -> None:
    _, extras = _declared()
    dists = importlib.metadata.packages_distributions()
    for module, uses in sorted(_third_party().items()):
        extra = next((extras[n] for n in map(_name, dists.get(module, [])) if n in extras), None)
        if extra is None:
            continue
        for path, at_module_level in uses:
            assert not at_module_level, f"{path.name} imports optional {module} at import time"
            assert f"ams[{extra}]" in path.read_text(), \
                f"{path.name} does not name the extra ams[{extra}] for {module}"


def test_declared_requirements_are_pinned() -> None:
    """Every declared dependency is pinned in requirements.txt (the Makefile installs
    the pins, then the package without its dependencies)."""
    required, extras = _declared()
    pins = {_name(line) for line in (ROOT / "requirements.txt").read_text().splitlines()
            if line.strip() and not line.startswith("#")}
    unpinned = sorted((required | set(extras)) - pins)
    assert not unpinned, f"declared in pyproject.toml but not pinned: {unpinned}"


@pytest.mark.parametrize("requirement", ["scikit-fem>=8", "PyNomadBBO", "import_linter[x]"])
def test_requirement_names_are_normalised(requirement: str) -> None:
    assert _name(requirement) == {"scikit-fem>=8": "scikit-fem", "PyNomadBBO": "pynomadbbo",
                                  "import_linter[x]": "import-linter"}[requirement]
