"""mrsynth.comparison: planning, result rows and tables, runs in child processes, the CLI."""

from __future__ import annotations

import csv
import io
import json
import os
import stat
import time

import pytest

from mrsynth.cli import main
from mrsynth.comparison import (Limits, Row, Spec, disagreements, plan, run_all, run_one, to_csv,
                             to_json, to_markdown, verification_failures)
from mrsynth.cli import compare as compare_cli
from mrsynth.comparison import rows as rows_mod
from mrsynth.comparison.backends import BACKENDS, DEFAULT_BACKENDS, get, unavailable_reason
from mrsynth.comparison.specs import NO_MOTION, Run
from mrsynth.errors import MrsynthError, SpecError
from mrsynth.solvers import SOLVERS

EXAMPLE2 = "examples/example2.yaml"


@pytest.fixture(autouse=True)
def _repo_root(monkeypatch):
    monkeypatch.chdir(os.path.join(os.path.dirname(__file__), ".."))


# ---------------------------------------------------------------------------- specs and plans


def test_spec_parse_file_and_family():
    assert Spec.parse(EXAMPLE2).motion_applies
    fam = Spec.parse("patrol:2:3x3:sensors")
    assert fam.task is not None and fam.label == "patrol-2r-3x3-sensors"
    assert not Spec.parse("x.slugsin").motion_applies
    with pytest.raises(SpecError):
        Spec.parse("patrol:2:3")
    with pytest.raises(SpecError):
        Spec(label="nothing")


def test_plan_every_combination_and_slugs_without_motion(tmp_path):
    game = tmp_path / "g.structuredslugs"
    game.write_text("[INPUT]\nx\n[OUTPUT]\ny\n[SYS_TRANS]\ny' <-> x'\n")
    runs = plan([Spec.parse(EXAMPLE2), Spec.from_path(game)],
                motions=["interleaved", "one-at-a-time"], region_encodings=["binary", "onehot"],
                backends=list(SOLVERS))
    assert len(runs) == 2 * 2 * len(SOLVERS) + 2 * len(SOLVERS)
    slugs_runs = [r for r in runs if r.spec.path == str(game)]
    assert {r.encoding_label for r in slugs_runs} == {NO_MOTION}
    assert slugs_runs[0].game_key == (str(game), NO_MOTION, "binary")


def test_spec_bitgame_of_task_matches_file():
    from mrsynth.comparison.families import patrol

    spec = Spec.from_task(patrol(2, 2, 3))
    bg = spec.bitgame("interleaved", "onehot")
    assert len(bg.input_bits) == 2 * 6
    assert len(Spec.parse(EXAMPLE2).bitgame("one-at-a-time", "binary").state_bits) == 7


def test_backend_registry():
    assert set(SOLVERS) <= set(BACKENDS) and DEFAULT_BACKENDS == tuple(SOLVERS)
    assert get("z3-qe").solver == "z3" and get("z3-qe").options == {"cpre_method": "qe"}
    assert unavailable_reason("pysat") is None
    with pytest.raises(MrsynthError):
        get("nope")


# ---------------------------------------------------------------------------- rows and tables


def _row(backend, status, **kw):
    return Row("s.yaml", "interleaved", "binary", backend, status=status, **kw)


def test_disagreement_between_backends_and_region_encodings():
    rows = [_row("pysat", "realizable"), _row("z3", "unrealizable"), _row("explicit", "timeout")]
    (d,) = disagreements(rows)
    assert d.backends == {"pysat": True, "z3": False}
    assert "DISAGREEMENT" in str(d) and "s.yaml" in str(d)
    onehot = Row("s.yaml", "interleaved", "onehot", "pysat", status="unrealizable")
    (d,) = disagreements([_row("pysat", "realizable"), onehot])
    assert d.region_encoding == "*"
    assert disagreements([_row("pysat", "realizable"), _row("z3", "realizable")]) == []


def test_tables_markdown_csv_json():
    rows = [_row("pysat", "realizable", seconds=1.25, strategy_states=18,
                 strategy_kind="strategy", state_bits=13, stats={"sat_calls": 9, "x": {"a": 1}},
                 verified=True),
            _row("z3", "timeout", message="no answer within 1 s")]
    md = to_markdown(rows)
    assert "| s.yaml | interleaved | binary | pysat | REALIZABLE | 1.250 | 18 | 13 | sat_calls=9 " \
           "| yes |" in md
    assert "| timeout |" in md
    parsed = list(csv.DictReader(io.StringIO(to_csv(rows))))
    assert parsed[0]["status"] == "realizable" and json.loads(parsed[0]["stats"])["x"] == {"a": 1}
    assert parsed[1]["seconds"] == ""
    back = [Row.from_dict(d) for d in json.loads(to_json(rows))]
    assert back == rows
    assert rows_mod.from_csv(to_csv(rows)) == rows
    with pytest.raises(MrsynthError):
        rows_mod.render(rows, "html")


def test_verification_failures():
    rows = [_row("pysat", "realizable", verified=False), _row("z3", "realizable", verified=True)]
    assert [r.backend for r in verification_failures(rows)] == ["pysat"]


# ---------------------------------------------------------------------------- child processes


def test_run_one_solves_and_verifies():
    row = run_one(Run(Spec.parse(EXAMPLE2), "one-at-a-time", "binary", "explicit"),
                  Limits(timeout=60))
    assert row.status == "unrealizable" and row.verified is True
    assert row.strategy_kind == "counterstrategy" and row.strategy_states > 0
    assert row.state_bits == 7 and row.seconds > 0 and "states" in row.stats


def test_run_one_kills_on_timeout():
    start = time.monotonic()
    row = run_one(Run(Spec.parse("patrol:3:4x4"), "interleaved", "binary", "pysat"),
                  Limits(timeout=1.5))
    assert row.status == "timeout" and "1.5" in row.message
    assert time.monotonic() - start < 15


def test_run_one_explicit_too_large():
    row = run_one(Run(Spec.parse("patrol:2:5x5"), "interleaved", "onehot", "explicit"),
                  Limits(timeout=30))
    assert row.status == "too large" and "explicit" in row.message


def test_run_one_memory_limit_is_a_row():
    row = run_one(Run(Spec.parse(EXAMPLE2), "interleaved", "binary", "pysat"),
                  Limits(timeout=30, memory_mb=40))
    assert row.status in ("out of memory", "error")
    assert row.realizable is None


def test_run_one_bad_file_is_an_error_row(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("robots: [\n")
    row = run_one(Run(Spec.from_path(bad), "interleaved", "binary", "pysat"), Limits(timeout=30))
    assert row.status == "error" and "bad.yaml" in row.message


def test_run_all_keeps_order_and_reports_rows():
    seen = []
    runs = plan([Spec.parse(EXAMPLE2)], motions=["one-at-a-time"], region_encodings=["binary"],
                backends=["explicit", "pysat"])
    rows = run_all(runs, Limits(timeout=60, verify=False), jobs=2, progress=False,
                   on_row=seen.append)
    assert [r.backend for r in rows] == ["explicit", "pysat"] and len(seen) == 2
    assert all(r.verified is None and r.status == "unrealizable" for r in rows)


def test_limits_reject_nonsense():
    with pytest.raises(MrsynthError):
        Limits(timeout=0)
    with pytest.raises(MrsynthError):
        Limits(context="fork")


# ---------------------------------------------------------------------------- slugs peer


def test_slugs_peer_with_stand_in_binary(tmp_path, monkeypatch):
    from mrsynth.comparison import slugs_peer

    fake = tmp_path / "slugs"
    fake.write_text("#!/bin/sh\ngrep -q '^\\[SYS_LIVENESS\\]' \"$2\" && "
                    "echo 'RESULT: Specification is realizable.' >&2\n")
    fake.chmod(fake.stat().st_mode | stat.S_IEXEC)
    monkeypatch.setenv(slugs_peer.SLUGS_ENV, str(fake))
    assert slugs_peer.unavailable_reason() is None
    bg = Spec.parse(EXAMPLE2).bitgame("interleaved", "binary")
    assert slugs_peer.solve(bg).realizable is True
    monkeypatch.setenv(slugs_peer.SLUGS_ENV, str(tmp_path / "absent"))
    assert "not found" in slugs_peer.unavailable_reason()
    # $SLUGS (as slugs' build notes export it) names the binary too
    monkeypatch.delenv(slugs_peer.SLUGS_ENV)
    monkeypatch.setenv("SLUGS", str(fake))
    assert slugs_peer.slugs_binary() == str(fake)


def test_slugs_is_killed_with_its_run_at_the_time_limit(tmp_path, monkeypatch):
    """A slugs that never answers ends with its run: a timeout row, and no slugs left running."""
    from mrsynth.comparison import slugs_peer

    pid_file = tmp_path / "pid"
    fake = tmp_path / "slugs"
    fake.write_text(f"#!/bin/sh\necho $$ > {pid_file}\nexec sleep 300\n")
    fake.chmod(fake.stat().st_mode | stat.S_IEXEC)
    monkeypatch.setenv(slugs_peer.SLUGS_ENV, str(fake))
    [run] = plan([Spec.parse(EXAMPLE2)], motions=["interleaved"], region_encodings=["binary"],
                 backends=["slugs"])
    row = run_one(run, Limits(timeout=3, verify=False))
    assert row.status == "timeout"
    pid = int(pid_file.read_text())
    for _ in range(50):
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            break
        time.sleep(0.1)
    else:
        os.kill(pid, 9)
        pytest.fail("slugs went on running after its run was killed")


# ---------------------------------------------------------------------------- the CLI


def _example2_answers(rows):
    for r in rows:
        expected = "unrealizable" if r["encoding"] == "one-at-a-time" else "realizable"
        assert r["status"] == expected, r
        assert r["verified"] is True, r
    return {(r["encoding"], r["region_encoding"], r["backend"]) for r in rows}


def test_cli_compare_example2_fast_backends(tmp_path, capsys):
    out = tmp_path / "rows.json"
    code = main(["compare", EXAMPLE2, "--solvers", "explicit", "pysat", "--format", "json",
                 "-o", str(out), "--no-progress", "--workers", "0"])
    assert code == 0
    keys = _example2_answers(json.loads(out.read_text()))
    assert len(keys) == 2 * 2 * 2
    assert "8 rows written" in capsys.readouterr().out


@pytest.mark.slow
def test_cli_compare_example2_every_backend(capsys):
    """The issue's acceptance check: ``mrsynth compare examples/example2.yaml``, defaults."""
    code = main(["compare", EXAMPLE2, "--format", "json", "--timeout", "300", "--workers", "0"])
    assert code == 0
    keys = _example2_answers(json.loads(capsys.readouterr().out))
    assert keys == {(m, r, b) for m in ("interleaved", "one-at-a-time")
                    for r in ("binary", "onehot") for b in SOLVERS}


def test_cli_compare_markdown_to_stdout(capsys):
    code = main(["compare", EXAMPLE2, "--solvers", "explicit", "--encodings", "one-at-a-time",
                 "--region-encodings", "binary", "--no-progress", "--workers", "0"])
    text = capsys.readouterr().out
    assert code == 0
    assert text.startswith("| spec | encoding | regions | back end | result |")
    assert "| examples/example2.yaml | one-at-a-time | binary | explicit | UNREALIZABLE |" in text


def test_cli_compare_disagreement_exits_3(monkeypatch, capsys):
    rows = [Row(EXAMPLE2, "interleaved", "binary", "pysat", status="realizable", verified=True),
            Row(EXAMPLE2, "interleaved", "binary", "z3", status="unrealizable", verified=True)]
    monkeypatch.setattr("mrsynth.cli.compare.run_sweep", lambda *a, **k: rows)
    code = main(["compare", EXAMPLE2, "--solvers", "pysat", "z3", "--no-progress",
                 "--workers", "0"])
    assert code == compare_cli.EXIT_DISAGREEMENT == 3
    assert "DISAGREEMENT on examples/example2.yaml" in capsys.readouterr().err


def test_cli_compare_failed_verification_exits_4(monkeypatch, capsys):
    rows = [Row(EXAMPLE2, "interleaved", "binary", "pysat", status="realizable", verified=False,
                message="verification failed: edge")]
    monkeypatch.setattr("mrsynth.cli.compare.run_sweep", lambda *a, **k: rows)
    assert main(["compare", EXAMPLE2, "--solvers", "pysat", "--no-progress", "--workers", "0"]) == 4
    assert "VERIFICATION FAILED" in capsys.readouterr().err


def test_cli_compare_bad_spec_exits_2(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text("robots: [\n")
    assert main(["compare", str(bad), "--no-progress", "--workers", "0"]) == 2
    assert "bad.yaml" in capsys.readouterr().err
    assert main(["compare", str(tmp_path / "missing.yaml"), "--no-progress", "--workers", "0"]) == 2


# ---------------------------------------------------------------------------- bounded column


def test_bounded_column():
    row = run_one(Run(Spec.parse(EXAMPLE2), "interleaved", "binary", "pysat"),
                  Limits(timeout=120, bounded=True))
    assert row.status == "realizable" and row.verified is True
    assert isinstance(row.bounded_states, int) and row.bounded_memory >= 1
    assert row.bounded_states <= row.strategy_states
    assert f"| {row.bounded_memory}, {row.bounded_states} |" in to_markdown([row], bounded=True)


def test_bounded_column_not_repeated_for_fixpoint_variants():
    """z3-qe differs from z3 in the fixpoint only: its bounded cell stays empty, not a rerun."""
    row = run_one(Run(Spec.parse(EXAMPLE2), "interleaved", "binary", "z3-qe"),
                  Limits(timeout=120, bounded=True))
    assert row.status == "realizable" and row.verified is True
    assert row.bounded_states is None and row.bounded_memory is None
