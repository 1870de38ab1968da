"""Finite-memory controllers (Mealy machines) over a :class:`~mrsynth.bounded.graph.WinningGraph`.

A controller with ``k`` memory states is

* an initial choice: for every initial group, a state of the group and a memory state;
* a transition function ``delta(m, s, x') = (m', y')``: in memory ``m`` and game state ``s``,
  after the environment's move ``x'``, the system answers ``y'`` and moves to memory ``m'``
  (the Mealy reading of slugs' turn order).

Its *run graph* (the product with the game) has the nodes ``(m, s)`` reachable from the initial
choices and one edge per environment move.  It wins when (SEMANTICS.md section 1; goals read on
transitions) no cycle of the run graph visits every environment goal while missing a system goal;
safety holds by construction, since ``delta`` only picks replies the graph lists.
:func:`bad_component` decides this by strongly connected components: for each system goal ``j``,
the run graph without the edges satisfying ``J^s_j`` must have no strongly connected component
whose internal edges, together, satisfy every environment goal (the edges of a strongly connected
component lie on one closed walk).
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field
from typing import Iterable, Iterator, Mapping

from ..controller.strategy import Strategy, StrategyNode
from ..game.bits import BitGame
from .graph import WinningGraph


Node = tuple[int, int]
"""A run-graph node ``(memory, state index)``."""

Edge = tuple[Node, Node, int, int]
"""A run-graph edge ``(source, target, sys goal mask, env goal mask)``."""


@dataclass(frozen=True)
class Machine:
    """A controller with ``memory_states`` memory states over a winning graph.

    Attributes
    ----------
    memory_states
        ``k``: the memory states are ``0 .. k-1``.
    initial
        Per initial group: ``(state index, memory)``.
    delta
        ``(memory, state index, move index) -> (memory', reply index)``; defined (at least) on
        the reachable part.
    """

    memory_states: int
    initial: tuple[Node, ...]
    delta: Mapping[tuple[int, int, int], tuple[int, int]] = field(default_factory=dict)

    def initial_nodes(self) -> list[Node]:
        return list(dict.fromkeys((m, s) for s, m in self.initial))


def run_graph(graph: WinningGraph, machine: Machine) -> tuple[list[Node], list[Edge]]:
    """The reachable nodes (in breadth-first order) and the edges of the machine's run graph."""
    order: list[Node] = []
    seen: set[Node] = set()
    queue: deque[Node] = deque()
    for n in machine.initial_nodes():
        if n not in seen:
            seen.add(n)
            order.append(n)
            queue.append(n)
    edges: list[Edge] = []
    while queue:
        m, s = queue.popleft()
        for a, move in enumerate(graph.moves[s]):
            m2, r = machine.delta[(m, s, a)]
            t = (m2, move.successors[r])
            edges.append(((m, s), t, move.sys_met[r], move.env_met[r]))
            if t not in seen:
                seen.add(t)
                order.append(t)
                queue.append(t)
    return order, edges


def bad_components(graph: WinningGraph, edges: Iterable[Edge]
                   ) -> Iterator[tuple[int, set[Node]]]:
    """Every system goal ``j`` with a strongly connected set of nodes on which a cycle visits
    every environment goal and misses ``J^s_j``.

    ``edges`` may be those of a partial run graph: a bad component found there stays bad in every
    extension (edges are only ever added), which is what the exhaustive search prunes with.
    """
    import networkx as nx

    edges = list(edges)
    full = (1 << graph.n_env) - 1
    for j in range(graph.n_sys):
        g = nx.DiGraph()
        labels: dict[tuple[Node, Node], int] = {}
        for u, v, sys_met, env_met in edges:
            if not (sys_met >> j) & 1:
                g.add_edge(u, v)
                labels[(u, v)] = labels.get((u, v), 0) | env_met
        for comp in nx.strongly_connected_components(g):
            met = 0
            for u in comp:
                for v in g.successors(u):
                    if v in comp:
                        met |= labels[(u, v)]
            if met == full and (len(comp) > 1 or g.has_edge(next(iter(comp)),
                                                           next(iter(comp)))):
                yield j, set(comp)


def bad_component(graph: WinningGraph, edges: Iterable[Edge]) -> tuple[int, set[Node]] | None:
    """The first of :func:`bad_components`, ``None`` when the run graph wins."""
    return next(bad_components(graph, edges), None)


def to_strategy(bitgame: BitGame, graph: WinningGraph, machine: Machine, *,
                meta: dict | None = None) -> Strategy:
    """The explicit :class:`~mrsynth.controller.strategy.Strategy` of the machine's run graph.

    Nodes are the reachable ``(state, memory)`` pairs; a node's ``goal`` is its memory state.
    ``meta['memory_states']`` is ``k``.
    """
    order, edges = run_graph(graph, machine)
    ids = {n: k for k, n in enumerate(order)}
    succ: dict[int, list[int]] = {k: [] for k in range(len(order))}
    for u, v, _, _ in edges:
        succ[ids[u]].append(ids[v])
    nodes = {
        ids[(m, s)]: StrategyNode(ids[(m, s)], graph.states[s], m,
                                  tuple(dict.fromkeys(succ[ids[(m, s)]])))
        for m, s in order
    }
    initial = tuple(dict.fromkeys(ids[n] for n in machine.initial_nodes()))
    info = {"memory_states": machine.memory_states}
    info.update(meta or {})
    return Strategy("strategy", bitgame.state_bits, len(bitgame.input_bits), nodes, initial, info)


def fixpoint_machine_size(strategy: Strategy) -> int:
    """The memory states of a fixpoint strategy: the number of distinct goal counters it uses."""
    return len({node.goal for node in strategy.nodes.values()})
