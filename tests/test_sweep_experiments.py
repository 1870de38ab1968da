"""Each experiment script as a sweep on Dask: one local cluster of two workers for the module."""

from __future__ import annotations

import csv
from pathlib import Path

import pytest

from test_experiments import _script

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def scheduler():
    from distributed import Client

    from mrsynth.comparison.cluster import local_cluster

    with local_cluster(2) as cluster, Client(cluster) as client:
        client.wait_for_workers(2, timeout=60)
        yield client.scheduler.address


def _csv(path: Path) -> list[dict[str, str]]:
    with path.open() as fh:
        return list(csv.DictReader(fh))


def test_realizability_table_on_the_cluster(scheduler, tmp_path):
    mod = _script("realizability_table")
    assert mod.main(["--examples", "example2", "--solvers", "explicit", "pysat", "--encodings",
                     "one-at-a-time", "--region-encodings", "binary", "--out", str(tmp_path),
                     "--no-progress", "--scheduler", scheduler]) == 0
    rows = _csv(tmp_path / "realizability.csv")
    assert [r["backend"] for r in rows] == ["explicit", "pysat"]
    assert all(r["status"] == "unrealizable" and r["verified"] == "True" for r in rows)
    assert "runs spread over the Dask cluster at tcp://127.0.0.1:" in \
        (tmp_path / "realizability.md").read_text()


def test_scaling_with_two_workers_then_resumed(tmp_path):
    """``--workers 2`` starts its own local cluster; ``--resume`` afterwards runs nothing."""
    mod = _script("scaling")
    args = ["--max-robots", "2", "--max-grid", "2x2", "--solvers", "explicit",
            "--region-encodings", "binary", "--timeout", "60", "--out", str(tmp_path),
            "--no-progress"]
    assert mod.main(args + ["--workers", "2"]) == 0
    first = _csv(tmp_path / "scaling.csv")
    assert len(first) == 2 and {r["attempts"] for r in first} == {"1"}
    assert "runs 2 at a time on a local Dask cluster" in (tmp_path / "scaling.md").read_text()
    assert mod.main(args + ["--workers", "0", "--resume"]) == 0
    again = _csv(tmp_path / "scaling.csv")
    assert [r["finished"] for r in again] == [r["finished"] for r in first]
    assert "| 2 | 2x2 | no | binary | explicit |" in (tmp_path / "scaling.md").read_text()


def test_scaling_accepts_big_sizes_and_any_registered_solver():
    mod = _script("scaling")
    args = mod.build_parser().parse_args(["--max-robots", "5", "--max-grid", "8x8",
                                          "--fairness", "per-region", "--solvers",
                                          *mod.SOLVERS])
    grids = {i.grid for i in mod.instances(2, args.max_robots, *args.max_grid, [False])}
    assert {"7x8", "8x8"} <= grids
    assert max(i.robots for i in mod.instances(2, 5, 8, 8, [False])) == 5


def test_peers_on_the_cluster_with_a_patrol_size_of_its_own(scheduler, tmp_path):
    mod = _script("peers")
    assert mod.main(["--instances", "example2", "patrol-2r-2x2", "--solvers", "explicit",
                     "pysat", "--encodings", "one-at-a-time", "--region-encodings", "binary",
                     "--out", str(tmp_path), "--no-progress", "--scheduler", scheduler]) == 0
    rows = _csv(tmp_path / "peers.csv")
    assert len(rows) == 4 and all(r["realizable"] in ("True", "False") for r in rows)
    assert mod.build_parser().parse_args(["--instances", "patrol-5r-8x8"]).instances == \
        ["patrol-5r-8x8"]
    with pytest.raises(SystemExit):
        mod.build_parser().parse_args(["--instances", "patrol-many"])


def test_benchmark_on_the_cluster(scheduler, tmp_path):
    mod = _script("benchmark_backends")
    assert mod.main(["--quick", "--repeats", "2", "--timeout", "60", "--solvers", "explicit",
                     "--match", "example2", "--out", str(tmp_path), "--no-progress",
                     "--scheduler", scheduler]) == 0
    runs = _csv(tmp_path / "benchmark_backends_quick_runs.csv")
    assert len(runs) == 4  # two instances, two repeats
    table = (tmp_path / "benchmark_backends_quick.md").read_text()
    assert "| example2 one-at-a-time |" in table and "| example2 interleaved |" in table
