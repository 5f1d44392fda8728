"""Mutation testing of one sub-package of ``ams``: ``python tools/mutate.py PKG``, or
``make mutate PKG=adaptive`` (PKG a folder of ``ams``, e.g. ``rig`` or ``fem/design``, or ``.`` for
the top-level modules ``ams/__main__.py`` and ``ams/__init__.py``).

A small AST mutator rather than mutmut or cosmic-ray: neither is in the pinned
environment, both run the whole test command once per mutant in a fresh interpreter
(on this 2-core machine importing numpy, SciPy, CasADi and cvxpy alone costs seconds
per mutant), and mutmut 3 rewrites every function into a trampoline, which CasADi's
symbolic code and joblib's pickling of functions do not take well. Here the parent
process imports the heavy third-party libraries once and forks one child per mutant;
the child imports ``ams`` from a private copy of the tree in which one file carries
the mutant, and runs pytest in-process on the sub-package's tests.

Rules:

* Mutants: one change of one AST node -- an arithmetic operator swapped (+ -, * /,
  ** -> *, // -> /, % -> //), a comparison swapped (< <=, > >=, == !=, is, in), ``and``
  <-> ``or``, a unary minus or ``not`` dropped, a number changed (an int n -> n + 1, a
  float x -> 2 x, 0.0 -> 1.0; not the tolerances, 0 < abs(x) <= 1e-6), ``True`` <->
  ``False``. Not mutated: docstrings and
  strings, type annotations, ``raise`` statements (their messages), and ``__all__``.
  A seeded random sample of ``--n`` mutants of the sub-package's modules is run.
* Tests: ``-m "not results"`` on the sub-package's fast test files (:data:`CONFIG`),
  stopping at the first failure (``-x``). A baseline run records which test executed which
  line; a mutant then runs only the tests that executed its statement (all of them for a
  statement run at import, ``--no-select`` for all always), and a mutant that survives
  them runs against all listed tests (a line run while a cached object is built is traced
  to the first test that built it only), each mutant with a timeout of 3 x the
  baseline run + 10 s (a timeout counts as killed: the mutant hangs or crawls).
* A mutant that breaks the import of a test module counts as killed (pytest exit codes 1, 2
  and 4). A failure caused by a committed result (``StaleResult``, or the conftest's "reads
  committed results" guard) does not count as a kill: such a mutant is reported as
  "stale" (survived). Results tests are deselected anyway; the guard makes sure.
* A mutant on a line the baseline run never executes is reported as "uncovered"
  (survived) without running: no selected test can kill it.

Prints each survivor (file:line, the change, the source line) and the score, killed /
(killed + survived), where a survivor listed as equivalent, with its reason, in
``tools/mutation/<pkg>.toml`` is left out, and writes the full record to
``.cache/mutate/<pkg>.json``.
"""

from __future__ import annotations

import argparse
import ast
import json
import os
import random
import shutil
import signal
import sys
import tempfile
import time
from dataclasses import asdict, dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

#: One file per sub-package (``fem/design`` -> ``fem_design.toml``): ``tests``, the test files
#: (or node ids) run against its mutants -- its tests that need no OCP multistart or FE solve
#: of minutes (those are covered by ``make test``) -- and ``[[equivalent]]`` tables of the
#: survivors no test can tell from the original: ``file``, ``source`` (the stripped source
#: line), ``what`` (the change as printed) and ``why``. Matched by source text, so an entry
#: survives edits elsewhere in the file.
CONFIG = ROOT / "tools" / "mutation"


def stem(pkg: str) -> str:
    """File stem of the sub-package's settings and record: ``fem/design`` -> ``fem_design``,
    and ``.`` (the top-level modules of ``ams``) -> ``top``."""
    return "top" if pkg.strip("/") == "." else pkg.replace("/", "_")


def config(pkg: str) -> dict:
    """The sub-package's mutation settings (empty if it has none)."""
    import tomllib

    path = CONFIG / f"{stem(pkg)}.toml"
    return tomllib.loads(path.read_text()) if path.exists() else {}


def equivalents(pkg: str) -> dict[tuple[str, str, str], str]:
    """(file, stripped source line, change) -> the reason the mutant is equivalent."""
    return {(e["file"], e["source"], e["what"]): e["why"]
            for e in config(pkg).get("equivalent", [])}


#: Third-party modules the parent imports once (the children inherit them by fork).
PRELOAD = ("numpy", "scipy.optimize", "scipy.signal", "scipy.sparse.linalg", "casadi", "cvxpy",
           "clarabel", "matplotlib", "matplotlib.pyplot", "joblib", "tqdm", "skfem", "magpylib",
           "hypothesis", "pytest")

#: Floats at most this small are tolerances (1e-12 slack on a bound): not mutated, as
#: doubling one is nearly always an equivalent mutant.
TOLERANCE = 1e-6

SWAP_BIN = {ast.Add: ast.Sub, ast.Sub: ast.Add, ast.Mult: ast.Div, ast.Div: ast.Mult,
            ast.Pow: ast.Mult, ast.FloorDiv: ast.Div, ast.Mod: ast.FloorDiv}
SWAP_CMP = {ast.Lt: ast.LtE, ast.LtE: ast.Lt, ast.Gt: ast.GtE, ast.GtE: ast.Gt,
            ast.Eq: ast.NotEq, ast.NotEq: ast.Eq, ast.Is: ast.IsNot, ast.IsNot: ast.Is,
            ast.In: ast.NotIn, ast.NotIn: ast.In}
SWAP_BOOL = {ast.And: ast.Or, ast.Or: ast.And}
SYMBOL = {ast.Add: "+", ast.Sub: "-", ast.Mult: "*", ast.Div: "/", ast.Pow: "**",
          ast.FloorDiv: "//", ast.Mod: "%", ast.Lt: "<", ast.LtE: "<=", ast.Gt: ">",
          ast.GtE: ">=", ast.Eq: "==", ast.NotEq: "!=", ast.Is: "is", ast.IsNot: "is not",
          ast.In: "in", ast.NotIn: "not in", ast.And: "and", ast.Or: "or"}


@dataclass
class Mutant:
    file: str  # relative to the repository
    index: int  # position of the node in ast.walk order
    line: int
    stmt_lines: tuple[int, int]  # the enclosing statement's header lines
    what: str
    status: str = ""
    seconds: float = 0.0


def _skipped_nodes(tree: ast.AST) -> set[int]:
    """ids of nodes not to mutate: annotations, raise statements, docstrings, __all__."""
    skip: set[int] = set()

    def drop(node: ast.AST | None) -> None:
        if node is not None:
            skip.update(id(n) for n in ast.walk(node))

    for node in ast.walk(tree):
        if isinstance(node, ast.arg | ast.AnnAssign):
            drop(node.annotation)
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
            drop(node.returns)
        if isinstance(node, ast.Raise | ast.JoinedStr):
            drop(node)
        if isinstance(node, ast.Assign) and any(
                isinstance(t, ast.Name) and t.id == "__all__" for t in node.targets):
            drop(node)
    return skip


def _header(stmt: ast.stmt) -> tuple[int, int]:
    """Lines of a statement without the bodies of a compound statement."""
    end = stmt.end_lineno or stmt.lineno
    for field in ("body", "orelse", "finalbody", "handlers"):
        block = getattr(stmt, field, None)
        if block:
            end = min(end, block[0].lineno - 1)
    return stmt.lineno, max(end, stmt.lineno)


def _describe(node: ast.AST) -> str | None:
    """The mutation of ``node`` (None if it has none)."""
    if isinstance(node, ast.BinOp) and type(node.op) in SWAP_BIN:
        return f"{SYMBOL[type(node.op)]} -> {SYMBOL[SWAP_BIN[type(node.op)]]}"
    if isinstance(node, ast.AugAssign) and type(node.op) in SWAP_BIN:
        return f"{SYMBOL[type(node.op)]}= -> {SYMBOL[SWAP_BIN[type(node.op)]]}="
    if isinstance(node, ast.Compare) and type(node.ops[0]) in SWAP_CMP:
        return f"{SYMBOL[type(node.ops[0])]} -> {SYMBOL[SWAP_CMP[type(node.ops[0])]]}"
    if isinstance(node, ast.BoolOp):
        return f"{SYMBOL[type(node.op)]} -> {SYMBOL[SWAP_BOOL[type(node.op)]]}"
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub | ast.Not):
        return "drop unary -" if isinstance(node.op, ast.USub) else "drop not"
    if isinstance(node, ast.Constant):
        v = node.value
        if isinstance(v, bool):
            return f"{v} -> {not v}"
        if isinstance(v, int):
            return f"{v} -> {v + 1}"
        if isinstance(v, float) and not 0 < abs(v) <= TOLERANCE:
            return f"{v!r} -> {2 * v if v else 1.0!r}"
    return None


def _apply(node: ast.AST) -> ast.AST:
    """``node`` mutated (a new node where a node replaces it)."""
    if isinstance(node, ast.BinOp | ast.AugAssign):
        node.op = SWAP_BIN[type(node.op)]()
    elif isinstance(node, ast.Compare):
        node.ops[0] = SWAP_CMP[type(node.ops[0])]()
    elif isinstance(node, ast.BoolOp):
        node.op = SWAP_BOOL[type(node.op)]()
    elif isinstance(node, ast.UnaryOp):
        return node.operand
    elif isinstance(node, ast.Constant):
        v = node.value
        node.value = (not v) if isinstance(v, bool) else v + 1 if isinstance(v, int) else (
            2 * v if v else 1.0)
    return node


def _stmt_of(tree: ast.AST) -> dict[int, ast.stmt]:
    """Innermost enclosing statement of every node (by id)."""
    out: dict[int, ast.stmt] = {}

    def visit(node: ast.AST, stmt: ast.stmt | None) -> None:
        if isinstance(node, ast.stmt):
            stmt = node
        if stmt is not None:
            out[id(node)] = stmt
        for child in ast.iter_child_nodes(node):
            visit(child, stmt)

    visit(tree, None)
    return out


def modules(pkg: str) -> list[Path]:
    """The sub-package's modules (not those of its own sub-packages); for ``.`` also
    ``ams/__init__.py``, whose :func:`ams.lazy_exports` every sub-package face uses."""
    base = ROOT / "ams" / pkg
    return sorted(p for p in base.glob("*.py") if p.name != "__init__.py" or base == ROOT / "ams")


def file_mutants(path: Path) -> list[Mutant]:
    """Every mutant of one module (``path`` absolute; ``Mutant.file`` relative to the
    repository when it lies inside it)."""
    tree = ast.parse(path.read_text())
    docstrings = {id(n.body[0].value) for n in ast.walk(tree)
                  if isinstance(n, ast.Module | ast.ClassDef | ast.FunctionDef
                                | ast.AsyncFunctionDef)
                  and n.body and isinstance(n.body[0], ast.Expr)
                  and isinstance(n.body[0].value, ast.Constant)}
    skip = _skipped_nodes(tree) | docstrings
    stmts = _stmt_of(tree)
    name = str(path.relative_to(ROOT)) if path.is_relative_to(ROOT) else str(path)
    out = []
    for i, node in enumerate(ast.walk(tree)):
        what = None if id(node) in skip else _describe(node)
        if what is not None:
            out.append(Mutant(name, i, node.lineno, _header(stmts[id(node)]), what))
    return out


def mutants(pkg: str) -> list[Mutant]:
    """Every mutant of the sub-package's modules."""
    return [m for path in modules(pkg) for m in file_mutants(path)]


def mutated_source(m: Mutant) -> str:
    tree = ast.parse((ROOT / m.file).read_text())
    nodes = list(ast.walk(tree))
    target = nodes[m.index]
    new = _apply(target)
    if new is not target:  # replace the node in its parent
        for parent in nodes:
            for field, value in ast.iter_fields(parent):
                if value is target:
                    setattr(parent, field, new)
                elif isinstance(value, list):
                    for k, item in enumerate(value):
                        if item is target:
                            value[k] = new
    return ast.unparse(ast.fix_missing_locations(tree))


# ----------------------------------------------------------------------------- running
STALE = ("StaleResult", "reads committed results")


def _crash(report) -> str:
    """The exception line of a failed report (``Type: message``), else its whole text."""
    crash = getattr(report.longrepr, "reprcrash", None)
    return str(crash.message) if crash is not None else str(report.longrepr)


def from_committed_result(crash: str) -> bool:
    """True if a failure's exception line says a committed result was refused: a
    :class:`~ams.repro.cache.StaleResult` raised, or the conftest's guard against an
    unmarked test that reads committed results (not the word in a traceback's source)."""
    head = crash.split(":", 1)[0]
    return head.rsplit(".", 1)[-1] == "StaleResult" or STALE[1] in crash


class _Recorder:
    """pytest plugin (in the child): did a failure come from a committed result?"""

    def __init__(self) -> None:
        self.stale = False
        self.failed = 0

    def pytest_runtest_logreport(self, report) -> None:
        if report.failed:
            self.failed += 1
            if from_committed_result(_crash(report)):
                self.stale = True

    def pytest_collectreport(self, report) -> None:
        if report.failed and from_committed_result(_crash(report)):
            self.stale = True


#: Where a line executed outside any test (module import during collection) is filed.
COLLECT = "<collect>"


class _Current:
    """pytest plugin (in the baseline child): the node id of the test running now."""

    def __init__(self) -> None:
        self.test = COLLECT

    def pytest_runtest_protocol(self, item, nextitem):
        self.test = item.nodeid

    def pytest_runtest_logfinish(self, nodeid, location):
        self.test = COLLECT


def _trace_lines(files: set[str], hits: dict[tuple[str, int], set[str]], current: _Current):
    def local(frame, event, arg):
        if event == "line":
            hits.setdefault((frame.f_code.co_filename, frame.f_lineno), set()).add(current.test)
        return local

    def tracer(frame, event, arg):
        if frame.f_code.co_filename in files:
            hits.setdefault((frame.f_code.co_filename, frame.f_lineno), set()).add(current.test)
            return local
        return None
    return tracer


def _child(tree: Path, tests: list[str], log: Path, trace: Path | None, files: list[str]) -> None:
    """In the forked child: run pytest on the copy of the tree; exit 0 survived,
    1 killed, 77 stale (a committed result failed), other: error."""
    fd = os.open(log, os.O_WRONLY | os.O_CREAT | os.O_TRUNC)
    os.dup2(fd, 1)
    os.dup2(fd, 2)
    os.chdir(tree)
    sys.path.insert(0, str(tree))
    sys.path.insert(0, str(tree / "tests"))
    for name in [n for n in sys.modules if n == "ams" or n.startswith(("ams.", "tests."))]:
        del sys.modules[name]
    import pytest

    rec = _Recorder()
    plugins: list[object] = [rec]
    args = [*tests, "-m", "not results", "-x", "-q", "-p", "no:cacheprovider", "-p", "no:xdist",
            "-W", "ignore"]
    if trace is not None:
        hits: dict[tuple[str, int], set[str]] = {}
        current = _Current()
        plugins.append(current)
        tracer = _trace_lines({str(tree / f) for f in files}, hits, current)
        sys.settrace(tracer)
        import threading
        threading.settrace(tracer)
    else:
        sys.dont_write_bytecode = True
    code = pytest.main(args, plugins=plugins)
    if trace is not None:
        sys.settrace(None)
        trace.write_text(json.dumps(sorted([str(Path(f).relative_to(tree)), n, sorted(t)]
                                           for (f, n), t in hits.items())))
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(77 if rec.stale else 0 if code == 0 else 1 if code in (1, 2, 4) else 3)


def _run(tree: Path, tests: list[str], log: Path, timeout: float, trace: Path | None = None,
         files: list[str] = ()) -> tuple[str, float]:
    t0 = time.perf_counter()
    pid = os.fork()
    if pid == 0:
        try:
            os.setpgid(0, 0)
            _child(tree, tests, log, trace, list(files))
        finally:
            os._exit(3)
    while True:
        done, status = os.waitpid(pid, os.WNOHANG)
        if done:
            break
        if time.perf_counter() - t0 > timeout:
            os.killpg(pid, signal.SIGKILL)
            os.waitpid(pid, 0)
            return "timeout", time.perf_counter() - t0
        time.sleep(0.05)
    code = os.waitstatus_to_exitcode(status)
    wall = time.perf_counter() - t0
    return {0: "survived", 1: "killed", 77: "stale"}.get(code, f"error({code})"), wall


def _copy_tree(dest: Path) -> None:
    for name in ("ams", "tests"):
        shutil.copytree(ROOT / name, dest / name,
                        ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
    for name in ("pyproject.toml",):
        shutil.copy(ROOT / name, dest / name)
    for entry in ROOT.iterdir():  # the rest (data, examples, README.md, ...) read-only
        if entry.name not in ("ams", "tests", "pyproject.toml", ".git") and entry.exists():
            os.symlink(entry.resolve(), dest / entry.name)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("pkg", help="sub-package of ams, e.g. rig or fem/design (settings in "
                    "tools/mutation/<pkg>.toml)")
    ap.add_argument("--n", type=int, default=100, help="mutants sampled (default 100)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--tests", nargs="*", help="test files (default: the tests of "
                    "tools/mutation/<pkg>.toml)")
    ap.add_argument("--record", help="where to write the record (default "
                    ".cache/mutate/<pkg>.json)")
    ap.add_argument("--no-select", action="store_true", help="run every test file on each "
                    "mutant (default: only the tests whose run executed the mutated statement)")
    ap.add_argument("--rerun", help="a record of an earlier run: run its survivors again "
                    "(after new tests), keep its kills")
    args = ap.parse_args(argv)
    tests = args.tests or config(args.pkg).get("tests")
    if not tests:
        ap.error(f"no test files for {args.pkg!r}: give --tests")
    if not modules(args.pkg):
        ap.error(f"ams/{args.pkg} has no modules")
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    os.environ["MPLBACKEND"] = "Agg"
    for name in PRELOAD:
        try:
            __import__(name)
        except ImportError:
            pass
    everything = mutants(args.pkg)
    rng = random.Random(args.seed)
    sample = sorted(rng.sample(everything, min(args.n, len(everything))),
                    key=lambda m: (m.file, m.line))
    if args.rerun:  # the same mutants (the source must not have changed since)
        old = json.loads(Path(args.rerun).read_text())
        sample = [Mutant(**{**m, "stmt_lines": tuple(m["stmt_lines"])}) for m in old["mutants"]]
        for m in sample:
            if m.status not in ("survived", "stale", "uncovered", "equivalent"):
                m.status = "kept:" + m.status
    out_dir = ROOT / ".cache" / "mutate"
    out_dir.mkdir(parents=True, exist_ok=True)
    files = sorted({m.file for m in everything})
    with tempfile.TemporaryDirectory(prefix="ams-mutate-") as tmp:
        tree = Path(tmp) / "tree"
        tree.mkdir()
        _copy_tree(tree)
        log = Path(tmp) / "log.txt"
        trace = Path(tmp) / "lines.json"
        status, base = _run(tree, tests, log, 1800.0, trace, files)
        if status != "survived":
            print(log.read_text()[-3000:])
            print(f"baseline run of {tests} did not pass ({status}); no mutants run")
            return 2
        hits = {(f, n): set(t) for f, n, t in json.loads(trace.read_text())}
        timeout = 3 * base + 10
        print(f"ams/{args.pkg}: {len(everything)} mutants, {len(sample)} sampled (seed "
              f"{args.seed}); tests {' '.join(tests)}; baseline {base:.1f} s", flush=True)
        for k, m in enumerate(sample, 1):
            lo, hi = m.stmt_lines
            if m.status.startswith("kept:"):
                m.status = m.status[5:]
            elif not any((m.file, n) in hits for n in range(lo, hi + 1)):
                m.status = "uncovered"
            else:
                # only the tests that ran the mutated statement (all, for a line run at import)
                ran = set().union(*(hits.get((m.file, n), set()) for n in range(lo, hi + 1)))
                chosen = tests if COLLECT in ran or args.no_select else sorted(ran)
                target = tree / m.file
                original = target.read_text()
                for pyc in (target.parent / "__pycache__").glob(target.stem + ".*.pyc"):
                    pyc.unlink()
                target.write_text(mutated_source(m))
                try:
                    m.status, m.seconds = _run(tree, chosen, log, timeout)
                    if m.status in ("survived", "stale") and chosen != tests:
                        # a line run only while a cached object was built is traced to the
                        # first test that built it: a survivor faces every listed test
                        m.status, more = _run(tree, tests, log, timeout)
                        m.seconds += more
                finally:
                    target.write_text(original)
                if m.status.startswith("error"):
                    shutil.copy(log, out_dir / f"{stem(args.pkg)}_error_{k}.txt")
            print(f"[{k:3d}/{len(sample)}] {m.status:9s} {m.seconds:5.1f} s  {m.file}:{m.line} "
                  f"{m.what}", flush=True)
    killed = sum(m.status in ("killed", "timeout") for m in sample)
    src = {f: (ROOT / f).read_text().splitlines() for f in files}
    known = equivalents(args.pkg)
    for m in sample:
        why = known.get((m.file, src[m.file][m.line - 1].strip(), m.what))
        if why is not None and m.status in ("survived", "stale", "uncovered"):
            m.status = "equivalent"
    survivors = [m for m in sample if m.status in ("survived", "stale", "uncovered")]
    equal = [m for m in sample if m.status == "equivalent"]
    errors = [m for m in sample if m.status.startswith("error")]
    print(f"\nEquivalent ({len(equal)}, reasons in tools/mutation/):")
    for m in equal:
        print(f"  {m.file}:{m.line}: {m.what}:  "
              f"{known[(m.file, src[m.file][m.line - 1].strip(), m.what)]}")
    print(f"\nSurvivors ({len(survivors)}):")
    for m in survivors:
        print(f"  {m.status:9s} {m.file}:{m.line}: {m.what}:  {src[m.file][m.line - 1].strip()}")
    score = killed / max(1, killed + len(survivors))
    raw = killed / max(1, killed + len(survivors) + len(equal))
    print(f"\nams/{args.pkg}: {killed} killed, {len(survivors)} survived, {len(equal)} "
          f"equivalent, {len(errors)} errors of {len(sample)}: score {100 * score:.1f} % of "
          f"non-equivalent mutants ({100 * raw:.1f} % of all)")
    record = {"pkg": args.pkg, "seed": args.seed, "tests": tests, "total": len(everything),
              "score": score, "raw_score": raw, "mutants": [asdict(m) for m in sample]}
    dest = Path(args.record) if args.record else out_dir / f"{stem(args.pkg)}.json"
    dest.write_text(json.dumps(record, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
