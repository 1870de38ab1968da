"""The OxiDD back end: sets of states as BDDs with complement edges on OxiDD (PyPI ``oxidd``).

The same representation and algorithms as the ``bdd`` back end (:mod:`~mrsynth.solvers.bdd_backend`)
on another BDD engine: every set of states is a BDD over the current copies of the state bits, a
transition formula one over the current and primed copies; the static variable order of
:mod:`~mrsynth.solvers.bdd_order` (each bit beside its primed copy); ``cpre`` by relational products
on the monolithic relations, ``forall x'. rho_e -> exists y'. rho_s & T`` with OxiDD's
``apply_exists`` (conjunction and quantification in one pass); in the inner ``nu X`` the X-free part
of the target is quantified once per call.  Strategies and counterstrategies pick, as the ``bdd``
back end does, the least assignment in the game's bit order, so that both back ends build the same
controllers.

OxiDD (Husung, Dubslaff, Hermanns, Klauck, Klein, TACAS 2024) is a BDD framework in Rust with
concurrent unique tables and apply caches; ``experiments/results/oxidd_engine.md`` measures the
fixpoint 3-5x faster than CUDD on one thread on the same relations and order.  No dynamic
reordering, no partitioned relations and no symbolic controllers (those are ``dd.cudd``-based:
:mod:`~mrsynth.solvers.symbolic_extract`); the synthesis entry point refuses
``controller="symbolic"`` on this back end with a :class:`~mrsynth.errors.SolverError`.

References
----------
N. Husung, C. Dubslaff, H. Hermanns, M. Klauck, F. Klein. OxiDD: A safe, concurrent, modular, and
performant decision diagram framework in Rust. TACAS 2024, LNCS 14572.
R. Bloem, B. Jobstmann, N. Piterman, A. Pnueli, Y. Sa'ar. Synthesis of Reactive(1) designs.
JCSS 78(3):911-938, 2012.
"""

from __future__ import annotations

import logging
import os
from typing import Any, Iterator, Sequence

from oxidd.bcdd import BCDDManager
from oxidd.util import BooleanOperator

from ..errors import SolverError
from ..logic import ast
from ..game.bits import BitGame
from .base import Backend, InSet, State
from .bdd_order import bit_order

log = logging.getLogger(__name__)

_AND = BooleanOperator.AND

#: games of fewer state bits than this run on one thread by default (the pool's start-up and
#: synchronisation cost more than they gain on small BDDs) ...
THREADS_FROM_BITS = 20
#: ... larger ones on the cores this process may use, at most this many
MAX_DEFAULT_THREADS = 2

#: the default apply cache: ``2**(bits - CACHE_BITS_BELOW)`` entries, clamped to these powers
#: of 2 (the cache is allocated at once: 2^22 entries cost 0.1 s on a small game)
CACHE_BITS_BELOW = 2
CACHE_LOG2_RANGE = (18, 22)


def default_threads(bits: int) -> int:
    """OxiDD's worker threads by default for a game of ``bits`` state bits: 1 below
    :data:`THREADS_FROM_BITS`, else the cores this process may use, at most
    :data:`MAX_DEFAULT_THREADS` (``experiments/results/oxidd_options.md``)."""
    if bits < THREADS_FROM_BITS:
        return 1
    try:
        cores = len(os.sched_getaffinity(0))
    except AttributeError:                     # not on Linux
        cores = os.cpu_count() or 1
    return max(1, min(MAX_DEFAULT_THREADS, cores))


def default_cache_size(bits: int) -> int:
    """Apply cache entries by default for a game of ``bits`` state bits: grows with the game,
    ``2**(bits - CACHE_BITS_BELOW)`` within :data:`CACHE_LOG2_RANGE`
    (``experiments/results/oxidd_options.md``)."""
    low, high = CACHE_LOG2_RANGE
    return 1 << max(low, min(high, bits - CACHE_BITS_BELOW))


class OxiddBackend(Backend):
    """Sets of states as BDDs with complement edges on OxiDD.

    Parameters
    ----------
    bitgame
        The game.
    order
        ``"structural"`` (interaction order, see :mod:`~mrsynth.solvers.bdd_order`) or
        ``"declaration"`` (the game's bit order).
    threads
        Worker threads of OxiDD's pool (default :func:`default_threads`).  The answers do not
        depend on it: BDDs are canonical.
    node_capacity
        The most inner BDD nodes the manager may hold (OxiDD's table does not grow past it;
        its memory is taken as nodes are made).
    cache_size
        Entries of OxiDD's apply cache, allocated at once (about 20 bytes each); default
        :func:`default_cache_size` of the game's state bits.
    """

    name = "oxidd"
    description = "BDDs on OxiDD (complement edges): relational products, structural variable order"
    options = {"order": "structural | declaration", "threads": "OxiDD worker threads",
               "node_capacity": "most BDD nodes", "cache_size": "apply cache entries"}

    def __init__(self, bitgame: BitGame, *, order: str = "structural",
                 threads: int | None = None, node_capacity: int = 1 << 24,
                 cache_size: int | None = None) -> None:
        super().__init__(bitgame)
        threads = default_threads(len(bitgame.state_bits)) if threads is None else threads
        if cache_size is None:
            cache_size = default_cache_size(len(bitgame.state_bits))
        if order not in ("structural", "declaration"):
            raise SolverError(f"unknown variable order {order!r} (choose structural or declaration)")
        if int(threads) < 1 or int(node_capacity) < 1 or int(cache_size) < 1:
            raise SolverError("threads, node_capacity and cache_size must be positive")
        self.manager = m = BCDDManager(int(node_capacity), int(cache_size), int(threads))
        bits = bitgame.state_bits
        self._cur = {b: f"v{k}" for k, b in enumerate(bits)}
        self._nxt = {b: f"v{k}'" for k, b in enumerate(bits)}
        declared: list[str] = []
        for b in bit_order(bitgame, structural=order == "structural"):
            declared += [self._cur[b], self._nxt[b]]
        m.add_named_vars(declared)
        self._var = {name: m.var(name) for name in declared}
        self._true, self._false = m.true(), m.false()
        self._cur_names = [self._cur[b] for b in bits]            # state-bit order
        self._cur_levels = [m.name_to_var(name) for name in self._cur_names]
        self._in_names = self._cur_names[: self.n_inputs]
        self._xp_names = [self._nxt[b] for b in bitgame.input_bits]
        self._yp_names = [self._nxt[b] for b in bitgame.output_bits]
        self._subst = self._true.make_substitution(
            [(m.name_to_var(self._cur[b]), self._var[self._nxt[b]]) for b in bits])
        #: per variable, the substitutions setting it to 0 and to 1 (cofactors)
        self._fixers = {name: tuple(self._true.make_substitution([(m.name_to_var(name), c)])
                                    for c in (self._false, self._true)) for name in declared}
        self._cubes: dict[tuple[str, ...], Any] = {}
        self._xp_cube = self._cube(self._xp_names)
        self._yp_cube = self._cube(self._yp_names)
        self._compiled: dict[int, tuple[ast.Formula, Any]] = {}
        self._targets: dict[int, tuple[ast.Formula, Any]] = {}
        self._primed: dict[int, tuple[Any, Any]] = {}
        self._reads_state: dict[int, tuple[ast.Formula, bool]] = {}
        self._counts = {"cpre": 0, "nu_iterations": 0}
        self._last_state: tuple[State | None, Any] = (None, None)
        g = self.game
        self.rho_e = self._conj_all([self._compile(f) for f in ast.split_conjuncts(g.env_safety)])
        self.rho_s = self._conj_all([self._compile(f) for f in ast.split_conjuncts(g.sys_safety)])
        log.info("oxidd game: %d bits, rho_e %d nodes, rho_s %d nodes (order %s, %d threads)",
                 len(bits), self.rho_e.node_count(), self.rho_s.node_count(), order, threads)

    # ------------------------------------------------------------------ formulas -> BDDs
    def _cube(self, names: Sequence[str]) -> Any:
        """The conjunction of the variables ``names`` (what OxiDD quantifies over)."""
        key = tuple(names)
        hit = self._cubes.get(key)
        if hit is None:
            hit = self._true
            for name in names:
                hit = hit & self._var[name]
            self._cubes[key] = hit
        return hit

    def _minterm(self, names: Sequence[str], values: Sequence[int]) -> Any:
        out = self._true
        for name, v in zip(names, values):
            out = out & (self._var[name] if v else ~self._var[name])
        return out

    def _conj_all(self, parts: list[Any]) -> Any:
        out = self._true
        for p in sorted(parts, key=lambda u: u.node_count()):
            out = out & p
        return out

    def _compile(self, f: ast.Formula) -> Any:
        """The BDD of a formula (:class:`InSet` leaves read their sets, primed or not)."""
        return self._translate(f, {})[0]

    def _translate(self, f, memo: dict[int, tuple[Any, bool]]) -> tuple[Any, bool]:
        """(BDD, whether it depends on a set); set-free subformulas are cached for good."""
        key = id(f)
        hit = self._compiled.get(key)
        if hit is not None and hit[0] is f:
            return hit[1], False
        if key in memo:
            return memo[key]
        sets = False
        if isinstance(f, ast.Const):
            u = self._true if f.value else self._false
        elif isinstance(f, ast.Var):
            u = self._var[(self._nxt if f.primed else self._cur)[f.name]]
        elif isinstance(f, InSet):
            u, sets = (self._prime(f.set) if f.primed else f.set), True
        else:
            parts = [self._translate(a, memo) for a in ast.children(f)]
            sets = any(s for _, s in parts)
            args = [u for u, _ in parts]
            if isinstance(f, ast.Not):
                u = ~args[0]
            elif isinstance(f, ast.And):
                u = self._true
                for a in args:
                    u = u & a
            elif isinstance(f, ast.Or):
                u = self._false
                for a in args:
                    u = u | a
            elif isinstance(f, ast.Implies):
                u = args[0].imp(args[1])
            elif isinstance(f, ast.Iff):
                u = args[0].equiv(args[1])
            elif isinstance(f, ast.Xor):
                u = args[0] ^ args[1]
            elif isinstance(f, (ast.AtMostOne, ast.ExactlyOne)):
                none, one = self._true, self._false
                for a in args:
                    one = (one & ~a) | (none & a)
                    none = none & ~a
                u = one if isinstance(f, ast.ExactlyOne) else none | one
            else:
                raise SolverError(f"not a bit-level formula: {f!r}")
        if sets:
            memo[key] = (u, True)
        else:
            self._compiled[key] = (f, u)
        return u, sets

    def _prime(self, u: Any) -> Any:
        """``u`` read in the next step (current bits renamed to their primed copies)."""
        hit = self._primed.get(id(u))
        if hit is not None and hit[0] is u:
            return hit[1]
        if len(self._primed) > 256:
            self._primed.clear()
        v = u.substitute(self._subst)
        self._primed[id(u)] = (u, v)
        return v

    def _target(self, target: ast.Formula) -> Any:
        """The BDD of a strategy-extraction target, cached by the target object."""
        hit = self._targets.get(id(target))
        if hit is not None and hit[0] is target:
            return hit[1]
        if len(self._targets) > 4096:
            self._targets.clear()
        u = self._compile(target)
        self._targets[id(target)] = (target, u)
        return u

    # ------------------------------------------------------------------ relational products
    def _exists(self, names: Sequence[str], u: Any) -> Any:
        return u.exists(self._cube(names)) if names else u

    def _exists_reply(self, t: Any) -> Any:
        """``exists y'. rho_s & t``."""
        return self.rho_s.apply_exists(_AND, t, self._yp_cube)

    def _forall_move(self, r: Any) -> Any:
        """``forall x'. rho_e -> r``."""
        return ~self.rho_e.apply_exists(_AND, ~r, self._xp_cube)

    # ------------------------------------------------------------------ algebra of sets
    def true(self):
        return self._true

    def false(self):
        return self._false

    def from_formula(self, formula):
        return self._compile(formula)

    def conj(self, a, b):
        return a & b

    def disj(self, a, b):
        return a | b

    def neg(self, a):
        return ~a

    def is_empty(self, a) -> bool:
        return not a.satisfiable()

    def equal(self, a, b) -> bool:
        return a == b

    def subset(self, a, b) -> bool:
        return not (a & ~b).satisfiable()

    def cpre(self, target, within=None):
        self._counts["cpre"] += 1
        out = self._forall_move(self._exists_reply(self._compile(target)))
        return out if within is None else out & within

    nu_bound = True

    def nu(self, stable, guard, start, *, family=None, bound=None):
        """``nu X. start & cpre(stable | guard & X')`` with the X-free part quantified once.

        With ``bound``: stop as soon as an iterate is inside ``bound`` and return it (a superset
        of the fixpoint, inside ``bound``).
        """
        fixed = self._compile(stable)
        waiting = self._compile(guard) & ~fixed
        answered_fixed = self._exists_reply(fixed)
        x = start
        while True:
            self._counts["nu_iterations"] += 1
            self._counts["cpre"] += 1
            answered = answered_fixed | self._exists_reply(waiting & self._prime(x))
            x_next = self._forall_move(answered) & x
            if x_next == x or (bound is not None and not (x_next & ~bound).satisfiable()):
                return x_next
            x = x_next

    # ------------------------------------------------------------------ initial conditions
    def initial_inputs(self) -> Iterator[tuple[int, ...]]:
        yield from self._assignments(self._compile(self.game.theta_e), self._in_names)

    def uncovered_initial_input(self, good):
        covered = self._exists(self._cur_names[self.n_inputs:], good)
        bad = self._compile(self.game.theta_e) & ~covered
        return next(self._assignments(bad, self._in_names), None)

    # ------------------------------------------------------------------ explicit queries
    def _assignments(self, u: Any, names: list[str]) -> Iterator[tuple[int, ...]]:
        """The assignments to ``names`` (all of ``u``'s support) in lexicographic order, lazily."""
        if u.satisfiable():
            yield from self._walk(u, names, 0)

    def _walk(self, u: Any, names: list[str], k: int) -> Iterator[tuple[int, ...]]:
        """:meth:`_assignments` of a satisfiable ``u`` over ``names[k:]``: each bit set in turn by
        a substitution made once (cheaper in OxiDD than a conjunction and a quantification)."""
        if k == len(names):
            yield ()
            return
        for value, subst in enumerate(self._fixers[names[k]]):
            sub = u.substitute(subst)
            if sub.satisfiable():
                for tail in self._walk(sub, names, k + 1):
                    yield (value,) + tail

    def _all_assignments(self, u: Any, names: list[str]) -> list[tuple[int, ...]]:
        """The assignments to ``names`` (all of ``u``'s support), sorted: found by walking ``u``'s
        nodes in BDD order (constant-time cofactors), each bit ``u`` skips taken both ways."""
        m = self.manager
        by_level = sorted(range(len(names)), key=lambda k: m.var_to_level(m.name_to_var(names[k])))
        levels = [m.var_to_level(m.name_to_var(names[k])) for k in by_level]
        out: list[tuple[int, ...]] = []
        values = [0] * len(names)
        false = self._false

        def walk(v: Any, i: int) -> None:
            if v == false:
                return
            if i == len(by_level):
                out.append(tuple(values))
                return
            if v.node_level() == levels[i]:
                high, low = v.cofactors()
            else:
                high = low = v
            values[by_level[i]] = 0
            walk(low, i + 1)
            values[by_level[i]] = 1
            walk(high, i + 1)

        try:
            walk(u, 0)
        finally:
            del walk    # a recursive closure is a cycle: freed now, not by the collector
        out.sort()
        return out

    def _state_cube(self, state: State) -> Any:
        """The minterm of the current state (asked for again and again during extraction)."""
        if self._last_state[0] != state:
            self._last_state = (state, self._minterm(self._cur_names, state))
        return self._last_state[1]

    def _at(self, u: Any, state: State, x_next: tuple[int, ...] | None = None) -> Any:
        """``u`` with the current bits set to ``state`` (and x' to ``x_next``)."""
        if not self._cur_names:
            lits, qv = self._true, self._true
        else:
            lits, qv = self._state_cube(state), self._cube(self._cur_names)
        if x_next is not None and self._xp_names:
            lits = lits & self._minterm(self._xp_names, x_next)
            qv = qv & self._xp_cube
        return u.apply_exists(_AND, lits, qv)

    def states(self, a, *, inputs=None) -> Iterator[State]:
        if inputs is not None:
            if self._in_names:
                a = a.apply_exists(_AND, self._minterm(self._in_names, inputs),
                                   self._cube(self._in_names))
            for rest in self._assignments(a, self._cur_names[self.n_inputs:]):
                yield tuple(inputs) + rest
            return
        yield from self._assignments(a, self._cur_names)

    def contains(self, a, state) -> bool:
        # a set of states reads the current bits only: evaluated at the point, no BDD made
        return a.eval(zip(self._cur_levels, map(bool, state)))

    def env_moves(self, state):
        yield from self._assignments(self._at(self.rho_e, state), self._xp_names)

    def sys_replies(self, state, x_next):
        yield from self._assignments(self._at(self.rho_s, state, x_next), self._yp_names)

    def sys_reply(self, state, x_next, target):
        u = self._at(self.rho_s, state, x_next) & self._at(self._target(target), state, x_next)
        return next(self._assignments(u, self._yp_names), None)

    def answer_moves(self, state, options):
        """Every move of ``state`` answered at once (see :meth:`answer_moves_refined`)."""
        return self.answer_moves_refined(state, [(target, ()) for target in options])

    def answer_moves_refined(self, state, options):
        """Every move of ``state`` answered at once, each option's replies narrowed group by group:
        one relational step per option and formula tried, not one query per move."""
        replies = self._at(self.rho_s, state)
        remaining = self._at(self.rho_e, state)
        restricted: dict[int, tuple[ast.Formula, Any]] = {}

        def here(f: ast.Formula) -> Any:
            hit = restricted.get(id(f))
            if hit is None:
                u, reads_state = self._extraction_target(f)
                hit = restricted[id(f)] = (f, self._at(u, state) if reads_state else u)
            return hit[1]

        names = self._xp_names + self._yp_names
        n_x = len(self._xp_names)
        ycube = self._yp_cube
        found = []
        for k, (target, groups) in enumerate(options):
            if not remaining.satisfiable():
                break
            b = replies & here(target) & remaining
            if not b.satisfiable():
                continue
            moves = b.exists(ycube)
            remaining = remaining & ~moves
            for group in groups:
                undecided, chosen = moves, self._false
                for extra in group:
                    if not undecided.satisfiable():
                        break
                    c = b & here(extra) & undecided
                    if not c.satisfiable():
                        continue
                    chosen = chosen | c
                    undecided = undecided & ~c.exists(ycube)
                b = chosen | (b & undecided)
            # one reply per move left: the assignments over x', y' are the (move, reply) pairs
            for bits in self._all_assignments(self._least_replies(b), names):
                found.append((bits[:n_x], bits[n_x:], k))
        found.extend((x, None, None) for x in self._all_assignments(remaining, self._xp_names))
        found.sort(key=lambda t: t[0])
        return found

    def _extraction_target(self, target: ast.Formula) -> tuple[Any, bool]:
        """The BDD of an extraction target and whether it reads the current state (cached by
        the target object, as :meth:`_target`): targets over the next state only are used as
        they are, not restricted to each state."""
        u = self._target(target)
        hit = self._reads_state.get(id(target))
        if hit is None or hit[0] is not target:
            if len(self._reads_state) > 4096:
                self._reads_state.clear()
            reads = bool(self._cur_names) and u.exists(self._cube(self._cur_names)) != u
            hit = self._reads_state[id(target)] = (target, reads)
        return u, hit[1]

    def _least_replies(self, b: Any) -> Any:
        """``b`` (over x', y') with, for every x', only its least y' in the game's bit order."""
        for v in self._yp_names:
            lit = self._var[v]
            can_zero = (b & ~lit).exists(self._yp_cube)
            b = b & (~lit | ~can_zero)
        return b

    def env_choice(self, state, target):
        replies_ok = ~self._at(self.rho_s, state) | self._at(self._target(target), state)
        good = self._at(self.rho_e, state) & replies_ok.forall(self._yp_cube)
        return next(self._assignments(good, self._xp_names), None)

    # ------------------------------------------------------------------ reporting
    def stats(self) -> dict[str, Any]:
        return {"cpre": self._counts["cpre"], "nu_iterations": self._counts["nu_iterations"],
                "bdd_nodes": int(self.manager.num_inner_nodes()),
                "rho_e_nodes": self.rho_e.node_count(), "rho_s_nodes": self.rho_s.node_count()}
