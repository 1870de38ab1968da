"""The three solvers of a CEGAR back end, named by their role.

Every query of :class:`~mrsynth.solvers.cegar.backend.CegarBackend` goes to one of three
incremental solvers, kept for the life of the back end:

``ENV``
    The environment solver: rho_e, the candidate sets, the clauses a ``cpre`` call learns.
``SYS``
    The system solver: rho_s and the targets (replies, their cores, strategy extraction).
``SETS``
    The set solver: emptiness, inclusion, membership and enumeration of sets of states.
"""

from __future__ import annotations

ENV, SYS, SETS = "env", "sys", "sets"
