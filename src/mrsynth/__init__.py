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

import types as _types

from . import api as _api  # noqa: E402
from . import compare, verify  # noqa: E402
from .api import (Result, game_summary, load, load_with_strategy, simulate,  # noqa: E402
                  synthesize)


class _CallableModule(_types.ModuleType):
    """A submodule that is also the interface's function of the same name.

    ``mrsynth.verify`` and ``mrsynth.compare`` stay the modules they are (so that
    ``mrsynth.compare.runner``, ``from mrsynth.verify import verify`` and patching by dotted path
    keep working), and calling one calls :func:`mrsynth.api.verify` or
    :func:`mrsynth.api.compare`.
    """

    def __call__(self, *args, **kwargs):
        return getattr(_api, self.__name__.rpartition(".")[2])(*args, **kwargs)


for _module in (compare, verify):
    _module.__class__ = _CallableModule
del _module

from .controller_graph import from_networkx, to_networkx  # noqa: E402
from .errors import (MrsynthError, OptionsConflictError, SpecError, StrategyError,  # noqa: E402
                     SynthesisTimeout)
from .solvers.registry import DEFAULT_SOLVER, SOLVERS  # noqa: E402
from .strategy import Strategy  # noqa: E402

# ``explain`` (why a specification is unrealizable) joins the interface as ``mrsynth.explain``;
# if that is a module holding a function ``explain``, add it to the loop above (and to api.py).

__all__ = [
    "DEFAULT_SOLVER", "MrsynthError", "OptionsConflictError", "Result", "SOLVERS", "SpecError",
    "Strategy", "StrategyError", "SynthesisTimeout", "__version__", "compare", "from_networkx",
    "game_summary", "load", "load_with_strategy", "simulate", "synthesize", "to_networkx",
    "verify",
]
