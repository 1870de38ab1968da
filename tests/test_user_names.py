"""The task's names in what comes back: the controller graph, the verifier's problems, the
simulator's event-file errors and captions (mrsynth.game.words is the one translation)."""

from __future__ import annotations

from pathlib import Path

import pytest

import mrsynth
from mrsynth.errors import SpecError
from mrsynth.game.words import Words
from mrsynth.logic import ast
from mrsynth.sim.environment import load_events

ROOT = Path(__file__).resolve().parents[1]
EX2 = str(ROOT / "examples" / "example2.yaml")


@pytest.fixture(scope="module")
def ex2():
    return mrsynth.synthesize(EX2, "explicit")


@pytest.fixture(scope="module")
def ex2_one():
    return mrsynth.synthesize(EX2, "explicit", motion="one-at-a-time")


def test_words_name_every_variable_of_a_task_game(ex2, ex2_one):
    words = Words(ex2.game)
    assert words.name("c_robot1") == "robot1.in" and words.name("a_robot2") == "robot2.heading"
    assert words.name("robot1_glass") == "robot1.glass"
    assert words.variable("robot1.heading") == "a_robot1"
    assert words.value("c_robot1", 3) == "r4" and words.assignment("robot1_glass", False) == \
        "!robot1.glass"
    one = Words(ex2_one.game)
    assert one.name("loc_robot1") == "robot1.in"
    # a game formula in the task's words: the user's lines come back as they were written
    src = ex2.game.source
    assert words.formula(src.sys_liveness[0]) == "robot2.in(r4)"
    assert words.formula(src.sys_safety[-1]) == "!robot1.glass' -> robot1.heading(r1)'"
    line, text = words.line("sys_safety", len(src.sys_safety) - 1)
    assert text == "!robot1.glass' -> robot1.heading(r1)'"
    assert Path(EX2).read_text().splitlines()[line - 1].strip().endswith(f'"{text}"')


def test_graph_attributes_are_the_tasks_names(ex2, ex2_one):
    for result, inputs, outputs in ((ex2, {"robot1.in", "robot2.in", "robot1.glass"},
                                     {"robot1.heading", "robot2.heading"}),
                                    (ex2_one, {"robot1.glass"}, {"robot1.in", "robot2.in"})):
        graph = result.to_networkx()
        regions = set(result.game.source.meta["regions"])
        for _, d in graph.nodes(data=True):
            assert set(d["inputs"]) == inputs and set(d["outputs"]) == outputs
            for name, value in {**d["inputs"], **d["outputs"]}.items():
                assert (value in regions) if name.endswith((".in", ".heading")) \
                    else isinstance(value, bool)
            assert set(d["bits"]) == set(result.game.state_bits)   # the bits stay, by bit name
        assert mrsynth.from_networkx(graph, result.game) == result.controller


def test_a_slugs_game_keeps_its_own_names():
    game = mrsynth.load(ROOT / "tests" / "data" / "slugs" / "integers.structuredslugs")
    words = Words(game)
    assert not words.from_task
    assert all(words.name(v.name) == v.name for v in game.source.variables)


def test_verify_names_the_violated_line_and_the_robots(ex2):
    graph = ex2.to_networkx()
    for _, d in graph.nodes(data=True):
        del d["state"], d["bits"]
        if d["outputs"]["robot1.heading"] == "r2":
            d["outputs"]["robot1.heading"] = "r1"
    report = mrsynth.verify(ex2.game, graph)
    assert not report.ok
    line = next(n for n, t in enumerate(Path(EX2).read_text().splitlines(), 1)
                if "robot1.glass' -> robot1.heading(r2)'" in t and "!" not in t)
    safety = [p for p in report.problems if "violates sys_safety" in p]
    assert safety and all(f"{EX2}:{line}: robot1.glass' -> robot1.heading(r2)'" in p
                          for p in safety)
    text = "\n".join(report.problems)
    assert "robot1.heading = r1" in text and "robot1.glass" in text
    for internal in ("theta_", "rho_", "c_robot", "a_robot", "robot1_glass", "@"):
        assert internal not in text


def test_a_liveness_problem_names_the_goal_as_the_task_does(ex2):
    # a controller that keeps robot 2 away from r4 for ever: every node's robot2 is sent back
    from mrsynth.verifier import verify

    goal = f"system goal G1 ({EX2}:"
    report = verify(ex2.game, _stay_put(ex2))
    assert not report.ok
    assert any(goal in p and "robot2.in(r4)" in p for p in report.problems)


def _stay_put(result):
    """The strategy with robot 2 never heading anywhere: it never reaches r4."""
    graph = result.to_networkx()
    for _, d in graph.nodes(data=True):
        del d["state"], d["bits"]
        d["outputs"]["robot2.heading"] = d["inputs"]["robot2.in"]
    return mrsynth.from_networkx(graph, result.game)


def test_event_file_errors_have_line_column_and_the_tasks_names(tmp_path, ex2):
    path = tmp_path / "events.yaml"
    path.write_text("- {time: 1.0, robot1.glass: true}\n- {time: 2.0, robot1_door: true}\n")
    words = Words(ex2.game).names
    with pytest.raises(SpecError) as info:
        load_events(path, ("robot1_glass",), words)
    err = info.value
    assert (err.file, err.line, err.column) == (str(path), 2, 15)
    assert "robot1_door" in err.message and err.expected == "one of robot1.glass"
    path.write_text("- {time: 1.0, robot1.glass: true}\n- {time: -2.0, robot1.glass: false}\n")
    with pytest.raises(SpecError, match="time -2.0") as info:
        load_events(path, ("robot1_glass",), words)
    assert (info.value.line, info.value.column) == (2, 4)


def test_the_gif_caption_names_sensors_robot_dot_sensor(ex2, tmp_path):
    from mrsynth.sim import render

    trace = mrsynth.simulate(EX2, ex2.controller, steps=30, seed=1)
    import matplotlib.figure

    texts: list[str] = []

    real = matplotlib.figure.Figure.text

    def spy(self, x, y, s, *args, **kwargs):
        texts.append(str(s))
        return real(self, x, y, s, *args, **kwargs)

    matplotlib.figure.Figure.text = spy
    try:
        render.render_gif(trace, tmp_path / "run.gif", frames=8)
    finally:
        matplotlib.figure.Figure.text = real
    captions = [t for t in texts if t.startswith("sensing")]
    assert captions and any("robot1.glass" in t for t in captions)
    assert not any("robot1_glass" in t for t in captions)
