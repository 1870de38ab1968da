"""Smaller explicit controllers: minimising a strategy's Mealy machine.

A :class:`~mrsynth.controller.strategy.Strategy` node is a full state of the game (inputs and outputs) with a
memory value; its successors give, for every environment move, the state the system answers
with.  Two steps make the machine smaller without changing what the verifier
(:func:`mrsynth.verifier.verify`) accepts:

1. **Partition refinement** (Hopcroft's algorithm, O(m log n) for m edges and n nodes): nodes
   are first split by their state, then by the classes of their successors, until no class
   splits (the classes Moore's rounds find, :func:`refine`).  Nodes of one class have the same
   future play by play (a bisimulation), so the quotient has exactly the plays of the original,
   read through the classes: the same edges between states, the same cycles up to renaming.
2. **Removing nodes by choosing other replies** (the don't-cares of a strategy): a node's
   successor for an environment move may be any node with those inputs whose state ``rho_s``
   allows after the node's state, not only the one extraction chose.  Nodes are taken in turn,
   the last found first; every edge into a node ``a`` is sent to another node ``b`` with ``a``'s
   inputs (nodes of ``a``'s own state first: then the two are merged) when ``rho_s`` holds on the
   new edge and the machine still meets the liveness check of the verifier: no cycle that
   avoids a system goal meets every environment goal.  Only cycles through the new edge are new,
   so only the strongly connected component of its source, in the graph of each goal's avoiding
   edges, is examined (the other components are parts of components of the machine before).
   When every edge into ``a`` found a new target, ``a`` (and what only it reached) is removed;
   otherwise its edges are put back.  Initial coverage and the one-successor-per-move rule hold
   throughout (every node keeps its state and its moves), ``rho_e`` holds on a new edge as on the
   old one (same source, same inputs), and ``rho_s`` is checked.  The merged machine's plays are
   new plays, not those of the original; the liveness check is what makes them winning.  By
   default (``keep-progress``) an edge only goes to a node whose rank is, for every goal, at most
   as high as the old target's (the ranks are those of the node's state, and come with the
   extracted strategy): the rewired controller is at every step as far along toward each goal as
   the one extracted, so it is as quick to meet them; ``smallest`` drops that restriction.  The
   memory (the goal pursued next) is not part of the restriction: it is the extraction's
   bookkeeping, not progress, and nodes of one state with different memories are the
   duplicates minimisation exists to remove (Example 1 interleaved with progress replies: 2,779
   nodes extracted, 368 minimised with the memory kept equal, 128 without).

Goals and ``rho_s`` are read on edges with :func:`mrsynth.logic.predicate.step_predicate` (the
reference semantics, compiled once per formula); every edge is counted in the liveness check, so it
is conservative (the verifier leaves out edges violating rho_e).  The graphs are bit sets (one
integer per node), and whether a new edge ``u -> b`` closes a cycle is searched from ``b`` and
from ``u`` at once, so that the search stops when either side runs out; the strongly connected
component is computed only when it does close one, and then from the nodes ``u`` reaches: when
the edges among them miss an environment goal, so do the component's, and the edge passes without
more search; else the component is those of them that reach ``u``, searched among them only.
Goals are searched in the order of their last refusal (a refused edge is mostly refused by the
goal that refused the one before); the answer does not depend on the order.  The second step is bounded by
``merge_budget`` work units, counted, not timed (the result depends on the strategy only): its
set-up costs one unit per goal read on an edge and one per 64-bit word of each bit set an edge is
entered into; each node a search expands, one per word of the bit sets.  It is skipped when the
set-up alone would exceed the budget, and stops when the budget is spent (``stats`` of
:func:`minimize` say which).  Only
the part reachable from the initial nodes is kept; the initial nodes stay.  Counterstrategies are
returned as they are.

References
----------
E. F. Moore. Gedanken-experiments on sequential machines. Automata Studies, 1956.
J. E. Hopcroft. An n log n algorithm for minimizing states in a finite automaton. 1971.
S. Derisavi, H. Hermanns, W. H. Sanders. Optimal state-space lumping in Markov chains.
Information Processing Letters 87(6), 2003.
"""

from __future__ import annotations

import logging
from collections import deque
from typing import Any

from ..errors import MrsynthError
from ..game.bits import BitGame
from ..logic.predicate import step_predicate
from .strategy import Strategy, StrategyNode

log = logging.getLogger(__name__)

#: what minimisation may give up: ``keep-progress`` (default) rewires an edge only to a node
#: with ranks at most as high for every goal; ``smallest`` to any node the checks allow
MODES = ("keep-progress", "smallest")

#: ``Strategy.meta`` key of the nodes' ranks (as :data:`mrsynth.solvers.extract.RANKS`)
RANKS = "ranks"
#: work units the second step may spend (:func:`construction_cost`, and one per 64-bit word of
#: a bit set its searches operate on): run to the end, Example 1 interleaved (1,924 nodes after
#: refinement) needs 1.7e8; a patrol of 2 robots on 4x4 with alarms (3,488 nodes) more than this
#: budget, and the arbiter of 8 clients (18,432 nodes) 1e10 for the set-up alone, so that it is
#: skipped there
DEFAULT_MERGE_BUDGET = 300_000_000


def reachable(strategy: Strategy) -> list[int]:
    """The node ids reachable from the initial nodes, in breadth-first order."""
    seen = dict.fromkeys(n for n in strategy.initial if n in strategy.nodes)
    queue = deque(seen)
    while queue:
        for t in strategy.nodes[queue.popleft()].successors:
            if t not in seen and t in strategy.nodes:
                seen[t] = None
                queue.append(t)
    return list(seen)


def refine(states: dict[int, tuple[int, ...]], succ: dict[int, list[int]]) -> dict[int, int]:
    """The coarsest partition of the nodes into classes of equal state and equal successor
    classes; node -> class number, numbered by first node.

    Hopcroft's partition refinement, counting edges as the lumping of Markov chains does
    (Derisavi, Hermanns and Sanders 2003): a class splits by how many successors its nodes have
    in a splitter class, and when a class splits, its parts but the largest become splitters
    (all of them when the class was waiting itself), so that each edge is looked at O(log n)
    times: O(m log n) for m edges, where Moore's rounds (:func:`refine_moore`) cost O(m n).  A
    strategy's node has one successor per environment move, and those have distinct states,
    so at most one in a class: counting is then the same as Moore's sets, and the classes are
    his (for a graph with two successors of one state, possibly finer, never coarser).
    """
    order = list(states)
    pred: dict[int, list[int]] = {n: [] for n in order}
    for n in order:
        for t in dict.fromkeys(succ[n]):
            if t in pred:
                pred[t].append(n)
    members: list[set[int]] = []
    block: dict[int, int] = {}
    by_state: dict[tuple[int, ...], int] = {}
    for n in order:
        b = by_state.get(states[n])
        if b is None:
            b = by_state[states[n]] = len(members)
            members.append(set())
        members[b].add(n)
        block[n] = b
    waiting = list(range(len(members)))
    queued = [True] * len(members)
    while waiting:
        splitter = waiting.pop()
        queued[splitter] = False
        # per class, how many successors each of its nodes has in the splitter: a class splits
        # by this count (0 for the nodes not met), the same count for all nodes once stable
        counts: dict[int, dict[int, int]] = {}
        for t in members[splitter]:
            for p in pred[t]:
                seen = counts.setdefault(block[p], {})
                seen[p] = seen.get(p, 0) + 1
        for x, seen in counts.items():
            groups: dict[int, set[int]] = {}
            for p, k in seen.items():
                groups.setdefault(k, set()).add(p)
            if len(seen) == len(members[x]) and len(groups) == 1:
                continue  # every node of x meets the splitter alike
            parts = list(groups.values())
            if len(seen) < len(members[x]):
                rest = members[x]
                for part in parts:
                    rest -= part
                parts.append(rest)
            # x keeps its largest part; the others are new classes, and new splitters: if x is
            # waiting, it and they split as x would have; if not, x was a splitter (or split
            # nothing) and its counts are known, so the largest part's follow from the others'
            parts.sort(key=len, reverse=True)
            members[x] = parts[0]
            for part in parts[1:]:
                b = len(members)
                members.append(part)
                for n in part:
                    block[n] = b
                queued.append(True)
                waiting.append(b)
    return _number({n: block[n] for n in order})


def refine_moore(states: dict[int, tuple[int, ...]], succ: dict[int, list[int]]
                 ) -> dict[int, int]:
    """:func:`refine` by Moore's algorithm (signatures recomputed until no class splits; up to
    n rounds of O(m)): the reference the tests compare :func:`refine` with."""
    block: dict[int, int] = _number(states)
    while True:
        signature = {n: (block[n], tuple(sorted({block[t] for t in succ[n]}))) for n in states}
        new = _number(signature)
        if len(set(new.values())) == len(set(block.values())):
            return new
        block = new


def _number(keys: dict[int, Any]) -> dict[int, int]:
    ids: dict[Any, int] = {}
    return {n: ids.setdefault(k, len(ids)) for n, k in keys.items()}


class _EdgeGoals:
    """The system and environment goals on an edge, by the states at its ends (memoised)."""

    def __init__(self, bitgame: BitGame) -> None:
        names = bitgame.state_bits
        self.sys_goals = [step_predicate(g, names) for g in bitgame.game.sys_goals]
        self.env_goals = [step_predicate(g, names) for g in bitgame.game.env_goals]
        self.memo: dict[tuple, tuple[tuple[bool, ...], bool]] = {}

    def __call__(self, source: tuple[int, ...], target: tuple[int, ...]
                 ) -> tuple[tuple[bool, ...], tuple[bool, ...]]:
        key = (source, target)
        out = self.memo.get(key)
        if out is None:
            out = self.memo[key] = (tuple(g(source, target) for g in self.sys_goals),
                                    tuple(g(source, target) for g in self.env_goals))
        return out


def bit_set_words(nodes: int) -> int:
    """The work units of one operation on a bit set over ``nodes`` nodes: its 64-bit words."""
    return 1 + nodes // 64


def construction_cost(nodes: int, edges: int, n_sys: int, n_env: int) -> int:
    """The work units of setting up the re-targeting step before it tries anything: per edge,
    its goals read (one unit each) and its bit in the graphs of each system goal's avoiding
    edges and of their environment goals (one bit-set operation each)."""
    return edges * (n_sys + n_env + n_sys * (1 + n_env) * bit_set_words(nodes))


class _Rewirer:
    """Removing nodes by sending the edges into them elsewhere, one checked edge at a time.

    The graph is the machine's: ``succ[u]`` maps an environment move (a successor's input part)
    to the successor.  An edge ``u -> a`` may be sent to another node ``b`` with the same inputs
    when ``rho_s`` holds from ``u`` to ``b`` and no cycle through the new edge avoids a system
    goal while meeting every environment goal.  A node left without predecessors (and not
    initial) is removed.
    """

    def __init__(self, bitgame: BitGame, states: dict[int, tuple[int, ...]],
                 succ: dict[int, list[int]], initial: list[int], budget: int,
                 progress: dict[int, tuple] | None = None) -> None:
        self.states = states
        self.progress = progress
        self.n_in = len(bitgame.input_bits)
        self.goals = _EdgeGoals(bitgame)
        self.rho_s = step_predicate(bitgame.game.rho_s, bitgame.state_bits)
        self.names = bitgame.state_bits
        self.safe: dict[tuple, bool] = {}
        self.masks: dict[tuple[int, int], tuple[int, int]] = {}
        self.n_sys = len(bitgame.game.sys_goals)
        self.n_env = len(bitgame.game.env_goals)
        self.goal_order = list(range(self.n_sys))
        self.succ: dict[int, dict[tuple[int, ...], int]] = {
            n: {states[t][: self.n_in]: t for t in ts} for n, ts in succ.items()}
        self.pred: dict[int, set[int]] = {n: set() for n in states}
        for n, moves in self.succ.items():
            for t in moves.values():
                self.pred[t].add(n)
        # the graphs of avoiding edges as bit sets over the nodes' positions (one Python integer
        # per node: reachability is a few big-integer operations per node instead of a set
        # difference per edge): per system goal j, the edges that miss it, out of and into each
        # node, and per environment goal i, those of them that meet i
        self.bit = {n: k for k, n in enumerate(states)}
        self.node_at = list(states)
        size = len(states)
        self.width = bit_set_words(size)
        self.avoid_out = [[0] * size for _ in range(self.n_sys)]
        self.avoid_in = [[0] * size for _ in range(self.n_sys)]
        self.env_out = [[[0] * size for _ in range(self.n_env)] for _ in range(self.n_sys)]
        for n, moves in self.succ.items():
            for t in moves.values():
                self._link(n, t, True)
        self.initial = set(initial)
        self.by_input: dict[tuple[int, ...], list[int]] = {}
        for n in states:
            self.by_input.setdefault(states[n][: self.n_in], []).append(n)
        self.budget = budget - construction_cost(len(states), sum(len(ts) for ts in succ.values()),
                                                 self.n_sys, self.n_env)
        self.tried = self.removed = 0
        self.stopped = self.budget < 0

    def _allowed(self, u: int, b: int) -> bool:
        """``rho_s`` on the step from ``u``'s state to ``b``'s (memoised by the two states)."""
        key = (self.states[u], self.states[b])
        ok = self.safe.get(key)
        if ok is None:
            ok = self.safe[key] = self.rho_s(*key)
        return ok

    def _masks(self, u: int, t: int) -> tuple[int, int]:
        """The system and environment goals met on the edge ``u -> t``, as bit masks."""
        key = (u, t)
        out = self.masks.get(key)
        if out is None:
            js, je = self.goals(self.states[u], self.states[t])
            out = self.masks[key] = (sum(1 << k for k, v in enumerate(js) if v),
                                     sum(1 << k for k, v in enumerate(je) if v))
        return out

    def _layer(self, frontier: int, nbrs: list[int]) -> int:
        """The nodes one edge away from the bit set ``frontier`` along ``nbrs``."""
        self.budget -= frontier.bit_count() * self.width
        reached = 0
        while frontier:
            low = frontier & -frontier
            reached |= nbrs[low.bit_length() - 1]
            frontier ^= low
        return reached

    def _reach(self, start: int, j: int, *, forward: bool, within: int = -1) -> int | None:
        """The positions (a bit set) of the nodes reachable from (``forward``) or reaching
        ``start`` along edges that miss goal ``j``, through the nodes of ``within`` only (a bit
        set; all nodes by default); None when the budget is spent."""
        nbrs = (self.avoid_out if forward else self.avoid_in)[j]
        seen = frontier = 1 << self.bit[start]
        while frontier:
            frontier = self._layer(frontier, nbrs) & within & ~seen
            if self.budget < 0:
                return None
            seen |= frontier
        return seen

    def _meets_every_env_goal(self, nodes: int, j: int) -> bool:
        """Whether the edges that miss goal ``j`` between the nodes of the bit set ``nodes``
        meet every environment goal (one unit per node looked at)."""
        unmet = list(self.env_out[j])  # per env goal: its edges out of each node
        rest = nodes
        while rest and unmet:
            low = rest & -rest
            k = low.bit_length() - 1
            unmet = [out for out in unmet if not out[k] & nodes]
            rest ^= low
            self.budget -= 1
        return not unmet

    def _path(self, source: int, target: int, j: int) -> bool | None:
        """Whether ``target`` is reachable from ``source`` along edges that miss goal ``j``
        (None when the budget is spent): searched from both ends a layer at a time, so that it
        stops as soon as either side runs out (most new edges close no cycle) or they meet."""
        ahead = ahead_front = 1 << self.bit[source]
        back = back_front = 1 << self.bit[target]
        out, into = self.avoid_out[j], self.avoid_in[j]
        while True:
            if ahead & back:
                return True
            if not ahead_front or not back_front:
                return False
            if ahead_front.bit_count() <= back_front.bit_count():
                ahead_front = self._layer(ahead_front, out) & ~ahead
                ahead |= ahead_front
            else:
                back_front = self._layer(back_front, into) & ~back
                back |= back_front
            if self.budget < 0:
                return None

    def _live_through(self, u: int, b: int) -> bool:
        """No cycle through the edge ``u -> b`` avoids a system goal while meeting every
        environment goal (the edge is in the graph)."""
        js_new, _ = self._masks(u, b)
        # the goals in the order of their last refusal, the latest first: a refused edge is
        # mostly refused by the goal that refused the one before, and found so before the
        # searches of the goals it meets (the answer does not depend on the order)
        for j in list(self.goal_order):
            if js_new >> j & 1:
                continue
            closes = self._path(b, u, j)
            if closes is None:
                return False
            if not closes:
                continue  # the new edge closes no cycle that avoids goal j
            # the cycles through the new edge are those of the strongly connected component of
            # u: the nodes u reaches that reach u.  Those u reaches first: when the edges among
            # them miss an environment goal, so do the component's; else the nodes among them
            # that reach u (a search that stays among them) make the component
            forward = self._reach(u, j, forward=True)
            if forward is None:
                return False
            if not self._meets_every_env_goal(forward, j):
                continue
            backward = self._reach(u, j, forward=False, within=forward)
            if backward is None:
                return False
            if self._meets_every_env_goal(backward, j):
                self.goal_order.remove(j)
                self.goal_order.insert(0, j)
                return False
        return True

    def _link(self, u: int, t: int, add: bool) -> None:
        """Add or drop the edge ``u -> t`` in the per-goal graphs of avoiding edges."""
        js, je = self._masks(u, t)
        ku, kt = self.bit[u], self.bit[t]
        to, fro = 1 << kt, 1 << ku
        met = [i for i in range(self.n_env) if je >> i & 1]
        for j in range(self.n_sys):
            if js >> j & 1:
                continue
            outs = self.env_out[j]
            if add:
                self.avoid_out[j][ku] |= to
                self.avoid_in[j][kt] |= fro
                for i in met:
                    outs[i][ku] |= to
            else:
                self.avoid_out[j][ku] &= ~to
                self.avoid_in[j][kt] &= ~fro
                for i in met:
                    outs[i][ku] &= ~to

    def _redirect(self, u: int, a: int, b: int) -> None:
        self.succ[u][self.states[a][: self.n_in]] = b
        self.pred[a].discard(u)
        self.pred[b].add(u)
        self._link(u, a, False)
        self._link(u, b, True)

    def _remove(self, a: int) -> None:
        """Drop ``a`` and, in turn, every node left without predecessors."""
        stack = [a]
        while stack:
            n = stack.pop()
            if n not in self.succ:
                continue
            self.removed += 1
            for t in self.succ.pop(n).values():
                self.pred[t].discard(n)
                self._link(n, t, False)
                if t != n and not self.pred[t] and t not in self.initial and t in self.succ:
                    stack.append(t)
            del self.pred[n]
            self.by_input[self.states[n][: self.n_in]].remove(n)

    def _candidates(self, a: int) -> list[int]:
        """The nodes an edge into ``a`` may go to instead: ``a``'s state first, in id order."""
        same = self.states[a]
        pool = [b for b in self.by_input[same[: self.n_in]] if b != a]
        if self.progress is not None:
            ranks = self.progress[a]
            pool = [b for b in pool if all(x <= y for x, y in zip(self.progress[b], ranks))]
        return [b for b in pool if self.states[b] == same] + \
            [b for b in pool if self.states[b] != same]

    def run(self, order: list[int]) -> None:
        """Try to remove the nodes, the last of ``order`` first."""
        for a in reversed(order):
            if a not in self.succ or a in self.initial:
                continue
            done: list[tuple[int, int]] = []
            candidates = self._candidates(a)
            self.budget -= len(candidates)
            for u in sorted(self.pred[a]):
                if u == a:
                    continue
                for b in candidates:
                    if not self._allowed(u, b):
                        continue
                    self.tried += 1
                    self._redirect(u, a, b)
                    if self._live_through(u, b):
                        done.append((u, b))
                        break
                    self._redirect(u, b, a)
                    if self.budget < 0:
                        break
                else:
                    break
                if self.budget < 0:
                    break
            if self.pred[a] - {a}:
                for u, b in reversed(done):  # a stays: keep its edges as they were
                    self._redirect(u, b, a)
            else:
                self._remove(a)
            if self.budget < 0:
                log.debug("rewiring stopped: budget spent")
                self.stopped = True
                return

    def graph(self) -> tuple[dict[int, tuple[int, ...]], dict[int, list[int]]]:
        """The states and successor lists of the nodes left."""
        kept = [n for n in self.states if n in self.succ]
        return {n: self.states[n] for n in kept}, {n: list(self.succ[n].values()) for n in kept}


def minimize(bitgame: BitGame, strategy: Strategy, *, merge: bool = True,
             merge_budget: int = DEFAULT_MERGE_BUDGET, mode: str = "keep-progress",
             stats: dict[str, Any] | None = None) -> Strategy:
    """A strategy the verifier accepts whenever it accepts ``strategy``, with at most as many
    nodes.

    Parameters
    ----------
    bitgame
        The game of the strategy (its goals are read on the edges by the merging step).
    strategy
        A strategy of the system; a counterstrategy is returned unchanged.
    merge
        Also remove nodes by choosing other replies where ``rho_s`` and the liveness check allow
        (step 2 of the module docstring); otherwise only the partition refinement.
    merge_budget
        Work units step 2 may spend in all (:data:`DEFAULT_MERGE_BUDGET`): setting it up costs
        :func:`construction_cost`, and each node its searches expand one operation on a bit set
        over the nodes (:func:`bit_set_words`).  Step 2 is skipped when setting it up would
        spend the budget alone, and stops when it is spent (the result stays valid either way).
    mode
        One of :data:`MODES`.  ``keep-progress``: when the strategy carries its nodes' ranks
        (``meta['ranks']``, from :func:`mrsynth.solvers.extract.extract_strategy`), step 2 sends
        an edge only to a node whose rank is at most as high for every goal, so that the
        rewired strategy is as far along toward each goal at every step as the one extracted
        (without ranks, as bounded synthesis' controllers, there is no such restriction).
        ``smallest``: to any node the checks allow; the controller is smaller, and its robots
        may take longer to meet their goals.
    stats
        When given, filled with what was done: ``refine`` (the algorithm), ``nodes_refined``
        (after step 1), ``retarget`` (``"done"``, ``"off"``, ``"skipped: budget"`` or
        ``"stopped: budget"``), ``work`` and ``budget`` (units; when skipped, ``setup`` is the
        set-up cost that did not fit), ``removed`` (nodes step 2 removed).

    Raises
    ------
    MrsynthError
        For an unknown ``mode``.

    Returns
    -------
    Strategy
        Nodes numbered ``0..m-1`` in breadth-first order from the initial nodes, each with the
        memory value of one of the nodes it stands for; ``meta`` is copied, with
        ``strategy_states_unminimized`` added.
    """
    if mode not in MODES:
        raise MrsynthError(f"unknown minimisation mode {mode!r}: use one of {', '.join(MODES)}")
    if strategy.kind != "strategy":
        return strategy
    order = reachable(strategy)
    states = {n: tuple(strategy.nodes[n].state) for n in order}
    succ = {n: [t for t in strategy.nodes[n].successors if t in strategy.nodes] for n in order}
    initial = [n for n in dict.fromkeys(strategy.initial) if n in strategy.nodes]
    block = refine(states, succ)
    states, succ, initial, order = _quotient(block, states, succ, initial, order)
    notes: dict[str, Any] = {"refine": "hopcroft", "nodes_refined": len(states),
                             "retarget": "off", "budget": merge_budget, "work": 0, "removed": 0}
    setup = construction_cost(len(states), sum(len(ts) for ts in succ.values()),
                              len(bitgame.game.sys_goals), len(bitgame.game.env_goals))
    if merge and setup > merge_budget:
        notes.update(retarget="skipped: budget", setup=setup)
        log.info("minimize: re-targeting skipped: setting it up costs %d work units, the budget "
                 "is %d", setup, merge_budget)
    elif merge:
        ranks = strategy.meta.get(RANKS) if mode == "keep-progress" else None
        progress = None
        if ranks:
            progress = {n: tuple(ranks[n] if n in ranks else ranks[str(n)]) for n in states}
        rewirer = _Rewirer(bitgame, states, succ, initial, merge_budget, progress)
        rewirer.run(order)
        log.debug("rewiring: %d nodes removed in %d tries; budget left %d", rewirer.removed,
                  rewirer.tried, rewirer.budget)
        notes.update(retarget="stopped: budget" if rewirer.stopped else "done",
                     work=merge_budget - rewirer.budget, removed=rewirer.removed)
        if rewirer.removed:
            states, succ = rewirer.graph()
            order = [n for n in order if n in states]
            block = refine(states, succ)
            states, succ, initial, order = _quotient(block, states, succ, initial, order)
    goal = {n: strategy.nodes[n].goal for n in states}
    # number breadth-first from the initial nodes (drops what the merges left unreachable)
    new: dict[int, int] = {n: k for k, n in enumerate(dict.fromkeys(initial))}
    queue = deque(new)
    while queue:
        for t in succ[queue.popleft()]:
            if t not in new:
                new[t] = len(new)
                queue.append(t)
    nodes = {new[n]: StrategyNode(new[n], states[n], goal[n],
                                  tuple(dict.fromkeys(new[t] for t in succ[n])))
             for n in new}
    if stats is not None:
        stats.update(notes)
    meta = {k: v for k, v in strategy.meta.items() if k != RANKS}  # ids have changed
    meta["strategy_states_unminimized"] = len(strategy)
    return Strategy(strategy.kind, strategy.variables, strategy.n_inputs,
                    dict(sorted(nodes.items())), tuple(new[n] for n in dict.fromkeys(initial)),
                    meta)


def _quotient(block, states, succ, initial, order):
    """The quotient by ``block``: each class stands as its first node in ``order``."""
    rep: dict[int, int] = {}
    for n in order:
        rep.setdefault(block[n], n)
    find = {n: rep[block[n]] for n in order}
    kept = [n for n in order if find[n] == n]
    return ({n: states[n] for n in kept},
            {n: list(dict.fromkeys(find[t] for t in succ[n])) for n in kept},
            list(dict.fromkeys(find[n] for n in initial)), kept)


def minimize_result(bitgame: BitGame, result: Any, **options: Any) -> None:
    """Minimise ``result.strategy`` in place (a :class:`~mrsynth.solvers.SynthesisResult` or the
    like); ``result.stats`` gets ``strategy_states_unminimized``, ``strategy_states_minimized``
    and ``minimize`` (what :func:`minimize` did, its ``stats``)."""
    strategy = getattr(result, "strategy", None)
    if strategy is None or strategy.kind != "strategy":
        return
    notes: dict[str, Any] = {}
    small = minimize(bitgame, strategy, stats=notes, **options)
    result.strategy = small
    result.stats["minimize"] = notes
    result.stats["strategy_states_unminimized"] = len(strategy)
    result.stats["strategy_states_minimized"] = len(small)
