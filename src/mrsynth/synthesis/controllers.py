"""Controller files and the independent check: the controller functions of :mod:`mrsynth.api`.

A controller is a :class:`~mrsynth.controller.strategy.Strategy` (explicit), a symbolic strategy
(:mod:`mrsynth.controller.symbolic`) or a symbolic counterstrategy
(:mod:`mrsynth.controller.symbolic_counterstrategy`); the files are strategy JSON (slugs' explicit
form) or the symbolic controller file.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING, Any, Union

from ..controller.strategy import Strategy
from ..controller.strategy_json import read_strategy_json
from ..controller.symbolic import SymbolicController, is_symbolic_file
from ..controller.symbolic_counterstrategy import (SYMBOLIC, SymbolicCounterstrategy,
                                                  read_symbolic_any)
from ..errors import MrsynthError, StrategyError
from ..game.bits import BitGame
from ..solvers.progress import Monitor
from ..spec.loading import load_bitgame
from ..spec.provenance import check_spec_hash, merge, read_record
from ..verifier import verify as check
from ..verifier.symbolic import verify_symbolic
from ..verifier.symbolic_counterstrategy import verify_symbolic_counterstrategy
from .games import GameLike, PathLike, game_of, given_options

if TYPE_CHECKING:
    import networkx as nx

    from ..verifier import Report

ControllerLike = Union[Strategy, SymbolicController, SymbolicCounterstrategy, "nx.DiGraph",
                       PathLike]
#: the most nodes :meth:`Result.to_networkx`, :func:`simulate` and ``show`` expand a symbolic
#: controller to
EXPAND_MAX_NODES = 200_000


def load_with_strategy(spec: PathLike, strategy: PathLike, *, motion: str | None = None,
                       region_encoding: str | None = None, fairness: str | None = None,
                       at_most_one_completion: bool | None = None,
                       robotics_semantics: bool | None = None) -> tuple[BitGame, Strategy]:
    """Load ``spec`` with the options recorded in the strategy file ``strategy``, and read it.

    An option given here must agree with the file's record; options the file does not record
    (slugs' files) take the value given, or the default.

    Raises
    ------
    OptionsConflictError
        A given option contradicts the file's record.
    StrategyError
        The strategy file is malformed or not for this game.
    SpecError
        The specification file is malformed.
    """

    if not Path(strategy).exists():
        raise StrategyError(f"{strategy}: no such file")
    recorded, digest = read_record(strategy)
    options = merge(given_options(motion, region_encoding, fairness, at_most_one_completion,
                           robotics_semantics), recorded, source=str(strategy))
    check_spec_hash(spec, digest, source=str(strategy))
    game = load_bitgame(spec, options)
    controller = read_controller(strategy, game)
    controller.bitgame = game
    return game, controller


def read_controller(path: PathLike, game: BitGame) -> Strategy | SymbolicController:
    """A controller file for ``game``: a symbolic controller file
    (:mod:`mrsynth.controller.symbolic`) or a strategy JSON file (slugs' explicit form)."""
    if is_symbolic_file(path):
        return read_symbolic_any(path, game)
    return read_strategy_json(path, game)


def explicit(controller: Strategy | SymbolicController, game: BitGame | None = None, *,
             max_nodes: int = EXPAND_MAX_NODES) -> Strategy:
    """``controller`` as an explicit machine: a symbolic one expanded from its initial states."""
    if isinstance(controller, SYMBOLIC):
        strategy = controller.expand(max_nodes=max_nodes)
        strategy.bitgame = game if game is not None else controller.bitgame
        return strategy
    return controller


def verify(game_or_path: GameLike, controller: ControllerLike, *, timeout: float | None = None,
           **options: Any) -> "Report":
    """Check a strategy or counterstrategy against the game with the independent verifier.

    Parameters
    ----------
    game_or_path
        A game, or the specification file.
    controller
        A :class:`~mrsynth.controller.strategy.Strategy`, a :class:`networkx.DiGraph` of one
        (:mod:`mrsynth.controller.graph`), or a strategy JSON file (whose recorded options build
        the game when ``game_or_path`` is a file).
    timeout
        Seconds for the check (counted once the game and the controller are read), else
        :class:`~mrsynth.errors.SynthesisTimeout`, noticed between nodes (or images) of the
        check; ``None`` for none.
    **options
        Load options, as for :func:`load`.

    Returns
    -------
    Report
        ``report.ok`` and the problems found.

    Raises
    ------
    StrategyError, SpecError, OptionsConflictError
        Bad input.
    SynthesisTimeout
        Out of time (``timeout``).
    """
    if timeout is not None and not timeout > 0:
        raise MrsynthError(f"the timeout must be a positive number of seconds, not {timeout}")
    if isinstance(controller, (str, os.PathLike)):
        if isinstance(game_or_path, BitGame):

            if any(v is not None for v in options.values()):
                raise MrsynthError("load options apply to a file, not to a game already built")
            game, strategy = game_or_path, read_controller(controller, game_or_path)
        else:
            game, strategy = load_with_strategy(game_or_path, controller, **options)
    else:
        game, strategy = game_of(game_or_path, **options), controller
    return check_controller(game, strategy, Monitor(timeout=timeout))


def check_controller(game: BitGame, controller: Any, monitor: Monitor | None = None) -> "Report":
    """The independent check of ``controller`` against ``game``; ``monitor`` (the solve's
    deadline) is asked between nodes (or images) by every check."""
    if isinstance(controller, SymbolicController):
        return verify_symbolic(game, controller, monitor=monitor)
    if isinstance(controller, SymbolicCounterstrategy):
        return verify_symbolic_counterstrategy(game, controller, monitor=monitor)
    return check(game, controller, monitor=monitor)
