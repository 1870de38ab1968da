"""The SAT back end with each losing state of ``cpre`` found by one QBF query (DepQBF via pyqbf).

``within & cpre(T)`` keeps the states ``s`` of ``within`` at which ``forall x'. rho_e -> exists
y'. rho_s & T`` holds.  The counterexample-guided ``cpre`` of :mod:`mrsynth.solvers.cegar` finds
the states where it fails by a dialogue of SAT calls: candidates ``(s, x')`` from one solver,
replies from another, each answered pair learned as a cube.  Here the failing states are found
by the negation of that 2QBF question, asked of a QBF solver directly::

    exists s, x'.  forall y'.  exists t.  W(s) & rho_e(s, x') & !(rho_s & T)(s, x', y')

(``t`` the Tseitin variables of the and-inverter circuit of
:class:`~mrsynth.solvers.pysat_backend.PysatBackend`, ``W`` the candidate set less the losing
sets found so far).  Its outermost model is a losing state with the move that beats it; the
state is generalised to a cube by the SAT back end's unsatisfiable cores (the same queries,
:class:`~mrsynth.solvers.cegar.backend.CegarBackend`'s frame literals), the cube is added as a
clause, and the QBF solver, kept for the whole call (DepQBF is incremental), is asked again until
the formula is false.  No answered pair is ever learned: the QBF solver does that part inside.

Sets, strategy extraction and every explicit query are the SAT back end's; the inner fixpoint
``nu`` is Kleene iteration over this ``cpre``.

Status: run against pyqbf 1.1.1.3's DepQBF (built from source: 26 minutes on a shared 2-core
machine, so CI does not install it).  It passes the hand-solved games and the random-game
agreement with the explicit reference in ``tests/test_backends.py`` (every strategy verified);
DepQBF runs without dynamic blocked-clause elimination (``--no-qbce-dynamic``), which keeps
the answer but not the model, so that the outermost block's assignment is a real losing state.
On the 12-bit wide-input game of ``test_method_state_space_too_large_to_list`` it did not finish
within ten minutes.  The tests skip, naming the missing module, where pyqbf is not installed.

References
----------
F. Lonsing, U. Egly, "DepQBF 6.0: a search-based QBF solver beyond traditional QCDCL", CADE 2017.
M. Kirchweger, T. Peitl, S. Szeider, "PyQBF: a Python framework for solving quantified Boolean
formulas", 2024 (pyqbf).
R. Bloem, R. Koenighofer, M. Seidl, "SAT-based synthesis methods for safety specs", VMCAI 2014.
"""

from __future__ import annotations

import logging
from typing import Any

from pyqbf.formula import PCNF
from pyqbf.solvers import DepQBF

from ..errors import SolverError
from ..logic import ast
from .base import Backend
from .cegar import ENV, SYS
from .pysat_backend import PysatBackend

log = logging.getLogger(__name__)


class QbfBackend(PysatBackend):
    """SAT sets; ``cpre`` by QBF queries for losing states (pyqbf's DepQBF).

    Parameters
    ----------
    bitgame
        The game.
    **options
        See :class:`~mrsynth.solvers.pysat_backend.PysatBackend`.
    """

    name = "qbf"
    description = "SAT sets (python-sat); cpre's losing states found by 2QBF queries (DepQBF, pyqbf)"

    def __init__(self, bitgame, **options) -> None:
        super().__init__(bitgame, **options)
        self.counts.update({"qbf_calls": 0})

    # ------------------------------------------------------------------ the QBF query
    def clauses_of(self, roots: list[int]) -> tuple[list[list[int]], set[int]]:
        """The Tseitin clauses defining every gate below ``roots`` and the variables they use."""
        seen: set[int] = set()
        clauses: list[list[int]] = []
        stack = [abs(r) for r in roots]
        while stack:
            v = stack.pop()
            if v in seen:
                continue
            seen.add(v)
            defs, kids = self.c.definition(v)
            clauses.extend(defs)
            stack.extend(abs(k) for k in kids if abs(k) not in seen)
        used = {abs(l) for cl in clauses for l in cl} | {abs(r) for r in roots}
        return clauses, used

    def losing_query(self, w: int, goal: int):
        """The incremental DepQBF solver holding ``exists s, x'. forall y'. exists t.
        w & rho_e & !goal``."""
        e = self.compile_once(self.rho_e)
        clauses, used = self.clauses_of([w, e, goal])
        outer = [self.cur[n] for n in self.names] + [self.nxt[n] for n in self.inputs]
        middle = [self.nxt[n] for n in self.outputs]
        inner = sorted(used - set(outer) - set(middle))
        pcnf = PCNF(from_clauses=clauses + [[w], [e], [-goal]])
        pcnf.exists(*outer).forall(*middle)
        if inner:
            pcnf.exists(*inner)
        solver = DepQBF(incr=True)
        # dynamic blocked-clause elimination keeps the answer but not the model: with it on,
        # DepQBF's assignment of the outermost block need not satisfy the formula
        solver.configure("--no-qbce-dynamic")
        solver.load(pcnf)
        return solver

    # ------------------------------------------------------------------ cpre and nu
    def cpre(self, target: ast.Formula, within: Any | None = None):
        self.counts["cpre_calls"] += 1
        base = self.true() if within is None else within
        goal = self.compile(ast.conj(self.rho_s, target))
        self._ensure(SYS, goal)
        e = self.indicator(ENV, self.rho_e)
        solver = self.losing_query(base, goal)
        s_keys = self.bit_keys(self.names, False)
        cubes = []
        while True:
            self.counts["qbf_calls"] += 1
            if not solver.solve():
                break
            s = tuple(1 if solver.get_assignment(self.cur[n]) > 0 else 0 for n in self.names)
            x = tuple(1 if solver.get_assignment(self.nxt[n]) > 0 else 0 for n in self.inputs)
            s_lits = self.literals(s_keys, s)
            x_sys = self._move_lits(SYS, self.inputs, x, s[: self.n_inputs])
            x_env = self._move_lits(ENV, self.inputs, x, s[: self.n_inputs])
            assumptions = s_lits + x_sys + [goal]
            if self.solve(SYS, assumptions):
                raise SolverError("internal: the QBF solver's losing state has a reply")
            chosen = {k for k in self.core(SYS, assumptions) if k < len(s_lits)}
            probe = s_lits + x_env + [-e]
            if self.solve(ENV, probe):
                raise SolverError("internal: the QBF solver's move violates rho_e")
            chosen |= {k for k in self.core(ENV, probe) if k < len(s_lits)}
            if self.minimize:
                chosen = self._shrink(sorted(chosen), s_lits, x_sys, x_env, goal, e)
            cube = [(self.names[k], s[k]) for k in sorted(chosen)]
            cubes.append(cube)
            self.counts["losing_cubes"] += 1
            solver.add([-s_lits[k] for k in sorted(chosen)])
        return self.remove_cubes(base, cubes) if cubes else base

    def nu(self, stable, guard, start, *, family=None):
        """Kleene iteration over this :meth:`cpre` (the default of every back end)."""
        return Backend.nu(self, stable, guard, start, family=family)
