"""The dependencies of a cached result on a small package of five modules and three data
files written here, whose import graph is known by hand: which modules and data files
count, and which edits move their hashes (code) and which do not (docstrings, comments,
formatting). Fast stand-ins for the slow whole-package tests of test_cache.py."""

import hashlib
import os
import sys
import textwrap
import types

import pytest

from ams.repro import dependencies as deps

FILES = {
    "ams/__init__.py": '"""The package."""\n',
    "ams/core/__init__.py": '"""A face."""\n',
    "ams/core/params.py": 'SETUP = "setup.toml"\n\n\ndef value():\n    return 1\n',
    "ams/core/helpers.py": '"""Helpers."""\n\nthing = 2  # a note\n',
    "ams/core/unused.py": "x = 3\n",
    "ams/sub/__init__.py": "",
    "ams/sub/a.py": textwrap.dedent('''\
        """Module a: imports params (relative, two levels) and b lazily."""
        import numpy
        from ..core import params


        def f():
            """Lazy import."""
            from . import b
            return b.g() + params.value() + numpy.pi
        '''),
    "ams/sub/b.py": textwrap.dedent('''\
        from ams.core.helpers import thing
        from ams.repro import cache

        TABLE = "bh.csv"


        def g():
            return thing
        '''),
    "ams/sub/c.py": "from ..core import unused\n",
    "ams/repro/__init__.py": "",
    "ams/repro/cache.py": "from ..core import unused\n",
    "data/params/setup.toml": "[a]\nb = 1\n",
    "data/params/other.toml": "[c]\nd = 2\n",
    "data/materials/bh.csv": "0,0\n1,1\n",
    "data/results/r/k.json": "{}\n",
}

#: What ``ams.sub.a`` depends on: itself, the packages it sits in, what it imports (a lazy
#: import too, and through it b's absolute import of a module of another package, whose
#: package is executed on the way), and the data files those modules name. Not c, unused
#: (only reached through the excluded cache module), other.toml or data/results.
OF_A = ["ams/__init__.py", "ams/core/__init__.py", "ams/core/helpers.py",
        "ams/core/params.py", "ams/repro/__init__.py", "ams/sub/__init__.py", "ams/sub/a.py",
        "ams/sub/b.py", "data/materials/bh.csv", "data/params/setup.toml"]


@pytest.fixture
def tree(tmp_path):
    for name, text in FILES.items():
        path = tmp_path / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    return tmp_path


def of(tree, *roots):
    return deps.dependencies(roots or ("ams.sub.a",), tree / "ams", tree / "data")


def sha(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def test_the_modules_and_data_files_a_result_depends_on(tree):
    found = of(tree)
    assert sorted(found) == OF_A
    for label in OF_A:
        if label.startswith("data/"):
            assert found[label] == sha((tree / label).read_bytes())
        else:
            meaning = deps.meaning((tree / label).read_text())
            assert found[label] == sha(meaning.encode())
    # b alone: it, its packages, helpers (through the name it imports) and the CSV it names
    assert sorted(of(tree, "ams.sub.b")) == [
        "ams/__init__.py", "ams/core/__init__.py", "ams/core/helpers.py",
        "ams/repro/__init__.py", "ams/sub/__init__.py", "ams/sub/b.py",
        "data/materials/bh.csv"]
    assert sorted(of(tree, "ams.sub.c")) == [
        "ams/__init__.py", "ams/core/__init__.py", "ams/core/unused.py",
        "ams/sub/__init__.py", "ams/sub/c.py"]
    # a root's packages count, and what they import: ams.pkg imports dep
    assert sorted(of(tree, "ams.core.unused")) == [
        "ams/__init__.py", "ams/core/__init__.py", "ams/core/unused.py"]
    (tree / "ams/pkg").mkdir()
    (tree / "ams/pkg/__init__.py").write_text("from . import dep\n")
    (tree / "ams/pkg/dep.py").write_text("y = 2\n")
    (tree / "ams/pkg/leaf.py").write_text("x = 1\n")
    assert sorted(of(tree, "ams.pkg.leaf")) == [
        "ams/__init__.py", "ams/pkg/__init__.py", "ams/pkg/dep.py", "ams/pkg/leaf.py"]
    assert of(tree, "ams.repro.cache") == {}  # a storage module is neither hashed nor followed


def test_a_change_of_code_moves_the_hash_and_a_docstring_comment_or_layout_does_not(tree):
    before = of(tree)
    helpers = tree / "ams/core/helpers.py"
    helpers.write_text('"""Helpers, in other words."""\n\n\nthing = (2)  # another note\n')
    assert of(tree) == before
    helpers.write_text('"""Helpers."""\n\nthing = 3\n')
    after = of(tree)
    assert [k for k in OF_A if after[k] != before[k]] == ["ams/core/helpers.py"]
    data = tree / "data/params/setup.toml"
    data.write_text("[a]\nb = 1  \n")  # a data file counts byte for byte
    assert [k for k in OF_A if of(tree)[k] != after[k]] == ["data/params/setup.toml"]
    # an edit of a module nobody imports moves nothing
    (tree / "ams/core/unused.py").write_text("x = 4\n")
    (tree / "data/params/other.toml").write_text("[c]\nd = 5\n")
    assert of(tree) == of(tree, "ams.sub.a") and of(tree)["ams/core/helpers.py"] == \
        after["ams/core/helpers.py"]


def test_a_new_import_and_a_new_file_are_seen_at_once(tree):
    assert "ams/sub/c.py" not in of(tree)
    a = tree / "ams/sub/a.py"
    a.write_text(a.read_text() + "\nfrom .c import unused\n")
    assert sorted(of(tree)) == sorted([*OF_A, "ams/sub/c.py", "ams/core/unused.py"])
    (tree / "ams/sub/d.py").write_text("y = 1\n")
    a.write_text(a.read_text() + "from . import d\n")
    assert "ams/sub/d.py" in of(tree)


def test_meaning_ignores_docstrings_comments_and_layout_only():
    base = deps.meaning('"""Doc."""\ndef f(x):\n    """Doc."""\n    return x + 1\n')
    assert deps.meaning("def f(x):  # note\n    return (x + 1)\n") == base
    assert deps.meaning("def f(x):\n    return x - 1\n") != base
    assert deps.meaning("def f(x):\n    'only a doc'\n") == deps.meaning("def f(x):\n    pass\n")
    assert deps.meaning("x = 'not a docstring'\n") != deps.meaning("x = 'other'\n")
    # the form of the text is part of every committed key: pinned
    assert deps.meaning("x = 1\n") == "Module([Assign([Name('x', Store())], Constant(1))], [])"


def test_module_imports_resolves_relative_levels_and_members(tree):
    pkg = tree / "ams"
    assert deps.module_file("ams.sub", pkg) == pkg / "sub" / "__init__.py"
    assert deps.module_file("ams.sub.a", pkg) == pkg / "sub" / "a.py"
    assert deps.module_file("ams.sub.none", pkg) is None
    assert deps.module_file("numpy", pkg) is None
    source = "from . import a\nfrom .. import core\nfrom ..core.helpers import thing\n"
    # in a package's __init__, one dot is the package itself
    assert deps.module_imports("ams.sub", source, pkg) == {
        "ams": True, "ams.sub": True, "ams.sub.a": True, "ams.core": True,
        "ams.core.helpers": True}
    # in a module, one dot is the package it sits in
    assert deps.module_imports("ams.sub.b", "from . import a\nimport ams.core.params\n",
                               pkg) == {"ams": True, "ams.sub": True, "ams.sub.a": True,
                                        "ams.core": True, "ams.core.params": True}
    assert deps.module_imports("ams.sub.b", "import os\nfrom numpy import pi\n", pkg) == {}


def test_a_file_root_and_a_module_outside_the_package(tree, monkeypatch):
    script = tree / "chapter.py"
    script.write_text('"""A script."""\nfrom ams.core import params\n')
    found = of(tree, script)
    assert found["file:chapter.py"] == sha(deps.meaning(script.read_text()).encode())
    assert sorted(found) == ["ams/__init__.py", "ams/core/__init__.py", "ams/core/params.py",
                             "data/params/setup.toml", "file:chapter.py"]
    mod = types.ModuleType("outside")
    mod.__file__ = str(script)
    monkeypatch.setitem(sys.modules, "outside", mod)
    assert of(tree, "outside")["module:outside"] == found["file:chapter.py"]
    assert of(tree, mod)["module:outside"] == found["file:chapter.py"]
    nowhere = types.ModuleType("nowhere")
    with pytest.raises(ValueError, match="cannot find the source of module 'nowhere'"):
        of(tree, nowhere)


def test_data_files_are_the_model_inputs_only(tree):
    assert deps.data_files(tree / "data") == sorted(
        tree / "data" / n for n in ("params/setup.toml", "params/other.toml",
                                    "materials/bh.csv"))
    assert deps.data_files(tree / "nothing") == []


def test_answers_from_memory_follow_every_edit(tree):
    """The remembered answer is dropped when a file changes size or mtime."""
    first = of(tree)
    params = tree / "ams/core/params.py"
    stat = params.stat()
    params.write_text(params.read_text().replace("return 1", "return 7"))  # same size
    os.utime(params, ns=(stat.st_atime_ns, stat.st_mtime_ns + 10**9))
    assert of(tree)["ams/core/params.py"] != first["ams/core/params.py"]
