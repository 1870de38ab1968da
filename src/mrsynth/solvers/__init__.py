"""GR(1) solving: one fixpoint over several set representations (back ends).

>>> from mrsynth.solvers import synthesize           # doctest: +SKIP
>>> result = synthesize(bitgame, solver="pysat")      # doctest: +SKIP
>>> result.realizable, len(result.strategy)          # doctest: +SKIP
"""

from .auto import AUTO, choose_backend
from .registry import DEFAULT_SOLVER, SOLVER_CHOICES, SOLVERS, available, get_backend
from .synthesis import SynthesisResult, synthesize

__all__ = ["AUTO", "DEFAULT_SOLVER", "SOLVERS", "SOLVER_CHOICES", "choose_backend", "SynthesisResult", "available", "get_backend", "synthesize"]
