"""The command-line contract: first line, exit codes, JSON, errors, strategies on disk."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from mrsynth.cli import main

ROOT = Path(__file__).resolve().parent.parent
EX1 = str(ROOT / "examples" / "example1.yaml")
EX2 = str(ROOT / "examples" / "example2.yaml")


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


@pytest.mark.parametrize("region_encoding", ["binary", "onehot"])
@pytest.mark.parametrize("encoding,answer,code", [
    ("one-at-a-time", "UNREALIZABLE", 20),
    ("interleaved", "REALIZABLE", 10),
])
def test_example2_paper_result(capsys, encoding, answer, code, region_encoding):
    got, out, _ = run(capsys, "synth", EX2, "--encoding", encoding, "--solver", "explicit",
                      "--region-encoding", region_encoding)
    assert got == code
    assert out.splitlines()[0] == answer
    assert "verified" in out


def test_default_encoding_is_interleaved(capsys):
    code, out, _ = run(capsys, "synth", EX2, "--solver", "explicit")
    assert (code, out.splitlines()[0]) == (10, "REALIZABLE")


@pytest.mark.parametrize("encoding", ["one-at-a-time", "interleaved"])
def test_example1_realizable(capsys, encoding):
    # interleaved: the answer only (its 2,779-node strategy is minimised and verified by
    # test_backends.test_example1_interleaved_both_replies)
    flags = ["--realizability"] if encoding == "interleaved" else []
    code, out, _ = run(capsys, "synth", EX1, "--encoding", encoding, "--solver", "explicit", *flags)
    assert (code, out.splitlines()[0]) == (10, "REALIZABLE")


@pytest.mark.parametrize("solver", ["pysat", pytest.param("z3", marks=pytest.mark.slow)])
def test_example1_symbolic_back_ends_verified(capsys, tmp_path, solver):
    """`mrsynth synth examples/example1.yaml --solver pysat|z3`: a strategy that verifies, and
    whose file `mrsynth verify` accepts (z3 takes minutes: slow)."""
    out_file = tmp_path / "ex1.json"
    code, out, _ = run(capsys, "synth", EX1, "--solver", solver, "-o", str(out_file))
    lines = out.splitlines()
    assert (code, lines[0]) == (10, "REALIZABLE")
    assert any("verified" in line for line in lines)
    code, out, _ = run(capsys, "verify", EX1, str(out_file))
    assert code == 0, out


def test_json_is_one_object(capsys):
    code, out, _ = run(capsys, "synth", EX2, "--solver", "pysat", "--json")
    assert code == 10
    record = json.loads(out)
    assert record["realizable"] is True
    assert record["encoding"] == "interleaved" and record["solver"] == "pysat"
    assert record["seconds"] >= 0
    assert record["game"]["bits"] == 13 and record["game"]["variables"] == 5
    assert record["strategy_states"] > 0 and record["verified"] is True
    assert record["stats"]["sat_calls"] > 0


def test_strategy_written_and_verified(capsys, tmp_path):
    target = tmp_path / "ex2.json"
    code, _, _ = run(capsys, "synth", EX2, "--solver", "explicit", "-o", str(target))
    assert code == 10
    data = json.loads(target.read_text())
    assert data["version"] == 0 and "nodes" in data and "variables" in data
    code, out, _ = run(capsys, "verify", EX2, str(target))
    assert code == 0 and out.splitlines()[0] == "VERIFIED"


def test_counterstrategy_written_and_verified(capsys, tmp_path):
    target = tmp_path / "cs.json"
    code, _, _ = run(capsys, "synth", EX2, "--encoding", "one-at-a-time", "--solver", "pysat",
                     "-o", str(target))
    assert code == 20
    code, out, _ = run(capsys, "verify", EX2, str(target), "--encoding", "one-at-a-time")
    assert code == 0, out


def test_verify_rejects_strategy_of_other_model(capsys, tmp_path):
    target = tmp_path / "ex2.json"
    run(capsys, "synth", EX2, "--solver", "explicit", "-o", str(target))
    code, out, err = run(capsys, "verify", EX2, str(target), "--encoding", "one-at-a-time")
    assert code == 2 and "Traceback" not in err


def test_bad_formula_reports_file_line_column(capsys, tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("workspace: {grid: {rows: 1, cols: 2}}\n"
                   "robots: [{name: bot, start: r1}]\n"
                   "sys_liveness:\n"
                   "  - bot.in(r2) &\n")
    code, out, err = run(capsys, "synth", str(bad))
    assert code == 2 and out == ""
    line = err.strip()
    assert line.startswith(f"{bad}:4:") and "\n" not in line


def test_unknown_region_reports_location(capsys, tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("workspace: {grid: {rows: 1, cols: 2}}\n"
                   "robots: [{name: bot, start: r1}]\n"
                   "sys_liveness: [bot.in(r7)]\n")
    code, _, err = run(capsys, "synth", str(bad))
    assert code == 2 and err.startswith(f"{bad}:3:") and "r7" in err


def test_missing_file(capsys, tmp_path):
    code, _, err = run(capsys, "synth", str(tmp_path / "nope.yaml"))
    assert code == 2 and "nope.yaml" in err and "Traceback" not in err


def test_console_script_exit_status():
    """The installed entry point behaves like ``main`` (no traceback, SYNTCOMP status)."""
    proc = subprocess.run([sys.executable, "-m", "mrsynth.cli", "synth", EX2, "--encoding",
                           "one-at-a-time", "--solver", "explicit"], capture_output=True, text=True)
    assert proc.returncode == 20 and proc.stdout.startswith("UNREALIZABLE\n")


def test_help_explains(capsys):
    with pytest.raises(SystemExit) as info:
        main(["synth", "--help"])
    assert info.value.code == 0
    out = capsys.readouterr().out
    assert "--encoding" in out and "one-at-a-time" in out and "REALIZABLE" in out


# ---------------------------------------------------------------------------- --bounded


def test_bounded_finds_the_smallest_controller(capsys, tmp_path):
    target = tmp_path / "ex2.json"
    code, out, _ = run(capsys, "synth", EX2, "--bounded", "--timeout", "600", "-o", str(target))
    assert (code, out.splitlines()[0]) == (10, "REALIZABLE")
    assert "smallest controller: 1 memory states" in out and f"written to {target}" in out
    code, out, _ = run(capsys, "verify", EX2, str(target))
    assert code == 0, out


@pytest.mark.parametrize("solver", ["pysat", "z3", "explicit"])
def test_bounded_timeout_says_so(capsys, tmp_path, solver):
    # Deterministic: the deadline is counted from the start of bounded_synthesize, which computes
    # the whole fixpoint before it first looks at the clock (listing the game for pysat and
    # explicit, before the z3 call for z3), and that takes far longer than a nanosecond.
    target = tmp_path / "none.json"
    code, out, err = run(capsys, "synth", EX2, "--bounded", "--solver", solver,
                         "--timeout", "1e-9", "-o", str(target))
    assert (code, out.splitlines()[0]) == (10, "REALIZABLE")
    assert "bounded synthesis ran out of time (--timeout 1e-09 s): no controller found" in out
    assert f"nothing written to {target}" in out and not target.exists()
    assert "Traceback" not in err
    code, out, _ = run(capsys, "synth", EX2, "--bounded", "--solver", solver, "--timeout", "1e-9",
                       "--json")
    record = json.loads(out)
    assert code == 10 and record["realizable"] is True and record["memory_states"] is None
    assert record["stats"]["timed_out"] is True and "strategy_states" not in record


@pytest.mark.parametrize("options,message", [
    (["--timeout", "0"], "--timeout must be a positive number of seconds"),
    (["--max-states", "2"], "--max-states applies to --bounded only"),
    (["--bounded", "--solver", "z3", "--cpre-method", "qe"],
     "--cpre-method does not apply to --bounded"),
    (["--bounded", "--cpre-method", "cegar"], "--cpre-method does not apply to --bounded"),
    (["--cpre-method", "qe"], "--cpre-method applies to --solver z3 only"),
    (["--bounded", "--timeout", "0"], "--timeout must be a positive number of seconds"),
    (["--bounded", "--timeout", "-1"], "--timeout must be a positive number of seconds"),
    (["--bounded", "--timeout", "nan"], "--timeout must be a positive number of seconds"),
])
def test_synth_rejects_options_that_do_not_apply(capsys, options, message):
    code, out, err = run(capsys, "synth", EX2, *options)
    assert code == 2 and out == ""
    assert err.startswith(f"mrsynth: error: {message}") and err.count("\n") == 1


def test_help_explains_bounded_timeout(capsys):
    with pytest.raises(SystemExit):
        main(["synth", "--help"])
    out = capsys.readouterr().out
    assert "--timeout SECONDS" in out and "exits 10 all the same" in out


def test_default_solver_is_auto_and_says_what_it_chose():
    """Without --solver, synth picks a back end; --json names it and why (Example 1 is the
    issue's command: REALIZABLE with a verified strategy)."""
    import json as _json
    import subprocess
    import sys

    out = subprocess.run([sys.executable, "-m", "mrsynth.cli", "synth", "examples/example1.yaml",
                          "--json"], capture_output=True, text=True, cwd=ROOT)
    assert out.returncode == 10, out.stderr
    record = _json.loads(out.stdout)
    assert record["realizable"] and record["verified"] is True
    assert record["solver"] == "bdd" and "CUDD" in record["solver_reason"]
