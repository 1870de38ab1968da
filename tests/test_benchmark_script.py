"""Smoke run of experiments/benchmark_backends.py on its smallest instances."""

from __future__ import annotations

import importlib.util
from pathlib import Path

SCRIPT = Path(__file__).resolve().parent.parent / "experiments" / "benchmark_backends.py"


def test_benchmark_smallest(tmp_path):
    spec = importlib.util.spec_from_file_location("benchmark_backends", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    assert module.main(["--quick", "--repeats", "1", "--timeout", "60", "--solvers", "explicit",
                        "pysat", "--match", "example2", "--out", str(tmp_path),
                        "--workers", "0", "--no-progress"]) == 0
    table = (tmp_path / "benchmark_backends_quick.md").read_text()
    assert "| example2 one-at-a-time |" in table and "unrealizable" in table
    assert "| example2 interleaved |" in table and "| realizable |" in table
    assert (tmp_path / "benchmark_backends_quick.csv").read_text().startswith("instance,")
