"""Verification is bounded by the deadline of the solve: the explicit and the symbolic checkers ask
the monitor between nodes (or images) and stop with SynthesisTimeout; on the command line exit 124
and one line."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import hand_solved
import pytest

from mrsynth import api
from mrsynth.comparison.specs import Spec
from mrsynth.errors import SynthesisTimeout
from mrsynth.game.bits import bit_blast
from mrsynth.solvers.progress import Monitor
from mrsynth.spec.loading import LoadOptions
from mrsynth.verifier import verify
from mrsynth.verifier.symbolic import verify_symbolic

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def patrol():
    """A 2-robot patrol on 2x3 and its unminimised explicit strategy (72 nodes)."""
    game = Spec.parse("patrol:2:2x3").bitgame("interleaved", "binary",
                                               LoadOptions(fairness="per-robot"))
    result = api.synthesize(game, "bdd", minimize=False, check=False, controller="explicit")
    return game, result.controller


def _ticking(timeout: float) -> tuple[Monitor, list]:
    """A monitor whose clock moves one second per reading."""
    ticks = iter(range(10**9))
    seen: list = []
    return Monitor(timeout=timeout, clock=lambda: float(next(ticks)),
                   on_progress=seen.append), seen


def test_explicit_verifier_asks_the_monitor_between_nodes(patrol):
    game, strategy = patrol
    monitor, seen = _ticking(10**6)
    assert verify(game, strategy, monitor=monitor).ok
    steps = [p.info.get("step") for p in seen]
    assert {p.stage for p in seen} == {"verify"}
    for step in ("reading the strategy", "initial states", "safety of the edges", "moves",
                 "liveness"):
        assert step in steps
    # the goals of the liveness check each ask
    assert steps.count("liveness") >= len(game.game.sys_goals)
    budget = len(seen) // 2
    monitor, _ = _ticking(budget)
    with pytest.raises(SynthesisTimeout) as err:
        verify(game, strategy, monitor=monitor)
    assert err.value.progress.stage == "verify"
    assert "in verification: " in str(err.value)


def test_counterstrategy_check_is_bounded_too():
    game = bit_blast(hand_solved.chase_without_assumption())
    result = api.synthesize(game, "bdd", check=False, controller="explicit")
    assert not result.realizable and result.controller.kind == "counterstrategy"
    monitor, seen = _ticking(10**6)
    assert verify(game, result.controller, monitor=monitor).ok
    steps = [p.info.get("step") for p in seen]
    assert "moves" in steps and "liveness" in steps
    monitor, _ = _ticking(len(seen) // 2)
    with pytest.raises(SynthesisTimeout):
        verify(game, result.controller, monitor=monitor)


def test_symbolic_verifier_asks_the_monitor_at_each_iteration(patrol):
    game, _ = patrol
    result = api.synthesize(game, "bdd", check=False, controller="symbolic")
    monitor, seen = _ticking(10**6)
    assert verify_symbolic(game, result.controller, monitor=monitor).ok
    steps = [p.info.get("step") for p in seen]
    assert "reachable states" in steps and "liveness" in steps
    monitor, _ = _ticking(len(seen) // 2)
    with pytest.raises(SynthesisTimeout) as err:
        verify_symbolic(game, result.controller, monitor=monitor)
    assert err.value.progress.stage == "verify"


def test_synthesize_hands_its_deadline_to_the_check(patrol):
    game, _ = patrol
    seen: list = []
    result = api.synthesize(game, "bdd", minimize=False, controller="explicit",
                            on_progress=seen.append)
    assert result.verified
    steps = [p.info.get("step") for p in seen if p.stage == "verify"]
    assert "moves" in steps and "liveness" in steps


def test_api_verify_timeout(patrol):
    game, strategy = patrol
    assert api.verify(game, strategy, timeout=600).ok
    with pytest.raises(SynthesisTimeout):
        api.verify(game, strategy, timeout=1e-9)


def _cut_on_the_command_line(tmp_path, spec: Path, limit: str) -> None:
    out = tmp_path / "controller.json"
    made = subprocess.run([sys.executable, "-m", "mrsynth.cli", "synth", str(spec), "--solver",
                           "bdd", "--no-minimize", "--no-verify", "--controller", "explicit",
                           "-o", str(out)], capture_output=True, text=True)
    assert made.returncode == 10, made.stderr
    proc = subprocess.run([sys.executable, "-m", "mrsynth.cli", "verify", str(spec), str(out),
                           "--timeout", limit], capture_output=True, text=True)
    assert proc.returncode == 124, (proc.returncode, proc.stdout, proc.stderr)
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    assert lines[0].startswith("mrsynth: timeout: out of time after ")
    assert f"(limit {limit} s) in verification" in lines[0]
    assert proc.stdout == ""
    whole = subprocess.run([sys.executable, "-m", "mrsynth.cli", "verify", str(spec), str(out)],
                           capture_output=True, text=True)
    assert whole.returncode == 0 and whole.stdout.startswith("VERIFIED"), whole.stdout


def test_cli_verify_cut_by_timeout_exits_124_with_one_line(tmp_path):
    # a limit no check can meet (the corridor's 34 nodes verify in under 0.02 s on a fast
    # machine): the cut must not depend on the machine's speed
    _cut_on_the_command_line(tmp_path, ROOT / "examples" / "corridor.yaml", "1e-06")


@pytest.mark.slow
def test_cli_verify_of_a_big_controller_cut_by_timeout(tmp_path):
    """Example 1 unminimised: 2,779 nodes, about 4 s to check, cut at 0.5 s."""
    _cut_on_the_command_line(tmp_path, ROOT / "examples" / "example1.yaml", "0.5")


def test_symbolic_counterstrategy_check_is_bounded_too():
    from mrsynth.verifier.symbolic_counterstrategy import verify_symbolic_counterstrategy

    game = api.load(str(ROOT / "examples" / "example2.yaml"), motion="one-at-a-time")
    counter = api.synthesize(game, "bdd", controller="symbolic", check=False).controller
    monitor, seen = _ticking(10**6)
    assert verify_symbolic_counterstrategy(game, counter, monitor=monitor).ok
    steps = [p.info.get("step") for p in seen]
    assert "reachable states" in steps and "liveness" in steps
    monitor, _ = _ticking(len(seen) // 2)
    with pytest.raises(SynthesisTimeout):
        verify_symbolic_counterstrategy(game, counter, monitor=monitor)
