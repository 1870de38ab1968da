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
from typing import Sequence

from ..controller.strategy import Strategy
from ..errors import MrsynthError
from ..game.bits import BitGame
from ..game.words import Words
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
