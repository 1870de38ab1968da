"""Which lines of a game part conflict in one given state: a minimal SAT core (python-sat).

The lines' bit-level formulas are compiled with the SAT back end's circuit
(:meth:`mrsynth.solvers.pysat_backend.PysatBackend.compile`); each soft line is guarded by a
selector literal, the given bits are fixed by assumptions, and the core the solver reports is
shrunk by deletion until every line in it is needed.
"""

from __future__ import annotations

from typing import Mapping, Sequence

from ..game.bits import BitGame
from ..logic import ast
from ..solvers.pysat_backend import PysatBackend


class LineConflict:
    """A SAT solver over the formulas of one game, each soft formula behind a selector.

    Parameters
    ----------
    bitgame
        The game whose bits the formulas speak of.
    """

    def __init__(self, bitgame: BitGame) -> None:

        from pysat.solvers import Solver

        self._compiler = PysatBackend(bitgame)
        self._solver = Solver(name="cadical153")
        self._defined: set[int] = set()

    def close(self) -> None:
        self._solver.delete()
        self._compiler.close()

    def _literal(self, formula: ast.Formula) -> int:
        lit = self._compiler.compile(formula)
        circuit = self._compiler.c
        stack = [abs(lit)]
        while stack:
            v = stack.pop()
            if v in self._defined:
                continue
            self._defined.add(v)
            clauses, kids = circuit.definition(v)
            for clause in clauses:
                self._solver.add_clause(clause)
            stack.extend(abs(k) for k in kids)
        return lit

    def hard(self, formula: ast.Formula) -> None:
        """Add ``formula`` for good."""
        self._solver.add_clause([self._literal(formula)])

    def soft(self, formulas: Sequence[ast.Formula]) -> int:
        """A selector literal that, assumed, asserts every one of ``formulas``."""
        selector = self._compiler.c.var(("selector", len(self._defined), id(formulas)))
        for f in formulas:
            self._solver.add_clause([-selector, self._literal(f)])
        return selector

    def bits(self, values: Mapping[tuple[str, bool], int]) -> list[int]:
        """Assumption literals fixing ``(bit, primed) -> 0/1``."""
        out = []
        for (name, primed), value in values.items():
            v = (self._compiler.nxt if primed else self._compiler.cur)[name]
            out.append(v if value else -v)
        return out

    def minimal_core(self, selectors: Sequence[int], fixed: Sequence[int]) -> list[int] | None:
        """A minimal subset of ``selectors`` unsatisfiable under ``fixed``; ``None`` if all of
        them together are satisfiable."""
        if self._solver.solve(assumptions=list(fixed) + list(selectors)):
            return None
        core = [s for s in selectors if s in set(self._solver.get_core() or selectors)]
        k = 0
        while k < len(core):
            trial = core[:k] + core[k + 1:]
            if self._solver.solve(assumptions=list(fixed) + trial):
                k += 1
            else:
                used = set(self._solver.get_core() or trial)
                core = [s for s in trial if s in used]
        return core
