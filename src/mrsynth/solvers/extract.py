"""Explicit strategies and counterstrategies from the fixpoints, over any back end.

Strategy: the standard construction (Piterman, Pnueli, Sa'ar 2006, Sec. 4; Bloem et al. 2012,
Sec. 5): the memory is the system goal ``j`` pursued next.  In a state of rank ``k`` (the least
``k`` with the state in ``Y_j^k``) and the least env goal ``i`` with the state in ``X_{j,k,i}``, the
system answers an environment move ``x'`` with, in this order of preference,

1. a move satisfying ``J^s_j`` into Z (then it pursues goal ``j + 1``),
2. a move into ``Y_j^{k-1}`` (progress in rank),
3. a move satisfying ``!J^e_i`` into ``X_{j,k,i}`` (waiting for the environment to meet ``J^e_i``).

The first of these classes that has a reply is the class used; which reply of it is chosen is the
*reply rule* (:data:`REPLY_RULES`):

``canonical``
    the back end's first reply of the class (:meth:`~mrsynth.solvers.base.Backend.sys_reply`
    prefers outputs at 0): every part of the system not needed for goal ``j`` keeps still.
``progress``
    among the replies of the class, one that also advances the other system goals: the other goals
    are visited in the order they will be pursued (``j + 1, j + 2, ...``): when the reply meets
    goal ``j`` (class 1), first the goal pursued next; then the goals whose variables are
    disjoint from the goals already taken (in a robot game: the next goal of each other robot);
    then those sharing variables with goal ``j`` (the same robot's later goals); then, for each
    output variable, that it keeps its value (inertia: a robot at rest stays at rest, a motion
    under way is not called off, so that what no goal asks for does not change); then the rest.
    For each goal, the first of *its own* classes (1-3 above, at its own rank and env goal; for
    goals sharing variables with those taken only 1-2, strict progress) that is still compatible
    with everything taken so far is conjoined to the target.  The stronger target is asked first and the plain class
    target is the fallback, so the construction's guarantee is untouched: the class, the rank of
    goal ``j`` and the memory are those of the canonical rule; only the choice inside the class
    differs.  The back end answers all moves of a state at once with
    :meth:`~mrsynth.solvers.base.Backend.answer_moves_refined` (one relational step per target
    tried on bdd, one array evaluation on explicit, one solver session per move on pysat/z3);
    the default for the interleaved encoding on explicit and bdd (see
    :func:`mrsynth.solvers.synthesis.default_reply`).

Counterstrategy: the environment's dual.  Its memory is the system goal ``j`` it denies and the
environment goal ``i`` it pursues next; the layer (rank of the outer mu) and the ``Xb`` rank are
read off the state.  See :func:`mrsynth.solvers.fixpoint.env_winning_region`.
"""

from __future__ import annotations

import logging
from typing import Any

from ..controller.strategy import NodeNumbering, Strategy
from ..errors import GameTooLargeError, SolverError
from ..game.game import InitSemantics
from ..logic import ast
from ..logic.predicate import step_predicate
from .base import Backend, InSet, State
from .fixpoint import EnvFixpoint, Fixpoint
from .progress import Monitor, unlimited
from .timed_extract import GOAL_ORDERS, extract_timed_strategy

log = logging.getLogger(__name__)


def _first_index(backend: Backend, sets: list[Any], state: State) -> int | None:
    for k, s in enumerate(sets):
        if backend.contains(s, state):
            return k
    return None


class _FirstIndex:
    """The least ``k`` with a state in ``sets[k]``, by binary search on the unions
    ``sets[0] | ... | sets[k]`` (an increasing chain: the state is in the ``k``-th union iff it
    is in one of ``sets[:k + 1]``): about ``log2(len(sets)) + 1`` membership tests instead of
    up to ``len(sets)``, for ``len(sets) - 1`` unions made once."""

    def __init__(self, backend: Backend, sets: list[Any]) -> None:
        self.backend = backend
        self.unions = []
        acc = None
        for s in sets:
            acc = s if acc is None else backend.disj(acc, s)
            self.unions.append(acc)

    def __call__(self, state: State) -> int | None:
        contains, unions = self.backend.contains, self.unions
        if not unions or not contains(unions[-1], state):
            return None
        lo, hi = 0, len(unions) - 1
        while lo < hi:
            mid = (lo + hi) // 2
            if contains(unions[mid], state):
                hi = mid
            else:
                lo = mid + 1
        return lo


def _strategy_initial_states(backend: Backend, z: Any) -> list[State]:
    game = backend.game
    good = backend.conj(backend.from_formula(game.theta_s), z)
    if game.init_semantics is InitSemantics.ROBOTICS:
        init = backend.conj(backend.from_formula(game.theta_e), good)
        return list(backend.states(init))
    out = []
    for x in backend.initial_inputs():
        s = backend.pick(good, inputs=x)
        if s is None:
            raise SolverError("initial input without a winning initial output: not realizable")
        out.append(s)
    return out


def count_moves(strategy: Strategy) -> int:
    """The moves (edges) of an explicit strategy or counterstrategy."""
    return sum(len(n.successors) for n in strategy.nodes.values())


#: the reply rules of :func:`extract_strategy`
REPLY_RULES = ("canonical", "progress", "time")
#: ``Strategy.meta`` key of each node's ranks: node id -> the rank of its state for every system
#: goal (:data:`_UNRANKED` outside the care set); read by :mod:`mrsynth.controller.minimize`
RANKS = "ranks"
_UNRANKED = 1 << 30


def extract_strategy(backend: Backend, fp: Fixpoint, *, max_nodes: int = 200_000,
                     reply: str = "canonical", monitor: Monitor | None = None,
                     goal_order: str = "round-robin", max_moves: int | None = None) -> Strategy:
    """The system's explicit strategy over the part reachable from the initial states.

    Parameters
    ----------
    backend, fp
        The back end and its winning region with ranks.
    max_nodes
        Stop with :class:`~mrsynth.errors.SolverError` past this many nodes.
    reply
        The reply rule within the preferred class, one of :data:`REPLY_RULES` (see the module
        docstring).
    monitor
        Told the number of nodes before each node is expanded; may stop the extraction
        (:class:`~mrsynth.errors.SynthesisTimeout`).
    goal_order
        One of :data:`GOAL_ORDERS`: ``round-robin`` pursues the goals ``0, 1, 2, ...``; ``any``
        the nearest goal not yet met in the current round.  ``reply="time"`` and
        ``goal_order="any"`` are built by
        :func:`mrsynth.solvers.timed_extract.extract_timed_strategy` (``progress`` replies are
        round-robin only).
    max_moves
        Stop with :class:`~mrsynth.errors.GameTooLargeError` once the machine built has more
        than this many moves (edges, one per node and environment move), counted node by node
        as it is built (the budget of ``controller="auto"``, see
        :func:`mrsynth.solvers.synthesis.synthesize`); the ``time`` and ``any`` extraction is
        counted once built.  ``None``: no limit.
    """
    if reply not in REPLY_RULES:
        raise SolverError(f"unknown reply rule {reply!r}: use one of {', '.join(REPLY_RULES)}")
    if goal_order not in GOAL_ORDERS:
        raise SolverError(f"unknown goal order {goal_order!r}: use one of "
                          f"{', '.join(GOAL_ORDERS)}")
    if goal_order == "any" and reply == "progress":
        raise SolverError("progress replies follow the goals round robin: use --reply time or "
                          "canonical with --goal-order any")
    monitor = monitor or unlimited()
    if not fp.complete:
        raise SolverError("the fixpoint stopped early (unrealizable): it has no strategy")
    if reply == "time" or goal_order == "any":
        timed = extract_timed_strategy(backend, fp, _strategy_initial_states(backend, fp.z),
                                       reply=reply, goal_order=goal_order, max_nodes=max_nodes,
                                       monitor=monitor, ranks_key=RANKS)
        moves = count_moves(timed)
        if max_moves is not None and moves > max_moves:
            raise GameTooLargeError(f"the explicit strategy has {moves} moves ({len(timed)} "
                                    f"states), past the budget of {max_moves} moves")
        return timed
    game = backend.game
    sys_goals, env_goals = game.sys_goals, game.env_goals
    n_goals = len(sys_goals)
    numbering: NodeNumbering[tuple[State, int]] = NodeNumbering("strategy", max_nodes)
    succ: dict[int, list[int]] = {}

    def node(state: State, j: int) -> int:
        return numbering.id((state, j))

    option_lists: dict[tuple[int, int | None, int | None], list[tuple[ast.Formula, int]]] = {}
    not_env_goals = [ast.neg(g) for g in env_goals]  # one object each: back ends cache by it

    def replies_wanted(j: int, k: int | None, i: int | None) -> list[tuple[ast.Formula, int]]:
        """The targets of a state of goal ``j``, rank ``k``, env goal ``i``, most preferred first
        (built once per triple: back ends may cache what they derive from a target)."""
        key = (j, k, i)
        if key not in option_lists:
            ranks = fp.goals[j]
            if k is None:  # an initial state outside the care set: one step into Z
                options = [(InSet(fp.z_care), j)]
            else:
                options = [(ast.conj(sys_goals[j], InSet(fp.z)), (j + 1) % n_goals)]
                if k > 0:
                    options.append((InSet(ranks.y[k - 1]), j))
                options.append((ast.conj(not_env_goals[i], InSet(ranks.x[k][i])), j))
            option_lists[key] = options
        return option_lists[key]

    searches: dict[tuple[int, int | None], _FirstIndex] = {}   # per goal, and per (goal, rank)

    def first_index(j: int, k: int | None, state: State) -> int | None:
        search = searches.get((j, k))
        if search is None:
            ranks = fp.goals[j]
            search = searches[(j, k)] = _FirstIndex(backend, ranks.y if k is None
                                                    else ranks.x[k])
        return search(state)

    def rank_of(j: int, state: State) -> tuple[int | None, int | None]:
        k = first_index(j, None, state)
        return k, (None if k is None else first_index(j, k, state))

    helpers = _progress_order(sys_goals) if reply == "progress" else None
    inertia = _inertia_targets(backend) if reply == "progress" else []
    rank_vectors: dict[int, list[int]] = {}

    initial = tuple(dict.fromkeys(node(s, 0) for s in _strategy_initial_states(backend, fp.z)))
    moves = 0
    for (state, j), me in numbering.unexpanded():
        monitor.check("strategy", nodes=len(numbering.ids))
        if max_moves is not None and moves > max_moves:
            raise GameTooLargeError(f"the explicit strategy passed the budget of {max_moves} "
                                    f"moves after {len(succ)} of {len(numbering.ids)} states")
        k, i = rank_of(j, state)
        if k is None:
            if not backend.contains(fp.z, state):
                raise SolverError(f"strategy reached a state outside the winning region: {state}")
            options = replies_wanted(j, None, None)
        else:
            options = replies_wanted(j, k, i)
        ranks_here: dict[int, tuple[int | None, int | None]] = {j: (k, i)}
        for other in range(n_goals):
            if other not in ranks_here:
                ranks_here[other] = rank_of(other, state)
        rank_vectors[me] = [_UNRANKED if ranks_here[g][0] is None else ranks_here[g][0]
                            for g in range(n_goals)]

        def extras_for(pursued: int, *, with_own: bool) -> list[tuple[tuple, list[ast.Formula]]]:
            """The extras when ``pursued`` is the goal pursued next (with its own classes first
            when the reply meets goal ``j`` and so hands over to it)."""
            groups: dict[str, list] = {"own": [], "free": [], "same": [], "rest": []}
            for other, group in ([(pursued, "own")] if with_own else []) + helpers[pursued]:
                if other not in ranks_here:
                    ranks_here[other] = rank_of(other, state)
                k2, i2 = ranks_here[other]
                if k2 is None:
                    continue
                wanted = [t for t, _ in replies_wanted(other, k2, i2)]
                if group in ("same", "rest"):
                    wanted = wanted[:2 if k2 > 0 else 1]  # strict progress only
                groups[group].append(((other, k2, i2, group), wanted))
            return (groups["own"] + groups["free"] + groups["same"] + inertia
                    + groups["rest"])

        use_extras = helpers is not None and k is not None
        out: list[int] = []
        if not use_extras:  # canonical: the back end answers every move of the state at once
            for x_next, y_next, chosen in backend.answer_moves(state, [t for t, _ in options]):
                if y_next is None:
                    raise SolverError(f"no winning reply in state {state} to input {x_next}")
                out.append(node(x_next + y_next, options[chosen][1]))
            succ[me] = out
            moves += len(out)
            continue
        refined = []
        for target, j_next in options:
            extras = extras_for(j_next, with_own=j_next != j or len(sys_goals) == 1
                                and target is options[0][0])
            refined.append((target, [wanted for _, wanted in extras]))
        for x_next, y_next, chosen in backend.answer_moves_refined(state, refined):
            if y_next is None:
                raise SolverError(f"no winning reply in state {state} to input {x_next}")
            out.append(node(x_next + y_next, options[chosen][1]))
        succ[me] = out
        moves += len(out)
    if max_moves is not None and moves > max_moves:
        raise GameTooLargeError(f"the explicit strategy has {moves} moves ({len(succ)} states), "
                                f"past the budget of {max_moves} moves")
    nodes = numbering.nodes(succ, memory=lambda key: key[1])
    return Strategy("strategy", backend.bitgame.state_bits, backend.n_inputs, nodes, initial,
                    {RANKS: rank_vectors})


def extract_counterstrategy(backend: Backend, fp: Fixpoint, efp: EnvFixpoint, *,
                            max_nodes: int = 200_000, monitor: Monitor | None = None,
                            max_moves: int | None = None) -> Strategy:
    """The environment's explicit counterstrategy from a losing initial state.

    ``monitor`` may stop the extraction and ``max_moves`` bounds the moves built (one per node
    and system reply), as in :func:`extract_strategy`.
    """
    monitor = monitor or unlimited()
    game = backend.game
    sys_goals, env_goals = game.sys_goals, game.env_goals
    # the environment goals on a concrete step, compiled once (read on every system reply)
    env_goal_holds = [step_predicate(g, backend.bitgame.state_bits) for g in env_goals]
    n_env = len(env_goals)
    meta: dict[str, Any] = {"dead_end_moves": {}}
    numbering: NodeNumbering[tuple[State, int, int, int]] = NodeNumbering("counterstrategy",
                                                                          max_nodes)
    succ: dict[int, list[int]] = {}

    def locate(state: State) -> tuple[int, int]:
        for m, layer in enumerate(efp.layers):
            for j, yb in enumerate(layer.yb):
                if backend.contains(yb, state):
                    return m, j
        if backend.contains(efp.zb, state):
            return -1, 0  # an initial state outside the care set
        raise SolverError(f"counterstrategy reached a state the system wins: {state}")

    def node(state: State, m: int, j: int, i: int) -> int:
        return numbering.id((state, m, j, i))

    def fresh(state: State) -> int:
        m, j = locate(state)
        return node(state, m, j, 0)

    lose = efp.zb
    if game.init_semantics is InitSemantics.ROBOTICS:
        init = backend.conj(backend.conj(backend.from_formula(game.theta_e),
                                         backend.from_formula(game.theta_s)), lose)
        start = backend.pick(init)
        if start is None:
            raise SolverError("no losing initial state: the specification is realizable")
        initial = (fresh(start),)
    else:
        good = backend.conj(backend.from_formula(game.theta_s), fp.z)
        x0 = backend.uncovered_initial_input(good)
        if x0 is None:
            raise SolverError("every initial input is covered: the specification is realizable")
        meta["initial_inputs"] = list(x0)
        starts = list(backend.states(backend.from_formula(game.theta_s), inputs=x0))
        initial = tuple(fresh(s) for s in starts)
    moves = 0
    for (state, m, j, i), me in numbering.unexpanded():
        monitor.check("counterstrategy", nodes=len(numbering.ids))
        if max_moves is not None and moves > max_moves:
            raise GameTooLargeError(f"the explicit counterstrategy passed the budget of "
                                    f"{max_moves} moves after {len(succ)} of "
                                    f"{len(numbering.ids)} states")
        if m < 0:
            x_next = backend.env_choice(state, InSet(efp.zb_care))
            if x_next is None:
                raise SolverError(f"no winning environment move in state {state}")
            out = [fresh(tuple(x_next) + tuple(y)) for y in backend.sys_replies(state, x_next)]
            if not out:
                meta["dead_end_moves"][me] = list(x_next)
            succ[me] = out
            moves += len(out)
            continue
        layer = efp.layers[m]
        iterates = layer.xb[j][i]
        l = _first_index(backend, iterates, state)
        if l is None:
            raise SolverError(f"counterstrategy state {state} outside its attractor")
        lower = InSet(iterates[l - 1]) if l > 0 else ast.FALSE
        target = ast.conj(ast.disj(ast.neg(sys_goals[j]), InSet(layer.below)),
                          InSet(layer.yb[j]), ast.disj(env_goals[i], lower))
        x_next = backend.env_choice(state, target)
        if x_next is None:
            raise SolverError(f"no winning environment move in state {state}")
        out = []
        for y_next in backend.sys_replies(state, x_next):
            nxt = tuple(x_next) + tuple(y_next)
            if backend.contains(layer.below, nxt):
                out.append(fresh(nxt))
                continue
            met = env_goal_holds[i](state, nxt)
            i_next = (i + 1) % n_env if met else i
            out.append(node(nxt, m, j, i_next))
        if not out:
            meta["dead_end_moves"][me] = list(x_next)
        succ[me] = out
        moves += len(out)
    if max_moves is not None and moves > max_moves:
        raise GameTooLargeError(f"the explicit counterstrategy has {moves} moves ({len(succ)} "
                                f"states), past the budget of {max_moves} moves")
    nodes = numbering.nodes(succ, memory=lambda key: key[3])
    return Strategy("counterstrategy", backend.bitgame.state_bits, backend.n_inputs, nodes,
                    tuple(dict.fromkeys(initial)), meta)


def _inertia_targets(backend: Backend) -> list[tuple[tuple, list[ast.Formula]]]:
    """Per output variable of the source game: "it keeps its value", as a progress extra."""
    out = []
    outputs = {v.name for v in backend.bitgame.source.outputs}
    for layout in backend.bitgame.layouts:
        if layout.variable.name in outputs:
            same = ast.conj(*(ast.Iff(ast.Var(b, True), ast.Var(b, False)) for b in layout.bits))
            out.append((("inertia", layout.variable.name), [same]))
    return out


def _progress_order(goals: tuple[ast.Formula, ...]) -> list[list[tuple[int, str]]]:
    """Per pursued goal ``j``: the other goals to advance, as ``(goal, group)`` in order.

    Visited in the order they will be pursued (``j + 1, j + 2, ...``).  Group ``"free"``: the
    goal's variables are disjoint from those of ``j`` and of the free goals before it (in a robot
    game: the next goal of each other robot), taken with all its classes; ``"same"``: it shares
    variables with ``j`` (the same robot's later goals), strict progress only; ``"rest"``: the
    others, strict progress only, after inertia.
    """
    names = [{name for name, _ in ast.variables(g)} for g in goals]
    n = len(goals)
    order = []
    for j in range(n):
        claimed = set(names[j])
        free, same, rest = [], [], []
        for step in range(1, n):
            other = (j + step) % n
            if names[other] and not (names[other] & claimed):
                claimed |= names[other]
                free.append((other, "free"))
            elif names[other] & names[j]:
                same.append((other, "same"))
            else:
                rest.append((other, "rest"))
        order.append(free + same + rest)
    return order
