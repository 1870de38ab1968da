"""GR(1) solving: one fixpoint over several set representations (back ends).

>>> from mrsynth.solvers import synthesize           # doctest: +SKIP
>>> result = synthesize(bitgame, solver="pysat")      # doctest: +SKIP
>>> result.realizable, len(result.strategy)          # doctest: +SKIP
"""

from .registry import DEFAULT_SOLVER, SOLVERS, available, get_backend
from .synthesis import SynthesisResult, synthesize

__all__ = ["DEFAULT_SOLVER", "SOLVERS", "SynthesisResult", "available", "get_backend", "synthesize"]
