"""Independent checker of explicit strategies and counterstrategies against a bit-level game.

The checker shares no code with the solvers: it reads the game's formulas, evaluates them on the
strategy's states and edges with the reference semantics :func:`mrsynth.logic.ast.evaluate`, and
enumerates moves with its own three-valued (Kleene) partial evaluator.  It model-checks the
explicit graph, in the spirit of networkx's ``validate_flows``: whatever produced the strategy,
the answer is re-checked from the specification alone.

The game semantics are those of SEMANTICS.md section 1 (slugs' turn order: the environment picks
``x'`` knowing ``(x, y)``, then the system picks ``y'`` knowing ``x'``; a player without a move
allowed by its safety loses; liveness goals are evaluated on transitions).

What is checked
---------------
For a strategy of the system (:func:`verify_strategy`):

1. Initial coverage.  ``FORALL_EXISTS``: every input ``x`` with ``theta_e(x)`` has an initial
   node with inputs ``x``; ``ROBOTICS``: every state satisfying ``theta_e & theta_s`` is an
   initial node.  Every initial node satisfies ``theta_e & theta_s``.
2. Every edge ``s -> t`` satisfies ``rho_e(s, x_t)`` and ``rho_s(s, t)``.
3. From every node, every environment move allowed by ``rho_e`` has exactly one successor with
   those inputs (a node where ``rho_e`` allows nothing needs no successor: the environment is
   stuck and the system wins).
4. Liveness: no cycle meets every environment goal while missing a system goal.

For a counterstrategy of the environment (:func:`verify_counterstrategy`), dually:

1. ``FORALL_EXISTS``: some input ``x`` with ``theta_e(x)`` has an initial node for every ``y``
   with ``theta_s(x, y)`` (``meta['initial_inputs']`` names ``x`` when no such ``y`` exists
   and the initial list is empty); ``ROBOTICS``: some initial node satisfies both initial
   conditions.  Every initial node satisfies ``theta_e & theta_s``.
2. At each node the successors agree on one environment move, and every system reply allowed by
   ``rho_s`` is a successor.  A node without successors must be a dead end for the system: its
   move, kept in ``meta['dead_end_moves'][node_id]``, satisfies ``rho_e`` and leaves the system
   no reply.
3. Every edge satisfies ``rho_e`` and ``rho_s``.
4. Liveness: every cycle meets every environment goal and misses some system goal.

In the liveness checks the edges on which the opponent has already broken its safety (for a
strategy: edges violating ``rho_e``; for a counterstrategy: edges violating ``rho_s``) are left
out: such plays are decided by safety, and those edges are reported by check 2 or 3 anyway.
Every node of the strategy is checked, reachable from an initial node or not.

References
----------
N. Piterman, A. Pnueli, Y. Sa'ar. Synthesis of Reactive(1) Designs. VMCAI 2006.
R. Bloem, B. Jobstmann, N. Piterman, A. Pnueli, Y. Sa'ar. Synthesis of Reactive(1) designs.
JCSS 78(3), 2012.

Modules
-------
:mod:`.three_valued`
    The Kleene partial evaluator and the enumeration of allowed moves.
:mod:`.checker`
    The parsed graph and what both kinds share (initial nodes, check 2, cycles).
:mod:`.strategy_checks`, :mod:`.counterstrategy_checks`
    Checks 1, 3 and 4 of each kind: :func:`verify_strategy`, :func:`verify_counterstrategy`.
:mod:`.report`
    The :class:`Report` and :func:`format_report`.
"""

from __future__ import annotations

from typing import Any

from ..controller.graph import from_networkx
from ..controller.strategy import Strategy
from ..errors import StrategyError
from ..game.bits import BitGame
from .counterstrategy_checks import verify_counterstrategy
from .report import DEFAULT_MAX_PER_CHECK, Report, format_report
from .strategy_checks import verify_strategy
from .three_valued import Key, allowed_assignments, evaluate3, restrict

__all__ = ["DEFAULT_MAX_PER_CHECK", "Key", "Report", "allowed_assignments", "evaluate3",
           "format_report", "restrict", "verify", "verify_counterstrategy", "verify_strategy"]


def verify(bitgame: BitGame, strategy: Strategy, *,
           max_per_check: int = DEFAULT_MAX_PER_CHECK, monitor: Any = None) -> Report:
    """Check ``strategy`` against ``bitgame``: :func:`verify_strategy` or
    :func:`verify_counterstrategy` according to ``strategy.kind``.

    ``strategy`` may also be a :class:`networkx.DiGraph` made by
    :func:`mrsynth.controller.graph.to_networkx` (or alike); it is read back first.
    ``monitor`` is the deadline, asked between nodes: an object with ``check(stage, **info)``
    that raises once out of time (a :class:`mrsynth.solvers.progress.Monitor`, which raises
    :class:`~mrsynth.errors.SynthesisTimeout`); ``None`` for none.

    Raises
    ------
    StrategyError
        If the kind is unknown or the strategy is over other variables than the game.
    """
    if not isinstance(strategy, Strategy):

        strategy = from_networkx(strategy, bitgame)
    if strategy.kind == "strategy":
        return verify_strategy(bitgame, strategy, max_per_check=max_per_check, monitor=monitor)
    if strategy.kind == "counterstrategy":
        return verify_counterstrategy(bitgame, strategy, max_per_check=max_per_check,
                                      monitor=monitor)
    raise StrategyError(f"unknown strategy kind {strategy.kind!r} "
                        "(expected 'strategy' or 'counterstrategy')")

