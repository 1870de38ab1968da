"""A symbolic controller from the bdd back end's fixpoint: the strategy as BDDs, no enumeration.

The relation of system goal ``j`` is made of the rank layers of the fixpoint as slugs'
``--symbolicStrategy`` makes it (``extensionExtractSymbolicStrategy.hpp``; Piterman, Pnueli,
Sa'ar 2006, Sec. 4; Bloem et al. 2012, Sec. 5): with ``T = rho_e & rho_s`` and ``Y^k`` the rank
layers of goal ``j`` (``D^k = Y^k & !Y^{k-1}`` the states of rank exactly ``k``), the classes, in
this order of preference,

1. ``Z & T & J^s_j & Z'``: the goal is met and the play stays winning;
2. ``D^k & T & Y^{k-1}'``: one rank down, for every ``k > 0``;
3. ``D^k & X_{k,i} & !X_{k,<i} & T & !J^e_i & X_{k,i}'``: waiting for env goal ``i`` in
   ``X_{k,i}``, at the least ``i`` of the state;

each taken only for the (state, input) pairs that no earlier class answers (slugs'
``casesCovered``).  Initial states outside the care set (see :mod:`~mrsynth.solvers.fixpoint`)
get one step into the care part of Z.  Then the relation is made a function: for every (state,
input) only the least reply in the game's bit order is kept, as the explicit extraction's
``canonical`` rule chooses.  The memory is the goal counter (see
:mod:`mrsynth.controller.symbolic`).

Against slugs (``computeAndPrintSymbolicStrategy``): the same classes and ``casesCovered``, and
the same memory update (the counter moves on when the transition satisfies the goal, slugs'
``theseTrans``); slugs conjoins the goals' relations with a binary counter ``_jx_b*`` into one
BDD and keeps every reply of a class, mrsynth keeps one BDD per goal (the counter is the index)
and one reply per (state, input), so that :meth:`~mrsynth.controller.symbolic.SymbolicController.expand`
is the explicit machine of these choices; slugs' initial states are all of
``Z & theta_s & theta_e``, mrsynth's one per initial input under the default semantics.

The construction is a few BDD operations per rank and goal; its cost does not depend on the
number of states or moves.
"""

from __future__ import annotations

import logging
from typing import Any, Callable

from ..controller.symbolic import SymbolicController, current_name, next_name
from ..errors import SolverError
from ..game.game import InitSemantics
from .fixpoint import Fixpoint
from .progress import Monitor, unlimited

log = logging.getLogger(__name__)


def least(bdd: Any, u: Any, names: list[str], check: Callable[[], None] | None = None) -> Any:
    """``u`` with, for every assignment of the other variables, only its least assignment of
    ``names`` (in that order, 0 before 1).

    Per variable one relational product (``exists names. u & !v``, CUDD's and-abstraction in one
    pass on dd.cudd) and one conjunction; ``check`` is called before each (a deadline's).
    """
    and_exists = _and_exists(bdd)
    for v in names:
        if check is not None:
            check()
        not_var = ~bdd.var(v)
        can_zero = and_exists(u, not_var, names)
        u &= not_var | ~can_zero
    return u


def _and_exists(bdd: Any) -> Any:
    """``exists qvars. u & v`` in one pass for a dd.cudd manager, else conjunction then
    quantification."""
    try:
        from dd import cudd
    except ImportError:  # pragma: no cover
        cudd = None
    if cudd is not None and isinstance(bdd, cudd.BDD):
        return cudd.and_exists
    return lambda u, v, qvars: bdd.exist(qvars, u & v)  # pragma: no cover


def extract_symbolic_strategy(backend, fp: Fixpoint, *,
                              monitor: Monitor | None = None) -> SymbolicController:
    """The symbolic strategy of a realizable game solved by the bdd back end.

    Parameters
    ----------
    backend
        A :class:`~mrsynth.solvers.bdd_backend.BddBackend` after the fixpoint.
    fp
        Its complete fixpoint.

    monitor
        Asked between the BDD operations of every goal and rank; its deadline stops the
        construction (:class:`~mrsynth.errors.SynthesisTimeout`).

    Raises
    ------
    SolverError
        Another back end, or an incomplete fixpoint.
    """
    monitor = monitor or unlimited()
    if getattr(backend, "name", None) != "bdd":
        raise SolverError(f"symbolic controllers come from the bdd back end, not "
                          f"{getattr(backend, 'name', backend)!r} (use --solver bdd, or "
                          f"--controller explicit)")
    if not fp.complete:
        raise SolverError("the fixpoint stopped early (unrealizable): it has no strategy")
    b = backend.bdd
    bitgame = backend.bitgame
    game = backend.game
    bits = bitgame.state_bits
    n, n_in = len(bits), len(bitgame.input_bits)
    cur = [current_name(k) for k in range(n)]
    nxt = [next_name(k) for k in range(n)]
    prime = dict(zip(cur, nxt))
    yp = nxt[n_in:]

    def primed(u: Any) -> Any:
        return b.let(prime, u)

    trans = backend.rho_e & backend.rho_s
    z, z_care = fp.z, fp.z_care
    z_next = primed(z_care)
    relations, goals = [], []
    for j, js in enumerate(game.sys_goals):
        goal = backend.from_formula(js)
        ranks = fp.goals[j]
        covered = b.false          # (state, input') pairs answered so far
        rel = b.false

        def take(cls: Any) -> None:
            nonlocal covered, rel
            fresh = cls & ~covered
            if fresh == b.false:
                return
            rel |= fresh
            covered |= b.exist(yp, fresh)

        take(z_care & trans & goal & z_next)
        below = b.false
        for k, y in enumerate(ranks.y):
            monitor.check("symbolic strategy", goal=j, rank=k)
            layer = y & ~below
            if k > 0:
                take(layer & trans & primed(ranks.y[k - 1]))
            earlier = b.false
            for i, je in enumerate(game.env_goals):
                x = ranks.x[k][i]
                here = layer & x & ~earlier
                if here != b.false:
                    take(here & trans & ~backend.from_formula(je) & primed(x))
                earlier |= x
            below = y
        outside = z & ~fp.care
        if outside != b.false:
            take(outside & trans & z_next)
        relations.append(least(b, rel, yp, lambda: monitor.check(
            "symbolic strategy", goal=j, step="least replies")))
        goals.append(goal)
        log.debug("symbolic strategy: goal %d relation %d nodes", j, relations[-1].dag_size)
    theta_s = backend.from_formula(game.theta_s)
    theta_e = backend.from_formula(game.theta_e)
    if game.init_semantics is InitSemantics.ROBOTICS:
        init = theta_e & theta_s & z
    else:
        outputs = cur[n_in:]
        inputs_ok = b.exist(outputs, theta_e) if outputs else theta_e
        init = least(b, inputs_ok & theta_s & z, outputs)
    return SymbolicController(variables=tuple(bits), n_inputs=n_in, bdd=b,
                              relations=relations, goals=goals, init=init,
                              meta={"solver": "bdd", "construction": "rank layers, least reply"},
                              bitgame=bitgame)



#: the most moves (edges of the explicit machine reachable from the initial states, counted on
#: a symbolic controller's BDDs, :func:`choose_controller`) for which the explicit machine is
#: kept (by :mod:`mrsynth.explanation`; ``controller="auto"`` counts another way, see
#: :data:`EXPLICIT_BUILT_BUDGET`)
EXPLICIT_BUDGET = 20_000

#: the most moves of the explicit machine for which ``controller="auto"``
#: (:func:`mrsynth.solvers.synthesis.synthesize`) keeps it, counted on the machine as the
#: explicit extraction builds it (its own reply rule: ``progress`` replies move several robots
#: at once and make more moves than the canonical replies :data:`EXPLICIT_BUDGET` counts on the
#: BDDs).  Past it the symbolic controller is built, which is far slower to make than the
#: explicit machine where both can be made: on 3 robots on 4x4 per-region the explicit
#: extraction passed 100,000 moves after 28,540 of its 28,751 states and the symbolic
#: construction then ran out of 180 s, while the explicit machine (103,066 moves) was made,
#: minimised and verified in 74 s in all; 4 robots on 3x3 (98,807 moves) in 160 s.  An explicit
#: machine of this many moves is tens of MB in memory and verifies in well under a minute;
#: passing the budget costs at most this many moves of extraction before the symbolic
#: controller is built.  Example 1 interleaved (88,240 moves) and 3 robots on 3x3 (9,904) stay
#: explicit.
EXPLICIT_BUILT_BUDGET = 250_000


def choose_controller(controller: SymbolicController, stats: dict | None = None,
                      budget: int = EXPLICIT_BUDGET) -> tuple[str, str]:
    """``("explicit" | "symbolic", reason)`` for a symbolic controller already built: explicit
    while its machine is small.

    The measure is the work of the explicit machine of *this* controller (its canonical least
    replies), not the clock: its reachable (state, memory) pairs and their moves, counted on the
    BDDs (:meth:`~mrsynth.controller.symbolic.SymbolicController.count`).  ``stats`` gets the
    counts (``reachable_nodes``, ``reachable_moves``).  ``controller="auto"`` of
    :func:`~mrsynth.solvers.synthesis.synthesize` does not use it: it counts the explicit
    machine it builds (whose reply rule may differ), and builds no symbolic controller when that
    one fits.
    """
    counted = controller.count()
    if stats is not None:
        stats["reachable_nodes"] = counted["nodes"]
        stats["reachable_moves"] = counted["moves"]
    size = f"{counted['nodes']} reachable states x memory, {counted['moves']} moves"
    if counted["moves"] <= budget:
        return "explicit", f"{size}: within the explicit budget of {budget} moves"
    return "symbolic", f"{size}: past the explicit budget of {budget} moves"
