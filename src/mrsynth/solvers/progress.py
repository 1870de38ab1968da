"""How far a solve has got, and the deadline it must meet.

A :class:`Monitor` is handed down to the fixpoints and to strategy extraction, which call
:meth:`Monitor.check` at every inner iteration (and every strategy node).  ``check`` records where
the computation is (a :class:`Progress`), passes it to an optional callback (the command line
draws a status line with it) and raises :class:`~mrsynth.errors.SynthesisTimeout` once the
deadline has passed.  Nothing is global: each solve has its own monitor, and a solve without one
gets a monitor that never expires.

The check is cooperative: it happens between two controllable-predecessor computations, so a
deadline is noticed at the end of the ``cpre`` (or ``nu``) call running when it passes.

Examples
--------
>>> m = Monitor(timeout=None)
>>> m.check("fixpoint", z=1, goal=0, rank=0)
>>> m.last.text()
'winning region: Z iteration 1, goal 0, rank 0'
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any, Callable

from ..errors import SynthesisTimeout

#: What each stage is called in messages.
STAGES = {
    "load": "building the game",
    "fixpoint": "winning region",
    "env_fixpoint": "environment's winning region",
    "strategy": "strategy extraction",
    "counterstrategy": "counterstrategy extraction",
    "verify": "verification",
}


@dataclass(frozen=True)
class Progress:
    """Where a solve is.

    Attributes
    ----------
    stage
        A key of :data:`STAGES` (``"fixpoint"``, ``"strategy"``, ...).
    seconds
        Time since the monitor was made.
    info
        Counters of the stage: ``z`` (Z iteration), ``goal`` (system goal j), ``rank``
        (mu-iteration k), ``env_goal`` (i), ``nodes`` (strategy nodes so far), set sizes where a
        back end can count them cheaply.
    """

    stage: str
    seconds: float = 0.0
    info: dict[str, Any] = field(default_factory=dict)

    def text(self) -> str:
        """One line: the stage and its counters."""
        names = {"z": "Z iteration", "goal": "goal", "rank": "rank", "env_goal": "env goal",
                 "nodes": "nodes", "states": "states", "step": ""}
        parts = [f"{names.get(k, k)} {v}".strip() for k, v in self.info.items() if v is not None]
        head = STAGES.get(self.stage, self.stage)
        return head + (": " + ", ".join(parts) if parts else "")


class Monitor:
    """A deadline and a progress callback for one solve.

    Parameters
    ----------
    timeout
        Seconds from the monitor's creation after which :meth:`check` raises; ``None`` for none.
    on_progress
        Called with every :class:`Progress` (keep it cheap: it runs at every check).
    clock
        The time source (``time.monotonic``).

    Raises
    ------
    ValueError
        A timeout that is not a positive number.
    """

    def __init__(self, *, timeout: float | None = None,
                 on_progress: Callable[[Progress], None] | None = None,
                 clock: Callable[[], float] = time.monotonic) -> None:
        if timeout is not None and not timeout > 0:
            raise ValueError(f"the timeout must be a positive number of seconds, not {timeout}")
        self.timeout = timeout
        self.on_progress = on_progress
        self._clock = clock
        self.start = clock()
        self.deadline = None if timeout is None else self.start + timeout
        self.last = Progress("load")

    def elapsed(self) -> float:
        """Seconds since the monitor was made."""
        return self._clock() - self.start

    def expired(self) -> bool:
        """Whether the deadline has passed."""
        return self.deadline is not None and self._clock() >= self.deadline

    def check(self, stage: str, **info: Any) -> None:
        """Record that the solve is at ``stage`` with counters ``info``; raise when out of time.

        Raises
        ------
        SynthesisTimeout
            The deadline has passed; the message says how far the solve got.
        """
        now = self._clock()
        self.last = Progress(stage, now - self.start, info)
        if self.on_progress is not None:
            self.on_progress(self.last)
        if self.deadline is not None and now >= self.deadline:
            raise SynthesisTimeout(
                f"out of time after {now - self.start:.1f} s (limit {self.timeout:g} s) "
                f"in {self.last.text()}", progress=self.last, limit=self.timeout)


def unlimited() -> Monitor:
    """A fresh monitor without deadline or callback (the default of every solve)."""
    return Monitor()
