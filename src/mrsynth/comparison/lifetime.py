"""Processes of a run that must not outlive the process that started them."""

from __future__ import annotations

import ctypes
import os
import signal
import sys


def die_with_parent(parent: int) -> None:
    """Have the kernel kill this process when its parent goes (Linux ``PR_SET_PDEATHSIG``).

    Called first thing in a run's process (a Dask worker that dies would otherwise leave the run
    going on with no one to enforce its time limit) and, as ``preexec_fn``, in the external
    solvers a run starts (slugs would otherwise go on after its run is killed at the time
    limit).  ``parent`` is the pid of the process expected as parent: when it has gone already,
    this process exits at once.
    """
    if not sys.platform.startswith("linux"):
        return

    try:
        ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL)  # 1 = PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        return
    if os.getppid() != parent:  # the parent went before the request took effect
        os._exit(1)
