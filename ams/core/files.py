"""The files a user hands over and the folders a run writes to, checked at the boundary.

:func:`read_text` reads a user's text file (a machine file, a load table, a B-H curve) as
UTF-8, accepting a UTF-8 byte-order mark (spreadsheet programs write one), and names the
file and the byte offset when it is not UTF-8. :func:`check_output_folder` says, before
any work, whether a folder can be written: it exists as a folder (or can be made, no
parent being a file) and the process may write into it. :func:`worker_count` caps a
requested count of worker processes to the machine's cores.
"""

from __future__ import annotations

import os
import warnings
from pathlib import Path


class UserFileError(ValueError):
    """A user's file that cannot be read as text (missing, a folder, not UTF-8)."""


def read_text(path: Path | str, what: str = "file") -> str:
    """The text of the user's file ``path`` (``what`` names it in messages), decoded as
    UTF-8 with an optional byte-order mark. :class:`UserFileError` names the file when it
    is missing, a folder, unreadable or not UTF-8 (with the offset of the first bad byte)."""
    p = Path(path)
    try:
        data = p.read_bytes()
    except FileNotFoundError:
        raise UserFileError(f"{what} {str(p)!r} does not exist") from None
    except IsADirectoryError:
        raise UserFileError(f"{what} {str(p)!r} is a folder, not a file") from None
    except OSError as exc:
        raise UserFileError(f"{what} {str(p)!r} cannot be read: {exc.strerror or exc}") from None
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise UserFileError(
            f"{what} {str(p)!r} is not UTF-8 text (byte {exc.start}: "
            f"{data[exc.start:exc.start + 1]!r}); save it as UTF-8") from None


def check_output_folder(name: str, path: Path | str) -> Path:
    """``path`` as a folder this process can write into (made later by the caller):
    ``ValueError`` naming ``name`` if it or a parent is a file, or if the nearest existing
    folder on the way is not writable. Nothing is created."""
    p = Path(path).expanduser()
    if p.exists() and not p.is_dir():
        raise ValueError(f"{name}: {str(p)!r} is a file, not a folder")
    probe = p
    while not probe.exists():
        if probe.parent == probe:
            break
        probe = probe.parent
    if probe.exists() and not probe.is_dir():
        raise ValueError(f"{name}: {str(p)!r} lies under {str(probe)!r}, which is a file")
    if not os.access(probe, os.W_OK | os.X_OK):
        raise ValueError(f"{name}: {str(probe)!r} is not writable, so {str(p)!r} cannot be "
                         "written")
    return p


def worker_count(name: str, jobs: int) -> int:
    """``jobs`` capped to the machine's cores (``os.cpu_count()``), with a warning naming
    ``name`` when the cap applies: more workers than cores only slow each other down.
    Under a joblib backend that runs elsewhere (Dask, Ray: not loky, multiprocessing or
    threading) the count is left as it is."""
    from joblib.parallel import get_active_backend

    backend = type(get_active_backend()[0]).__name__
    if backend not in ("LokyBackend", "MultiprocessingBackend", "ThreadingBackend",
                       "SequentialBackend"):
        return jobs  # a cluster's workers, not this machine's cores
    cores = os.cpu_count() or 1
    if jobs > cores:
        warnings.warn(f"{name} = {jobs} is more than the {cores} cores of this machine; "
                      f"using {cores}", RuntimeWarning, stacklevel=2)
        return cores
    return jobs
