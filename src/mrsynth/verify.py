"""Independent checker of explicit strategies and counterstrategies against a bit-level game.

The checker shares no code with the solvers: it reads the game's formulas, evaluates them on the
strategy's states and edges with the reference semantics :func:`mrsynth.logic.ast.evaluate`, and
enumerates moves with its own three-valued (Kleene) partial evaluator.  It model-checks the
explicit graph, in the spirit of networkx's ``validate_flows``: whatever produced the strategy,
the answer is re-checked from the specification alone.

The game semantics are those of SEMANTICS.md section 1 (slugs' turn order: the environment picks
``x'`` knowing ``(x, y)``, then the system picks ``y'`` knowing ``x'``; a player without a move
allowed by its safety loses; liveness goals are evaluated on transitions).

What is checked
---------------
For a strategy of the system (:func:`verify_strategy`):

1. Initial coverage.  ``FORALL_EXISTS``: every input ``x`` with ``theta_e(x)`` has an initial
   node with inputs ``x``; ``ROBOTICS``: every state satisfying ``theta_e & theta_s`` is an
   initial node.  Every initial node satisfies ``theta_e & theta_s``.
2. Every edge ``s -> t`` satisfies ``rho_e(s, x_t)`` and ``rho_s(s, t)``.
3. From every node, every environment move allowed by ``rho_e`` has exactly one successor with
   those inputs (a node where ``rho_e`` allows nothing needs no successor: the environment is
   stuck and the system wins).
4. Liveness: no cycle meets every environment goal while missing a system goal.

For a counterstrategy of the environment (:func:`verify_counterstrategy`), dually:

1. ``FORALL_EXISTS``: some input ``x`` with ``theta_e(x)`` has an initial node for every ``y``
   with ``theta_s(x, y)`` (``meta['initial_inputs']`` names ``x`` when no such ``y`` exists
   and the initial list is empty); ``ROBOTICS``: some initial node satisfies both initial
   conditions.  Every initial node satisfies ``theta_e & theta_s``.
2. At each node the successors agree on one environment move, and every system reply allowed by
   ``rho_s`` is a successor.  A node without successors must be a dead end for the system: its
   move, kept in ``meta['dead_end_moves'][node_id]``, satisfies ``rho_e`` and leaves the system
   no reply.
3. Every edge satisfies ``rho_e`` and ``rho_s``.
4. Liveness: every cycle meets every environment goal and misses some system goal.

In the liveness checks the edges on which the opponent has already broken its safety (for a
strategy: edges violating ``rho_e``; for a counterstrategy: edges violating ``rho_s``) are left
out: such plays are decided by safety, and those edges are reported by check 2 or 3 anyway.
Every node of the strategy is checked, reachable from an initial node or not.

References
----------
N. Piterman, A. Pnueli, Y. Sa'ar. Synthesis of Reactive(1) Designs. VMCAI 2006.
R. Bloem, B. Jobstmann, N. Piterman, A. Pnueli, Y. Sa'ar. Synthesis of Reactive(1) designs.
JCSS 78(3), 2012.
S. C. Kleene. Introduction to Metamathematics, section 64 (strong three-valued logic), 1952.

Examples
--------
>>> from mrsynth.logic import ast
>>> f = ast.And((ast.Var("a"), ast.Var("b")))
>>> evaluate3(f, {("a", False): True})
>>> evaluate3(f, {("a", False): False})
False
>>> sorted(d[("b", False)] for d in allowed_assignments(f, {("a", False): True}, [("b", False)]))
[True]
"""

from __future__ import annotations

import logging
import time
from collections import defaultdict
from collections.abc import Collection, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from itertools import islice

import networkx as nx

from .errors import SpecError, StrategyError
from .logic import ast
from .game.bits import BitGame
from .game.game import InitSemantics
from .strategy import Strategy

logger = logging.getLogger(__name__)

Key = tuple[str, bool]
"""A variable occurrence: ``(name, primed)``."""

#: How many problems of one kind a report lists before summing up the rest.
DEFAULT_MAX_PER_CHECK = 20
#: How many missing moves (or replies) are named per node.
_MISSING_PER_NODE = 3


# ============================================================================ three-valued logic


def evaluate3(f: ast.Formula, env: Mapping[Key, bool]) -> bool | None:
    """Kleene's strong three-valued value of a bit-level formula under a partial assignment.

    Parameters
    ----------
    f
        A formula made of :class:`~mrsynth.logic.ast.Const`, ``Var``, ``Not``, ``And``, ``Or``,
        ``Implies``, ``Iff``, ``Xor``, ``AtMostOne`` and ``ExactlyOne``.
    env
        ``(name, primed) -> bool`` for the variables whose value is known; the others are unknown.

    Returns
    -------
    bool or None
        ``True`` or ``False`` when every completion of ``env`` gives that value as far as the
        strong Kleene rules can tell, ``None`` (unknown) otherwise.  On a total assignment the
        result equals :func:`mrsynth.logic.ast.evaluate`.

    Raises
    ------
    SpecError
        If ``f`` contains a node that has no place in a bit-level game (integer terms,
        comparisons, robot propositions).
    """
    if isinstance(f, ast.Const):
        return f.value
    if isinstance(f, ast.Var):
        value = env.get((f.name, f.primed))
        return None if value is None else bool(value)
    if isinstance(f, ast.Not):
        value = evaluate3(f.arg, env)
        return None if value is None else not value
    if isinstance(f, ast.And):
        unknown = False
        for a in f.args:
            value = evaluate3(a, env)
            if value is False:
                return False
            unknown |= value is None
        return None if unknown else True
    if isinstance(f, ast.Or):
        unknown = False
        for a in f.args:
            value = evaluate3(a, env)
            if value is True:
                return True
            unknown |= value is None
        return None if unknown else False
    if isinstance(f, ast.Implies):
        left = evaluate3(f.left, env)
        if left is False:
            return True
        right = evaluate3(f.right, env)
        if right is True:
            return True
        if left is True and right is False:
            return False
        return None
    if isinstance(f, (ast.Iff, ast.Xor)):
        left = evaluate3(f.left, env)
        if left is None:
            return None
        right = evaluate3(f.right, env)
        if right is None:
            return None
        return (left == right) if isinstance(f, ast.Iff) else (left != right)
    if isinstance(f, (ast.AtMostOne, ast.ExactlyOne)):
        true = unknown = 0
        for a in f.args:
            value = evaluate3(a, env)
            if value is True:
                true += 1
                if true >= 2:
                    return False
            elif value is None:
                unknown += 1
        if isinstance(f, ast.AtMostOne):
            return True if true + unknown <= 1 else None
        if unknown == 0:
            return true == 1
        return None
    raise SpecError(f"not a bit-level formula: {_text(f)}",
                    expected="Boolean connectives over Boolean variables")


def restrict(f: ast.Formula, env: Mapping[Key, bool]) -> ast.Formula:
    """The residual formula of ``f`` once the variables of ``env`` are fixed.

    The result is a :class:`~mrsynth.logic.ast.Const` exactly when :func:`evaluate3` is not
    ``None`` (the folding follows the strong Kleene rules and nothing more), otherwise a formula
    over the variables ``env`` leaves unknown that agrees with ``f`` on every completion.

    Parameters
    ----------
    f
        A bit-level formula (see :func:`evaluate3`).
    env
        ``(name, primed) -> bool`` for the known variables.

    Raises
    ------
    SpecError
        If ``f`` is not a bit-level formula.
    """
    memo: dict[int, ast.Formula] = {}

    def go(g: ast.Formula) -> ast.Formula:
        # Bit-blasted formulas share sub-formulas; memoize by identity within this one call
        # (dataclass hashing would re-hash whole subtrees).
        key = id(g)
        out = memo.get(key)
        if out is None:
            out = memo[key] = _restrict_node(g, go, env)
        return out

    return go(f)


def _restrict_node(g, go, env: Mapping[Key, bool]) -> ast.Formula:
    if isinstance(g, ast.Const):
        return g
    if isinstance(g, ast.Var):
        value = env.get((g.name, g.primed))
        return g if value is None else (ast.TRUE if value else ast.FALSE)
    if isinstance(g, ast.Not):
        arg = go(g.arg)
        return ast.Const(not arg.value) if isinstance(arg, ast.Const) else (
            g if arg is g.arg else ast.Not(arg))
    if isinstance(g, (ast.And, ast.Or)):
        absorbing = isinstance(g, ast.Or)      # false absorbs a conjunction, true a disjunction
        rest: list[ast.Formula] = []
        for a in g.args:
            r = go(a)
            if isinstance(r, ast.Const):
                if r.value == absorbing:
                    return r
                continue
            rest.append(r)
        if not rest:
            return ast.Const(not absorbing)
        if len(rest) == 1:
            return rest[0]
        return type(g)(tuple(rest))
    if isinstance(g, ast.Implies):
        left, right = go(g.left), go(g.right)
        if isinstance(left, ast.Const):
            return right if left.value else ast.TRUE
        if isinstance(right, ast.Const):
            return ast.TRUE if right.value else ast.Not(left)
        return ast.Implies(left, right)
    if isinstance(g, (ast.Iff, ast.Xor)):
        left, right = go(g.left), go(g.right)
        flip = isinstance(g, ast.Xor)
        if isinstance(left, ast.Const) and isinstance(right, ast.Const):
            return ast.Const((left.value == right.value) != flip)
        if isinstance(left, ast.Const) or isinstance(right, ast.Const):
            const, other = (left, right) if isinstance(left, ast.Const) else (right, left)
            return other if const.value != flip else ast.Not(other)
        return type(g)(left, right)
    if isinstance(g, (ast.AtMostOne, ast.ExactlyOne)):
        true = 0
        unknown: list[ast.Formula] = []
        for a in g.args:
            r = go(a)
            if isinstance(r, ast.Const):
                if r.value:
                    true += 1
                    if true >= 2:
                        return ast.FALSE
            else:
                unknown.append(r)
        if true == 1:
            # Every remaining argument must be false.
            if not unknown:
                return ast.TRUE
            if len(unknown) == 1:
                return ast.Not(unknown[0])
            return ast.And(tuple(ast.Not(u) for u in unknown))
        if isinstance(g, ast.AtMostOne):
            return ast.TRUE if len(unknown) <= 1 else ast.AtMostOne(tuple(unknown))
        if not unknown:
            return ast.FALSE
        return unknown[0] if len(unknown) == 1 else ast.ExactlyOne(tuple(unknown))
    raise SpecError(f"not a bit-level formula: {_text(g)}",
                    expected="Boolean connectives over Boolean variables")


def allowed_assignments(
    formula: ast.Formula,
    fixed: Mapping[Key, bool],
    free: Sequence[Key],
    *,
    exclude: Collection[Sequence[int | bool]] = (),
) -> Iterator[dict[Key, bool]]:
    """Every assignment to ``free`` that, together with ``fixed``, satisfies ``formula``.

    Backtracking over the free bits with the formula partially evaluated (:func:`restrict`,
    strong Kleene folding) at each step: a branch is cut as soon as the formula is definitely
    false, and once it is definitely true the remaining bits are enumerated without evaluation.
    The next bit to branch on is the first one, in the order of ``free``, that the residual
    formula still mentions (bits it does not mention cannot make it false), so that a
    contradiction between two distant bits is found without enumerating the bits between them.
    Nothing is cached between calls.

    Parameters
    ----------
    formula
        A bit-level formula over the keys of ``fixed`` and ``free``.
    fixed
        ``(name, primed) -> bool`` for the known variables.
    free
        The variables to enumerate, as ``(name, primed)``; put related bits next to each other
        (for instance in the order the game declares them) for the best pruning.
    exclude
        Assignments to skip, each a sequence of 0/1 (or bools) in ``free`` order.  A subtree
        whose every completion is excluded is not visited, so that looking for an *uncovered*
        move costs time in the number of covered moves, not in ``2**len(free)``.

    Yields
    ------
    dict
        ``(name, primed) -> bool`` over ``free`` (a fresh dict each time); each satisfying
        assignment once, ``False`` explored before ``True`` on every bit.

    Raises
    ------
    SpecError
        If ``formula`` is not bit-level, or mentions a variable that is neither fixed nor free.
    ValueError
        If a key is both fixed and free, or listed twice in ``free``.
    """
    free = list(free)
    if len(set(free)) != len(free):
        raise ValueError("a free variable is listed twice")
    both = [k for k in free if k in fixed]
    if both:
        raise ValueError(f"variables both fixed and free: {both}")
    covered = list({tuple(bool(b) for b in t) for t in exclude if len(t) == len(free)})
    partial: dict[Key, bool] = {}

    def search(residual: ast.Formula, remaining: tuple[int, ...],
               covered: list[tuple[bool, ...]]) -> Iterator[dict[Key, bool]]:
        if isinstance(residual, ast.Const) and not residual.value:
            return
        if len(covered) == 1 << len(remaining):       # every completion is excluded
            return
        if isinstance(residual, ast.Const):
            if not remaining:
                yield dict(partial)
                return
            index = remaining[0]
        else:
            mentioned = _keys(residual)
            index = next((i for i in remaining if free[i] in mentioned), None)
            if index is None:
                names = sorted(f"{name}'" if primed else name for name, primed in mentioned)
                raise SpecError("formula mentions variables that are neither fixed nor free: "
                                + ", ".join(names))
        rest = tuple(i for i in remaining if i != index)
        key = free[index]
        for value in (False, True):
            below = [t for t in covered if t[index] == value]
            sub = residual if isinstance(residual, ast.Const) else restrict(residual, {key: value})
            partial[key] = value
            yield from search(sub, rest, below)
            del partial[key]

    yield from search(restrict(formula, fixed), tuple(range(len(free))), covered)


def _keys(f: ast.Formula) -> set[Key]:
    """The ``(name, primed)`` pairs of the variables of ``f``, visiting shared nodes once."""
    seen: set[int] = set()
    keys: set[Key] = set()
    stack = [f]
    while stack:
        g = stack.pop()
        if id(g) in seen:
            continue
        seen.add(id(g))
        if isinstance(g, ast.Var):
            keys.add((g.name, g.primed))
        else:
            stack.extend(ast.children(g))
    return keys


# ============================================================================ reports


@dataclass(frozen=True)
class Report:
    """The verdict of the checker.

    Attributes
    ----------
    ok
        ``True`` when no problem was found.
    problems
        Human-readable problems, each naming the node ids and states involved.
    checked
        Counts of what was checked (nodes, edges, environment moves, ...).
    kind
        ``"strategy"`` or ``"counterstrategy"``.
    """

    ok: bool
    problems: tuple[str, ...]
    checked: dict = field(default_factory=dict, hash=False)
    kind: str = "strategy"


def format_report(report: Report) -> str:
    """A multi-line text of ``report`` for the command line.

    Examples
    --------
    >>> print(format_report(Report(True, (), {"nodes": 2, "edges": 3})))
    strategy: OK (nodes=2, edges=3)
    """
    counts = ", ".join(f"{k}={v}" for k, v in report.checked.items())
    if report.ok:
        return f"{report.kind}: OK ({counts})"
    lines = [f"{report.kind}: {len(report.problems)} problem"
             f"{'' if len(report.problems) == 1 else 's'} ({counts})"]
    lines.extend(f"  - {p}" for p in report.problems)
    return "\n".join(lines)


class _Problems:
    """Problems grouped by check, at most ``limit`` listed per check."""

    def __init__(self, limit: int) -> None:
        self.limit = limit
        self.items: list[str] = []
        self.counts: dict[str, int] = defaultdict(int)
        self.open_ended: set[str] = set()

    def add(self, check: str, message: str) -> None:
        self.counts[check] += 1
        if self.counts[check] <= self.limit:
            self.items.append(message)

    def full(self, check: str) -> bool:
        """Whether ``check`` has more problems than are listed; enumerations stop there."""
        return self.counts[check] > self.limit

    def stop(self, check: str) -> None:
        """Note that the enumeration of ``check``'s problems stopped early."""
        self.open_ended.add(check)

    def result(self) -> tuple[str, ...]:
        extra = [f"... and {'at least ' if check in self.open_ended else ''}"
                 f"{c - self.limit} more {check} problems"
                 for check, c in self.counts.items() if c > self.limit]
        return tuple(self.items + extra)


# ============================================================================ the checker


def verify(bitgame: BitGame, strategy: Strategy, *,
           max_per_check: int = DEFAULT_MAX_PER_CHECK) -> Report:
    """Check ``strategy`` against ``bitgame``: :func:`verify_strategy` or
    :func:`verify_counterstrategy` according to ``strategy.kind``.

    Raises
    ------
    StrategyError
        If the kind is unknown or the strategy is over other variables than the game.
    """
    if strategy.kind == "strategy":
        return verify_strategy(bitgame, strategy, max_per_check=max_per_check)
    if strategy.kind == "counterstrategy":
        return verify_counterstrategy(bitgame, strategy, max_per_check=max_per_check)
    raise StrategyError(f"unknown strategy kind {strategy.kind!r} "
                        "(expected 'strategy' or 'counterstrategy')")


def verify_strategy(bitgame: BitGame, strategy: Strategy, *,
                    max_per_check: int = DEFAULT_MAX_PER_CHECK) -> Report:
    """Check that a system strategy wins the game from its initial nodes.

    Parameters
    ----------
    bitgame
        The bit-level game; its ``game`` has Boolean variables only.
    strategy
        A strategy of kind ``"strategy"`` over ``bitgame.state_bits``.
    max_per_check
        How many problems of one kind to list before summing up the rest.

    Returns
    -------
    Report
        ``ok`` and the problems found; a wrong strategy never raises.

    Raises
    ------
    StrategyError
        If the strategy is a counterstrategy or does not fit the game (other variables, another
        number of inputs).
    """
    return _Checker(bitgame, strategy, "strategy", max_per_check).run()


def verify_counterstrategy(bitgame: BitGame, strategy: Strategy, *,
                           max_per_check: int = DEFAULT_MAX_PER_CHECK) -> Report:
    """Check that an environment counterstrategy wins the game against every system.

    Parameters
    ----------
    bitgame
        The bit-level game.
    strategy
        A strategy of kind ``"counterstrategy"`` over ``bitgame.state_bits``.  Its ``meta`` may
        hold ``"initial_inputs"`` (a list of 0/1: the environment's initial input when no
        output satisfies ``theta_s`` for it) and ``"dead_end_moves"`` (``{node_id: [0/1 ...]}``:
        the environment's move at a node where the system then has no reply).
    max_per_check
        How many problems of one kind to list before summing up the rest.

    Returns
    -------
    Report

    Raises
    ------
    StrategyError
        If the strategy is a system strategy or does not fit the game.
    """
    return _Checker(bitgame, strategy, "counterstrategy", max_per_check).run()


class _Checker:
    """One verification run: the parsed graph, the game's formulas and the problems found."""

    def __init__(self, bitgame: BitGame, strategy: Strategy, kind: str, limit: int) -> None:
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
        self.strategy = strategy
        self.kind = kind
        self.game = game
        self.problems = _Problems(limit)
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

    # ------------------------------------------------------------------ driver
    def run(self) -> Report:
        start = time.perf_counter()
        self._parse()
        self._check_initial()
        self._check_edges()
        if self.kind == "strategy":
            self._check_env_moves()
            self._check_strategy_liveness()
        else:
            self._check_replies()
            self._check_counter_liveness()
        problems = self.problems.result()
        logger.debug("verified %s of %d nodes in %.3f s: %d problems", self.kind,
                     len(self.states), time.perf_counter() - start, len(problems))
        return Report(ok=not problems, problems=problems, checked=dict(self.checked),
                      kind=self.kind)

    # ------------------------------------------------------------------ formatting
    def _values(self, bits: Mapping[str, bool], owners: Iterable[str]) -> str:
        owners = set(owners)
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
        for key, node in self.strategy.nodes.items():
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
            te, ts = ast.evaluate(theta_e, env), ast.evaluate(theta_s, env)
            if te and ts:
                good.append(nid)
            else:
                which = " and ".join(n for n, ok in (("theta_e", te), ("theta_s", ts)) if not ok)
                self.problems.add("initial", f"initial {self._node(nid)} violates {which}")
        robotics = self.game.init_semantics is InitSemantics.ROBOTICS
        if self.kind == "strategy":
            if robotics:
                self._initial_robotics_strategy(good)
            else:
                self._initial_forall_exists_strategy(good)
        elif robotics:
            if not good:
                self.problems.add("initial", "no initial node satisfies theta_e & theta_s "
                                  "(robotics initial semantics)")
        else:
            self._initial_forall_exists_counter(good)

    def _initial_forall_exists_strategy(self, good: list[int]) -> None:
        free = [(b, False) for b in self.inputs]
        covered = {self.states[nid][: self.n_in] for nid in good}
        missing = 0
        for x in allowed_assignments(self.game.theta_e, {}, free, exclude=covered):
            if self.problems.full("initial"):
                self.problems.stop("initial")
                break
            missing += 1
            self.problems.add("initial", "no initial node for the initial input "
                              f"{self._values({k[0]: v for k, v in x.items()}, ('env',))} "
                              "(theta_e holds; need a node satisfying theta_e & theta_s)")
        self.checked["initial_inputs"] = len(covered) + missing

    def _initial_robotics_strategy(self, good: list[int]) -> None:
        formula = ast.conj(self.game.theta_e, self.game.theta_s)
        free = [(b, False) for b in self.bits]
        covered = {self.states[nid] for nid in good}
        missing = 0
        for s in allowed_assignments(formula, {}, free, exclude=covered):
            if self.problems.full("initial"):
                self.problems.stop("initial")
                break
            missing += 1
            state = [s[(b, False)] for b in self.bits]
            self.problems.add("initial", f"no initial node for the initial state "
                              f"{self._state_text(state)} (it satisfies theta_e & theta_s; "
                              "robotics initial semantics)")
        self.checked["initial_states"] = len(covered) + missing

    def _initial_forall_exists_counter(self, good: list[int]) -> None:
        candidates: dict[tuple[bool, ...], None] = {}
        given = self.strategy.meta.get("initial_inputs")
        if given is not None:
            x = self._bits_or_problem(given, self.n_in, "meta['initial_inputs']")
            if x is not None:
                candidates[x] = None
        for nid in good:
            candidates[self.states[nid][: self.n_in]] = None
        free = [(b, False) for b in self.outputs]
        notes: list[str] = []
        for x in candidates:
            fixed = {(b, False): v for b, v in zip(self.inputs, x)}
            shown = self._values(dict(zip(self.inputs, x)), ("env",))
            if not ast.evaluate(self.game.theta_e, fixed):
                notes.append(f"input {shown} violates theta_e")
                continue
            covered = {self.states[nid][self.n_in:] for nid in good
                       if self.states[nid][: self.n_in] == x}
            gap = next(allowed_assignments(self.game.theta_s, fixed, free, exclude=covered), None)
            if gap is None:
                self.checked["initial_inputs"] = 1
                return
            y = [gap[k] for k in free]
            notes.append(f"input {shown} lacks an initial node for the output "
                         f"{self._move_text(y, 'sys')}")
        self.checked["initial_inputs"] = len(candidates)
        detail = "; ".join(notes) if notes else "no initial node and no meta['initial_inputs']"
        self.problems.add("initial", "no initial input x with theta_e(x) has an initial node for "
                          f"every output y with theta_s(x, y): {detail}")

    def _bits_or_problem(self, value, width: int, what: str) -> tuple[bool, ...] | None:
        try:
            bits = tuple(value)
        except TypeError:
            bits = ()
        if len(bits) != width or any(b not in (0, 1) for b in bits):
            self.problems.add("structure", f"{what} is {value!r}, expected {width} values 0/1")
            return None
        return tuple(bool(b) for b in bits)

    # ------------------------------------------------------------------ (2) edges
    def _on_edges(self, formula: ast.Formula, edges: Iterable[tuple[int, int]]) -> dict:
        """``formula`` on each edge ``(s, t)``: unprimed variables from ``s``, primed from ``t``.

        Evaluated with the reference semantics :func:`ast.evaluate`, once per distinct pair of
        values of the variables the formula mentions (a local memo: a safety formula that reads
        few current bits is evaluated far fewer times than there are edges).
        """
        mentioned = _keys(formula)
        now = [k for k, b in enumerate(self.bits) if (b, False) in mentioned]
        nxt = [k for k, b in enumerate(self.bits) if (b, True) in mentioned]
        memo: dict[tuple, bool] = {}
        values: dict[tuple[int, int], bool] = {}
        for s, t in edges:
            source, target = self.states[s], self.states[t]
            key = (tuple(source[k] for k in now), tuple(target[k] for k in nxt))
            value = memo.get(key)
            if value is None:
                value = memo[key] = bool(ast.evaluate(formula, {**self.now[s], **self.next[t]}))
            values[(s, t)] = value
        return values

    def _check_edges(self) -> None:
        self.rho_e_ok = self._on_edges(self.game.rho_e, self.edges)
        self.rho_s_ok = self._on_edges(self.game.rho_s, self.edges)
        for s, t in self.edges:
            e_ok, s_ok = self.rho_e_ok[(s, t)], self.rho_s_ok[(s, t)]
            if not e_ok:
                self.problems.add("safety", f"edge {s} -> {t} violates rho_e: from "
                                  f"{self._node(s)} the environment may not move to "
                                  f"{self._move_text(self.states[t][: self.n_in], 'env')}")
            if not s_ok:
                self.problems.add("safety", f"edge {s} -> {t} violates rho_s: from "
                                  f"{self._node(s)} to {self._node(t)}")

    # ------------------------------------------------------------------ (3) strategy: env moves
    def _check_env_moves(self) -> None:
        rho_e = self.game.rho_e
        free = [(b, True) for b in self.inputs]
        moves = 0
        for s in self.states:
            by_move: dict[tuple[bool, ...], list[int]] = defaultdict(list)
            for t in self.succ[s]:
                by_move[self.states[t][: self.n_in]].append(t)
            for move, targets in by_move.items():
                if len(targets) > 1:
                    self.problems.add("env-move", f"{self._node(s)} has {len(targets)} successors "
                                      f"{targets} for the environment move "
                                      f"{self._move_text(move, 'env')} (expected one)")
            moves += sum(1 for t in (ts[0] for ts in by_move.values()) if self.rho_e_ok[(s, t)])
            gaps = allowed_assignments(rho_e, self.now[s], free, exclude=by_move.keys())
            for k, move in enumerate(islice(gaps, _MISSING_PER_NODE + 1)):
                if k == _MISSING_PER_NODE:
                    self.problems.add("env-move", f"{self._node(s)} misses further environment "
                                      f"moves (only the first {_MISSING_PER_NODE} are named)")
                    self.problems.stop("env-move")
                    break
                moves += 1
                self.problems.add("env-move", f"{self._node(s)} has no successor for the "
                                  f"environment move {self._move_text(move, 'env')} "
                                  "allowed by rho_e")
        self.checked["env_moves"] = moves

    # ------------------------------------------------------------------ (3) counter: replies
    def _dead_end_move(self, s: int) -> tuple[bool, ...] | None:
        moves = self.strategy.meta.get("dead_end_moves") or {}
        value = moves.get(s, moves.get(str(s)))
        if value is None:
            return None
        return self._bits_or_problem(value, self.n_in, f"meta['dead_end_moves'][{s}]")

    def _check_replies(self) -> None:
        rho_e, rho_s = self.game.rho_e, self.game.rho_s
        free_out = [(b, True) for b in self.outputs]
        free_in = [(b, True) for b in self.inputs]
        replies = dead_ends = 0
        for s in self.states:
            moves = {self.states[t][: self.n_in] for t in self.succ[s]}
            if len(moves) > 1:
                shown = ", ".join(self._move_text(m, "env") for m in sorted(moves))
                self.problems.add("reply", f"the successors {self.succ[s]} of {self._node(s)} "
                                  f"disagree on the environment's move: {shown}")
                continue
            if moves:
                (move,) = moves
                fixed = {**self.now[s], **{(b, True): v for b, v in zip(self.inputs, move)}}
                covered = {self.states[t][self.n_in:] for t in self.succ[s]}
                replies += sum(1 for t in self.succ[s] if self.rho_s_ok[(s, t)])
                gaps = allowed_assignments(rho_s, fixed, free_out, exclude=covered)
                for k, reply in enumerate(islice(gaps, _MISSING_PER_NODE + 1)):
                    if k == _MISSING_PER_NODE:
                        self.problems.add("reply", f"{self._node(s)} misses further system "
                                          f"replies (only the first {_MISSING_PER_NODE} are named)")
                        self.problems.stop("reply")
                        break
                    replies += 1
                    self.problems.add("reply", f"{self._node(s)}: after the environment move "
                                      f"{self._move_text(move, 'env')} the system reply "
                                      f"{self._move_text(reply, 'sys')} allowed by rho_s has "
                                      "no successor")
                continue
            # No successors: the environment must have a move that leaves the system no reply.
            dead_ends += 1
            move = self._dead_end_move(s)
            if move is None:
                if next(allowed_assignments(rho_e, self.now[s], free_in), None) is None:
                    self.problems.add("dead-end", f"the environment has no move allowed by "
                                      f"rho_e at {self._node(s)} (it loses there)")
                else:
                    self.problems.add("dead-end", f"{self._node(s)} has no successors and "
                                      "meta['dead_end_moves'] gives no environment move for it")
                continue
            fixed = {**self.now[s], **{(b, True): v for b, v in zip(self.inputs, move)}}
            if not ast.evaluate(rho_e, fixed):
                self.problems.add("dead-end", f"the dead-end move {self._move_text(move, 'env')} "
                                  f"at {self._node(s)} violates rho_e")
            reply = next(allowed_assignments(rho_s, fixed, free_out), None)
            if reply is not None:
                self.problems.add("dead-end", f"{self._node(s)} has no successors, but after the "
                                  f"dead-end move {self._move_text(move, 'env')} the system may "
                                  f"reply {self._move_text(reply, 'sys')}")
        self.checked["sys_replies"] = replies
        self.checked["dead_ends"] = dead_ends

    # ------------------------------------------------------------------ (4) liveness
    def _goal_values(self, goals: Sequence[ast.Formula], edges) -> list[dict]:
        return [self._on_edges(goal, edges) for goal in goals]

    @staticmethod
    def _cyclic_components(edges: Iterable[tuple[int, int]]) -> list[tuple[set, list]]:
        """The SCCs of the graph of ``edges`` that contain an edge, with their internal edges."""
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
        if len(source) == len(ours) and k < len(source):
            goal = source[k]
        return f"{label} goal {k} ({_text(goal)})"

    def _witness(self, internal: list[tuple[int, int]], required: list[tuple[int, int]]) -> str:
        """A closed walk along ``internal`` edges through every edge of ``required``, as text."""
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

    def _check_strategy_liveness(self) -> None:
        env_goals, sys_goals = self.game.env_goals, self.game.sys_goals
        live = [e for e in self.edges if self.rho_e_ok[e]]
        je = self._goal_values(env_goals, live)
        js = self._goal_values(sys_goals, live)
        components = 0
        for j, goal in enumerate(sys_goals):
            avoiding = [e for e in live if not js[j][e]]
            for nodes, internal in self._cyclic_components(avoiding):
                components += 1
                meeting = [next((e for e in internal if je[i][e]), None)
                           for i in range(len(env_goals))]
                if all(e is not None for e in meeting):
                    self.problems.add("liveness", f"a cycle avoids {self._goal('system', j, goal)} "
                                      "while the environment meets all its goals: nodes "
                                      f"{self._ids(nodes)}; {self._witness(internal, meeting)}")
        self.checked["cyclic_components"] = components

    def _check_counter_liveness(self) -> None:
        env_goals, sys_goals = self.game.env_goals, self.game.sys_goals
        live = [e for e in self.edges if self.rho_s_ok[e]]
        je = self._goal_values(env_goals, live)
        js = self._goal_values(sys_goals, live)
        components = 0
        for i, goal in enumerate(env_goals):
            avoiding = [e for e in live if not je[i][e]]
            for nodes, internal in self._cyclic_components(avoiding):
                components += 1
                self.problems.add("liveness", "a cycle avoids "
                                  f"{self._goal('environment', i, goal)}: nodes "
                                  f"{self._ids(nodes)}; {self._witness(internal, [])}")
        for nodes, internal in self._cyclic_components(live):
            components += 1
            meeting = [next((e for e in internal if js[j][e]), None) for j in range(len(sys_goals))]
            if all(e is not None for e in meeting):
                self.problems.add("liveness", "a cycle meets every system goal: nodes "
                                  f"{self._ids(nodes)}; {self._witness(internal, meeting)}")
        self.checked["cyclic_components"] = components


def _text(f) -> str:
    """A formula as text, shortened for messages."""
    try:
        text = ast.to_text(f)
    except (TypeError, KeyError):
        text = repr(f)
    return text if len(text) <= 80 else text[:77] + "..."
