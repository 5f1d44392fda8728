"""Worker processes that never outlive the process that started them.

A joblib (loky) worker computing an OCP keeps computing when its parent is killed
(``SIGKILL`` runs no clean-up), for as long as its task lasts. :func:`die_with_parent`,
called at the start of every parallel task (the sweep's chains and guard re-solves, the
envelope's ladders), asks the Linux kernel to send the worker ``SIGKILL`` when its parent
dies (``prctl(PR_SET_PDEATHSIG)``, prctl(2) of the Linux man-pages), and exits at once
if the parent is already gone. It does nothing in the main process, and nothing off
Linux (there the worker ends when it next talks to its parent).
"""

from __future__ import annotations

import ctypes
import multiprocessing
import os
import signal
import sys

#: prctl(2) option: the signal a process gets when its parent dies.
PR_SET_PDEATHSIG = 1
_ARMED: list[int] = []  # the pid whose parent-death signal is set (a fork copies it)


def die_with_parent() -> bool:
    """In a worker process on Linux, arrange a ``SIGKILL`` when the parent dies (once per
    process); True if armed. Exits the worker at once if its parent has already died."""
    parent = multiprocessing.parent_process()
    if sys.platform != "linux" or parent is None:
        return False
    pid = os.getpid()
    if _ARMED and _ARMED[0] == pid:
        return True
    libc = ctypes.CDLL(None, use_errno=True)
    if libc.prctl(PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0) != 0:
        return False  # not permitted here: the worker ends when it next talks to its parent
    if os.getppid() != parent.pid:  # the parent died before the signal was armed
        os._exit(1)
    _ARMED[:] = [pid]
    return True
