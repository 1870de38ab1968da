"""mrsynth: correct-by-construction controllers for robot teams from GR(1) tasks.

Implements Raman & Kress-Gazit, "Synthesis for Multi-Robot Controllers with Interleaved Motion"
(ICRA 2014) with SAT (python-sat) and SMT (z3) back ends for the GR(1) fixpoint.

The Python interface (:mod:`mrsynth.api`)::

    import mrsynth
    result = mrsynth.synthesize("examples/example2.yaml", motion="interleaved")
    result.answer, result.verified, len(result.controller)
    graph = mrsynth.to_networkx(result.controller)

The names below are looked up when first used (PEP 562), so that ``import mrsynth`` and the
import of any submodule cost nothing beyond this file.  The functions ``verify`` and ``compare``
are :func:`mrsynth.api.verify` and :func:`mrsynth.api.compare` (``verify``, ``synthesize`` and the
loading functions live in :mod:`mrsynth.synthesis`, which :mod:`mrsynth.api` re-exports); their packages are
:mod:`mrsynth.verifier` and :mod:`mrsynth.comparison` (``from mrsynth.verifier import verify_strategy``).
"""

from __future__ import annotations

import importlib
from typing import Any

__version__ = "0.1.0"

#: public name -> the module that defines it
_EXPORTS = {
    "Result": "mrsynth.synthesis.result",
    "compare": "mrsynth.api",
    "explain": "mrsynth.api",
    "Explanation": "mrsynth.explanation.report",
    "game_summary": "mrsynth.synthesis.games",
    "load": "mrsynth.synthesis.games",
    "load_with_strategy": "mrsynth.synthesis.controllers",
    "loads": "mrsynth.synthesis.games",
    "simulate": "mrsynth.api",
    "synthesize": "mrsynth.synthesis.result",
    "verify": "mrsynth.synthesis.controllers",
    "Strategy": "mrsynth.controller.strategy",
    "from_networkx": "mrsynth.controller.graph",
    "to_networkx": "mrsynth.controller.graph",
    "MrsynthError": "mrsynth.errors",
    "OptionsConflictError": "mrsynth.errors",
    "SpecError": "mrsynth.errors",
    "StrategyError": "mrsynth.errors",
    "SynthesisTimeout": "mrsynth.errors",
    "DEFAULT_SOLVER": "mrsynth.solvers.registry",
    "SOLVERS": "mrsynth.solvers.registry",
    "bounded_synthesize": "mrsynth.bounded",
    "controller_png": "mrsynth.pictures.controller",
}

#: submodules reachable as attributes before they are imported
_SUBMODULES = frozenset({"api"})

__all__ = sorted([*_EXPORTS, "__version__"])


def __getattr__(name: str) -> Any:
    """Import the module that defines ``name`` on first use (PEP 562)."""
    if name in _SUBMODULES:     # ``mrsynth.api.x`` after ``import mrsynth``, as before the split
        return importlib.import_module(f"mrsynth.{name}")
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'mrsynth' has no attribute {name!r}")
    return getattr(importlib.import_module(module), name)


def __dir__() -> list[str]:
    return __all__
