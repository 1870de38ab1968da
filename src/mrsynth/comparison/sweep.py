"""A sweep: many runs, one at a time here or as Dask tasks on a cluster, rows kept as they come.

Every run is carried out by :func:`mrsynth.comparison.runner.run_one` (in a process of its own,
under the time and memory limits), on a Dask worker when a client is given
(:func:`mrsynth.comparison.cluster.connect`): a run that overruns or runs out of memory is a row,
and the worker goes on.  Each row is appended to the results file
(:class:`~mrsynth.comparison.results_file.ResultsFile`) the moment it arrives; with ``resume`` the
runs already in the file are not carried out again.  A run whose worker dies is started once
more; when that worker dies too, the run's row says so (status ``error``) and the sweep goes on.

A :class:`Job` may follow another (``after``): it starts only once that one has finished, and
``skip_if`` may turn it into a ``skipped`` row from the other's row (a sweep does not try a
larger grid after a smaller one ran out of time, :func:`give_up_after`).  Rows come back in the
order of the jobs, whatever the order they finished in.

Examples
--------
>>> from mrsynth.comparison import Limits, Spec, plan
>>> runs = plan([Spec.parse("examples/example2.yaml")], motions=["interleaved"],
...             region_encodings=["binary"], backends=["pysat", "explicit"])   # doctest: +SKIP
>>> with connect(workers=2) as client:                                         # doctest: +SKIP
...     rows = run_sweep([Job(r) for r in runs], Limits(timeout=60), client=client,
...                      results="runs.csv")
"""

from __future__ import annotations

import dataclasses
import hashlib
import heapq
import json
import logging
import uuid
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Collection, Sequence

from ..errors import MrsynthError
from .results_file import ResultsFile, code_version, machine, now
from .rows import ERROR, SKIPPED, TIMEOUT, Row
from .runner import Limits, run_one
from .specs import Run

log = logging.getLogger(__name__)

#: how many times a run is started when the worker carrying it out dies
ATTEMPTS = 2


@dataclass(frozen=True)
class Job:
    """A run of a sweep.

    Attributes
    ----------
    run
        What to solve and with what.
    tag
        Tells apart jobs of the same run (the repeats of a timing); part of the run's key.
    after
        Index (in the sweep's job list) of the job that must finish first, or ``None``.
    skip_if
        Given the row of the job ``after``, the reason to skip this one, or ``None`` to run it.
    """

    run: Run
    tag: str = ""
    after: int | None = None
    skip_if: Callable[[Row], str | None] | None = field(default=None, compare=False)


def give_up_after(statuses: Collection[str], where: str) -> Callable[[Row], str | None]:
    """A ``skip_if``: skip after a row with one of ``statuses`` (``"<status> on <where>"``) or
    after a skipped row (with its reason), so that one failure skips the rest of a chain."""
    def skip_if(previous: Row) -> str | None:
        if previous.status == SKIPPED:
            return previous.message
        if previous.status in statuses:
            return f"{previous.status} on {where}"
        return None
    return skip_if


def options(job: Job, limits: Limits) -> dict[str, Any]:
    """The job's options as recorded in the results file: encoding options, limits, tag."""
    return {"load": dataclasses.asdict(job.run.load_options), "limits": dataclasses.asdict(limits),
            "tag": job.tag}


def run_key(job: Job, spec_hash: str) -> str:
    """What identifies a job's row in a results file: a hash of the spec (label and content),
    the motion, region encoding, solver, encoding options and tag (not the limits)."""
    r = job.run
    what = {"spec": r.spec.label, "spec_hash": spec_hash, "motion": r.motion,
            "regions": r.region_encoding, "backend": r.backend,
            "load": dataclasses.asdict(r.load_options), "tag": job.tag}
    return hashlib.sha256(json.dumps(what, sort_keys=True).encode()).hexdigest()[:16]


def execute(run: Run, limits: Limits) -> dict[str, Any]:
    """The task a worker carries out: the run's row, and where and with what code it ran."""
    return {"row": run_one(run, limits), "machine": machine(), "commit": code_version()}


def run_sweep(jobs: Sequence[Job], limits: Limits = Limits(), *, client=None,
              results: str | Path | None = None, resume: bool = False, progress: bool = True,
              on_row: Callable[[Row], None] | None = None, desc: str = "sweep") -> list[Row]:
    """Carry out every job; the rows in the order of ``jobs``.

    Parameters
    ----------
    jobs
        What to run.
    limits
        Limits of every run.
    client
        A :class:`distributed.Client` to run on; ``None``: one run at a time here.
    results
        The results file rows are appended to (``None``: none).
    resume
        Keep the rows already in ``results`` and carry out only the other jobs.
    progress
        A tqdm bar on stderr with the run that finished last and the number of timeouts.
    on_row
        Called with every row carried out or skipped here (not with rows taken from the file).
    desc
        The bar's label.

    Raises
    ------
    MrsynthError
        When resuming from a file made with other limits, or ``resume`` without a file.
    """
    if resume and results is None:
        raise MrsynthError("--resume needs a results file to resume from")
    state = _Sweep(jobs, limits, ResultsFile(results) if results is not None else None,
                   on_row, progress, desc)
    try:
        state.begin(resume)
        if client is None:
            state.serial()
        else:
            state.distributed(client)
    finally:
        state.bar.close()
    if state.file is not None:
        state.file.tidy(state.keys)
    return [state.done[i] for i in range(len(jobs))]


class _Sweep:
    """The bookkeeping of one sweep: what is done, what may start, the file, the bar."""

    def __init__(self, jobs: Sequence[Job], limits: Limits, file: ResultsFile | None,
                 on_row, progress: bool, desc: str) -> None:
        from tqdm import tqdm

        for i, job in enumerate(jobs):
            if job.after is not None and not 0 <= job.after < i:
                raise MrsynthError(f"job {i} follows job {job.after}, which is not before it")
        self.jobs, self.limits, self.file, self.on_row = jobs, limits, file, on_row
        hashes: dict[int, str] = {}
        for job in jobs:
            spec = job.run.spec
            if id(spec) not in hashes:
                hashes[id(spec)] = spec.content_hash()
        self.hashes = [hashes[id(job.run.spec)] for job in jobs]
        self.keys = [run_key(job, h) for job, h in zip(jobs, self.hashes)]
        if len(set(self.keys)) < len(self.keys):
            raise MrsynthError("a sweep lists the same run twice (give repeats distinct tags)")
        self.followers: dict[int, list[int]] = {}
        for i, job in enumerate(jobs):
            if job.after is not None:
                self.followers.setdefault(job.after, []).append(i)
        self.done: dict[int, Row] = {}
        self.started: set[int] = set()
        self.ready: list[int] = []  # a heap: jobs that may start, earliest first
        self.timeouts = 0
        self.bar = tqdm(total=len(jobs), desc=desc, unit="run", disable=not progress,
                        leave=False)

    # ------------------------------------------------------------------ state

    def begin(self, resume: bool) -> None:
        kept = self.file.start(resume=resume) if self.file is not None else {}
        index = {k: i for i, k in enumerate(self.keys)}
        for key, (row, provenance) in kept.items():
            if key in index:
                self._check_limits(provenance)
                self.done[index[key]] = row
        if kept:
            log.info("%d of %d runs are in %s already", len(self.done), len(self.jobs),
                     self.file.path)
        self.bar.update(len(self.done))
        for i, job in enumerate(self.jobs):
            if i not in self.done and (job.after is None or job.after in self.done):
                self._release(i)

    def _check_limits(self, provenance: dict[str, str]) -> None:
        try:
            theirs = json.loads(provenance.get("options") or "{}").get("limits")
        except json.JSONDecodeError:
            theirs = None
        ours = json.loads(json.dumps(dataclasses.asdict(self.limits)))
        if theirs != ours:
            raise MrsynthError(f"{self.file.path} was made with other limits ({theirs}, now "
                               f"{ours}): resume with the same ones, or start a new file")

    def _release(self, i: int) -> None:
        """Job ``i`` may go: skip it (per its predecessor's row) or make it ready."""
        if i in self.done or i in self.started:
            return
        job = self.jobs[i]
        if job.after is not None and job.skip_if is not None:
            reason = job.skip_if(self.done[job.after])
            if reason:
                r = job.run
                self.record(i, Row(r.spec.label, r.encoding_label, r.region_encoding, r.backend,
                                   status=SKIPPED, message=reason), attempts=0)
                return
        self.started.add(i)
        heapq.heappush(self.ready, i)

    def record(self, i: int, row: Row, *, attempts: int, where: dict[str, str] | None = None
               ) -> None:
        """Job ``i`` finished with ``row``: keep it, write it, show it, release its followers."""
        self.done[i] = row
        if self.file is not None:
            where = where or {"machine": machine(), "commit": code_version()}
            self.file.append(row, {"run": self.keys[i], "spec_hash": self.hashes[i],
                                   "options": options(self.jobs[i], self.limits),
                                   "attempts": attempts, "finished": now(), **where})
        if row.status == TIMEOUT:
            self.timeouts += 1
        self.bar.set_postfix_str(f"last: {row.spec} {row.encoding} {row.region_encoding} "
                                 f"{row.backend} {row.status}; timeouts: {self.timeouts}",
                                 refresh=False)
        self.bar.update(1)
        if self.on_row is not None:
            self.on_row(row)
        for follower in self.followers.get(i, ()):
            self._release(follower)

    # ------------------------------------------------------------------ the two ways to run

    def serial(self) -> None:
        while self.ready:
            i = heapq.heappop(self.ready)
            out = execute(self.jobs[i].run, self.limits)
            self.record(i, out["row"], attempts=1,
                        where={"machine": out["machine"], "commit": out["commit"]})

    def distributed(self, client) -> None:
        from distributed import as_completed

        sweep_id = uuid.uuid4().hex[:8]
        futures: dict[str, tuple[int, int]] = {}  # Dask key -> (job, attempt)
        live: dict[str, Any] = {}  # Dask key -> future, of the runs not finished
        pending = as_completed()

        def submit(i: int, attempt: int) -> None:
            r = self.jobs[i].run
            key = (f"mrsynth-run {r.spec.label} {r.encoding_label} {r.region_encoding} "
                   f"{r.backend} {self.jobs[i].tag} {sweep_id}-{i}-{attempt}")
            fut = client.submit(execute, r, self.limits, key=key, pure=False,
                                priority=len(self.jobs) - i)
            futures[fut.key] = (i, attempt)
            live[fut.key] = fut
            pending.add(fut)

        def submit_ready() -> None:
            while self.ready:
                submit(heapq.heappop(self.ready), 1)

        submit_ready()
        try:
            for fut in pending:
                i, attempt = futures.pop(fut.key)
                del live[fut.key]
                try:
                    out = fut.result()
                except Exception as err:  # noqa: BLE001 - the worker died (KilledWorker) or so
                    fut.release()
                    if attempt < ATTEMPTS:
                        log.warning("run %s lost (%s: %s); starting it again", fut.key,
                                    type(err).__name__, err)
                        submit(i, attempt + 1)
                        continue
                    r = self.jobs[i].run
                    row = Row(r.spec.label, r.encoding_label, r.region_encoding, r.backend,
                              status=ERROR, message=f"failed {attempt} times, the last time: "
                                                    f"{type(err).__name__}: {err}")
                    self.record(i, row, attempts=attempt)
                else:
                    fut.release()
                    self.record(i, out["row"], attempts=attempt,
                                where={"machine": out["machine"], "commit": out["commit"]})
                submit_ready()
        finally:
            if live:  # interrupted: the runs still going are abandoned
                client.cancel(list(live.values()))
