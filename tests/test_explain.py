"""``mrsynth explain``: cores, kinds and warnings on the paper's examples and hand-made tasks."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from mrsynth.cli import main
from mrsynth.explanation.candidates import candidates, restrict
from mrsynth.explanation.core import decide
from mrsynth.explanation.report import explain
from mrsynth.spec.loading import LoadOptions, load_bitgame
from mrsynth.solvers import available

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"
DATA = Path(__file__).resolve().parent / "data" / "explain"


def _game(path, motion="interleaved"):
    return load_bitgame(path, LoadOptions(motion=motion))


def _names(lines):
    return sorted(c.group if c.is_group else f"{c.part}:{c.line}:{c.formula}" for c in lines)


def _check_core(bitgame, e):
    """The core is unrealizable and every core minus one is realizable (explicit reference)."""
    cands = e.candidates
    core = [cands.index(c) for c in e.core]
    out = [c for k, c in enumerate(cands) if k not in core]
    assert not decide(restrict(bitgame, out), "explicit", early=False)
    for k in core:
        assert decide(restrict(bitgame, out + [cands[k]]), "explicit", early=False), cands[k]


@pytest.mark.parametrize("solver", available())
def test_example2_one_at_a_time_core(solver):
    bitgame = _game(EXAMPLES / "example2.yaml", "one-at-a-time")
    e = explain(bitgame, solver=solver, simulate=False)
    assert not e.realizable
    assert _names(e.core) == [
        "one robot at a time",
        "sys_liveness:32:robot2.in(r4)",
        "sys_safety:28:robot1.glass' -> robot1.heading(r2)'",
        "sys_safety:29:!robot1.glass' -> robot1.heading(r1)'",
    ]
    assert e.kind == "livelock"
    assert [e.candidates[k].formula for k in e.diagnosis.goals] == ["robot2.in(r4)"]
    assert e.verified
    _check_core(bitgame, e)


def test_example2_interleaved_realizable():
    e = explain(_game(EXAMPLES / "example2.yaml"), simulate=False)
    assert e.realizable and e.core == [] and e.kind is None and e.warnings == []


def test_example1_no_warnings():
    assert explain(_game(EXAMPLES / "example1.yaml"), simulate=False).warnings == []


def test_motion_groups_cover_the_generated_formulas():
    bitgame = _game(EXAMPLES / "example2.yaml", "one-at-a-time")
    groups = [c.group for c in candidates(bitgame) if c.is_group]
    assert groups == ["robot1's topology", "robot2's topology", "one robot at a time",
                      "no two robots in one region"]
    env = [c.group for c in candidates(_game(EXAMPLES / "example2.yaml"), "env") if c.is_group]
    assert env == ["robot1's completion", "robot2's completion",
                   "at most one completion per step", "robot1's fairness", "robot2's fairness"]


def test_deadlock_from_two_conflicting_safety_lines():
    bitgame = _game(DATA / "deadlock.yaml")
    e = explain(bitgame, simulate=False)
    beacon = ["sys_safety:10:robot1.alarm' -> !robot1.beacon'",
              "sys_safety:8:robot1.alarm' -> robot1.beacon'"]
    assert _names(e.core) == beacon
    assert e.kind == "deadlock" and not e.diagnosis.initial
    assert _names([e.candidates[k] for k in e.diagnosis.conflict]) == beacon
    assert "robot1.alarm" in e.env_move
    _check_core(bitgame, e)


def test_livelock_from_an_unreachable_goal():
    bitgame = _game(DATA / "livelock.yaml")
    e = explain(bitgame, simulate=False)
    assert _names(e.core) == ["robot1's topology", "sys_liveness:12:robot1.in(r3)",
                              "sys_safety:9:!robot1.heading(r2)'"]
    assert e.kind == "livelock"
    assert [e.candidates[k].formula for k in e.diagnosis.goals] == ["robot1.in(r3)"]
    _check_core(bitgame, e)


def test_deadlock_at_the_start(tmp_path):
    spec = tmp_path / "start.yaml"
    spec.write_text("workspace: {grid: {rows: 1, cols: 2}}\n"
                    "robots: [{name: bot, start: r1}]\n"
                    "sys_init: [bot.in(r2)]\n")
    e = explain(_game(spec), simulate=False)
    assert e.kind == "deadlock" and e.diagnosis.initial
    assert _names(e.core) == ["sys_init:3:bot.in(r2)"]


def test_unsatisfiable_assumption_warning():
    e = explain(_game(DATA / "unsatisfiable_assumption.yaml"), simulate=False)
    assert e.realizable
    assert [w.kind for w in e.warnings] == ["unsatisfiable-assumption"]
    assert _names(e.warnings[0].lines) == ["env_safety:11:!robot1.alarm'",
                                           "env_safety:9:robot1.alarm'"]


SLUGS = """\
[INPUT]
x
[OUTPUT]
y
z
[ENV_TRANS]
y -> !x'
[ENV_LIVENESS]
x
[SYS_LIVENESS]
z -> y
"""


def test_slugs_file_warnings_name_their_lines(tmp_path):
    spec = tmp_path / "forced.structuredslugs"
    spec.write_text(SLUGS)
    e = explain(_game(spec), simulate=False)
    assert e.realizable
    kinds = [w.kind for w in e.warnings]
    assert kinds == ["not-well-separated", "vacuous-goal"]
    assert _names(e.warnings[0].lines) == ["env_liveness:9:x", "env_safety:7:y -> !x'"]
    assert _names(e.warnings[1].lines) == ["sys_liveness:11:z -> y"]


def test_slugs_file_core_lines(tmp_path):
    spec = tmp_path / "core.structuredslugs"
    spec.write_text("[INPUT]\nx\n[OUTPUT]\ny\n[SYS_TRANS]\nx' -> y'\n# the mistake\n"
                    "x' -> !y'\ny' | !y'\n")
    e = explain(_game(spec), simulate=False)
    assert _names(e.core) == ["sys_safety:6:x' -> y'", "sys_safety:8:x' -> !y'"]
    assert e.kind == "deadlock"


# ---------------------------------------------------------------------------- command line


def test_cli_text_and_exit_status(capsys):
    assert main(["explain", str(EXAMPLES / "example2.yaml"), "--encoding", "one-at-a-time",
                 "--no-simulate"]) == 20
    out = capsys.readouterr().out
    assert out.startswith("UNREALIZABLE\n")
    assert "motion: one robot at a time" in out and "livelock" in out
    assert "example2.yaml:32 sys_liveness: robot2.in(r4)" in out
    assert main(["explain", str(EXAMPLES / "example2.yaml"), "--no-simulate"]) == 10
    assert capsys.readouterr().out.startswith("REALIZABLE\n")


def test_cli_json(capsys):
    assert main(["explain", str(EXAMPLES / "example2.yaml"), "--encoding", "one-at-a-time",
                 "--json"]) == 20
    record = json.loads(capsys.readouterr().out)
    assert record["realizable"] is False and record["kind"] == "livelock"
    assert {"section": "motion", "name": "one robot at a time",
            "part": "sys_safety"} in record["core"]
    assert {"section": "sys_liveness", "line": 32, "formula": "robot2.in(r4)"} in record["core"]
    assert any("toggles robot1_glass" in s for s in record["story"])
    assert record["warnings"] == [] and record["verified"] is True
    assert main(["explain", str(DATA / "unsatisfiable_assumption.yaml"), "--json"]) == 10
    record = json.loads(capsys.readouterr().out)
    assert record["realizable"] is True and record["core"] == [] and record["kind"] is None
    assert record["warnings"][0]["kind"] == "unsatisfiable-assumption"
    assert {"section": "env_safety", "line": 9, "formula": "robot1.alarm'"} in \
        record["warnings"][0]["lines"]


def test_cli_bad_input(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text("workspace: {grid: {rows: 1, cols: 2}}\nrobots: [{name: bot, start: r1}]\n"
                   "sys_liveness: [bot.in(r9)]\n")
    assert main(["explain", str(bad)]) == 2
    err = capsys.readouterr().err
    assert f"{bad}:3:" in err and "r9" in err and "Traceback" not in err
    assert main(["explain", str(tmp_path / "missing.yaml")]) == 2
