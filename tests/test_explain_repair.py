"""Repair suggestions and stories of ``mrsynth explain``: pasted into the file, a suggestion
makes the task realizable; every state of a story satisfies every constraint of the task."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import pytest
from hypothesis import HealthCheck, assume, given, settings

import mrsynth
from gamegen import games
from mrsynth.cli import main
from mrsynth.explanation.candidates import restrict
from mrsynth.explanation.core import decide
from mrsynth.explanation.report import explain
from mrsynth.game.bits import bit_blast
from mrsynth.interop.structuredslugs import read_structuredslugs
from mrsynth.interop.structuredslugs_writer import write_structuredslugs
from mrsynth.logic import ast
from mrsynth.spec.loading import LoadOptions, load_bitgame

DATA = Path(__file__).resolve().parent / "data" / "explain"
DOOR = DATA / "door.yaml"


def paste(task_text: str, section: str, formula: str) -> str:
    """The task file with ``formula`` added to ``section`` as a user would: a new item under
    the section's key, or a new section at the end."""
    item = '  - "' + formula.replace("\\", "\\\\").replace('"', '\\"') + '"\n'
    lines = task_text.splitlines(keepends=True)
    for k, line in enumerate(lines):
        if line.startswith(f"{section}:"):
            lines.insert(k + 1, item)
            return "".join(lines)
    return task_text.rstrip("\n") + f"\n{section}:\n{item}"


def test_door_task_unrealizable_interleaved_repaired_by_a_pasted_line(tmp_path, capsys):
    assert main(["synth", str(DOOR), "--no-verify"]) == 20
    assert main(["synth", str(DOOR), "--encoding", "one-at-a-time"]) == 10
    capsys.readouterr()
    assert main(["explain", str(DOOR), "--json", "--no-simulate"]) == 20
    record = json.loads(capsys.readouterr().out)
    adds = [s for s in record["suggestions"] if s["action"] == "add"]
    assert adds and all(s["section"] in ("env_safety", "env_liveness") for s in adds)
    # the motion template of the README is among them, in the task's names
    assert {"section": "env_safety", "formula":
            "robot1.heading(r3) & !robot1.in(r3) -> (robot1.door' <-> robot1.door)"}.items() \
        <= next(s for s in adds if "on its way to r3" in s["why"]
                and "keeps its value" in s["why"]).items()
    counts = [s["excluded_transitions"] for s in adds]
    assert counts == sorted(counts)
    text = DOOR.read_text()
    for s in adds:
        assert "_" not in s["formula"] and "@" not in s["formula"]  # no bit or variable names
        fixed = tmp_path / "door_fixed.yaml"
        fixed.write_text(paste(text, s["section"], s["formula"]))
        assert main(["synth", str(fixed)]) == 10, s
        out = capsys.readouterr().out
        assert out.startswith("REALIZABLE\n") and ", verified" in out
    drops = [s for s in record["suggestions"] if s["action"] == "drop"]
    assert {(s["section"], s["line"]) for s in drops} == {("sys_safety", 11), ("sys_liveness", 13)}


def test_door_story_shows_the_door_closing_on_the_way():
    e = explain(load_bitgame(DOOR, LoadOptions()), simulate=False)
    assert e.kind == "livelock" and e.summary == {"kind": "livelock", "goal": "robot1.in(r3)"}
    story = "\n".join(e.story)
    assert "robot1 heading to r3" in story and "!robot1.door" in story
    assert e.story[-1].endswith("robot1.in(r3) is never met: livelock")


def test_explain_in_the_api():
    e = mrsynth.explain(str(DOOR))
    assert not e.realizable and e.kind == "livelock"
    lines = [(c.file, c.line, c.section, c.formula) for c in e.core]
    assert lines == [(str(DOOR), 11, "sys_safety", "!robot1.door' -> !robot1.heading(r3)'"),
                     (str(DOOR), 13, "sys_liveness", "robot1.in(r3)")]
    assert e.suggestions[0].section == "env_safety" and e.suggestions[0].formula
    assert e.warnings == [] and e.story
    one = mrsynth.explain(str(mrsynth_example2()), motion="one-at-a-time")
    assert "one robot at a time" in [c.name for c in one.core if c.section == "motion"]
    assert any(s.action == "option" and s.formula == "--encoding interleaved"
               for s in one.suggestions)


def mrsynth_example2() -> Path:
    return Path(__file__).resolve().parent.parent / "examples" / "example2.yaml"


def test_synth_warns_of_an_unsatisfiable_assumption(capsys):
    spec = DATA / "unsatisfiable_assumption.yaml"
    assert main(["synth", str(spec)]) == 10
    captured = capsys.readouterr()
    assert captured.out.startswith("REALIZABLE\n")
    assert "warning: the environment's safety allows it no move" in captured.err
    assert f"{spec}:9 env_safety: robot1.alarm'" in captured.err
    assert main(["synth", str(spec), "--json"]) == 10
    record = json.loads(capsys.readouterr().out)
    assert [w["kind"] for w in record["warnings"]] == ["unsatisfiable-assumption"]
    assert "warnings" in record["timings"]


def test_synth_warns_when_the_system_can_force_a_violation(tmp_path, capsys):
    spec = tmp_path / "forced.structuredslugs"
    spec.write_text("[INPUT]\nx\n[OUTPUT]\ny\nz\n[ENV_TRANS]\ny -> !x'\n[ENV_LIVENESS]\nx\n"
                    "[SYS_LIVENESS]\nz -> y\n")
    assert main(["synth", str(spec), "--json"]) == 10
    record = json.loads(capsys.readouterr().out)
    assert [w["kind"] for w in record["warnings"]] == ["not-well-separated"]
    assert main(["synth", str(DATA.parent.parent.parent / "examples" / "example2.yaml"),
                 "--json"]) == 10
    assert json.loads(capsys.readouterr().out)["warnings"] == []


# ---------------------------------------------------------------------------- properties


def _pasted(game, section: str, formula: str):
    """The random game written as a structuredslugs file with ``formula`` pasted into its
    section, read back and bit-blasted (the initial semantics as the game's)."""
    header = {"env_safety": "[ENV_TRANS]", "env_liveness": "[ENV_LIVENESS]"}[section]
    text = write_structuredslugs(game)
    if header in text:
        text = text.replace(header + "\n", f"{header}\n{formula}\n", 1)
    else:
        text = text.rstrip("\n") + f"\n{header}\n{formula}\n"
    back = read_structuredslugs(text, filename="pasted.structuredslugs")
    return bit_blast(replace(back, init_semantics=game.init_semantics))


def _holds(formulas, bits, state, nxt=None) -> bool:
    env = {(b, False): bool(v) for b, v in zip(bits, state)}
    if nxt is not None:
        env.update({(b, True): bool(v) for b, v in zip(bits, nxt)})
    return all(ast.evaluate(f, env) for f in formulas)


def check_suggestions_and_story(game) -> None:
    bitgame = bit_blast(game)
    assume(not decide(bitgame, "explicit", early=False))
    e = explain(bitgame, solver="explicit", simulate=False)
    assert not e.realizable
    for s in e.suggestions:
        if s.action == "add":
            fixed = _pasted(game, s.section, s.formula)
            assert decide(fixed, "explicit", early=False), s
            # and the system cannot win by making the environment break the new line
            assert not decide(restrict(fixed, (), sys_liveness=(ast.FALSE,)), "explicit",
                              early=False), s
        elif s.action == "drop":
            line = next(c for c in e.core if c.formula == s.formula and c.part == s.section)
            assert decide(restrict(bitgame, [line]), "explicit", early=False), s
    # the story: every state satisfies every constraint of the game
    g, bits = bitgame.game, bitgame.state_bits
    states = e.play.states
    if states:
        assert _holds(g.env_init + g.sys_init, bits, states[0])
    n_in = len(bitgame.input_bits)
    last = len(states) - 1
    for k in range(last):
        s, t = states[k], states[k + 1]
        assert _holds(g.env_safety, bits, s, t)
        if not (e.kind == "deadlock" and k + 1 == last):
            assert _holds(g.sys_safety, bits, s, t)
        else:  # the environment's last move leaves the system no reply
            assert t[n_in:] == (0,) * (len(t) - n_in)
    # the summary's kind and goal are the diagnosis's
    assert e.summary["kind"] == e.kind
    if e.kind == "livelock":
        goals = [e.candidates[k].formula for k in e.diagnosis.goals]
        assert e.summary["goal"] in goals
        if len(goals) == 1:
            assert e.summary["goal"] == goals[0]
    else:
        assert e.summary["goal"] is None


@settings(max_examples=25, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(games())
def test_suggestions_repair_and_stories_are_legal(game):
    check_suggestions_and_story(game)


@pytest.mark.slow
@settings(max_examples=300, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(games(max_bools=3))
def test_suggestions_repair_and_stories_are_legal_many(game):
    check_suggestions_and_story(game)


def test_story_states_of_tasks_satisfy_the_motion_groups():
    """Example 2 one robot at a time, the door task and the livelock task: each story state pair
    satisfies every safety formula of the whole game, generated groups included."""
    for path, motion in ((mrsynth_example2(), "one-at-a-time"), (DOOR, "interleaved"),
                         (DATA / "livelock.yaml", "interleaved")):
        bitgame = load_bitgame(path, LoadOptions(motion=motion))
        e = explain(bitgame, simulate=False)
        g, bits = bitgame.game, bitgame.state_bits
        assert e.play.kind == e.kind == e.summary["kind"] == "livelock"
        assert _holds(g.env_init + g.sys_init, bits, e.play.states[0])
        for s, t in zip(e.play.states, e.play.states[1:]):
            assert _holds(g.env_safety + g.sys_safety, bits, s, t)
