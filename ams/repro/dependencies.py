"""Which code and data a cached result depends on, found by construction.

A result is produced by a module (the one that defines the function that computes it,
for example :mod:`ams.results.fixed_spring`). Its dependencies are:

* the meaning of every module of the ``ams`` package (:func:`meaning`: its syntax tree
  without docstrings, so comments, docstrings and formatting do not count) that this module imports,
  transitively, read statically from the ``import`` statements of each file (imports
  inside functions included, so a lazy import counts). A package passed through on the
  way to a submodule (``ams``, ``ams.fem`` in ``from ..fem import mesh``) is executed,
  so its ``__init__.py`` and what that file imports count too (the faces of the
  sub-packages import their names on first use, ``ams.lazy_exports``, which no
  static scan sees);
* every data file under ``data/params`` and ``data/materials`` whose file name is
  written in a string of the code of one of those modules (``"setup.toml"``, ``"m19_bh.csv"``).
  A test checks that every such data file is named by some module, so none is read
  through a name the scan cannot see.

:func:`dependencies` returns ``{label: sha256}`` with labels relative to the repository
(``ams/ocp/solver.py``, ``data/params/setup.toml``), so a copy of the repository elsewhere
gives the same hashes. Not followed: imports built at run time (``importlib``), and
the storage modules :data:`EXCLUDED` (their format is versioned by ``ams.repro.cache.FORMAT``).
"""

from __future__ import annotations

import ast
import hashlib
import sys
from collections.abc import Iterable
from functools import lru_cache
from pathlib import Path
from types import ModuleType

from ..core.params import DATA

#: The ``ams`` package directory.
PACKAGE = Path(__file__).resolve().parents[1]
#: Sub-folders of ``data`` whose files are model inputs.
DATA_FOLDERS = ("params", "materials")
#: Modules that store results but compute none (neither hashed nor followed).
EXCLUDED = frozenset({"ams.repro.cache", "ams.repro.dependencies"})


def module_file(name: str, package_dir: Path = PACKAGE) -> Path | None:
    """The source file of the ``ams`` module ``name`` under ``package_dir`` (a copy of
    the package may live elsewhere), or None if ``name`` is not one of its modules."""
    return _module_file(name, package_dir)


@lru_cache(maxsize=4096)
def _module_file(name: str, package_dir: Path) -> Path | None:
    """:func:`module_file`, remembered while the package's set of files is the same
    (:func:`dependencies` forgets it when a file appears or goes)."""
    parts = name.split(".")
    if parts[0] != package_dir.name:
        return None
    base = package_dir.joinpath(*parts[1:])
    for path in (base / "__init__.py", base.with_suffix(".py")):
        if path.is_file():
            return path
    return None


@lru_cache(maxsize=1024)
def _parse_imports(source: str, name: str, is_package: bool,
                   top: str) -> tuple[tuple[str, str], ...]:
    """``(module, kind)`` pairs named by the import statements of one source text: kind
    "module" (``import a.b``), "package" (the ``a`` of ``from a import b``) or "member"
    (``a.b`` of ``from a import b``: a submodule, or a name defined by ``a``)."""
    out: list[tuple[str, str]] = []
    package = name if is_package else name.rpartition(".")[0]
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            out.extend((alias.name, "module") for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                parts = package.split(".")
                stem = parts[: len(parts) - node.level + 1]
                base = ".".join(stem + ([node.module] if node.module else []))
            else:
                base = node.module or ""
            if base.split(".")[0] != top:
                continue
            out.append((base, "package"))
            out.extend((f"{base}.{alias.name}", "member") for alias in node.names)
    return tuple(out)


def module_imports(name: str, source: str, package_dir: Path = PACKAGE) -> dict[str, bool]:
    """The ``ams`` modules one module's source imports: ``{module: follow}``, where
    ``follow`` says whether that module's own imports count too. It is always True: a
    package passed through on the way to a submodule is executed, and so are its
    imports (the sub-package faces import their names lazily, so this costs little)."""
    top = package_dir.name
    is_package = False
    path = module_file(name, package_dir)
    if path is not None:
        is_package = path.name == "__init__.py"
    found: dict[str, bool] = {}

    def add(mod: str, follow: bool) -> None:
        parts = mod.split(".")
        for i in range(1, len(parts)):  # parents are executed, and what they import
            found[".".join(parts[:i])] = True
        found[mod] = True

    for mod, kind in _parse_imports(source, name, is_package, top):
        if mod.split(".")[0] != top:
            continue
        if kind == "member" and module_file(mod, package_dir) is None:
            add(mod.rpartition(".")[0], True)  # a name defined by the package itself
        else:
            add(mod, True)
    return {m: f for m, f in found.items() if module_file(m, package_dir) is not None}


def _sha(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def _is_text(node: ast.stmt) -> bool:
    """A statement that is only a string (a docstring, or a note under an attribute)."""
    return (isinstance(node, ast.Expr) and isinstance(node.value, ast.Constant)
            and isinstance(node.value.value, str))


@lru_cache(maxsize=1024)
def _code_tree(source: str) -> ast.Module:
    """The syntax tree of a source text without its docstrings and other statements
    that are only a string (not to be changed by callers)."""
    tree = ast.parse(source)
    for node in ast.walk(tree):
        body = getattr(node, "body", None)
        if isinstance(body, list) and body and isinstance(body[0], ast.stmt):
            node.body = [n for n in body if not _is_text(n)] or [ast.Pass()]  # type: ignore[attr-defined]
    return tree


@lru_cache(maxsize=1024)
def meaning(source: str) -> str:
    """The meaning of a Python source text, as text: its syntax tree without docstrings.
    Comments, formatting and docstrings do not change it; a change of what the code does
    does."""
    return ast.dump(_code_tree(source), annotate_fields=False)


@lru_cache(maxsize=1024)
def _code_hash(source: str) -> str:
    """SHA-256 of the :func:`meaning` of a source text."""
    return _sha(meaning(source).encode())


@lru_cache(maxsize=1024)
def _strings(source: str) -> str:
    """Every string constant of the code of a source text (docstrings left out), joined:
    where a module names the data files it reads."""
    return "\n".join(n.value for n in ast.walk(_code_tree(source))
                      if isinstance(n, ast.Constant) and isinstance(n.value, str))


def data_files(data_dir: Path = DATA) -> list[Path]:
    """Every file under the model-input folders :data:`DATA_FOLDERS` of ``data_dir``."""
    files: list[Path] = []
    for folder in DATA_FOLDERS:
        root = data_dir / folder
        if root.is_dir():
            files.extend(p for p in root.rglob("*") if p.is_file())
    return sorted(files)


def _root_source(root: str | ModuleType | Path, package_dir: Path) -> tuple[str, str, str]:
    """(module name, label, source) of a starting point of the dependency search."""
    if isinstance(root, Path):
        return root.stem, f"file:{root.name}", root.read_text()
    name = root if isinstance(root, str) else root.__name__
    path = module_file(name, package_dir)
    if path is not None:
        return name, _label(path, package_dir), path.read_text()
    module = sys.modules.get(name) if isinstance(root, str) else root
    file = getattr(module, "__file__", None)
    if not file or not Path(file).is_file():
        raise ValueError(
            f"cannot find the source of module {name!r}, so a cache key cannot cover it; "
            "pass the producing module explicitly (module=...)"
        )
    return name, f"module:{name}", Path(file).read_text()


def _label(path: Path, package_dir: Path) -> str:
    return f"{package_dir.name}/{path.relative_to(package_dir).as_posix()}"


#: Results of :func:`dependencies` in this process, with the state of the files they
#: were computed from (see :func:`_tree_state`).
_MEMO: dict[tuple, tuple[tuple, dict[str, str]]] = {}


#: The set of files of each package directory when :func:`_module_file` last answered.
_FILES: dict[Path, frozenset[str]] = {}


def _tree_state(roots: tuple, package_dir: Path, data_dir: Path) -> tuple:
    """(path, mtime, size) of every file a dependency search may read: the package's
    sources, the model-input data and any file root."""
    files = sorted(package_dir.rglob("*.py")) + data_files(data_dir)
    files += [r for r in roots if isinstance(r, Path)]
    return tuple((str(p), p.stat().st_mtime_ns, p.stat().st_size) for p in files)


def dependencies(roots: Iterable[str | ModuleType | Path], package_dir: Path = PACKAGE,
                 data_dir: Path = DATA) -> dict[str, str]:
    """``{label: sha256}`` of the code and data the given modules depend on (see the
    module docstring): the roots themselves, every ``ams`` module they import
    transitively, and the data files those modules name. ``package_dir`` and
    ``data_dir`` point at the repository to read (a temporary copy in the tests).
    Repeated calls are answered from memory while no file changed (by mtime and size)."""
    roots = tuple(roots)
    key = (tuple(r if isinstance(r, str | Path) else r.__name__ for r in roots),
           package_dir, data_dir)
    state = _tree_state(roots, package_dir, data_dir)
    files = frozenset(entry[0] for entry in state)
    if _FILES.get(package_dir) != files:
        _module_file.cache_clear()
        _FILES[package_dir] = files
    hit = _MEMO.get(key)
    if hit is not None and hit[0] == state:
        return dict(hit[1])
    result = _search(roots, package_dir, data_dir)
    _MEMO[key] = (state, result)
    return dict(result)


def _search(roots: tuple, package_dir: Path, data_dir: Path) -> dict[str, str]:
    hashes: dict[str, str] = {}
    sources: dict[str, str] = {}
    followed: set[str] = set()
    queue: list[tuple[str, str]] = []

    def visit(mod: str, deep: bool) -> None:
        if mod in EXCLUDED or mod in followed or (mod in sources and not deep):
            return
        if mod not in sources:
            path = module_file(mod, package_dir)
            assert path is not None
            sources[mod] = path.read_text()
            hashes[_label(path, package_dir)] = _code_hash(sources[mod])
        if deep:
            followed.add(mod)
            queue.append((mod, sources[mod]))

    for root in roots:
        name, label, source = _root_source(root, package_dir)
        if name in EXCLUDED:
            continue
        hashes[label] = _code_hash(source)
        sources[name] = source
        followed.add(name)
        queue.append((name, source))
        parts = name.split(".")
        for i in range(1, len(parts)):  # the packages a root module sits in are executed
            if module_file(".".join(parts[:i]), package_dir) is not None:
                visit(".".join(parts[:i]), True)
    while queue:
        name, source = queue.pop()
        for mod, deep in module_imports(name, source, package_dir).items():
            visit(mod, deep)
    text = "\n".join(_strings(source) for source in sources.values())
    for path in data_files(data_dir):
        if path.name in text:
            hashes[f"data/{path.relative_to(data_dir).as_posix()}"] = _sha(path.read_bytes())
    return dict(sorted(hashes.items()))
