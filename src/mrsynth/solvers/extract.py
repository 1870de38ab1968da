"""Explicit strategies and counterstrategies from the fixpoints, over any back end.

Strategy: the standard construction (Piterman, Pnueli, Sa'ar 2006, Sec. 4; Bloem et al. 2012,
Sec. 5): the memory is the system goal ``j`` pursued next.  In a state of rank ``k`` (the least
``k`` with the state in ``Y_j^k``) and the least env goal ``i`` with the state in ``X_{j,k,i}``, the
system answers an environment move ``x'`` with, in this order of preference,

1. a move satisfying ``J^s_j`` into Z (then it pursues goal ``j + 1``),
2. a move into ``Y_j^{k-1}`` (progress in rank),
3. a move satisfying ``!J^e_i`` into ``X_{j,k,i}`` (waiting for the environment to meet ``J^e_i``).

Counterstrategy: the environment's dual.  Its memory is the system goal ``j`` it denies and the
environment goal ``i`` it pursues next; the layer (rank of the outer mu) and the ``Xb`` rank are
read off the state.  See :func:`mrsynth.solvers.fixpoint.env_winning_region`.
"""

from __future__ import annotations

import logging
from typing import Any

from ..errors import SolverError
from ..logic import ast
from ..game.game import InitSemantics
from ..strategy import NodeNumbering, Strategy
from .base import Backend, InSet, State
from .fixpoint import EnvFixpoint, Fixpoint
from .progress import Monitor, unlimited

log = logging.getLogger(__name__)


def _first_index(backend: Backend, sets: list[Any], state: State) -> int | None:
    for k, s in enumerate(sets):
        if backend.contains(s, state):
            return k
    return None


def _strategy_initial_states(backend: Backend, z: Any) -> list[State]:
    game = backend.game
    good = backend.conj(backend.from_formula(game.theta_s), z)
    if game.init_semantics is InitSemantics.ROBOTICS:
        init = backend.conj(backend.from_formula(game.theta_e), good)
        return list(backend.states(init))
    out = []
    for x in backend.initial_inputs():
        s = backend.pick(good, inputs=x)
        if s is None:
            raise SolverError("initial input without a winning initial output: not realizable")
        out.append(s)
    return out


def extract_strategy(backend: Backend, fp: Fixpoint, *, max_nodes: int = 200_000,
                     monitor: Monitor | None = None) -> Strategy:
    """The system's explicit strategy over the part reachable from the initial states.

    ``monitor`` is told the number of nodes before each node is expanded and may stop the
    extraction (:class:`~mrsynth.errors.SynthesisTimeout`).
    """
    monitor = monitor or unlimited()
    if not fp.complete:
        raise SolverError("the fixpoint stopped early (unrealizable): it has no strategy")
    game = backend.game
    sys_goals, env_goals = game.sys_goals, game.env_goals
    n_goals = len(sys_goals)
    numbering: NodeNumbering[tuple[State, int]] = NodeNumbering("strategy", max_nodes)
    succ: dict[int, list[int]] = {}

    def node(state: State, j: int) -> int:
        return numbering.id((state, j))

    option_lists: dict[tuple[int, int | None, int | None], list[tuple[ast.Formula, int]]] = {}

    def replies_wanted(j: int, k: int | None, i: int | None) -> list[tuple[ast.Formula, int]]:
        """The targets of a state of goal ``j``, rank ``k``, env goal ``i``, most preferred first
        (built once per triple: back ends may cache what they derive from a target)."""
        key = (j, k, i)
        if key not in option_lists:
            ranks = fp.goals[j]
            if k is None:  # an initial state outside the care set: one step into Z
                options = [(InSet(fp.z_care), j)]
            else:
                options = [(ast.conj(sys_goals[j], InSet(fp.z)), (j + 1) % n_goals)]
                if k > 0:
                    options.append((InSet(ranks.y[k - 1]), j))
                options.append((ast.conj(ast.neg(env_goals[i]), InSet(ranks.x[k][i])), j))
            option_lists[key] = options
        return option_lists[key]

    initial = tuple(dict.fromkeys(node(s, 0) for s in _strategy_initial_states(backend, fp.z)))
    for (state, j), me in numbering.unexpanded():
        monitor.check("strategy", nodes=len(numbering.ids))
        ranks = fp.goals[j]
        k = _first_index(backend, ranks.y, state)
        if k is None:
            if not backend.contains(fp.z, state):
                raise SolverError(f"strategy reached a state outside the winning region: {state}")
            options = replies_wanted(j, None, None)
        else:
            options = replies_wanted(j, k, _first_index(backend, ranks.x[k], state))
        out: list[int] = []
        for x_next, y_next, chosen in backend.answer_moves(state, [t for t, _ in options]):
            if y_next is None:
                raise SolverError(f"no winning reply in state {state} to input {x_next}")
            out.append(node(x_next + y_next, options[chosen][1]))
        succ[me] = out
    nodes = numbering.nodes(succ, memory=lambda key: key[1])
    return Strategy("strategy", backend.bitgame.state_bits, backend.n_inputs, nodes, initial)


def extract_counterstrategy(backend: Backend, fp: Fixpoint, efp: EnvFixpoint, *,
                            max_nodes: int = 200_000, monitor: Monitor | None = None) -> Strategy:
    """The environment's explicit counterstrategy from a losing initial state.

    ``monitor`` may stop the extraction, as in :func:`extract_strategy`.
    """
    monitor = monitor or unlimited()
    game = backend.game
    sys_goals, env_goals = game.sys_goals, game.env_goals
    n_env = len(env_goals)
    meta: dict[str, Any] = {"dead_end_moves": {}}
    numbering: NodeNumbering[tuple[State, int, int, int]] = NodeNumbering("counterstrategy",
                                                                          max_nodes)
    succ: dict[int, list[int]] = {}

    def locate(state: State) -> tuple[int, int]:
        for m, layer in enumerate(efp.layers):
            for j, yb in enumerate(layer.yb):
                if backend.contains(yb, state):
                    return m, j
        if backend.contains(efp.zb, state):
            return -1, 0  # an initial state outside the care set
        raise SolverError(f"counterstrategy reached a state the system wins: {state}")

    def node(state: State, m: int, j: int, i: int) -> int:
        return numbering.id((state, m, j, i))

    def fresh(state: State) -> int:
        m, j = locate(state)
        return node(state, m, j, 0)

    lose = efp.zb
    if game.init_semantics is InitSemantics.ROBOTICS:
        init = backend.conj(backend.conj(backend.from_formula(game.theta_e),
                                         backend.from_formula(game.theta_s)), lose)
        start = backend.pick(init)
        if start is None:
            raise SolverError("no losing initial state: the specification is realizable")
        initial = (fresh(start),)
    else:
        good = backend.conj(backend.from_formula(game.theta_s), fp.z)
        x0 = backend.uncovered_initial_input(good)
        if x0 is None:
            raise SolverError("every initial input is covered: the specification is realizable")
        meta["initial_inputs"] = list(x0)
        starts = list(backend.states(backend.from_formula(game.theta_s), inputs=x0))
        initial = tuple(fresh(s) for s in starts)
    for (state, m, j, i), me in numbering.unexpanded():
        monitor.check("counterstrategy", nodes=len(numbering.ids))
        if m < 0:
            x_next = backend.env_choice(state, InSet(efp.zb_care))
            if x_next is None:
                raise SolverError(f"no winning environment move in state {state}")
            out = [fresh(tuple(x_next) + tuple(y)) for y in backend.sys_replies(state, x_next)]
            if not out:
                meta["dead_end_moves"][me] = list(x_next)
            succ[me] = out
            continue
        layer = efp.layers[m]
        iterates = layer.xb[j][i]
        l = _first_index(backend, iterates, state)
        if l is None:
            raise SolverError(f"counterstrategy state {state} outside its attractor")
        lower = InSet(iterates[l - 1]) if l > 0 else ast.FALSE
        target = ast.conj(ast.disj(ast.neg(sys_goals[j]), InSet(layer.below)),
                          InSet(layer.yb[j]), ast.disj(env_goals[i], lower))
        x_next = backend.env_choice(state, target)
        if x_next is None:
            raise SolverError(f"no winning environment move in state {state}")
        out = []
        for y_next in backend.sys_replies(state, x_next):
            nxt = tuple(x_next) + tuple(y_next)
            if backend.contains(layer.below, nxt):
                out.append(fresh(nxt))
                continue
            met = _holds(env_goals[i], backend.bitgame.state_bits, state, nxt)
            i_next = (i + 1) % n_env if met else i
            out.append(node(nxt, m, j, i_next))
        if not out:
            meta["dead_end_moves"][me] = list(x_next)
        succ[me] = out
    nodes = numbering.nodes(succ, memory=lambda key: key[3])
    return Strategy("counterstrategy", backend.bitgame.state_bits, backend.n_inputs, nodes,
                    tuple(dict.fromkeys(initial)), meta)


def _holds(formula: ast.Formula, names: tuple[str, ...], state: State, nxt: State) -> bool:
    """Evaluate a transition formula on the concrete step ``state -> nxt``."""
    env = {(n, False): bool(v) for n, v in zip(names, state)}
    env.update({(n, True): bool(v) for n, v in zip(names, nxt)})
    return bool(ast.evaluate(formula, env))
