"""A run's process when started as a plain subprocess (``python -m mrsynth.comparison.child``).

:func:`mrsynth.comparison.runner.run_one` starts a run this way from a daemonic process, such as a
Dask worker, which :mod:`multiprocessing` does not let have children.  Arguments: the file
descriptor to send the run's messages on and the parent's process id; the pickled
``(run, limits)`` pair arrives on standard input.  The messages are those of a run started by
:mod:`multiprocessing` (:func:`mrsynth.comparison.runner.run_child`).
"""

from __future__ import annotations

import pickle
import sys
from multiprocessing.connection import Connection
from typing import Sequence

from .runner import run_child


def main(argv: Sequence[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    fd, parent = int(args[0]), int(args[1])

    run, limits = pickle.load(sys.stdin.buffer)
    run_child(Connection(fd, readable=False), run, limits, parent)
    return 0


if __name__ == "__main__":
    sys.exit(main())
