"""The public surface of ams: each sub-package states it in its face (the ``__all__`` of
its ``__init__``; no other module has one), every public function and class of every
module has a docstring that names its units, no private name is used outside its own
module (not by the tests, the benches or the book either), and the API chapter
documents every face and every chapter's results module."""

from __future__ import annotations

import ast
import importlib
import importlib.util
import inspect
import pkgutil
import re
from pathlib import Path

import pytest

import ams

ROOT = Path(ams.__file__).resolve().parent.parent
MODULES = sorted(m.name for m in pkgutil.walk_packages(ams.__path__, "ams."))
#: Modules of plumbing (storage, checks, book helpers, orchestration) and unitless
#: maths: their docstrings need not name a unit. Every other module models physics.
PLUMBING = ("ams.__main__", "ams.core.backend", "ams.repro.cache", "ams.core.checks",
            "ams.repro.coverage", "ams.repro.dependencies", "ams.figures.drawings",
            "ams.figures.plots", "ams.repro.scorecard", "ams.repro.reproduce",
            "ams.repro.reference", "ams.adaptive.sweep", "ams.adaptive.cli", "ams.adaptive.grid",
            "ams.adaptive.points", "ams.adaptive.table", "ams.core.angles")
#: Public callables whose docstrings do not name units yet. Keep this list empty.
UNITS_PENDING: set[str] = set()
#: Modules not yet in the API chapter. Keep this list empty.
API_PENDING: set[str] = set()
#: The protocol every results module implements (documented in ams.results).
PROTOCOL = ("scorecard_values", "reproduce")
#: Tokens that name a unit (or say there is none) in a docstring.
UNIT = re.compile(r"N m|\brad\b|\bs\b|\bJ\b|kg|\bm\b|\bW\b|ohm|\bT\b|A/m|RPM|\brpm\b|Hz|%|"
                  r"\bSI\b|dimensionless|unitless|no units|\bV\b|\bA\b|seconds|radians|"
                  r"\bpp\b|m\^|tesla|joule|degree|fraction|\(-\)|Eq\. ?\d+|Table \d")


#: The faces: ``ams`` and each sub-package outside ``ams.results``.
FACES = ["ams", *(m for m in MODULES if hasattr(importlib.import_module(m), "__path__")
                  and not m.startswith("ams.results"))]
#: The chapters' results modules (each implements :data:`PROTOCOL`).
CHAPTERS = [m for m in MODULES if m.startswith("ams.results.")
            and hasattr(importlib.import_module(m), "scorecard_values")]


@pytest.mark.parametrize("name", FACES)
def test_face_states_its_public_names(name: str) -> None:
    mod = importlib.import_module(name)
    assert hasattr(mod, "__all__"), f"{name} has no __all__"
    for public in mod.__all__:
        assert getattr(mod, public, None) is not None, \
            f"{name}.__all__ lists {public!r}, which is missing"


def test_only_faces_state_public_names() -> None:
    """A module inside a sub-package has no ``__all__``: its helpers are shared inside the
    sub-package, and what a user calls is on the face."""
    extra = [m for m in MODULES
             if m not in FACES and hasattr(importlib.import_module(m), "__all__")]
    assert extra == []


def test_public_names_are_few() -> None:
    """The faces together name at most 300 things."""
    assert sum(len(importlib.import_module(m).__all__) for m in FACES) <= 300


def _public_callables():
    """Every public function and class, where it is defined."""
    for name in MODULES:
        mod = importlib.import_module(name)
        for public, obj in sorted(vars(mod).items()):
            if not public.startswith("_") and (inspect.isfunction(obj) or inspect.isclass(obj)) \
                    and getattr(obj, "__module__", None) == name:
                yield f"{name}.{public}", obj


@pytest.mark.parametrize(("qualname", "obj"), list(_public_callables()),
                         ids=lambda x: x if isinstance(x, str) else "")
def test_public_callable_has_a_docstring_naming_units(qualname: str, obj: object) -> None:
    doc = inspect.getdoc(obj)
    assert doc and len(doc) > 20, f"{qualname} has no docstring"
    module, _, name = qualname.rpartition(".")
    if (inspect.isclass(obj) and issubclass(obj, BaseException)) or module in PLUMBING \
            or name in PROTOCOL or not _numeric(obj) or qualname in UNITS_PENDING:
        return
    assert UNIT.search(doc), f"{qualname}: the docstring names no unit (or says there is none)"


def _numeric(obj: object) -> bool:
    """True if ``obj`` takes or returns numbers (a float, an array or an untyped value,
    per its annotations; a class: its fields): then its docstring must name units."""
    try:
        hints = [str(v) for v in inspect.signature(obj).parameters.values()
                 for v in (v.annotation,)]
        hints.append(str(inspect.signature(obj).return_annotation))
    except (TypeError, ValueError):
        return True
    return any(t in h for h in hints for t in ("float", "ndarray", "Any", "ArrayLike"))


def _sources() -> list[Path]:
    files = [p for d in ("ams", "tests", "bench") for p in (ROOT / d).rglob("*.py")]
    return sorted(files)


def _book_code(path: Path) -> str:
    cells = re.findall(r"```\{code-cell\}[^\n]*\n(.*?)```", path.read_text(), flags=re.S)
    # cell options (":tags:", ":mystnb:" lines, or a "---" YAML block first) are not code
    cells = [re.sub(r"\A---\n.*?\n---\n", "", c, flags=re.S) for c in cells]
    return "\n".join(re.sub(r"^:.*$", "", c, flags=re.M) for c in cells)


def _private_uses(tree: ast.AST, module_aliases: set[str]) -> list[str]:
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            from_ams = (node.module or "").startswith("ams") or node.level > 0
            if from_ams:
                out += [a.name for a in node.names
                        if a.name.startswith("_") and not a.name.startswith("__")]
        if (isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name)
                and node.value.id in module_aliases and node.attr.startswith("_")
                and not node.attr.startswith("__")):
            out.append(f"{node.value.id}.{node.attr}")
    return out


def _module_aliases(tree: ast.AST) -> set[str]:
    names = {"ams"}
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and ((node.module or "").startswith("ams")
                                                 or node.level > 0):
            for a in node.names:
                full = f"{node.module}.{a.name}" if node.module else a.name
                if a.name[:1].islower() and (full.startswith("ams") or node.level > 0):
                    names.add(a.asname or a.name)
        if isinstance(node, ast.Import):
            for a in node.names:
                if a.name.startswith("ams"):
                    names.add(a.asname or a.name.split(".")[0])
    return names


@pytest.mark.parametrize("path", _sources() + sorted((ROOT / "book").glob("*.md")),
                         ids=lambda p: str(p.relative_to(ROOT)))
def test_no_private_name_used_outside_its_module(path: Path) -> None:
    code = _book_code(path) if path.suffix == ".md" else path.read_text()
    code = re.sub(r"^%.*$", "", code, flags=re.M)  # notebook magics
    tree = ast.parse(code)
    assert _private_uses(tree, _module_aliases(tree)) == []


def test_api_chapter_lists_every_face_and_chapter() -> None:
    """The API reference chapter documents every face (with its members) and every
    chapter's results module."""
    text = (ROOT / "book" / "api.md").read_text()
    listed = set(re.findall(r"automodule:: (\S+)", text))
    missing = [m for m in FACES + CHAPTERS if m not in listed and m not in API_PENDING]
    assert missing == []


def test_api_chapter_is_written_from_the_faces() -> None:
    """``book/api.md`` is what ``book/api_chapter.py`` writes from the faces today (run
    ``python book/api_chapter.py`` after changing a face or adding a module)."""
    spec = importlib.util.spec_from_file_location("api_chapter", ROOT / "book" / "api_chapter.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    assert (ROOT / "book" / "api.md").read_text() == module.chapter()
