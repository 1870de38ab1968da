"""mrsynth: correct-by-construction controllers for robot teams from GR(1) tasks.

Implements Raman & Kress-Gazit, "Synthesis for Multi-Robot Controllers with Interleaved Motion"
(ICRA 2014) with SAT (python-sat) and SMT (z3) back ends for the GR(1) fixpoint.

The Python interface (:mod:`mrsynth.api`)::

    import mrsynth
    result = mrsynth.synthesize("examples/example2.yaml", motion="interleaved")
    result.answer, result.verified, len(result.controller)
    graph = result.controller.to_networkx()
"""

__version__ = "0.1.0"

# The submodules named like the functions below are imported first, so that importing them later
# (``from mrsynth.verify import ...``) cannot rebind ``mrsynth.verify`` from the function to the
# module.
from . import compare as _compare_package  # noqa: E402,F401
from . import verify as _verify_module  # noqa: E402,F401
from .api import (Result, compare, game_summary, load, load_with_strategy,  # noqa: E402
                  simulate, synthesize, verify)
from .controller_graph import from_networkx, to_networkx  # noqa: E402
from .errors import (MrsynthError, OptionsConflictError, SpecError, StrategyError,  # noqa: E402
                     SynthesisTimeout)
from .solvers.registry import DEFAULT_SOLVER, SOLVERS  # noqa: E402
from .strategy import Strategy  # noqa: E402

# ``explain`` (why a specification is unrealizable) joins the interface as ``mrsynth.explain``.

__all__ = [
    "DEFAULT_SOLVER", "MrsynthError", "OptionsConflictError", "Result", "SOLVERS", "SpecError",
    "Strategy", "StrategyError", "SynthesisTimeout", "__version__", "compare", "from_networkx",
    "game_summary", "load", "load_with_strategy", "simulate", "synthesize", "to_networkx",
    "verify",
]
