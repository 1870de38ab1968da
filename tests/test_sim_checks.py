"""Every check of the simulator, provoked by a deliberately broken strategy or world.

The strategies here are written by hand over small task games: each node is a full decoded
state, and each check must stop the run with a SimulationError that names the time, the step and
the robots concerned.
"""

from __future__ import annotations

import numpy as np
import pytest

from mrsynth.encodings import encode_bits
from mrsynth.errors import SimulationError
from mrsynth.sim.environment import ScriptedEnvironment, SensorEvent
from mrsynth.sim.executor import Executor, ExecutorOptions
from mrsynth.sim.world import WorldOptions
from mrsynth.task.taskfile import parse_task
from mrsynth.controller.strategy import Strategy, StrategyNode

EXACT = WorldOptions(start_jitter=0.0)

ROW = """
name: row
workspace: {grid: {rows: 1, cols: 3}}
robots:
  - {name: robot1, start: r1, sensors: [glass]}
  - {name: robot2, start: r2}
sys_liveness: [robot1.in(r1)]
"""

SQUARE = """
name: square
workspace: {grid: {rows: 2, cols: 2}}
robots:
  - {name: robot1, start: r1}
  - {name: robot2, start: r4}
sys_liveness: [robot1.in(r2)]
"""


def game(text: str, motion: str = "interleaved"):
    return encode_bits(parse_task(text), motion)


def state(bitgame, values: dict) -> tuple[int, ...]:
    ints = {}
    for name, value in values.items():
        dom = bitgame.source.variable(name).domain
        ints[name] = value if dom is None else dom.index_of(value)
    bits = bitgame.encode_values(ints)
    return tuple(int(bits[b]) for b in bitgame.state_bits)


def hand_strategy(bitgame, states: list[dict], successors: dict[int, list[int]],
                  kind: str = "strategy") -> Strategy:
    """A strategy over ``bitgame`` from decoded states and successor lists (node 0 initial)."""
    nodes = {k: StrategyNode(k, state(bitgame, s), 0, tuple(successors.get(k, ())))
             for k, s in enumerate(states)}
    return Strategy(kind, bitgame.state_bits, len(bitgame.input_bits), nodes, (0,))


def run(bitgame, strategy, *, environment=None, world=EXACT, steps=40, controller=None):
    return Executor(bitgame, strategy, environment=environment, rng=np.random.default_rng(0),
                    world_options=world, options=ExecutorOptions(max_steps=steps),
                    controller=controller).run()


def row_state(c1, c2, a1, a2, glass=False):
    return {"c_robot1": c1, "c_robot2": c2, "a_robot1": a1, "a_robot2": a2,
            "robot1_glass": glass}


def test_two_robots_sensed_in_one_region():
    bg = game(ROW)
    # robot 1 drives into r2, where robot 2 stays
    strategy = hand_strategy(bg, [
        row_state("r1", "r2", "r1", "r2"),
        row_state("r1", "r2", "r2", "r2"),
        row_state("r2", "r2", "r2", "r2"),
    ], {0: [1], 1: [1, 2], 2: [2]})
    with pytest.raises(SimulationError, match="robot1 and robot2 are both sensed in r2") as info:
        run(bg, strategy)
    err = info.value
    assert err.robots == ("robot1", "robot2")
    assert err.time > 0 and err.step >= 1
    assert "t = " in str(err) and "step" in str(err)
    assert err.trace.error == str(err)


def test_two_robot_bodies_touch():
    bg = game(ROW)
    # a swap: robot 1 heads for r2 while robot 2 heads for r1; they meet on the shared edge
    strategy = hand_strategy(bg, [
        row_state("r1", "r2", "r1", "r2"),
        row_state("r1", "r2", "r2", "r1"),
    ], {0: [1], 1: [1]})
    with pytest.raises(SimulationError, match="robots robot1 and robot2 (touch|overlap)") as info:
        run(bg, strategy)
    assert set(info.value.robots) == {"robot1", "robot2"}


class Runaway:
    """A broken motion controller: full speed to the right, whatever the regions."""

    def __init__(self, speed: float) -> None:
        self.speed = speed

    def velocity(self, position, here, target, *, inside_target, hold=False):
        return (self.speed, 0.0)


def _one_robot_game():
    return game("""
name: alone
workspace: {grid: {rows: 1, cols: 2}}
robots: [{name: bot, start: r2}]
""")


def test_a_robot_leaving_the_workspace():
    bg = _one_robot_game()
    strategy = hand_strategy(bg, [{"c_bot": "r2", "a_bot": "r2"}], {0: [0]})
    world = WorldOptions(start_jitter=0.0, walls=False)
    with pytest.raises(SimulationError, match="robot bot left the workspace") as info:
        run(bg, strategy, world=world, controller=Runaway(0.5))
    assert info.value.robots == ("bot",)


def test_the_walls_keep_a_runaway_robot_inside():
    bg = _one_robot_game()
    strategy = hand_strategy(bg, [{"c_bot": "r2", "a_bot": "r2"}], {0: [0]})
    trace = run(bg, strategy, controller=Runaway(0.5), steps=10)
    assert trace.error is None
    xs = [ps[0][0] for _, ps in trace.samples]
    assert max(xs) <= 2.0 - 0.99 * trace.radius


def test_an_observed_state_without_a_transition():
    bg = game(ROW)
    # the strategy knows no move for glass = true
    strategy = hand_strategy(bg, [row_state("r1", "r2", "r1", "r2")], {0: [0]})
    env = ScriptedEnvironment(["robot1_glass"], [SensorEvent(1.0, (("robot1_glass", True),))])
    with pytest.raises(SimulationError, match="no transition for the observed inputs") as info:
        run(bg, strategy, environment=env)
    assert "robot1_glass=1" in str(info.value)
    assert info.value.time == pytest.approx(1.0, abs=0.05)


def test_an_activation_of_a_region_that_is_not_adjacent():
    bg = game(ROW)
    strategy = hand_strategy(bg, [
        row_state("r1", "r2", "r1", "r2"),
        row_state("r1", "r2", "r3", "r2"),
    ], {0: [1], 1: [1]})
    with pytest.raises(SimulationError, match="activates r3 for robot1, which is not adjacent"):
        run(bg, strategy)


def test_one_at_a_time_two_robots_moving_in_one_step():
    bg = game(SQUARE, "one-at-a-time")
    strategy = hand_strategy(bg, [
        {"loc_robot1": "r1", "loc_robot2": "r4"},
        {"loc_robot1": "r2", "loc_robot2": "r3"},
    ], {0: [1], 1: [1]})
    with pytest.raises(SimulationError, match="moves robot1, robot2 at once"):
        run(bg, strategy)


def test_one_at_a_time_two_robots_sensed_in_one_region():
    bg = game(SQUARE, "one-at-a-time")
    strategy = hand_strategy(bg, [
        {"loc_robot1": "r1", "loc_robot2": "r4"},
        {"loc_robot1": "r1", "loc_robot2": "r2"},
        {"loc_robot1": "r2", "loc_robot2": "r2"},
    ], {0: [1], 1: [2], 2: [2]})
    with pytest.raises(SimulationError, match="both sensed in r2"):
        run(bg, strategy)


def square_state(c1, c2, a1, a2):
    return {"c_robot1": c1, "c_robot2": c2, "a_robot1": a1, "a_robot2": a2}


def test_two_arrivals_in_one_tick_are_two_steps():
    """The interleaving assumption: robots arriving together complete in consecutive steps."""
    bg = game(SQUARE)
    # robot 1 r1 -> r2 and robot 2 r4 -> r3 cover the same distance at the same speed
    strategy = hand_strategy(bg, [
        square_state("r1", "r4", "r1", "r4"),      # 0
        square_state("r1", "r4", "r2", "r3"),      # 1: both activated
        square_state("r2", "r4", "r2", "r3"),      # 2: robot 1 completed
        square_state("r1", "r3", "r2", "r3"),      # 3: robot 2 completed
        square_state("r2", "r3", "r2", "r3"),      # 4: both
    ], {0: [1], 1: [1, 2, 3], 2: [2, 4], 3: [3, 4], 4: [4]})
    trace = run(bg, strategy, steps=12)
    completions = [s for s in trace.steps if "completion" in s.event]
    assert [s.event for s in completions] == ["completion robot1", "completion robot2"]
    assert completions[0].time == completions[1].time
    assert completions[1].step == completions[0].step + 1
    for prev, step in zip(trace.steps, trace.steps[1:]):
        changed = [r for r in trace.robots if prev.robots[r].sensed != step.robots[r].sensed]
        assert len(changed) <= 1


def test_without_the_interleaving_assumption_arrivals_complete_together():
    from mrsynth.encodings import EncodingOptions

    bg = encode_bits(parse_task(SQUARE), "interleaved",
                     EncodingOptions(at_most_one_completion=False))
    strategy = hand_strategy(bg, [
        square_state("r1", "r4", "r1", "r4"),
        square_state("r1", "r4", "r2", "r3"),
        square_state("r2", "r3", "r2", "r3"),
    ], {0: [1], 1: [1, 2], 2: [2]})
    trace = run(bg, strategy, steps=12)
    (step,) = [s for s in trace.steps if "completion" in s.event]
    assert step.event == "completion robot1, completion robot2"


def test_a_strategy_of_another_game_is_refused():
    bg = game(ROW)
    other = game(SQUARE)
    strategy = hand_strategy(other, [square_state("r1", "r4", "r1", "r4")], {0: [0]})
    with pytest.raises(SimulationError, match="not the game's state bits"):
        run(bg, strategy)


def test_a_counterstrategy_needs_no_other_environment():
    bg = game(ROW)
    strategy = hand_strategy(bg, [row_state("r1", "r2", "r1", "r2")], {0: [0]},
                             kind="counterstrategy")
    with pytest.raises(SimulationError, match="counterstrategy is the environment"):
        run(bg, strategy, environment=ScriptedEnvironment(["robot1_glass"]))
