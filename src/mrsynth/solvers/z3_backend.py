"""The SMT back end: sets as z3 Boolean terms over the state bits.

A set of states is a z3 term over the current-state constants; a set read in the next step is the
same term with :func:`z3.substitute` onto the next-state constants (built once per set).  Two ways
to compute ``cpre``, chosen with ``cpre_method``:

``cegar`` (default)
    The counterexample-guided cube learning of :mod:`mrsynth.solvers.cegar` on three incremental
    z3 solvers; sets become ``within & /\\_k !cube_k``.
``qe``
    ``forall x'. rho_e -> exists y'. rho_s & T`` handed to z3's quantifier-elimination tactic
    (``qe``, then ``simplify``); the result is the quantifier-free term z3 returns.

Terms are built once and reused: every term that reaches a solver gets one indicator constant per
solver, defined the first time it is needed, and queries are asked under assumptions.

With ``z3_ints`` every binary-encoded integer variable is one z3 bit-vector (now and next) holding
its offset from the domain's lower end, and each of its bits is the term ``Extract(k, k, v) == 1``
(the same state space as the bits: the range constraints stay the game's); a cube atom "v has
its value" (``cube_terms``) is then the single equality ``v == offset``, and cubes are removed as
such, so z3 reasons on the variables' values rather than on Boolean constants.
"""

from __future__ import annotations

import itertools
import logging
from typing import Any

import z3

from ..errors import SolverError
from ..logic import ast
from .base import InSet
from .cegar import CegarBackend
from .z3_terms import to_z3

log = logging.getLogger(__name__)

CPRE_METHODS = ("cegar", "qe")

#: z3's solver for the CEGAR queries: ``sat`` (``SolverFor("QF_FD")``, z3's incremental SAT solver,
#: for finite-domain problems) or ``smt`` (the default ``Solver()``, which answers queries under
#: assumptions with its SMT core)
Z3_SOLVERS = ("sat", "smt")


class _NotInVectors(Exception):
    """A source formula that ``z3_ints`` does not compile (a one-hot or negative integer)."""


class Z3Backend(CegarBackend):
    """SMT back end (z3): term sets, cpre by CEGAR on z3 solvers or by z3's quantifier elimination.

    Parameters
    ----------
    bitgame
        The game.
    cpre_method
        ``cegar`` or ``qe`` (see the module docstring).
    z3_solver
        :data:`Z3_SOLVERS`: which z3 solver answers the CEGAR queries.
    **cegar_options
        See :class:`~mrsynth.solvers.cegar.CegarBackend`.
    """

    name = "z3"
    description = "SMT (z3): term sets; cpre by cube learning on z3 solvers or z3 quantifier elimination"
    options = {**CegarBackend.options, "cpre_method": "cegar (default) or qe",
               "z3_solver": "smt (the general Solver(), default) or sat (z3's incremental SAT "
                            "solver, SolverFor('QF_FD'): measured no faster)",
               "z3_ints": "binary integer variables as z3 bit-vectors, their bits as extracts, "
                          "variable atoms of cubes as equalities (default: False)",
               "z3_core_minimize": "z3's core.minimize: smaller unsatisfiable cores, so smaller "
                                   "learned cubes (default: False)"}

    def __init__(self, bitgame, *, cpre_method: str = "cegar", z3_solver: str = "smt",
                 z3_ints: bool = False, z3_core_minimize: bool = False,
                 **cegar_options) -> None:
        if cpre_method not in CPRE_METHODS:
            raise SolverError(f"unknown cpre method {cpre_method!r} (choose from {', '.join(CPRE_METHODS)})")
        if z3_ints and cpre_method != "cegar":
            raise SolverError("z3_ints needs cpre_method 'cegar'")
        super().__init__(bitgame, **cegar_options)
        self.cpre_method = cpre_method
        self.ctx = z3.Context()
        self.z3_ints = z3_ints
        #: per state bit held in a bit-vector: (the variable's index in ``_var_groups``, the bit)
        self._in_vector: dict[str, tuple[int, int]] = {}
        #: per index in ``_var_groups``: the bit-vectors (now, next) of a binary integer variable
        self._vectors: dict[int, tuple[Any, Any]] = {}
        if z3_ints:
            for k, (lay, _) in enumerate(self._var_groups):
                if lay.variable.is_bool or lay.encoding != "binary":
                    continue
                w = len(lay.bits)
                self._vectors[k] = (z3.BitVec(lay.variable.name, w, self.ctx),
                                    z3.BitVec(lay.variable.name + "'", w, self.ctx))
                for j, b in enumerate(lay.bits):
                    self._in_vector[b] = (k, j)
        one = z3.BitVecVal(1, 1, self.ctx)

        def bit(n: str, primed: bool):
            if n in self._in_vector:
                k, j = self._in_vector[n]
                return z3.Extract(j, j, self._vectors[k][primed]) == one
            return z3.Bool(n + "'" * primed, self.ctx)

        self._sources: dict[int, tuple[Any, Any]] | None = None
        self._group_of = {lay.variable.name: k for k, (lay, _) in enumerate(self._var_groups)}
        self.cur = {n: bit(n, False) for n in self.names}
        self.nxt = {n: bit(n, True) for n in self.names}
        plain = [n for n in self.names if n not in self._in_vector]
        self._prime_pairs = ([(self.cur[n], self.nxt[n]) for n in plain]
                             + [pair for pair in self._vectors.values()])
        self._decls = {False: {n: self.cur[n].decl() for n in plain},
                       True: {n: self.nxt[n].decl() for n in plain}}
        self._negations: dict[int, tuple[Any, Any]] = {}
        if z3_solver not in Z3_SOLVERS:
            raise SolverError(f"unknown z3 solver {z3_solver!r} (choose from {', '.join(Z3_SOLVERS)})")
        self.solvers = {role: (z3.SolverFor("QF_FD", ctx=self.ctx) if z3_solver == "sat"
                               else z3.Solver(ctx=self.ctx)) for role in ("env", "sys", "sets")}
        if z3_core_minimize:
            for solver in self.solvers.values():
                solver.set("core.minimize", True)
        self._indicators: dict[str, dict[int, tuple[Any, Any]]] = {r: {} for r in self.solvers}
        self._primed: dict[int, tuple[Any, Any]] = {}
        self._fresh_ids = itertools.count()
        self._true = z3.BoolVal(True, self.ctx)
        self._false = z3.BoolVal(False, self.ctx)

    # ------------------------------------------------------------------ formulas -> terms
    def compile(self, f: Any) -> z3.BoolRef:
        if self.z3_ints:
            hit = self._source_terms().get(id(f))
            if hit is not None and hit[0] is f:
                return hit[1]
        return to_z3(f, self._var, self.ctx, leaf=self._in_set)

    def _source_terms(self) -> dict[int, tuple[Any, Any]]:
        """With ``z3_ints``: rho_e, rho_s and the goals compiled from the source game's
        formulas, integer comparisons as bit-vector (dis)equalities and comparisons rather than
        as the bit-blasted value tables (by ``id`` of the bit-level formula, held)."""
        if self._sources is not None:
            return self._sources
        self._sources = {}
        src, game = self.bitgame.source, self.game
        width = 3 + max([len(lay.bits) for lay, _ in self._var_groups] +
                        [lay.variable.domain.hi.bit_length() for lay, _ in self._var_groups
                         if not lay.variable.is_bool] + [1])

        def integer(t):
            if isinstance(t, ast.IntConst):
                if not 0 <= t.value < 1 << (width - 2):
                    raise _NotInVectors
                return z3.BitVecVal(t.value, width, self.ctx)
            lay = self.bitgame.layout(t.name)
            dom = lay.variable.domain
            if dom is None or dom.lo < 0:
                raise _NotInVectors
            if not lay.bits:  # one value
                return z3.BitVecVal(dom.lo, width, self.ctx)
            k = self._group_of[t.name]
            if k not in self._vectors:  # one-hot
                raise _NotInVectors
            v = self._vectors[k][t.primed]
            return z3.ZeroExt(width - v.size(), v) + z3.BitVecVal(dom.lo, width, self.ctx)

        def leaves(t) -> int:
            return leaves(t.left) + leaves(t.right) if isinstance(t, ast.Add) else 1

        def sums_fit(f) -> bool:  # at most 4 summands of values below 2**(width - 3)
            return all(leaves(c.left) <= 4 and leaves(c.right) <= 4 for c in ast.walk(f)
                       if isinstance(c, ast.Compare))

        def source(fs):
            terms = []
            for f in fs:
                if not sums_fit(f):
                    return None
                try:
                    terms.append(to_z3(f, self._var, self.ctx, integer=integer))
                except _NotInVectors:
                    return None
            return terms

        for bits, whole, mine, theirs in (
                (game.env_safety, self.rho_e, None, src.env_safety),
                (game.sys_safety, self.rho_s, None, src.sys_safety)):
            n = len(bits) - len(theirs)  # the range constraints come first (bit_blast)
            terms = source(theirs)
            if terms is None or n < 0:
                continue
            head = [to_z3(f, self._var, self.ctx) for f in bits[:n]]
            self._sources[id(whole)] = (whole, z3.And(head + terms) if head or terms
                                        else self._true)
        for bits, theirs in ((game.sys_liveness, src.sys_liveness),
                             (game.env_liveness, src.env_liveness)):
            for f, g in zip(bits, theirs):
                terms = source([g])
                if terms is not None:
                    self._sources[id(f)] = (f, terms[0])
        return self._sources

    def _var(self, name: str, primed: bool):
        return (self.nxt if primed else self.cur)[name]

    def _in_set(self, g):
        if isinstance(g, InSet):
            return self._prime(g.set) if g.primed else g.set
        return None

    def _prime(self, term):
        key = term.get_id()
        hit = self._primed.get(key)
        if hit is None:
            hit = (term, z3.substitute(term, *self._prime_pairs))
            self._primed[key] = hit
        return hit[1]

    # ------------------------------------------------------------------ algebra
    def true(self):
        return self._true

    def false(self):
        return self._false

    def from_formula(self, formula):
        return self.compile(formula)

    def conj(self, a, b):
        return z3.And(a, b)

    def disj(self, a, b):
        return z3.Or(a, b)

    def neg(self, a):
        return z3.Not(a)

    def equal(self, a, b) -> bool:
        return a.eq(b) or super().equal(a, b)

    def subset(self, a, b) -> bool:
        return a.eq(b) or super().subset(a, b)

    def cpre(self, target, within=None):
        if self.cpre_method == "cegar":
            return super().cpre(target, within)
        self.counts["cpre_calls"] += 1
        body = z3.And(self._compile_once(self.rho_s), self.compile(target))
        xs = [self.nxt[n] for n in self.inputs]
        ys = [self.nxt[n] for n in self.outputs]
        inner = z3.Exists(ys, body) if ys else body
        q = z3.Implies(self._compile_once(self.rho_e), inner)
        q = z3.ForAll(xs, q) if xs else q
        goal = z3.Goal(ctx=self.ctx)
        goal.add(q)
        result = z3.Then(z3.Tactic("qe", ctx=self.ctx), z3.Tactic("simplify", ctx=self.ctx))(goal)
        forms = [f for sub in result for f in sub]
        term = z3.And(forms) if forms else self._true
        self.counts["qe_calls"] = self.counts.get("qe_calls", 0) + 1
        return term if within is None else z3.And(within, term)

    # ------------------------------------------------------------------ hooks
    def _term(self, node):
        if isinstance(node, z3.ExprRef):
            return node
        if isinstance(node, tuple):
            return z3.And([self._term(n) for n in node])
        return self._compile_once(node)

    def _bit(self, name, primed):
        return (self.nxt if primed else self.cur)[name]

    def _negate(self, lit):
        key = lit.get_id()
        hit = self._negations.get(key)
        if hit is None:
            neg = lit.arg(0) if z3.is_not(lit) else z3.Not(lit)
            hit = self._negations[key] = (lit, neg)  # (holding lit keeps its id from reuse)
        return hit[1]

    def _indicator(self, role, node, primed=False):
        term = self._term(node)
        if primed:
            term = self._prime(term)
        if z3.is_const(term) and not z3.is_true(term) and not z3.is_false(term):
            return term
        table = self._indicators[role]
        hit = table.get(term.get_id())
        if hit is None:
            ind = z3.Bool(f"!{role}{next(self._fresh_ids)}", self.ctx)
            self.solvers[role].add(ind == term)
            hit = table[term.get_id()] = (term, ind)
        return hit[1]

    def _add_clause(self, role, lits):
        self.solvers[role].add(z3.Or(list(lits)) if lits else self._false)

    def _fresh(self, role):
        return z3.Bool(f"!act{next(self._fresh_ids)}", self.ctx)

    def _solve_raw(self, role, assumptions):
        # straight to the C API: Solver.check casts and checks every assumption in Python,
        # which cost more than the solving on these small queries
        solver = self.solvers[role]
        n = len(assumptions)
        arr = (z3.Ast * n)(*(a.as_ast() for a in assumptions)) if n else None
        r = z3.CheckSatResult(z3.Z3_solver_check_assumptions(self.ctx.ref(), solver.solver, n,
                                                              arr))
        if r == z3.unknown:
            raise SolverError(f"z3 answered unknown: {solver.reason_unknown()}")
        return r == z3.sat

    def _values(self, role, keys):
        m = self.solvers[role].model()
        out = []
        vectors: dict[tuple[int, bool], int] = {}
        for n, p in keys:
            if n in self._in_vector:
                k, j = self._in_vector[n]
                if (k, p) not in vectors:
                    v = m.get_interp(self._vectors[k][p].decl())
                    vectors[(k, p)] = v.as_long() if v is not None else 0
                out.append((vectors[(k, p)] >> j) & 1)
                continue
            v = m.get_interp(self._decls[p][n])
            out.append(1 if v is not None and z3.is_true(v) else 0)
        return tuple(out)

    def _group_lits(self, key, lits):
        """With ``z3_ints``, "an integer variable has this value" is one equality on its
        bit-vector (``key``: ``("s", k, bits)`` now or ``("x", k, bits)`` next)."""
        vector = self._vectors.get(self._var_index(key)) if self.z3_ints else None
        if vector is None:
            return super()._group_lits(key, lits)
        values = key[2]
        eq = vector[key[0] == "x"] == z3.BitVecVal(
            sum(v << j for j, v in enumerate(values)), len(values), self.ctx)
        return eq, eq

    def _var_index(self, key) -> int | None:
        """The index in ``_var_groups`` of a group key of :meth:`_group_lits`."""
        if key[0] == "s":
            return key[1]
        names = [self.inputs[p] for p in self._move_vars[key[1]]]
        hit = self._in_vector.get(names[0])
        return hit[0] if hit is not None else None

    def _model_holds(self, role, lits):
        m = self.solvers[role].model()
        return [z3.is_true(m.eval(l, model_completion=True)) for l in lits]

    def _core(self, role, assumptions):
        core = {c.get_id() for c in self.solvers[role].unsat_core()}
        return {k for k, lit in enumerate(assumptions) if lit.get_id() in core}

    def _remove_cubes(self, base, cubes):
        blocks = [z3.Or(self._cube_negation(cube)) if cube else self._false for cube in cubes]
        return z3.And([base] + blocks)

    def _cube_negation(self, cube) -> list[Any]:
        """The disjuncts of "not in ``cube``"; with ``z3_ints`` a bit-vector whose every bit
        is in the cube is one disequality."""
        whole: dict[int, dict[int, int]] = {}
        if self.z3_ints:
            for e in cube:
                if isinstance(e, tuple) and e[0] in self._in_vector:
                    k, j = self._in_vector[e[0]]
                    whole.setdefault(k, {})[j] = e[1]
            whole = {k: bits for k, bits in whole.items() if len(bits) == self._vectors[k][0].size()}
        out = []
        for e in cube:
            if not isinstance(e, tuple):
                out.append(z3.Not(self._compile_once(e)))
            elif e[0] in self._in_vector and self._in_vector[e[0]][0] in whole:
                continue
            else:
                out.append(z3.Not(self.cur[e[0]]) if e[1] else self.cur[e[0]])
        for k, bits in whole.items():
            vector = self._vectors[k][0]
            out.append(vector != z3.BitVecVal(sum(v << j for j, v in bits.items()),
                                             vector.size(), self.ctx))
        return out
