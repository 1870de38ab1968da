"""The goal monitor: how often a simulated run meets each system goal.

Used by the executor to stop a run once every goal has been visited often enough, and by the
speed-up experiment to compare runs of different strategies (it does not read the strategy's
own goal memory).
"""

from __future__ import annotations

from typing import Sequence


class GoalMonitor:
    """Count how often a run meets each system goal, round robin.

    A pointer waits for one goal at a time, in order; a transition that meets the awaited goal
    counts one visit of it and moves the pointer on (through every following goal the same
    transition meets, at most once round).  Transitions that change nothing (the same state
    again, as at a decision period in which nothing happens) are not counted: a team resting in
    a state that meets every goal would otherwise finish a round at every decision period.  A
    goal that holds for a long time is counted once per round, and goals that hold vacuously are
    passed as soon as their turn comes.  Independent of the strategy's own memory, so that runs
    of different strategies compare.

    With ``order="any"`` a round is complete once every goal has held (on a transition that
    changes the state) since the round began, in whatever order; ``visits[j]`` counts the rounds
    in which goal ``j`` held and :attr:`rounds` the complete rounds.  This is the measure for
    strategies that take the goals in any order (:mod:`mrsynth.solvers.timed_extract`), and a
    round-robin round is one of them too, so both kinds compare under it.
    """

    #: how rounds are counted
    ORDERS = ("round-robin", "any")

    def __init__(self, n_goals: int, order: str = "round-robin") -> None:
        if order not in self.ORDERS:
            raise ValueError(f"unknown goal order {order!r}: use one of {', '.join(self.ORDERS)}")
        self.order = order
        self.visits = [0] * n_goals
        self.met = [0] * n_goals
        self.pointer = 0
        self.pending = set(range(n_goals))
        self.completed = 0

    def observe(self, met: Sequence[bool], *, changed: bool = True) -> tuple[int, ...]:
        """Record one transition (``changed``: whether it changed the state); return the
        indices of the goals it met."""
        for j, m in enumerate(met):
            self.met[j] += bool(m)
        if self.order == "any":
            for j in [j for j, m in enumerate(met) if m and changed and j in self.pending]:
                self.visits[j] += 1
                self.pending.discard(j)
            if not self.pending and self.visits:
                self.completed += 1
                self.pending = set(range(len(self.visits)))
            self.pointer = min(self.pending) if self.pending else 0
            return tuple(j for j, m in enumerate(met) if m)
        for _ in range(len(self.visits) if changed else 0):
            if not met[self.pointer]:
                break
            self.visits[self.pointer] += 1
            self.pointer = (self.pointer + 1) % len(self.visits)
        return tuple(j for j, m in enumerate(met) if m)

    @property
    def rounds(self) -> int:
        """How many times every goal has been visited (complete rounds, ``order="any"``)."""
        if self.order == "any":
            return self.completed
        return min(self.visits)
