"""Unrealizable cores: a minimal set of guarantees that the environment still defeats.

The oracle decides realizability only (the fixpoint of :mod:`mrsynth.solvers.fixpoint` and
:func:`mrsynth.solvers.synthesis.is_realizable`, no strategy), on the game that keeps every
assumption, the formulas of no candidate, and the chosen candidates.  Dropping a guarantee only
helps the system, so realizability is monotone in the kept set; the minimisation uses that
twice:

* answers are reused for contained sets: a set inside a known realizable one is realizable, a
  set containing a known unrealizable one is unrealizable (Firman, Maoz, Ringert 2020, Sec. 4);
* every fixpoint ends as soon as its shrinking iterate no longer covers the initial condition
  (early unrealizability detection, :func:`~mrsynth.solvers.synthesis.solve_fixpoint`);
* it starts with the cheap GR(1)-specific cuts: all liveness lines away (a core of safety and
  initial lines, a deadlock, is found without one goal), then one goal at a time (most
  livelocks need a single goal);

and then minimises what is left: by deletion (drop one candidate at a time, keep it out when
the rest is still unrealizable) when at most :data:`DELETION_UP_TO` candidates are left, else
by delta debugging (ddmin, Zeller & Hildebrandt 2002).  Deletion asks about games that keep
nearly every constraint, which the explicit back end solves fastest (a game without a robot's
topology or the collision rule has many more reachable states); ddmin needs fewer questions
when the core is much smaller than the set.  Both end with every set of the core minus one
candidate checked realizable: the core is 1-minimal.

References
----------
A. Zeller, R. Hildebrandt. Simplifying and isolating failure-inducing input. IEEE TSE 28(2),
2002.
E. Firman, S. Maoz, J. O. Ringert. Performance heuristics for GR(1) synthesis and related
algorithms. Acta Informatica 57, 2020.
V. Raman, H. Kress-Gazit. Explaining impossible high-level robot behaviors. IEEE T-RO 29(1),
2013.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field
from typing import Any, Callable, Sequence

from ..game.bits import BitGame
from ..solvers.auto import build
from ..solvers.fixpoint import winning_region
from ..solvers.registry import DEFAULT_SOLVER
from ..solvers.synthesis import is_realizable, solve_fixpoint
from .candidates import Candidate, restrict

log = logging.getLogger(__name__)


def decide(bitgame: BitGame, solver: str = DEFAULT_SOLVER,
           options: dict[str, Any] | None = None, *, early: bool = True) -> bool:
    """Realizability of ``bitgame`` with back end ``solver``: the fixpoint only, keeping no
    strategy memory (no ranks), ended as soon as an initial state is lost when ``early``
    (:func:`~mrsynth.solvers.synthesis.solve_fixpoint`); ``auto`` picks its back end for the
    answer only."""
    backend = build(bitgame, solver, options, strategy=False)[0]
    try:
        fp = solve_fixpoint(backend, keep_ranks=False) if early else \
            winning_region(backend, keep_ranks=False)
        return is_realizable(backend, fp)
    finally:
        close = getattr(backend, "close", None)
        if close is not None:
            close()


@dataclass
class MonotoneOracle:
    """A monotone property of sets of candidate indices, asked once per distinct question.

    ``holds(S)`` must imply ``holds(T)`` for every ``T`` containing ``S``.  Answers are kept:
    a set inside one where the property failed fails, a set containing one where it held holds.

    Attributes
    ----------
    test
        The property, asked only when no kept answer decides it.
    calls, reused, seconds
        How often ``test`` ran, how many questions kept answers decided, the time in ``test``.
    """

    test: Callable[[frozenset[int]], bool]
    calls: int = 0
    reused: int = 0
    seconds: float = 0.0
    _held: list[frozenset[int]] = field(default_factory=list)
    _failed: list[frozenset[int]] = field(default_factory=list)

    def __call__(self, keep: frozenset[int]) -> bool:
        if any(h <= keep for h in self._held):
            self.reused += 1
            return True
        if any(keep <= f for f in self._failed):
            self.reused += 1
            return False
        start = time.perf_counter()
        answer = self.test(keep)
        self.seconds += time.perf_counter() - start
        self.calls += 1
        (self._held if answer else self._failed).append(keep)
        log.debug("oracle call %d: %d kept -> %s", self.calls, len(keep), answer)
        return answer


#: Minimise by deletion up to this many candidates, by ddmin above.
DELETION_UP_TO = 12


def deletion(items: Sequence[int], holds: Callable[[frozenset[int]], bool]) -> list[int]:
    """A 1-minimal subset of ``items`` on which the monotone ``holds`` is true, by deletion.

    ``holds(set(items))`` must be true; each element is left out in turn and stays out when
    ``holds`` still holds without it.
    """
    c = list(items)
    for e in list(c):
        rest = [x for x in c if x != e]
        if holds(frozenset(rest)):
            c = rest
    return c


def ddmin(items: Sequence[int], holds: Callable[[frozenset[int]], bool]) -> list[int]:
    """A 1-minimal subset of ``items`` on which the monotone ``holds`` is true.

    ``holds(set(items))`` must be true.  The result ``c`` has ``holds(c)`` and, for every
    element ``e`` of ``c``, not ``holds(c - {e})`` (ddmin's last round tests every complement
    of one element).
    """
    c = list(items)
    if holds(frozenset()):
        return []
    n = 2
    while len(c) >= 2:
        chunks = [c[k * len(c) // n:(k + 1) * len(c) // n] for k in range(n)]
        chunks = [ch for ch in chunks if ch]
        for ch in chunks:
            if holds(frozenset(ch)):
                c, n = ch, 2
                break
        else:
            for ch in chunks:
                rest = [e for e in c if e not in ch]
                if holds(frozenset(rest)):
                    c, n = rest, max(n - 1, 2)
                    break
            else:
                if n >= len(c):
                    break
                n = min(len(c), 2 * n)
    return c


def minimise(items: Sequence[int], holds: Callable[[frozenset[int]], bool]) -> list[int]:
    """A 1-minimal subset: :func:`deletion` up to :data:`DELETION_UP_TO` items, else
    :func:`ddmin`."""
    return (deletion if len(items) <= DELETION_UP_TO else ddmin)(items, holds)


@dataclass
class CoreResult:
    """An unrealizable core (indices into the candidates) and what finding it cost."""

    core: list[int]
    calls: int
    reused: int
    seconds: float


def unrealizable_core(bitgame: BitGame, cands: Sequence[Candidate], *,
                      solver: str = DEFAULT_SOLVER, options: dict[str, Any] | None = None
                      ) -> CoreResult:
    """A minimal set of ``cands`` that, with everything else of the game kept but the other
    candidates, is unrealizable; every set of the core minus one is realizable.

    The game must be unrealizable with all candidates (the caller has checked).
    """
    every = range(len(cands))

    def unrealizable(keep: frozenset[int]) -> bool:
        dropped = [cands[k] for k in every if k not in keep]
        return not decide(restrict(bitgame, dropped), solver, options)

    oracle = MonotoneOracle(unrealizable)
    oracle._held.append(frozenset(every))  # the caller's answer
    core = list(every)
    goals = [k for k in core if cands[k].is_liveness]
    if goals:
        safety = [k for k in core if k not in goals]
        if oracle(frozenset(safety)):
            core = safety
        else:
            for j in goals:
                if oracle(frozenset(safety + [j])):
                    core = safety + [j]
                    break
    core = sorted(minimise(core, oracle))
    return CoreResult(core, oracle.calls, oracle.reused, oracle.seconds)
