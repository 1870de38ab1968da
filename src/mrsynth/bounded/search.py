"""Exhaustive search for a controller with ``k`` memory states: the reference for tiny games.

Every machine is tried, built lazily along its run graph: the initial choices first, then, for
each node in the order it was reached, its reply and next memory for each environment move.
Two prunings keep it exhaustive:

* a partial run graph with a bad cycle (:func:`~mrsynth.bounded.machine.bad_component`) is
  abandoned, since extensions only add edges and the cycle stays;
* memory names are interchangeable, so a choice may use a memory state already used or the next
  unused one, never a later one (the first initial group starts in memory 0).

With ``minimize_nodes`` the search goes on after the first machine, as branch and bound on the
number of run-graph nodes (partial run graphs only grow).  Nothing here shares code with the
SAT and SMT encodings but the winning graph and the cycle check.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

from ..errors import GameTooLargeError
from .graph import WinningGraph
from .machine import Edge, Machine, Node, bad_component
from .timeout import Timeout

#: The explicit search is for tiny games: it refuses more decisions than this per machine.
MAX_DECISIONS = 600


@dataclass
class ExhaustiveSearch:
    """Depth-first search over the machines with ``k`` memory states.

    Parameters
    ----------
    graph, k
        The winning graph and the number of memory states.
    max_steps
        The most choices to try before giving up (:class:`~mrsynth.errors.GameTooLargeError`).
    """

    graph: WinningGraph
    k: int
    max_steps: int = 200_000
    stats: dict = field(default_factory=lambda: {"search_steps": 0})

    def __post_init__(self) -> None:
        decisions = len(self.graph.groups) + self.k * self.graph.n_moves
        if decisions > MAX_DECISIONS:
            raise GameTooLargeError(
                f"the exhaustive bounded search would make up to {decisions} decisions per "
                f"machine (limit {MAX_DECISIONS}); use the pysat or z3 encoding")

    def run(self, *, minimize_nodes: bool = False, deadline: float | None = None
            ) -> tuple[Machine | None, bool]:
        """The first machine found (or, with ``minimize_nodes``, one with the fewest run-graph
        nodes) and whether the search completed (always true without ``minimize_nodes``).

        Raises
        ------
        Timeout
            When the deadline passes before any machine is found.
        GameTooLargeError
            When ``max_steps`` choices were tried before any machine was found.
        """
        g, k = self.graph, self.k
        points: list[tuple] = [("init", gi) for gi in range(len(g.groups))]
        nodes: dict[Node, None] = {}
        edges: list[Edge] = []
        initial: list[tuple[int, int]] = []
        delta: dict[tuple[int, int, int], tuple[int, int]] = {}
        best: list[Machine | None] = [None]
        best_size = [None]
        used = [0]

        def visit(node: Node) -> bool:
            if node in nodes:
                return False
            nodes[node] = None
            points.extend(("move", node, a) for a in range(len(g.moves[node[1]])))
            return True

        def unvisit(node: Node) -> None:
            del nodes[node]
            del points[len(points) - len(g.moves[node[1]]):]

        def options(point):
            top = min(k, used[0] + 1)
            if point[0] == "init":
                gi = point[1]
                for s in g.groups[gi]:
                    for m in range(1 if gi == 0 else top):
                        yield (m, s), None
            else:
                (m, s), a = point[1], point[2]
                move = g.moves[s][a]
                for r, t in enumerate(move.successors):
                    for m2 in range(top):
                        yield (m2, t), r

        def rec(i: int) -> bool:
            """Search from decision ``i``; True to stop."""
            if i == len(points):
                best[0] = Machine(k, tuple((s, m) for m, s in initial), dict(delta))
                best_size[0] = len(nodes)
                return not minimize_nodes
            point = points[i]
            for target, r in options(point):
                self.stats["search_steps"] += 1
                if self.stats["search_steps"] > self.max_steps:
                    raise GameTooLargeError(f"the exhaustive bounded search tried more than "
                                            f"{self.max_steps} choices; use the pysat encoding")
                if deadline is not None and time.perf_counter() > deadline:
                    raise Timeout
                fresh_label = target[0] == used[0]
                if fresh_label:
                    used[0] += 1
                new = visit(target)
                if point[0] == "init":
                    initial.append(target)
                else:
                    (m, s), a = point[1], point[2]
                    move = g.moves[s][a]
                    delta[(m, s, a)] = (target[0], r)
                    edges.append(((m, s), target, move.sys_met[r], move.env_met[r]))
                prune = best_size[0] is not None and len(nodes) >= best_size[0]
                if not prune and point[0] == "move" and not new:
                    prune = bad_component(g, edges) is not None
                stop = False if prune else rec(i + 1)
                if point[0] == "init":
                    initial.pop()
                else:
                    del delta[(point[1][0], point[1][1], point[2])]
                    edges.pop()
                if new:
                    unvisit(target)
                if fresh_label:
                    used[0] -= 1
                if stop:
                    return True
            return False

        try:
            rec(0)
        except (Timeout, GameTooLargeError):
            if best[0] is None:
                raise
            return best[0], False
        return best[0], True
