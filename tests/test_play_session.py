"""The play model of ``mrsynth play``: moves in the task's names, step, undo, verdicts, replay."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

import mrsynth
from mrsynth.cli import main
from mrsynth.errors import IllegalMoveError, PlayError, StaleStateError
from mrsynth.play.events import record
from mrsynth.play.session import Session, play_steps
from mrsynth.sim.abstraction import DiscreteModel

ROOT = Path(__file__).resolve().parent.parent
EX2 = str(ROOT / "examples" / "example2.yaml")

DEADLOCK_TASK = """\
name: alarm_deadlock
workspace: {grid: {rows: 1, cols: 2}}
robots:
  - {name: bot, start: r1, sensors: [alarm], actions: [beep]}
sys_safety:
  - "bot.alarm' -> bot.beep'"
  - "bot.alarm' -> !bot.beep'"
sys_liveness:
  - bot.in(r2)
"""


def session_of(path, motion):
    result = mrsynth.synthesize(path, motion=motion)
    return Session(result.game, result.controller, spec=str(path))


@pytest.fixture(scope="module")
def interleaved():
    return mrsynth.synthesize(EX2)


@pytest.fixture(scope="module")
def one_at_a_time():
    return mrsynth.synthesize(EX2, motion="one-at-a-time")


@pytest.fixture
def play(interleaved):
    return Session(interleaved.game, interleaved.controller, spec=EX2)


@pytest.fixture
def counter(one_at_a_time):
    return Session(one_at_a_time.game, one_at_a_time.controller, spec=EX2)


def labels(session):
    return {m.label: m for m in session.moves()}


def robot(session, name):
    return next(r for r in session.state_json()["robots"] if r["name"] == name)


# --------------------------------------------------------------------------- moves
@pytest.mark.parametrize("which", ["interleaved", "one_at_a_time"])
def test_the_legal_moves_are_the_successors_and_the_others_break_a_line(request, which):
    result = request.getfixturevalue(which)
    session = Session(result.game, result.controller, spec=EX2)
    controller = result.controller
    for nid, node in controller.nodes.items():
        session.path = [nid]
        moves = session.moves()
        assert {m.node for m in moves if m.legal} == set(node.successors), nid
        for m in moves:
            assert m.legal == (not m.broken), (nid, m.label, m.broken)
            if m.legal:  # the successor's values of the player's variables are the move's
                after = session.words.named(session.words.values(controller.nodes[m.node].state))
                assert all(after[k] == v for k, v in m.values.items())


def test_the_names_are_the_tasks(play, counter):
    assert set(play.task_json()["names"]) == {"robot1.in", "robot2.in", "robot1.glass"}
    assert set(counter.task_json()["names"]) == {"robot1.in", "robot2.in"}
    for session in (play, counter):
        text = json.dumps(session.state_json())
        assert "c_robot1" not in text and "loc_robot" not in text and "@" not in text


def test_the_glass_sends_robot1_to_r2_and_robot2_arrives(play):
    assert robot(play, "robot1")["heading"] == "r1"
    step = play.step({"robot1.glass": True}, play.state_id)
    assert step.label == "robot1.glass on"
    assert robot(play, "robot1")["heading"] == "r2"  # the task: glass' -> heading(r2)'
    assert robot(play, "robot2") == {"name": "robot2", "in": "r6", "heading": "r5",
                                     "moving": True}
    play.step({"robot2.in": "r5"}, play.state_id)
    assert robot(play, "robot2")["in"] == "r5"
    assert play.state_json()["step"] == 2


def test_two_completions_at_once_break_the_interleaving_assumption(play):
    play.step({"robot1.glass": True}, play.state_id)
    with pytest.raises(IllegalMoveError) as err:
        play.step({"robot1.in": "r2", "robot2.in": "r5"}, play.state_id)
    assert [b["name"] for b in err.value.broken] == ["at most one completion per step"]
    assert play.state_json()["step"] == 1  # nothing happened


@pytest.mark.parametrize("move,needle", [
    ({"robot9.glass": True}, "unknown name"),
    ({"robot1.glass": 1}, "true or false"),
    ({"robot2.in": "r9"}, "one of r1"),
    ({"robot1.heading": "r2"}, "not the environment's"),
    (["robot1.glass"], "a move is an object"),
])
def test_a_malformed_move_is_a_play_error(play, move, needle):
    with pytest.raises(PlayError, match=needle):
        play.step(move, play.state_id)


def test_a_stale_state_is_refused(play):
    old = play.state_id
    play.step({"robot1.glass": True}, old)
    with pytest.raises(StaleStateError):
        play.step({"robot1.glass": False}, old)
    with pytest.raises(PlayError, match="must name the state"):
        play.step({"robot1.glass": False}, None)


def test_undo_and_restart(play):
    start = play.node.id
    play.step({"robot1.glass": True}, play.state_id)
    after = play.node.id
    play.step({"robot2.in": "r5"}, play.state_id)
    play.undo(play.state_id)
    assert play.node.id == after and len(play.steps) == 1
    play.undo(play.state_id)
    assert play.node.id == start
    with pytest.raises(PlayError, match="nothing to undo"):
        play.undo(play.state_id)
    other = [n for n in play.controller.initial if n != start][0]
    play.restart(play.state_id, other)
    assert play.node.id == other
    with pytest.raises(PlayError, match="not an initial node"):
        play.restart(play.state_id, 999)


def test_every_change_gets_a_new_state_id(play):
    ids = [play.state_id]
    play.step({"robot1.glass": True}, ids[-1])
    ids.append(play.state_id)
    play.undo(ids[-1])
    ids.append(play.state_id)
    play.restart(ids[-1])
    ids.append(play.state_id)
    assert len(set(ids)) == 4


# --------------------------------------------------------------------------- goals and ranks
def test_the_ranks_fall_along_every_step_that_does_not_meet_the_goal(interleaved):
    session = Session(interleaved.game, interleaved.controller, spec=EX2)
    nodes = interleaved.controller.nodes
    for j in range(len(session.goals)):
        rank = session.rank_table(j)
        for nid, node in nodes.items():
            if node.goal != j:
                continue
            assert nid in rank, f"node {nid} pursues goal {j} without a rank"
            for s in node.successors:
                met = session.goals_met(node.state, nodes[s].state)[j]
                env = session.env_goals_met(node.state, nodes[s].state)
                if met or nodes[s].goal != j:
                    continue
                assert rank[s] <= rank[nid]
                if all(env):
                    assert rank[s] < rank[nid]


def test_the_pursued_goal_is_shown_with_its_line(play):
    p = play.pursued()
    assert p["goal"]["formula"] == "robot2.in(r4)" and p["goal"]["line"] == 32
    assert p["rank"] >= 1 and p["fewest_steps"] >= 1
    for label in ("robot1.glass on", "robot2 arrives in r5", "robot2 arrives in r4"):
        play.step(labels(play)[label].values, play.state_id)
    assert play.state_json()["goals_met"] == [p["goal"]["short"]] == ["robot2.in(r4) (line 32)"]


# --------------------------------------------------------------------------- counterstrategy
def test_robot2_cannot_reach_r4_one_robot_at_a_time(counter):
    assert counter.player == "system"
    counter.step({"robot2.in": "r5"}, counter.state_id)
    assert counter.state_json()["opponent_move"] == "robot1.glass on"
    with pytest.raises(IllegalMoveError) as err:
        counter.step({"robot2.in": "r4"}, counter.state_id)
    assert [b.get("line") for b in err.value.broken] == [28]  # glass' -> heading(r2)'
    moving_both = labels(counter)["robot1 moves to r2, robot2 moves to r4"]
    assert [b["name"] for b in moving_both.broken] == ["one robot at a time"]
    assert not counter.verdict()["stuck"]
    counter.step({"robot1.in": "r2"}, counter.state_id)
    counter.step({"robot1.in": "r1"}, counter.state_id)
    verdict = counter.verdict()
    assert verdict["stuck"] and verdict["kind"] == "livelock" and verdict["loop_to"] == 1
    assert [g["formula"] for g in verdict["lost"]] == ["robot2.in(r4)"]
    assert "robot2.in(r4)" in verdict["message"] and "cannot be met" in verdict["message"]


def test_a_deadlock_names_the_lines_every_move_breaks(tmp_path):
    spec = tmp_path / "deadlock.yaml"
    spec.write_text(DEADLOCK_TASK)
    session = session_of(spec, "interleaved")
    assert session.counter
    # the environment keeps the alarm off until bot heads for r2, then turns it on
    session.step({"bot.heading": "r2"}, session.state_id)
    assert session.state_json()["opponent_move"] == "bot.alarm on"
    assert not session.node.successors
    verdict = session.verdict()
    assert verdict["stuck"] and verdict["kind"] == "deadlock"
    assert session.moves() and not any(m.legal for m in session.moves())
    assert {b["line"] for b in verdict["broken"]} == {6, 7}
    with pytest.raises(IllegalMoveError, match="breaks"):
        session.step(session.moves()[0].values, session.state_id)


def test_the_explanation_is_shown_beside_the_play(counter, one_at_a_time):
    from mrsynth.explanation.report import explain

    counter.explanation = explain(one_at_a_time.game, simulate=False)
    shown = counter.state_json()["explanation"]
    assert shown["kind"] == "livelock"
    core = [c.get("formula") or c.get("name") for c in shown["core"]]
    assert "robot2.in(r4)" in core and "one robot at a time" in core
    # explain's suggestions, each as the line to paste after its section
    assert shown["suggestions"] and shown["suggestions"][0].startswith("env_safety: ")
    assert shown["suggestions"] == [f"{x.section}: {x.formula}"
                                    for x in counter.explanation.suggestions]


def test_the_graph_view_labels_nodes_and_edges_in_the_tasks_names(play):
    view = play.node_json(play.node.id)
    assert {s["id"] for s in view["successors"]} == set(play.node.successors)
    edges = {s["edge"] for s in view["successors"]}
    assert "robot1.glass on" in edges
    assert "robot1 r1 · robot2 r6" in view["label"]
    with pytest.raises(PlayError):
        play.node_json(10_000)


# --------------------------------------------------------------------------- replay
def visited(sequence):
    out = []
    for region in sequence:
        if not out or out[-1] != region:
            out.append(region)
    return out


def test_the_step_list_replays_in_simulate(play, tmp_path, capsys):
    for label in ("robot1.glass on", "robot2 arrives in r5", "robot1 arrives in r2",
                  "robot2 arrives in r4", "robot1.glass off", "robot1 arrives in r1"):
        play.step(labels(play)[label].values, play.state_id)
    model = DiscreteModel(play.bitgame)
    nodes = play_steps(play)
    played = {r: visited([model.view(play.controller, n).sensed[r] for n in nodes])
              for r in model.robots}
    assert played == {"robot1": ["r1", "r2", "r1"], "robot2": ["r6", "r5", "r4"]}
    recording = record(play.bitgame, play.controller, nodes)
    events = tmp_path / "events.yaml"
    events.write_text(recording.yaml(model, spec=EX2))
    trace_file = tmp_path / "trace.json"
    assert main(["simulate", EX2, "--environment", str(events), "--seed", "0",
                 "--steps", "40", "--trace", str(trace_file)]) == 0
    capsys.readouterr()
    steps = json.loads(trace_file.read_text())["steps"]
    replayed = {r: visited([s["robots"][r]["sensed"] for s in steps]) for r in model.robots}
    for r in model.robots:
        assert replayed[r][: len(played[r])] == played[r], r
    assert [s["sensors"]["robot1_glass"] for s in steps][:1] == [False]
    assert True in [s["sensors"]["robot1_glass"] for s in steps]


def test_a_counterstrategy_has_no_event_file(counter):
    with pytest.raises(PlayError, match="counterstrategy"):
        record(counter.bitgame, counter.controller, play_steps(counter))


def test_a_slugs_file_is_played_in_its_own_names():
    spec = ROOT / "tests" / "data" / "slugs" / "add_exact.structuredslugs"
    session = session_of(spec, None)
    assert session.counter and session.task_json()["workspace"] is None
    assert session.task_json()["names"] == ["y"]
    moves = labels(session)
    legal = [m for m in moves.values() if m.legal]
    assert len(legal) == 1 and legal[0].label == "y = 1"
    assert all(b["formula"] == "y' = x' + 1" for m in moves.values() for b in m.broken)
    for wrong in (1.0, True, "1"):
        with pytest.raises(PlayError, match="one of 0"):
            session.step({"y": wrong}, session.state_id)
    session.step({"y": 1}, session.state_id)
    assert session.state_json()["values"]["y"] == 1
