"""The CEGAR back-end core shared by the SAT (pysat) and SMT (z3) back ends.

:mod:`~mrsynth.solvers.cegar.backend` holds :class:`CegarBackend` (the set algebra over an
abstract literal-level interface, ``cpre`` by counterexample-guided cube learning, the inner
``nu`` fixpoint in one solver session, the explicit queries);
:mod:`~mrsynth.solvers.cegar.answers` answers all moves of a state at once during strategy
extraction, through the back end's public interface; :mod:`~mrsynth.solvers.cegar.roles` names
the three solvers (:data:`ENV`, :data:`SYS`, :data:`SETS`).
"""

from __future__ import annotations

from .backend import CegarBackend
from .roles import ENV, SETS, SYS

__all__ = ["CegarBackend", "ENV", "SETS", "SYS"]
