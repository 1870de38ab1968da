"""The literal-level interface of a CEGAR back end, and the set algebra over it.

A CEGAR back end (pysat, z3) keeps three incremental solvers (:mod:`~mrsynth.solvers.cegar.roles`)
and asks them through a handful of operations on literals: the literal of a state bit, a literal
equivalent to a set or formula (an *indicator*), clauses, fresh activation literals, calls
under assumptions, the model's values and the unsatisfiable core.  :class:`LiteralBackend`
declares them (the back ends implement them) and builds on them what every part of the CEGAR
back end shares: counted calls, literals of bit values, emptiness and inclusion of sets.  The
interface is public: :mod:`~mrsynth.solvers.cegar.answers` asks the solvers through it too.
"""

from __future__ import annotations

import abc
from typing import Any, Sequence

from ...logic import ast
from ..base import Backend
from .roles import SETS


class LiteralBackend(Backend):
    """A back end whose sets are decided by incremental solvers under assumptions.

    Parameters
    ----------
    bitgame
        The game.

    Attributes
    ----------
    names, inputs, outputs
        The state bits (inputs first), the input bits and the output bits of the game.
    rho_e, rho_s
        The safety assumption and guarantee, each one formula.
    counts
        What the solvers did (:meth:`stats`): ``sat_calls``, the cubes learned ...
    """

    def __init__(self, bitgame) -> None:
        super().__init__(bitgame)
        self.names = bitgame.state_bits
        self.inputs = bitgame.input_bits
        self.outputs = bitgame.output_bits
        self.counts = {"cpre_calls": 0, "sat_calls": 0, "losing_cubes": 0, "answered_cubes": 0,
                       "literals_dropped": 0}
        self._compiled: dict[int, tuple[ast.Formula, Any]] = {}
        self.rho_e = ast.conj(*self.game.env_safety)
        self.rho_s = ast.conj(*self.game.sys_safety)

    # ------------------------------------------------------------------ literal-level interface
    # (the back ends implement these; a solver is named by its role, ENV, SYS or SETS)
    @abc.abstractmethod
    def bit_literal(self, name: str, primed: bool) -> Any:
        """The positive literal of a state bit."""

    @abc.abstractmethod
    def negate(self, lit: Any) -> Any:
        """The negation of a literal (not of a set: that is :meth:`neg`)."""

    @abc.abstractmethod
    def indicator(self, role: str, node: Any, primed: bool = False) -> Any:
        """A literal of solver ``role`` equivalent to a set (read now or, ``primed``, next), a formula,
        or the conjunction of a tuple of those."""

    @abc.abstractmethod
    def add_clause(self, role: str, lits: Sequence[Any]) -> None:
        """Add the clause ``\\/ lits`` to solver ``role``."""

    @abc.abstractmethod
    def fresh(self, role: str) -> Any:
        """A new literal, to activate clauses that are retired later."""

    @abc.abstractmethod
    def solve_raw(self, role: str, assumptions: Sequence[Any]) -> bool:
        """Whether solver ``role`` is satisfiable under ``assumptions`` (uncounted; see
        :meth:`solve`)."""

    @abc.abstractmethod
    def values(self, role: str, keys: Sequence[tuple[str, bool]]) -> tuple[int, ...]:
        """The model's values of bits ``(name, primed)`` after a satisfiable call."""

    @abc.abstractmethod
    def model_holds(self, role: str, lits: Sequence[Any]) -> list[bool]:
        """Whether each literal is true in the model of the last (satisfiable) call."""

    @abc.abstractmethod
    def core(self, role: str, assumptions: Sequence[Any]) -> set[int]:
        """Positions in ``assumptions`` of the unsatisfiable core of the last call."""

    @abc.abstractmethod
    def remove_cubes(self, base: Any, cubes: list[list[Any]]) -> Any:
        """The set ``base`` minus every cube (a cube: a list of current-bit values
        ``(bit, value)``)."""

    # ------------------------------------------------------------------ small helpers
    @abc.abstractmethod
    def compile(self, f: ast.Formula) -> Any:
        """The back end's term of a bit-level formula whose leaves may be :class:`InSet`."""

    def compile_once(self, f: ast.Formula) -> Any:
        """:meth:`compile`, once per formula object: formulas built once and asked for often
        (rho_e, rho_s, frames, the strategy's targets) are translated once.  Keyed by identity,
        holding the formula so that its id is not reused."""
        hit = self._compiled.get(id(f))
        if hit is None or hit[0] is not f:
            hit = self._compiled[id(f)] = (f, self.compile(f))
        return hit[1]

    def solve(self, role: str, assumptions: Sequence[Any]) -> bool:
        """:meth:`solve_raw`, counted in ``counts["sat_calls"]``."""
        self.counts["sat_calls"] += 1
        return self.solve_raw(role, assumptions)

    def literals(self, keys: Sequence[tuple[str, bool]], values: Sequence[int]) -> list[Any]:
        """The literals saying that each bit ``(name, primed)`` of ``keys`` has its value."""
        return [self.bit_literal(n, p) if v else self.negate(self.bit_literal(n, p))
                for (n, p), v in zip(keys, values)]

    def bit_keys(self, names: Sequence[str], primed: bool) -> list[tuple[str, bool]]:
        """The keys ``(name, primed)`` of bits ``names``, now or next."""
        return [(n, primed) for n in names]

    # ------------------------------------------------------------------ algebra
    def is_empty(self, a) -> bool:
        return not self.solve(SETS, [self.indicator(SETS, a)])

    def subset(self, a, b) -> bool:
        return not self.solve(SETS, [self.indicator(SETS, a),
                                      self.negate(self.indicator(SETS, b))])

    def stats(self):
        return dict(self.counts)
