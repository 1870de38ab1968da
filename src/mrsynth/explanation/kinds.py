"""Deadlock or livelock: how the environment wins (Raman & Kress-Gazit, T-RO 2013, Sec. IV).

*Deadlock*: the environment can drive the system into a state where its safety allows no move
(or the initial condition leaves it no start).  A core without liveness lines is a deadlock,
since the environment then wins against a system that has only to keep moving.  The state is
the first dead end of the core game's counterstrategy; the safety lines that conflict there are
a minimal SAT core over the system's moves from that state after the environment's move
(:mod:`mrsynth.explanation.sat`).

*Livelock*: the system can always move, but the environment can keep a liveness goal from
ever being met: the core's goals, with the core's safety and initial lines that keep them away.
The stuck state is one on a cycle of the counterstrategy that the play can reach.

References
----------
V. Raman, H. Kress-Gazit. Explaining impossible high-level robot behaviors. IEEE T-RO 29(1),
2013.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

from ..controller.strategy import Strategy
from ..game.bits import BitGame
from .candidates import Candidate
from .sat import LineConflict


DEADLOCK, LIVELOCK = "deadlock", "livelock"


@dataclass
class Diagnosis:
    """What kind of defeat the core describes.

    Attributes
    ----------
    kind
        ``"deadlock"`` or ``"livelock"``.
    goals
        Livelock: the core's liveness lines (candidate indices); deadlock: empty.
    conflict
        Deadlock: the lines that leave no move in :attr:`state` (a minimal SAT core); livelock:
        the core's other lines, which keep the goals away.
    state
        Where the system is stuck: a state of the core game's bits (``None`` when the initial
        condition already leaves no start).
    move
        Deadlock: the environment's next inputs that leave no reply.
    initial
        Deadlock: the conflict is between initial lines (no start for the initial inputs).
    """

    kind: str
    goals: list[int] = field(default_factory=list)
    conflict: list[int] = field(default_factory=list)
    state: tuple[int, ...] | None = None
    move: tuple[int, ...] | None = None
    initial: bool = False


def diagnose(core_game: BitGame, cands: Sequence[Candidate], core: Sequence[int],
             counterstrategy: Strategy, *, at: int | None = None) -> Diagnosis:
    """Deadlock or livelock of ``core_game`` (the game of the core ``core`` of ``cands``), told
    from its ``counterstrategy``; ``at``: the node to tell it at (a dead end, or a node on a
    cycle), else the first dead end or a node on a cycle the play reaches."""
    goals = [k for k in core if cands[k].is_liveness]
    if goals:
        others = [k for k in core if k not in goals]
        state = counterstrategy.nodes[at].state if at is not None else \
            _cycle_state(counterstrategy)
        return Diagnosis(LIVELOCK, goals=goals, conflict=others, state=state)
    dead = counterstrategy.meta.get("dead_end_moves", {})
    if not counterstrategy.initial or not dead:
        x0 = tuple(counterstrategy.meta.get("initial_inputs", ()))
        lines = _conflict(core_game, cands, core, "sys_init",
                          dict(zip(((b, False) for b in core_game.input_bits), x0)))
        return Diagnosis(DEADLOCK, conflict=lines, state=None, move=x0 or None, initial=True)
    chosen = at if at is not None and (at in dead or str(at) in dead) else None
    node = counterstrategy.nodes[chosen if chosen is not None else min(int(k) for k in dead)]
    move = tuple(dead[node.id] if node.id in dead else dead[str(node.id)])
    fixed = {(b, False): v for b, v in zip(core_game.state_bits, node.state)}
    fixed.update({(b, True): v for b, v in zip(core_game.input_bits, move)})
    lines = _conflict(core_game, cands, core, "sys_safety", fixed)
    return Diagnosis(DEADLOCK, conflict=lines, state=node.state, move=move)


def _conflict(core_game: BitGame, cands: Sequence[Candidate], core: Sequence[int], part: str,
              fixed: dict) -> list[int]:
    """The core's lines of ``part`` that together allow nothing under ``fixed`` (minimal)."""
    mine = [k for k in core if cands[k].part == part]
    formulas = getattr(core_game.game, part)
    where = _positions(cands, core, part)  # slot of the full game -> index in the core game
    solver = LineConflict(core_game)
    try:
        for index, f in enumerate(formulas):
            if index not in where.values():
                solver.hard(f)
        selectors = {solver.soft([formulas[where[s]] for s in cands[k].slots]): k for k in mine}
        found = solver.minimal_core(list(selectors), solver.bits(fixed))
    finally:
        solver.close()
    return sorted(selectors[s] for s in (found or ()))


def _positions(cands: Sequence[Candidate], core: Sequence[int], part: str) -> dict:
    """Slot of the full game -> index of the same formula in ``core_game``'s ``part``."""
    kept = sorted(s[1] for k in core for s in cands[k].slots if s[0] == part)
    dropped = sorted(s[1] for k, c in enumerate(cands) if k not in core
                     for s in c.slots if s[0] == part)
    out = {}
    for index in kept:
        out[(part, index)] = index - sum(1 for d in dropped if d < index)
    return out


def _cycle_state(strategy: Strategy) -> tuple[int, ...] | None:
    """A state on a cycle of the counterstrategy (where the play keeps the goal away)."""
    import networkx as nx

    graph = nx.DiGraph()
    for node in strategy.nodes.values():
        graph.add_node(node.id)
        graph.add_edges_from((node.id, s) for s in node.successors)
    try:
        cycle = nx.find_cycle(graph, source=list(strategy.initial))
    except nx.NetworkXNoCycle:
        return None
    return strategy.nodes[cycle[0][0]].state
