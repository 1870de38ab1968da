"""The Python interface of mrsynth: load, synthesize, explain, verify, simulate, compare.

The command line's ``synth`` and ``verify`` are written over these functions, so a script and the
command line compute the same things.  Everything is re-exported from :mod:`mrsynth`.

Examples
--------
>>> import mrsynth
>>> game = mrsynth.load("examples/example2.yaml", motion="one-at-a-time")   # doctest: +SKIP
>>> mrsynth.synthesize(game).answer                                        # doctest: +SKIP
'UNREALIZABLE'
"""

from __future__ import annotations

import logging
import os
from typing import TYPE_CHECKING, Any, Sequence

from .comparison import Limits, Spec, plan, run_all
from .controller.graph import from_networkx
from .controller.symbolic_counterstrategy import SYMBOLIC
from .controller.strategy import Strategy
from .errors import MrsynthError
from .explanation.report import explain as explain_game
from .game.bits import BitGame
from .game.words import Words
from .sim.abstraction import DiscreteModel
from .sim.environment import RandomEnvironment, load_events
from .sim.executor import ExecutorOptions, generators, simulate as run
from .solvers.registry import DEFAULT_SOLVER
from .spec.provenance import merge
from .synthesis.controllers import (EXPAND_MAX_NODES, ControllerLike, explicit,
                                    load_with_strategy, read_controller, verify)
from .synthesis.games import GameLike, PathLike, game_of, game_summary, given_options, load, loads
from .synthesis.result import Result, synthesize

if TYPE_CHECKING:
    from .comparison.rows import Row
    from .explanation.report import Explanation
    from .sim.trace import Trace

log = logging.getLogger(__name__)

__all__ = ["EXPAND_MAX_NODES", "Result", "compare", "explain", "explicit", "game_summary",
           "load", "load_with_strategy", "loads", "read_controller", "simulate", "synthesize",
           "verify"]


def explain(game_or_path: GameLike, solver: str = DEFAULT_SOLVER, *,
            simulate: bool = False, seed: int = 0,
            solver_options: dict[str, Any] | None = None, motion: str | None = None,
            region_encoding: str | None = None, fairness: str | None = None,
            at_most_one_completion: bool | None = None,
            robotics_semantics: bool | None = None) -> "Explanation":
    """Why a specification has no controller, and the lines that would give it one.

    For an unrealizable game: a minimal unrealizable core of the system's guarantees (lines of
    the file and the motion model's generated groups), deadlock or livelock, the environment's
    winning play on the whole game with the system trying its best, and repairs (assumptions to
    add, weakest first, each checked; guarantees to drop).  For a realizable one: warnings
    (unsatisfiable assumptions, assumptions the system can force broken, vacuous goals).  This
    is ``mrsynth explain`` (:mod:`mrsynth.explanation`).

    Parameters
    ----------
    game_or_path
        A game from :func:`load`, or a specification file (then the load options apply).
    solver
        The back end of every realizability question.
    simulate
        Also act the counterstrategy out in the simulator for the story (task files).
    seed
        The seed of that run.
    solver_options
        Keyword options of the back end.
    motion, region_encoding, fairness, at_most_one_completion, robotics_semantics
        As for :func:`load`, when ``game_or_path`` is a path.

    Returns
    -------
    Explanation
        ``realizable``; ``core`` (each entry has ``file``, ``line``, ``section``, ``formula``,
        or the ``name`` of a motion group); ``kind``; ``story``; ``warnings``; ``suggestions``
        (each with ``section`` and ``formula``, the line as it is written in the file).

    Raises
    ------
    SpecError
        A bad specification file.
    SolverError
        The back end cannot solve the game.
    """

    game = game_of(game_or_path, motion=motion, region_encoding=region_encoding,
                 fairness=fairness, at_most_one_completion=at_most_one_completion,
                 robotics_semantics=robotics_semantics)
    return explain_game(game, solver=solver, options=solver_options, simulate=simulate,
                        seed=seed)


def simulate(game_or_path: GameLike, controller: ControllerLike | None = None, *,
             environment: str | None = None, steps: int = 200, seed: int = 0,
             period: float = 0.5, toggle_probability: float = 0.2,
             max_time: float | None = None, solver: str = DEFAULT_SOLVER,
             **options: Any) -> "Trace":
    """Run a controller as the paper's hybrid controller in a headless pymunk world.

    Parameters
    ----------
    game_or_path
        A game made from a task file, or the task file.
    controller
        A strategy, its graph, or a strategy file; ``None``: synthesize one with ``solver``
        (a counterstrategy, for an unrealizable task, is acted out).
    environment
        ``"random"`` (default for a strategy), ``"counterstrategy"`` or a YAML file of timed
        sensor events.
    steps, seed, period, toggle_probability, max_time
        As the ``simulate`` command's options.
    **options
        Load options, as for :func:`load`.

    Returns
    -------
    Trace
        The run (``trace.write(path)``; pictures with :mod:`mrsynth.sim.render`).

    Raises
    ------
    SimulationError
        A check of the run failed, or the game has no workspace.
    """

    if isinstance(controller, (str, os.PathLike)) and not isinstance(game_or_path, BitGame):
        game, strategy = load_with_strategy(game_or_path, controller, **options)
    else:
        game = game_of(game_or_path, **options)
        if controller is None:
            solved = synthesize(game, solver)
            strategy = solved.controller
        elif isinstance(controller, (Strategy, *SYMBOLIC)):
            strategy = controller
        elif isinstance(controller, (str, os.PathLike)):

            strategy = read_controller(controller, game)
        else:

            strategy = from_networkx(controller, game)
    strategy = explicit(strategy, game)
    model = DiscreteModel(game)
    run_rng, env_rng = generators(seed)
    env = None
    if strategy.kind == "strategy":
        if environment in (None, "random"):
            env = RandomEnvironment(model.sensors, env_rng, toggle_probability=toggle_probability,
                                    period=period)
        elif environment == "counterstrategy":
            raise MrsynthError("a strategy runs against a random or scripted environment")
        else:
            env = load_events(environment, model.sensors, Words(game).names)
    return run(game, strategy, environment=env, rng=run_rng,
               options=ExecutorOptions(decision_period=period, max_steps=steps,
                                       max_time=max_time))


def compare(specs: Sequence[PathLike], *, motions: Sequence[str] = ("interleaved",),
            region_encodings: Sequence[str] = ("binary",),
            solvers: Sequence[str] = (DEFAULT_SOLVER,), timeout: float = 60.0,
            check: bool = True, jobs: int = 1, fairness: str | None = None,
            at_most_one_completion: bool | None = None,
            robotics_semantics: bool | None = None) -> "list[Row]":
    """Solve every spec under every motion, region encoding and solver, each in a child process.

    Parameters
    ----------
    specs
        Specification files, or families such as ``"patrol:2:3x3"``.
    motions, region_encodings, solvers
        What to combine (solvers may include the peers ``omega`` and ``slugs``).
    timeout
        Seconds per run.
    check
        Verify every controller.
    jobs
        Runs at once.
    fairness, at_most_one_completion, robotics_semantics
        As for :func:`load`, for every run.

    Returns
    -------
    list of Row
        One row per run (``mrsynth.comparison.to_markdown(rows)`` for a table).
    """

    parsed = [Spec.parse(str(s)) for s in specs]
    for s in parsed:
        s.check()
    options = merge(given_options(None, None, fairness, at_most_one_completion, robotics_semantics),
                    None)
    runs = plan(parsed, motions=list(motions), region_encodings=list(region_encodings),
                backends=list(solvers), load_options=options)
    return run_all(runs, Limits(timeout=timeout, verify=check), jobs=jobs, progress=False)
