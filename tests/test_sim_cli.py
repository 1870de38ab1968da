"""``mrsynth simulate`` and the pictures it draws."""

from __future__ import annotations

from pathlib import Path

import pytest
from PIL import Image

from mrsynth.cli import main
from mrsynth.sim.trace import read_trace

EXAMPLES = Path(__file__).parent.parent / "examples"
EX2 = str(EXAMPLES / "example2.yaml")


def shares_a_region(trace) -> bool:
    return any(len({s.robots[r].sensed for r in trace.robots}) < len(trace.robots)
               for s in trace.steps)


def test_simulate_writes_trace_png_and_gif(tmp_path, capsys):
    out = {k: tmp_path / f"ex2.{k}" for k in ("json", "png", "gif")}
    events = tmp_path / "glass.yaml"   # glass on while robot 2 drives toward r4, off later
    events.write_text("- {time: 0.6, robot1.glass: true}\n- {time: 3.0, robot1.glass: false}\n")
    status = main(["simulate", EX2, "--encoding", "interleaved", "--environment", str(events),
                   "--seed", "1", "--steps", "40", "--trace", str(out["json"]),
                   "--png", str(out["png"]), "--gif", str(out["gif"]), "--frames", "6",
                   "--panels", "2"])
    assert status == 0
    text = capsys.readouterr().out
    assert "REALIZABLE" in text and "40 steps" in text
    assert "steps with two or more robots moving" in text
    trace = read_trace(out["json"])
    assert any(len(s.moving()) == 2 for s in trace.steps)
    assert not shares_a_region(trace)
    with Image.open(out["png"]) as png:
        assert png.format == "PNG" and png.size[0] > 500
    with Image.open(out["gif"]) as gif:
        assert gif.format == "GIF" and gif.n_frames == 6


@pytest.mark.slow
@pytest.mark.parametrize("seed,reply,together", [("1", "canonical", 10), ("3", None, 0)])
def test_the_done_when_command(tmp_path, capsys, monkeypatch, seed, reply, together):
    """With canonical replies robot 2 shuttles between r4 and r5 and moves with robot 1 all run
    long; with progress replies (the default) it rests in r4 from about 3.7 s, so the robots move
    together only if the glass toggles before (seed 3: at 0.5 s; seed 1: at 11.5 s)."""
    monkeypatch.chdir(tmp_path)
    status = main(["simulate", EX2, "--encoding", "interleaved", "--environment", "random",
                   "--seed", seed, "--steps", "300", "--png", "ex2.png", "--gif", "ex2.gif",
                   "--trace", "ex2.json"] + (["--reply", reply] if reply else []))
    assert status == 0
    trace = read_trace(tmp_path / "ex2.json")
    assert len(trace.steps) == 301
    assert sum(len(s.moving()) == 2 for s in trace.steps) > together
    assert not shares_a_region(trace)
    with Image.open(tmp_path / "ex2.gif") as gif:
        assert gif.n_frames == 60


def test_an_unrealizable_spec_defaults_to_its_counterstrategy(capsys):
    assert main(["simulate", EX2, "--encoding", "one-at-a-time", "--steps", "30"]) == 0
    text = capsys.readouterr().out
    assert "UNREALIZABLE" in text
    assert "acting out the environment's counterstrategy" in text
    assert "toggles robot1_glass" in text and "robot2 never reaches r4" in text


def test_a_counterstrategy_cannot_meet_another_environment(capsys):
    assert main(["simulate", EX2, "--encoding", "one-at-a-time", "--environment", "random"]) == 2
    assert "unrealizable" in capsys.readouterr().err


def test_a_strategy_has_no_counterstrategy(capsys):
    assert main(["simulate", EX2, "--environment", "counterstrategy", "--steps", "3"]) == 2
    assert "realizable" in capsys.readouterr().err


def test_scripted_events_and_a_strategy_file(tmp_path, capsys):
    strategy = tmp_path / "ex2.json"
    assert main(["synth", EX2, "--solver", "explicit", "-o", str(strategy)]) == 10
    events = tmp_path / "events.yaml"
    events.write_text("- {time: 1.0, robot1.glass: true}\n- {time: 6.0, robot1.glass: false}\n")
    trace_path = tmp_path / "run.json"
    capsys.readouterr()
    assert main(["simulate", EX2, "--strategy", str(strategy), "--environment", str(events),
                 "--steps", "30", "--trace", str(trace_path)]) == 0
    assert "scripted: events.yaml" in capsys.readouterr().out
    trace = read_trace(trace_path)
    on = [s for s in trace.steps if s.sensors["robot1_glass"]]
    assert on and min(s.time for s in on) == pytest.approx(1.0, abs=0.03)
    # robot 1 heads for r2 with glass, and is back in r1 some time after it stops
    assert any(s.robots["robot1"].sensed == "r2" for s in on)
    assert trace.steps[-1].robots["robot1"].activated == "r1"


def test_a_bad_event_file_is_reported_with_its_name(tmp_path, capsys):
    events = tmp_path / "bad.yaml"
    events.write_text("- {time: 1.0, robot9.glass: true}\n")
    assert main(["simulate", EX2, "--environment", str(events), "--steps", "3"]) == 2
    err = capsys.readouterr().err
    assert "bad.yaml" in err and "robot9.glass" in err


def test_a_missing_strategy_file(tmp_path, capsys):
    assert main(["simulate", EX2, "--strategy", str(tmp_path / "nope.json")]) == 2
    assert "nope.json" in capsys.readouterr().err
