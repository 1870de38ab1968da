"""``auto``: the back end chosen from the game, with the reason.

The rule follows the back-end benchmark (``experiments/results/benchmark_backends_per-region.md``
and ``auto_rule.md``).  With CUDD (``dd.cudd``) available, two back ends matter: the explicit
reference, whose cost grows with the number of transitions it lists, and ``bdd``, whose cost
grows with the size of the sets' BDDs.  On games with few transitions the explicit reference is
faster (3 robots on 2x3 with per-region fairness, 43k transitions: 0.6 s of CPU against 2.7 s),
on large ones ``bdd`` wins by far (Example 1 interleaved, 4.4M transitions: 23x).  So ``auto``
first lists the game explicitly with a small transition limit (:data:`EXPLICIT_TRANSITIONS`)
and a limit on the work of listing (:data:`EXPLICIT_LISTING_WORK`: games with large formulas,
such as big grids' topologies, are slow to list however few their transitions), which together
bound what the attempt can cost, and keeps that back end when the game fits; otherwise it takes
``bdd``.  The transition limit is also at most :data:`DENSE_FRACTION` of the ``2**bits`` bit
patterns (games of at most :data:`SMALL_TRANSITIONS` are listed whatever their density): on
dense games (2 robots on 3x4 per-region, 52,968 transitions over 16 bits) bdd is the faster
even when they are small, on sparse ones (4 robots on 2x3, 51,624 over 24 bits) the explicit
reference, 2.3x.  The limits count the game, not the clock, so the choice is the
same on every run.
(An earlier rule also listed sparse games, few transitions for their state bits, up to 1.5M
transitions: 3 robots on 3x3 per-region, 910,536 transitions over 24 bits, was faster explicit
than on bdd, 19.7 s against 27.5 s.  Since environment goals of disjoint guards are decided in
one inner fixpoint (:mod:`~mrsynth.solvers.goal_groups`) bdd is the faster there, to a verified
controller 21.9 s against 34.8 s and 15.5 against 22.0 s with per-robot fairness, to the answer
15.0 against 51.2 s, so the rule is gone.)  Without CUDD (``dd.autoref`` is pure Python and
slow) it takes the explicit reference while the game is small enough to list
(:data:`EXPLICIT_BITS` state bits), and the SAT back end otherwise.

Whether a strategy (or counterstrategy) is wanted counts too.  With OxiDD installed (the
``oxidd`` extra, found on disk as CUDD is, not imported), a game asked for its answer only
(``synth --realizability``) goes to ``oxidd`` at once, whatever its size: the same fixpoint on a
multi-threaded engine, the fastest back end to the answer on all but one game of the benchmark
(``experiments/results/auto_rule.md``: on small games as fast as the explicit reference, whose
listing alone costs more than OxiDD's solve once the game has a few thousand transitions, e.g.
0.4-0.9 s to give up listing Example 1 interleaved that OxiDD decides in 0.07 s; on the 3-robot
patrols 1.5-3x faster than ``bdd``), so no listing is tried.  The exception is 4 robots on 2x3
(51,624 transitions over 24 bits: explicit 5.1 s, oxidd 12.1 s), which no count known before
listing tells from 3 robots on 3x3 (910,536 transitions over the same 24 bits: explicit 51 s,
oxidd 6.3 s), where an attempt to list 60,000 transitions costs 1.8 s, a third of OxiDD's
solve.  When a strategy is
wanted the rule above holds and ``bdd`` stays the BDD back end: OxiDD's explicit extraction is
slower than bdd's on the large games (``auto_rule.md``: 3 robots on 3x3 per-region 27.0 s to a
verified controller against bdd's 21.9 s, 2 robots on 4x5 7.4 against 4.4 s), and only ``bdd``
makes symbolic controllers, which games past the explicit budget need; a symbolic controller
asked for (``controller="symbolic"``) goes to ``bdd`` at once.  Without CUDD, OxiDD takes the games
that are too large to list, strategy or not, in place of the SAT back end.
"""

from __future__ import annotations

import importlib.machinery
import importlib.util
import logging
import os
import sys
from dataclasses import dataclass
from typing import Any

from ..errors import GameTooLargeError
from ..game.bits import BitGame
from .base import Backend
from .explicit_backend import ExplicitBackend
from .registry import get_backend

log = logging.getLogger(__name__)

AUTO = "auto"

#: games with at most this many state bits are listed by the explicit back end when CUDD is missing
EXPLICIT_BITS = 20

#: with CUDD, games with at most this many reachable transitions go to the explicit back end
EXPLICIT_TRANSITIONS = 60_000

#: ... and at most this fraction of the ``2**bits`` bit patterns of the state: on dense games
#: the BDDs are small for what the listing enumerates (``auto_rule_controller/auto_rule.md``, to a
#: verified controller: 2 robots on 3x4 per-region, 52,968 transitions over 16 bits, 0.81 of
#: 2^16, bdd 1.46 s against explicit 2.68 s; 4 robots on 2x3, 51,624 over 24 bits, 0.003,
#: explicit 6.2 s against bdd 14.1 s); the listing attempt stops there too, sooner on dense games
DENSE_FRACTION = 1 / 4

#: ... except that games of at most this many transitions are listed whatever their density:
#: sub-second on every back end (``auto_rule_controller/auto_rule.md``: Example 2 one at a time,
#: 40 transitions over 7 bits, explicit 0.18 s, bdd 0.20; 2 robots on 2x3, 4,302 over 12 bits,
#: 0.35 and 0.38), and a listing loads no BDD library
SMALL_TRANSITIONS = 5_000

#: ... and only when listing them evaluates at most this many formula nodes
#: (:attr:`ExplicitBackend.listing_work`): 3 robots on 2x3 interleaved take 1.2e8 and list in
#: 0.27 s, 4 robots on 2x3 3.6e8 and 0.9 s; 2 robots on 8x8 one at a time take 9.4e9 and 2.1 s
#: of CPU, while bdd solves that game in 0.15 s
EXPLICIT_LISTING_WORK = 1_000_000_000

@dataclass(frozen=True)
class Choice:
    """The back end ``auto`` picked and why."""

    solver: str
    reason: str


def _extension_installed(package: str, module: str, loaded: str) -> bool:
    """Whether ``package`` and its compiled ``module`` are installed: found on disk, not imported
    (importing dd or oxidd costs start-up on a small game that another back end solves); true at
    once when ``loaded`` is imported already."""
    if loaded in sys.modules:
        return True
    try:
        spec = importlib.util.find_spec(package)
    except (ImportError, ValueError):
        return False
    if spec is None or not spec.submodule_search_locations:
        return False
    return any(os.path.isfile(os.path.join(folder, module + suffix))
               for folder in spec.submodule_search_locations
               for suffix in importlib.machinery.EXTENSION_SUFFIXES)


def _cudd_available() -> bool:
    """Whether dd's CUDD module is installed (dd.cudd), found on disk, not imported."""
    return _extension_installed("dd", "cudd", "dd.cudd")


def _oxidd_available() -> bool:
    """Whether the oxidd package and its compiled core (oxidd._oxidd) are installed, found on
    disk, not imported."""
    return _extension_installed("oxidd", "_oxidd", "oxidd")


def _choose(bitgame: BitGame, strategy: bool = True,
            symbolic: bool = False) -> tuple[Choice, Backend | None]:
    """The choice, and the explicit back end when the choice listed the game already;
    ``strategy``: whether a strategy or counterstrategy will be built; ``symbolic``: whether it
    must be symbolic (BDDs of bdd)."""
    bits = len(bitgame.state_bits)
    cudd, oxidd = _cudd_available(), _oxidd_available()
    if symbolic and strategy and cudd:
        return Choice("bdd", "a symbolic controller: BDDs on CUDD, the back end it is made "
                             "of"), None
    if oxidd and not strategy:
        return Choice("oxidd", f"the answer only ({bits} state bits): BDDs on OxiDD are the "
                               "fastest back end to the answer, on small games as on large "
                               "ones (a listing would cost more than the solve)"), None
    answer_on_oxidd = oxidd and not cudd
    if cudd or oxidd:
        limit = min(EXPLICIT_TRANSITIONS,
                    max(SMALL_TRANSITIONS, int(DENSE_FRACTION * 2 ** bits)))
        try:
            listed = ExplicitBackend(bitgame, max_transitions=limit,
                                     max_listing_work=EXPLICIT_LISTING_WORK)
        except GameTooLargeError as err:
            why = str(err).split(";")[0]
            if limit < EXPLICIT_TRANSITIONS and "transitions" in why:
                why += f" (1/{round(1 / DENSE_FRACTION)} of 2^{bits}: a dense game)"
            if answer_on_oxidd:
                return Choice("oxidd", f"{bits} state bits, not for the explicit back end "
                                       f"({why}), and dd.cudd is not available: BDDs on "
                                       "OxiDD"), None
            return Choice("bdd", f"{bits} state bits, not for the explicit back end ({why}): "
                                 "BDDs on CUDD are the fastest back end on such games"
                                 + (" when a strategy is wanted" if oxidd else "")), None
        return Choice("explicit", f"{len(listed.triple_pair):,} transitions (at most "
                                  f"{limit:,}, the listing limit of a game of {bits} state "
                                  "bits): the explicit reference is the fastest back end on "
                                  "games this small"), listed
    if bits <= EXPLICIT_BITS:
        return Choice("explicit", f"dd.cudd is not available and {bits} state bits "
                                  f"(<= {EXPLICIT_BITS}) can be listed"), None
    return Choice("pysat", f"dd.cudd is not available and {bits} state bits "
                           f"(> {EXPLICIT_BITS}) are too many to list"), None


def choose_backend(bitgame: BitGame, strategy: bool = True) -> Choice:
    """The back end for ``bitgame`` (see the module docstring); ``strategy``: whether a strategy
    or counterstrategy is wanted (``False``: the answer only)."""
    choice, _ = _choose(bitgame, strategy)
    log.info("auto: %s (%s)", choice.solver, choice.reason)
    return choice


def resolve(bitgame: BitGame, solver: str, strategy: bool = True) -> tuple[str, Choice | None]:
    """``solver`` itself, or the back end ``auto`` picks for ``bitgame`` and its :class:`Choice`."""
    if solver != AUTO:
        return solver, None
    choice = choose_backend(bitgame, strategy)
    return choice.solver, choice


def build(bitgame: BitGame, solver: str, options: dict[str, Any] | None = None, *,
          strategy: bool = True, symbolic: bool = False) -> tuple[Backend, str, Choice | None]:
    """The back end ``solver`` (or the one ``auto`` picks) built on ``bitgame``.

    Returns the back end, its registry name and, for ``auto``, the :class:`Choice`.  When
    ``auto`` listed the game to decide, that listing is the back end returned (unless
    ``options`` ask for another configuration).  ``strategy``: whether a strategy or
    counterstrategy will be built (``False``: the answer only), which ``auto`` counts.
    """

    choice, built = (None, None)
    if solver == AUTO:
        choice, built = _choose(bitgame, strategy, symbolic)
        log.info("auto: %s (%s)", choice.solver, choice.reason)
        solver = choice.solver
    if built is None or options:
        built = get_backend(solver)(bitgame, **(options or {}))
    return built, solver, choice
