"""``synthesize`` and its :class:`Result`: the synthesis functions of :mod:`mrsynth.api`.

What ``mrsynth synth`` runs, without the modules of the other commands.  Bounded synthesis
(:mod:`mrsynth.bounded`) and the controller's picture (:mod:`mrsynth.pictures.controller`) are
looked up in :mod:`mrsynth`'s table of names (PEP 562) when first used, so that a fixpoint
synthesis never loads them.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable

import mrsynth

from ..controller.graph import to_networkx
from ..controller.minimize import minimize_result
from ..controller.strategy import Strategy
from ..controller.strategy_json import write_strategy_json
from ..controller.symbolic import SymbolicController
from ..controller.symbolic_counterstrategy import (SYMBOLIC, SymbolicCounterstrategy,
                                                  write_symbolic_any)
from ..errors import MrsynthError, StrategyError
from ..game.bits import BitGame
from ..game.summary import html_table
from ..solvers import synthesize as solve
from ..solvers.progress import Monitor
from ..solvers.registry import DEFAULT_SOLVER
from ..spec.provenance import stamp
from .controllers import check_controller, explicit
from .games import GameLike, PathLike, game_of, game_summary

if TYPE_CHECKING:
    import networkx as nx

    from ..solvers.progress import Progress
    from ..verifier import Report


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
    controller: Strategy | SymbolicController | SymbolicCounterstrategy | None = None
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
        if isinstance(self.controller, SYMBOLIC):
            write_symbolic_any(self.controller, path)
            return
        Path(path).write_text(write_strategy_json(self.controller), encoding="utf-8")

    def __repr__(self) -> str:
        controller = "no controller" if self.controller is None else self._controller_size()
        verified = {True: "verified", False: "NOT verified", None: "not checked"}[self.verified]
        return (f"Result({self.answer}, {self.game.source.name!r}, solver {self.solver}, "
                f"{controller}, {verified}, {self.seconds:.2f} s)")

    def _controller_size(self) -> str:
        c = self.controller
        if isinstance(c, SYMBOLIC):
            return f"symbolic {c.kind} of {c.bdd_nodes} BDD nodes"
        return f"{c.kind} of {len(c)} nodes"

    def _repr_html_(self) -> str:
        rows = [("answer", self.answer), ("game", self.game.source.name),
                ("solver", self.solver),
                ("controller", "none" if self.controller is None else self._controller_size()),
                ("verified", {True: "yes", False: "NO", None: "not checked"}[self.verified]),
                ("solve time", f"{self.seconds:.3f} s")]
        return html_table(f"Result: {self.answer}", rows)

    def _repr_png_(self) -> bytes | None:
        if self.controller is None or isinstance(self.controller, SYMBOLIC):
            return None

        return mrsynth.controller_png(self.controller, self.game)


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
        solve, between two formulas while building the game, and between nodes (or images)
        of the check).  With ``bounded``: for the search of the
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
        The strategy's form: ``auto`` (default: the explicit machine while the machine built is
        within :data:`mrsynth.solvers.symbolic_extract.EXPLICIT_BUILT_BUDGET` moves, else
        symbolic; on back ends without BDDs always explicit), ``explicit``, or ``symbolic`` (bdd
        back end only); not with ``bounded``.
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
    game = game_of(game_or_path, lambda **info: monitor.check("load", **info),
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
        solved = mrsynth.bounded_synthesize(game, solver=solver, max_states=max_states, timeout=timeout)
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
            result.report = check_controller(game, made, monitor)
            timings["verify"] = timings["verification"] = time.perf_counter() - t0
            result.verified = result.report.ok
            monitor.check("verify", done=True)
    timings["total"] = time.perf_counter() - start
    return result
