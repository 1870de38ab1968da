"""Realizability, strategy and counterstrategy from any back end."""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field
from typing import Any, Callable

from ..controller.minimize import minimize_result
from ..controller.strategy import Strategy
from ..controller.symbolic import SymbolicController
from ..controller.symbolic_counterstrategy import SymbolicCounterstrategy
from ..errors import GameTooLargeError, SolverError
from ..game.bits import BitGame
from ..game.game import InitSemantics
from .auto import build
from .extract import RANKS, count_moves, extract_counterstrategy, extract_strategy
from .fixpoint import env_winning_region, winning_region
from .progress import Monitor
from .registry import DEFAULT_SOLVER
from .symbolic_counter_extract import extract_symbolic_counterstrategy
from .symbolic_extract import EXPLICIT_BUILT_BUDGET, extract_symbolic_strategy

log = logging.getLogger(__name__)


@dataclass
class SynthesisResult:
    """What solving a game gives: the answer, the controller or counterstrategy, the work done.

    ``symbolic`` is the symbolic strategy (:mod:`mrsynth.controller.symbolic`) when that form was
    chosen (then ``strategy`` is ``None``); ``timings`` the seconds of each phase that ran:
    ``fixpoint`` (the winning region and the answer), ``extraction`` (the controller, symbolic or
    explicit, the environment's fixpoint of a counterstrategy included), ``minimisation``.
    """

    realizable: bool
    solver: str
    seconds: float
    strategy: Strategy | None = None
    counterstrategy: Strategy | None = None
    stats: dict[str, Any] = field(default_factory=dict)
    symbolic: SymbolicController | SymbolicCounterstrategy | None = None
    timings: dict[str, float] = field(default_factory=dict)


def initial_states_win(backend, z) -> bool:
    """Whether the initial condition holds in ``z`` under the game's initial semantics."""
    game = backend.game
    good = backend.conj(backend.from_formula(game.theta_s), z)
    if game.init_semantics is InitSemantics.ROBOTICS:
        init = backend.conj(backend.from_formula(game.theta_e), backend.from_formula(game.theta_s))
        return backend.subset(init, z)
    return backend.uncovered_initial_input(good) is None


def is_realizable(backend, fp) -> bool:
    """Read realizability off the winning region Z under the game's initial semantics."""
    return initial_states_win(backend, fp.z)


def solve_fixpoint(backend, *, monitor: Monitor | None = None, keep_ranks: bool = True):
    """The winning region, stopped early once an initial state is lost (see ``lost`` of
    :func:`~mrsynth.solvers.fixpoint.winning_region`); ``keep_ranks=False`` keeps no strategy
    memory (realizability only)."""
    return winning_region(backend, lost=lambda z: not initial_states_win(backend, z),
                          monitor=monitor, keep_ranks=keep_ranks)


#: the forms of a strategy :func:`synthesize` builds
CONTROLLERS = ("explicit", "symbolic", "auto")

#: back ends that extract ``progress`` replies about as fast as ``canonical`` ones (a relational
#: step or an array evaluation per target); pysat and z3 need one solver session per move
PROGRESS_BACKENDS = ("explicit", "bdd", "oxidd")


def default_reply(bitgame: BitGame, solver: str | None = None) -> str:
    """The reply rule used when none is given.

    ``progress`` for a task's game in the interleaved motion model solved by the explicit or a
    BDD back end (bdd, oxidd; so also by ``auto``, which picks explicit or bdd), ``canonical``
    otherwise.

    Why (``experiments/results/interleaving_speedup.md``): with interleaved motion the canonical
    rule keeps every robot but the one of the goal pursued still, so the robots seldom move
    together (0-5 % of the steps on the patrol family, and the interleaved controller is barely
    faster than one robot at a time), while ``progress`` moves two or more robots in 60-90 % of
    the steps.  One robot at a time there is nothing to gain (at most one robot moves per step),
    and slugs files have no motion model.  On pysat and z3 ``progress`` is several times slower
    to extract (one solver session per move; Example 1: 55 s against 10 s with pysat), so
    they keep ``canonical`` unless asked.

    ``time`` replies with the goals in any order (``--reply time --goal-order any``) finish
    sooner still in simulated time (1.25-1.77x faster than ``progress`` on Example 1 and the 3x3
    and 4x4 patrols, 20 seeds), but they are not the default: they score every reply of every
    move, and on Example 1 interleaved their extraction took 31 s against 2.1 s for ``progress``
    (one run each, side by side), which a default must not cost every user.
    """
    motion = bitgame.source.meta.get("motion")
    if motion == "interleaved" and solver in PROGRESS_BACKENDS:
        return "progress"
    return "canonical"


def default_goal_order(bitgame: BitGame, reply: str) -> str:
    """The goal order used when none is given: ``any`` with ``time`` replies (the pair the
    measurements favour, see :func:`default_reply`), else ``round-robin`` (the standard
    construction's, and the only one ``progress`` replies follow)."""
    return "any" if reply == "time" else "round-robin"


def synthesize(bitgame: BitGame, solver: str = DEFAULT_SOLVER, *, strategy: bool = True,
               counterstrategy: bool = True, options: dict[str, Any] | None = None,
               monitor: Monitor | None = None, reply: str | None = None,
               goal_order: str | None = None, minimize: bool | str = True, controller: str = "explicit",
               on_answer: Callable[[bool], None] | None = None,
               explicit_budget: int = EXPLICIT_BUILT_BUDGET) -> SynthesisResult:
    """Solve ``bitgame`` with back end ``solver``.

    Parameters
    ----------
    bitgame
        The bit-level game.
    solver
        A registry name (``explicit``, ``pysat``, ``z3``, ``bdd``) or ``auto``: the back end
        :func:`~mrsynth.solvers.auto.choose_backend` picks; ``result.solver`` names it and
        ``result.stats["auto"]`` says why.
    strategy, counterstrategy
        Whether to build the explicit strategy (realizable) or counterstrategy (unrealizable).
    options
        Keyword options of the back end.
    monitor
        Told how far the solve has got; its deadline stops it with
        :class:`~mrsynth.errors.SynthesisTimeout` (default: no deadline).
    reply
        The strategy's reply rule (:data:`mrsynth.solvers.extract.REPLY_RULES`); default
        :func:`default_reply`.
    goal_order
        The order the strategy pursues the system goals in
        (:data:`mrsynth.solvers.timed_extract.GOAL_ORDERS`); default :func:`default_goal_order`.
    minimize
        Minimise the strategy (:func:`mrsynth.controller.minimize.minimize_result`): ``True`` or a mode of
        :data:`mrsynth.controller.minimize.MODES` (``True`` is ``keep-progress``), ``False`` to keep it as
        extracted; the size before is kept in ``stats['strategy_states_unminimized']``.
    controller
        The form of the strategy (:data:`CONTROLLERS`): ``explicit`` (a Mealy machine),
        ``symbolic`` (BDDs, bdd back end only: :class:`SolverError` on another) or ``auto``:
        on the bdd back end the explicit extraction runs with a budget of ``explicit_budget``
        moves, counted on the machine as it is built, and the symbolic controller is built
        instead once the budget is passed (so the explicit machine kept is always within it, and
        no symbolic controller is built when it fits); explicit on back ends without BDDs.  The
        choice and what was counted are in ``stats["controller"]`` and
        ``stats["controller_reason"]``, the moves of the explicit machine in
        ``stats["strategy_moves"]``.  The same holds for a counterstrategy
        (:mod:`~mrsynth.solvers.symbolic_counter_extract`).
    on_answer
        Called with the answer the moment the fixpoint decides it, before any extraction.
    explicit_budget
        The budget of ``controller="auto"`` in moves (default
        :data:`~mrsynth.solvers.symbolic_extract.EXPLICIT_BUILT_BUDGET`).
    """
    if controller not in CONTROLLERS:
        raise SolverError(f"unknown controller form {controller!r} (choose from "
                          f"{', '.join(CONTROLLERS)})")
    start = time.perf_counter()
    backend, solver, chosen = build(bitgame, solver, options,
                                    strategy=bool(strategy or counterstrategy),
                                    symbolic=controller == "symbolic")
    if controller == "symbolic" and (strategy or counterstrategy) and backend.name != "bdd":
        raise SolverError(f"symbolic controllers need the bdd back end, not {backend.name} "
                          "(use --solver bdd or --controller explicit)")
    # realizability only: no strategy memory (and the faster each-goal Y iteration)
    fp = solve_fixpoint(backend, monitor=monitor, keep_ranks=bool(strategy or counterstrategy))
    realizable = is_realizable(backend, fp)
    result = SynthesisResult(realizable=realizable, solver=solver, seconds=0.0)
    result.timings["fixpoint"] = time.perf_counter() - start
    if on_answer is not None:
        on_answer(realizable)
    result.stats["fixpoint_iterations"] = dict(fp.iterations)
    if chosen is not None:
        result.stats["auto"] = {"solver": chosen.solver, "reason": chosen.reason}
    t0 = time.perf_counter()
    if realizable and strategy:
        rule = default_reply(bitgame, solver) if reply is None else reply
        order = default_goal_order(bitgame, rule) if goal_order is None else goal_order

        def explicit(max_moves: int | None) -> Strategy:
            built = extract_strategy(backend, fp, reply=rule, monitor=monitor, goal_order=order,
                                     max_moves=max_moves)
            built.meta["reply"] = rule
            built.meta["goal_order"] = order
            result.stats["reply"] = rule
            result.stats["goal_order"] = order
            return built

        form, reason, result.strategy = _choose(
            controller, backend.name, result.stats, explicit_budget, explicit, "strategy")
        if form == "symbolic":
            result.symbolic = extract_symbolic_strategy(backend, fp, monitor=monitor)
        result.stats["controller"], result.stats["controller_reason"] = form, reason
    elif not realizable and counterstrategy:
        efp = env_winning_region(backend, monitor=monitor)
        result.stats["env_fixpoint_iterations"] = dict(efp.iterations)
        form, reason, result.counterstrategy = _choose(
            controller, backend.name, result.stats, explicit_budget,
            lambda max_moves: extract_counterstrategy(backend, fp, efp, monitor=monitor,
                                                      max_moves=max_moves),
            "counterstrategy")
        if form == "symbolic":
            result.symbolic = extract_symbolic_counterstrategy(backend, fp, efp, monitor=monitor)
        result.stats["controller"], result.stats["controller_reason"] = form, reason
    if result.symbolic is not None:
        result.symbolic.meta["solver"] = solver
        result.stats["symbolic_bdd_nodes"] = result.symbolic.bdd_nodes
    if result.strategy is not None or result.counterstrategy is not None \
            or result.symbolic is not None:
        result.timings["extraction"] = time.perf_counter() - t0
    result.stats.update(backend.stats())
    t0 = time.perf_counter()
    if minimize:
        minimize_result(bitgame, result, **({} if minimize is True else {"mode": minimize}))
        if result.strategy is not None:
            result.timings["minimisation"] = time.perf_counter() - t0
    elif result.strategy is not None:
        result.strategy.meta.pop(RANKS, None)
    result.seconds = time.perf_counter() - start
    for s in (result.strategy, result.counterstrategy):
        if s is not None:
            s.meta.setdefault("solver", solver)
    return result


def _choose(controller: str, backend_name: str, stats: dict[str, Any], budget: int,
            explicit: Callable[[int | None], Strategy], kind: str
            ) -> tuple[str, str, Strategy | None]:
    """``(form, reason, explicit machine or None)`` of a strategy or counterstrategy.

    ``explicit(max_moves)`` extracts the explicit machine (raising
    :class:`~mrsynth.errors.GameTooLargeError` past ``max_moves``); the symbolic form is built
    by the caller when ``form`` is ``"symbolic"``.  ``auto`` on bdd: the explicit extraction
    within ``budget`` moves, else symbolic; the reason says what was counted.
    """
    if controller == "symbolic":
        return "symbolic", "asked for (--controller symbolic)", None
    if controller == "explicit":
        built = explicit(None)
        stats["strategy_moves"] = count_moves(built)
        return "explicit", "asked for", built
    if backend_name != "bdd":
        built = explicit(None)
        stats["strategy_moves"] = count_moves(built)
        return "explicit", f"the {backend_name} back end keeps no BDDs", built
    try:
        built = explicit(budget)
    except GameTooLargeError as err:
        log.info("%s kept symbolic: %s", kind, err)
        return "symbolic", f"{err}: symbolic", None
    moves = stats["strategy_moves"] = count_moves(built)
    return "explicit", (f"the explicit {kind} built has {len(built)} states and {moves} moves: "
                        f"within the explicit budget of {budget} moves"), built
