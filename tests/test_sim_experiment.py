"""Smoke runs of the simulator's experiment and of the Example 1 replay of docs/."""

from __future__ import annotations

import csv
import importlib.util
import sys
from pathlib import Path

import pytest

from mrsynth.cli import main as mrsynth

ROOT = Path(__file__).resolve().parent.parent


def _experiment():
    path = ROOT / "experiments" / "interleaving_speedup.py"
    spec = importlib.util.spec_from_file_location("experiment_interleaving_speedup", path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up while it is executed
    spec.loader.exec_module(module)
    return module


def test_interleaving_speedup_smallest(tmp_path, capsys):
    mod = _experiment()
    assert mod.main(["--tasks", "patrol-2r-2x3", "--seeds", "2", "--visits", "1",
                     "--replies", "progress", "canonical", "time-any",
                     "--one-at-a-time-replies", "canonical", "time-any",
                     "--out", str(tmp_path)]) == 0
    with (tmp_path / "interleaving_speedup.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert {(r["motion"], r["reply"], r["seed"]) for r in rows} == {
        (m, rule, s) for m, rule in (("interleaved", "progress"), ("interleaved", "canonical"),
                                     ("interleaved", "time-any"), ("one-at-a-time", "canonical"),
                                     ("one-at-a-time", "time-any")) for s in ("0", "1")}
    assert all(r["stopped_by"] == "goals" and float(r["seconds_to_visits"]) > 0 for r in rows)
    text = (tmp_path / "interleaving_speedup.md").read_text()
    assert "| patrol, 2 robots on 2x3, alarms | interleaved | progress | 2/2 |" in text
    assert "ratio of" in text and "## Targets, as measured" in text
    assert "Interleaved time-any against interleaved progress" in text
    assert (tmp_path / "interleaving_speedup.png").stat().st_size > 10_000
    assert "a ratio of" in capsys.readouterr().out


@pytest.mark.slow
def test_example1_replays_like_fig3(tmp_path, capsys):
    trace_path = tmp_path / "ex1.json"
    assert mrsynth(["simulate", str(ROOT / "examples" / "example1.yaml"), "--environment",
                    str(ROOT / "docs" / "example1_fig3_events.yaml"), "--steps", "26",
                    "--trace", str(trace_path)]) == 0
    from mrsynth.sim.trace import read_trace

    trace = read_trace(trace_path)
    glass = [s for s in trace.steps if s.sensors["robot1_glass"]]
    assert glass and all(s.actions["robot1_carrying_glass"] for s in glass)
    # robot 1 takes the glass to r4 and the metal to r2; robot 2 reaches r1
    assert any(s.robots["robot1"].sensed == "r4" and s.sensors["robot1_glass"] for s in glass)
    metal = [s for s in trace.steps if s.sensors["robot1_metal"]]
    assert any(s.robots["robot1"].sensed == "r2" for s in metal)
    assert any(s.robots["robot2"].sensed == "r1" for s in trace.steps)
    assert any(len(s.moving()) == 2 for s in trace.steps)
