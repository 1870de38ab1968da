"""Carry out runs, each in a child process of its own, under a time and a memory limit.

A run's child (started with the ``spawn`` or ``forkserver`` context, so that it shares no state
with the parent; from a daemonic process such as a Dask worker, which :mod:`multiprocessing` does
not let have children, as a plain subprocess, :mod:`mrsynth.comparison.child`) dies with the
process that started it (Linux), sets ``RLIMIT_AS`` to the memory limit, builds the game, solves
it, sends the answer, then verifies the controller and sends that; optionally it runs bounded
synthesis last.
Each phase has its own time limit, enforced by the parent, which kills the child when a phase
overruns: a slow check costs the row its ``verified`` column, not its answer, and a blow-up in one
run never takes the comparison down.

Examples
--------
>>> from mrsynth.comparison.specs import Spec, Run
>>> row = run_one(Run(Spec.parse("examples/example2.yaml"), "one-at-a-time", "binary",
...                   "explicit"), Limits(timeout=60))          # doctest: +SKIP
>>> row.status, row.verified                                   # doctest: +SKIP
('unrealizable', True)
"""

from __future__ import annotations

import logging
import multiprocessing
import os
import pickle
import resource
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from multiprocessing.connection import Connection
from typing import Any, Callable, Sequence

from ..bounded import bounded_synthesize
from ..controller.minimize import minimize_result
from ..errors import GameTooLargeError, MrsynthError
from ..solvers import synthesize
from ..verifier import verify
from . import backends
from .lifetime import die_with_parent
from .rows import ERROR, OUT_OF_MEMORY, REALIZABLE, TIMEOUT, TOO_LARGE, UNREALIZABLE, Row
from .specs import Run

log = logging.getLogger(__name__)

CONTEXTS = ("spawn", "forkserver")


@dataclass(frozen=True, kw_only=True)
class Limits:
    """Limits and switches of a run.

    Attributes
    ----------
    timeout
        Seconds for building the game and solving it (and building the controller).
    verify_timeout
        Seconds for verifying the controller; ``None``: the same as ``timeout``.
    memory_mb
        Address-space limit of the child in MiB (``RLIMIT_AS``); 0 for none.
    verify
        Whether to verify every strategy and counterstrategy.
    strategy
        Whether to build the controller at all (``False``: realizability only, as the peers).
    bounded
        Whether to add bounded synthesis' smallest controller (needs :mod:`mrsynth.bounded`).
    bounded_max_states
        The largest controller bounded synthesis tries.
    context
        ``"spawn"`` (default) or ``"forkserver"``; a daemonic process (a Dask worker) starts
        its runs as plain subprocesses instead (:mod:`mrsynth.comparison.child`).
    """

    timeout: float = 60.0
    verify_timeout: float | None = None
    memory_mb: int = 4096
    verify: bool = True
    strategy: bool = True
    bounded: bool = False
    bounded_max_states: int | None = None
    context: str = "spawn"

    def __post_init__(self) -> None:
        if self.timeout <= 0 or (self.verify_timeout is not None and self.verify_timeout <= 0):
            raise MrsynthError("time limits must be positive")
        if self.memory_mb < 0:
            raise MrsynthError("the memory limit must be positive (or 0 for none)")
        if self.context not in CONTEXTS:
            raise MrsynthError(f"unknown process context {self.context!r} "
                               f"(choose from {', '.join(CONTEXTS)})")


# ---------------------------------------------------------------------------- the child


def _limit_memory(memory_mb: int) -> None:
    if memory_mb:

        limit = memory_mb * 1024 * 1024
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))


def solve(run: Run, bitgame, *, strategy: bool = True):
    """Solve ``bitgame`` with the run's solver; a :class:`~mrsynth.solvers.SynthesisResult`."""

    backend = backends.get(run.backend)
    if backend.is_peer:
        return backends.peer_function(backend)(bitgame, strategy=strategy)

    return synthesize(bitgame, backend.solver, strategy=strategy, counterstrategy=strategy,
                      options=dict(backend.options))


def _bounded(run: Run, bitgame, limits: Limits) -> dict[str, Any]:
    """The bounded-synthesis columns: the smallest controller's memory states and size.

    Uses :func:`mrsynth.bounded.bounded_synthesize` with the encoding of the run's back end
    (``pysat``, ``z3``, ``explicit``).  Peers and back-end variants with options of their own
    (``z3-qe``: the options concern the fixpoint only, so its bounded encoding would be plain z3's
    again) get no bounded column.
    """

    backend = backends.get(run.backend)
    if backend.is_peer or backend.options:
        return {"bounded_states": None}
    kwargs: dict[str, Any] = {"solver": backend.solver, "max_states": limits.bounded_max_states,
                              "timeout": 0.95 * limits.timeout}  # stop before the parent kills us
    result = bounded_synthesize(bitgame, **kwargs)

    minimize_result(bitgame, result)
    found = result.strategy
    if found is None:
        return {"bounded_states": TIMEOUT if result.stats.get("timed_out") else "none"}
    out = {"bounded_states": len(found), "bounded_memory": result.stats.get("memory_states")}
    if limits.verify:

        report = verify(bitgame, found)
        out["bounded_verified"] = report.ok
        out["problems"] = list(report.problems[:3])
    return out


def run_child(conn, run: Run, limits: Limits, parent: int) -> None:
    """Body of a run's process: messages ``game``, ``solved``, ``verified``, ``bounded``, ``done``."""
    try:
        die_with_parent(parent)
        _limit_memory(limits.memory_mb)
        bitgame = run.bitgame()
        conn.send({"phase": "game", "state_bits": len(bitgame.state_bits),
                   "input_bits": len(bitgame.input_bits),
                   "output_bits": len(bitgame.output_bits)})
        result = solve(run, bitgame, strategy=limits.strategy)
        controller = result.strategy if result.realizable else result.counterstrategy
        conn.send({"phase": "solved", "status": REALIZABLE if result.realizable else UNREALIZABLE,
                   "seconds": result.seconds, "stats": _plain(result.stats),
                   "strategy_states": len(controller) if controller is not None else None,
                   "strategy_kind": controller.kind if controller is not None else None})
        if limits.verify and controller is not None:

            start = time.perf_counter()
            report = verify(bitgame, controller)
            conn.send({"phase": "verified", "verified": report.ok,
                       "verify_seconds": time.perf_counter() - start,
                       "problems": list(report.problems[:3])})
        if limits.bounded and result.realizable:
            conn.send({"phase": "bounded", **_bounded(run, bitgame, limits)})
    except GameTooLargeError as err:
        conn.send({"phase": "failed", "status": TOO_LARGE, "message": str(err)})
    except MemoryError:
        conn.send({"phase": "failed", "status": OUT_OF_MEMORY,
                   "message": f"out of memory (limit {limits.memory_mb} MiB)"})
    except Exception as err:  # noqa: BLE001 - any failure of a run becomes its row
        conn.send({"phase": "failed", "status": ERROR,
                   "message": f"{type(err).__name__}: {err}"})
    finally:
        try:
            conn.send({"phase": "done"})
        except (OSError, ValueError):
            pass
        conn.close()


def _plain(stats: dict[str, Any]) -> dict[str, Any]:
    """Stats as JSON-friendly values (nested dicts kept, other objects as text)."""
    out: dict[str, Any] = {}
    for k, v in stats.items():
        if isinstance(v, dict):
            out[k] = _plain(v)
        elif isinstance(v, (bool, int, float, str)) or v is None:
            out[k] = v
        else:
            out[k] = str(v)
    return out


# ---------------------------------------------------------------------------- the parent


def _kill(process) -> None:
    if process.is_alive():
        process.kill()
    process.join(5)


class _Subprocess:
    """A run's process started by :mod:`subprocess`, with the methods of ``Process`` used here."""

    def __init__(self, popen: subprocess.Popen) -> None:
        self._popen = popen

    def is_alive(self) -> bool:
        return self._popen.poll() is None

    def kill(self) -> None:
        self._popen.kill()

    def join(self, timeout: float | None = None) -> None:
        try:
            self._popen.wait(timeout)
        except subprocess.TimeoutExpired:
            pass

    @property
    def exitcode(self) -> int | None:
        return self._popen.poll()


def _start_subprocess(run: Run, limits: Limits):
    """Start :mod:`mrsynth.comparison.child` on ``run``; the process and the receiving end."""

    read, write = os.pipe()
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([p for p in sys.path if p]
                                        + [env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    popen = subprocess.Popen([sys.executable, "-m", "mrsynth.comparison.child", str(write),
                              str(os.getpid())], stdin=subprocess.PIPE, pass_fds=(write,),
                             env=env)
    os.close(write)
    try:
        popen.stdin.write(pickle.dumps((run, limits)))
        popen.stdin.close()
    except OSError:  # the child is gone already: its row says it died
        pass
    return _Subprocess(popen), Connection(read, writable=False)


def _start(run: Run, limits: Limits):
    """Start the run's process; the process and the receiving end of its messages."""
    if multiprocessing.current_process().daemon:
        return _start_subprocess(run, limits)
    ctx = multiprocessing.get_context(limits.context)
    receiver, sender = ctx.Pipe(duplex=False)
    process = ctx.Process(target=run_child, args=(sender, run, limits, os.getpid()), daemon=True,
                          name=f"mrsynth-compare-{run.backend}")
    process.start()
    sender.close()
    return process, receiver


def run_one(run: Run, limits: Limits = Limits()) -> Row:
    """Carry out ``run`` in a child process and return its row (never raises for the run)."""
    row = Row(run.spec.label, run.encoding_label, run.region_encoding, run.backend)
    process, receiver = _start(run, limits)
    phase = "solving"
    deadline = time.monotonic() + limits.timeout
    verify_timeout = limits.verify_timeout or limits.timeout
    try:
        while True:
            if not receiver.poll(max(0.0, deadline - time.monotonic())):
                if time.monotonic() < deadline:
                    continue
                _timed_out(row, phase, limits)
                break
            try:
                msg = receiver.recv()
            except EOFError:
                _died(row, phase, process, limits)
                break
            kind = msg.pop("phase")
            if kind == "done":
                break
            if kind == "game":
                _update(row, msg)
            elif kind == "solved":
                _update(row, msg)
                chosen = (row.stats or {}).get("auto")
                if chosen:
                    row.message = f"auto chose {chosen['solver']}"
                checking = limits.verify and row.strategy_states is not None
                phase = "verifying" if checking else "bounded"
                deadline = time.monotonic() + (verify_timeout if checking else limits.timeout)
            elif kind == "verified":
                problems = msg.pop("problems")
                _update(row, msg)
                if not row.verified:
                    row.message = "verification failed: " + "; ".join(problems)
                phase, deadline = "bounded", time.monotonic() + limits.timeout
            elif kind == "bounded":
                ok, problems = msg.pop("bounded_verified", None), msg.pop("problems", [])
                _update(row, msg)
                if ok is False:
                    row.verified = False
                    row.message = ("bounded synthesis' controller failed verification: "
                                   + "; ".join(problems))
            elif kind == "failed":
                if phase == "solving":
                    _update(row, msg)
                else:
                    row.message = f"after solving, {phase}: {msg['message']}"
                    if phase == "verifying":
                        row.verified = msg["status"]
                    else:
                        row.bounded_states = msg["status"]
                break
    finally:
        receiver.close()
        _kill(process)
    log.info("%s %s %s %s: %s", *run.game_key, run.backend, row.status)
    return row


def _update(row: Row, values: dict[str, Any]) -> None:
    for k, v in values.items():
        setattr(row, k, v)


def _timed_out(row: Row, phase: str, limits: Limits) -> None:
    if phase == "solving":
        row.status = TIMEOUT
        row.message = f"no answer within {limits.timeout:g} s"
    elif phase == "verifying":
        row.verified = TIMEOUT
        row.message = f"verification took over {limits.verify_timeout or limits.timeout:g} s"
    else:
        row.bounded_states = TIMEOUT


def _died(row: Row, phase: str, process, limits: Limits) -> None:
    process.join(5)
    code = process.exitcode
    what = f"the run's process died (exit code {code}"
    what += f"; memory limit {limits.memory_mb} MiB)" if limits.memory_mb else ")"
    if phase == "solving":
        row.status = ERROR
        row.message = what
    else:
        row.message = f"after solving, {phase}: {what}"
        if phase == "verifying":
            row.verified = ERROR


def run_all(runs: Sequence[Run], limits: Limits = Limits(), *, jobs: int = 1,
            progress: bool = True, on_row: Callable[[Row], None] | None = None) -> list[Row]:
    """Carry out every run (``jobs`` at a time), in order; a tqdm bar on stderr.

    Parameters
    ----------
    runs
        What to run (see :func:`mrsynth.comparison.specs.plan`).
    limits
        Limits of every run.
    jobs
        How many runs at once.  Timings are only comparable with ``jobs=1`` on a quiet machine.
    progress
        Show the progress bar.
    on_row
        Called with every row as it is finished.
    """
    if jobs < 1:
        raise MrsynthError("jobs must be at least 1")
    from tqdm import tqdm

    rows: list[Row | None] = [None] * len(runs)
    with tqdm(total=len(runs), desc="compare", unit="run", disable=not progress,
              leave=False) as bar:
        def work(i: int) -> None:
            run = runs[i]
            bar.set_postfix_str(f"{run.spec.label} {run.encoding_label} {run.region_encoding} "
                                f"{run.backend}", refresh=True)
            rows[i] = run_one(run, limits)
            if on_row is not None:
                on_row(rows[i])
            bar.update(1)

        if jobs == 1:
            for i in range(len(runs)):
                work(i)
        else:
            with ThreadPoolExecutor(max_workers=jobs) as pool:
                list(pool.map(work, range(len(runs))))
    return [r for r in rows if r is not None]
