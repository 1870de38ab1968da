"""A one-line status of a long solve on a terminal (the command line's, not the library's).

:class:`StatusLine` is a progress callback for :class:`~mrsynth.solvers.progress.Monitor`: once
the solve has taken over a second, it keeps one line on the terminal up to date with the last
:class:`~mrsynth.solvers.progress.Progress` (Z iteration, goal, rank, ...), redrawn at most five
times a second (carriage return, the text cut to the terminal's width, erase to the end of the
line), and clears it at the end.  It draws nothing when the stream is not a
terminal or when it is disabled (``synth --json``).
"""

from __future__ import annotations

import shutil
import time
from typing import IO, Callable

from ..solvers.progress import Progress

ERASE_LINE = "\x1b[K"


class StatusLine:
    """A callable that shows progress on ``stream``; a context manager that clears it.

    Parameters
    ----------
    stream
        Where to draw (``sys.stderr``).
    enabled
        ``False``: never draw.
    delay
        Seconds into the solve before the line appears.
    interval
        Least seconds between two redraws.
    """

    def __init__(self, stream: IO[str], *, enabled: bool = True, delay: float = 1.0,
                 interval: float = 0.2, clock: Callable[[], float] = time.monotonic) -> None:
        isatty = getattr(stream, "isatty", None)
        self.enabled = bool(enabled and isatty is not None and isatty())
        self.stream, self.delay, self.interval, self._clock = stream, delay, interval, clock
        self._drawn = False
        self._last = float("-inf")

    def __call__(self, progress: Progress) -> None:
        if not self.enabled or progress.seconds < self.delay:
            return
        now = self._clock()
        if now - self._last < self.interval:
            return
        self._last = now
        width = shutil.get_terminal_size((80, 24)).columns - 1
        text = f"{progress.seconds:5.1f} s  {progress.text()}"[:max(width, 1)]
        self.stream.write(f"\r{text}{ERASE_LINE}")
        self.stream.flush()
        self._drawn = True

    def close(self) -> None:
        """Clear the line (if one was drawn)."""
        if self._drawn:
            self.stream.write(f"\r{ERASE_LINE}")
            self.stream.flush()
            self._drawn = False

    def __enter__(self) -> "StatusLine":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
