"""Sweeps on Dask distributed: one local cluster of two worker processes for the whole module."""

from __future__ import annotations

import csv
import json
import os
import signal
import threading
import time
from pathlib import Path

import pytest

from mrsynth.cli import main
from mrsynth.comparison import Limits, Spec, plan
from mrsynth.comparison.cluster import connect, describe, local_cluster
from mrsynth.comparison.results_file import ResultsFile
from mrsynth.comparison.rows import Row
from mrsynth.comparison.specs import Run
from mrsynth.comparison.sweep import Job, give_up_after, run_sweep
from mrsynth.errors import MrsynthError

ROOT = Path(__file__).resolve().parent.parent
EXAMPLE2 = "examples/example2.yaml"
#: a game no back end solves in a few seconds: runs on it end at their time limit
SLOW = Spec.parse("patrol:3:4x4")


@pytest.fixture(scope="module")
def cluster():
    from distributed import Client

    with local_cluster(2) as c, Client(c) as client:
        yield c, client


@pytest.fixture
def client(cluster):
    c, client = cluster
    client.wait_for_workers(2, timeout=60)
    return client


@pytest.fixture(autouse=True)
def _in_root(monkeypatch):
    monkeypatch.chdir(ROOT)


def _file(path) -> list[dict[str, str]]:
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def _fast_jobs() -> list[Job]:
    runs = plan([Spec.parse(EXAMPLE2)], motions=["one-at-a-time", "interleaved"],
                region_encodings=["binary", "onehot"], backends=["explicit"])
    return [Job(r) for r in runs]


FIELDS = ("spec", "encoding", "region_encoding", "backend", "status", "strategy_states",
          "strategy_kind", "state_bits", "input_bits", "output_bits", "verified")


def test_compare_through_the_cluster_gives_the_serial_rows(client, tmp_path, capsys):
    serial, dask = tmp_path / "serial.json", tmp_path / "dask.json"
    args = ["compare", EXAMPLE2, "--solvers", "explicit", "pysat", "--region-encodings",
            "binary", "--format", "json", "--no-progress"]
    assert main(args + ["-o", str(serial), "--workers", "0"]) == 0
    assert main(args + ["-o", str(dask), "--scheduler", client.scheduler.address,
                        "--results", str(tmp_path / "runs.csv")]) == 0
    assert "Dask scheduler tcp://127.0.0.1:" in capsys.readouterr().err

    def key(rows):
        return [tuple(r[f] for f in FIELDS) for r in rows]
    a, b = json.loads(serial.read_text()), json.loads(dask.read_text())
    assert len(a) == 4 and key(a) == key(b)
    assert {r["status"] for r in a} == {"realizable", "unrealizable"}
    assert all(r["verified"] is True for r in b)
    lines = _file(tmp_path / "runs.csv")
    assert [(r["encoding"], r["region_encoding"], r["backend"]) for r in lines] == \
        [(r["encoding"], r["region_encoding"], r["backend"]) for r in a]
    first = lines[0]
    assert len(first["spec_hash"]) == 64 and first["commit"] and "CPUs" in first["machine"]
    assert json.loads(first["options"])["limits"]["timeout"] == 60.0
    assert first["attempts"] == "1" and len({r["run"] for r in lines}) == 4


def test_a_run_over_its_time_limit_is_a_timeout_row(client, tmp_path):
    jobs = [Job(Run(SLOW, "interleaved", "binary", "pysat"))] + _fast_jobs()[:2]
    start = time.monotonic()
    rows = run_sweep(jobs, Limits(timeout=6), client=client, results=tmp_path / "r.csv",
                     progress=False)
    assert time.monotonic() - start < 60
    assert [r.status for r in rows] == ["timeout", "unrealizable", "unrealizable"]
    assert "no answer within 6 s" in rows[0].message
    assert len(client.scheduler_info()["workers"]) == 2


def test_an_interrupted_sweep_resumes_without_losing_or_repeating_a_row(client, tmp_path):
    jobs = _fast_jobs()
    results = tmp_path / "runs.csv"
    seen: list[Row] = []

    def stop_after_two(row: Row) -> None:
        seen.append(row)
        if len(seen) == 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_sweep(jobs, Limits(timeout=60), client=client, results=results, progress=False,
                  on_row=stop_after_two)
    kept = _file(results)
    assert len(kept) == 2
    again: list[Row] = []
    rows = run_sweep(jobs, Limits(timeout=60), client=client, results=results, resume=True,
                     progress=False, on_row=again.append)
    assert len(again) == len(jobs) - 2
    done_before = {(r["encoding"], r["region_encoding"]) for r in kept}
    assert not done_before & {(r.encoding, r.region_encoding) for r in again}
    lines = _file(results)
    assert len(lines) == len(jobs) == len({r["run"] for r in lines})
    assert [(r.encoding, r.region_encoding) for r in rows] == \
        [(j.run.motion, j.run.region_encoding) for j in jobs]
    with pytest.raises(MrsynthError, match="other limits"):
        run_sweep(jobs, Limits(timeout=30), results=results, resume=True, progress=False)


def test_resume_drops_a_line_cut_short_and_serial_runs_the_rest(tmp_path):
    jobs = _fast_jobs()[:2]
    results = tmp_path / "runs.csv"
    run_sweep(jobs, Limits(timeout=60, verify=False), results=results, progress=False)
    text = results.read_text()
    results.write_text(text[:-20])  # the second line was being written
    again: list[Row] = []
    run_sweep(jobs, Limits(timeout=60, verify=False), results=results, resume=True,
              progress=False, on_row=again.append)
    assert [r.region_encoding for r in again] == ["onehot"]
    assert len(_file(results)) == 2


def test_a_chain_skips_after_a_timeout(tmp_path):
    small, large = Run(SLOW, "interleaved", "binary", "pysat"), \
        Run(Spec.parse("patrol:3:5x5"), "interleaved", "binary", "pysat")
    jobs = [Job(small), Job(large, after=0, skip_if=give_up_after(("timeout",), "4x4"))]
    rows = run_sweep(jobs, Limits(timeout=1), progress=False)
    assert [r.status for r in rows] == ["timeout", "skipped"]
    assert rows[1].message == "timeout on 4x4"


def _kill_worker_running(client, key_part: str, *, attempt: int, deadline: float) -> None:
    """SIGKILL the worker process running the task whose key contains ``key_part`` and ends
    with ``-<attempt>``."""
    while time.monotonic() < deadline:
        for worker, keys in client.processing().items():
            if any(key_part in str(k) and str(k).endswith(f"-{attempt}") for k in keys):
                pids = client.run(os.getpid, workers=[worker])
                os.kill(pids[worker], signal.SIGKILL)
                return
        time.sleep(0.05)
    raise AssertionError(f"no worker ran {key_part} (attempt {attempt})")


def _sweep_in_thread(client, jobs, limits, results):
    out: dict = {}

    def body():
        try:
            out["rows"] = run_sweep(jobs, limits, client=client, results=results,
                                    progress=False)
        except BaseException as err:  # noqa: BLE001 - reported by the test
            out["error"] = err
    thread = threading.Thread(target=body, daemon=True)
    thread.start()
    return thread, out


def test_a_worker_killed_mid_run_costs_that_run_one_retry(client, tmp_path):
    jobs = [Job(Run(SLOW, "interleaved", "binary", "pysat"))] + _fast_jobs()[:2]
    results = tmp_path / "runs.csv"
    thread, out = _sweep_in_thread(client, jobs, Limits(timeout=8), results)
    time.sleep(1.0)  # the slow run is under way
    _kill_worker_running(client, "patrol-3r-4x4", attempt=1, deadline=time.monotonic() + 30)
    thread.join(120)
    assert "error" not in out and not thread.is_alive()
    rows = out["rows"]
    assert rows[0].status == "timeout"  # the second attempt ran to its time limit
    assert all(r.status == "unrealizable" or r.status == "realizable" for r in rows[1:])
    attempts = {r["encoding"] + r["spec"]: r["attempts"] for r in _file(results)}
    assert attempts["interleavedpatrol-3r-4x4"] == "2"


@pytest.mark.slow
def test_a_run_whose_worker_dies_twice_is_a_failed_row(client, tmp_path):
    jobs = [Job(Run(SLOW, "interleaved", "binary", "pysat"))] + _fast_jobs()[:2]
    results = tmp_path / "runs.csv"
    thread, out = _sweep_in_thread(client, jobs, Limits(timeout=20), results)
    deadline = time.monotonic() + 60
    while not (results.exists() and len(_file(results)) == 2) and time.monotonic() < deadline:
        time.sleep(0.1)  # the fast runs are done: only the slow one is left to kill
    for attempt in (1, 2):
        time.sleep(0.5)
        _kill_worker_running(client, "patrol-3r-4x4", attempt=attempt,
                             deadline=time.monotonic() + 60)
    thread.join(120)
    assert "error" not in out and not thread.is_alive()
    rows = out["rows"]
    assert rows[0].status == "error" and "failed 2 times" in rows[0].message
    assert "KilledWorker" in rows[0].message
    assert [r.status for r in rows[1:]] == ["unrealizable", "unrealizable"]


@pytest.mark.slow
def test_compare_with_two_workers_from_the_command_line(tmp_path, capsys):
    """``mrsynth compare examples/*.yaml --workers 2`` (two small examples, one solver)."""
    code = main(["compare", EXAMPLE2, "examples/corridor.yaml", "--solvers", "explicit",
                 "--encodings", "one-at-a-time", "--region-encodings", "binary",
                 "--workers", "2", "--no-progress", "--format", "csv"])
    captured = capsys.readouterr()
    assert code == 0
    assert "local cluster of 2 worker processes, scheduler tcp://127.0.0.1:" in captured.err
    assert "dashboard" in captured.err
    assert captured.out.count("\n") == 3


def test_bad_sweep_options_are_errors(capsys):
    assert main(["compare", EXAMPLE2, "--resume", "--workers", "0"]) == 2
    assert "--resume needs --results" in capsys.readouterr().err
    assert main(["compare", EXAMPLE2, "--workers", "-1"]) == 2
    assert "--workers" in capsys.readouterr().err
    with connect(workers=0) as nothing:
        assert nothing is None and "one at a time" in describe(nothing)


def test_an_interrupted_compare_says_where_the_rows_are(tmp_path, monkeypatch, capsys):
    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt
    monkeypatch.setattr("mrsynth.cli.compare.run_sweep", interrupted)
    results = tmp_path / "runs.csv"
    assert main(["compare", EXAMPLE2, "--workers", "0", "--results", str(results)]) == 130
    assert f"in {results} (--resume goes on from there)" in capsys.readouterr().err


def test_resume_refuses_a_file_that_is_not_a_sweeps(tmp_path):
    old = tmp_path / "old.csv"
    old.write_text("spec,encoding,region_encoding,backend,status\nx,-,binary,pysat,timeout\n")
    with pytest.raises(MrsynthError, match="not a sweep's results file"):
        run_sweep(_fast_jobs()[:1], Limits(timeout=60), results=old, resume=True,
                  progress=False)
    assert ResultsFile(old).path.read_text().startswith("spec,encoding")  # left as it was


def test_the_spec_hash_follows_the_content(tmp_path):
    a, b = tmp_path / "a.yaml", tmp_path / "b.yaml"
    text = (ROOT / EXAMPLE2).read_text()
    a.write_text(text)
    b.write_text(text + "\n# a comment\n")
    assert Spec.from_path(a).content_hash() == Spec.parse(EXAMPLE2).content_hash()
    assert Spec.from_path(b).content_hash() != Spec.from_path(a).content_hash()
    assert Spec.parse("patrol:2:2x2").content_hash() != Spec.parse("patrol:2:2x3").content_hash()


def test_the_local_cluster_listens_on_localhost_only_and_shows_its_dashboard(client):
    """Every listening socket of the embedded cluster (scheduler, dashboards, workers, nannies)
    is bound to 127.0.0.1, and the one-line description gives the dashboard's address."""
    import psutil

    me = psutil.Process()
    processes = [me] + me.children(recursive=True)
    listening = [c.laddr for p in processes for c in p.net_connections(kind="inet")
                 if c.status == psutil.CONN_LISTEN]
    assert len(listening) >= 4  # scheduler, its dashboard, and per worker a nanny and a worker
    assert {addr.ip for addr in listening} == {"127.0.0.1"}
    assert "dashboard http://127.0.0.1:" in describe(client)
