"""Time mrsynth's back ends against each other on the paper's examples and the patrol family.

Every instance is solved by every back end (``explicit``, ``pysat``, ``z3``, ``z3-qe``), each run
in its own process under a time limit (``mrsynth.comparison.runner``); a run's time is
realizability plus the strategy plus its independent verification (a strategy that fails
verification is reported, not timed).  Instances are timed ``--repeats`` times and the table
reports the median and the ratio of each back end's median to the fastest back end's on that
instance.  Once a back end runs out of time on a patrol grid, it is not given the larger grids of
the same robot count.  ``--fairness per-region`` uses the paper's per-region completion fairness
(one environment goal per robot and region) instead of the default one goal per robot, and writes
``benchmark_backends_per-region.*``.

The runs are a sweep (:mod:`mrsynth.comparison.sweep`): the repeats of an instance and the growing
grids of a robot count follow one another, the rest run side by side on a local Dask cluster
(``--workers``, default the cores: timings then share the machine; ``--workers 0`` for one run
at a time) or a running one (``--scheduler``); every run is appended to ``..._runs.csv`` as it
finishes, and ``--resume`` carries on an interrupted sweep.

Run ``python experiments/benchmark_backends.py`` (about 20 minutes with the defaults, one at a
time); ``--quick`` for a few small instances.  Writes ``experiments/results/benchmark_backends.md``
and ``.csv`` (and ``benchmark_backends_runs.csv``, every run).
"""

from __future__ import annotations

import argparse
import csv
import statistics
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _common import (EXAMPLES, RESULTS, add_sweep_arguments, command_line, header,  # noqa: E402
                     sweep, sweep_words)

from mrsynth.comparison.backends import BACKENDS as REGISTRY  # noqa: E402
from mrsynth.comparison.families import patrol  # noqa: E402
from mrsynth.comparison.rows import SKIPPED, Row  # noqa: E402
from mrsynth.comparison.runner import Limits  # noqa: E402
from mrsynth.comparison.specs import Run, Spec  # noqa: E402
from mrsynth.comparison.sweep import Job  # noqa: E402
from mrsynth.encodings import FAIRNESS  # noqa: E402
from mrsynth.spec.loading import LoadOptions  # noqa: E402
from mrsynth.solvers import SOLVERS  # noqa: E402

BACKENDS = tuple(SOLVERS) + ("z3-qe",)
#: a run longer than this (seconds) is timed once
ONE_TIMING = 10.0


def instances(quick: bool, max_robots: int, max_side: int):
    """(label, spec, motion, group) tuples; ``group`` orders the growing patrol instances."""
    out = []
    for name in ("example1", "example2"):
        for motion in ("one-at-a-time", "interleaved"):
            out.append((f"{name} {motion}", Spec.from_path(EXAMPLES / f"{name}.yaml"), motion, None))
    grids = [(2, 2), (2, 3), (3, 3), (3, 4), (4, 4), (4, 5), (5, 5)]
    if quick:
        grids, max_robots = [(2, 2), (2, 3)], 2
    for k in range(2, max_robots + 1):
        for rows, cols in grids:
            if max(rows, cols) > max_side or rows * cols <= k:
                continue
            task = patrol(k, rows, cols)
            out.append((task.name + " interleaved", Spec.from_task(task), "interleaved", k))
    return out


def _timing(row: Row) -> float | None:
    """A repeat's time (realizability, strategy and verification), ``None`` if it has none."""
    if row.status == SKIPPED or row.seconds is None or row.verified is not True:
        return None
    return row.seconds + (row.verify_seconds or 0.0)


def _after_repeat(previous: Row) -> str | None:
    """Skip the next repeat after a run that gave no timing or took long enough."""
    t = _timing(previous)
    if t is None:
        return previous.message if previous.status == SKIPPED else "no timing from the last repeat"
    return f"one timing is enough (took {t:.1f} s)" if t > ONE_TIMING else None


def _after_grid(previous: Row) -> str | None:
    """Skip a larger grid after a smaller one of the same robot count gave no timing."""
    if previous.status == SKIPPED:
        return previous.message
    return None if _timing(previous) is not None else f"{previous.status} on {previous.spec}"


def plan_jobs(cases, solvers, repeats: int, load: LoadOptions) -> list[Job]:
    """Every case x solver x repeat; repeats follow one another, and the first repeat of a
    patrol grid follows the first repeat of the grid before it (same robots, same solver)."""
    jobs: list[Job] = []
    first_of_group: dict[tuple[str, int], int] = {}
    for label, spec, motion, group in cases:
        for backend in solvers:
            run = Run(spec, motion, "binary", backend, load)
            before = first_of_group.get((backend, group)) if group is not None else None
            jobs.append(Job(run, tag="repeat 1", after=before,
                            skip_if=_after_grid if before is not None else None))
            if group is not None:
                first_of_group[(backend, group)] = len(jobs) - 1
            for r in range(2, repeats + 1):
                jobs.append(Job(run, tag=f"repeat {r}", after=len(jobs) - 1,
                                skip_if=_after_repeat))
    return jobs


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--timeout", type=float, default=60.0, help="seconds per run")
    parser.add_argument("--repeats", type=int, default=3, help="timings per instance (median)")
    parser.add_argument("--solvers", nargs="+", default=list(BACKENDS), choices=list(REGISTRY))
    parser.add_argument("--max-robots", type=int, default=4)
    parser.add_argument("--max-side", type=int, default=5)
    parser.add_argument("--quick", action="store_true", help="a few small instances")
    parser.add_argument("--match", default="", help="only instances whose name contains this")
    parser.add_argument("--fairness", choices=FAIRNESS, default="per-robot",
                        help="interleaved: the form of the completion-fairness assumption")
    parser.add_argument("--out", type=Path, default=RESULTS, help="where to write the results")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    add_sweep_arguments(parser)
    args = parser.parse_args(argv)
    args.command = command_line("benchmark_backends.py", argv)
    limits = Limits(timeout=args.timeout, verify_timeout=args.timeout)
    load = LoadOptions(fairness=args.fairness)
    cases = [c for c in instances(args.quick, args.max_robots, args.max_side)
             if args.match in c[0]]
    jobs = plan_jobs(cases, args.solvers, max(1, args.repeats), load)
    args.out.mkdir(parents=True, exist_ok=True)
    runs = sweep(args, jobs, limits, args.out / f"{_name(args)}_runs.csv", "benchmark")
    by_case: dict[tuple[str, str], list[Row]] = {}
    for job, result in zip(jobs, runs):
        by_case.setdefault((job.run.spec.label + job.run.encoding_label, job.run.backend),
                           []).append(result)
    rows = []
    for label, spec, motion, group in cases:
        row = {"instance": label}
        for backend in args.solvers:
            times, status = [], None
            for r, result in enumerate(by_case[(spec.label + motion, backend)]):
                if result.status == SKIPPED:
                    if r == 0:
                        status = "skipped"
                    break
                status = result.status
                row["bits"] = result.state_bits
                if result.seconds is None:
                    break
                if result.verified is not True:
                    status = f"not verified ({result.verified})"
                    break
                times.append(_timing(result))
                row[f"{backend} states"] = result.strategy_states
            if times:
                row[backend] = statistics.median(times)
                row[f"{backend} answer"] = status
            else:
                row[backend] = status
            print(f"{label:40s} {backend:8s} {row[backend]}", flush=True)
        rows.append(row)
    write(rows, args)
    return 0


def _name(args) -> str:
    return ("benchmark_backends" + ("_quick" if args.quick else "")
            + (f"_{args.fairness}" if args.fairness != "per-robot" else ""))


def write(rows, args) -> None:
    args.out.mkdir(parents=True, exist_ok=True)
    solvers = args.solvers
    lines = [header("Back ends side by side", args.command),
             f"Seconds: realizability plus the strategy plus its independent verification, "
             f"binary region encoding, {args.fairness} completion fairness; median of "
             f"{args.repeats} runs (one for runs over {ONE_TIMING:g} s), each in its own process "
             f"({sweep_words(args)}), time limit {args.timeout:g} s. Ratio: the back end's "
             "median over the fastest back end's on the instance (1.0 = fastest).", "",
             "| instance | bits | " + " | ".join(f"{s} s | {s} ratio" for s in solvers)
             + " | answer |",
             "|---|---|" + "---|---|" * len(solvers) + "---|"]
    csv_rows = []
    for row in rows:
        times = {s: row[s] for s in solvers if isinstance(row.get(s), float)}
        best = min(times.values()) if times else None
        cells = []
        for s in solvers:
            v = row.get(s)
            if isinstance(v, float):
                cells += [f"{v:.3f}", f"{v / best:.1f}" if best else "-"]
            else:
                cells += [str(v), "-"]
        answers = {row.get(f"{s} answer") for s in solvers} - {None}
        answer = answers.pop() if len(answers) == 1 else ("DISAGREE" if answers else "-")
        lines.append(f"| {row['instance']} | {row.get('bits', '-')} | " + " | ".join(cells)
                     + f" | {answer} |")
        csv_rows.append({"instance": row["instance"], "bits": row.get("bits"), "answer": answer,
                         **{f"{s}_seconds": (f"{row[s]:.4f}" if isinstance(row.get(s), float)
                                             else row.get(s)) for s in solvers},
                         **{f"{s}_ratio": (f"{row[s] / best:.2f}" if isinstance(row.get(s), float)
                                           and best else "") for s in solvers}})
    name = _name(args)
    (args.out / f"{name}.md").write_text("\n".join(lines) + "\n")
    with open(args.out / f"{name}.csv", "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(csv_rows[0]))
        writer.writeheader()
        writer.writerows(csv_rows)


if __name__ == "__main__":
    sys.exit(main())
