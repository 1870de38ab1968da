"""The checker's verdict: a :class:`Report`, its text for the command line, and the problem list
that keeps at most a fixed number of problems per check."""

from __future__ import annotations

from collections import defaultdict
from dataclasses import dataclass, field

#: How many problems of one kind a report lists before summing up the rest.
DEFAULT_MAX_PER_CHECK = 20


@dataclass(frozen=True)
class Report:
    """The verdict of the checker.

    Attributes
    ----------
    ok
        ``True`` when no problem was found.
    problems
        Human-readable problems, each naming the node ids and states involved.
    checked
        Counts of what was checked (nodes, edges, environment moves, ...).
    kind
        ``"strategy"`` or ``"counterstrategy"``.
    """

    ok: bool
    problems: tuple[str, ...]
    checked: dict = field(default_factory=dict, hash=False)
    kind: str = "strategy"


def format_report(report: Report) -> str:
    """A multi-line text of ``report`` for the command line.

    Examples
    --------
    >>> print(format_report(Report(True, (), {"nodes": 2, "edges": 3})))
    strategy: OK (nodes=2, edges=3)
    """
    counts = ", ".join(f"{k}={v}" for k, v in report.checked.items())
    if report.ok:
        return f"{report.kind}: OK ({counts})"
    lines = [f"{report.kind}: {len(report.problems)} problem"
             f"{'' if len(report.problems) == 1 else 's'} ({counts})"]
    lines.extend(f"  - {p}" for p in report.problems)
    return "\n".join(lines)


class Problems:
    """Problems grouped by check, at most ``limit`` listed per check."""

    def __init__(self, limit: int) -> None:
        self.limit = limit
        self.items: list[str] = []
        self.counts: dict[str, int] = defaultdict(int)
        self.open_ended: set[str] = set()

    def add(self, check: str, message: str) -> None:
        self.counts[check] += 1
        if self.counts[check] <= self.limit:
            self.items.append(message)

    def full(self, check: str) -> bool:
        """Whether ``check`` has more problems than are listed; enumerations stop there."""
        return self.counts[check] > self.limit

    def stop(self, check: str) -> None:
        """Note that the enumeration of ``check``'s problems stopped early."""
        self.open_ended.add(check)

    def result(self) -> tuple[str, ...]:
        extra = [f"... and {'at least ' if check in self.open_ended else ''}"
                 f"{c - self.limit} more {check} problems"
                 for check, c in self.counts.items() if c > self.limit]
        return tuple(self.items + extra)

