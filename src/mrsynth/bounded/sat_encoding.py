"""The explicit-state SAT encoding of "a controller with k memory states wins" (python-sat).

Over a :class:`~mrsynth.bounded.graph.WinningGraph` (states ``s``, moves ``a`` with replies
``r``), for memory states ``m, m' < k``; every name below is an :class:`~pysat.formula.IDPool`
key::

    reach[m, s]              the run-graph node (m, s) is reachable              (BoSy's lambda^B)
    out[m, s, a, r]          in (m, s), move a is answered with reply r
    mem[m, s, a, m']         ... and the memory becomes m'
    init[g, c], imem[g, m]   initial group g starts in its candidate c with memory m
    rank[j, m, s, b]         bit b of the rank of (m, s) for system goal j       (lambda^#)
    wait[j, m, s, i]         the environment goal (m, s) waits for, for goal j

Constraints (``E = reach[m, s] & out[m, s, a, r] & mem[m, s, a, m']``, the edge to
``(m', t)``, ``t`` the state of reply ``r``)::

    initial    /\\_g (\\/_c init[g, c]) & (\\/_m imem[g, m])
               init[g, c] & imem[g, m] -> reach[m, s_gc]
    total      reach[m, s] -> \\/_r out[m, s, a, r]  and  \\/_m' mem[m, s, a, m']
               (at most one of each)
    closure    E -> reach[m', t]
    ranking    for every j with J^s_j false on (s, t), (s, t) inside a dangerous component (below):
               E -> rank_j(m', t) < rank_j(m, s)
                    | (rank_j(m', t) = rank_j(m, s) & wait_j(m', t) = wait_j(m, s)
                       & J^e_i false on (s, t) for every i in wait_j(m, s))
               \\/_i wait[j, m, s, i]

Ranks come in two encodings.  Binary, as wide as any run graph needs (complete), with Tseitin
chains for ``<`` (one way only: it is only ever asserted).  Or the order encoding with ``B``
values (``ord[j, m, s, t]``: the rank is at least ``t``), which CDCL solvers propagate far better
and which is complete once ``B`` reaches the number of values needed; :func:`rank_schedule`
tries 8 values first.  The at-most-one constraints are pysat's :class:`~pysat.card.CardEnc`, the
node bound of :mod:`~mrsynth.bounded.sat_search` its :class:`~pysat.card.ITotalizer`.  Symmetry
of memory names is broken by starting the first initial group in memory 0.

Dangerous components.  For system goal ``j`` let ``H_j`` be the game graph without the transitions
satisfying ``J^s_j``.  A bad cycle of a run graph projects onto a closed walk of ``H_j`` inside
one strongly connected component whose internal transitions satisfy every environment goal; only
the transitions inside such *dangerous* components need the ranking, and ranks only need as many
values as ``k`` times the largest dangerous component has states.  See the package docstring for
why the ranking is sound and complete.

Lazy ranking.  With ``lazy=True`` the ranking of goal ``j`` on an edge is added only once a
candidate machine uses that edge inside a bad component for ``j`` (counterexample-guided: the
candidate's run graph is checked explicitly with :func:`~mrsynth.bounded.machine.bad_components`).
A bad cycle whose edges all carry their ranking is impossible, so every round adds at least one
new edge; the rounds end, and a relaxation that is unsatisfiable proves the full encoding
unsatisfiable.  Ranking every edge up front costs about ``5 w`` clauses per edge and goal
(``w`` the rank width): some 65 million on Example 1 one robot at a time, whose first
controller needed rankings on 120 thousand edges.  The rounds are driven by
:class:`~mrsynth.bounded.sat_search.SatSearch`; this module only builds clauses.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Iterator

from .graph import WinningGraph
from .machine import Machine

if TYPE_CHECKING:
    from pysat.formula import IDPool

log = logging.getLogger(__name__)


def dangerous_components(graph: WinningGraph) -> list[dict[int, int]]:
    """Per system goal ``j``: state -> id of its dangerous component of ``H_j`` (see above)."""
    import networkx as nx

    full = (1 << graph.n_env) - 1
    out = []
    for j in range(graph.n_sys):
        h = nx.DiGraph()
        h.add_nodes_from(range(len(graph.states)))
        for s, moves in enumerate(graph.moves):
            for move in moves:
                for t, sm in zip(move.successors, move.sys_met):
                    if not (sm >> j) & 1:
                        h.add_edge(s, t)
        comp_of: dict[int, int] = {}
        for c, comp in enumerate(nx.strongly_connected_components(h)):
            for s in comp:
                comp_of[s] = c
        met: dict[int, int] = {}
        for s, moves in enumerate(graph.moves):
            for move in moves:
                for t, sm, em in zip(move.successors, move.sys_met, move.env_met):
                    if not (sm >> j) & 1 and comp_of[s] == comp_of[t]:
                        met[comp_of[s]] = met.get(comp_of[s], 0) | em
        out.append({s: c for s, c in comp_of.items() if met.get(c, 0) == full})
    return out


def ranks_needed(dangerous: list[dict[int, int]], k: int) -> list[int]:
    """Per system goal: how many rank values any run graph can need (``k`` times the largest
    dangerous component)."""
    out = []
    for comp in dangerous:
        sizes: dict[int, int] = {}
        for c in comp.values():
            sizes[c] = sizes.get(c, 0) + 1
        out.append(k * max(sizes.values(), default=1))
    return out


def new_pool() -> "IDPool":
    """A fresh variable pool (python-sat's :class:`~pysat.formula.IDPool`)."""
    from pysat.formula import IDPool

    return IDPool()


@dataclass
class MachineEncoding:
    """The clauses of "a controller with ``k`` memory states wins ``graph``" over one pool.

    The methods return clauses; nothing here touches a solver.
    """

    graph: WinningGraph
    k: int
    pool: IDPool = field(default_factory=lambda: new_pool())
    dangerous: list[dict[int, int]] | None = None
    rank_values: int | None = None

    def __post_init__(self) -> None:
        if self.dangerous is None:
            self.dangerous = dangerous_components(self.graph)
        self.needed = ranks_needed(self.dangerous, self.k)
        self.width = [max(1, (n - 1).bit_length()) for n in self.needed]
        self.ordered: set[tuple[int, int, int]] = set()
        self.ranked: set[tuple[int, ...]] = set()     # edges (j, m, s, a, r, m') done
        self.waiting: set[tuple[int, int, int]] = set()  # nodes (j, m, s) with their wait clause

    @property
    def complete(self) -> bool:
        """Whether the ranks can take as many values as any run graph needs (see above): then
        unsatisfiable means that no controller with ``k`` memory states exists."""
        return self.rank_values is None or all(self.rank_values >= n for n in self.needed)

    # ------------------------------------------------------------------ variables
    def v(self, *key) -> int:
        return self.pool.id(key)

    def reach(self, m: int, s: int) -> int:
        return self.v("reach", m, s)

    def out(self, m: int, s: int, a: int, r: int) -> int | None:
        """The reply literal, ``None`` when the move has a single reply (then it is forced)."""
        return None if len(self.graph.moves[s][a].successors) == 1 else self.v("out", m, s, a, r)

    def mem(self, m: int, s: int, a: int, m2: int) -> int | None:
        return None if self.k == 1 else self.v("mem", m, s, a, m2)

    def reach_literals(self) -> list[int]:
        return [self.reach(m, s) for m in range(self.k) for s in range(len(self.graph.states))]

    def _one_of(self, lits: list[int], guard: int | None = None) -> list[list[int]]:
        """At least one of ``lits`` (under ``guard``) and at most one (CardEnc)."""
        from pysat.card import CardEnc, EncType

        clauses = [([-guard] if guard else []) + lits]
        if len(lits) > 1:
            clauses += CardEnc.atmost(lits, bound=1, vpool=self.pool,
                                      encoding=EncType.seqcounter).clauses
        return clauses

    # ------------------------------------------------------------------ clauses
    def base(self) -> list[list[int]]:
        """Initial choice, totality of the transition function and the reachability closure."""
        g, k = self.graph, self.k
        clauses: list[list[int]] = []
        for gi, group in enumerate(g.groups):
            imem = [self.v("imem", gi, m) for m in range(k)]
            clauses += self._one_of(imem)
            if gi == 0:
                clauses.append([imem[0]])          # memory names are interchangeable
            init = [self.v("init", gi, c) for c in range(len(group))]
            clauses += self._one_of(init)
            for c, s in enumerate(group):
                for m in range(k):
                    clauses.append([-init[c], -imem[m], self.reach(m, s)])
        for s, moves in enumerate(g.moves):
            for m in range(k):
                here = self.reach(m, s)
                for a, move in enumerate(moves):
                    outs = [self.out(m, s, a, r) for r in range(len(move.successors))]
                    mems = [self.mem(m, s, a, m2) for m2 in range(k)]
                    if outs[0] is not None:
                        clauses += self._one_of(outs, here)
                    if mems[0] is not None:
                        clauses += self._one_of(mems, here)
                    for r, t in enumerate(move.successors):
                        for m2 in range(k):
                            guard = [-here] + [-l for l in (outs[r], mems[m2]) if l is not None]
                            clauses.append(guard + [self.reach(m2, t)])
        return clauses

    def rankable(self) -> Iterator[tuple[int, int]]:
        """Every ``(j, s)`` whose transitions may need a ranking: ``s`` in a dangerous component."""
        for j, comp in enumerate(self.dangerous):
            for s in comp:
                yield j, s

    def ranking(self, j: int, s: int) -> list[list[int]]:
        """The ranking constraints of goal ``j`` on every edge out of the nodes ``(m, s)``."""
        clauses: list[list[int]] = []
        for m in range(self.k):
            for a, move in enumerate(self.graph.moves[s]):
                for r in range(len(move.successors)):
                    for m2 in range(self.k):
                        clauses += self.edge_ranking(j, m, s, a, r, m2)
        return clauses

    def edge_ranking(self, j: int, m: int, s: int, a: int, r: int, m2: int) -> list[list[int]]:
        """The ranking constraint of goal ``j`` on the edge ``(m, s) -> (m2, t)`` of move ``a``
        and reply ``r`` (nothing when the edge satisfies ``J^s_j`` or leaves ``s``'s dangerous
        component, or when the constraint is there already)."""
        key = (j, m, s, a, r, m2)
        if key in self.ranked:
            return []
        self.ranked.add(key)
        g, comp = self.graph, self.dangerous[j]
        move = g.moves[s][a]
        t = move.successors[r]
        if s not in comp or (move.sys_met[r] >> j) & 1 or comp.get(t) != comp[s]:
            return []
        w, n_env, env_met = self.width[j], g.n_env, move.env_met[r]
        clauses: list[list[int]] = []
        if (j, m, s) not in self.waiting:
            self.waiting.add((j, m, s))
            clauses.append([self.v("wait", j, m, s, i) for i in range(n_env)])
        guard = [-self.reach(m, s)] + [-l for l in (self.out(m, s, a, r), self.mem(m, s, a, m2))
                                       if l is not None]
        if (m2, t) == (m, s):
            # a self-loop never decreases: it must wait for a goal it misses
            return clauses + [guard + [-self.v("wait", j, m, s, i)]
                              for i in range(n_env) if (env_met >> i) & 1]
        lt = self._less(j, (m2, t), (m, s), w, clauses)
        if env_met == (1 << n_env) - 1:
            clauses.append(guard + [lt])
            return clauses
        stay = self.v("stay", j, m, s, m2, t)
        clauses.append(guard + [lt, stay])
        clauses += self._stay(j, (m, s), (m2, t), stay, env_met, w)
        return clauses

    def _rank(self, j: int, node: tuple[int, int], b: int) -> int:
        return self.v("rank", j, node[0], node[1], b)

    def _at_least(self, j: int, node: tuple[int, int], t: int, clauses: list[list[int]]) -> int:
        """Order encoding: the literal ``rank_j(node) >= t`` (``1 <= t < rank_values``)."""
        if (j,) + node not in self.ordered:
            self.ordered.add((j,) + node)
            lits = [self.v("ord", j, node[0], node[1], u) for u in range(1, self.rank_values)]
            clauses += [[-hi, lo] for lo, hi in zip(lits, lits[1:])]
        return self.v("ord", j, node[0], node[1], t)

    def _less(self, j: int, a: tuple[int, int], b: tuple[int, int], w: int,
              clauses: list[list[int]]) -> int:
        """A literal implying ``rank_j(a) < rank_j(b)``; its clauses are appended to ``clauses``.

        Binary ranks (bit 0 least significant): ``c_p`` implies ``a[p..0] < b[p..0]``, that is
        ``(!a_p | b_p) & (!a_p | c_{p-1}) & (b_p | c_{p-1})`` with ``c_{-1} = false``.  Order
        encoding with ``B`` values: ``b >= 1`` and ``a >= t -> b >= t + 1`` and ``a < B - 1``.
        """
        if self.rank_values is not None:
            lt = self.v("lt", j, a, b)
            top = self.rank_values
            if top == 1:
                clauses.append([-lt])
                return lt
            clauses.append([-lt, self._at_least(j, b, 1, clauses)])
            for t in range(1, top - 1):
                clauses.append([-lt, -self._at_least(j, a, t, clauses),
                                self._at_least(j, b, t + 1, clauses)])
            clauses.append([-lt, -self._at_least(j, a, top - 1, clauses)])
            return lt
        chain = [self.v("lt", j, a, b, p) for p in range(w)]
        for p in range(w):
            c, x, y = chain[p], self._rank(j, a, p), self._rank(j, b, p)
            if p == 0:
                clauses += [[-c, -x], [-c, y]]
            else:
                below = chain[p - 1]
                clauses += [[-c, -x, y], [-c, -x, below], [-c, y, below]]
        return chain[-1]

    def _stay(self, j: int, a: tuple[int, int], b: tuple[int, int], stay: int, env_met: int,
              w: int) -> list[list[int]]:
        """``stay -> rank_j(a) = rank_j(b) & wait_j(a) = wait_j(b) & no waited goal is met``."""
        clauses: list[list[int]] = []
        if self.rank_values is None:
            pairs = [(self._rank(j, a, p), self._rank(j, b, p)) for p in range(w)]
        else:
            pairs = [(self._at_least(j, a, t, clauses), self._at_least(j, b, t, clauses))
                     for t in range(1, self.rank_values)]
        for x, y in pairs:
            clauses += [[-stay, -x, y], [-stay, x, -y]]
        for i in range(self.graph.n_env):
            x, y = self.v("wait", j, a[0], a[1], i), self.v("wait", j, b[0], b[1], i)
            clauses += [[-stay, -x, y], [-stay, x, -y]]
            if (env_met >> i) & 1:
                clauses.append([-stay, -x])
        return clauses

    # ------------------------------------------------------------------ models
    def decode(self, model: list[int]) -> Machine:
        """The machine a model describes, on the part of it reachable from its initial choice."""

        def true(lit: int) -> bool:
            return lit <= len(model) and model[lit - 1] > 0

        g, k = self.graph, self.k
        initial = []
        for gi, group in enumerate(g.groups):
            c = next(c for c in range(len(group)) if true(self.v("init", gi, c)))
            m = next(m for m in range(k) if true(self.v("imem", gi, m)))
            initial.append((group[c], m))
        delta: dict[tuple[int, int, int], tuple[int, int]] = {}
        seen = set((m, s) for s, m in initial)
        queue = list(seen)
        while queue:
            m, s = queue.pop()
            for a, move in enumerate(g.moves[s]):
                outs = [self.out(m, s, a, r) for r in range(len(move.successors))]
                r = 0 if outs[0] is None else next(r for r, l in enumerate(outs) if true(l))
                m2 = 0 if k == 1 else next(m2 for m2 in range(k) if true(self.mem(m, s, a, m2)))
                delta[(m, s, a)] = (m2, r)
                if (m2, move.successors[r]) not in seen:
                    seen.add((m2, move.successors[r]))
                    queue.append((m2, move.successors[r]))
        return Machine(k, tuple(initial), delta)


def rank_schedule(needed: list[int]) -> list[int | None]:
    """The rank encodings to try in turn: order-encoded ranks with few values first (they
    propagate far better than binary comparators), then complete binary ranks.

    Order encoding with as many values as needed is complete already.
    """
    need = max(needed, default=1)
    if need <= FEW_RANKS:
        return [need]
    return [FEW_RANKS, None]


#: The number of rank values tried first (order encoding).
FEW_RANKS = 8
