"""The BDD back end: sets of states as binary decision diagrams on CUDD (``dd.cudd``).

Every set of states is a BDD over the current copies of the state bits; a transition formula (a
``cpre`` target, the safety relations) is a BDD over the current and the primed copies.  This is
the representation of slugs, omega, Spectra and every fast GR(1) tool; what makes them fast, and
is done here (Firman, Maoz, Ringert 2020 is the checklist):

* a static variable order from the game's structure (:mod:`~mrsynth.solvers.bdd_order`): each
  bit beside its primed copy, interacting variables close; optional dynamic reordering by CUDD's
  group sifting, each bit grouped with its primed copy (``reorder=True``);
* ``cpre`` by relational products: ``exists y'. rho_s & T`` and ``exists x'. rho_e & !R`` with
  ``and_exists`` (conjunction and quantification in one pass of CUDD), on the monolithic
  relations (``relation="monolithic"``, the default: fastest on the robot games measured in
  ``experiments/results/benchmark_backends.md``) or on the conjuncts of rho_e and rho_s clustered
  up to a size bound and scheduled so that each primed variable is quantified right after the last
  cluster that mentions it (``relation="partitioned"``, conjunctive partitioning with early
  quantification);
* in the inner ``nu X``, the part of the target that does not depend on X is quantified once per
  call, not once per iteration; fixpoint recycling, the care set and early detection of
  unrealizability come from :mod:`~mrsynth.solvers.fixpoint`, as for every back end;
* strategies and counterstrategies pick moves from BDDs: the moves of one state are the
  assignments of the relation restricted to that state, and every choice is the least assignment
  in the game's bit order, so that the controllers do not depend on the variable order (and are
  the ones the explicit reference builds).

Falls back to ``dd.autoref`` (the pure-Python BDD package of dd) with a logged warning when
``dd.cudd`` does not import.

References
----------
E. Firman, S. Maoz, J. O. Ringert. Performance heuristics for GR(1) synthesis and related
algorithms. Acta Informatica 57:37-79, 2020.
R. Bloem, B. Jobstmann, N. Piterman, A. Pnueli, Y. Sa'ar. Synthesis of Reactive(1) designs.
JCSS 78(3):911-938, 2012.
R. K. Ranjan, A. Aziz, R. K. Brayton, B. Plessier, C. Pixley. Efficient BDD algorithms for FSM
synthesis and verification. IWLS 1995.
"""

from __future__ import annotations

import itertools
import logging
import operator
import warnings
from typing import Any, Iterator

from ..errors import SolverError
from ..logic import ast
from ..game.bits import BitGame
from .base import Backend, InSet, State
from .bdd_order import bit_order
from .restriction import PartRestriction

log = logging.getLogger(__name__)

try:  # pragma: no cover - which branch runs depends on the installed wheel
    from dd import cudd as _dd

    _and_exists = _dd.and_exists
except ImportError:  # pragma: no cover
    from dd import autoref as _dd

    _and_exists = None
    log.warning("dd.cudd does not import; the bdd back end runs on dd.autoref (pure Python, slower)")

RELATIONS = ("monolithic", "partitioned")

#: rank sets kept primed for the extraction's targets (:meth:`BddBackend._primed_set`)
PRIMED_SETS = 2048
#: extraction targets kept split and compiled (:meth:`BddBackend._extraction_target`), the oldest
#: half dropped when full
SPLIT_TARGETS = 4096


class BddBackend(Backend):
    """Sets of states as BDDs on CUDD.

    Parameters
    ----------
    bitgame
        The game.
    relation
        ``"monolithic"`` (one BDD for rho_e and one for rho_s) or ``"partitioned"`` (clusters of
        conjuncts with early quantification); see the module docstring.
    reorder
        Enable CUDD's dynamic reordering (group sifting, each bit kept beside its primed copy).
    order
        ``"structural"`` (interaction order, see :mod:`~mrsynth.solvers.bdd_order`) or
        ``"declaration"`` (the game's bit order).
    cluster_size
        With ``relation="partitioned"``: the largest cluster (BDD nodes) made by conjoining
        conjuncts.
    cache_size
        Entries of CUDD's computed table (its cache of operation results) at the start;
        ``None``: dd's default (262,144).  CUDD grows it while its hit rate is high.
    """

    name = "bdd"
    description = "BDDs on CUDD (dd.cudd): relational products, structural variable order"
    options = {"relation": "monolithic | partitioned", "reorder": "dynamic reordering (bool)",
               "order": "structural | declaration", "cluster_size": "partition bound (nodes)",
               "cache_size": "CUDD cache entries at the start"}

    def __init__(self, bitgame: BitGame, *, relation: str = "monolithic", reorder: bool = False,
                 order: str = "structural", cluster_size: int = 2000,
                 cache_size: int | None = None) -> None:
        super().__init__(bitgame)
        if relation not in RELATIONS:
            raise SolverError(f"unknown relation form {relation!r} (choose from "
                              f"{', '.join(RELATIONS)})")
        if order not in ("structural", "declaration"):
            raise SolverError(f"unknown variable order {order!r} (choose structural or declaration)")
        self.relation = relation
        self.bdd = _dd.BDD() if cache_size is None or _dd is not _cudd() else \
            _dd.BDD(initial_cache_size=int(cache_size))
        self.bdd.configure(reordering=False)  # dd.cudd turns it on by default; see ``reorder``
        bits = bitgame.state_bits
        self._cur = {b: f"v{k}" for k, b in enumerate(bits)}
        self._nxt = {b: f"v{k}'" for k, b in enumerate(bits)}
        ordered = bit_order(bitgame, structural=order == "structural")
        for b in ordered:
            self.bdd.declare(self._cur[b], self._nxt[b])
        self._cur_names = [self._cur[b] for b in bits]            # state-bit order
        self._in_names = self._cur_names[: self.n_inputs]
        self._xp_names = [self._nxt[b] for b in bitgame.input_bits]
        self._yp_names = [self._nxt[b] for b in bitgame.output_bits]
        self._prime_map = {self._cur[b]: self._nxt[b] for b in bits}
        self._compiled: dict[int, tuple[ast.Formula, Any]] = {}
        self._targets: dict[int, tuple[ast.Formula, Any]] = {}
        self._primed: dict[int, tuple[Any, Any]] = {}
        self._primed_sets: dict[int, tuple[Any, Any]] = {}
        self._split_targets: dict[int, _SplitTarget] = {}
        self._restricted: dict[tuple[int, Any], tuple[ast.Formula, Any]] = {}
        self._cur_set = frozenset(self._cur_names)
        self._counts = {"cpre": 0, "nu_iterations": 0}
        self._last_state: tuple[State | None, dict[str, bool]] = (None, {})
        self._state_cube: tuple[State | None, Any] = (None, None)
        self._replies_at: PartRestriction | None = None  # rho_s state by state, made when first asked
        g = self.game
        self._env_parts = [self._compile(f) for f in ast.split_conjuncts(g.env_safety)]
        self._sys_parts = [self._compile(f) for f in ast.split_conjuncts(g.sys_safety)]
        self.rho_e = self._conj_all(self._env_parts)
        self.rho_s = self._conj_all(self._sys_parts)
        if relation == "partitioned":
            self._sys_schedule = self._schedule(self._sys_parts, self._yp_names, cluster_size)
            self._env_schedule = self._schedule(self._env_parts, self._xp_names, cluster_size)
            # primed variables no cluster mentions: quantified from the target before the clusters
            self._sys_unscheduled = _unscheduled(self._yp_names, self._sys_schedule)
            self._env_unscheduled = _unscheduled(self._xp_names, self._env_schedule)
        if reorder:
            self.bdd.group({self._cur[b]: 2 for b in ordered})
            self.bdd.configure(reordering=True)
        log.info("bdd game: %d bits, rho_e %d nodes, rho_s %d nodes (%s, order %s)", len(bits),
                 self.rho_e.dag_size, self.rho_s.dag_size, relation, order)

    # ------------------------------------------------------------------ formulas -> BDDs
    def _conj_all(self, parts: list[Any]) -> Any:
        out = self.bdd.true
        for p in sorted(parts, key=lambda u: u.dag_size):
            out &= p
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
        b = self.bdd
        sets = False
        if isinstance(f, ast.Const):
            u = b.true if f.value else b.false
        elif isinstance(f, ast.Var):
            u = b.var((self._nxt if f.primed else self._cur)[f.name])
        elif isinstance(f, InSet):
            u, sets = (self._prime(f.set) if f.primed else f.set), True
        else:
            parts = [self._translate(a, memo) for a in ast.children(f)]
            sets = any(s for _, s in parts)
            args = [u for u, _ in parts]
            if isinstance(f, ast.Not):
                u = ~args[0]
            elif isinstance(f, ast.And):
                u = b.true
                for a in args:
                    u &= a
            elif isinstance(f, ast.Or):
                u = b.false
                for a in args:
                    u |= a
            elif isinstance(f, ast.Implies):
                u = ~args[0] | args[1]
            elif isinstance(f, ast.Iff):
                u = b.apply("<=>", args[0], args[1])
            elif isinstance(f, ast.Xor):
                u = b.apply("xor", args[0], args[1])
            elif isinstance(f, (ast.AtMostOne, ast.ExactlyOne)):
                none, one = b.true, b.false
                for a in args:
                    one = (one & ~a) | (none & a)
                    none &= ~a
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
        v = self.bdd.let(self._prime_map, u)
        self._primed[id(u)] = (u, v)
        return v

    def _primed_set(self, u: Any) -> Any:
        """``u`` primed, for an extraction target: cached apart from :meth:`_prime` (whose
        cache the fixpoint's iterates pass through), up to :data:`PRIMED_SETS` sets, the oldest
        half dropped when full: the same rank set (Z, a ``Y`` rank) is the target of many
        (goal, rank, env goal) triples and would otherwise be primed once for each."""
        hit = self._primed_sets.get(id(u))
        if hit is not None and hit[0] is u:
            return hit[1]
        _drop_oldest_half(self._primed_sets, PRIMED_SETS)
        v = self.bdd.let(self._prime_map, u)
        self._primed_sets[id(u)] = (u, v)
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
    def _schedule(self, parts: list[Any], qvars: list[str], bound: int) -> list[tuple[Any, list[str]]]:
        """Clusters of ``parts`` with the variables of ``qvars`` each quantifies (early quantification).

        Conjuncts are taken greedily: next, the one that lets the most variables be quantified
        (those all of whose remaining conjuncts it is) and brings in the fewest new ones; a cluster
        grows while its BDD stays within ``bound`` nodes.
        """
        q = set(qvars)
        supports = [set(p.support) & q for p in parts]
        remaining = list(range(len(parts)))
        ordered: list[int] = []
        seen: set[str] = set()
        while remaining:
            def score(k: int) -> tuple[int, int, int]:
                others = set().union(*(supports[m] for m in remaining if m != k))
                freed = len(supports[k] - others)
                return (-freed, len(supports[k] - seen), k)

            best = min(remaining, key=score)
            remaining.remove(best)
            ordered.append(best)
            seen |= supports[best]
        clusters: list[tuple[Any, set[str]]] = []
        for k in ordered:
            if clusters:
                merged = clusters[-1][0] & parts[k]
                if merged.dag_size <= bound:
                    clusters[-1] = (merged, clusters[-1][1] | supports[k])
                    continue
            clusters.append((parts[k], set(supports[k])))
        last: dict[str, int] = {}
        for c, (_, sup) in enumerate(clusters):
            for v in sup:
                last[v] = c
        schedule = []
        for c, (u, _) in enumerate(clusters):
            schedule.append((u, sorted(v for v in qvars if last.get(v) == c)))
        return schedule

    def _and_exists(self, u: Any, v: Any, qvars: list[str]) -> Any:
        if _and_exists is not None:
            return _and_exists(u, v, qvars)
        return self.bdd.exist(qvars, u & v)  # pragma: no cover

    def _exists_reply(self, t: Any) -> Any:
        """``exists y'. rho_s & t``."""
        if self.relation == "monolithic":
            return self._and_exists(self.rho_s, t, self._yp_names)
        support = t.support
        free = [v for v in self._sys_unscheduled if v in support]
        r = self.bdd.exist(free, t) if free else t
        for cluster, qv in self._sys_schedule:
            r = self._and_exists(r, cluster, qv)
        return r

    def _forall_move(self, r: Any) -> Any:
        """``forall x'. rho_e -> r``."""
        if self.relation == "monolithic":
            return ~self._and_exists(self.rho_e, ~r, self._xp_names)
        bad = ~r
        support = bad.support
        free = [v for v in self._env_unscheduled if v in support]
        if free:
            bad = self.bdd.exist(free, bad)
        for cluster, qv in self._env_schedule:
            bad = self._and_exists(bad, cluster, qv)
        return ~bad

    # ------------------------------------------------------------------ algebra of sets
    def true(self):
        return self.bdd.true

    def false(self):
        return self.bdd.false

    def from_formula(self, formula):
        return self._compile(formula)

    def conj(self, a, b):
        return a & b

    def disj(self, a, b):
        return a | b

    def neg(self, a):
        return ~a

    def is_empty(self, a) -> bool:
        return a == self.bdd.false

    def equal(self, a, b) -> bool:
        return a == b

    def subset(self, a, b) -> bool:
        return (a & ~b) == self.bdd.false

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
        false = self.bdd.false
        while True:
            self._counts["nu_iterations"] += 1
            self._counts["cpre"] += 1
            answered = answered_fixed | self._exists_reply(waiting & self._prime(x))
            x_next = self._forall_move(answered) & x
            if x_next == x or (bound is not None and (x_next & ~bound) == false):
                return x_next
            x = x_next

    # ------------------------------------------------------------------ initial conditions
    def initial_inputs(self) -> Iterator[tuple[int, ...]]:
        yield from self._assignments(self._compile(self.game.theta_e), self._in_names)

    def uncovered_initial_input(self, good):
        outputs = self._cur_names[self.n_inputs:]
        covered = self.bdd.exist(outputs, good) if outputs else good
        bad = self._compile(self.game.theta_e) & ~covered
        return next(self._assignments(bad, self._in_names), None)

    # ------------------------------------------------------------------ explicit queries
    def _assignments(self, u: Any, names: list[str]) -> Iterator[tuple[int, ...]]:
        """The assignments to ``names`` (all of ``u``'s support) in lexicographic order, lazily."""
        if u == self.bdd.false:
            return
        if not names:
            yield ()
            return
        head, rest = names[0], names[1:]
        for value in (False, True):
            sub = self.bdd.let({head: value}, u)
            if sub != self.bdd.false:
                for tail in self._assignments(sub, rest):
                    yield (int(value),) + tail

    def _assign(self, state: State, names: list[str] | None = None) -> dict[str, bool]:
        if names is None:  # the current state: asked for again and again during extraction
            if self._last_state[0] != state:
                self._last_state = (state, {n: bool(v) for n, v in zip(self._cur_names, state)})
            return dict(self._last_state[1])
        return {n: bool(v) for n, v in zip(names, state)}

    def _state_values(self, state: State) -> dict[str, bool]:
        """The current state's assignment, the cached dict itself (not to be changed)."""
        if self._last_state[0] != state:
            self._last_state = (state, {n: bool(v) for n, v in zip(self._cur_names, state)})
        return self._last_state[1]

    def _restrict(self, u: Any, state: State, x_next: tuple[int, ...] | None = None) -> Any:
        values = self._assign(state)
        if x_next is not None:
            values.update(self._assign(x_next, self._xp_names))
        return self._let(values, u)

    def _let(self, values: dict[str, bool], u: Any) -> Any:
        """``u`` with ``values`` substituted (``u`` itself for none: games without inputs)."""
        return self.bdd.let(values, u) if values else u

    def states(self, a, *, inputs=None) -> Iterator[State]:
        if inputs is not None:
            a = self._let(self._assign(inputs, self._in_names), a)
            for rest in self._assignments(a, self._cur_names[self.n_inputs:]):
                yield tuple(inputs) + rest
            return
        yield from self._assignments(a, self._cur_names)

    def contains(self, a, state) -> bool:
        """Whether ``a`` holds in ``state`` whatever its other variables: the state's minterm
        (made once per state) implies ``a``."""
        if not self._cur_names:
            return a == self.bdd.true
        if self._state_cube[0] != state:
            self._state_cube = (state, self.bdd.cube(self._state_values(state)))
        return (self._state_cube[1] & ~a) == self.bdd.false

    def env_moves(self, state):
        yield from self._assignments(self._restrict(self.rho_e, state), self._xp_names)

    def _replies(self, state, x_next: tuple[int, ...] | None = None) -> Any:
        """``rho_s`` restricted to ``state`` (and to the move ``x_next`` when given), conjunct
        cluster by cluster (:class:`~mrsynth.solvers.restriction.PartRestriction`: the same BDD
        as restricting ``rho_s``, made of cached pieces)."""
        if self._replies_at is None:
            self._replies_at = PartRestriction(
                self.bdd, self._sys_parts, {n: k for k, n in enumerate(self._cur_names)})
        u = self._replies_at.at(state)
        return u if x_next is None else self._let(self._assign(x_next, self._xp_names), u)

    def sys_replies(self, state, x_next):
        yield from self._assignments(self._replies(state, x_next), self._yp_names)

    def sys_reply(self, state, x_next, target):
        u = self._replies(state, x_next) & self._restrict(self._target(target), state, x_next)
        return next(self._assignments(u, self._yp_names), None)

    def answer_moves(self, state, options):
        """Every move of ``state`` answered at once: per option, the moves it answers and, for each,
        the least reply (one relational step per option, not one query per move)."""
        return self.answer_moves_refined(state, [(target, ()) for target in options])

    def answer_moves_refined(self, state, options):
        """Every move of ``state`` answered at once, each option's replies narrowed group by group:
        one relational step per option and formula tried, not one query per move.

        Only the conjuncts of a target that read the current state (goals, inertia: small BDDs)
        are restricted to it, not the rank sets over the next state (large; see
        :meth:`_extraction_target`), and they are conjoined last, after the state's few moves.
        Each move of an option gets its least reply (:meth:`_least_reply_per_move`).
        """
        values = self._state_values(state)
        let, true, false, exist = self.bdd.let, self.bdd.true, self.bdd.false, self.bdd.exist
        replies = self._replies(state)
        remaining = let(values, self.rho_e)
        restricted: dict[int, tuple[ast.Formula, Any]] = {}

        def here(f: ast.Formula) -> Any:
            hit = restricted.get(id(f))
            if hit is None:
                split = self._extraction_target(f)
                reading = split.reading
                r = true if reading is None else let(values, reading)
                if r == false:      # the rank sets are not primed for a target empty here
                    u = false
                else:
                    fixed = split.fixed(self)
                    u = fixed if r == true else r if fixed == true else \
                        self._conj_restricted(f, r, fixed)
                hit = restricted[id(f)] = (f, u)
            return hit[1]

        yp = self._yp_names
        found = []
        # the replies to the state's moves (rho_s does not read the state in a task's game:
        # conjoined with the few moves first, the large rank sets last)
        replies &= remaining
        for k, (target, groups) in enumerate(options):
            if remaining == false:
                break
            b = (replies & remaining) & here(target)
            if b == false:
                continue
            moves = exist(yp, b)
            remaining &= ~moves
            for group in groups:
                undecided, chosen = moves, false
                for extra in group:
                    if undecided == false:
                        break
                    c = (b & undecided) & here(extra)
                    if c == false:
                        continue
                    chosen |= c
                    undecided &= ~exist(yp, c)
                b = chosen | (b & undecided)
            found.extend((x, y, k) for x, y in self._least_reply_per_move(b, moves))
        found.extend((x, None, None) for x in self._assignments(remaining, self._xp_names))
        found.sort(key=lambda t: t[0])
        return found

    def _least_reply_per_move(self, b: Any, moves: Any) -> list[tuple[tuple[int, ...],
                                                                        tuple[int, ...]]]:
        """Each move ``x'`` of ``moves`` (``exists y'. b``) with its least reply ``y'`` in ``b``
        (over x', y'; least in the game's bit order: the first output bit at 0 if some reply has
        it, and so on): ``b`` restricted to the move, then one output bit after another at 0
        where that leaves a reply (a few cofactors of a small BDD per move, not a relational
        product per output bit)."""
        let, true, false = self.bdd.let, self.bdd.true, self.bdd.false
        xp, yp = self._xp_names, self._yp_names
        n_y = len(yp)
        out = []
        for x in self._function_minterms(moves, xp):
            c = let(dict(zip(xp, map(bool, x))), b) if xp else b
            ys = [0] * n_y
            for k, v in enumerate(yp):
                if c == true:
                    break
                c0 = let({v: False}, c)
                if c0 == false:
                    ys[k] = 1
                    c = let({v: True}, c)
                else:
                    c = c0
            out.append((x, tuple(ys)))
        return out

    def _extraction_target(self, target: ast.Formula) -> _SplitTarget:
        """An extraction target split in two (:class:`_SplitTarget`): the conjunction of its
        conjuncts that read the current state (goals, inertia: small), compiled at once, and
        that of those that do not (the rank sets, primed: large), made when first asked; cached
        by the target object, as :meth:`_target`.  The target restricted to a state is
        ``fixed & reading|state``: only the small part is restricted, state by state, and a
        target whose small part is false at every state it is asked at never has its rank sets
        primed (an env goal's option at a state where its guard fails)."""
        hit = self._split_targets.get(id(target))
        if hit is not None and hit.target is target:
            return hit
        _drop_oldest_half(self._split_targets, SPLIT_TARGETS)
        sets, reading = [], None
        for part in ast.split_conjuncts([target]):
            if isinstance(part, InSet) and part.primed:
                sets.append((True, part.set))
                continue
            u = self._compile(part)
            if self._cur_set.isdisjoint(u.support):
                sets.append((False, u))     # compiled, already over the next state
            else:
                reading = u if reading is None else reading & u
        split = self._split_targets[id(target)] = _SplitTarget(target, reading, sets)
        return split

    def _conj_restricted(self, target: ast.Formula, r: Any, fixed: Any) -> Any:
        """``r & fixed`` for the restricted reading part ``r`` of ``target``, cached by both:
        ``r`` takes few values over the states (a goal read at a robot's region), while
        ``fixed`` is a large set."""
        key = (id(target), r)
        hit = self._restricted.get(key)
        if hit is not None and hit[0] is target:
            return hit[1]
        if len(self._restricted) > 65536:
            self._restricted.clear()
        u = r & fixed
        self._restricted[key] = (target, u)
        return u

    def _function_minterms(self, u: Any, names: list[str]) -> list[tuple[int, ...]]:
        """Every assignment to ``names`` (which hold ``u``'s support) satisfying ``u``, as bit
        tuples in the order of ``names``, in no particular order: one walk of the BDD's paths,
        a few Python steps per node on a path, not one query per assignment."""
        b = self.bdd
        if u == b.false:
            return []
        level = b.level_of_var
        by_level = sorted(range(len(names)), key=lambda k: level(names[k]))
        levels = [level(names[k]) for k in by_level]
        n = len(levels)
        succ, true, false = b.succ, b.true, b.false
        vals = [0] * n
        found: list[tuple[int, ...]] = []

        def walk(v: Any, flip: bool, i: int) -> None:
            """Extend ``vals[:i]`` by the satisfying suffixes of ``v`` (complemented when
            ``flip``), which is not false."""
            if i == n:
                found.append(tuple(vals))
                return
            lv, low, high = succ(v)
            if lv > levels[i]:   # the variable of level i is free here
                vals[i] = 0
                walk(v, flip, i + 1)
                vals[i] = 1
                walk(v, flip, i + 1)
                return
            flip ^= v.negated
            dead = true if flip else false     # the child pointer that is the false function
            if low != dead:
                vals[i] = 0
                walk(low, flip, i + 1)
            if high != dead:
                vals[i] = 1
                walk(high, flip, i + 1)

        try:
            walk(u, False, 0)
        finally:
            del walk    # a recursive closure is a cycle: holding BDDs, it outlives CUDD's manager
        back = sorted(range(n), key=lambda k: by_level[k])   # level position of each name
        if n == 1:
            return found
        pick = operator.itemgetter(*back)
        return [pick(t) for t in found]

    def env_choice(self, state, target):
        replies_ok = ~self._restrict(self.rho_s, state) | self._restrict(self._target(target), state)
        good = self._restrict(self.rho_e, state) & self.bdd.forall(self._yp_names, replies_ok)
        return next(self._assignments(good, self._xp_names), None)

    # ------------------------------------------------------------------ reporting
    def stats(self) -> dict[str, Any]:
        with warnings.catch_warnings():  # dd warns that the unit of "mem" changed in 0.5.7
            warnings.simplefilter("ignore")
            s = self.bdd.statistics()
        out = {"cpre": self._counts["cpre"], "nu_iterations": self._counts["nu_iterations"],
               "bdd_nodes": int(s.get("n_nodes", 0)), "bdd_peak_nodes": int(s.get("peak_nodes", 0)),
               "rho_e_nodes": self.rho_e.dag_size, "rho_s_nodes": self.rho_s.dag_size}
        if "n_reorderings" in s:
            out["reorderings"] = int(s["n_reorderings"])
        return out


def _cudd():
    """``dd.cudd`` when it imports (the module :data:`_dd` is then), else ``None``."""
    try:
        from dd import cudd
    except ImportError:  # pragma: no cover
        return None
    return cudd


def _unscheduled(qvars: list[str], schedule: list[tuple[Any, list[str]]]) -> list[str]:
    """The variables of ``qvars`` that no cluster of ``schedule`` quantifies."""
    scheduled = {v for _, qv in schedule for v in qv}
    return [v for v in qvars if v not in scheduled]


def _drop_oldest_half(cache: dict, limit: int) -> None:
    """Make room in a cache of at most ``limit`` entries: once full, its oldest half goes
    (dicts keep insertion order)."""
    if len(cache) >= limit:
        for key in list(itertools.islice(cache, limit // 2)):
            del cache[key]


class _SplitTarget:
    """An extraction target of :class:`BddBackend` as its small part over the current state
    (``reading``, ``None`` when no conjunct reads it) and its large part over the next state
    (:meth:`fixed`: the primed rank sets and the compiled conjuncts over the next step, made
    on first use)."""

    __slots__ = ("target", "reading", "_pieces", "_fixed")

    def __init__(self, target: ast.Formula, reading: Any, pieces: list[tuple[bool, Any]]) -> None:
        self.target = target
        self.reading = reading
        self._pieces = pieces   # (a rank set to prime?, BDD), in the target's order
        self._fixed: Any = None

    def fixed(self, b: BddBackend) -> Any:
        """The large part, made with ``b``'s primed-set cache (the back end is not held: a
        cycle through it would keep CUDD's nodes alive past the manager)."""
        if self._fixed is None:
            u = b.bdd.true
            for rank_set, piece in self._pieces:
                u &= b._primed_set(piece) if rank_set else piece
            self._fixed, self._pieces = u, []
        return self._fixed
