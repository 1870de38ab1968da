"""Time-aware replies and goals in any order: what they choose, and that the verifier checks them
by their cycles, not by their memory."""

from __future__ import annotations

import dataclasses

import pytest

import hand_solved
from mrsynth.cli import main
from mrsynth.controller.strategy import Strategy, StrategyNode
from mrsynth.encodings import encode_bits
from mrsynth.errors import SolverError
from mrsynth.game.bits import bit_blast
from mrsynth.game.game import Game, Variable
from mrsynth.logic import ast
from mrsynth.sim.goals import GoalMonitor
from mrsynth.solvers import get_backend, synthesize
from mrsynth.solvers.extract import extract_strategy
from mrsynth.solvers.fixpoint import winning_region
from mrsynth.solvers.timed_extract import GOALS_MET
from mrsynth.task.task import Robot, Task
from mrsynth.verifier import verify
from mrsynth.workspace import Region, Workspace, grid_workspace

MOTIONS = ["interleaved", "one-at-a-time"]


def _strategy(bitgame, reply, goal_order, solver="explicit"):
    backend = get_backend(solver)(bitgame)
    return extract_strategy(backend, winning_region(backend), reply=reply, goal_order=goal_order)


def _line_task():
    """One robot on r1 - r2 - r3; G1 = in r3 (far), G2 = in r2 (on the way)."""
    return Task(grid_workspace(1, 3), (Robot("robot1", "r1"),),
                sys_liveness=(ast.Prop("robot1", "in", "r3"), ast.Prop("robot1", "in", "r2")))


@pytest.mark.parametrize("motion", MOTIONS)
def test_any_order_pursues_the_nearest_goal_first(motion):
    bitgame = encode_bits(_line_task(), motion)
    rr = _strategy(bitgame, "time", "round-robin")
    anyway = _strategy(bitgame, "time", "any")
    assert verify(bitgame, rr).ok and verify(bitgame, anyway).ok
    assert {rr.nodes[n].goal for n in rr.initial} == {0}
    assert {anyway.nodes[n].goal for n in anyway.initial} == {1}  # r2 is nearer than r3
    assert all(met == [] for n, met in anyway.meta[GOALS_MET].items() if n in anyway.initial)
    # every goal met in a round is remembered, and a node never pursues a goal it has met
    for nid, node in anyway.nodes.items():
        assert node.goal not in anyway.meta[GOALS_MET][nid]


def _two_routes(long_first: bool):
    """From s to g through the square 'short' or the long region 'long' (two motions each way);
    the long one is listed first so that the least region number goes through it."""
    regions = {"s": ((0, 1), (1, 1), (1, 2), (0, 2)),
               "short": ((1, 1), (2, 1), (2, 2), (1, 2)),
               "g": ((2, 0), (3, 0), (3, 2), (2, 2)),
               "long": ((0, -6), (2, -6), (2, 1), (1, 1), (0, 1))}
    names = ["long", "s", "short", "g"] if long_first else ["s", "short", "g", "long"]
    ws = Workspace(tuple(Region(n, regions[n]) for n in names)).validate()
    return Task(ws, (Robot("robot1", "s"),), sys_liveness=(ast.Prop("robot1", "in", "g"),
                                                           ast.Prop("robot1", "in", "s")))


def _first_moves(bitgame, strategy):
    """The regions the robot heads for on the initial nodes' successors."""
    heading = bitgame.source.meta["region_variables"]["robot1"]["heading"]
    out = set()
    for n in strategy.initial:
        for t in strategy.nodes[n].successors:
            values = bitgame.decode_state(strategy.nodes[t].state)
            out.add(values[heading])
    return out


@pytest.mark.parametrize("motion", MOTIONS)
def test_time_replies_take_the_short_route(motion):
    bitgame = encode_bits(_two_routes(long_first=True), motion)
    canonical = _strategy(bitgame, "canonical", "round-robin")
    timed = _strategy(bitgame, "time", "round-robin")
    assert verify(bitgame, canonical).ok and verify(bitgame, timed).ok
    assert _first_moves(bitgame, canonical) == {"long"}  # the least region number
    assert _first_moves(bitgame, timed) == {"short"}


def test_robot_speeds_change_the_choice():
    """Two robots, one goal each; the slow robot's goal is nearer in regions but further in
    time: any-order time replies start with the goal the time model says is nearer."""
    ws = grid_workspace(1, 5)
    for speeds, first in [((1.0, 1.0), 1), ((0.1, 1.0), 0)]:
        task = Task(ws, (Robot("a", "r1", speed=speeds[0]), Robot("b", "r5", speed=speeds[1])),
                    sys_liveness=(ast.Prop("b", "in", "r3"), ast.Prop("a", "in", "r2")))
        bitgame = encode_bits(task, "interleaved")
        strategy = _strategy(bitgame, "time", "any")
        assert verify(bitgame, strategy).ok
        assert {strategy.nodes[n].goal for n in strategy.initial} == {first}, speeds


def test_the_verifier_refuses_an_any_order_strategy_that_starves_a_goal():
    """A strategy extracted for the first goal only never meets the second (canonical replies
    keep z at 0): the verifier finds the cycle on the graph, whatever the memory says."""
    game = Game(hand_solved.X, (Variable("y", "sys"), Variable("z", "sys")),
                sys_liveness=(ast.Var("y"), ast.Var("z")))
    bitgame = bit_blast(game)
    assert verify(bitgame, _strategy(bitgame, "canonical", "any")).ok
    starving = _strategy(bit_blast(dataclasses.replace(game, sys_liveness=game.sys_liveness[:1])),
                         "canonical", "any")
    report = verify(bitgame, starving)
    assert not report.ok
    assert any("avoids system goal G2" in p for p in report.problems), report.problems
    # the same with the memory labels claiming round robin over both goals
    relabelled = Strategy(starving.kind, starving.variables, starving.n_inputs,
                          {n: StrategyNode(n, v.state, n % 2, v.successors)
                           for n, v in starving.nodes.items()}, starving.initial, {})
    assert not verify(bitgame, relabelled).ok


def test_the_verifier_does_not_trust_the_memory_labels():
    """A correct any-order strategy stays correct with its memory labels scrambled."""
    bitgame = encode_bits(_line_task(), "interleaved")
    strategy = _strategy(bitgame, "time", "any")
    assert verify(bitgame, strategy).ok
    scrambled = Strategy(strategy.kind, strategy.variables, strategy.n_inputs,
                         {n: StrategyNode(n, v.state, (n * 7) % 5, v.successors)
                          for n, v in strategy.nodes.items()}, strategy.initial, {})
    assert verify(bitgame, scrambled).ok


@pytest.mark.parametrize("rule", [("time", "round-robin"), ("time", "any"), ("canonical", "any")])
@pytest.mark.parametrize("make", list(hand_solved.EXPECTED), ids=lambda f: f.__name__)
def test_hand_solved_games_on_bdd(make, rule):
    bitgame = bit_blast(make())
    result = synthesize(bitgame, "bdd", reply=rule[0], goal_order=rule[1])
    assert result.realizable is hand_solved.EXPECTED[make]
    controller = result.strategy if result.realizable else result.counterstrategy
    assert verify(bitgame, controller).ok


def test_progress_replies_are_round_robin_only():
    bitgame = bit_blast(hand_solved.two_goals_need_memory())
    with pytest.raises(SolverError, match="round robin"):
        _strategy(bitgame, "progress", "any")
    with pytest.raises(SolverError, match="unknown goal order"):
        _strategy(bitgame, "time", "sideways")


def test_goal_monitor_counts_rounds_in_any_order():
    monitor = GoalMonitor(3, "any")
    monitor.observe([False, False, True])
    monitor.observe([True, False, False])
    assert monitor.rounds == 0
    monitor.observe([False, True, False], changed=False)  # nothing changed: not counted
    assert monitor.rounds == 0
    monitor.observe([False, True, False])
    assert monitor.rounds == 1 and monitor.visits == [1, 1, 1]
    ordered = GoalMonitor(3)
    for met in ([False, False, True], [True, False, False], [False, True, False]):
        ordered.observe(met)
    assert ordered.rounds == 0  # round robin still waits for goal 3 after goal 2
    with pytest.raises(ValueError):
        GoalMonitor(2, "sideways")


def test_cli_reply_time_and_goal_order_any(capsys, tmp_path):
    import json

    path = tmp_path / "line.yaml"
    path.write_text("workspace:\n  grid: {rows: 1, cols: 3}\nrobots:\n"
                    "  - {name: robot1, start: r1, speed: 2}\n"
                    "sys_liveness: [robot1.in(r3), robot1.in(r2)]\n", encoding="utf-8")
    code = main(["synth", str(path), "--solver", "explicit", "--reply", "time", "--goal-order",
                 "any", "--json"])
    record = json.loads(capsys.readouterr().out)
    assert code == 10 and record["verified"] is True
    assert (record["stats"]["reply"], record["stats"]["goal_order"]) == ("time", "any")
    code = main(["synth", str(path), "--reply", "progress", "--goal-order", "any"])
    assert code == 2
    assert "round robin" in capsys.readouterr().err
