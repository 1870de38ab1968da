"""``auto``: the back end chosen from the game, with the reason.

The rule follows the back-end benchmark (``experiments/results/benchmark_backends.md``): the BDD
back end on CUDD decides every robot game of the benchmark fastest or within noise of the fastest
(the explicit reference ties it only on games of a few dozen states, where both take
milliseconds), and it is the only one that decides the largest ones; so ``auto`` takes ``bdd``
whenever ``dd.cudd`` imports.  Without CUDD (``dd.autoref`` is pure Python and slow) it takes the
explicit reference while the game is small enough to list, and the SAT back end otherwise.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

from ..game.bits import BitGame

log = logging.getLogger(__name__)

AUTO = "auto"

#: games with at most this many state bits are listed by the explicit back end when CUDD is missing
EXPLICIT_BITS = 20


@dataclass(frozen=True)
class Choice:
    """The back end ``auto`` picked and why."""

    solver: str
    reason: str


def _cudd_available() -> bool:
    try:
        import dd.cudd  # noqa: F401
    except ImportError:
        return False
    return True


def choose_backend(bitgame: BitGame) -> Choice:
    """The back end for ``bitgame`` (see the module docstring)."""
    bits = len(bitgame.state_bits)
    if _cudd_available():
        choice = Choice("bdd", f"{bits} state bits: BDDs on CUDD are the fastest back end on "
                               "every game of the benchmark")
    elif bits <= EXPLICIT_BITS:
        choice = Choice("explicit", f"dd.cudd is not available and {bits} state bits "
                                    f"(<= {EXPLICIT_BITS}) can be listed")
    else:
        choice = Choice("pysat", f"dd.cudd is not available and {bits} state bits "
                                 f"(> {EXPLICIT_BITS}) are too many to list")
    log.info("auto: %s (%s)", choice.solver, choice.reason)
    return choice


def resolve(bitgame: BitGame, solver: str) -> tuple[str, Choice | None]:
    """``solver`` itself, or the back end ``auto`` picks for ``bitgame`` and its :class:`Choice`."""
    if solver != AUTO:
        return solver, None
    choice = choose_backend(bitgame)
    return choice.solver, choice
