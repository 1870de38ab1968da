"""The temporal operators of LTLMoP, TuLiP and Spectra users ([] <> G F GF) in task files:
accepted where the section already means them, a TemporalFormError at line and column where not."""

from __future__ import annotations

import re

import pytest

import mrsynth
from mrsynth.errors import TemporalFormError
from mrsynth.logic import ast
from mrsynth.logic.formula import parse_formula
from mrsynth.task.taskfile import parse_task

BASE = """\
name: t
workspace:
  grid: {rows: 2, cols: 2}
robots:
  - name: robot1
    start: r1
    sensors: [glass]
  - name: robot2
    start: r4
"""  # the next line of a test's text is line 10


@pytest.mark.parametrize("section, text, plain", [
    ("sys_liveness", "[]<> robot1.in(r3)", "robot1.in(r3)"),
    ("sys_liveness", "[] <> robot1.in(r3)", "robot1.in(r3)"),
    ("env_liveness", "GF robot1.glass", "robot1.glass"),
    ("sys_liveness", "G F (robot1.in(r3) | robot2.in(r1))", "robot1.in(r3) | robot2.in(r1)"),
    ("sys_liveness", "[]<>(robot1.in(r3))", "robot1.in(r3)"),
    ("sys_safety", "[](robot1.glass' -> robot1.heading(r2)')", "robot1.glass' -> robot1.heading(r2)'"),
    ("sys_safety", "G (robot1.glass' -> robot1.heading(r2)')", "robot1.glass' -> robot1.heading(r2)'"),
    ("env_safety", "[] !robot1.glass'", "!robot1.glass'"),
    ("sys_safety", "G(robot1.in(r1) -> !robot2.in(r2)')", "robot1.in(r1) -> !robot2.in(r2)'"),
])
def test_a_leading_operator_means_what_the_section_means(section, text, plain):
    assert parse_formula(text, section=section) == parse_formula(plain, section=section)


def test_g_and_f_are_names_where_no_formula_follows():
    f = parse_formula("G.x & robot1.in(F) & F.y'", section="sys_safety")
    assert ast.to_text(f) == "G.x & robot1.in(F) & F.y'"


@pytest.mark.parametrize("section, text, column, message", [
    ("sys_safety", "robot1.glass -> <> robot1.in(r2)", 17, "<> inside a safety line"),
    ("sys_safety", "<> robot1.in(r2)", 1, "<> cannot stand in a safety line"),
    ("sys_safety", "F robot1.in(r2)", 1, "F cannot stand in a safety line"),
    ("sys_safety", "[]<> robot1.in(r2)", 1, "[]<> cannot stand in a safety line"),
    ("sys_safety", "GF robot1.in(r2)", 1, "GF cannot stand in a safety line"),
    ("sys_safety", "[] robot1.glass -> robot1.in(r2)'", 1, "[] inside a safety line"),
    ("sys_liveness", "[] robot1.in(r2)", 1, "[] cannot stand in a liveness line"),
    ("sys_liveness", "robot1.in(r2) | []<> robot2.in(r1)", 17, "[] inside a liveness line"),
    ("sys_liveness", "<> robot1.in(r2)", 1, "<> cannot stand in a liveness line"),
    ("sys_liveness", "[]<> <> robot1.in(r2)", 6, "<> inside a liveness line"),
    ("sys_init", "[] robot1.in(r1)", 1, "[] cannot stand in an initial condition"),
    ("env_init", "robot1.glass & G !robot1.glass", 16, "G inside an initial condition"),
])
def test_an_operator_where_the_section_does_not_mean_it_is_an_error(section, text, column,
                                                                     message):
    with pytest.raises(TemporalFormError, match=re.escape(message)) as info:
        parse_task(BASE + f"{section}:\n  - \"{text}\"\n", "t.yaml")
    err = info.value
    assert (err.file, err.line, err.column) == ("t.yaml", 11, 5 + column) and err.expected
    assert str(err).startswith(f"t.yaml:11:{5 + column}: ")


def test_a_task_written_with_operators_is_the_same_game(tmp_path):
    plain = BASE + ("sys_safety:\n  - \"robot1.glass' -> robot1.heading(r2)'\"\n"
                    "sys_liveness:\n  - robot2.in(r1)\n")
    marked = BASE + ("sys_safety:\n  - \"[](robot1.glass' -> robot1.heading(r2)')\"\n"
                     "sys_liveness:\n  - \"[]<> robot2.in(r1)\"\n")
    (tmp_path / "plain.yaml").write_text(plain)
    (tmp_path / "marked.yaml").write_text(marked)
    a = mrsynth.load(tmp_path / "plain.yaml")
    b = mrsynth.load(tmp_path / "marked.yaml")
    assert a.game == b.game
    assert mrsynth.synthesize(a, "explicit").answer == mrsynth.synthesize(b, "explicit").answer
