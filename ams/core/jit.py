"""C compilation of CasADi functions with an on-disk library cache (the fast path of
the OCP's NLP functions, :mod:`ams.core.stagewise`).

CasADi generates C source for a function; it is compiled once with the system C
compiler into a shared library kept in the cache directory (:func:`jit_dir`:
``$AMS_JIT_DIR`` if set, else ``.cache/ams_jit`` in the repository) and loaded back
with ``casadi.external``. A library is named after a hash of a *key* (a hash of
everything that determines the functions, so a cached library is found without
generating its source, which takes most of a build) or, without a key, of the
source itself. Several processes may build one library at once: each writes its own
files under unique names and the finished library replaces any other atomically.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import time
import uuid
from collections.abc import Sequence
from pathlib import Path

import casadi as ca

from .params import ROOT

#: The default library cache directory (``$AMS_JIT_DIR`` overrides it, see :func:`jit_dir`).
JIT_DIR = ROOT / ".cache" / "ams_jit"
#: A build claim older than this (s) is taken to be left by a process that died.
STALE_CLAIM = 300.0


def jit_dir() -> Path:
    """The library cache directory: ``$AMS_JIT_DIR`` if set (for example an empty
    directory, to time builds from a clean cache), else :data:`JIT_DIR`."""
    env = os.environ.get("AMS_JIT_DIR")
    return Path(env) if env else JIT_DIR


def _compiler() -> str | None:
    return shutil.which("gcc") or shutil.which("cc")


def library_path(name: str, key: str, directory: Path | None = None) -> Path:
    """Where the library ``name`` of ``key`` is (or would be) cached."""
    tag = hashlib.sha256(f"{key} {name}".encode()).hexdigest()[:16]
    return (directory or jit_dir()) / f"{name}_k{tag}.so"


def load_library(lib: Path, names: Sequence[str]) -> list[ca.Function] | None:
    """The functions ``names`` of the compiled library ``lib``, or None if it is not
    there."""
    if not lib.exists():
        return None
    return [ca.external(n, str(lib)) for n in names]


def _compile_source(source: str, lib: Path, cc: str, flags: Sequence[str]) -> None:
    """Compile C ``source`` into the shared library ``lib`` (atomically)."""
    lib.parent.mkdir(parents=True, exist_ok=True)
    unique = f"{os.getpid()}.{uuid.uuid4().hex}"
    src = lib.parent / f"{lib.stem}.{unique}.c"
    tmp = lib.parent / f"{lib.stem}.{unique}.so.tmp"
    try:
        src.write_text(source)
        done = subprocess.run([cc, *flags, "-fPIC", "-shared", str(src), "-o", str(tmp), "-lm"],
                              capture_output=True, text=True)
        if done.returncode != 0:
            raise RuntimeError(f"{cc} failed on {lib.name} ({done.returncode}): "
                               f"{done.stderr.strip()[-2000:]}")
        os.replace(tmp, lib)
        os.replace(src, lib.with_suffix(".c"))  # the source, kept beside its library
    finally:
        src.unlink(missing_ok=True)
        tmp.unlink(missing_ok=True)


def compile_library(fns: Sequence[ca.Function], name: str, key: str,
                    directory: Path | None = None, flags: Sequence[str] = ("-O2",)
                    ) -> list[ca.Function] | None:
    """Compile the functions ``fns`` into one shared library ``name`` cached under
    ``key`` (loaded without generating source if it exists) and return them loaded
    from it; None if there is no C compiler."""
    cc = _compiler()
    if cc is None:
        return None
    lib = library_path(name, key, directory)
    names = [fn.name() for fn in fns]
    loaded = load_library(lib, names)
    if loaded is not None:
        return loaded
    cg = ca.CodeGenerator(f"{name}.c", {"with_header": False})
    for fn in fns:
        cg.add(fn)
    _compile_source(cg.dump(), lib, cc, flags)
    return load_library(lib, names)


def claim(lib: Path) -> bool:
    """Claim the build of ``lib`` for this process (a ``.claim`` file created
    exclusively beside it): False if another live process has claimed it, so that
    concurrent processes do not all compile the same library in the background. The
    claim is removed by :func:`compile_library`'s caller when done; a claim older than
    :data:`STALE_CLAIM` s is broken."""
    path = lib.with_suffix(".claim")
    path.parent.mkdir(parents=True, exist_ok=True)
    try:
        if path.exists() and time.time() - path.stat().st_mtime > STALE_CLAIM:
            path.unlink(missing_ok=True)
        os.close(os.open(path, os.O_CREAT | os.O_EXCL | os.O_WRONLY))
    except FileExistsError:
        return False
    return True


def function_library(fn: ca.Function, directory: Path | None = None, reverse: bool = False,
                     key: str | None = None) -> Path | None:
    """The shared library of the CasADi function ``fn`` (compiled now unless cached),
    or None if no C compiler is found. The library is cached under a hash of ``key``
    if given, else of the generated C source. ``reverse=True`` also compiles its
    first-order reverse derivative."""
    cc = _compiler()
    if cc is None:
        return None
    directory = directory or jit_dir()
    if key is not None:
        lib = library_path(fn.name(), f"{key} reverse={reverse}", directory)
        if lib.exists():
            return lib
    cg = ca.CodeGenerator(f"{fn.name()}.c", {"with_header": False})
    cg.add(fn)
    if reverse:
        cg.add(fn.reverse(1))
    source = cg.dump()
    if key is None:
        digest = hashlib.sha256(source.encode()).hexdigest()[:16]
        lib = directory / f"{fn.name()}_{digest}.so"
    if not lib.exists():
        _compile_source(source, lib, cc, ("-O2",))
    return lib


def compile_function(fn: ca.Function, directory: Path | None = None, reverse: bool = False,
                     key: str | None = None) -> ca.Function:
    """Compile a CasADi function to a shared library (:func:`function_library`) and load
    it back; returns ``fn`` itself if no C compiler is found. ``reverse=True`` also
    compiles its first-order reverse derivative, so that CasADi can differentiate the
    compiled function once (nlpsol does, for the multipliers)."""
    lib = function_library(fn, directory, reverse, key)
    return fn if lib is None else ca.external(fn.name(), str(lib))
