"""`mrsynth synth --reply` and `--no-minimize`, and the sizes `--json` reports."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from mrsynth.cli import main

ROOT = Path(__file__).resolve().parent.parent
EX2 = str(ROOT / "examples" / "example2.yaml")


def synth_json(capsys, *argv):
    code = main(["synth", EX2, "--solver", "explicit", "--json", *argv])
    out, err = capsys.readouterr()
    return code, json.loads(out), err


@pytest.mark.parametrize("reply", ["canonical", "progress"])
def test_reply_rule_is_used_and_verified(capsys, reply):
    code, record, _ = synth_json(capsys, "--reply", reply)
    assert code == 10 and record["verified"] is True
    assert record["stats"]["reply"] == reply


@pytest.mark.parametrize("solver", ["explicit", "bdd", "auto"])
def test_default_reply_of_interleaved_is_progress(capsys, solver):
    code = main(["synth", EX2, "--solver", solver, "--encoding", "interleaved", "--json"])
    record = json.loads(capsys.readouterr().out)
    assert code == 10 and record["stats"]["reply"] == "progress" and record["verified"]
    assert record["stats"]["goal_order"] == "round-robin"


@pytest.mark.parametrize("solver", ["pysat", "z3"])
def test_default_reply_of_sat_back_ends_is_canonical(capsys, solver):
    code = main(["synth", EX2, "--solver", solver, "--json"])
    record = json.loads(capsys.readouterr().out)
    assert code == 10 and record["stats"]["reply"] == "canonical" and record["verified"]


def test_one_at_a_time_default_is_canonical(capsys):
    code = main(["synth", str(ROOT / "examples" / "example1.yaml"), "--solver", "explicit",
                 "--encoding", "one-at-a-time", "--json"])
    record = json.loads(capsys.readouterr().out)
    assert code == 10 and record["stats"]["reply"] == "canonical" and record["verified"]
    assert record["stats"]["goal_order"] == "round-robin"


def test_json_sizes_before_and_after(capsys):
    """Example 2 with canonical replies: 18 nodes as extracted, fewer minimised."""
    code, record, _ = synth_json(capsys, "--reply", "canonical")
    assert code == 10 and record["verified"] is True
    assert record["strategy_states"] <= record["strategy_states_unminimized"]
    code, plain, _ = synth_json(capsys, "--reply", "canonical", "--no-minimize")
    assert code == 10 and plain["verified"] is True
    assert plain["strategy_states"] == plain["strategy_states_unminimized"]
    assert plain["strategy_states_unminimized"] == record["strategy_states_unminimized"]
    assert record["strategy_states"] < plain["strategy_states"]
    code, small, _ = synth_json(capsys, "--reply", "canonical", "--minimize", "smallest")
    assert code == 10 and small["verified"] is True
    assert small["strategy_states"] <= record["strategy_states"]


def test_text_output_names_both_sizes(capsys):
    code = main(["synth", EX2, "--solver", "explicit", "--reply", "canonical"])
    out = capsys.readouterr().out
    assert code == 10
    assert "before minimisation" in out and "verified" in out


def test_minimised_file_verifies(capsys, tmp_path):
    out_file = tmp_path / "ex2.json"
    assert main(["synth", EX2, "--solver", "explicit", "-o", str(out_file)]) == 10
    capsys.readouterr()
    assert main(["verify", EX2, str(out_file)]) == 0


def test_reply_with_bounded_is_an_error(capsys):
    code = main(["synth", EX2, "--bounded", "--reply", "progress"])
    _, err = capsys.readouterr()
    assert code == 2 and "--reply" in err and "Traceback" not in err


def test_unknown_reply_rule_is_rejected(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["synth", EX2, "--reply", "fastest"])
    assert exc.value.code == 2
