"""Symbolic controllers: a strategy kept as BDDs, used just in time, expanded on demand.

A :class:`SymbolicController` is the form of slugs' ``--symbolicStrategy`` (and of LTLMoP's
``BDDStrategy``): instead of a Mealy machine with one node per reachable state and memory value,
it keeps, per system goal ``j`` (the goal counter, the memory), one relation

    ``R_j(s, x', y')``  over the current state bits and the next state bits,

the transitions the system may take while it pursues goal ``j``.  It is built from the rank layers
of the fixpoint (:mod:`mrsynth.solvers.symbolic_extract`): a move that meets ``J^s_j`` into the
winning region first, then a move one rank down, then a move that waits in ``X_{j,k,i}`` for the
environment's goal ``i``, each class taken only for the (state, input) pairs no earlier class
answers, and only the least reply in the game's bit order kept (so the relation is a function
from (state, input) to outputs, and its expansion is the explicit machine of these choices).

The memory update is the goal counter's: a transition of ``R_j`` that satisfies ``J^s_j`` (the BDD
``goals[j]``, the game's goal over current and next bits) hands over to goal ``j + 1`` (mod the
number of goals), any other keeps ``j``.  ``init`` is the set of initial states (memory 0).

Used just in time: :meth:`SymbolicController.next_move` answers one input in one state by a
restriction of ``R_j``; :meth:`SymbolicController.expand` builds the explicit
:class:`~mrsynth.controller.strategy.Strategy` reachable from the initial states (or from one
state) by image computations on the BDDs, then lists its nodes and edges (no solver call per move).

The file
--------
One JSON document (what ``mrsynth synth --controller symbolic -o FILE`` writes; recognised by its
``"format"`` key, whatever the suffix)::

    {"format": "mrsynth-symbolic-controller", "version": 1, "kind": "strategy",
     "variables": [...state bits, inputs first...], "n_inputs": n, "goals": m,
     "bdd_names": {"current": ["v0", ...], "next": ["v0'", ...]}, "order": ["v3", "v3'", ...],
     "memory": "goal counter ...", "roots": {"init": "<DDDMP>", "relation_0": "<DDDMP>",
     "goal_0": "<DDDMP>", ...}, "mrsynth": {"meta": {"options": ..., "spec_sha256": ...}}}

Why this form: ``dd.cudd`` (0.6) writes and reads CUDD's DDDMP format, the format slugs' and
LTLMoP's symbolic strategies use, but one root per file; a controller has ``2m + 1`` roots.  So
each root is kept as the text of its own DDDMP-2.0 file (any DDDMP reader takes it as it is,
variable names included), and a small JSON header around them names the state bits, their BDD
variables and order, the number of goals, and the game's provenance as strategy JSON files
record it (:mod:`mrsynth.spec.provenance` reads it from the same ``"mrsynth"`` key).  One file
keeps ``-o FILE`` one file.  DDDMP text rather than dd's own JSON dump: smaller, and the standard
of the BDD tools the users come from.

Counterstrategies have their own symbolic form in the same file (``"kind": "counterstrategy"``):
:mod:`mrsynth.controller.symbolic_counterstrategy`.
"""

from __future__ import annotations

import json
import os
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Iterator

from ..errors import StrategyError
from .strategy import Strategy, StrategyNode

if TYPE_CHECKING:
    from ..game.bits import BitGame

FORMAT = "mrsynth-symbolic-controller"
VERSION = 1
MEMORY = ("goal counter: a transition of relation_j that satisfies goal_j moves the memory to "
          "j + 1 (mod goals), any other keeps j; the initial states have memory 0")


def current_name(k: int) -> str:
    """The BDD variable of state bit ``k`` (in :attr:`SymbolicController.variables` order)."""
    return f"v{k}"


def next_name(k: int) -> str:
    """The BDD variable of state bit ``k`` in the next step."""
    return f"v{k}'"


@dataclass
class SymbolicController:
    """A strategy as BDDs: per goal a relation over (state, next state), the goal BDDs, the
    initial states.

    Attributes
    ----------
    variables
        The state bit names, inputs first (as :attr:`Strategy.variables`).
    n_inputs
        How many of them are inputs.
    bdd
        The ``dd`` BDD manager holding the roots, with variables :func:`current_name` and
        :func:`next_name` of every bit.
    relations
        ``R_j`` per system goal.
    goals
        ``J^s_j`` per system goal, over current and next bits: the memory update.
    init
        The initial states, over current bits.
    meta
        Free-form facts (solver, options, spec hash), written under ``"mrsynth"``.
    kind
        ``"strategy"``.
    bitgame
        The game, when known (not written).
    """

    variables: tuple[str, ...]
    n_inputs: int
    bdd: Any
    relations: list[Any]
    goals: list[Any]
    init: Any
    meta: dict = field(default_factory=dict)
    kind: str = "strategy"
    bitgame: "BitGame | None" = field(default=None, repr=False, compare=False)

    # ------------------------------------------------------------------ names
    @property
    def inputs(self) -> tuple[str, ...]:
        return self.variables[: self.n_inputs]

    @property
    def outputs(self) -> tuple[str, ...]:
        return self.variables[self.n_inputs:]

    @property
    def n_goals(self) -> int:
        return len(self.relations)

    def _cur(self) -> list[str]:
        return [current_name(k) for k in range(len(self.variables))]

    def _nxt(self) -> list[str]:
        return [next_name(k) for k in range(len(self.variables))]

    @property
    def bdd_nodes(self) -> int:
        """Nodes of the roots, each counted on its own (an upper bound of the shared count)."""
        return sum(r.dag_size for r in [self.init, *self.relations, *self.goals])

    # ------------------------------------------------------------------ just in time
    def initial_states(self) -> list[tuple[int, ...]]:
        """The initial states (memory 0), in lexicographic order."""
        return sorted(self._assignments(self.init, self._cur()))

    def moves(self, state: tuple[int, ...], goal: int
              ) -> list[tuple[tuple[int, ...], tuple[int, ...], int]]:
        """Every ``(inputs', outputs', goal')`` the controller allows from ``state`` with memory
        ``goal``, in the order of the inputs."""
        self._check_goal(goal)
        here = self.bdd.let(self._values(state, self._cur()), self.relations[goal])
        n = self.n_inputs
        out = []
        for nxt in sorted(self._assignments(here, self._nxt())):
            out.append((nxt[:n], nxt[n:], self._next_goal(state, nxt, goal)))
        return out

    def next_move(self, state: tuple[int, ...], inputs: tuple[int, ...], goal: int = 0
                  ) -> tuple[tuple[int, ...], int] | None:
        """The controller's answer to ``inputs`` (the next input bits) in ``state`` with memory
        ``goal``: ``(outputs, next goal)``, or ``None`` when the relation has no move for them
        (an input rho_e forbids, or a state the controller never reaches)."""
        self._check_goal(goal)
        nxt = self._nxt()
        values = self._values(state, self._cur())
        values.update(self._values(inputs, nxt[: self.n_inputs]))
        here = self.bdd.let(values, self.relations[goal])
        outputs = next(self._assignments(here, nxt[self.n_inputs:]), None)
        if outputs is None:
            return None
        return outputs, self._next_goal(state, tuple(inputs) + outputs, goal)

    def _next_goal(self, state: tuple[int, ...], nxt: tuple[int, ...], goal: int) -> int:
        values = self._values(state, self._cur())
        values.update(self._values(nxt, self._nxt()))
        met = self.bdd.let(values, self.goals[goal]) == self.bdd.true
        return (goal + 1) % self.n_goals if met else goal

    def _check_goal(self, goal: int) -> None:
        if not 0 <= goal < self.n_goals:
            raise StrategyError(f"goal {goal} out of range (the controller has {self.n_goals})")

    def _values(self, bits, names: list[str]) -> dict[str, bool]:
        if len(bits) != len(names):
            raise StrategyError(f"expected {len(names)} bits, got {len(bits)}")
        return {n: bool(b) for n, b in zip(names, bits)}

    def _assignments(self, u: Any, names: list[str]) -> Iterator[tuple[int, ...]]:
        """The assignments of ``names`` in ``u`` (whose support they contain)."""
        if u == self.bdd.false:
            return
        for a in self.bdd.pick_iter(u, care_vars=names):
            yield tuple(int(a[n]) for n in names)

    def _minterms(self, u: Any, names: list[str]) -> list[tuple[int, ...]]:
        """Every assignment of ``names`` in ``u`` as tuples, sorted (see :meth:`_minterm_table`)."""
        return list(map(tuple, self._minterm_table(u, names).tolist()))

    def _minterm_table(self, u: Any, names: list[str]) -> Any:
        """Every assignment of ``names`` in ``u`` (whose support they contain), lexicographically
        sorted, enumerated on the BDD's structure with numpy blocks (one array operation per
        BDD node and level, not one Python step per assignment)."""
        import numpy as np

        b = self.bdd
        order = sorted(names, key=b.level_of_var)
        where = {v: k for k, v in enumerate(order)}
        width = len(order)
        memo: dict[tuple[int, int], Any] = {}
        keep: list[Any] = []          # the nodes memoised, alive while their ids are keys

        def free(m: int) -> Any:
            return ((np.arange(1 << m, dtype=np.int64)[:, None]
                     >> np.arange(m - 1, -1, -1)) & 1).astype(np.uint8)

        def rows(node: Any, k: int) -> Any:
            if node == b.false:
                return np.zeros((0, width - k), dtype=np.uint8)
            if node == b.true:
                return free(width - k)
            key = (int(node), k)
            hit = memo.get(key)
            if hit is not None:
                return hit
            top = where[node.var]
            low = rows(b.let({order[top]: False}, node), top + 1)
            high = rows(b.let({order[top]: True}, node), top + 1)
            below = np.vstack([
                np.hstack([np.zeros((len(low), 1), np.uint8), low]),
                np.hstack([np.ones((len(high), 1), np.uint8), high])])
            if top > k:
                block = free(top - k)
                below = np.hstack([np.repeat(block, len(below), axis=0),
                                   np.tile(below, (len(block), 1))])
            memo[key] = below
            keep.append(node)
            return below

        try:
            table = rows(u, 0)[:, [where[v] for v in names]]
        finally:
            del rows    # a recursive closure is a cycle: holding BDDs, it outlives CUDD's manager
        if len(table):
            table = table[np.lexsort(table.T[::-1])]
        return table

    # ------------------------------------------------------------------ expansion
    def reachable(self, from_state: tuple[int, ...] | None = None, goal: int = 0) -> list[Any]:
        """Per goal, the states reachable with that memory (BDDs over current bits), by images
        of the relations from the initial states (or from ``from_state`` with memory ``goal``)."""
        b = self.bdd
        cur, nxt = self._cur(), self._nxt()
        back = dict(zip(nxt, cur))
        start = self.init if from_state is None else b.cube(self._values(from_state, cur))
        reach = [b.false] * self.n_goals
        frontier = [b.false] * self.n_goals
        frontier[goal if from_state is not None else 0] = start
        while any(f != b.false for f in frontier):
            new = [b.false] * self.n_goals
            for j, f in enumerate(frontier):
                if f == b.false:
                    continue
                reach[j] |= f
                step = f & self.relations[j]
                advance = b.let(back, b.exist(cur, step & self.goals[j]))
                stay = b.let(back, b.exist(cur, step & ~self.goals[j]))
                nj = (j + 1) % self.n_goals
                new[nj] |= advance
                new[j] |= stay
            frontier = [n & ~r for n, r in zip(new, reach)]
        return reach

    def count(self, from_state: tuple[int, ...] | None = None, goal: int = 0) -> dict[str, int]:
        """The size of the explicit machine :meth:`expand` would build: ``nodes`` (reachable
        (state, memory) pairs) and ``moves`` (its edges), counted on the BDDs."""
        reach = self.reachable(from_state, goal)
        n = len(self.variables)
        nodes = sum(int(self.bdd.count(r, nvars=n)) if r != self.bdd.false else 0 for r in reach)
        moves = sum(int(self.bdd.count(r & rel, nvars=2 * n)) if r != self.bdd.false else 0
                    for r, rel in zip(reach, self.relations))
        return {"nodes": nodes, "moves": moves}

    def expand(self, from_state: tuple[int, ...] | None = None, *, goal: int = 0,
               max_nodes: int = 200_000) -> Strategy:
        """The explicit strategy reachable from the initial states (or from ``from_state`` with
        memory ``goal``), built from the BDDs: reachable sets by images, then every node and edge
        listed from them.

        Raises
        ------
        StrategyError
            It would have more than ``max_nodes`` nodes.
        """
        reach = self.reachable(from_state, goal)
        n = len(self.variables)
        total = sum(int(self.bdd.count(r, nvars=n)) for r in reach if r != self.bdd.false)
        if total > max_nodes:
            raise StrategyError(f"the expansion has {total} nodes, more than max_nodes={max_nodes}")
        if n <= 62:
            nodes = self._expand_arrays(reach)
        else:
            nodes = self._expand_dicts(reach)
        ids = {(node.state, node.goal): nid for nid, node in nodes.items()}
        if from_state is None:
            initial = tuple(ids[(s, 0)] for s in self.initial_states())
        else:
            initial = (ids[(tuple(from_state), goal)],)
        meta = dict(self.meta)
        meta["expanded_from"] = "symbolic"
        return Strategy(kind="strategy", variables=self.variables, n_inputs=self.n_inputs,
                        nodes=nodes, initial=initial, meta=meta, bitgame=self.bitgame)

    def _expand_arrays(self, reach: list[Any]) -> dict[int, StrategyNode]:
        """The nodes of :meth:`expand`, states packed into integers and edges sorted by numpy."""
        import numpy as np

        n = len(self.variables)
        cur, nxt = self._cur(), self._nxt()
        weights = (1 << np.arange(n - 1, -1, -1, dtype=np.int64))
        tables = [self._minterm_table(r, cur) for r in reach]
        keys = [t.astype(np.int64) @ weights if len(t) else np.zeros(0, np.int64)
                for t in tables]
        offsets = np.cumsum([0] + [len(k) for k in keys])
        src_all, dst_all, dkey_all, goal_all = [], [], [], []
        for j, r in enumerate(reach):
            if r == self.bdd.false:
                continue
            step = r & self.relations[j]
            nj = (j + 1) % self.n_goals
            for part, target in ((step & self.goals[j], nj), (step & ~self.goals[j], j)):
                t = self._minterm_table(part, cur + nxt).astype(np.int64)
                if not len(t):
                    continue
                skey, dkey = t[:, :n] @ weights, t[:, n:] @ weights
                src_all.append(offsets[j] + np.searchsorted(keys[j], skey))
                dst_all.append(offsets[target] + np.searchsorted(keys[target], dkey))
                dkey_all.append(dkey)
                goal_all.append(np.full(len(t), target, dtype=np.int64))
        succ: list[list[int]] = [[] for _ in range(int(offsets[-1]))]
        if src_all:
            src, dst = np.concatenate(src_all), np.concatenate(dst_all)
            dkey, goals = np.concatenate(dkey_all), np.concatenate(goal_all)
            order = np.lexsort((goals, dkey, src))       # by source, then (next state, goal)
            src, dst = src[order], dst[order]
            bounds = np.searchsorted(src, np.arange(len(succ) + 1))
            dst_list = dst.tolist()
            for nid in range(len(succ)):
                succ[nid] = dst_list[bounds[nid]:bounds[nid + 1]]
        nodes = {}
        nid = 0
        for j, t in enumerate(tables):
            for state in map(tuple, t.tolist()):
                nodes[nid] = StrategyNode(nid, state, j, tuple(dict.fromkeys(succ[nid])))
                nid += 1
        return nodes

    def _expand_dicts(self, reach: list[Any]) -> dict[int, StrategyNode]:
        """The nodes of :meth:`expand` for states too wide to pack into an integer."""
        n = len(self.variables)
        cur, nxt = self._cur(), self._nxt()
        ids: dict[tuple[tuple[int, ...], int], int] = {}
        for j, r in enumerate(reach):
            for s in self._minterms(r, cur):
                ids[(s, j)] = len(ids)
        succ: dict[int, list[tuple[tuple[int, ...], int]]] = {nid: [] for nid in ids.values()}
        both = cur + nxt
        for j, r in enumerate(reach):
            if r == self.bdd.false:
                continue
            step = r & self.relations[j]
            nj = (j + 1) % self.n_goals
            for part, target in ((step & self.goals[j], nj), (step & ~self.goals[j], j)):
                for a in self._minterms(part, both):
                    succ[ids[(a[:n], j)]].append((a[n:], target))
        nodes = {}
        for (s, j), nid in ids.items():
            targets = sorted(succ[nid])
            nodes[nid] = StrategyNode(nid, s, j, tuple(dict.fromkeys(ids[t] for t in targets)))
        return nodes


# ---------------------------------------------------------------------- the file
def dump_roots(bdd: Any, roots: dict[str, Any]) -> dict[str, str]:
    """Each root of ``roots`` (name -> BDD) as the text of its own DDDMP-2.0 file."""
    texts: dict[str, str] = {}
    with tempfile.TemporaryDirectory(prefix="mrsynth-dddmp-") as folder:
        for name, root in roots.items():
            path = os.path.join(folder, f"{name}.dddmp")
            bdd.dump(path, [root])
            texts[name] = Path(path).read_text(encoding="ascii")
    return texts


def file_header(controller: Any, roots: dict[str, Any]) -> dict[str, Any]:
    """The JSON document of a symbolic controller or counterstrategy (``controller`` has
    ``kind``, ``variables``, ``n_inputs``, ``bdd`` and ``meta``): the state bits, their BDD
    variables and order, and ``roots`` as DDDMP texts; the caller adds its own keys."""
    b = controller.bdd
    n = len(controller.variables)
    order = sorted(b.vars, key=b.level_of_var)
    return {"format": FORMAT, "version": VERSION, "kind": controller.kind,
            "variables": list(controller.variables), "n_inputs": controller.n_inputs,
            "bdd_names": {"current": [current_name(k) for k in range(n)],
                          "next": [next_name(k) for k in range(n)]},
            "order": [v for v in order if v in bdd_names(n)], "roots": dump_roots(b, roots),
            "mrsynth": {"meta": controller.meta}}


def write_symbolic(controller: SymbolicController, path: str | os.PathLike) -> None:
    """Write ``controller`` to ``path`` (the JSON header with its DDDMP roots)."""
    roots: dict[str, Any] = {"init": controller.init}
    for j, (rel, goal) in enumerate(zip(controller.relations, controller.goals)):
        roots[f"relation_{j}"] = rel
        roots[f"goal_{j}"] = goal
    doc = file_header(controller, roots)
    doc["goals"] = controller.n_goals
    doc["memory"] = MEMORY
    Path(path).write_text(json.dumps(doc, indent=1, default=str), encoding="utf-8")


def bdd_names(n: int) -> set[str]:
    """The BDD variables of ``n`` state bits, current and next."""
    return {current_name(k) for k in range(n)} | {next_name(k) for k in range(n)}


def is_symbolic_file(path: str | os.PathLike) -> bool:
    """Whether ``path`` is a symbolic controller file (read cheaply: its first bytes)."""
    try:
        with open(path, encoding="utf-8") as fh:
            head = fh.read(200)
    except (OSError, UnicodeDecodeError):
        return False
    return f'"format": "{FORMAT}"' in head


def read_document(path: str | os.PathLike, bitgame: "BitGame | None" = None
                  ) -> tuple[dict[str, Any], tuple[str, ...], int]:
    """The JSON document of a symbolic controller file, checked: ``(doc, variables,
    n_inputs)``.

    Raises
    ------
    StrategyError
        The file is not a symbolic controller file, or not for ``bitgame``'s state bits.
    """
    where = str(path)
    try:
        doc = json.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError) as err:
        raise StrategyError(f"cannot read {where}: {err}") from err
    except json.JSONDecodeError as err:
        raise StrategyError(f"{where}:{err.lineno}:{err.colno}: not JSON: {err.msg}") from None
    if not isinstance(doc, dict) or doc.get("format") != FORMAT:
        raise StrategyError(f"{where}: not a symbolic controller file (no format {FORMAT!r})")
    if doc.get("version") != VERSION:
        raise StrategyError(f"{where}: symbolic controller version {doc.get('version')!r} "
                            f"(this mrsynth reads version {VERSION})")
    try:
        variables = tuple(str(v) for v in doc["variables"])
        n_inputs = int(doc["n_inputs"])
        order = [str(v) for v in doc["order"]]
        if not isinstance(doc["roots"], dict):
            raise TypeError("roots is not an object")
    except (KeyError, TypeError, ValueError) as err:
        raise StrategyError(f"{where}: malformed symbolic controller header ({err})") from None
    if sorted(order) != sorted(bdd_names(len(variables))):
        raise StrategyError(f"{where}: the variable order does not name the "
                            f"{len(variables)} state bits")
    if bitgame is not None and variables != tuple(bitgame.state_bits):
        raise StrategyError(f"{where}: the controller is over other state bits than the game")
    return doc, variables, n_inputs


def load_roots(path: str | os.PathLike, doc: dict[str, Any], names: list[str]
               ) -> tuple[Any, dict[str, Any]]:
    """A new BDD manager in the document's variable order, with the roots ``names`` loaded.

    Raises
    ------
    StrategyError
        A root is missing or not DDDMP.
    """
    from dd import cudd

    where = str(path)
    b = cudd.BDD()
    b.configure(reordering=False)
    b.declare(*[str(v) for v in doc["order"]])
    roots = doc["roots"]
    loaded: dict[str, Any] = {}
    with tempfile.TemporaryDirectory(prefix="mrsynth-dddmp-") as folder:
        for name in names:
            text = roots.get(name)
            if not isinstance(text, str) or not text.startswith(".ver DDDMP"):
                raise StrategyError(f"{where}: root {name} is missing or not DDDMP")
            file = os.path.join(folder, f"{name}.dddmp")
            Path(file).write_text(text, encoding="ascii")
            try:
                (loaded[name],) = b.load(file)
            except (ValueError, RuntimeError, KeyError) as err:
                raise StrategyError(f"{where}: cannot load root {name}: {err}") from None
    return b, loaded


def file_meta(doc: dict[str, Any]) -> dict:
    """The ``meta`` a symbolic controller file records under ``"mrsynth"``."""
    record = doc.get("mrsynth")
    meta = record.get("meta", {}) if isinstance(record, dict) else {}
    return dict(meta) if isinstance(meta, dict) else {}


def read_symbolic(path: str | os.PathLike, bitgame: "BitGame | None" = None
                  ) -> SymbolicController:
    """Read a symbolic strategy file into a new BDD manager.

    Raises
    ------
    StrategyError
        The file is not a symbolic strategy, or not for ``bitgame``'s state bits.
    """
    doc, variables, n_inputs = read_document(path, bitgame)
    if doc.get("kind", "strategy") != "strategy":
        raise StrategyError(f"{path}: a symbolic {doc.get('kind')}, not a strategy")
    try:
        n_goals = int(doc["goals"])
    except (KeyError, TypeError, ValueError) as err:
        raise StrategyError(f"{path}: malformed symbolic controller header ({err})") from None
    names = ["init"] + [f"{p}_{j}" for j in range(n_goals) for p in ("relation", "goal")]
    b, loaded = load_roots(path, doc, names)
    return SymbolicController(variables=variables, n_inputs=n_inputs, bdd=b,
                              relations=[loaded[f"relation_{j}"] for j in range(n_goals)],
                              goals=[loaded[f"goal_{j}"] for j in range(n_goals)],
                              init=loaded["init"], meta=file_meta(doc), kind="strategy",
                              bitgame=bitgame)
