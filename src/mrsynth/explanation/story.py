"""The environment's winning play in words, over the task's names.

:func:`state_text` reads a state of the bit-level game as the task speaks of it (``robot1 in
r1``, ``robot1 heading to r2``, ``robot1.glass``); :func:`play_lines` follows one play of a
counterstrategy to the state where the system is stuck (a dead end) or to where the play starts
to repeat; :func:`physics_story` acts the counterstrategy out in the simulator, as ``mrsynth
simulate --environment counterstrategy`` does, and tells it with
:func:`mrsynth.sim.report.environment_story`.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field
from typing import Sequence

from ..controller.strategy import Strategy
from ..errors import MrsynthError
from ..game.bits import BitGame
from ..game.words import Words
from ..logic import ast
from ..sim.abstraction import DiscreteModel
from ..sim.executor import ExecutorOptions, generators, simulate
from ..sim.report import environment_story, unmeetable_goals

log = logging.getLogger(__name__)


def _names(bitgame: BitGame) -> tuple[dict[str, tuple[str, str]], dict[str, str]]:
    """Region variable -> (robot, "in" or "heading"); Boolean variable -> ``robot.name``
    (from :class:`mrsynth.game.words.Words`, the one translation of the game's names)."""
    words = Words(bitgame)
    regions: dict[str, tuple[str, str]] = {}
    booleans: dict[str, str] = {}
    for v in bitgame.source.variables:
        name = words.name(v.name)
        if name == v.name or "." not in name:
            continue
        robot, role = name.split(".", 1)
        if v.is_bool:
            booleans[v.name] = name
        elif role in ("in", "heading"):
            regions[v.name] = (robot, role)
    return regions, booleans


def values_text(bitgame: BitGame, values: dict, *, only: Sequence[str] | None = None) -> str:
    """Finite-domain values (as :meth:`BitGame.decode_state` gives them) in the task's words."""
    regions, booleans = _names(bitgame)
    located = {var: value for var, value in values.items() if var in regions
               and regions[var][1] == "in"}
    words = []
    for var, value in values.items():
        if only is not None and var not in only:
            continue
        if var in regions:
            robot, role = regions[var]
            if role == "in":
                words.append(f"{robot} in {value}")
            else:
                where = next((v for w, v in located.items() if regions[w][0] == robot), None)
                if value != where:
                    words.append(f"{robot} heading to {value}")
                elif only is not None:  # asked for: the activation came back to the location
                    words.append(f"{robot} stops in {value}")
        elif isinstance(value, bool):
            name = booleans.get(var, var)
            words.append(name if value else f"!{name}")
        else:
            words.append(f"{var} = {value}")
    return ", ".join(words) if words else "(nothing)"


def state_text(bitgame: BitGame, state: Sequence[int]) -> str:
    """A state of ``bitgame`` in the task's words."""
    return values_text(bitgame, bitgame.decode_state(state))


def inputs_text(bitgame: BitGame, inputs: Sequence[int]) -> str:
    """An assignment of the input bits (the environment's move) in the task's words."""
    state = tuple(inputs) + (0,) * len(bitgame.output_bits)
    env = [v.name for v in bitgame.source.inputs]
    return values_text(bitgame, bitgame.decode_state(state), only=env)


def play_lines(bitgame: BitGame, strategy: Strategy, *, max_steps: int = 8) -> list[str]:
    """One play of a counterstrategy, a line a step: the changes each step makes, until a dead
    end (the system has no move), a state seen before, or ``max_steps``."""
    if not strategy.initial:
        return ["no start: the system's initial condition allows no state for the "
                "environment's first inputs"]
    node = strategy.nodes[strategy.initial[0]]
    previous = bitgame.decode_state(node.state)
    lines = [f"start: {values_text(bitgame, previous)}"]
    seen = {node.id: 0}
    dead = strategy.meta.get("dead_end_moves", {})
    for step in range(1, max_steps + 1):
        if not node.successors:
            move = dead.get(node.id)
            what = f" after the environment's move to {inputs_text(bitgame, move)}" \
                if move is not None else ""
            lines.append(f"stuck: the system's safety allows no move{what}")
            return lines
        node = strategy.nodes[node.successors[0]]
        now = bitgame.decode_state(node.state)
        changed = [v for v in now if now[v] != previous.get(v)]
        lines.append(f"step {step}: {values_text(bitgame, now, only=changed)}"
                     if changed else f"step {step}: nothing changes")
        previous = now
        if node.id in seen:
            back = "the start" if seen[node.id] == 0 else f"step {seen[node.id]}"
            lines.append(f"and so on: the play is back at {back}")
            return lines
        seen[node.id] = step
    return lines


def physics_story(bitgame: BitGame, counterstrategy: Strategy, *, seed: int = 0,
                  steps: int = 30) -> str | None:
    """The counterstrategy acted out in the simulator and told in one sentence, or ``None``
    when the game has no workspace (a slugs file) or the simulated run cannot be made."""

    try:
        model = DiscreteModel(bitgame)
        run_rng, _ = generators(seed)
        trace = simulate(bitgame, counterstrategy, rng=run_rng,
                         options=ExecutorOptions(max_steps=steps))
    except MrsynthError as err:
        log.info("no simulated story: %s", err)
        return None
    return environment_story(trace, model, unmeetable_goals(model, counterstrategy))


# ----------------------------------------------------------------------------- best-effort play


#: The most states the cooperative distances to a goal are computed over (see :class:`Effort`).
EFFORT_STATES = 20_000


@dataclass
class Play:
    """One play of a counterstrategy, the system trying its best move at every step.

    Attributes
    ----------
    lines
        The play in words, a line a step, ending with the summary.
    kind
        ``"deadlock"`` (the play ends where the system has no move) or ``"livelock"`` (it
        repeats without meeting :attr:`goal`).
    goal
        The system goal (index into the game's goals) the play keeps away (livelock), or the
        goal the system pursued when stuck (deadlock).
    states
        Every state of the play, in order (for a deadlock, the last one is the environment's
        move that leaves no reply, its outputs zero).
    node
        The counterstrategy node the play ends at (the dead end, or the node seen again).
    """

    lines: list[str]
    kind: str
    goal: int | None
    states: list[tuple[int, ...]] = field(default_factory=list)
    node: int | None = None


class Effort:
    """How far the system is from each of its goals, and where it can keep from a dead end.

    ``distance(j, state)``: the fewest steps to a step meeting system goal ``j`` when the
    environment cooperates (every move that both sides' safety allows), breadth first backwards
    over the states reachable from the play's start (at most :data:`EFFORT_STATES`; unknown
    distances count as infinite).  ``safe(state)``: the state lies in the winning region of the
    game without system goals (from there the system never has to stop).

    Parameters
    ----------
    bitgame
        The game the counterstrategy is for.
    start
        The play's first states.
    safe_region
        ``(backend, set)`` of the states of the goal-free game's winning region, or ``None``
        (every state counts as safe).
    """

    def __init__(self, bitgame: BitGame, backend, start: Sequence[tuple[int, ...]],
                 safe_region=None) -> None:
        self.bitgame = bitgame
        self.goals = bitgame.game.sys_goals
        self.safe_region = safe_region
        self.bits = bitgame.state_bits
        succ: dict[tuple[int, ...], list[tuple[int, ...]]] = {}
        order = list(dict.fromkeys(tuple(s) for s in start))
        seen = set(order)
        k = 0
        while k < len(order) and len(seen) < EFFORT_STATES:
            s = order[k]
            k += 1
            out = []
            for x in backend.env_moves(s):
                for y in backend.sys_replies(s, x):
                    t = tuple(x) + tuple(y)
                    out.append(t)
                    if t not in seen:
                        seen.add(t)
                        order.append(t)
            succ[s] = out
        self.succ = succ
        self._dist = [self._distances(j) for j in range(len(self.goals))]

    def meets(self, j: int, s: tuple[int, ...], t: tuple[int, ...]) -> bool:
        env = {(b, False): bool(v) for b, v in zip(self.bits, s)}
        env.update({(b, True): bool(v) for b, v in zip(self.bits, t)})
        return bool(ast.evaluate(self.goals[j], env))

    def _distances(self, j: int) -> dict[tuple[int, ...], int]:
        pred: dict[tuple[int, ...], list[tuple[int, ...]]] = {}
        dist: dict[tuple[int, ...], int] = {}
        frontier = []
        for s, ts in self.succ.items():
            for t in ts:
                pred.setdefault(t, []).append(s)
            if any(self.meets(j, s, t) for t in ts):
                dist[s] = 0
                frontier.append(s)
        while frontier:
            nxt = []
            for t in frontier:
                for s in pred.get(t, ()):
                    if s not in dist:
                        dist[s] = dist[t] + 1
                        nxt.append(s)
            frontier = nxt
        return dist

    def distance(self, j: int, s: tuple[int, ...], t: tuple[int, ...] | None = None) -> float:
        """Steps from ``s`` (or, given ``t``, from taking the step ``s -> t``) to goal ``j``."""
        if t is None:
            return self._dist[j].get(tuple(s), float("inf"))
        if self.meets(j, s, t):
            return 0
        return 1 + self._dist[j].get(tuple(t), float("inf"))

    def expected(self, j: int, t: tuple[int, ...], n_inputs: int) -> float:
        """The mean, over the environment's moves from ``t``, of the distance to goal ``j`` after
        the system's best reply (a tie-break: where the environment can least delay it)."""
        best: dict[tuple[int, ...], float] = {}
        for u in self.succ.get(tuple(t), ()):
            x = u[:n_inputs]
            best[x] = min(best.get(x, float("inf")), self.distance(j, t, u))
        if not best:
            return float("inf")
        finite = [d for d in best.values() if d != float("inf")]
        return sum(finite) / len(finite) + (len(best) - len(finite)) * 1e6 if finite \
            else float("inf")

    def safe(self, s: tuple[int, ...]) -> bool:
        if self.safe_region is None:
            return True
        backend, region = self.safe_region
        return bool(backend.contains(region, tuple(s)))


def _steps(d: float) -> str:
    return "out of reach" if d == float("inf") else f"{int(d)} step{'s' * (d != 1)} away"


def _depths(strategy: Strategy) -> dict[int, float]:
    """Per node, the most steps the system can put a dead end off in ``strategy`` (infinite on
    a cycle)."""
    out: dict[int, float] = {}
    nodes = strategy.nodes
    for root in nodes:
        if root in out:
            continue
        stack = [(root, iter(nodes[root].successors))]
        active = {root}
        while stack:
            nid, it = stack[-1]
            child = next(it, None)
            if child is None:
                stack.pop()
                active.discard(nid)
                succ = nodes[nid].successors
                out[nid] = 0 if not succ else 1 + max(out.get(s, float("inf")) for s in succ)
                continue
            if child in active:
                out[child] = float("inf")
            elif child not in out:
                active.add(child)
                stack.append((child, iter(nodes[child].successors)))
    return out


def best_play(bitgame: BitGame, strategy: Strategy, effort: Effort, goal_texts: Sequence[str],
              *, max_lines: int = 12) -> Play:
    """Follow ``strategy`` (a counterstrategy of ``bitgame``) with the system's best reply at
    every step.

    The system pursues its goals in turn, as a GR(1) strategy does (the next goal once one is
    met).  Its best reply stays where it need never stop (:meth:`Effort.safe`), comes nearest
    the goal pursued (:meth:`Effort.distance`), then where the environment can least delay it
    (:meth:`Effort.expected`); the least reply on ties.  The play goes on to a dead end
    (deadlock) or until it is back at a node with the same goal pursued (livelock: the goal the
    system pursues there, which the cycle never meets)."""
    n_goals = len(effort.goals)
    n_in = len(bitgame.input_bits)

    def text(j: int) -> str:
        return goal_texts[j] if j < len(goal_texts) else "its goal"

    if not strategy.initial:
        return Play(["no start: the system's initial condition allows no state for the "
                     "environment's first inputs: deadlock"], "deadlock", None, [])

    nodes = strategy.nodes
    # a counterstrategy walked just in time has no whole graph to measure dead ends on: its
    # play takes the least reply
    depth = _depths(strategy) if not goal_texts and isinstance(strategy, Strategy) else {}

    def score(prev, node_id, j):
        state = nodes[node_id].state
        if not goal_texts:  # no goal, only the dead end to keep from: put it off longest
            return (-depth.get(node_id, 0),)
        d = effort.distance(j, prev, state) if prev is not None else effort.distance(j, state)
        return (not effort.safe(state), d, effort.expected(j, state, n_in))

    goal = 0
    node = nodes[min(strategy.initial, key=lambda n: score(None, n, goal))]
    values = bitgame.decode_state(node.state)
    lines = [f"start: {values_text(bitgame, values)}"]
    states = [tuple(node.state)]
    seen = {(node.id, goal): 0}
    inputs = {v.name for v in bitgame.source.inputs}
    dead = strategy.meta.get("dead_end_moves", {})
    step = 0
    before = effort.distance(goal, node.state)
    while True:
        if not node.successors:
            move = dead.get(node.id, dead.get(str(node.id)))
            what = f" after the environment's move to {inputs_text(bitgame, move)}" \
                if move is not None else ""
            if move is not None:
                states.append(tuple(move) + (0,) * len(bitgame.output_bits))
            lines.append(f"stuck: the system's safety allows no move{what}: deadlock")
            return Play(lines, "deadlock", goal if n_goals else None, states, node.id)
        prev = node
        node = nodes[min(node.successors, key=lambda n: score(prev.state, n, goal))]
        step += 1
        pursued = goal
        met = effort.meets(goal, prev.state, node.state)
        if met:
            goal = (goal + 1) % n_goals
        now = bitgame.decode_state(node.state)
        env = [v for v in now if v in inputs and now[v] != values.get(v)]
        sys = [v for v in now if v not in inputs and now[v] != values.get(v)]
        after = effort.distance(goal, node.state)
        if step <= max_lines:
            said = values_text(bitgame, now, only=env) if env else "nothing changes"
            did = values_text(bitgame, now, only=sys) if sys else "stays"
            toward = f", toward {text(pursued)}" if goal_texts else ""
            line = f"step {step}: the environment: {said}; the system{toward}: {did}"
            if not goal_texts:
                pass
            elif met:
                line += f" ({text(pursued)} met)"
            elif after > before:
                line += f" ({text(pursued)} now {_steps(after)} at best)"
            lines.append(line)
        elif step == max_lines + 1:
            lines.append("...")
        values, before = now, after
        states.append(tuple(node.state))
        key = (node.id, goal)
        if key in seen:
            back = "the start" if seen[key] == 0 else f"step {seen[key]}"
            lines.append(f"and so on: the play is back at {back}, and {text(goal)} is never "
                         "met: livelock")
            return Play(lines, "livelock", goal, states, node.id)
        seen[key] = step
