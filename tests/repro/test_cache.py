"""The result cache: round trip, every kind of damage, load-only mode, file modes, and
keys that cover all code and data a result depends on (by construction)."""

import ast
import dataclasses
import functools
import json
import os
import shutil
import subprocess
import sys
import warnings
import zipfile

import numpy as np
import pytest

from ams.core.params import DATA, ROOT
from ams.repro import cache, dependencies
from ams.repro.scorecard import result_modules


@dataclasses.dataclass
class Result:
    x: np.ndarray
    value: float
    label: str
    info: dict


def make(calls: list, value: float = 1.5):
    def compute() -> Result:
        calls.append(1)
        return Result(x=np.arange(50.0), value=value, label="a", info={"n": 3})
    return compute


def test_round_trip_and_invalidation(tmp_path):
    calls: list = []
    inputs = {"rpm": 600.0, "grid": np.linspace(0, 1, 3)}
    r1 = cache.get_or_compute("t", make(calls), inputs, Result, root=tmp_path)
    r2 = cache.get_or_compute("t", make(calls), inputs, Result, root=tmp_path)
    assert len(calls) == 1
    assert np.array_equal(r1.x, r2.x) and r2.value == 1.5 and r2.info == {"n": 3}
    cache.get_or_compute("t", make(calls), {**inputs, "rpm": 400.0}, Result, root=tmp_path)
    assert len(calls) == 2
    cache.get_or_compute("t", make(calls), inputs, Result, root=tmp_path, recompute=True)
    assert len(calls) == 3
    # The source of the producing code is part of the key.
    assert cache.cache_key("t", inputs, "ams.core.params") != cache.cache_key("t", inputs,
                                                                         "ams.repro.scorecard")


def _entry(tmp_path):
    calls: list = []
    cache.get_or_compute("c", make(calls), {"a": 1}, Result, root=tmp_path)
    (npz,) = (tmp_path / "c").glob("*.npz")
    return calls, npz, npz.with_suffix(".json")


def _flip_crc_byte(npz):
    data = bytearray(npz.read_bytes())
    with zipfile.ZipFile(npz) as zf:
        info = zf.infolist()[0]
    start = info.header_offset + 30 + len(info.filename.encode()) + len(info.extra)
    data[start + info.compress_size // 2] ^= 0xFF
    npz.write_bytes(bytes(data))


def _edit_json(path, change):
    meta = json.loads(path.read_text())
    change(meta)
    path.write_text(json.dumps(meta, indent=1))


DAMAGE = {
    "npz not a zip": lambda npz, js: npz.write_bytes(b"not a zip file"),
    "npz zero bytes": lambda npz, js: npz.write_bytes(b""),
    "npz truncated": lambda npz, js: npz.write_bytes(npz.read_bytes()[:-40]),
    "npz bad CRC": lambda npz, js: _flip_crc_byte(npz),
    "npz other arrays": lambda npz, js: np.savez(npz, x=np.zeros(50)),
    "json zero bytes": lambda npz, js: js.write_bytes(b""),
    "json not JSON": lambda npz, js: js.write_text("{"),
    "json edited value": lambda npz, js: _edit_json(
        js, lambda m: m["fields"].__setitem__("value", 9.0)),
    "json edited input": lambda npz, js: _edit_json(
        js, lambda m: m["inputs"].__setitem__("a", 2)),
    "json edited key": lambda npz, js: _edit_json(js, lambda m: m.__setitem__("key", "x")),
}


@pytest.mark.parametrize("damage", sorted(DAMAGE))
def test_damaged_entry_is_recomputed_with_warning(tmp_path, damage):
    calls, npz, js = _entry(tmp_path)
    DAMAGE[damage](npz, js)
    with pytest.warns(RuntimeWarning, match="corrupt"):
        r = cache.get_or_compute("c", make(calls), {"a": 1}, Result, root=tmp_path)
    assert len(calls) == 2 and r.value == 1.5 and np.array_equal(r.x, np.arange(50.0))
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the rewritten entry is sound
        cache.get_or_compute("c", make(calls), {"a": 1}, Result, root=tmp_path)
    assert len(calls) == 2
    assert json.loads(js.read_text())["inputs"] == {"a": 1}


@pytest.mark.parametrize("damage", ["npz bad CRC", "json edited value"])
def test_damaged_entry_in_load_only_mode_raises(tmp_path, damage):
    calls, npz, js = _entry(tmp_path)
    DAMAGE[damage](npz, js)
    with cache.load_only(tmp_path), pytest.raises(cache.StaleResult,
                                                  match="corrupt.*make reproduce"):
        cache.get_or_compute("c", make(calls), {"a": 1}, Result, root=tmp_path)
    assert len(calls) == 1


def test_load_only_names_missing_and_stale_results(tmp_path, monkeypatch):
    producer = tmp_path / "producer_model.py"
    producer.write_text("GAIN = 1.0\n")
    calls: list = []
    root = tmp_path / "results"
    with cache.load_only(root), pytest.raises(cache.StaleResult, match="c/.*missing"):
        cache.get_or_compute("c", make(calls), {"a": 1}, Result, root=root, module=producer)
    cache.get_or_compute("c", make(calls), {"a": 1}, Result, root=root, module=producer)
    with cache.load_only(root):  # present and current: loads
        cache.get_or_compute("c", make(calls), {"a": 1}, Result, root=root, module=producer)
    producer.write_text("GAIN = 2.0\n")
    with cache.load_only(root), pytest.raises(
            cache.StaleResult, match="stale: file:producer_model.py changed.*make reproduce"):
        cache.get_or_compute("c", make(calls), {"a": 1}, Result, root=root, module=producer)
    monkeypatch.setenv(cache.LOAD_ONLY_ENV, "1")
    with pytest.raises(cache.StaleResult):
        cache.get_or_compute("c", make(calls), {"a": 1}, Result, root=root, module=producer)
    monkeypatch.delenv(cache.LOAD_ONLY_ENV)
    cache.get_or_compute("c", make(calls), {"a": 1}, Result, root=root, module=producer)
    assert len(calls) == 2


@pytest.mark.parametrize("umask", [0o022, 0o077, 0o002])
def test_files_respect_the_umask(tmp_path, umask):
    old = os.umask(umask)
    try:
        _, npz, js = _entry(tmp_path)
    finally:
        os.umask(old)
    for path in (npz, js):
        assert path.stat().st_mode & 0o777 == 0o666 & ~umask
    assert not list((tmp_path / "c").glob("*.tmp"))


def test_cache_refuses_object_arrays(tmp_path):
    with pytest.raises(TypeError, match="object"):
        cache.save(Result(x=np.array([None]), value=1.0, label="", info={}), "o", "k", {},
                   root=tmp_path)


# --------------------------------------------------------------- complete keys
def _copy_repository(tmp_path):
    shutil.copytree(dependencies.PACKAGE, tmp_path / "ams",
                    ignore=shutil.ignore_patterns("__pycache__"))
    for folder in dependencies.DATA_FOLDERS:
        shutil.copytree(DATA / folder, tmp_path / "data" / folder)
    return tmp_path / "ams", tmp_path / "data"


#: Loaded at import time by ``ams.adaptive.points`` through ``pkgutil`` over ``ams.ocp`` (an
#: import built at run time, which the scan does not follow by design, see the README),
#: and used by no result that does not import it by name. A known gap of the static scan.
RUNTIME_ONLY = frozenset({"ams.ocp.resimulation"})


#: Imports the heavy third-party libraries once, then imports each module given in a fork
#: of itself and prints, as JSON, the ``ams`` modules each import loaded.
LOADER = """
import json, os, sys
for lib in ("numpy", "scipy.optimize", "scipy.sparse.linalg", "scipy.signal", "casadi",
            "cvxpy", "matplotlib.pyplot", "joblib", "tqdm", "skfem"):
    try:
        __import__(lib)
    except ImportError:
        pass
assert not any(m == "ams" or m.startswith("ams.") for m in sys.modules)
out = {}
for module in sys.argv[1:]:
    r, w = os.pipe()
    pid = os.fork()
    if pid == 0:
        os.close(r)
        __import__(module)
        names = [m for m in sys.modules if m == "ams" or m.startswith("ams.")]
        os.write(w, json.dumps(names).encode())
        os._exit(0)
    os.close(w)
    with os.fdopen(r, "rb") as f:
        data = f.read()
    assert os.waitpid(pid, 0)[1] == 0, module
    out[module] = json.loads(data)
print(json.dumps(out))
"""


@functools.cache
def _loaded_by_all() -> dict[str, frozenset[str]]:
    """``{results module: the ams modules Python loads importing it}``, each import in a
    fresh fork of one interpreter that has loaded only third-party libraries."""
    modules = result_modules()
    out = subprocess.run([sys.executable, "-c", LOADER, *modules], check=True,
                         capture_output=True, text=True, cwd=ROOT,
                         env={**os.environ, "PYTHONPATH": str(ROOT), "MPLBACKEND": "Agg"})
    return {m: frozenset(names) for m, names in json.loads(out.stdout).items()}


def _loaded_ams_modules(module: str) -> frozenset[str]:
    """The ``ams`` modules Python actually loads when importing ``module`` (less
    :data:`RUNTIME_ONLY`, unless the scan finds them by name)."""
    loaded = _loaded_by_all()[module] - dependencies.EXCLUDED
    named = {n for n in RUNTIME_ONLY
             if f"ams/{n.replace('.', '/')[4:]}.py" in dependencies.dependencies([module])}
    return loaded - (RUNTIME_ONLY - named)


def _label(name: str) -> str:
    path = dependencies.module_file(name)
    assert path is not None, name
    return f"ams/{path.relative_to(dependencies.PACKAGE).as_posix()}"


@pytest.mark.parametrize("module", result_modules())
def test_key_covers_every_module_python_loads(module):
    """Independent of the static import scan: every ``ams`` module that importing a
    results module loads is part of the keys of its results."""
    covered = set(dependencies.dependencies([module]))
    loaded = {_label(m) for m in _loaded_ams_modules(module)}
    assert loaded <= covered, f"left out of the key: {sorted(loaded - covered)}"


def test_every_edit_of_code_or_data_changes_the_key(tmp_path):
    """Edit each module's code (one statement) and each data file in a copy of the
    repository, one at a time: the key of a result that depends on it changes in that
    file's entry alone (and a copy gives the same keys). With every module Python loads
    in every key (the check below), that entry moves every key that covers the file."""
    package, data = _copy_repository(tmp_path)
    modules = result_modules()
    original = {m: dependencies.dependencies([m], package, data) for m in modules}
    assert original == {m: dependencies.dependencies([m]) for m in modules}
    for m in modules:  # what Python loads is in the key
        loaded = {_label(x) for x in _loaded_ams_modules(m)}
        assert loaded <= set(original[m]), f"left out of {m}'s key: {loaded - set(original[m])}"
    files = sorted(p for p in package.rglob("*.py")) + dependencies.data_files(data)
    for path in files:
        label = (f"ams/{path.relative_to(package).as_posix()}" if path.suffix == ".py"
                 else f"data/{path.relative_to(data).as_posix()}")
        users = [m for m in modules if label in original[m]]
        # every data file is in some key; a module in none is no result's dependency
        assert users or path.suffix == ".py", f"{label} is in no result's key"
        if not users:
            continue
        m = min(users, key=lambda u: len(original[u]))  # the cheapest key to recompute
        text = path.read_bytes()
        path.write_bytes(text + (b"\n_EDITED = 1\n" if path.suffix == ".py" else b"\n# edited\n"))
        try:
            now = dependencies.dependencies([m], package, data)
        finally:
            path.write_bytes(text)
        assert now.keys() == original[m].keys(), f"editing {label} changes {m}'s file set"
        moved = {k for k in now if now[k] != original[m][k]}
        assert moved == {label}, f"editing {label} moves {m}'s key in {sorted(moved)}"
    # the material data are in the FE results' keys
    assert {"data/materials/m19_bh.csv", "data/materials/ndfeb_42h.toml",
            "data/params/setup.toml"} <= set(original["ams.results.fem.verification"])
    # not everything: an FE module is no dependency of the OCP results
    assert "ams/fem/mesh.py" not in original["ams.results.fixed_spring"]


def test_every_data_file_is_named_by_a_module():
    """The data scan finds a data file by its name in a module's source: every model
    input file must be named literally somewhere in ``ams`` (none read by pattern)."""
    text = "\n".join(p.read_text() for p in dependencies.PACKAGE.rglob("*.py"))
    unnamed = [p for p in dependencies.data_files() if p.name not in text]
    assert not unnamed, f"data files no module names (a key could miss them): {unnamed}"


def test_key_follows_lazy_imports_and_package_members():
    deps = dependencies.dependencies(["ams.drivetrain.targets"])
    assert "ams/drivetrain/linkage.py" in deps  # imported inside a function
    found = dependencies.module_imports("ams.x", "from ams.fem import mesh\nfrom ams import y")
    assert found["ams.fem.mesh"] and found["ams.fem"] and found["ams"]  # packages run


def test_docstrings_comments_and_formatting_move_no_key(tmp_path):
    """Edit the docstrings, comments and layout of every module of a copy of the package
    at once: no result's key moves. A one-token change of code in ``ams/core/params.py``
    then moves the key of exactly the results that load it."""
    package, data = _copy_repository(tmp_path)
    modules = result_modules()

    def keys() -> dict[str, str]:
        return {m: json.dumps(dependencies.dependencies([m], package, data), sort_keys=True)
                for m in modules}

    original = keys()
    for path in sorted(package.rglob("*.py")):
        text = path.read_text()
        tree = ast.parse(text)
        lines = text.splitlines(keepends=True)
        for node in ast.walk(tree):  # every docstring gets a sentence more
            body = getattr(node, "body", None)
            if (isinstance(body, list) and body and isinstance(body[0], ast.Expr)
                    and isinstance(body[0].value, ast.Constant)
                    and isinstance(body[0].value.value, str)):
                end = body[0].end_lineno - 1
                quote = lines[end].rstrip()[-3:]
                if quote in ('"""', "'''"):
                    lines[end] = lines[end].rstrip()[:-3] + " Edited." + quote + "\n"
        edited = "# a comment\n" + "".join(lines).replace("\n\n\n", "\n\n\n\n") + "\n# end\n"
        path.write_text(edited)
    assert keys() == original
    params = package / "core" / "params.py"
    params.write_text(params.read_text().replace("MIN_SAMPLES", "MIN_SAMPLES", 1)
                      + "\nTOKEN = 2\n")
    now = keys()
    moved = {m for m in modules if now[m] != original[m]}
    assert moved == {m for m in modules if "ams/core/params.py" in json.loads(original[m])}
    assert moved


@dataclasses.dataclass
class Timed:
    x: np.ndarray
    seconds: np.ndarray
    stats: dict


def test_a_recomputed_entry_with_the_same_numbers_keeps_its_files(tmp_path):
    """Only measured times differ: the stored files stay as they are (timings included);
    a changed number rewrites them."""
    def compute(wall: float, x0: float = 0.0):
        return lambda: Timed(x=np.array([x0, np.nan, 2.0]), seconds=np.array([wall]),
                             stats={"wall": wall, "solve_time": wall, "t_wall_nlp_f": wall,
                                    "iterations": 7, "build_seconds": wall})

    cache.get_or_compute("t", compute(1.0), {"a": 1}, Timed, root=tmp_path)
    (npz,) = (tmp_path / "t").glob("*.npz")
    before = (npz.read_bytes(), npz.with_suffix(".json").read_bytes())
    again = cache.get_or_compute("t", compute(9.0), {"a": 1}, Timed, root=tmp_path,
                                 recompute=True)
    assert again.stats["wall"] == 9.0  # the caller gets what it computed
    assert (npz.read_bytes(), npz.with_suffix(".json").read_bytes()) == before
    assert cache.get_or_compute("t", compute(5.0), {"a": 1}, Timed,
                                root=tmp_path).stats["wall"] == 1.0
    cache.get_or_compute("t", compute(9.0, x0=1e-300), {"a": 1}, Timed, root=tmp_path,
                         recompute=True)
    assert npz.read_bytes() != before[0]


def test_incremental_mode_loads_what_is_valid(tmp_path):
    calls: list = []
    cache.get_or_compute("i", make(calls), {"a": 1}, Result, root=tmp_path)
    with cache.incremental():
        cache.get_or_compute("i", make(calls), {"a": 1}, Result, root=tmp_path, recompute=True)
        assert len(calls) == 1  # valid: loaded although recompute was asked for
        cache.get_or_compute("i", make(calls), {"a": 2}, Result, root=tmp_path, recompute=True)
        assert len(calls) == 2  # missing: computed
    cache.get_or_compute("i", make(calls), {"a": 1}, Result, root=tmp_path, recompute=True)
    assert len(calls) == 3
