"""Task files and the formula parser: what they accept and the exact errors a user sees."""

from __future__ import annotations

from pathlib import Path

import pytest

from mrsynth.errors import (FormulaSyntaxError, SpecError, TemporalFormError, UnknownNameError,
                            WorkspaceError)
from mrsynth.logic import ast
from mrsynth.logic.formula import parse_formula
from mrsynth.task.task import Robot, Task
from mrsynth.task.taskfile import load_task, parse_task
from mrsynth.workspace import grid_workspace

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"

BASE = """\
name: t
workspace:
  grid: {rows: 2, cols: 2}
robots:
  - name: robot1
    start: r1
    sensors: [glass]
    actions: [carrying]
  - name: robot2
    start: r4
"""  # the next line of a test's text is line 11


def P(robot, name, arg=None, primed=False):
    return ast.Prop(robot, name, arg, primed)


def error(text: str) -> SpecError:
    with pytest.raises(SpecError) as info:
        parse_task(text, "t.yaml")
    return info.value


# ----------------------------------------------------------------------------- formulas


@pytest.mark.parametrize("text, expected", [
    ("a.x & a.y | a.z", ast.Or((ast.And((P("a", "x"), P("a", "y"))), P("a", "z")))),
    ("a.x | a.y & a.z", ast.Or((P("a", "x"), ast.And((P("a", "y"), P("a", "z")))))),
    ("!a.x & a.y", ast.And((ast.Not(P("a", "x")), P("a", "y")))),
    ("a.x -> a.y -> a.z", ast.Implies(P("a", "x"), ast.Implies(P("a", "y"), P("a", "z")))),
    ("a.x | a.y -> a.z", ast.Implies(ast.Or((P("a", "x"), P("a", "y"))), P("a", "z"))),
    ("a.x -> a.y <-> a.z", ast.Iff(ast.Implies(P("a", "x"), P("a", "y")), P("a", "z"))),
    ("a.x ^ a.y | a.z", ast.Or((ast.Xor(P("a", "x"), P("a", "y")), P("a", "z")))),
    ("a.x & a.y ^ a.z", ast.Xor(ast.And((P("a", "x"), P("a", "y"))), P("a", "z"))),
    ("(a.x | a.y) & a.z", ast.And((ast.Or((P("a", "x"), P("a", "y"))), P("a", "z")))),
    ("a.x & a.y & a.z", ast.And((P("a", "x"), P("a", "y"), P("a", "z")))),
    ("TRUE | false", ast.Or((ast.TRUE, ast.FALSE))),
    ("a.in(r4)", P("a", "in", "r4")),
    ("a.heading(r2)'", P("a", "heading", "r2", True)),
    ("!a.x'", ast.Not(P("a", "x", primed=True))),
    ("next(a.x & !a.y)", ast.And((P("a", "x", primed=True), ast.Not(P("a", "y", primed=True))))),
    ("(a.x | a.y)'", ast.Or((P("a", "x", primed=True), P("a", "y", primed=True)))),
    ("a.next_x & a.truex", ast.And((P("a", "next_x"), P("a", "truex")))),
])
def test_formula_structure_and_precedence(text, expected):
    assert parse_formula(text) == expected


@pytest.mark.parametrize("text, same_as", [
    ("~a.x && a.y", "!a.x & a.y"),
    ("a.x /\\ a.y", "a.x & a.y"),
    ("a.x || a.y", "a.x | a.y"),
    ("a.x \\/ a.y", "a.x | a.y"),
    ("a.x --> a.y", "a.x -> a.y"),
    ("a.x <--> a.y", "a.x <-> a.y"),
    ("true & FALSE", "TRUE & false"),
    ("  a . in ( r1 )  ", "a.in(r1)"),
])
def test_operator_spellings(text, same_as):
    assert parse_formula(text) == parse_formula(same_as)


def test_propositions_carry_their_position():
    f = parse_formula("a.x &\n  b.in(r1)'")
    assert [a.pos for a in ast.atoms(f)] == [(1, 1), (2, 3)]


@pytest.mark.parametrize("text, message", [
    ("robot1.glass &",
     "<input>:1:15: unexpected end of formula (expected a proposition such as robot1.in(r1), "
     "'!', '(', 'next', 'TRUE' or 'FALSE')"),
    ("robot1.glass robot2.glass",
     "<input>:1:14: unexpected name 'robot2' (expected \"'\", an operator (& | ^ -> <->) or "
     "the end of the formula)"),
    ("(a.x", "<input>:1:5: unexpected end of formula (expected \"'\", an operator "
             "(& | ^ -> <->) or ')')"),
    ("a.x = 1", "<input>:1:5: unexpected character '=' (expected \"'\", an operator "
                "(& | ^ -> <->) or the end of the formula)"),
    ("robot1.", "<input>:1:8: unexpected end of formula (expected a sensor or action name, "
                "in(...) or heading(...))"),
    ("robot1.in(", "<input>:1:11: unexpected end of formula (expected a region name)"),
    ("robot1.in", "<input>:1:10: robot1.in needs a region (expected a region in parentheses, "
                  "such as robot1.in(r1))"),
    ("robot1.glass(r1)", "<input>:1:13: only in(...) and heading(...) take a region, not "
                         "robot1.glass (expected robot1.in(r1), robot1.heading(r1) or "
                         "robot1.glass)"),
    ("glass", "<input>:1:1: glass is not a robot proposition (expected robot.glass, "
              "robot.in(region) or robot.heading(region), with the robot's name)"),
    ("a.x & next", "<input>:1:11: unexpected end of formula (expected '(')"),
    ("", "<input>:1:1: empty formula (expected a formula such as robot1.in(r1))"),
])
def test_formula_syntax_errors(text, message):
    with pytest.raises(FormulaSyntaxError) as info:
        parse_formula(text)
    assert str(info.value) == message


@pytest.mark.parametrize("text, column", [("a.x''", 5), ("next(a.x')", 1), ("next(a.x)'", 10)])
def test_nested_next_is_a_temporal_form_error(text, column):
    with pytest.raises(TemporalFormError) as info:
        parse_formula(text)
    assert info.value.column == column
    assert "already in the next step" in info.value.message


# ----------------------------------------------------------------------------- task files


def test_base_task():
    task = parse_task(BASE + "sys_liveness:\n  - robot1.in(r4)\n", "t.yaml")
    assert task.name == "t" and task.source == "t.yaml" and task.proximity
    assert task.robots == (Robot("robot1", "r1", ("glass",), ("carrying",)),
                           Robot("robot2", "r4"))
    assert task.workspace == grid_workspace(2, 2)
    assert task.sys_liveness == (P("robot1", "in", "r4"),)
    assert task.sys_liveness[0].pos == (12, 5)
    assert task.env_init == task.env_safety == task.env_liveness == ()


def test_example1_as_the_paper_states_it():
    task = load_task(EXAMPLES / "example1.yaml")
    assert task.name == "example1"
    assert task.workspace.names == ("r1", "r2", "r3", "r4")
    # the explicit polygons are the cells of the 2x2 grid
    assert task.workspace == grid_workspace(2, 2)
    assert [(r.name, r.start, r.sensors, r.actions) for r in task.robots] == [
        ("robot1", "r1", ("glass", "metal"), ("carrying_glass", "carrying_metal")),
        ("robot2", "r4", ("glass", "metal"), ("carrying_glass", "carrying_metal")),
    ]
    text = {s: [ast.to_text(f) for f in fs] for s, fs in task.sections().items()}
    assert text["sys_init"] == ["!robot1.carrying_glass & !robot1.carrying_metal",
                                "!robot2.carrying_glass & !robot2.carrying_metal"]
    assert text["sys_safety"] == [f"robot{k}.{s}' -> robot{k}.carrying_{s}'"
                                  for k in (1, 2) for s in ("glass", "metal")]
    assert text["sys_liveness"] == ["robot1.carrying_glass -> robot1.in(r4)",
                                    "robot1.carrying_metal -> robot1.in(r2)",
                                    "robot1.in(r4)", "robot2.in(r1)"]
    assert text["env_init"] == text["env_safety"] == text["env_liveness"] == []


def test_example2_as_the_paper_states_it():
    task = load_task(EXAMPLES / "example2.yaml")
    assert task.workspace == grid_workspace(2, 3)
    assert [(r.name, r.start, r.sensors, r.actions) for r in task.robots] == [
        ("robot1", "r1", ("glass",), ()), ("robot2", "r6", (), ())]
    assert [ast.to_text(f) for f in task.sys_safety] == [
        "robot1.glass' -> robot1.heading(r2)'", "!robot1.glass' -> robot1.heading(r1)'"]
    assert [ast.to_text(f) for f in task.sys_liveness] == ["robot2.in(r4)"]
    assert task.sys_init == task.env_init == task.env_safety == task.env_liveness == ()


@pytest.mark.parametrize("path", sorted(EXAMPLES.glob("*.yaml")), ids=lambda p: p.name)
def test_every_example_loads(path):
    task = load_task(path)
    assert task.robots and task.source == str(path)


def test_name_defaults_to_the_file_stem_and_description_is_kept(tmp_path):
    path = tmp_path / "my_task.yaml"
    path.write_text(BASE.replace("name: t\n", "description: hello\n"), encoding="utf-8")
    task = load_task(path)
    assert task.name == "my_task" and task.meta == {"description": "hello"}


def test_quoting_styles_give_positions_inside_the_file():
    text = BASE + ("sys_safety:\n"
                   "  - robot1.glass' -> robot1.carrying'\n"
                   "  - \"!robot1.glass' -> !robot1.carrying'\"\n"
                   "  - '(robot1.glass'' -> robot1.carrying'')'\n"
                   "  - >\n"
                   "    robot1.glass' ->\n"
                   "      robot1.carrying'\n")
    task = parse_task(text, "t.yaml")
    assert [[a.pos for a in ast.atoms(f)] for f in task.sys_safety] == [
        [(12, 5), (12, 22)], [(13, 7), (13, 25)], [(14, 7), (14, 25)], [(16, 5), (17, 7)]]
    assert len({f for f in task.sys_safety[:1] + task.sys_safety[2:]}) == 1


def test_grid_size_and_polygon_workspaces():
    task = parse_task(BASE.replace("{rows: 2, cols: 2}", "{rows: 2, cols: 2, size: 2.5}"), "t")
    assert task.workspace.bounds() == (0.0, 0.0, 5.0, 5.0)
    text = ("workspace:\n  regions:\n    a: [[0, 0], [1, 0], [1, 1], [0, 1]]\n"
            "    b: [[1, 0], [2, 0], [2, 1], [1, 1], [1, 0]]\n"
            "robots: [{name: x, start: a}]\nproximity: false\n")
    task = parse_task(text, "t.yaml")
    assert task.workspace.names == ("a", "b") and task.workspace.adjacent("a", "b")
    assert len(task.workspace.region("b").polygon) == 4  # the closing vertex is dropped
    assert not task.proximity


# Every error class, with the exact message the command line prints.
ERRORS = [
    # YAML
    (SpecError, BASE + "sys_safety: [a\n",
     "t.yaml:12:1: invalid YAML: expected ',' or ']', but got '<stream end>' (while parsing a "
     "flow sequence)"),
    (SpecError, BASE + "sys_safety:\n  - !robot1.glass' -> robot1.carrying'\n",
     "t.yaml:12:5: unexpected YAML tag !robot1.glass' (expected a quoted string: a formula that "
     "starts with '!' must be quoted in YAML)"),
    (SpecError, "", "t.yaml:1:1: the task file is empty (expected a mapping with keys workspace, "
                    "robots and formula sections)"),
    (SpecError, "- 1\n", "t.yaml:1:1: the task file must be a mapping, not a list (expected keys "
                         "name, description, workspace, robots, proximity, env_init, env_safety, "
                         "env_liveness, sys_init, sys_safety, sys_liveness)"),
    # keys
    (SpecError, BASE + "sys_guarantees: []\n",
     "t.yaml:11:1: unknown key 'sys_guarantees' in the task file (expected one of name, "
     "description, workspace, robots, proximity, env_init, env_safety, env_liveness, sys_init, "
     "sys_safety, sys_liveness)"),
    (SpecError, "workspace:\n  grid: {rows: 1, cols: 1}\n",
     "t.yaml:1:1: missing key 'robots' in the task file (expected keys workspace, robots)"),
    (SpecError, BASE + "sys_init: []\nsys_init: []\n",
     "t.yaml:12:1: key 'sys_init' appears twice in the task file"),
    (SpecError, BASE.replace("    start: r4\n", "    start: r4\n    sensor: [x]\n"),
     "t.yaml:11:5: unknown key 'sensor' in a robot (expected one of name, start, sensors, "
     "actions, speed)"),
    (SpecError, "workspace:\n  grid: {rows: 1, cols: 1}\n  regions: {}\nrobots: []\n",
     "t.yaml:2:3: give one of regions, grid and regions_file in workspace (expected regions: "
     "{r1: [[x, y], ...], ...}, grid: {rows: R, cols: C} or regions_file: map.regions)"),
    # types
    (SpecError, BASE + "proximity: maybe\n",
     "t.yaml:11:12: proximity must be true or false, not a string (expected true or false)"),
    (SpecError, BASE + "sys_liveness: robot1.in(r1)\n",
     "t.yaml:11:15: sys_liveness must be a list, not a string (expected a list such as [a, b] "
     "or lines starting with '- ')"),
    (SpecError, BASE.replace("rows: 2", "rows: two"),
     "t.yaml:3:16: grid rows must be an integer, not a string (expected an integer)"),
    (SpecError, BASE + "sys_liveness:\n  - {robot1: in}\n",
     "t.yaml:12:5: a line of sys_liveness must be a formula, not a mapping (expected a formula "
     "such as robot1.in(r1); quote formulas with ': ')"),
    (SpecError, BASE + "sys_liveness:\n  -\n",
     "t.yaml:12:4: empty formula in sys_liveness (expected a formula such as robot1.in(r1))"),
    # robots
    (SpecError, "workspace:\n  grid: {rows: 1, cols: 1}\nrobots: []\n",
     "t.yaml:3:9: the task has no robots (expected at least one robot)"),
    (SpecError, BASE.replace("name: robot2", "name: robot1"),
     "t.yaml:9:11: robot 'robot1' is defined twice (expected distinct robot names)"),
    (SpecError, BASE.replace("[glass]", "[in]"),
     "t.yaml:7:15: 'in' is a reserved word and cannot name a sensor (expected another name)"),
    (SpecError, BASE.replace("[carrying]", "[glass]"),
     "t.yaml:8:15: robot robot1 has two sensors or actions named 'glass' (expected distinct "
     "sensor and action names)"),
    (SpecError, BASE.replace("name: robot2", "name: 2robot"),
     "t.yaml:9:11: invalid robot name '2robot' (expected a name of letters, digits and '_' "
     "that starts with a letter)"),
    (SpecError, "workspace: {grid: {rows: 1, cols: 2}}\nrobots:\n  - {name: a, start: r1, "
                "sensors: [b_c]}\n  - {name: a_b, start: r2, sensors: [c]}\n",
     "t.yaml:4:12: robot a_b needs the game variable 'a_b_c', which robot a already uses "
     "(expected robot, sensor and action names whose variables differ)"),
    (UnknownNameError, BASE.replace("start: r4", "start: r7"),
     "t.yaml:10:12: unknown start region 'r7' of robot2 (expected one of r1, r2, r3, r4)"),
    (SpecError, BASE.replace("start: r4", "start: r1"),
     "t.yaml:10:12: robot1 and robot2 both start in r1, but the proximity rule keeps robots in "
     "different regions (expected different start regions, or proximity: false)"),
    # names in formulas
    (UnknownNameError, BASE + "sys_liveness:\n  - robot3.in(r1)\n",
     "t.yaml:12:5: unknown robot 'robot3' (expected one of robot1, robot2)"),
    (UnknownNameError, BASE + "sys_liveness:\n  - robot1.in(r1) | robot2.in(r9)\n",
     "t.yaml:12:21: unknown region 'r9' in robot2.in(r9) (expected one of r1, r2, r3, r4)"),
    (UnknownNameError, BASE + "sys_safety:\n  - \"robot1.glass' -> robot1.plastic'\"\n",
     "t.yaml:12:23: robot1 has no sensor or action 'plastic' (expected one of glass, carrying, "
     "in(region), heading(region))"),
    (UnknownNameError, BASE + "sys_liveness:\n  - 'robot1.glass'' -> robot1.nope'\n",
     "t.yaml:12:24: robot1 has no sensor or action 'nope' (expected one of glass, carrying, "
     "in(region), heading(region))"),
    # formula syntax, inside the file
    (FormulaSyntaxError, BASE + "sys_safety:\n  - robot1.glass' -> & robot1.carrying'\n",
     "t.yaml:12:22: unexpected operator '&' (expected a proposition such as robot1.in(r1), '!', "
     "'(', 'next', 'TRUE' or 'FALSE')"),
    (FormulaSyntaxError, BASE + "sys_safety:\n  - \"robot1.glass' \\\\/ (robot1.carrying\"\n",
     "t.yaml:12:40: unexpected end of formula (expected \"'\", an operator (& | ^ -> <->) or "
     "')')"),
    (FormulaSyntaxError,
     BASE + "sys_safety:\n  - >\n    robot1.glass'\n    -> robot1.carrying' robot2\n",
     "t.yaml:14:25: unexpected name 'robot2' (expected \"'\", an operator (& | ^ -> <->) or "
     "the end of the formula)"),
    (FormulaSyntaxError, BASE + "sys_liveness:\n  - glass\n",
     "t.yaml:12:5: glass is not a robot proposition (expected robot.glass, robot.in(region) or "
     "robot.heading(region), with the robot's name)"),
    # next where GR(1) forbids it
    (TemporalFormError, BASE + "sys_safety:\n  - next(robot1.glass')\n",
     "t.yaml:12:5: next operator applied to robot1.glass', which is already in the next step "
     "(expected at most one next operator on a proposition)"),
    (TemporalFormError, BASE + "env_init:\n  - robot1.carrying\n",
     "t.yaml:12:5: robot1.carrying is not allowed in env_init (expected sensors in the current "
     "step only; start regions come from 'start')"),
    (TemporalFormError, BASE + "env_init:\n  - robot1.glass'\n",
     "t.yaml:12:5: robot1.glass' is not allowed in env_init (expected sensors in the current "
     "step only; start regions come from 'start')"),
    (TemporalFormError, BASE + "sys_init:\n  - robot1.carrying'\n",
     "t.yaml:12:5: robot1.carrying' is not allowed in sys_init (expected no next operator in an "
     "initial condition)"),
    (TemporalFormError, BASE + "env_safety:\n  - robot1.glass' -> robot1.carrying'\n",
     "t.yaml:12:22: robot1.carrying' is not allowed in env_safety (expected no next action or "
     "heading: the environment moves before the robots)"),
    (TemporalFormError, BASE + "env_safety:\n  - robot1.heading(r2)'\n",
     "t.yaml:12:5: robot1.heading(r2)' is not allowed in env_safety (expected no next action or "
     "heading: the environment moves before the robots)"),
    # workspaces
    (WorkspaceError, "workspace:\n  regions:\n    a: [[0,0],[1,0],[1,1],[0,1]]\n"
                     "    b: [[0.5,0],[1.5,0],[1.5,1],[0.5,1]]\nrobots: [{name: x, start: a}]\n",
     "t.yaml:4:5: regions 'a' and 'b' overlap (expected regions that meet only along their "
     "boundaries)"),
    (WorkspaceError, "workspace:\n  regions:\n    a: [[0,0],[1,1],[1,0],[0,1]]\n"
                     "robots: [{name: x, start: a}]\n",
     "t.yaml:3:8: region 'a' is not a simple polygon: edges 1 and 3 of the boundary intersect "
     "(expected at least 3 vertices of a non-self-intersecting boundary)"),
    (WorkspaceError, "workspace:\n  regions:\n    a: [[0,0],[1,0,3],[1,1]]\n"
                     "robots: [{name: x, start: a}]\n",
     "t.yaml:3:15: vertex 2 of region 'a' has 3 coordinates (expected [x, y])"),
    (WorkspaceError, BASE.replace("rows: 2", "rows: 0"),
     "t.yaml:3:16: grid rows must be at least 1, got 0 (expected an integer >= 1)"),
    (WorkspaceError, "workspace:\n  regions: {}\nrobots: [{name: x, start: a}]\n",
     "t.yaml:2:12: the workspace has no regions (expected at least one region)"),
]


@pytest.mark.parametrize("cls, text, message", ERRORS,
                         ids=[f"{k}-{e[0].__name__}" for k, e in enumerate(ERRORS)])
def test_error_messages(cls, text, message):
    err = error(text)
    assert type(err) is cls
    assert str(err) == message
    assert err.file == "t.yaml" and err.line is not None and err.column is not None


def test_every_error_class_is_covered():
    covered = {cls for cls, _, _ in ERRORS}
    assert covered == {SpecError, UnknownNameError, FormulaSyntaxError, TemporalFormError,
                       WorkspaceError}


def test_unreadable_files(tmp_path):
    with pytest.raises(SpecError, match="cannot read the task file") as info:
        load_task(tmp_path / "missing.yaml")
    assert info.value.file == str(tmp_path / "missing.yaml")
    bad = tmp_path / "latin1.yaml"
    bad.write_bytes(b"name: caf\xe9\n")
    with pytest.raises(SpecError, match="not UTF-8"):
        load_task(bad)


def test_programmatic_tasks_are_validated_too():
    ws = grid_workspace(1, 2)
    robots = (Robot("a", "r1", ("s",)),)
    Task(ws, robots, sys_liveness=(P("a", "in", "r2"),))
    with pytest.raises(UnknownNameError, match="unknown region 'r3'"):
        Task(ws, robots, sys_liveness=(P("a", "in", "r3"),))
    with pytest.raises(UnknownNameError, match="unknown start region"):
        Task(ws, (Robot("a", "r5"),))
    with pytest.raises(TemporalFormError, match="not allowed in env_init"):
        Task(ws, robots, env_init=(P("a", "in", "r1"),))
    with pytest.raises(SpecError, match="both start in r1"):
        Task(ws, (Robot("a", "r1"), Robot("b", "r1")))
    Task(ws, (Robot("a", "r1"), Robot("b", "r1")), proximity=False)
    with pytest.raises(SpecError) as info:
        Task(ws, (), source="x.yaml")
    assert str(info.value) == "x.yaml: the task has no robots (expected at least one robot)"
