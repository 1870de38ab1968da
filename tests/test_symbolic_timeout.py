"""The symbolic controllers' construction is bounded by the solve's deadline."""

from __future__ import annotations

import pytest

from mrsynth.errors import SynthesisTimeout
from mrsynth.solvers.fixpoint import winning_region
from mrsynth.solvers.progress import Monitor
from mrsynth.solvers.registry import get_backend
from mrsynth.solvers.symbolic_extract import extract_symbolic_strategy
from mrsynth.spec.loading import LoadOptions, load_bitgame


def _patrol(tmp_path):
    path = tmp_path / "patrol.yaml"
    path.write_text("name: patrol\nworkspace:\n  grid: {rows: 3, cols: 3}\nrobots:\n"
                    "  - {name: r0, start: r1}\n  - {name: r1, start: r3}\n"
                    "sys_liveness:\n  - r0.in(r9)\n  - r0.in(r1)\n")
    return load_bitgame(path, LoadOptions(fairness="per-region"))


def test_symbolic_extraction_stops_at_the_deadline(tmp_path):
    """The symbolic strategy's construction asks the monitor between its BDD operations: a
    deadline passed during it ends it with SynthesisTimeout naming the stage."""
    backend = get_backend("bdd")(_patrol(tmp_path))
    fp = winning_region(backend)
    ticks = iter(range(10_000))
    monitor = Monitor(timeout=3, clock=lambda: float(next(ticks)))   # out of time at check 3
    with pytest.raises(SynthesisTimeout, match="symbolic strategy"):
        extract_symbolic_strategy(backend, fp, monitor=monitor)
    assert extract_symbolic_strategy(backend, fp).relations        # no monitor: no limit


def test_the_least_replies_ask_the_deadline_per_variable(tmp_path):
    """The least-reply step (one relational product per output bit, the longest single step on
    3 robots on 4x4) asks before each bit: a deadline passed inside it stops it there."""
    backend = get_backend("bdd")(_patrol(tmp_path))
    fp = winning_region(backend)
    asked = []

    class Counting(Monitor):
        def check(self, stage, **info):
            asked.append(info.get("step"))
            super().check(stage, **info)

    extract_symbolic_strategy(backend, fp, monitor=Counting())
    outputs = len(backend.bitgame.output_bits)
    assert asked.count("least replies") == outputs * len(backend.game.sys_goals)
    ticks = iter(range(10_000))
    stop_at = len(asked) - 2                        # inside the last goal's least replies
    monitor = Monitor(timeout=stop_at, clock=lambda: float(next(ticks)))
    with pytest.raises(SynthesisTimeout, match="least replies"):
        extract_symbolic_strategy(backend, fp, monitor=monitor)
