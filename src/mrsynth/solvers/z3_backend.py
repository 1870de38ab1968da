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
"""

from __future__ import annotations

import itertools
import logging
from typing import Any

import z3

from ..errors import SolverError
from .base import InSet
from .cegar import ENV, SETS, SYS, CegarBackend
from .z3_terms import to_z3

log = logging.getLogger(__name__)

CPRE_METHODS = ("cegar", "qe")

#: z3's solver for the CEGAR queries: ``sat`` (``SolverFor("QF_FD")``, z3's incremental SAT solver,
#: for finite-domain problems) or ``smt`` (the default ``Solver()``, which answers queries under
#: assumptions with its SMT core)
Z3_SOLVERS = ("sat", "smt")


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
        See :class:`~mrsynth.solvers.cegar.backend.CegarBackend`.
    """

    name = "z3"
    description = "SMT (z3): term sets; cpre by cube learning on z3 solvers or z3 quantifier elimination"
    options = {**CegarBackend.options, "cpre_method": "cegar (default) or qe",
               "z3_solver": "smt (the general Solver(), default) or sat (z3's incremental SAT "
                            "solver, SolverFor('QF_FD'): measured no faster)"}

    def __init__(self, bitgame, *, cpre_method: str = "cegar", z3_solver: str = "smt",
                 **cegar_options) -> None:
        if cpre_method not in CPRE_METHODS:
            raise SolverError(f"unknown cpre method {cpre_method!r} (choose from {', '.join(CPRE_METHODS)})")
        super().__init__(bitgame, **cegar_options)
        self.cpre_method = cpre_method
        self.ctx = z3.Context()
        self.cur = {n: z3.Bool(n, self.ctx) for n in self.names}
        self.nxt = {n: z3.Bool(n + "'", self.ctx) for n in self.names}
        self._prime_pairs = [(self.cur[n], self.nxt[n]) for n in self.names]
        self._decls = {False: {n: self.cur[n].decl() for n in self.names},
                       True: {n: self.nxt[n].decl() for n in self.names}}
        self._negations: dict[int, tuple[Any, Any]] = {}
        if z3_solver not in Z3_SOLVERS:
            raise SolverError(f"unknown z3 solver {z3_solver!r} (choose from {', '.join(Z3_SOLVERS)})")
        self.solvers = {role: (z3.SolverFor("QF_FD", ctx=self.ctx) if z3_solver == "sat"
                               else z3.Solver(ctx=self.ctx)) for role in (ENV, SYS, SETS)}
        self._indicators: dict[str, dict[int, tuple[Any, Any]]] = {r: {} for r in self.solvers}
        self._primed: dict[int, tuple[Any, Any]] = {}
        self._fresh_ids = itertools.count()
        self._true = z3.BoolVal(True, self.ctx)
        self._false = z3.BoolVal(False, self.ctx)

    # ------------------------------------------------------------------ formulas -> terms
    def compile(self, f: Any) -> z3.BoolRef:
        return to_z3(f, self._var, self.ctx, leaf=self._in_set)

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
        body = z3.And(self.compile_once(self.rho_s), self.compile(target))
        xs = [self.nxt[n] for n in self.inputs]
        ys = [self.nxt[n] for n in self.outputs]
        inner = z3.Exists(ys, body) if ys else body
        q = z3.Implies(self.compile_once(self.rho_e), inner)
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
        return self.compile_once(node)

    def bit_literal(self, name, primed):
        return (self.nxt if primed else self.cur)[name]

    def negate(self, lit):
        key = lit.get_id()
        hit = self._negations.get(key)
        if hit is None:
            neg = lit.arg(0) if z3.is_not(lit) else z3.Not(lit)
            hit = self._negations[key] = (lit, neg)  # (holding lit keeps its id from reuse)
        return hit[1]

    def indicator(self, role, node, primed=False):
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

    def add_clause(self, role, lits):
        self.solvers[role].add(z3.Or(list(lits)) if lits else self._false)

    def fresh(self, role):
        return z3.Bool(f"!act{next(self._fresh_ids)}", self.ctx)

    def solve_raw(self, role, assumptions):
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

    def values(self, role, keys):
        m = self.solvers[role].model()
        out = []
        for n, p in keys:
            v = m.get_interp(self._decls[p][n])
            out.append(1 if v is not None and z3.is_true(v) else 0)
        return tuple(out)

    def model_holds(self, role, lits):
        m = self.solvers[role].model()
        return [z3.is_true(m.eval(l, model_completion=True)) for l in lits]

    def core(self, role, assumptions):
        core = {c.get_id() for c in self.solvers[role].unsat_core()}
        return {k for k, lit in enumerate(assumptions) if lit.get_id() in core}

    def remove_cubes(self, base, cubes):
        blocks = [z3.Or([z3.Not(self.cur[name]) if value else self.cur[name]
                         for name, value in cube]) if cube else self._false for cube in cubes]
        return z3.And([base] + blocks)
