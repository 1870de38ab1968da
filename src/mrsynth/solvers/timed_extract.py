"""Strategies that finish sooner: replies chosen by time, goals taken in any order.

The construction is the standard one of :mod:`mrsynth.solvers.extract` (Piterman, Pnueli, Sa'ar
2006, Sec. 4; Bloem et al. 2012, Sec. 5): in a state of rank ``k`` for the pursued goal ``j`` and
env goal ``i``, the reply is taken from the first non-empty class of

1. the replies meeting ``J^s_j`` into Z,
2. the replies into ``Y_j^{k-1}``,
3. the replies meeting ``!J^e_i`` into ``X_{j,k,i}``.

What differs is which reply of that class is taken and which goal is pursued next.

Reply rule ``time``
    Among the replies of the class, the one that minimises the estimated time until the goal
    pursued *after* the step holds (with the time model of the workspace,
    :mod:`mrsynth.workspace.timing`), then the sum over the other robots of the estimated time
    to their own next goal (so that robots the pursued goal does not need move toward their next
    goal instead of idling), then the fewest outputs changed.  The estimate of goal ``g`` in a
    state: 0 when it holds there; else the least time in which one robot, moved to a region where
    the goal then holds, gets there: a robot at rest from its region, a robot under way counted
    with half its motion as done (it either goes on to the target or comes back).  Goals no single
    robot's move meets are estimated as not reachable soon (a large constant, then by rank).
    Like Jing, Ehlers and Kress-Gazit ("Shortcut through an evil door", IROS 2013) and slugs'
    cost-aware extraction, it optimises only among the replies the construction allows, so the
    strategy stays winning: the classes and the ranks are untouched.

Goal order ``any``
    The memory is the pursued goal ``j`` and the set ``M`` of goals met in the current round
    (every goal that holds on a step is added, on the way or not).  When ``j`` is met, the next
    goal is the unmet one (not in ``M``) with the least estimated time, then the least rank;
    once every goal has held the round is complete and ``M`` starts empty again.  Each pursuit
    ends (the usual rank argument of the construction: it is the strategy for ``j`` from a state
    of Z), and each adds a goal to ``M``, so every round ends and every goal holds infinitely often
    on every play that meets the environment's goals infinitely often.  ``round-robin`` is the
    usual ``j + 1``.  The verifier checks the result as any strategy, on its cycles
    (:mod:`mrsynth.verifier`), not through this memory.

The game's meta tells where the robots are: ``region_variables`` (robot -> its ``in`` and
``heading`` variables) and ``travel_times`` (:class:`mrsynth.workspace.timing.TravelTimes`), as
the motion encodings store them.  A game without them (a slugs file) gets the class's first
reply ordered by rank alone for ``time`` (every estimate is the constant).
"""

from __future__ import annotations

import logging
import math
from typing import Any, Callable, Sequence

from ..controller.strategy import NodeNumbering, Strategy
from ..errors import SolverError
from ..logic import ast
from ..logic.predicate import step_predicate
from .base import Backend, InSet, State
from .fixpoint import Fixpoint
from .progress import Monitor, unlimited

log = logging.getLogger(__name__)

#: the goal orders of :func:`extract_timed_strategy`
GOAL_ORDERS = ("round-robin", "any")
#: ``Strategy.meta`` key of each node's set of goals met in the current round (goal order any)
GOALS_MET = "goals_met"
#: the estimate of a goal no single robot's move meets (before its rank is added)
FAR = 1e6
#: the share of a motion under way counted as still to go
UNDER_WAY = 0.5
_UNRANKED = 1 << 30

Pred = Callable[[State, State], bool]


class _Robot:
    """Where one robot is in a bit state: its ``in`` and ``heading`` regions."""

    def __init__(self, name: str, bitgame, in_var: str, heading_var: str | None, times) -> None:
        self.name = name
        self.times = times
        self.bits = bitgame.state_bits
        lay = {layout.variable.name: layout for layout in bitgame.layouts}
        self.layouts = [lay[in_var]] + ([lay[heading_var]] if heading_var and heading_var
                                        != in_var and heading_var in lay else [])
        self.labels = self.layouts[0].variable.domain.labels
        self.lo = self.layouts[0].variable.domain.lo
        index = {b: k for k, b in enumerate(self.bits)}
        self.positions = [tuple(index[b] for b in layout.bits) for layout in self.layouts]
        self.mine = frozenset(p for ps in self.positions for p in ps)
        # the bits of each region value, per layout
        self.patterns = []
        for layout in self.layouts:
            dom = layout.variable.domain
            rows = {}
            for v in range(dom.lo, dom.hi + 1):
                enc = layout.encode(v)
                rows[v] = tuple(int(enc[b]) for b in layout.bits)
            self.patterns.append(rows)
        self.decoders = [{pattern: v for v, pattern in rows.items()} for rows in self.patterns]

    def value(self, state: State, which: int) -> int | None:
        return self.decoders[which].get(tuple(state[p] for p in self.positions[which]))

    def region(self, value: int | None) -> str | None:
        if value is None or not 0 <= value - self.lo < len(self.labels):
            return None
        return self.labels[value - self.lo]

    def moved(self, state: State, value: int) -> State:
        """``state`` with this robot at rest in region ``value``."""
        out = list(state)
        for positions, rows in zip(self.positions, self.patterns):
            for p, b in zip(positions, rows[value]):
                out[p] = b
        return tuple(out)

    def time_to(self, state: State, value: int) -> float:
        """The estimated time until the robot rests in region ``value``."""
        here = self.region(self.value(state, 0))
        there = self.region(value)
        if here is None or there is None:
            return math.inf
        if len(self.layouts) == 1:
            return self.times.time(self.name, here, there)
        heading = self.region(self.value(state, 1))
        if heading is None or heading == here:
            return self.times.time(self.name, here, there)
        half = UNDER_WAY * self.times.time(self.name, here, heading)
        return half + min(self.times.time(self.name, heading, there),
                          self.times.time(self.name, here, there))


def _robots(backend: Backend) -> list[_Robot]:
    meta = backend.bitgame.source.meta
    times = meta.get("travel_times")
    regions = meta.get("region_variables") or {}
    if times is None:
        return []
    out = []
    names = {layout.variable.name for layout in backend.bitgame.layouts}
    for name, tested in regions.items():
        in_var = tested.get("in")
        if in_var not in names or name not in times.speeds:
            continue
        out.append(_Robot(name, backend.bitgame, in_var, tested.get("heading"), times))
    return out


def extract_timed_strategy(backend: Backend, fp: Fixpoint, initial_states: Sequence[State], *,
                           reply: str = "time", goal_order: str = "any",
                           max_nodes: int = 200_000, monitor: Monitor | None = None,
                           ranks_key: str = "ranks") -> Strategy:
    """The system's explicit strategy with replies by time and the goals in ``goal_order``.

    Parameters
    ----------
    backend, fp
        The back end and its complete winning region with ranks.
    initial_states
        The strategy's initial states (in Z).
    reply
        ``"time"`` (see the module docstring) or ``"canonical"`` (the class's first reply as the
        back end enumerates them, with ``goal_order="any"``).
    goal_order
        One of :data:`GOAL_ORDERS`.
    max_nodes, monitor
        As for :func:`mrsynth.solvers.extract.extract_strategy`.
    ranks_key
        The ``Strategy.meta`` key of the nodes' rank vectors.
    """
    if goal_order not in GOAL_ORDERS:
        raise SolverError(f"unknown goal order {goal_order!r}: use one of "
                          f"{', '.join(GOAL_ORDERS)}")
    monitor = monitor or unlimited()
    game = backend.game
    bits = backend.bitgame.state_bits
    sys_goals = [step_predicate(g, bits) for g in game.sys_goals]
    env_goals = [step_predicate(g, bits) for g in game.env_goals]
    n = len(sys_goals)
    everything = (1 << n) - 1
    robots = _robots(backend)
    timed = reply == "time"
    any_order = goal_order == "any"
    support = [frozenset(r.name for r in robots
                         if r.mine & _positions_of(g, bits)) for g in game.sys_goals]

    rank_memo: dict[tuple[int, State], tuple[int | None, int | None]] = {}

    def rank_of(j: int, state: State) -> tuple[int | None, int | None]:
        key = (j, state)
        if key not in rank_memo:
            ranks = fp.goals[j]
            k = next((k for k, y in enumerate(ranks.y) if backend.contains(y, state)), None)
            i = None if k is None else next(
                (i for i, x in enumerate(ranks.x[k]) if backend.contains(x, state)), None)
            rank_memo[key] = (k, i)
        return rank_memo[key]

    where_memo: dict[tuple[int, int, State], tuple[int, ...]] = {}
    estimate_memo: dict[tuple[int, State], float] = {}

    def estimate(g: int, state: State) -> float:
        """The estimated time until goal ``g`` holds from ``state``."""
        key = (g, state)
        if key in estimate_memo:
            return estimate_memo[key]
        if sys_goals[g](state, state):
            best = 0.0
        else:
            best = math.inf
            for r, robot in enumerate(robots):
                if robot.name not in support[g]:
                    continue
                masked = tuple(-1 if p in robot.mine else b for p, b in enumerate(state))
                wkey = (g, r, masked)
                if wkey not in where_memo:
                    values = robot.decoders[0].values()
                    where_memo[wkey] = tuple(v for v in values
                                             if sys_goals[g](*(robot.moved(state, v),) * 2))
                for v in where_memo[wkey]:
                    best = min(best, robot.time_to(state, v))
            if best == math.inf:
                k, _ = rank_of(g, state)
                best = FAR * (1 + (k if k is not None else _UNRANKED))
        estimate_memo[key] = best
        return best

    def next_goal(state: State, met: int) -> int:
        """The unmet goal to pursue from ``state``: nearest in time, then lowest rank."""
        unmet = [g for g in range(n) if not met >> g & 1]

        def key(g: int) -> tuple:
            k, _ = rank_of(g, state)
            return (estimate(g, state) if timed else 0.0,
                    _UNRANKED if k is None else k, g)
        return min(unmet, key=key)

    def advance(state: State, nxt: State, j: int, met: int, j_met: bool) -> tuple[int, int]:
        """The memory after the step ``state -> nxt`` from memory ``(j, met)``."""
        if not any_order:
            return ((j + 1) % n if j_met else j), 0
        met |= sum(1 << g for g in range(n) if g == j and j_met or sys_goals[g](state, nxt))
        if not met >> j & 1:
            return j, met
        if met == everything:
            met = 0
        return next_goal(nxt, met), met

    def helpers_score(nxt: State, j: int, met: int) -> float:
        """The other robots' estimated time to their own next goal."""
        if not timed:
            return 0.0
        total = 0.0
        for robot in robots:
            if robot.name in support[j]:
                continue
            if any_order:
                mine = [g for g in range(n) if not met >> g & 1 and robot.name in support[g]]
            else:
                mine = next(([g] for step in range(1, n) for g in [(j + step) % n]
                             if robot.name in support[g]), [])
            if mine:
                total += min(estimate(g, nxt) for g in mine)
        return total

    numbering: NodeNumbering[tuple[State, int, int]] = NodeNumbering("strategy", max_nodes)
    succ: dict[int, list[int]] = {}
    rank_vectors: dict[int, list[int]] = {}
    met_sets: dict[int, list[int]] = {}

    class_memo: dict[tuple, tuple[list, list]] = {}
    not_env = [ast.neg(g) for g in game.env_goals]

    def class_lists(j: int, k: int | None, i: int | None) -> tuple[list, list]:
        """The classes of a state of goal ``j``, rank ``k``, env goal ``i``: as (predicate on
        the step or None, set the next state is in, whether it meets ``j``), and as formulas
        for the back end (built once per triple: back ends cache by the target)."""
        key = (j, k, i)
        if key not in class_memo:
            ranks = fp.goals[j]
            if k is None:  # an initial state outside the care set: one step into Z
                classes: list[tuple[Pred | None, Any, bool]] = [(None, fp.z_care, False)]
                formulas = [InSet(fp.z_care)]
            else:
                classes = [(sys_goals[j], fp.z, True)]
                formulas = [ast.conj(game.sys_goals[j], InSet(fp.z))]
                if k > 0:
                    classes.append((None, ranks.y[k - 1], False))
                    formulas.append(InSet(ranks.y[k - 1]))
                classes.append((_negated(env_goals[i]), ranks.x[k][i], False))
                formulas.append(ast.conj(not_env[i], InSet(ranks.x[k][i])))
            class_memo[key] = (classes, formulas)
        return class_memo[key]

    member_memo: dict[tuple[int, State], bool] = {}

    def member(target: Any, state: State) -> bool:
        key = (id(target), state)
        if key not in member_memo:
            member_memo[key] = backend.contains(target, state)
        return member_memo[key]

    def moves(state: State, classes: list, formulas: list):
        """Per environment move: ``(x', the next states of the first class that has a reply,
        whether that class meets the pursued goal)``; for ``canonical`` only the back end's
        reply (:meth:`~mrsynth.solvers.base.Backend.answer_moves`), for ``time`` every reply of
        the class, found by enumerating the replies once and testing the classes in order."""
        if not timed:
            for x_next, first, c in backend.answer_moves(state, formulas):
                if first is None:
                    raise SolverError(f"no winning reply in state {state} to input "
                                      f"{tuple(x_next)}")
                yield x_next, [tuple(x_next) + tuple(first)], classes[c][2]
            return
        for x_next in backend.env_moves(state):
            replies = [tuple(x_next) + tuple(y) for y in backend.sys_replies(state, x_next)]
            for pred, target, meets in classes:
                allowed = [nxt for nxt in replies
                           if (pred is None or pred(state, nxt)) and member(target, nxt)]
                if allowed:
                    yield x_next, allowed, meets
                    break
            else:
                raise SolverError(f"no winning reply in state {state} to input {tuple(x_next)}")

    def first_memory(state: State) -> tuple[int, int]:
        return (next_goal(state, 0) if any_order else 0), 0

    initial = tuple(dict.fromkeys(numbering.id((s, *first_memory(s))) for s in initial_states))
    for (state, j, met), me in numbering.unexpanded():
        monitor.check("strategy", nodes=len(numbering.ids))
        if not backend.contains(fp.z, state):
            raise SolverError(f"strategy reached a state outside the winning region: {state}")
        k, i = rank_of(j, state)
        classes, formulas = class_lists(j, k, i)
        rank_vectors[me] = [_UNRANKED if rank_of(g, state)[0] is None else rank_of(g, state)[0]
                            for g in range(n)]
        if any_order:
            met_sets[me] = [g for g in range(n) if met >> g & 1]
        out: list[int] = []
        for x_next, allowed, meets in moves(state, classes, formulas):
            best, best_key, best_memory = None, None, None
            for nxt in allowed:
                j2, met2 = advance(state, nxt, j, met, meets)
                if not timed:
                    best, best_memory = nxt, (j2, met2)
                    break
                changed = sum(a != b for a, b in zip(state[backend.n_inputs:],
                                                     nxt[backend.n_inputs:]))
                key = (round(estimate(j2, nxt), 9), round(helpers_score(nxt, j2, met2), 9),
                       changed)
                if best_key is None or key < best_key:
                    best, best_key, best_memory = nxt, key, (j2, met2)
            out.append(numbering.id((best, *best_memory)))
        succ[me] = out
    nodes = numbering.nodes(succ, memory=lambda key: key[1])
    meta: dict[str, Any] = {ranks_key: rank_vectors}
    if any_order:
        meta[GOALS_MET] = met_sets
    log.debug("timed strategy (%s replies, goals %s): %d nodes", reply, goal_order, len(nodes))
    return Strategy("strategy", bits, backend.n_inputs, nodes, initial, meta)


def _negated(pred: Pred) -> Pred:
    return lambda state, nxt: not pred(state, nxt)


def _positions_of(formula, bits: Sequence[str]) -> frozenset[int]:
    """The positions in the state of the bits ``formula`` reads (now or next)."""
    index = {b: k for k, b in enumerate(bits)}
    return frozenset(index[name] for name, _ in ast.variables(formula) if name in index)
