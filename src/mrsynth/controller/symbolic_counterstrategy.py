"""Symbolic counterstrategies: the environment's winning strategy kept as BDDs.

The dual of :mod:`mrsynth.controller.symbolic`, in the manner of slugs'
``extensionCounterstrategy`` (Piterman, Pnueli, Sa'ar 2006; Koenighofer, Hofferek, Bloem,
"Debugging formal specifications using simple counterstrategies", FMCAD 2009).  The memory is a
pair ``(j, i)``: the system goal ``J^s_j`` the environment blocks and the environment goal
``J^e_i`` it pursues next.  Per pair it keeps

    ``move_{j,i}(s, x')``       the environment's move in state ``s`` (a function of ``s``), and
    ``relation_{j,i}(s, x', y')``  that move with every system reply ``rho_s`` allows,

and, for the memory update, the environment goals ``env_goal_i(s, s')`` (over current and next
bits), ``fresh(s, s')`` (the transition enters a lower layer of the environment's attractor, where
the memory starts again) and ``start_j(s)`` (the memory a state starts with: ``(j, 0)`` for the
least ``j`` whose ``start_j`` holds).  The update of memory ``(j, i)`` on a transition ``t``:
``(start(s'), 0)`` when ``fresh(t)``, else ``(j, i + 1 mod n)`` when ``env_goal_i(t)``, else
``(j, i)``.  ``init`` are the initial states (their memory is ``start``); ``initial_input`` the
environment's initial input (under the default initial semantics: the input for which no
initial output of the system wins; every output ``theta_s`` allows for it is in ``init``).

A play on a move where the system has no reply (``move`` without ``relation``) is a dead end:
the system loses there.  :meth:`SymbolicCounterstrategy.next_move` answers one state just in
time; :meth:`SymbolicCounterstrategy.expand` builds the explicit counterstrategy
(:class:`~mrsynth.controller.strategy.Strategy` of kind ``"counterstrategy"``) reachable from the
initial states.

The file is the symbolic controller file (:func:`mrsynth.controller.symbolic.file_header`) with
``"kind": "counterstrategy"``, ``"sys_goals"``, ``"env_goals"`` and the roots ``init``,
``initial_input``, ``fresh``, ``start_j``, ``env_goal_i``, ``move_j_i`` and ``relation_j_i``.
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..errors import StrategyError
from .strategy import Strategy, StrategyNode
from .symbolic import (SymbolicController, current_name, file_header, file_meta, load_roots,
                       next_name, read_document, read_symbolic, write_symbolic)

if TYPE_CHECKING:
    from ..game.bits import BitGame

MEMORY = ("(j, i): the system goal j blocked and the environment goal i pursued; a transition "
          "in fresh moves the memory to (j', 0) for the least j' with start_j'(next state), "
          "else one that satisfies env_goal_i to (j, i + 1 mod env_goals), any other keeps it; "
          "an initial state starts with (j', 0) likewise")

Memory = tuple[int, int]


@dataclass
class SymbolicCounterstrategy:
    """The environment's counterstrategy as BDDs (see the module docstring).

    Attributes
    ----------
    variables, n_inputs, bdd
        As :class:`~mrsynth.controller.symbolic.SymbolicController`.
    n_sys_goals, n_env_goals
        The sizes of the memory ``(j, i)``.
    moves, relations
        Per memory ``(j, i)`` (index ``j * n_env_goals + i``): the environment's move over
        current bits and next inputs; the move with the system's replies over current and next
        bits.
    env_goals
        ``J^e_i`` over current and next bits.
    fresh
        The transitions after which the memory starts again.
    starts
        Per system goal ``j``: the states whose memory starts at ``(j, 0)`` (the least ``j``).
    init, initial_input
        The initial states; the environment's initial input (over current input bits).
    """

    variables: tuple[str, ...]
    n_inputs: int
    bdd: Any
    n_sys_goals: int
    n_env_goals: int
    moves: list[Any]
    relations: list[Any]
    env_goals: list[Any]
    fresh: Any
    starts: list[Any]
    init: Any
    initial_input: Any
    meta: dict = field(default_factory=dict)
    kind: str = "counterstrategy"
    bitgame: "BitGame | None" = field(default=None, repr=False, compare=False)

    # ------------------------------------------------------------------ names
    @property
    def inputs(self) -> tuple[str, ...]:
        return self.variables[: self.n_inputs]

    @property
    def outputs(self) -> tuple[str, ...]:
        return self.variables[self.n_inputs:]

    def memories(self) -> list[Memory]:
        """Every memory ``(j, i)``, in the order of :attr:`moves`."""
        return [(j, i) for j in range(self.n_sys_goals) for i in range(self.n_env_goals)]

    def index(self, memory: Memory) -> int:
        """The position of ``memory`` in :attr:`moves` and :attr:`relations`."""
        j, i = memory
        if not (0 <= j < self.n_sys_goals and 0 <= i < self.n_env_goals):
            raise StrategyError(f"memory {memory} out of range (the counterstrategy has "
                                f"{self.n_sys_goals} x {self.n_env_goals})")
        return j * self.n_env_goals + i

    def _cur(self) -> list[str]:
        return [current_name(k) for k in range(len(self.variables))]

    def _nxt(self) -> list[str]:
        return [next_name(k) for k in range(len(self.variables))]

    @property
    def bdd_nodes(self) -> int:
        """Nodes of the roots, each counted on its own (an upper bound of the shared count)."""
        roots = [self.init, self.initial_input, self.fresh, *self.starts, *self.env_goals,
                 *self.moves, *self.relations]
        return sum(r.dag_size for r in roots)

    def roots(self) -> dict[str, Any]:
        """The roots by their names in the file."""
        out = {"init": self.init, "initial_input": self.initial_input, "fresh": self.fresh}
        out.update({f"start_{j}": u for j, u in enumerate(self.starts)})
        out.update({f"env_goal_{i}": u for i, u in enumerate(self.env_goals)})
        for (j, i), move, rel in zip(self.memories(), self.moves, self.relations):
            out[f"move_{j}_{i}"] = move
            out[f"relation_{j}_{i}"] = rel
        return out

    # ------------------------------------------------------------------ just in time
    def _values(self, bits, names: list[str]) -> dict[str, bool]:
        if len(bits) != len(names):
            raise StrategyError(f"expected {len(names)} bits, got {len(bits)}")
        return {n: bool(b) for n, b in zip(names, bits)}

    def _assignments(self, u: Any, names: list[str]) -> Iterator[tuple[int, ...]]:
        if u == self.bdd.false:
            return
        for a in self.bdd.pick_iter(u, care_vars=names):
            yield tuple(int(a[n]) for n in names)

    def _holds(self, u: Any, values: dict[str, bool]) -> bool:
        return self.bdd.let(values, u) == self.bdd.true

    def start(self, state: tuple[int, ...]) -> Memory:
        """The memory ``state`` starts with (after a fresh transition, or initially)."""
        values = self._values(state, self._cur())
        for j, u in enumerate(self.starts):
            if self._holds(u, values):
                return (j, 0)
        raise StrategyError(f"the counterstrategy has no memory for state {state}")

    def initial_states(self) -> list[tuple[int, ...]]:
        """The initial states, in lexicographic order."""
        return sorted(self._assignments(self.init, self._cur()))

    def initial_inputs(self) -> tuple[int, ...] | None:
        """The environment's initial input (``None`` when none is recorded)."""
        return next(self._assignments(self.initial_input, self._cur()[: self.n_inputs]), None)

    def next_move(self, state: tuple[int, ...], memory: Memory) -> tuple[int, ...] | None:
        """The environment's next inputs in ``state`` with ``memory``, or ``None`` when the
        counterstrategy has no move there (a state it never reaches)."""
        here = self.bdd.let(self._values(state, self._cur()), self.moves[self.index(memory)])
        return next(self._assignments(here, self._nxt()[: self.n_inputs]), None)

    def next_memory(self, state: tuple[int, ...], nxt: tuple[int, ...], memory: Memory
                    ) -> Memory:
        """The memory after the transition from ``state`` to ``nxt``."""
        values = self._values(state, self._cur())
        values.update(self._values(nxt, self._nxt()))
        if self._holds(self.fresh, values):
            return self.start(nxt)
        j, i = memory
        if self._holds(self.env_goals[i], values):
            return (j, (i + 1) % self.n_env_goals)
        return (j, i)

    def replies(self, state: tuple[int, ...], memory: Memory
                ) -> list[tuple[tuple[int, ...], Memory]]:
        """Every next state the counterstrategy allows from ``state`` with ``memory`` (its move
        with every system reply), with the memory after it; empty at a dead end."""
        here = self.bdd.let(self._values(state, self._cur()),
                            self.relations[self.index(memory)])
        return [(nxt, self.next_memory(state, nxt, memory))
                for nxt in sorted(self._assignments(here, self._nxt()))]

    # ------------------------------------------------------------------ expansion
    def reachable(self) -> list[Any]:
        """Per memory (in :meth:`memories` order), the states reached with it (BDDs over
        current bits), by images of the relations from the initial states."""
        b = self.bdd
        cur, nxt = self._cur(), self._nxt()
        back = dict(zip(nxt, cur))
        ne = self.n_env_goals
        m = len(self.moves)
        starts, before = [], b.false
        for u in self.starts:
            starts.append(u & ~before)
            before |= u
        reach = [b.false] * m
        frontier = [b.false] * m
        for j, u in enumerate(starts):
            frontier[self.index((j, 0))] = self.init & u
        primed_starts = [b.let(dict(zip(cur, nxt)), u) for u in starts]
        while any(f != b.false for f in frontier):
            new = [b.false] * m
            for k, f in enumerate(frontier):
                if f == b.false:
                    continue
                reach[k] |= f
                j, i = divmod(k, ne)
                step = f & self.relations[k]
                restart = step & self.fresh
                for jj, ps in enumerate(primed_starts):
                    new[self.index((jj, 0))] |= b.let(back, b.exist(cur, restart & ps))
                step &= ~self.fresh
                goal = self.env_goals[i]
                new[self.index((j, (i + 1) % ne))] |= b.let(back, b.exist(cur, step & goal))
                new[k] |= b.let(back, b.exist(cur, step & ~goal))
            frontier = [u & ~r for u, r in zip(new, reach)]
        return reach

    def count(self) -> dict[str, int]:
        """The size of the explicit counterstrategy: ``nodes`` (reachable (state, memory)
        pairs) and ``moves`` (its edges), counted on the BDDs."""
        n = len(self.variables)
        reach = self.reachable()
        nodes = sum(int(self.bdd.count(r, nvars=n)) for r in reach if r != self.bdd.false)
        moves = sum(int(self.bdd.count(r & rel, nvars=2 * n))
                    for r, rel in zip(reach, self.relations) if r != self.bdd.false)
        return {"nodes": nodes, "moves": moves}

    def expand(self, *, max_nodes: int = 200_000) -> Strategy:
        """The explicit counterstrategy reachable from the initial states (node memory: the
        environment goal ``i``, as :func:`mrsynth.solvers.extract.extract_counterstrategy`).

        Raises
        ------
        StrategyError
            It would have more than ``max_nodes`` nodes.
        """
        counted = self.count()["nodes"]
        if counted > max_nodes:
            raise StrategyError(f"the expansion has {counted} nodes, more than "
                                f"max_nodes={max_nodes}")
        ids: dict[tuple[tuple[int, ...], Memory], int] = {}
        order: list[tuple[tuple[int, ...], Memory]] = []

        def node(state: tuple[int, ...], memory: Memory) -> int:
            key = (state, memory)
            if key not in ids:
                ids[key] = len(order)
                order.append(key)
            return ids[key]

        initial = tuple(dict.fromkeys(node(s, self.start(s)) for s in self.initial_states()))
        succ: dict[int, tuple[int, ...]] = {}
        dead_ends: dict[int, list[int]] = {}
        k = 0
        while k < len(order):
            state, memory = order[k]
            out = tuple(dict.fromkeys(node(t, mem) for t, mem in self.replies(state, memory)))
            if not out:
                move = self.next_move(state, memory)
                if move is not None:
                    dead_ends[k] = list(move)
            succ[k] = out
            k += 1
        nodes = {nid: StrategyNode(nid, state, memory[1], succ[nid])
                 for nid, (state, memory) in enumerate(order)}
        meta = dict(self.meta)
        meta["expanded_from"] = "symbolic"
        meta["dead_end_moves"] = dead_ends
        x0 = self.initial_inputs()
        if x0 is not None:
            meta["initial_inputs"] = list(x0)
        return Strategy(kind="counterstrategy", variables=self.variables,
                        n_inputs=self.n_inputs, nodes=nodes, initial=initial, meta=meta,
                        bitgame=self.bitgame)


class LazyNodes(Mapping):
    """The nodes of :class:`LazyCounterstrategy`: a node is made, its successors numbered, the
    first time it is asked for; iteration and ``len`` see the nodes numbered so far.

    ``dead_end_moves`` gets the environment's move of every dead end made.
    """

    def __init__(self, symbolic: SymbolicCounterstrategy, dead_end_moves: dict) -> None:
        self.symbolic = symbolic
        self.dead_end_moves = dead_end_moves
        self.keys: list[tuple[tuple[int, ...], Memory]] = []
        self._ids: dict[tuple[tuple[int, ...], Memory], int] = {}
        self._made: dict[int, StrategyNode] = {}

    def id(self, state: tuple[int, ...], memory: Memory) -> int:
        """The number of the node (state, memory), given it when first seen."""
        key = (tuple(state), memory)
        nid = self._ids.get(key)
        if nid is None:
            nid = self._ids[key] = len(self.keys)
            self.keys.append(key)
        return nid

    def __getitem__(self, nid: int) -> StrategyNode:
        node = self._made.get(nid)
        if node is None:
            state, memory = self.keys[nid]
            succ = tuple(dict.fromkeys(self.id(t, mem)
                                       for t, mem in self.symbolic.replies(state, memory)))
            if not succ:
                move = self.symbolic.next_move(state, memory)
                if move is not None:
                    self.dead_end_moves[nid] = list(move)
            node = self._made[nid] = StrategyNode(nid, state, memory[1], succ)
        return node

    def __iter__(self) -> Iterator[int]:
        return iter(range(len(self.keys)))

    def __len__(self) -> int:
        return len(self.keys)


class LazyCounterstrategy:
    """A symbolic counterstrategy seen as an explicit one, expanded just in time.

    It has what a play over an explicit counterstrategy reads (``initial``, ``nodes[id]`` with
    ``state``, ``goal`` and ``successors``, ``meta["dead_end_moves"]`` and
    ``meta["initial_inputs"]``), each node made from :meth:`SymbolicCounterstrategy.replies`
    when first asked for, so that following one play costs a few BDD restrictions a step,
    whatever the size of the whole machine.  ``nodes`` iterates over the nodes numbered so far
    only: code that needs every node must expand the counterstrategy instead.
    """

    kind = "counterstrategy"

    def __init__(self, symbolic: SymbolicCounterstrategy) -> None:
        self.symbolic = symbolic
        self.variables = symbolic.variables
        self.n_inputs = symbolic.n_inputs
        self.bitgame = symbolic.bitgame
        self.meta: dict = dict(symbolic.meta)
        self.meta["dead_end_moves"] = {}
        x0 = symbolic.initial_inputs()
        if x0 is not None:
            self.meta["initial_inputs"] = list(x0)
        self.nodes = LazyNodes(symbolic, self.meta["dead_end_moves"])
        self.initial = tuple(dict.fromkeys(self.nodes.id(s, symbolic.start(s))
                                           for s in symbolic.initial_states()))

    def __len__(self) -> int:
        return len(self.nodes)

# ---------------------------------------------------------------------- the file
def write_symbolic_counterstrategy(counter: SymbolicCounterstrategy,
                                   path: str | os.PathLike) -> None:
    """Write ``counter`` to ``path`` (the symbolic controller file, kind counterstrategy)."""
    doc = file_header(counter, counter.roots())
    doc["sys_goals"] = counter.n_sys_goals
    doc["env_goals"] = counter.n_env_goals
    doc["memory"] = MEMORY
    Path(path).write_text(json.dumps(doc, indent=1, default=str), encoding="utf-8")


def read_symbolic_counterstrategy(path: str | os.PathLike, bitgame: "BitGame | None" = None
                                  ) -> SymbolicCounterstrategy:
    """Read a symbolic counterstrategy file into a new BDD manager.

    Raises
    ------
    StrategyError
        The file is not a symbolic counterstrategy, or not for ``bitgame``'s state bits.
    """
    doc, variables, n_inputs = read_document(path, bitgame)
    if doc.get("kind") != "counterstrategy":
        raise StrategyError(f"{path}: a symbolic {doc.get('kind')}, not a counterstrategy")
    try:
        m, ne = int(doc["sys_goals"]), int(doc["env_goals"])
    except (KeyError, TypeError, ValueError) as err:
        raise StrategyError(f"{path}: malformed symbolic counterstrategy header ({err})") \
            from None
    if m < 1 or ne < 1:
        raise StrategyError(f"{path}: a counterstrategy needs at least one goal of each side")
    memories = [(j, i) for j in range(m) for i in range(ne)]
    names = (["init", "initial_input", "fresh"] + [f"start_{j}" for j in range(m)]
             + [f"env_goal_{i}" for i in range(ne)]
             + [f"{p}_{j}_{i}" for j, i in memories for p in ("move", "relation")])
    b, loaded = load_roots(path, doc, names)
    return SymbolicCounterstrategy(
        variables=variables, n_inputs=n_inputs, bdd=b, n_sys_goals=m, n_env_goals=ne,
        moves=[loaded[f"move_{j}_{i}"] for j, i in memories],
        relations=[loaded[f"relation_{j}_{i}"] for j, i in memories],
        env_goals=[loaded[f"env_goal_{i}"] for i in range(ne)], fresh=loaded["fresh"],
        starts=[loaded[f"start_{j}"] for j in range(m)], init=loaded["init"],
        initial_input=loaded["initial_input"], meta=file_meta(doc), bitgame=bitgame)


def read_symbolic_any(path: str | os.PathLike, bitgame: "BitGame | None" = None
                      ) -> SymbolicController | SymbolicCounterstrategy:
    """A symbolic controller file of either kind (its ``"kind"`` key)."""
    doc, _, _ = read_document(path, bitgame)
    if doc.get("kind") == "counterstrategy":
        return read_symbolic_counterstrategy(path, bitgame)
    return read_symbolic(path, bitgame)



#: the symbolic forms of a controller: a strategy or a counterstrategy
SYMBOLIC = (SymbolicController, SymbolicCounterstrategy)


def write_symbolic_any(controller: SymbolicController | SymbolicCounterstrategy,
                       path: str | os.PathLike) -> None:
    """Write a symbolic strategy or counterstrategy to its file."""
    if isinstance(controller, SymbolicCounterstrategy):
        write_symbolic_counterstrategy(controller, path)
    else:
        write_symbolic(controller, path)
