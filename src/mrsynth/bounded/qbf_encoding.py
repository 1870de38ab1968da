"""The QBF encoding of "a controller with n states wins": states explicit, inputs symbolic (FFRT).

Faymonville, Finkbeiner, Rabe and Tentrup (TACAS 2017) found that the bounded-synthesis encoding
which keeps the controller's states explicit and its inputs symbolic, as a 2QBF, "clearly
dominates" the SAT and DQBF encodings.  Here it is for the GR(1) game.  The controller has ``n``
explicit states ``t < n``; the outermost existential block holds, per state, everything that
does not depend on the environment's move; the move ``x'`` is universally quantified (never
listed); the reply and the successor, functions of the move, are existential inside it::

    exists  L_t (the game state t stands for: its label), used_t,
            rank_j(t) (ceil(log2 n) bits), wait_j,i(t)                    for t < n
    forall  x'
    exists  y'_t (the reply), S_t,u (t's successor is u), R_j,t, W_j,i,t (u's rank and waits),
            I_u (u is the initial node for x'), Tseitin variables.

    used_t & rho_e(L_t, x')  ->  rho_s(L_t, x', y'_t) & \\/_u S_t,u
    S_t,u  ->  used_u & L_u = (x', y'_t) & R_j,t = rank_j(u) & W_j,t = wait_j(u)
    used_t & rho_e(L_t, x') & !J^s_j(L_t, x', y'_t)  ->
        R_j,t < rank_j(t)  |  (R_j,t = rank_j(t) & W_j,t = wait_j(t)
                               & /\\_i (wait_j,i(t) -> !J^e_i(L_t, x', y'_t)))
    used_t -> \\/_i wait_j,i(t)
    used_{t+1} -> used_t & L_t <= L_{t+1}        (symmetry: the used states first, by label)

and the initial obligation (``FORALL_EXISTS``: ``theta_e(x') -> \\/_u I_u``, ``I_u -> used_u &
L_u.x = x' & theta_s(L_u)``; ``ROBOTICS``: the state's output bits are universal too, and every
state with both initial conditions is some used node's label).  The ranking is the one of the
package docstring (:mod:`mrsynth.bounded`), on the controller's states instead of the
``(memory, state)`` pairs; ``n`` rank values are enough for any ``n``-state controller, so the
encoding is exact: false means no controller with ``n`` states wins.

Why labels.  In FFRT the specification is an automaton whose states are listed beside the
controller's; the GR(1) game's automaton state is the game state, which here is not listed but
*chosen* per controller state (``L_t``, existential, outermost): every Mealy machine becomes one
of these by splitting its states by the game state they are visited in, so a controller with
``n`` states of this kind is a strategy with ``n`` nodes, and the bound is on the nodes, as in
FFRT.  Nothing is enumerated, neither the game's states nor its transitions: the size is
``n`` copies of the game's formulas plus ``n^2`` successor choices (``O(n^2 (b + g w))``
clauses, ``b`` state bits, ``g`` goals, ``w`` the rank width).  The memory of the controller is
the largest number of its states that share a label; the search minimises the states, not the
memory (a controller with fewer memory states may need more states: the ``pysat`` and ``z3``
encodings minimise memory).

The controller is read off the model of the outermost block: labels, ranks and waits fix, for
each state and each move of the environment (enumerated only for the explicit strategy), the
successors that satisfy the constraints, and any of them will do.

References
----------
P. Faymonville, B. Finkbeiner, M. N. Rabe, L. Tentrup. Encodings of bounded synthesis.
TACAS 2017, LNCS 10205, 354-370.
F. Lonsing, U. Egly. DepQBF 6.0: a search-based QBF solver beyond traditional QCDCL. CADE 2017.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass
from typing import Any, Callable, Sequence

from ..controller.strategy import Strategy, StrategyNode
from ..errors import SolverError
from ..game.bits import BitGame
from ..game.game import InitSemantics
from ..logic import ast
from ..solvers.base import Backend
from ..solvers.pysat_backend import Circuit
from .timeout import Timeout

log = logging.getLogger(__name__)

OUTER, MIDDLE, INNER = 0, 1, 2
"""The three blocks of the prefix: exists, forall, exists."""


@dataclass(frozen=True)
class Qbf:
    """A prenex CNF: ``prefix`` is a list of ``("e" | "a", variables)`` blocks, outermost first."""

    prefix: list[tuple[str, list[int]]]
    clauses: list[list[int]]

    @property
    def n_vars(self) -> int:
        return sum(len(vs) for _, vs in self.prefix)


class QbfEncoding:
    """The 2QBF for ``n`` controller states over ``bitgame`` and its decoding.

    Parameters
    ----------
    bitgame
        The game.
    n
        The number of controller states.
    """

    def __init__(self, bitgame: BitGame, n: int) -> None:
        if n < 1:
            raise SolverError(f"a controller has at least one state, not {n}")
        self.bitgame, self.game, self.n = bitgame, bitgame.game, n
        self.names = list(bitgame.state_bits)
        self.inputs, self.outputs = list(bitgame.input_bits), list(bitgame.output_bits)
        self.c = Circuit()
        self.level: dict[int, int] = {}        # variable -> block
        self.width = max(1, (n - 1).bit_length())
        c, game = self.c, self.game
        self.n_sys, self.n_env = len(game.sys_goals), len(game.env_goals)
        var = self._new
        self.label = [{b: var(("L", t, b), OUTER) for b in self.names} for t in range(n)]
        self.used = [var(("used", t), OUTER) for t in range(n)]
        self.rank = [[[var(("rank", j, t, p), OUTER) for p in range(self.width)]
                      for t in range(n)] for j in range(self.n_sys)]
        self.wait = [[[var(("wait", j, t, i), OUTER) for i in range(self.n_env)]
                      for t in range(n)] for j in range(self.n_sys)]
        self.x = {b: var(("x'", b), MIDDLE) for b in self.inputs}
        robotics = game.init_semantics is InitSemantics.ROBOTICS
        self.y0 = {b: var(("y0", b), MIDDLE) for b in self.outputs} if robotics else {}
        self.clauses: list[list[int]] = [[c.true]]
        self.level[c.true] = OUTER
        self._build()

    # ------------------------------------------------------------------ construction
    def _new(self, key, block: int) -> int:
        v = self.c.var(key)
        self.level[v] = block
        return v

    def _compile(self, f: ast.Formula, leaf: Callable[[str, bool], int]) -> int:
        """Circuit literal of the bit-level formula ``f`` with the leaves ``leaf(name, primed)``."""
        return self.c.formula(f, lambda g: leaf(g.name, g.primed)
                              if isinstance(g, ast.Var) else None)

    def _step_leaf(self, t: int, reply: dict[str, int]) -> Callable[[str, bool], int]:
        """Leaves of a formula on the transition from state ``t`` with the move ``x'``."""
        now = self.label[t]

        def leaf(name: str, primed: bool) -> int:
            if not primed:
                return now[name]
            if name in self.x:
                return self.x[name]
            return reply[name]

        return leaf

    def _equal(self, a: int, b: int, guard: Sequence[int]) -> None:
        """Clauses for ``guard -> (a <-> b)``."""
        g = [-l for l in guard]
        self.clauses.append(g + [-a, b])
        self.clauses.append(g + [a, -b])

    def _less(self, a: list[int], b: list[int], *, strict: bool = True) -> int:
        """A literal for ``a < b`` (``a <= b`` unless ``strict``) on bit vectors (least
        significant bit first)."""
        c = self.c
        lt = -c.true if strict else c.true
        for p in range(len(a)):          # from the least significant bit up
            lt = c.OR([c.AND([-a[p], b[p]]),
                       c.AND([c.OR([c.AND([a[p], b[p]]), c.AND([-a[p], -b[p]])]), lt])])
        return lt

    def _build(self) -> None:
        game, c, n = self.game, self.c, self.n
        add = self.clauses.append
        var = self._new
        self.reply = []
        self.succ = []
        for t in range(n):
            if t + 1 < n:
                add([-self.used[t + 1], self.used[t]])
                nxt = [self.label[t + 1][b] for b in self.names]
                add([-self.used[t + 1],
                     self._less([self.label[t][b] for b in self.names], nxt, strict=False)])
            for j in range(self.n_sys):
                add([-self.used[t]] + self.wait[j][t])
            y = {b: var(("y'", t, b), INNER) for b in self.outputs}
            self.reply.append(y)
            leaf = self._step_leaf(t, y)
            guard = c.AND([self.used[t], self._compile(game.rho_e, leaf)])
            add([-guard, self._compile(game.rho_s, leaf)])
            sel = [var(("S", t, u), INNER) for u in range(n)]
            self.succ.append(sel)
            add([-guard] + sel)
            r_next = [[var(("R", j, t, p), INNER) for p in range(self.width)]
                      for j in range(self.n_sys)]
            w_next = [[var(("W", j, t, i), INNER) for i in range(self.n_env)]
                      for j in range(self.n_sys)]
            for u in range(n):
                s = sel[u]
                add([-s, self.used[u]])
                for b in self.inputs:
                    self._equal(self.label[u][b], self.x[b], [s])
                for b in self.outputs:
                    self._equal(self.label[u][b], y[b], [s])
                for j in range(self.n_sys):
                    for p in range(self.width):
                        self._equal(r_next[j][p], self.rank[j][u][p], [s])
                    for i in range(self.n_env):
                        self._equal(w_next[j][i], self.wait[j][u][i], [s])
            env_met = [self._compile(g, leaf) for g in game.env_goals]
            for j, js in enumerate(game.sys_goals):
                met = self._compile(js, leaf)
                progress = self._less(r_next[j], self.rank[j][t])
                same = [c.OR([c.AND([a, b]), c.AND([-a, -b])])
                        for a, b in zip(r_next[j] + w_next[j],
                                        self.rank[j][t] + self.wait[j][t])]
                quiet = [c.OR([-w, -e]) for w, e in zip(self.wait[j][t], env_met)]
                stay = c.AND(same + quiet)
                add([-guard, met, progress, stay])
        self._initial()

    def _initial(self) -> None:
        game, c, n = self.game, self.c, self.n
        add = self.clauses.append
        self.init = [self._new(("I", u), INNER) for u in range(self.n)]
        if game.init_semantics is InitSemantics.ROBOTICS:
            now = {**self.x, **self.y0}
            leaf = lambda name, primed: now[name]
            need = c.AND([self._compile(game.theta_e, leaf), self._compile(game.theta_s, leaf)])
            add([-need] + self.init)
            for u in range(n):
                add([-self.init[u], self.used[u]])
                for b in self.names:
                    self._equal(self.label[u][b], now[b], [self.init[u]])
            return

        def env_leaf(name: str, primed: bool) -> int:
            if primed or name not in self.x:
                raise SolverError(f"theta_e reads {name!r}, which is not an input now")
            return self.x[name]

        need = self._compile(game.theta_e, env_leaf)
        add([-need] + self.init)
        for u in range(n):
            label = self.label[u]
            add([-self.init[u], self.used[u]])
            add([-self.init[u], self._compile(game.theta_s, lambda name, primed: label[name])])
            for b in self.inputs:
                self._equal(label[b], self.x[b], [self.init[u]])

    # ------------------------------------------------------------------ the formula
    def qbf(self) -> Qbf:
        """The prenex CNF, with every gate below the clauses defined (Tseitin) in the innermost
        block its inputs allow."""
        c = self.c
        clauses = list(self.clauses)
        level = self.level
        stack = [abs(l) for cl in self.clauses for l in cl]
        order: list[int] = []                   # gates, children before parents
        state: dict[int, int] = {}
        while stack:
            v = stack.pop()
            if v > 0:
                if v in state or v in level and c.gates.get(v) is None:
                    continue
                gate = c.gates.get(v)
                if gate is None:
                    raise SolverError(f"internal: variable {v} has no block")
                state[v] = 1
                stack.append(-v)
                if gate[0] != "true":
                    stack.extend(abs(k) for k in gate[1] if abs(k) not in state)
            elif state.get(-v) == 1:
                state[-v] = 2
                order.append(-v)
        for g in order:
            if g in level:
                continue
            defs, kids = c.definition(g)
            block = max((level[abs(k)] for k in kids), default=OUTER)
            block = OUTER if block == OUTER else INNER
            level[g] = block
            for cl in defs:
                for lit in cl:
                    level.setdefault(abs(lit), block)
            clauses.extend(defs)
        blocks: dict[int, list[int]] = {OUTER: [], MIDDLE: [], INNER: []}
        for v, b in level.items():
            blocks[b].append(v)
        prefix = [("e", sorted(blocks[OUTER])), ("a", sorted(blocks[MIDDLE])),
                  ("e", sorted(blocks[INNER]))]
        return Qbf([(q, vs) for q, vs in prefix if vs], clauses)

    # ------------------------------------------------------------------ decoding
    def strategy(self, value: Callable[[int], bool], backend: Backend, *,
                 max_nodes: int = 200_000) -> Strategy:
        """The explicit strategy of the controller whose outermost block ``value`` gives.

        The environment's moves are enumerated by ``backend``; for each state and move the first
        used state satisfying the constraints is the successor.
        """
        game, n = self.game, self.n
        used = [t for t in range(n) if value(self.used[t])]
        label = {t: tuple(1 if value(self.label[t][b]) else 0 for b in self.names) for t in used}
        rank = {(j, t): sum(1 << p for p, v in enumerate(self.rank[j][t]) if value(v))
                for j in range(self.n_sys) for t in used}
        wait = {(j, t): tuple(bool(value(v)) for v in self.wait[j][t])
                for j in range(self.n_sys) for t in used}
        n_in = len(self.inputs)
        by_input: dict[tuple[int, ...], list[int]] = {}
        for t in used:
            by_input.setdefault(label[t][:n_in], []).append(t)

        def env_of(s, s2) -> dict:
            env = {(b, False): bool(v) for b, v in zip(self.names, s)}
            env.update({(b, True): bool(v) for b, v in zip(self.names, s2)})
            return env

        def fits(t: int, u: int) -> bool:
            env = env_of(label[t], label[u])
            if not ast.evaluate(game.rho_s, env):
                return False
            env_met = [bool(ast.evaluate(g, env)) for g in game.env_goals]
            for j, js in enumerate(game.sys_goals):
                if ast.evaluate(js, env) or rank[(j, u)] < rank[(j, t)]:
                    continue
                if not (rank[(j, u)] == rank[(j, t)] and wait[(j, u)] == wait[(j, t)]
                        and not any(w and e for w, e in zip(wait[(j, t)], env_met))):
                    return False
            return True

        if game.init_semantics is InitSemantics.ROBOTICS:
            init = backend.conj(backend.from_formula(game.theta_e),
                                backend.from_formula(game.theta_s))
            initial = []
            for s in backend.states(init):
                u = next((u for u in used if label[u] == tuple(s)), None)
                if u is None:
                    raise SolverError(f"internal: no controller state for the initial state {s}")
                initial.append(u)
        else:
            initial = []
            for x in backend.initial_inputs():
                u = next((u for u in by_input.get(tuple(x), ())
                          if ast.evaluate(game.theta_s, env_of(label[u], label[u]))), None)
                if u is None:
                    raise SolverError(f"internal: no controller state for the initial input {x}")
                initial.append(u)
        succ: dict[int, list[int]] = {}
        queue = list(dict.fromkeys(initial))
        seen = set(queue)
        while queue:
            t = queue.pop()
            out = []
            for x in backend.env_moves(label[t]):
                u = next((u for u in by_input.get(tuple(x), ()) if fits(t, u)), None)
                if u is None:
                    raise SolverError(f"internal: controller state {t} has no successor for the "
                                      f"move {x}")
                out.append(u)
                if u not in seen:
                    if len(seen) >= max_nodes:
                        raise SolverError(f"the controller has more than {max_nodes} states")
                    seen.add(u)
                    queue.append(u)
            succ[t] = out
        order = sorted(seen)
        ids = {t: k for k, t in enumerate(order)}
        memory: dict[tuple[int, ...], int] = {}
        nodes = {}
        for t in order:
            m = memory[label[t]] = memory.get(label[t], -1) + 1
            nodes[ids[t]] = StrategyNode(ids[t], label[t], m,
                                         tuple(dict.fromkeys(ids[u] for u in succ[t])))
        k = max(memory.values(), default=-1) + 1
        return Strategy("strategy", self.bitgame.state_bits, n_in, nodes,
                        tuple(dict.fromkeys(ids[u] for u in initial)),
                        {"memory_states": k, "controller_states": len(nodes)})


def solve_depqbf(formula: Qbf, deadline: float | None, stats: dict[str, Any]
                 ) -> Callable[[int], bool] | None:
    """The outermost block's assignment of a true ``formula`` (DepQBF through pyqbf), or None.

    DepQBF cannot be interrupted from Python here: the deadline is checked before the call.

    Raises
    ------
    SolverError
        When pyqbf is not installed.
    Timeout
        When the deadline has passed.
    """
    try:
        from pyqbf.formula import PCNF
        from pyqbf.solvers import DepQBF
    except ImportError as err:
        raise SolverError("the qbf encoding of bounded synthesis needs pyqbf, which is not "
                          f"installed (pip install 'mrsynth[qbf]'): {err}") from err
    if deadline is not None and time.perf_counter() >= deadline:
        raise Timeout
    pcnf = PCNF(from_clauses=formula.clauses)
    for q, vs in formula.prefix:
        (pcnf.exists if q == "e" else pcnf.forall)(*vs)
    solver = DepQBF()
    # dynamic blocked-clause elimination keeps the answer but not the model (the outermost
    # block's assignment may then violate the formula)
    solver.configure("--no-qbce-dynamic")
    solver.load(pcnf)
    stats["qbf_calls"] = stats.get("qbf_calls", 0) + 1
    answer = solver.solve()
    if not answer:
        return None
    outer = set(formula.prefix[0][1]) if formula.prefix and formula.prefix[0][0] == "e" else set()
    values = {v: solver.get_assignment(v) > 0 for v in outer}
    return lambda v: values.get(v, False)
