"""The SAT back end: sets as a hash-consed circuit over the state bits, solved with python-sat.

A set of states is one literal of an and-inverter circuit with n-ary AND gates (plus reified
cardinality gates) over the current-state bits; the cube-removal results of ``cpre`` become
``within & /\\_k !cube_k`` gates, so every set has a compact definition and consecutive iterates
share their common part.  A set read in the next step is the same circuit with the leaves
renamed to next-state bits, built once per set.  Gates reach a solver as Tseitin clauses the first
time a query needs them (definitions only ever extend a solver, so everything it learned stays
valid); cardinality gates are reified from pysat's :class:`~pysat.card.CardEnc` encodings.

Why a circuit rather than a plain CNF per set: the fixpoint complements and unites sets (the mu
iteration, the equality tests), which CNF does not close under without blow-up; as a circuit a
complement is a sign flip and a union one gate, and the solver sees CNF anyway.

Three incremental solvers are kept for the life of the back end: the environment solver
(candidates and rho_e), the system solver (rho_s and targets) and a set solver (emptiness,
membership, enumeration).  :mod:`mrsynth.solvers.cegar` holds the algorithm; this module
implements its literal-level interface.
"""

from __future__ import annotations

import itertools
import logging
from typing import Any, Callable, Sequence

from ..errors import SolverError
from ..logic import ast
from .base import InSet
from .cegar import ENV, SETS, SYS, CegarBackend

log = logging.getLogger(__name__)


class Circuit:
    """Hash-consed and-inverter circuit with cardinality gates; literals are signed ints."""

    def __init__(self) -> None:
        from pysat.formula import IDPool  # a heavy library: imported when a solve needs it

        self.pool = IDPool()
        self.true = self.pool.id(("const", True))
        self.gates: dict[int, tuple] = {self.true: ("true",)}
        self._key: dict[tuple, int] = {}
        self._renamed: dict[tuple[int, int], int] = {}

    def var(self, key: Any) -> int:
        return self.pool.id(key)

    def AND(self, lits) -> int:
        out: set[int] = set()
        for lit in lits:
            if lit == self.true:
                continue
            if lit == -self.true or -lit in out:
                return -self.true
            out.add(lit)
        if not out:
            return self.true
        if len(out) == 1:
            return next(iter(out))
        key = ("and", tuple(sorted(out)))
        g = self._key.get(key)
        if g is None:
            g = self.pool.id(key)
            self._key[key] = g
            self.gates[g] = key
        return g

    def OR(self, lits) -> int:
        return -self.AND([-l for l in lits])

    def AMO(self, lits) -> int:
        lits = [l for l in lits if l != -self.true]
        forced = sum(1 for l in lits if l == self.true)
        rest = tuple(sorted(set(l for l in lits if l != self.true)))
        if forced > 1:
            return -self.true
        if forced == 1:
            return self.AND([-l for l in rest])
        if len(rest) <= 1:
            return self.true
        key = ("amo", rest)
        g = self._key.get(key)
        if g is None:
            g = self.pool.id(key)
            self._key[key] = g
            self.gates[g] = key
        return g

    def definition(self, g: int) -> tuple[list[list[int]], list[int]]:
        """Clauses defining gate ``g`` and the gate's inputs."""
        gate = self.gates.get(g)
        if gate is None:
            return [], []
        if gate[0] == "true":
            return [[g]], []
        lits = list(gate[1])
        if gate[0] == "and":
            clauses = [[-g, c] for c in lits] + [[g] + [-c for c in lits]]
            return clauses, lits
        # g <-> at most one of lits, reified from CardEnc: g -> AMO, !g -> at least two
        from pysat.card import CardEnc, EncType

        amo = CardEnc.atmost(lits=lits, bound=1, vpool=self.pool, encoding=EncType.seqcounter)
        alo2 = CardEnc.atleast(lits=lits, bound=2, vpool=self.pool, encoding=EncType.seqcounter)
        clauses = [[-g] + c for c in amo.clauses] + [[g] + c for c in alo2.clauses]
        return clauses, lits

    def formula(self, f: Any, leaf: Callable[[Any], int | None]) -> int:
        """Circuit literal of the bit-level formula ``f``; ``leaf(g)`` gives the literal of a
        node that is no Boolean connective (a variable, a set), or ``None`` when it has none."""
        memo: dict[int, int] = {}

        def go(g) -> int:
            key = id(g)
            if key in memo:
                return memo[key]
            if isinstance(g, ast.Const):
                r = self.true if g.value else -self.true
            elif isinstance(g, ast.Not):
                r = -go(g.arg)
            elif isinstance(g, ast.And):
                r = self.AND([go(a) for a in g.args])
            elif isinstance(g, ast.Or):
                r = self.OR([go(a) for a in g.args])
            elif isinstance(g, ast.Implies):
                r = self.OR([-go(g.left), go(g.right)])
            elif isinstance(g, ast.Iff):
                a, b = go(g.left), go(g.right)
                r = self.OR([self.AND([a, b]), self.AND([-a, -b])])
            elif isinstance(g, ast.Xor):
                a, b = go(g.left), go(g.right)
                r = self.OR([self.AND([a, -b]), self.AND([-a, b])])
            elif isinstance(g, ast.AtMostOne):
                r = self.AMO([go(a) for a in g.args])
            elif isinstance(g, ast.ExactlyOne):
                kids = [go(a) for a in g.args]
                r = self.AND([self.AMO(kids), self.OR(kids)])
            else:
                r = leaf(g)
                if r is None:
                    raise SolverError(f"not a bit-level formula: {g!r}")
            memo[key] = r
            return r

        return go(f)

    def rename(self, lit: int, mapping: dict[int, int]) -> int:
        """``lit`` with the leaf variables renamed by ``mapping`` (cached per mapping identity)."""
        tag = id(mapping)
        stack = [abs(lit)]
        while stack:
            v = stack[-1]
            if (tag, v) in self._renamed:
                stack.pop()
                continue
            if v in mapping:
                self._renamed[(tag, v)] = mapping[v]
                stack.pop()
                continue
            gate = self.gates.get(v)
            if gate is None or gate[0] == "true":
                self._renamed[(tag, v)] = v
                stack.pop()
                continue
            pending = [abs(c) for c in gate[1] if (tag, abs(c)) not in self._renamed]
            if pending:
                stack.extend(pending)
                continue
            kids = [self._renamed[(tag, abs(c))] * (1 if c > 0 else -1) for c in gate[1]]
            self._renamed[(tag, v)] = self.AND(kids) if gate[0] == "and" else self.AMO(kids)
            stack.pop()
        out = self._renamed[(tag, abs(lit))]
        return out if lit > 0 else -out


class PysatBackend(CegarBackend):
    """SAT back end (python-sat): circuit sets, CEGAR cpre with cube learning.

    Parameters
    ----------
    bitgame
        The game.
    sat_solver
        A python-sat solver name (default ``cadical153``; ``glucose4``, ``minisat22`` ...).
    **cegar_options
        See :class:`~mrsynth.solvers.cegar.backend.CegarBackend`.
    """

    name = "pysat"
    description = "SAT (python-sat): circuit sets, counterexample-guided cube learning for cpre"
    options = {**CegarBackend.options, "sat_solver": "python-sat solver name (default cadical153)"}

    def __init__(self, bitgame, *, sat_solver: str = "cadical153", **cegar_options) -> None:
        super().__init__(bitgame, **cegar_options)
        self.c = Circuit()
        self.cur = {n: self.c.var(("cur", n)) for n in self.names}
        self.nxt = {n: self.c.var(("nxt", n)) for n in self.names}
        self._prime_map = {self.cur[n]: self.nxt[n] for n in self.names}
        try:
            from pysat.solvers import Solver

            self.solvers = {role: Solver(name=sat_solver) for role in (ENV, SYS, SETS)}
        except Exception as exc:  # pysat raises its own error types for unknown names
            raise SolverError(f"python-sat cannot create solver {sat_solver!r}: {exc}") from exc
        self.defined: dict[str, set[int]] = {role: set() for role in self.solvers}
        self._acts = itertools.count()

    def close(self) -> None:
        for s in self.solvers.values():
            s.delete()

    def __del__(self) -> None:  # solvers hold C memory
        try:
            self.close()
        except Exception:
            pass

    # ------------------------------------------------------------------ formulas -> circuit
    def compile(self, f: Any) -> int:
        """Circuit literal of a bit-level formula whose leaves may be :class:`InSet`."""
        c = self.c

        def leaf(g) -> int | None:
            if isinstance(g, InSet):
                return c.rename(g.set, self._prime_map) if g.primed else g.set
            if isinstance(g, ast.Var):
                return (self.nxt if g.primed else self.cur)[g.name]
            return None

        return c.formula(f, leaf)

    def _ensure(self, role: str, lit: int) -> None:
        defined = self.defined[role]
        solver = self.solvers[role]
        stack = [abs(lit)]
        while stack:
            v = stack.pop()
            if v in defined:
                continue
            defined.add(v)
            clauses, kids = self.c.definition(v)
            for cl in clauses:
                solver.add_clause(cl)
            stack.extend(abs(k) for k in kids if abs(k) not in defined)

    # ------------------------------------------------------------------ algebra
    def true(self):
        return self.c.true

    def false(self):
        return -self.c.true

    def from_formula(self, formula):
        return self.compile(formula)

    def conj(self, a, b):
        return self.c.AND([a, b])

    def disj(self, a, b):
        return self.c.OR([a, b])

    def neg(self, a):
        return -a

    def equal(self, a, b) -> bool:
        return a == b or super().equal(a, b)

    def subset(self, a, b) -> bool:
        return a == b or super().subset(a, b)

    # ------------------------------------------------------------------ hooks
    def bit_literal(self, name, primed):
        return (self.nxt if primed else self.cur)[name]

    def negate(self, lit):
        return -lit

    def _term(self, node) -> int:
        if isinstance(node, int):
            return node
        if isinstance(node, tuple):
            return self.c.AND([self._term(n) for n in node])
        return self.compile_once(node)

    def indicator(self, role, node, primed=False):
        lit = self._term(node)
        if primed:
            lit = self.c.rename(lit, self._prime_map)
        self._ensure(role, lit)
        return lit

    def add_clause(self, role, lits):
        for l in lits:
            self._ensure(role, l)
        self.solvers[role].add_clause(list(lits))

    def fresh(self, role):
        return self.c.var(("act", next(self._acts)))

    def solve_raw(self, role, assumptions):
        return self.solvers[role].solve(assumptions=list(assumptions))

    def values(self, role, keys):
        model = self.solvers[role].get_model()
        out = []
        for name, primed in keys:
            v = (self.nxt if primed else self.cur)[name]
            out.append(1 if v <= len(model) and model[v - 1] > 0 else 0)
        return tuple(out)

    def model_holds(self, role, lits):
        model = self.solvers[role].get_model()
        return [abs(l) <= len(model) and (model[abs(l) - 1] > 0) == (l > 0) for l in lits]

    def core(self, role, assumptions):
        core = set(self.solvers[role].get_core() or ())
        return {k for k, lit in enumerate(assumptions) if lit in core}

    def remove_cubes(self, base, cubes):
        c = self.c
        clauses = [c.OR([-(self.cur[name]) if value else self.cur[name] for name, value in cube])
                   for cube in cubes]
        return c.AND([base] + clauses)

    def stats(self):
        out = super().stats()
        out["circuit_gates"] = len(self.c.gates)
        return out
