"""Independent check of a symbolic counterstrategy
(:mod:`mrsynth.controller.symbolic_counterstrategy`).

As :mod:`mrsynth.verifier.symbolic` does for strategies: its own BDD manager, the game's formulas
translated by :class:`~mrsynth.verifier.symbolic.Formulas`, the counterstrategy's roots copied in,
nothing from :mod:`mrsynth.solvers`.  The plays are those of the product of the states and the
counterstrategy's memory ``(j, i)``, updated as the counterstrategy says (its ``fresh``,
``start_j`` and ``env_goal_i``); from a reached (state, memory) the environment makes a move of
``move_{j,i}`` and the system answers with any reply ``rho_s`` allows (the checker's own
``rho_s``, not the counterstrategy's relation).  The checks follow the explicit ones
(:mod:`mrsynth.verifier.counterstrategy_checks`):

1. Initial states: each satisfies ``theta_e & theta_s`` and has a memory.  Default semantics:
   ``initial_input`` is one input satisfying ``theta_e`` and every output ``theta_s`` allows for
   it gives an initial state (so the system has no initial choice left outside them; none at all
   when ``theta_s`` has none); robotics semantics: there is an initial state.
2. Moves: from every reached (state, memory) the environment has a move, every move is allowed
   by ``rho_e``, the relation holds every system reply ``rho_s`` allows after it and nothing
   else, and every state a fresh transition reaches has a memory.
3. Liveness, on the product's own transitions: no play avoids an environment goal for ever
   (``nu Z. EX_{!J^e_i} Z`` empty) and no play meets every system goal infinitely often (the
   Emerson-Lei fair states ``nu Z. /\\_j mu Y. EX (Z & J^s_j | Y)`` empty).  A play that stops
   is one where the system has no reply: a dead end, lost by the system.

So every play consistent with the counterstrategy that keeps the system's safety either
deadlocks the system or meets every environment goal infinitely often while some system goal is
met only finitely often: the environment wins.
"""

from __future__ import annotations

import logging
from typing import Any

from ..controller.symbolic import current_name, next_name
from ..controller.symbolic_counterstrategy import SymbolicCounterstrategy
from ..errors import StrategyError
from ..game.bits import BitGame
from ..game.game import InitSemantics
from .report import DEFAULT_MAX_PER_CHECK, Problems, Report
from .symbolic import Formulas, describe

log = logging.getLogger(__name__)


def verify_symbolic_counterstrategy(bitgame: BitGame, counter: SymbolicCounterstrategy, *,
                                    max_per_check: int = DEFAULT_MAX_PER_CHECK,
                                    monitor: Any = None) -> Report:
    """Check a symbolic counterstrategy against ``bitgame`` (see the module docstring).

    ``monitor`` is the deadline, asked at every fixpoint iteration: an object with
    ``check(stage, **info)`` that raises once out of time (a
    :class:`mrsynth.solvers.progress.Monitor`); ``None`` for none.

    Raises
    ------
    StrategyError
        The counterstrategy is over other state bits than the game.
    """
    from dd import cudd

    def tick(step: str) -> None:
        if monitor is not None:
            monitor.check("verify", step=step)

    if tuple(counter.variables) != tuple(bitgame.state_bits) or \
            counter.n_inputs != len(bitgame.input_bits):
        raise StrategyError("the symbolic counterstrategy is over other state bits than the game")
    ms, ne = counter.n_sys_goals, counter.n_env_goals
    if ms < 1 or ne < 1 or len(counter.moves) != ms * ne or len(counter.relations) != ms * ne \
            or len(counter.starts) != ms or len(counter.env_goals) != ne:
        raise StrategyError("the symbolic counterstrategy's memory does not fit its roots")
    game = bitgame.game
    n, n_in = len(bitgame.state_bits), len(bitgame.input_bits)
    cur = [current_name(k) for k in range(n)]
    nxt = [next_name(k) for k in range(n)]
    xp = nxt[:n_in]
    back, forward = dict(zip(nxt, cur)), dict(zip(cur, nxt))
    b = cudd.BDD()
    b.configure(reordering=False)
    theirs = counter.bdd
    known = set(cur) | set(nxt)
    order = [v for v in sorted(theirs.vars, key=theirs.level_of_var) if v in known]
    b.declare(*(order + [v for v in cur + nxt if v not in set(order)]))

    def mine(u: Any) -> Any:
        return theirs.copy(u, b)

    moves = [mine(u) for u in counter.moves]
    relations = [mine(u) for u in counter.relations]
    memory_goals = [mine(u) for u in counter.env_goals]
    fresh = mine(counter.fresh)
    init, initial_input = mine(counter.init), mine(counter.initial_input)
    starts, before = [], b.false
    for u in counter.starts:
        u = mine(u)
        starts.append(u & ~before)
        before |= u
    has_memory = before
    forms = Formulas(b, bitgame)
    theta_e, theta_s = forms.conj(game.env_init), forms.conj(game.sys_init)
    rho_e, rho_s = forms.conj(game.env_safety), forms.conj(game.sys_safety)
    env_goals = [forms.bdd_of(g) for g in game.env_goals]
    sys_goals = [forms.bdd_of(g) for g in game.sys_goals]
    problems = Problems(max_per_check)
    and_exists = cudd.and_exists
    m = ms * ne

    def where(u: Any, names: list[str]) -> str:
        return describe(b, u, bitgame, names)

    # (1) initial states
    bad = init & ~(theta_e & theta_s)
    if bad != b.false:
        problems.add("initial", "an initial state violates theta_e & theta_s: " + where(bad, cur))
    if game.init_semantics is InitSemantics.ROBOTICS:
        if init == b.false:
            problems.add("initial", "no initial state (robotics initial semantics)")
    else:
        inputs_only = b.exist(cur[n_in:], initial_input) if n > n_in else initial_input
        if inputs_only != initial_input or initial_input == b.false:
            problems.add("initial", "the initial input is not a set of inputs, or empty")
        elif initial_input & ~theta_e != b.false:
            problems.add("initial", "the initial input violates theta_e: "
                         + where(initial_input & ~theta_e, cur[:n_in]))
        else:
            gap = initial_input & theta_s & ~init
            if gap != b.false:
                problems.add("initial", "an initial output the system may choose has no "
                             "initial state: " + where(gap, cur))
            if init & ~initial_input != b.false:
                problems.add("initial", "an initial state has another input than the initial "
                             "input: " + where(init & ~initial_input, cur))
    no_memory = init & ~has_memory
    if no_memory != b.false:
        problems.add("memory", "an initial state has no memory: " + where(no_memory, cur))

    # the product's transitions: the environment's move, every reply rho_s allows
    plays = [mv & rho_s for mv in moves]
    primed_starts = [b.let(forward, u) for u in starts]

    def index(j: int, i: int) -> int:
        return j * ne + i

    def successors(k: int, target: list[Any]) -> Any:
        """Over current and next bits: the transitions of memory ``k`` into ``target``."""
        j, i = divmod(k, ne)
        restart = b.false
        for jj, ps in enumerate(primed_starts):
            t = target[index(jj, 0)]
            if t != b.false:
                restart |= ps & b.let(forward, t)
        goal = memory_goals[i]
        on = b.let(forward, target[index(j, (i + 1) % ne)])
        stay = b.let(forward, target[k])
        return (fresh & restart) | (~fresh & ((goal & on) | (~goal & stay)))

    def pre(target: list[Any], guard: Any = None) -> list[Any]:
        out = []
        for k in range(m):
            t = plays[k] if guard is None else plays[k] & guard
            out.append(and_exists(t, successors(k, target), nxt))
        return out

    reach = [b.false] * m
    frontier = [b.false] * m
    for jj, u in enumerate(starts):
        frontier[index(jj, 0)] = init & u
    while any(f != b.false for f in frontier):
        tick("reachable states")
        new = [b.false] * m
        for k, f in enumerate(frontier):
            if f == b.false:
                continue
            reach[k] |= f
            j, i = divmod(k, ne)
            step = f & plays[k]
            restart = step & fresh
            for jj, ps in enumerate(primed_starts):
                new[index(jj, 0)] |= b.let(back, b.exist(cur, restart & ps))
            step &= ~fresh
            goal = memory_goals[i]
            new[index(j, (i + 1) % ne)] |= b.let(back, b.exist(cur, step & goal))
            new[k] |= b.let(back, b.exist(cur, step & ~goal))
        frontier = [u & ~r for u, r in zip(new, reach)]

    # (2) moves
    for k in range(m):
        here = reach[k]
        if here == b.false:
            continue
        name = f"memory {divmod(k, ne)}"
        idle = here & ~b.exist(xp, moves[k])
        if idle != b.false:
            problems.add("moves", f"{name}: no environment move in " + where(idle, cur))
        outside = here & moves[k] & ~rho_e
        if outside != b.false:
            problems.add("moves", f"{name}: an environment move violates rho_e: "
                         + where(outside, cur + xp))
        missing = here & plays[k] & ~relations[k]
        if missing != b.false:
            problems.add("moves", f"{name}: a system reply allowed by rho_s is not in the "
                         "relation: " + where(missing, cur + nxt))
        extra = here & relations[k] & ~plays[k]
        if extra != b.false:
            problems.add("moves", f"{name}: the relation holds a step that is not the "
                         "environment's move with a reply allowed by rho_s: "
                         + where(extra, cur + nxt))
        lost = here & plays[k] & fresh & ~b.let(forward, has_memory)
        if lost != b.false:
            problems.add("memory", f"{name}: a fresh transition reaches a state without "
                         "memory: " + where(lost, cur + nxt))

    # (3) liveness on the product
    for e, goal in enumerate(env_goals):
        z = list(reach)
        while True:
            tick("liveness")
            z_next = [r & p for r, p in zip(reach, pre(z, ~goal))]
            if z_next == z:
                break
            z = z_next
        for k, u in enumerate(z):
            if u != b.false:
                problems.add("liveness", f"a play avoids environment goal {e} for ever, from "
                             f"{where(u, cur)} with memory {divmod(k, ne)}")
                break
    z = list(reach)
    while True:
        tick("liveness")
        z_next = list(z)
        for goal in sys_goals:
            met = pre(z, goal)
            y = [b.false] * m
            while True:
                tick("liveness")
                y_next = [r & (a | c) for r, a, c in zip(z, met, pre(y))]
                if y_next == y:
                    break
                y = y_next
            z_next = [u & v for u, v in zip(z_next, y)]
        if z_next == z:
            break
        z = z_next
    for k, u in enumerate(z):
        if u != b.false:
            problems.add("liveness", "a play meets every system goal infinitely often, from "
                         f"{where(u, cur)} with memory {divmod(k, ne)}")
            break
    states = sum(int(b.count(r, nvars=n)) for r in reach if r != b.false)
    checked = {"reachable_nodes": states, "memories": m,
               "relation_nodes": sum(r.dag_size for r in relations)}
    result = problems.result()
    return Report(ok=not result, problems=result, checked=checked, kind="counterstrategy")
