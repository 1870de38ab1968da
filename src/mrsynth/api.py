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
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable, Sequence, Union

from .bounded import bounded_synthesize
from .comparison import Limits, Spec, plan, run_all
from .controller.graph import from_networkx, to_networkx
from .controller.minimize import minimize_result
from .controller.strategy import Strategy
from .controller.strategy_json import read_strategy_json, write_strategy_json
from .controller.symbolic import SymbolicController, is_symbolic_file, read_symbolic, write_symbolic
from .errors import MrsynthError, StrategyError
from .explanation.report import explain as explain_game
from .game.bits import BitGame
from .game.words import Words
from .game.summary import html_table
from .pictures.controller import controller_png
from .sim.abstraction import DiscreteModel
from .sim.environment import RandomEnvironment, load_events
from .sim.executor import ExecutorOptions, generators, simulate as run
from .solvers import synthesize as solve
from .solvers.progress import Monitor
from .solvers.registry import DEFAULT_SOLVER
from .spec.loading import load_bitgame, load_task_text
from .spec.provenance import check_spec_hash, merge, read_record, stamp
from .verifier import verify as check
from .verifier.symbolic import verify_symbolic

if TYPE_CHECKING:
    import networkx as nx

    from .comparison.rows import Row
    from .explanation.report import Explanation
    from .sim.trace import Trace
    from .solvers.progress import Progress
    from .verifier import Report

log = logging.getLogger(__name__)

PathLike = Union[str, os.PathLike]
GameLike = Union[BitGame, PathLike]
ControllerLike = Union[Strategy, SymbolicController, "nx.DiGraph", PathLike]
#: the most nodes :meth:`Result.to_networkx`, :func:`simulate` and ``show`` expand a symbolic
#: controller to
EXPAND_MAX_NODES = 200_000


def _given(motion, region_encoding, fairness, at_most_one_completion, robotics_semantics
           ) -> dict[str, Any]:
    return {"motion": motion, "region_encoding": region_encoding, "fairness": fairness,
            "at_most_one_completion": at_most_one_completion,
            "robotics_semantics": robotics_semantics}


def load(path: PathLike | dict, *, motion: str | None = None, region_encoding: str | None = None,
         fairness: str | None = None, at_most_one_completion: bool | None = None,
         robotics_semantics: bool | None = None,
         check: Callable[..., None] | None = None) -> BitGame:
    """Read a task file (``.yaml``), a slugs file or a gr1c ``.spc`` file; build its bit-level game.

    Parameters
    ----------
    path
        The specification file; or a task as a dict (the task file's mapping, as
        ``yaml.safe_load`` gives it); or a task file's text when it holds a line break (as
        :func:`loads`).
    motion
        ``"interleaved"`` (default: activation and completion apart) or ``"one-at-a-time"``;
        task files only.
    region_encoding
        ``"binary"`` (default) or ``"onehot"``: how region and integer variables become bits.
    fairness
        ``"per-robot"`` (default) or ``"per-region"`` completion fairness (interleaved only).
    at_most_one_completion
        The interleaving assumption (default ``True``).
    robotics_semantics
        Every state satisfying both initial conditions must be winning (default ``False``).
    check
        Called with counters during the construction; it may raise to stop it (as
        :func:`synthesize` does with its timeout), see :func:`mrsynth.spec.loading.load_bitgame`.

    Returns
    -------
    BitGame
        The game; its ``meta`` records the file, its hash and these options.

    Raises
    ------
    SpecError
        The file is malformed or of an unknown kind (with file, line and column);
        :class:`~mrsynth.errors.GameSizeError` when a task's game is over the size limit of
        :mod:`mrsynth.task.size`.
    OSError
        The file cannot be read.
    """

    options = merge(_given(motion, region_encoding, fairness, at_most_one_completion,
                           robotics_semantics), None)
    if isinstance(path, dict):
        import yaml

        text = yaml.safe_dump(path, sort_keys=False, default_flow_style=False)
        return load_task_text(text, options, filename="<dict>")
    if isinstance(path, str) and "\n" in path:
        return load_task_text(path, options)
    if not isinstance(path, (str, os.PathLike)):
        raise MrsynthError(f"load takes a path, a task file's text or a dict, not "
                           f"{type(path).__name__}")
    return load_bitgame(path, options, check=check)


def loads(text: str, *, motion: str | None = None, region_encoding: str | None = None,
          fairness: str | None = None, at_most_one_completion: bool | None = None,
          robotics_semantics: bool | None = None) -> BitGame:
    """The bit-level game of a task file's text (YAML), with the options of :func:`load`.

    Errors name the text ``<text>`` with the line and column inside it.

    Examples
    --------
    >>> game = loads("workspace: {grid: {rows: 1, cols: 2}}\n"
    ...              "robots: [{name: robot1, start: r1}]\n"
    ...              "sys_liveness: [robot1.in(r2)]\n")
    >>> game
    BitGame('task', interleaved, binary regions: 1 robot, 2 regions, 2 variables, 2 state bits (1 env, 1 sys), goals 1 env, 1 sys)
    """
    if not isinstance(text, str):
        raise MrsynthError(f"loads takes a task file's text, not {type(text).__name__}")
    options = merge(_given(motion, region_encoding, fairness, at_most_one_completion,
                           robotics_semantics), None)
    return load_task_text(text, options)


def _game(game_or_path: GameLike, check: Callable[..., None] | None = None,
          **given: Any) -> BitGame:
    if isinstance(game_or_path, BitGame):
        if any(v is not None for v in given.values()):
            raise MrsynthError("load options apply to a file, not to a game already built "
                               "(pass the path, or load the game with them)")
        return game_or_path
    return load(game_or_path, check=check, **given)


def game_summary(bitgame: BitGame) -> dict[str, Any]:
    """The size of a game: variables, bits and goals."""
    src = bitgame.source
    return {
        "name": src.name,
        "variables": len(src.variables),
        "inputs": len(src.inputs),
        "outputs": len(src.outputs),
        "bits": len(bitgame.state_bits),
        "input_bits": len(bitgame.input_bits),
        "output_bits": len(bitgame.output_bits),
        "env_goals": len(src.env_liveness),
        "sys_goals": len(src.sys_liveness),
    }


@dataclass
class Result:
    """What :func:`synthesize` found.

    Attributes
    ----------
    realizable
        The answer.
    solver
        The back end that computed it.
    game
        The bit-level game solved.
    controller
        The strategy (realizable) or the environment's counterstrategy (unrealizable), or
        ``None`` when none was asked for (or bounded synthesis found none); a
        :class:`~mrsynth.controller.symbolic.SymbolicController` when the symbolic form was
        chosen (``stats["controller"]`` and ``stats["controller_reason"]`` say which and why).
    timings
        Seconds: ``load``, ``solve`` (fixpoint, extraction and minimisation), ``verify``,
        ``total``, and the phases of the solve that ran: ``fixpoint``, ``extraction``,
        ``minimisation``, ``verification`` (the same as ``verify``).
    stats
        The back end's work figures.
    verified
        The independent verifier's verdict on the controller, ``None`` when not checked.
    report
        The verifier's :class:`~mrsynth.verifier.Report`, when checked.
    """

    realizable: bool
    solver: str
    game: BitGame
    controller: Strategy | SymbolicController | None = None
    timings: dict[str, float] = field(default_factory=dict)
    stats: dict[str, Any] = field(default_factory=dict)
    verified: bool | None = None
    report: "Report | None" = None

    @property
    def answer(self) -> str:
        """``"REALIZABLE"`` or ``"UNREALIZABLE"``."""
        return "REALIZABLE" if self.realizable else "UNREALIZABLE"

    @property
    def size(self) -> dict[str, Any]:
        """The game's variables, bits and goals (:func:`game_summary`)."""
        return game_summary(self.game)

    @property
    def seconds(self) -> float:
        """Seconds spent solving (fixpoint and extraction)."""
        return self.timings.get("solve", 0.0)

    @property
    def strategy(self) -> Strategy | None:
        """The system's strategy, if realizable and built."""
        return self.controller if self.realizable else None

    @property
    def counterstrategy(self) -> Strategy | None:
        """The environment's counterstrategy, if unrealizable and built."""
        return None if self.realizable else self.controller

    def to_networkx(self) -> "nx.DiGraph":
        """The controller as a :class:`networkx.DiGraph` (see :mod:`mrsynth.controller.graph`).

        Raises
        ------
        StrategyError
            There is no controller.
        """
        if self.controller is None:
            raise StrategyError("the result has no controller")
        return to_networkx(explicit(self.controller, self.game), self.game)

    def write(self, path: PathLike) -> None:
        """Write the controller as slugs-style JSON (with the options it was made with).

        Raises
        ------
        StrategyError
            There is no controller.
        """
        if self.controller is None:
            raise StrategyError("the result has no controller to write")
        if isinstance(self.controller, SymbolicController):
            write_symbolic(self.controller, path)
            return
        Path(path).write_text(write_strategy_json(self.controller), encoding="utf-8")

    def __repr__(self) -> str:
        controller = ("no controller" if self.controller is None else
                      f"{self.controller.kind} of {len(self.controller)} nodes")
        verified = {True: "verified", False: "NOT verified", None: "not checked"}[self.verified]
        return (f"Result({self.answer}, {self.game.source.name!r}, solver {self.solver}, "
                f"{controller}, {verified}, {self.seconds:.2f} s)")

    def _repr_html_(self) -> str:
        rows = [("answer", self.answer), ("game", self.game.source.name),
                ("solver", self.solver),
                ("controller", "none" if self.controller is None else
                 f"{self.controller.kind}, {len(self.controller)} nodes"),
                ("verified", {True: "yes", False: "NO", None: "not checked"}[self.verified]),
                ("solve time", f"{self.seconds:.3f} s")]
        return html_table(f"Result: {self.answer}", rows)

    def _repr_png_(self) -> bytes | None:
        if self.controller is None or isinstance(self.controller, SymbolicController):
            return None

        return controller_png(self.controller, self.game)


def synthesize(game_or_path: GameLike, solver: str = DEFAULT_SOLVER, *, strategy: bool = True,
               check: bool = True, bounded: bool = False, max_states: int | None = None,
               timeout: float | None = None,
               on_progress: "Callable[[Progress], None] | None" = None,
               solver_options: dict[str, Any] | None = None, motion: str | None = None,
               region_encoding: str | None = None, fairness: str | None = None,
               at_most_one_completion: bool | None = None,
               robotics_semantics: bool | None = None, reply: str | None = None,
               goal_order: str | None = None,
               minimize: bool | str = True, controller: str = "auto",
               on_answer: Callable[[bool], None] | None = None) -> Result:
    """Decide realizability; build and check the strategy or counterstrategy.

    Parameters
    ----------
    game_or_path
        A game from :func:`load`, or a specification file (then the load options apply).
    solver
        The back end (:data:`mrsynth.solvers.SOLVERS`).
    strategy
        Build the controller (``False``: realizability only, in every back end; the command
        line's ``--realizability``).
    check
        Verify the controller with the independent checker (:func:`verify`).
    bounded
        Look for the controller with the fewest memory states (:mod:`mrsynth.bounded`);
        ``max_states`` bounds it.
    timeout
        Seconds.  Without ``bounded``: for the whole call (loading, solving, checking), else
        :class:`~mrsynth.errors.SynthesisTimeout` (noticed between two inner iterations of the
        solve, and between two formulas while building the game; checking is not
        interrupted).  With ``bounded``: for the search of the
        smallest controller only, as :func:`mrsynth.bounded.bounded_synthesize` documents.
    on_progress
        Called with a :class:`~mrsynth.solvers.progress.Progress` at every inner iteration.
    solver_options
        Keyword options of the back end (such as z3's ``cpre_method``).
    motion, region_encoding, fairness, at_most_one_completion, robotics_semantics
        As for :func:`load`, when ``game_or_path`` is a path.
    reply
        The strategy's reply rule, ``canonical``, ``progress`` or ``time``; by default the one
        :func:`mrsynth.solvers.synthesis.default_reply` picks (``progress`` for interleaved
        motion on the explicit, bdd and auto back ends); not with ``bounded``.
    goal_order
        ``round-robin`` or ``any`` (:mod:`mrsynth.solvers.timed_extract`); by default
        :func:`mrsynth.solvers.synthesis.default_goal_order`; not with ``bounded``.
    minimize
        Minimise the controller (:mod:`mrsynth.controller.minimize`): ``True`` (``keep-progress``), a mode,
        or ``False``.
    controller
        The strategy's form: ``auto`` (default: the explicit machine while the reachable game is
        within :data:`mrsynth.solvers.symbolic_extract.EXPLICIT_BUDGET` moves, else symbolic; on
        back ends without BDDs always explicit), ``explicit``, or ``symbolic`` (bdd back end
        only); not with ``bounded``.
    on_answer
        Called with the answer (``True``: realizable) the moment the fixpoint decides it,
        before the controller is built.

    Returns
    -------
    Result

    Raises
    ------
    SpecError
        A bad specification file.
    SynthesisTimeout
        Out of time (``timeout`` without ``bounded``).
    MrsynthError
        Bad arguments.
    """

    if timeout is not None and not timeout > 0:
        raise MrsynthError(f"the timeout must be a positive number of seconds, not {timeout}")
    monitor = Monitor(timeout=None if bounded else timeout, on_progress=on_progress)
    start = time.perf_counter()
    game = _game(game_or_path, lambda **info: monitor.check("load", **info),
                 motion=motion, region_encoding=region_encoding,
                 fairness=fairness, at_most_one_completion=at_most_one_completion,
                 robotics_semantics=robotics_semantics)
    timings = {"load": time.perf_counter() - start}
    monitor.check("load")
    if bounded:
        if solver_options:
            raise MrsynthError("back-end options do not apply to bounded synthesis")

        if reply is not None:
            raise MrsynthError("the reply rule (--reply) does not apply to bounded synthesis")
        if goal_order is not None:
            raise MrsynthError("the goal order (--goal-order) does not apply to bounded synthesis")
        if controller == "symbolic":
            raise MrsynthError("bounded synthesis builds explicit controllers, not symbolic ones")
        solved = bounded_synthesize(game, solver=solver, max_states=max_states, timeout=timeout)
        if on_answer is not None:
            on_answer(solved.realizable)
        if minimize:

            minimize_result(game, solved, **({} if minimize is True else {"mode": minimize}))
    else:
        if max_states is not None:
            raise MrsynthError("max_states applies to bounded synthesis only")

        solved = solve(game, solver, strategy=strategy, counterstrategy=strategy,
                       options=solver_options, monitor=monitor, reply=reply,
                       goal_order=goal_order,
                       minimize=minimize, controller=controller, on_answer=on_answer)
    timings["solve"] = solved.seconds
    timings.update(getattr(solved, "timings", {}))
    made = solved.strategy if solved.realizable else solved.counterstrategy
    if getattr(solved, "symbolic", None) is not None:
        made = solved.symbolic
    result = Result(realizable=solved.realizable, solver=solved.solver, game=game,
                    controller=made, timings=timings, stats=solved.stats)
    if made is not None:

        made.bitgame = game
        stamp(made, game)
        if check:
            monitor.check("verify")
            t0 = time.perf_counter()
            result.report = verify(game, made)
            timings["verify"] = timings["verification"] = time.perf_counter() - t0
            result.verified = result.report.ok
            monitor.check("verify", done=True)
    timings["total"] = time.perf_counter() - start
    return result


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

    game = _game(game_or_path, motion=motion, region_encoding=region_encoding,
                 fairness=fairness, at_most_one_completion=at_most_one_completion,
                 robotics_semantics=robotics_semantics)
    return explain_game(game, solver=solver, options=solver_options, simulate=simulate,
                        seed=seed)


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
    options = merge(_given(motion, region_encoding, fairness, at_most_one_completion,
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
        return read_symbolic(path, game)
    return read_strategy_json(path, game)


def explicit(controller: Strategy | SymbolicController, game: BitGame | None = None, *,
             max_nodes: int = EXPAND_MAX_NODES) -> Strategy:
    """``controller`` as an explicit machine: a symbolic one expanded from its initial states."""
    if isinstance(controller, SymbolicController):
        strategy = controller.expand(max_nodes=max_nodes)
        strategy.bitgame = game if game is not None else controller.bitgame
        return strategy
    return controller


def verify(game_or_path: GameLike, controller: ControllerLike, **options: Any) -> "Report":
    """Check a strategy or counterstrategy against the game with the independent verifier.

    Parameters
    ----------
    game_or_path
        A game, or the specification file.
    controller
        A :class:`~mrsynth.controller.strategy.Strategy`, a :class:`networkx.DiGraph` of one
        (:mod:`mrsynth.controller.graph`), or a strategy JSON file (whose recorded options build
        the game when ``game_or_path`` is a file).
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
    """

    if isinstance(controller, (str, os.PathLike)):
        if isinstance(game_or_path, BitGame):

            if any(v is not None for v in options.values()):
                raise MrsynthError("load options apply to a file, not to a game already built")
            return _check(game_or_path, read_controller(controller, game_or_path))
        game, strategy = load_with_strategy(game_or_path, controller, **options)
        return _check(game, strategy)
    return _check(_game(game_or_path, **options), controller)


def _check(game: BitGame, controller: Any) -> "Report":
    if isinstance(controller, SymbolicController):
        return verify_symbolic(game, controller)
    return check(game, controller)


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
        game = _game(game_or_path, **options)
        if controller is None:
            solved = synthesize(game, solver)
            strategy = solved.controller
        elif isinstance(controller, (Strategy, SymbolicController)):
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
    options = merge(_given(None, None, fairness, at_most_one_completion, robotics_semantics),
                    None)
    runs = plan(parsed, motions=list(motions), region_encodings=list(region_encodings),
                backends=list(solvers), load_options=options)
    return run_all(runs, Limits(timeout=timeout, verify=check), jobs=jobs, progress=False)
