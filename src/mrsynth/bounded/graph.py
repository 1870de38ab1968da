"""The part of a game a winning controller can visit, listed state by state.

A winning controller only ever visits winning states (every state a winning play passes through
is winning), so the explicit encodings of bounded synthesis range over the states reachable from
the winning initial states along transitions that stay inside the winning region ``Z``: every
environment move allowed by rho_e, and every system reply allowed by rho_s that lands in ``Z``.
Each transition carries the system and environment goals it satisfies (goals are read on
transitions, SEMANTICS.md section 1), as bit masks.

The initial obligations are kept as *groups*: the controller must pick one state (and a memory
state) in every group.  Under slugs' default semantics (``FORALL_EXISTS``) there is one group per
initial input ``x0``, holding the states ``(x0, y0)`` in ``Z`` with theta_s; under the robotics
semantics every state satisfying both initial conditions is a group of its own.
"""

from __future__ import annotations

import logging
import time
from collections import deque
from dataclasses import dataclass, field
from typing import Any

from ..errors import GameTooLargeError, SolverError
from ..game.game import InitSemantics
from ..solvers.base import Backend, State
from ..solvers.explicit_backend import evaluate_array
from .timeout import Timeout


log = logging.getLogger(__name__)


@dataclass(frozen=True)
class Move:
    """One environment move ``x'`` from a state and the system's admissible replies.

    ``successors[r]`` is the index of the state ``(x', y'_r)``; ``sys_met[r]`` and ``env_met[r]``
    are the masks of the system and environment goals the transition satisfies (bit ``j`` set when
    goal ``j`` holds).
    """

    inputs: tuple[int, ...]
    successors: tuple[int, ...]
    sys_met: tuple[int, ...]
    env_met: tuple[int, ...]


@dataclass
class WinningGraph:
    """The winning part of a game reachable from its initial states, explicitly.

    Attributes
    ----------
    states
        State index -> state (a 0/1 tuple over ``bitgame.state_bits``).
    index
        State -> state index.
    moves
        State index -> the environment's moves from it (empty: the environment is stuck there).
    groups
        The initial obligations: the controller picks one state of every group.
    n_sys, n_env
        The number of system and environment goals (an empty list of goals counts as one goal
        ``true``).
    """

    states: list[State]
    index: dict[State, int]
    moves: list[tuple[Move, ...]]
    groups: list[tuple[int, ...]]
    n_sys: int
    n_env: int
    meta: dict[str, Any] = field(default_factory=dict)

    @property
    def n_transitions(self) -> int:
        return sum(len(m.successors) for moves in self.moves for m in moves)

    @property
    def n_moves(self) -> int:
        return sum(len(moves) for moves in self.moves)


def initial_groups(backend: Backend, z: Any) -> list[tuple[State, ...]] | None:
    """The initial obligations as groups of winning states, or ``None`` when one group is empty.

    An empty group means the game is unrealizable: some initial input has no winning initial
    output (``FORALL_EXISTS``) or some initial state is losing (``ROBOTICS``).
    """
    game = backend.game
    good = backend.conj(backend.from_formula(game.theta_s), z)
    if game.init_semantics is InitSemantics.ROBOTICS:
        init = backend.conj(backend.from_formula(game.theta_e), backend.from_formula(game.theta_s))
        states = list(backend.states(init))
        if any(not backend.contains(z, s) for s in states):
            return None
        return [(s,) for s in states]
    groups = []
    for x in backend.initial_inputs():
        group = tuple(backend.states(good, inputs=x))
        if not group:
            return None
        groups.append(group)
    return groups


def winning_graph(backend: Backend, z: Any, *, max_states: int = 50_000,
                  max_transitions: int = 1_000_000,
                  deadline: float | None = None) -> WinningGraph:
    """List the winning part of ``backend``'s game reachable from the initial states.

    Parameters
    ----------
    backend
        A back end whose fixpoint gave ``z``; its explicit queries (:meth:`~Backend.env_moves`,
        :meth:`~Backend.sys_replies`, :meth:`~Backend.contains`) are used.
    z
        The system's winning region, a set of ``backend``.
    max_states, max_transitions
        Size limits.
    deadline
        A :func:`time.perf_counter` time after which to give up
        (:class:`~mrsynth.bounded.sat_encoding.Timeout`).

    Raises
    ------
    SolverError
        If an initial group is empty (the game is unrealizable: check before) or a winning state
        has a move without a reply into ``z`` (an inconsistent fixpoint).
    GameTooLargeError
        Over a size limit.
    """
    import numpy as np

    bitgame = backend.bitgame
    game = backend.game
    groups_states = initial_groups(backend, z)
    if groups_states is None:
        raise SolverError("an initial obligation has no winning state: the game is unrealizable")
    states: list[State] = []
    index: dict[State, int] = {}
    queue: deque[int] = deque()

    def add(s: State) -> int:
        k = index.get(s)
        if k is None:
            if len(states) >= max_states:
                raise GameTooLargeError(
                    f"the winning part of the game has more than {max_states} states; "
                    "use the z3 encoding of bounded synthesis")
            k = index[s] = len(states)
            states.append(s)
            queue.append(k)
        return k

    groups = [tuple(add(s) for s in g) for g in groups_states]
    raw: list[list[tuple[tuple[int, ...], list[int]]]] = []
    n_trans = 0
    while queue:
        k = queue.popleft()            # states are numbered in the order they are queued
        s = states[k]
        if deadline is not None and time.perf_counter() > deadline:
            raise Timeout
        out = []
        for x in backend.env_moves(s):
            x = tuple(x)
            succ = []
            for y in backend.sys_replies(s, x):
                t = x + tuple(y)
                if backend.contains(z, t):
                    succ.append(add(t))
            if not succ:
                raise SolverError(f"winning state {s} has no reply into the winning region "
                                  f"to the move {x}")
            n_trans += len(succ)
            if n_trans > max_transitions:
                raise GameTooLargeError(
                    f"the winning part of the game has more than {max_transitions} transitions; "
                    "use the z3 encoding of bounded synthesis")
            out.append((x, succ))
        raw.append(out)
    sys_goals, env_goals = game.sys_goals, game.env_goals
    src = np.array([k for k, moves in enumerate(raw) for _, succ in moves for _ in succ],
                   dtype=np.int64)
    dst = np.array([t for moves in raw for _, succ in moves for t in succ], dtype=np.int64)
    matrix = np.array(states, dtype=bool).reshape(len(states), len(bitgame.state_bits))
    col = {name: c for c, name in enumerate(bitgame.state_bits)}

    def leaf(v):
        rows = dst if v.primed else src
        return matrix[rows, col[v.name]]

    def masks(goals) -> np.ndarray:
        out = np.zeros(len(src), dtype=np.int64)
        for j, g in enumerate(goals):
            out |= evaluate_array(g, leaf, len(src)).astype(np.int64) << j
        return out

    sys_mask, env_mask = masks(sys_goals).tolist(), masks(env_goals).tolist()
    moves: list[tuple[Move, ...]] = []
    pos = 0
    for k, entry in enumerate(raw):
        row = []
        for x, succ in entry:
            n = len(succ)
            row.append(Move(x, tuple(succ), tuple(sys_mask[pos:pos + n]),
                            tuple(env_mask[pos:pos + n])))
            pos += n
        moves.append(tuple(row))
    graph = WinningGraph(states, index, moves, groups, len(sys_goals), len(env_goals))
    log.info("winning graph: %d states, %d moves, %d transitions, %d initial groups",
             len(states), graph.n_moves, graph.n_transitions, len(groups))
    return graph
