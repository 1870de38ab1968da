"""What the strategy and counterstrategy checks share: the parsed graph and its checks of form.

A :class:`Checker` reads the strategy's nodes into states, successor lists and edges (problems of
form are reported, never raised), checks that the initial nodes satisfy both initial conditions
(check 1, the part common to both kinds), evaluates the safety formulas on every edge (check 2)
and finds the cycles the liveness checks look at (check 4).  The kind-specific checks are in
:mod:`.strategy_checks` and :mod:`.counterstrategy_checks`; the numbering is the one of
:mod:`mrsynth.verifier`.  Formulas are compiled once each (:mod:`.compiled`, the verifier's own
compiler) and evaluated on all edges at once; the moves (or replies) of a node are listed at once
from its safety formula when they have at most :data:`~mrsynth.verifier.compiled.MAX_LISTED_BITS`
bits (by the formula's pieces, :class:`~mrsynth.verifier.compiled.Listing`, each piece's values
kept by the few fixed bits it reads, so that a node costs a few look-ups and one array operation
per connective above the pieces), and enumerated with the Kleene search of :mod:`.three_valued`
beyond.
"""

from __future__ import annotations

import logging
import time
from collections import defaultdict
from collections.abc import Iterable, Iterator, Mapping, Sequence
from itertools import islice
from typing import TYPE_CHECKING, Any

from ..controller.strategy import Strategy
from ..errors import StrategyError
from ..game.bits import BitGame
from ..game.game import InitSemantics
from ..game.words import Words
from ..logic import ast
from .compiled import (MAX_LISTED_BITS, Compiled, Listing, assignment_at, compile_formula,
                       index_of)
from .report import Problems, Report
from .three_valued import Key, allowed_assignments, short_text

if TYPE_CHECKING:
    import numpy as np


logger = logging.getLogger(__name__)

#: How many missing moves (or replies) are named per node.
MISSING_PER_NODE = 3

#: Whether a node's moves are listed by the pieces of the formula (the default) or by the whole
#: compiled formula (the tests run the verifier's suite both ways).
LISTING_PIECES = True

#: The checks ask the deadline every this many nodes (or edges, or goals' components).
CHECK_EVERY = 256


class Checker:
    """One verification run: the parsed graph, the game's formulas and the problems found.

    A subclass sets :attr:`kind` and implements the checks that depend on it:
    :meth:`_check_initial_coverage` (the rest of check 1), :meth:`_check_moves` (check 3) and
    :meth:`_check_liveness` (check 4).
    """

    #: The kind of strategy checked: ``"strategy"`` or ``"counterstrategy"``.
    kind: str

    def __init__(self, bitgame: BitGame, strategy: Strategy, limit: int,
                 monitor: Any = None) -> None:
        kind = self.kind
        if strategy.kind != kind:
            raise StrategyError(f"expected a {kind}, got a {strategy.kind}")
        game = bitgame.game
        if not all(v.is_bool for v in game.variables):
            raise StrategyError("the game to check against is not bit-level "
                                "(use BitGame.game from bit_blast)")
        variables = tuple(strategy.variables)
        if variables != bitgame.state_bits:
            missing = sorted(set(bitgame.state_bits) - set(variables))
            extra = sorted(set(variables) - set(bitgame.state_bits))
            detail = []
            if missing:
                detail.append("missing " + ", ".join(missing))
            if extra:
                detail.append("unknown " + ", ".join(extra))
            if not detail:
                detail.append("same bits in another order")
            raise StrategyError("the strategy's variables are not the game's state bits ("
                                + "; ".join(detail) + ")")
        if strategy.n_inputs != len(bitgame.input_bits):
            raise StrategyError(f"the strategy has {strategy.n_inputs} input bits, the game "
                                f"{len(bitgame.input_bits)}")
        self.bitgame = bitgame
        self.words = Words(bitgame)
        self.strategy = strategy
        self.game = game
        self.problems = Problems(limit)
        self.inputs = bitgame.input_bits
        self.outputs = bitgame.output_bits
        self.n_in = len(self.inputs)
        self.bits = bitgame.state_bits
        self.checked: dict[str, int] = {}
        # Parsed graph: valid node states (as bools), de-duplicated successor lists, edges.
        self.states: dict[int, tuple[bool, ...]] = {}
        self.succ: dict[int, list[int]] = {}
        self.edges: list[tuple[int, int]] = []
        self.initial: list[int] = []
        self.now: dict[int, dict[Key, bool]] = {}      # node -> unprimed assignment
        self.next: dict[int, dict[Key, bool]] = {}     # node -> primed assignment
        self.rho_e_ok: dict[tuple[int, int], bool] = {}
        self.rho_s_ok: dict[tuple[int, int], bool] = {}
        self.compiled: dict[int, Compiled] = {}        # id(formula) -> its compiled form
        self.listed: dict[tuple, list[int]] = {}       # memo of _gaps' allowed assignments
        self.listings: dict[tuple, Listing] = {}       # (id(formula), free) -> its listing
        self._matrix = None                            # node states, one row per node
        self._row: dict[int, int] = {}
        self._last_edges: tuple | None = None
        #: the most free bits whose assignments a node's check lists at once
        self.max_listed_bits = MAX_LISTED_BITS
        #: list them by the formula's pieces (:class:`~mrsynth.verifier.compiled.Listing`), not
        #: by the whole compiled formula
        self.listing_pieces = LISTING_PIECES
        #: the deadline: an object with ``check(stage, **info)`` that raises once out of time
        #: (a :class:`mrsynth.solvers.progress.Monitor`), or ``None``
        self.monitor = monitor

    def _tick(self, step: str, done: int = 0, *, every: int = CHECK_EVERY) -> None:
        """Let the monitor see where the check is (``step``, ``done`` items so far) and stop
        the run once out of time; asked every ``every`` items only."""
        if self.monitor is not None and done % every == 0:
            self.monitor.check("verify", step=step, **({"done": done} if done else {}))

    # ------------------------------------------------------------------ driver
    def run(self) -> Report:
        """All the checks, in order; the monitor (if any) is asked between and within them.

        Raises
        ------
        Exception
            Whatever the monitor's ``check`` raises once out of time
            (:class:`~mrsynth.errors.SynthesisTimeout` for a solver's monitor).
        """
        start = time.perf_counter()
        self._tick("reading the strategy")
        self._parse()
        self._tick("initial states")
        self._check_initial()
        self._tick("safety of the edges")
        self._check_edges()
        self._tick("moves")
        self._check_moves()
        self._tick("liveness")
        self._check_liveness()
        problems = self.problems.result()
        logger.debug("verified %s of %d nodes in %.3f s: %d problems", self.kind,
                     len(self.states), time.perf_counter() - start, len(problems))
        return Report(ok=not problems, problems=problems, checked=dict(self.checked),
                      kind=self.kind)

    # ------------------------------------------------------------------ formatting
    def _values(self, bits: Mapping[str, bool], owners: Iterable[str]) -> str:
        owners = set(owners)
        if self.words.from_task:
            return self.words.bits_text(bits, tuple(owners))
        parts = []
        for lay in self.bitgame.layouts:
            if lay.variable.owner not in owners or not all(b in bits for b in lay.bits):
                continue
            value = lay.decode(bits)
            dom = lay.variable.domain
            if value is None:
                shown = "?(" + "".join("1" if bits[b] else "0" for b in lay.bits) + ")"
            elif dom is None:
                shown = "1" if value else "0"
            else:
                shown = str(dom.label(value))
            parts.append(f"{lay.variable.name}={shown}")
        return "{" + ", ".join(parts) + "}"

    def _broken(self, part: str, env: Mapping[Key, bool], limit: int = 3) -> str:
        """``part`` and the lines of it that ``env`` falsifies, as the task (or the file) says
        them: ``sys_safety (task.yaml:13: robot1.glass' -> robot1.heading(r2)')``."""
        formulas = getattr(self.game, part)
        source = getattr(self.bitgame.source, part)
        offset = len(formulas) - len(source)
        lines = []
        for k, formula in enumerate(formulas):
            if ast.evaluate(formula, env):
                continue
            if k < offset:    # a range (or exactly-one) constraint of bit-blasting
                bits = {name for name, _ in ast.variables(formula)}
                owners = [self.words.name(lay.variable.name) for lay in self.bitgame.layouts
                          if bits & set(lay.bits)]
                lines.append(f"the range of {', '.join(owners) or 'a variable'}")
            else:
                lines.append(self.words.where(part, k - offset, source[k - offset]))
        if not lines:
            return part
        shown = "; ".join(lines[:limit]) + (f"; and {len(lines) - limit} more"
                                            if len(lines) > limit else "")
        return f"{part} ({shown})"

    def _state_text(self, state: Sequence[bool]) -> str:
        return self._values(dict(zip(self.bits, state)), ("env", "sys"))

    def _node(self, nid: int) -> str:
        return f"node {nid} {self._state_text(self.states[nid])}"

    def _move_text(self, move: Mapping[Key, bool] | Sequence[bool], owner: str) -> str:
        names = self.inputs if owner == "env" else self.outputs
        if isinstance(move, Mapping):
            bits = {name: move[(name, True)] for name in names}
        else:
            bits = dict(zip(names, move))
        return self._values(bits, (owner,))

    # ------------------------------------------------------------------ parsing
    def _parse(self) -> None:
        width = len(self.bits)
        for count, (key, node) in enumerate(self.strategy.nodes.items(), 1):
            self._tick("reading the strategy", count)
            if node.id != key:
                self.problems.add("structure", f"node stored under id {key} calls itself {node.id}")
            state = tuple(node.state)
            if len(state) != width or any(b not in (0, 1) for b in state):
                self.problems.add("structure", f"node {key} has state {list(state)}, expected "
                                  f"{width} values 0/1 over {', '.join(self.bits)}")
                continue
            self.states[key] = tuple(bool(b) for b in state)
        for key in self.states:
            seen: list[int] = []
            for t in self.strategy.nodes[key].successors:
                if t not in self.strategy.nodes:
                    self.problems.add("structure", f"node {key} has a successor {t} that "
                                      "does not exist")
                elif t in self.states and t not in seen:
                    seen.append(t)
            self.succ[key] = seen
            self.edges.extend((key, t) for t in seen)
        for nid in dict.fromkeys(self.strategy.initial):
            if nid not in self.strategy.nodes:
                self.problems.add("structure", f"initial node {nid} does not exist")
            elif nid in self.states:
                self.initial.append(nid)
        for nid, state in self.states.items():
            self.now[nid] = {(b, False): v for b, v in zip(self.bits, state)}
            self.next[nid] = {(b, True): v for b, v in zip(self.bits, state)}
        reachable = set(self.initial)
        stack = list(self.initial)
        while stack:
            for t in self.succ[stack.pop()]:
                if t not in reachable:
                    reachable.add(t)
                    stack.append(t)
        self.checked.update(nodes=len(self.states), edges=len(self.edges),
                            initial_nodes=len(self.initial),
                            unreachable_nodes=len(self.states) - len(reachable))

    # ------------------------------------------------------------------ (1) initial states
    def _check_initial(self) -> None:
        theta_e, theta_s = self.game.theta_e, self.game.theta_s
        good: list[int] = []
        for nid in self.initial:
            env = self.now[nid]
            te, ts = self._holds(theta_e, env), self._holds(theta_s, env)
            if te and ts:
                good.append(nid)
            else:
                which = " and ".join(self._broken(n, env) for n, ok
                                     in (("env_init", te), ("sys_init", ts)) if not ok)
                self.problems.add("initial", f"initial {self._node(nid)} violates {which}")
        self._check_initial_coverage(good, robotics=self.game.init_semantics
                                     is InitSemantics.ROBOTICS)

    def _check_initial_coverage(self, good: list[int], *, robotics: bool) -> None:
        """Check 1 beyond the initial nodes themselves: are there enough of them?

        ``good`` lists the initial nodes that satisfy ``theta_e & theta_s``; ``robotics`` is
        whether the game has the robotics initial semantics.
        """
        raise NotImplementedError

    def _bits_or_problem(self, value, width: int, what: str) -> tuple[bool, ...] | None:
        try:
            bits = tuple(value)
        except TypeError:
            bits = ()
        if len(bits) != width or any(b not in (0, 1) for b in bits):
            self.problems.add("structure", f"{what} is {value!r}, expected {width} values 0/1")
            return None
        return tuple(bool(b) for b in bits)

    # ------------------------------------------------------------------ (3) missing successors
    def _named_gaps(self, check: str, gaps: Iterator, node: int, what: str) -> Iterator:
        """The first :data:`MISSING_PER_NODE` of ``gaps`` (the moves, or replies, that have no
        successor at ``node``); when there are more, one problem of ``check`` says so and the
        enumeration of ``check`` is marked as stopped early."""
        for k, gap in enumerate(islice(gaps, MISSING_PER_NODE + 1)):
            if k == MISSING_PER_NODE:
                self.problems.add(check, f"{self._node(node)} misses further {what} "
                                  f"(only the first {MISSING_PER_NODE} are named)")
                self.problems.stop(check)
                return
            yield gap

    # ------------------------------------------------------------------ (2) edges
    def _compiled(self, formula: ast.Formula) -> Compiled:
        """``formula`` compiled, once per run."""
        out = self.compiled.get(id(formula))
        if out is None or out.formula is not formula:
            out = self.compiled[id(formula)] = compile_formula(formula)
        return out

    def _on_edges(self, formula: ast.Formula, edges: Iterable[tuple[int, int]]) -> dict:
        """``formula`` on each edge ``(s, t)``: unprimed variables from ``s``, primed from ``t``.

        Compiled once (:mod:`.compiled`) and evaluated on all edges at once, each variable a
        column of the edges' source or target states.
        """
        edges = list(edges)
        self._tick("compiling formulas")
        compiled = self._compiled(formula)
        self._tick("evaluating formulas on the edges")
        position = {b: k for k, b in enumerate(self.bits)}
        missing = [k for k in compiled.keys if k[0] not in position]
        if missing:
            raise StrategyError("formula mentions variables that are not state bits: "
                                + ", ".join(sorted(f"{n}'" if p else n for n, p in missing)))
        source, target = self._edge_states(edges)
        columns = {(b, primed): (target if primed else source)[:, position[b]]
                   for b, primed in compiled.keys}
        return dict(zip(edges, compiled.on_columns(columns, len(edges)).tolist()))

    def _edge_states(self, edges: list[tuple[int, int]]) -> tuple[np.ndarray, np.ndarray]:
        """The states at the sources and at the targets of ``edges``, one row per edge (the
        last list asked for is kept: the checks ask for the same edges formula after formula)."""
        import numpy as np

        if self._last_edges is not None and self._last_edges[0] == edges:
            return self._last_edges[1]
        if self._matrix is None:
            self._row = {nid: k for k, nid in enumerate(self.states)}
            self._matrix = np.array(list(self.states.values()), dtype=bool).reshape(
                len(self.states), len(self.bits))
        row = self._row
        heads = np.fromiter((row[s] for s, _ in edges), dtype=np.int64, count=len(edges))
        tails = np.fromiter((row[t] for _, t in edges), dtype=np.int64, count=len(edges))
        out = (self._matrix[heads], self._matrix[tails])
        self._last_edges = (edges, out)
        return out

    def _holds(self, formula: ast.Formula, values: Mapping[Key, bool]) -> bool:
        """``formula`` under ``values``, which give every variable it mentions (compiled)."""
        return bool(self._compiled(formula)(values))

    def _gaps(self, formula: ast.Formula, fixed: Mapping[Key, bool], free: Sequence[Key],
              exclude: Iterable[Sequence[bool]]) -> Iterator[dict[Key, bool]]:
        """The assignments of ``free`` that satisfy ``formula`` with ``fixed``, except those of
        ``exclude`` (in ``free`` order).

        Listed at once, memoised by the fixed bits the formula reads, when ``free`` has at most
        :attr:`max_listed_bits` bits (in the order of the assignments read as binary words, the
        first free bit the most significant): by the formula's
        :class:`~mrsynth.verifier.compiled.Listing` (its pieces' values kept by the fixed bits
        each reads), or, with :attr:`listing_pieces` off, by the whole compiled formula; else
        enumerated with the Kleene search
        :func:`~mrsynth.verifier.three_valued.allowed_assignments`, which skips the subtrees
        ``exclude`` covers.
        """
        free = list(free)
        if len(free) > self.max_listed_bits:
            yield from allowed_assignments(formula, fixed, free, exclude=list(exclude))
            return
        compiled = self._compiled(formula)
        reads = tuple(k for k in compiled.keys if k in fixed)
        memo_key = (id(formula), tuple(free), reads, tuple(fixed[k] for k in reads))
        allowed = self.listed.get(memo_key)
        if allowed is None and self.listing_pieces:
            listing = self.listings.get(memo_key[:2])
            if listing is None:
                listing = self.listings[memo_key[:2]] = Listing(formula, free)
            allowed = self.listed[memo_key] = listing.allowed(fixed).tolist()
        elif allowed is None:
            allowed = self.listed[memo_key] = compiled.allowed(
                {k: fixed[k] for k in reads}, free).tolist()
        covered = {index_of(t) for t in exclude if len(t) == len(free)}
        for index in allowed:
            if index not in covered:
                yield assignment_at(index, free)

    def _check_edges(self) -> None:
        self.rho_e_ok = self._on_edges(self.game.rho_e, self.edges)
        self.rho_s_ok = self._on_edges(self.game.rho_s, self.edges)
        for count, (s, t) in enumerate(self.edges, 1):
            self._tick("safety of the edges", count, every=4 * CHECK_EVERY)
            e_ok, s_ok = self.rho_e_ok[(s, t)], self.rho_s_ok[(s, t)]
            if not e_ok:
                broken = self._broken("env_safety", {**self.now[s], **self.next[t]})
                self.problems.add("safety", f"edge {s} -> {t} violates {broken}: from "
                                  f"{self._node(s)} the environment may not move to "
                                  f"{self._move_text(self.states[t][: self.n_in], 'env')}")
            if not s_ok:
                broken = self._broken("sys_safety", {**self.now[s], **self.next[t]})
                self.problems.add("safety", f"edge {s} -> {t} violates {broken}: from "
                                  f"{self._node(s)} to {self._node(t)}")

    # ------------------------------------------------------------------ (4) liveness
    def _goal_values(self, goals: Sequence[ast.Formula], edges) -> list[dict]:
        return [self._on_edges(goal, edges) for goal in goals]

    @staticmethod
    def _cyclic_components(edges: Iterable[tuple[int, int]]) -> list[tuple[set, list]]:
        """The SCCs of the graph of ``edges`` that contain an edge, with their internal edges."""
        import networkx as nx

        edges = list(edges)
        graph = nx.DiGraph(edges)
        component: dict[int, int] = {}
        sccs = list(nx.strongly_connected_components(graph))
        for k, scc in enumerate(sccs):
            for v in scc:
                component[v] = k
        internal: dict[int, list] = defaultdict(list)
        for s, t in edges:
            if component[s] == component[t]:
                internal[component[s]].append((s, t))
        return [(sccs[k], internal[k]) for k in sorted(internal)]

    def _ids(self, nodes: Iterable[int], limit: int = 12) -> str:
        ordered = sorted(nodes)
        text = ", ".join(str(n) for n in ordered[:limit])
        return text + (f", ... ({len(ordered)} nodes)" if len(ordered) > limit else "")

    def _goal(self, label: str, k: int, goal: ast.Formula) -> str:
        """``system goal k (text)``, in the source game's words where bit-blasting kept them."""
        source = (self.bitgame.source.sys_liveness if label == "system"
                  else self.bitgame.source.env_liveness)
        ours = self.game.sys_liveness if label == "system" else self.game.env_liveness
        part = "sys_liveness" if label == "system" else "env_liveness"
        if len(source) == len(ours) and k < len(source):
            if self.words.from_task or self.words.line(part, k) is not None:
                return f"{label} goal G{k + 1} ({self.words.where(part, k, source[k])})"
            return f"{label} goal G{k + 1} ({short_text(source[k])})"
        return f"{label} goal G{k + 1} ({short_text(goal)})"

    def _witness(self, internal: list[tuple[int, int]], required: list[tuple[int, int]]) -> str:
        """A closed walk along ``internal`` edges through every edge of ``required``, as text."""
        import networkx as nx

        graph = nx.DiGraph(internal)
        required = list(dict.fromkeys(required)) or internal[:1]
        start = required[0][0]
        walk, here = [start], start
        for s, t in required:
            walk.extend(nx.shortest_path(graph, here, s)[1:])
            walk.append(t)
            here = t
        walk.extend(nx.shortest_path(graph, here, start)[1:])
        shown = walk if len(walk) <= 13 else walk[:12] + ["..."] + walk[-1:]
        states = "; ".join(self._node(n) for n in list(dict.fromkeys(walk))[:3])
        return f"for instance {' -> '.join(str(n) for n in shown)} with {states}"

    def _live_goal_values(self, safe: Mapping[tuple[int, int], bool]
                          ) -> tuple[list[tuple[int, int]], list[dict], list[dict]]:
        """The edges kept by the liveness check and every goal's value on each of them.

        ``safe`` is the opponent's safety on each edge (``rho_e`` for a strategy, ``rho_s`` for
        a counterstrategy): an edge where it is broken is decided by safety and left out.
        Returns the kept edges, the environment goals' values and the system goals' values.
        """
        live = [e for e in self.edges if safe[e]]
        return (live, self._goal_values(self.game.env_goals, live),
                self._goal_values(self.game.sys_goals, live))

    def _cycles_avoiding(self, goals: Sequence[ast.Formula], values: list[dict],
                         live: list[tuple[int, int]]
                         ) -> Iterator[tuple[int, ast.Formula, set, list[tuple[int, int]]]]:
        """For each goal ``k``, the cyclic components of the ``live`` edges on which goal ``k``
        does not hold (``values[k]``): ``(k, goal, nodes, internal edges)``."""
        for k, goal in enumerate(goals):
            self._tick("liveness", k + 1, every=1)
            avoiding = [e for e in live if not values[k][e]]
            for nodes, internal in self._cyclic_components(avoiding):
                yield k, goal, nodes, internal

    @staticmethod
    def _edge_masks(values: list[dict], edges: Sequence[tuple[int, int]]) -> dict:
        """Per edge, the goals of ``values`` (one dict per goal) that hold on it, as a bit mask
        (bit ``k`` for goal ``k``)."""
        masks = dict.fromkeys(edges, 0)
        for k, value in enumerate(values):
            bit = 1 << k
            for e in edges:
                if value[e]:
                    masks[e] |= bit
        return masks

    @staticmethod
    def _meeting(internal: list[tuple[int, int]], values: list[dict]
                 ) -> list[tuple[int, int] | None]:
        """For each goal, the first internal edge on which it holds (``None`` if there is none)."""
        return [next((e for e in internal if v[e]), None) for v in values]

    # ------------------------------------------------------------------ (3), (4): by kind
    def _check_moves(self) -> None:
        """Check 3: the successors of every node answer the opponent's moves."""
        raise NotImplementedError

    def _check_liveness(self) -> None:
        """Check 4: the cycles of the strategy are won by its owner."""
        raise NotImplementedError
