"""The CEGAR back-end core shared by the SAT (pysat) and SMT (z3) back ends.

Modules, each building on the one before through public names only:

:mod:`~mrsynth.solvers.cegar.roles`
    The three solvers (:data:`ENV`, :data:`SYS`, :data:`SETS`).
:mod:`~mrsynth.solvers.cegar.literals`
    :class:`~mrsynth.solvers.cegar.literals.LiteralBackend`: the literal-level interface the
    back ends implement, and emptiness and inclusion of sets over it.
:mod:`~mrsynth.solvers.cegar.answers`
    All moves of a state answered at once by reply templates, during strategy extraction.
:mod:`~mrsynth.solvers.cegar.queries`
    :class:`~mrsynth.solvers.cegar.queries.ExplicitQueries`: states, moves, replies, the
    answers of :mod:`~mrsynth.solvers.cegar.answers` or move by move.
:mod:`~mrsynth.solvers.cegar.backend`
    :class:`CegarBackend`: ``cpre`` by counterexample-guided cube learning and the inner ``nu``
    fixpoint in one solver session.
"""

from __future__ import annotations

from .backend import CegarBackend
from .roles import ENV, SETS, SYS

__all__ = ["CegarBackend", "ENV", "SETS", "SYS"]
