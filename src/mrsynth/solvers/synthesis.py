"""Realizability, strategy and counterstrategy from any back end."""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field
from typing import Any

from ..game.bits import BitGame
from ..game.game import InitSemantics
from ..strategy import Strategy
from .extract import extract_counterstrategy, extract_strategy
from .fixpoint import env_winning_region, winning_region
from .registry import DEFAULT_SOLVER, get_backend

log = logging.getLogger(__name__)


@dataclass
class SynthesisResult:
    """What solving a game gives: the answer, the controller or counterstrategy, the work done."""

    realizable: bool
    solver: str
    seconds: float
    strategy: Strategy | None = None
    counterstrategy: Strategy | None = None
    stats: dict[str, Any] = field(default_factory=dict)


def is_realizable(backend, fp) -> bool:
    """Read realizability off the winning region Z under the game's initial semantics."""
    game = backend.game
    good = backend.conj(backend.from_formula(game.theta_s), fp.z)
    if game.init_semantics is InitSemantics.ROBOTICS:
        init = backend.conj(backend.from_formula(game.theta_e), backend.from_formula(game.theta_s))
        return backend.subset(init, fp.z)
    return backend.uncovered_initial_input(good) is None


def synthesize(bitgame: BitGame, solver: str = DEFAULT_SOLVER, *, strategy: bool = True,
               counterstrategy: bool = True, options: dict[str, Any] | None = None
               ) -> SynthesisResult:
    """Solve ``bitgame`` with back end ``solver``.

    Parameters
    ----------
    bitgame
        The bit-level game.
    solver
        A registry name (``explicit``, ``pysat``, ``z3``).
    strategy, counterstrategy
        Whether to build the explicit strategy (realizable) or counterstrategy (unrealizable).
    options
        Keyword options of the back end.
    """
    start = time.perf_counter()
    backend = get_backend(solver)(bitgame, **(options or {}))
    fp = winning_region(backend)
    realizable = is_realizable(backend, fp)
    result = SynthesisResult(realizable=realizable, solver=solver, seconds=0.0)
    result.stats["fixpoint_iterations"] = dict(fp.iterations)
    if realizable and strategy:
        result.strategy = extract_strategy(backend, fp)
    elif not realizable and counterstrategy:
        efp = env_winning_region(backend)
        result.stats["env_fixpoint_iterations"] = dict(efp.iterations)
        result.counterstrategy = extract_counterstrategy(backend, fp, efp)
    result.stats.update(backend.stats())
    result.seconds = time.perf_counter() - start
    for s in (result.strategy, result.counterstrategy):
        if s is not None:
            s.meta.setdefault("solver", solver)
    return result
