"""The SAT back end with losing states generalised by Craig interpolation (cvc5).

The counterexample-guided ``cpre`` of :mod:`mrsynth.solvers.cegar` removes from the candidate set
every state some environment move drives out of the target.  It generalises a losing state ``s``,
beaten by the move ``x'``, to a *cube* of states from unsatisfiable cores.  Legg, Narodytska and
Ryzhyk [1]_ generalise it by interpolation instead: with ``A`` the cube of the cores (a set of
states on which ``x'`` wins) and ``B`` the states where ``x'`` is not allowed or has some answer,

    A(s)  =  the core cube of s
    C(s, x', y')  =  M(s, x') -> rho_e(s, x') & !(rho_s(s, x', y') & T(s, x', y'))

(``M`` the literals describing the move, :meth:`~mrsynth.solvers.cegar.backend.CegarBackend`'s
frame literals), an interpolant ``I(s)`` with ``A -> I`` and ``I -> C`` valid (``x'`` and ``y'``
universally quantified) is a set of states on each of which the move is allowed and unanswered:
all of ``I`` is losing and is removed at once.  ``I`` is any formula over the state bits, not a
cube.  cvc5 [2]_ computes interpolants by syntax-guided synthesis, smallest formulas first, so an
interpolant is never larger than the cube (which is one) and is often a few literals covering
states the cube does not.

Everything else is the SAT back end's (:class:`~mrsynth.solvers.pysat_backend.PysatBackend`):
the circuit sets, the three solvers, answered pairs learned as cubes from cores, strategy
extraction.  The inner fixpoint ``nu`` is Kleene iteration over this ``cpre``.

cvc5 is used only for the interpolants; the circuit's gates are translated to cvc5 terms once
(shared by every query).  When cvc5 finds no interpolant within its per-query resource limit, the
cube is removed, as by the SAT back end.

References
----------
.. [1] A. Legg, N. Narodytska, L. Ryzhyk, "A SAT-based counterexample guided method for
   unbounded synthesis", CAV 2016, LNCS 9780, 364-382.
.. [2] H. Barbosa et al., "cvc5: a versatile and industrial-strength SMT solver", TACAS 2022.
"""

from __future__ import annotations

import logging
from typing import Any

import cvc5

from ..errors import SolverError
from ..logic import ast
from .base import Backend
from .cegar import ENV, SYS
from .pysat_backend import PysatBackend

log = logging.getLogger(__name__)


class InterpolationBackend(PysatBackend):
    """SAT sets and ``cpre`` with losing states generalised by cvc5's interpolants.

    Parameters
    ----------
    bitgame
        The game.
    interpolant_limit
        cvc5's resource limit per interpolation query (its ``rlimit-per``; 0: none).  A query
        that runs out falls back to the cube.
    **options
        See :class:`~mrsynth.solvers.pysat_backend.PysatBackend`.
    """

    name = "interpolation"
    description = ("SAT (python-sat) with losing states generalised by Craig interpolants (cvc5), "
                   "after Legg, Narodytska, Ryzhyk (CAV 2016)")
    options = {**PysatBackend.options,
               "interpolant_limit": "cvc5 resource limit per interpolant (default 200000; 0: none)"}

    def __init__(self, bitgame, *, interpolant_limit: int = 200_000, **options) -> None:
        super().__init__(bitgame, **options)
        self.interpolant_limit = interpolant_limit
        self.tm = cvc5.TermManager()
        self._bool = self.tm.getBooleanSort()
        self._terms: dict[int, Any] = {}
        self._leaf_of: dict[str, int] = {}
        for prefix, table in (("c_", self.cur), ("n_", self.nxt)):
            for n, v in table.items():
                self._terms[v] = self.tm.mkConst(self._bool, prefix + n)
                self._leaf_of[prefix + n] = v
        self._terms[self.c.true] = self.tm.mkTrue()
        self.counts.update({"interpolants": 0, "interpolant_fallbacks": 0})
        #: the bits of binary-encoded integers (described by frame literals when kept)
        self.frame_bits = frozenset(
            b for lay in bitgame.layouts
            if lay.encoding == "binary" and not lay.variable.is_bool for b in lay.bits)

    # ------------------------------------------------------------------ circuit <-> cvc5
    def term(self, lit: int) -> cvc5.Term:
        """The cvc5 term of a circuit literal (gates translated once, bottom up)."""
        kind = cvc5.Kind
        stack = [abs(lit)]
        while stack:
            v = stack[-1]
            if v in self._terms:
                stack.pop()
                continue
            gate = self.c.gates.get(v)
            if gate is None:
                raise SolverError(f"internal: circuit variable {v} is neither a gate nor a bit")
            pending = [abs(k) for k in gate[1] if abs(k) not in self._terms]
            if pending:
                stack.extend(pending)
                continue
            kids = [self._terms[abs(k)] if k > 0 else self.tm.mkTerm(kind.NOT, self._terms[-k])
                    for k in gate[1]]
            if gate[0] == "and":
                self._terms[v] = self.tm.mkTerm(kind.AND, *kids)
            else:  # at most one: no two together
                pairs = [self.tm.mkTerm(kind.NOT, self.tm.mkTerm(kind.AND, a, b))
                         for i, a in enumerate(kids) for b in kids[i + 1:]]
                self._terms[v] = pairs[0] if len(pairs) == 1 else self.tm.mkTerm(kind.AND, *pairs)
            stack.pop()
        t = self._terms[abs(lit)]
        return t if lit > 0 else self.tm.mkTerm(kind.NOT, t)

    def from_term(self, t: cvc5.Term) -> int:
        """The circuit literal of a cvc5 Boolean term over the current state bits."""
        kind = cvc5.Kind
        memo: dict[Any, int] = {}

        def go(u) -> int:
            hit = memo.get(u)
            if hit is not None:
                return hit
            k = u.getKind()
            kids = [go(c) for c in u] if u.getNumChildren() else []
            if k == kind.CONST_BOOLEAN:
                r = self.c.true if u.getBooleanValue() else -self.c.true
            elif k == kind.CONSTANT:
                name = u.getSymbol()
                if name not in self._leaf_of or not name.startswith("c_"):
                    raise SolverError(f"internal: interpolant over a non-state symbol {name}")
                r = self._leaf_of[name]
            elif k == kind.NOT:
                r = -kids[0]
            elif k == kind.AND:
                r = self.c.AND(kids)
            elif k == kind.OR:
                r = self.c.OR(kids)
            elif k == kind.IMPLIES:
                r = self.c.OR([-kids[0], kids[1]])
            elif k == kind.EQUAL:
                a, b = kids
                r = self.c.OR([self.c.AND([a, b]), self.c.AND([-a, -b])])
            elif k == kind.XOR:
                a, b = kids
                r = self.c.OR([self.c.AND([a, -b]), self.c.AND([-a, b])])
            elif k == kind.ITE:
                g, a, b = kids
                r = self.c.OR([self.c.AND([g, a]), self.c.AND([-g, b])])
            else:
                raise SolverError(f"internal: interpolant of kind {k}")
            memo[u] = r
            return r

        return go(t)

    def interpolant(self, a: list[int], conclusion: int) -> int | None:
        """A circuit literal ``I`` over the current bits with ``a -> I -> conclusion`` valid, or
        None when cvc5 finds none within its limit.  ``a`` is a conjunction of literals."""
        solver = cvc5.Solver(self.tm)
        solver.setOption("produce-interpolants", "true")
        if self.interpolant_limit:
            solver.setOption("rlimit-per", str(self.interpolant_limit))
        solver.setLogic("QF_UF")
        for lit in a:
            solver.assertFormula(self.term(lit))
        try:
            result = solver.getInterpolant(self.term(conclusion))
        except RuntimeError as exc:  # cvc5 raises on running out of its resource limit
            log.debug("no interpolant: %s", exc)
            return None
        if result.isNull():
            return None
        return self.from_term(result)

    # ------------------------------------------------------------------ cpre and nu
    def cpre(self, target: ast.Formula, within: Any | None = None):
        self.counts["cpre_calls"] += 1
        base = self.true() if within is None else within
        act = self.fresh(ENV)
        goal = self.indicator(SYS, (self.rho_s, target))
        removed = self.sweep(self.indicator(ENV, base), goal, act)
        self.add_clause(ENV, [self.negate(act)])
        return self.c.AND([base] + [-lit for lit in removed])

    def nu(self, stable, guard, start, *, family=None):
        """Kleene iteration over this :meth:`cpre` (the default of every back end)."""
        return Backend.nu(self, stable, guard, start, family=family)

    def sweep(self, w: int, goal: int, act: int) -> list[int]:
        """The losing states of the candidate set ``w`` as circuit literals of sets removed.

        Answered pairs are blocked as cubes of their cores (as by the SAT back end); a losing
        state is generalised to an interpolant (:meth:`interpolant`) between its core cube and
        the states on which its move is allowed and unanswered.
        """
        e = self.indicator(ENV, self.rho_e)
        s_keys = self.bit_keys(self.names, False)
        x_keys = self.bit_keys(self.inputs, True)
        y_keys = self.bit_keys(self.outputs, True)
        removed: list[int] = []
        while self.solve(ENV, [w, e, act]):
            s = self.values(ENV, s_keys)
            x = self.values(ENV, x_keys)
            s_lits = self.literals(s_keys, s)
            x_const = self.literals(x_keys, x)
            if self.solve(SYS, s_lits + x_const + [goal]):
                y_lits = self.reply_literals(s, x, self.values(SYS, y_keys))
                pair = s_lits + x_const
                probe = pair + y_lits + [-goal]
                if self.solve(SYS, probe):
                    raise SolverError("internal: a reply both satisfies and falsifies the target")
                core = self.core(SYS, probe)
                keep = [pair[k] for k in sorted(core) if k < len(pair)]
                self.add_clause(ENV, [-act] + [-l for l in keep])
                self.counts["answered_cubes"] += 1
                continue
            x_lits = self.move_literals(x, s[: self.n_inputs])
            assumptions = s_lits + x_lits + [goal]
            if self.solve(SYS, assumptions):
                raise SolverError("internal: a move answered as constants is unanswered as a frame")
            chosen = {k for k in self.core(SYS, assumptions) if k < len(s_lits)}
            probe = s_lits + x_lits + [-e]
            self._ensure(ENV, e)
            if self.solve(ENV, probe):
                raise SolverError("internal: the proposed move violates rho_e")
            chosen |= {k for k in self.core(ENV, probe) if k < len(s_lits)}
            cube = [s_lits[k] for k in sorted(chosen)]
            moved = self.c.AND(x_lits)
            conclusion = self.c.OR([-moved, self.c.AND([e, -goal])])
            lost = self.interpolant(cube, conclusion)
            if lost is None:
                self.counts["interpolant_fallbacks"] += 1
                lost = self.c.AND(cube)
            else:
                self.counts["interpolants"] += 1
            removed.append(lost)
            self.counts["losing_cubes"] += 1
            self.add_clause(ENV, [-act, -lost])
        return removed

    def move_literals(self, values, current) -> list[int]:
        """The circuit literals describing the move ``values`` from a state whose inputs are
        ``current``: frame literals ``b' <-> b`` for kept bits of binary integers, else the new
        value (the SAT back end's description, so that its cores carry over)."""
        out = []
        for name, v, now in zip(self.inputs, values, current):
            if v == now and name in self.frame_bits:
                nxt, cur = self.nxt[name], self.cur[name]
                out.append(self.c.OR([self.c.AND([nxt, cur]), self.c.AND([-nxt, -cur])]))
            else:
                out.append(self.nxt[name] if v else -self.nxt[name])
        for lit in out:
            self._ensure(SYS, lit)
            self._ensure(ENV, lit)
        return out
