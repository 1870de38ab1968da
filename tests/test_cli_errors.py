"""Every error of the command line names the file (line, column) or the option, comes before any
work is done, and exits 2 in one line without a traceback."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from mrsynth.cli import main

ROOT = Path(__file__).resolve().parents[1]
EX2 = str(ROOT / "examples" / "example2.yaml")


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


@pytest.mark.parametrize("options, message", [
    (["--toggle-probability", "2"], "--toggle-probability must be a number in [0, 1], not 2"),
    (["--toggle-probability", "nan"], "--toggle-probability must be a number in [0, 1]"),
    (["--period", "0"], "--period must be a positive number of seconds, not 0"),
    (["--period", "-1"], "--period must be a positive number of seconds"),
    (["--steps", "-1"], "--steps must be >= 0, not -1"),
    (["--frames", "0"], "--frames must be at least 1"),
    (["--panels", "0"], "--panels must be at least 1"),
    (["--max-time", "0"], "--max-time must be a positive number of seconds"),
    (["--environment", "no-such-events.yaml"], "--environment no-such-events.yaml: no such file"),
    (["--png", "run.jpg"], "the supported suffixes are .png, .svg, .pdf"),
    (["--gif", "run.png"], "--gif run.png: an animation is written as GIF"),
    (["--gif", "/no-such-folder/run.gif"], "--gif /no-such-folder/run.gif: there is no folder"),
])
def test_simulate_options_are_refused_by_name_before_synthesis(capsys, options, message):
    code, out, err = run(capsys, "simulate", EX2, *options)
    assert code == 2 and out == ""          # no REALIZABLE line: nothing was synthesized
    assert err.count("\n") == 1 and message in err and "<input>" not in err


def test_an_event_file_is_read_before_synthesis(capsys, tmp_path):
    events = tmp_path / "events.yaml"
    events.write_text("- {time: 1.0, robot1.glass: true}\n- {time: 2.0, robot1_door: true}\n")
    code, out, err = run(capsys, "simulate", EX2, "--environment", str(events))
    assert code == 2 and out == ""
    assert err.strip() == (f"{events}:2:15: event 2: unknown sensor 'robot1_door' "
                           "(expected one of robot1.glass)")


def test_no_steps_draws_without_a_warning(tmp_path):
    png, gif = tmp_path / "s.png", tmp_path / "s.gif"
    done = subprocess.run([sys.executable, "-W", "error", "-m", "mrsynth.cli", "simulate", EX2,
                           "--steps", "0", "--png", str(png), "--gif", str(gif), "--frames", "2"],
                          capture_output=True, text=True, cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert "Warning" not in done.stderr and done.stderr == ""
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and gif.read_bytes()[:3] == b"GIF"


@pytest.mark.skipif(not Path("/dev/full").exists(), reason="no /dev/full on this system")
@pytest.mark.parametrize("argv", [
    ["synth", EX2, "--solver", "explicit", "-o", "/dev/full"],
    ["export", EX2, "--format", "slugsin", "-o", "/dev/full"],
])
def test_a_failed_write_names_the_file(capsys, argv):
    code, out, err = run(capsys, *argv)
    assert code == 2
    assert err == "mrsynth: cannot write /dev/full: No space left on device\n"


@pytest.mark.parametrize("argv, message", [
    (["synth", EX2, "-o", "/no-such-folder/s.json"], "-o /no-such-folder/s.json: there is no "
                                                     "folder /no-such-folder"),
    (["export", EX2, "-o", "."], "-o .: is a folder, not a file"),
    (["show", EX2, "--png", "/no-such-folder/w.png"], "--png /no-such-folder/w.png: there is no"),
])
def test_an_output_that_cannot_be_written_is_refused_first(capsys, argv, message):
    code, out, err = run(capsys, *argv)
    assert code == 2 and out == "" and message in err and err.count("\n") == 1


@pytest.mark.parametrize("motion, code", [("interleaved", 10), ("one-at-a-time", 20)])
def test_slugsin_bits_export_to_structuredslugs_as_integers(capsys, tmp_path, motion, code):
    slugsin = tmp_path / "ex2.slugsin"
    back = tmp_path / "ex2.structuredslugs"
    assert run(capsys, "export", EX2, "--encoding", motion, "--format", "slugsin", "-o",
               str(slugsin))[0] == 0
    assert run(capsys, "export", str(slugsin), "--format", "structuredslugs", "-o",
               str(back))[0] == 0
    text = back.read_text()
    assert "@" not in text.split("[ENV_INIT]")[0] and "c_robot1: 0...7" in text \
        or "loc_robot1: 0...7" in text
    assert run(capsys, "synth", EX2, "--solver", "explicit", "--encoding", motion)[0] == code
    for spec in (slugsin, back):
        assert run(capsys, "synth", str(spec), "--solver", "explicit")[0] == code


def test_a_name_with_at_outside_slugs_bit_groups_is_a_clear_error(capsys, tmp_path):
    from mrsynth.errors import UnsupportedError
    from mrsynth.game.game import Game, Variable
    from mrsynth.interop.structuredslugs_writer import write_structuredslugs

    with pytest.raises(UnsupportedError, match="'x@3' cannot be written in structuredslugs"):
        write_structuredslugs(Game((Variable("x@3", "env"),), ()))


def test_synth_on_an_exported_one_at_a_time_game_claims_no_motion(capsys, tmp_path):
    spec = tmp_path / "ex2.structuredslugs"
    assert run(capsys, "export", EX2, "--encoding", "one-at-a-time", "-o", str(spec))[0] == 0
    code, out, _ = run(capsys, "synth", str(spec), "--solver", "explicit")
    assert code == 20
    line = next(t for t in out.splitlines() if t.startswith("spec:"))
    assert line == f"spec: {spec} (a game: motion -, binary integers)"
    assert "interleaved" not in out


def test_the_hash_warning_does_not_call_another_task_a_version(capsys, caplog, tmp_path):
    import logging

    strategy = tmp_path / "s.json"
    spec = tmp_path / "task.yaml"
    spec.write_text(Path(EX2).read_text())
    assert run(capsys, "synth", str(spec), "--solver", "explicit", "-o", str(strategy))[0] == 10
    spec.write_text(Path(EX2).read_text().replace("robot2.in(r4)", "robot2.in(r5)"))
    with caplog.at_level(logging.WARNING, logger="mrsynth.spec.provenance"):
        run(capsys, "verify", str(spec), str(strategy))
    assert "made from a file with different contents" in caplog.text
    assert "version" not in caplog.text
