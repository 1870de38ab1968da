"""Time mrsynth's back ends against each other on the paper's examples and the patrol family.

Every instance is solved by every back end (``explicit``, ``pysat``, ``z3``, ``z3-qe``), each run
in its own process under a time limit (``mrsynth.compare.runner``); a run's time is
realizability plus the strategy plus its independent verification (a strategy that fails
verification is reported, not timed).  Instances are timed ``--repeats`` times and the table
reports the median and the ratio of each back end's median to the fastest back end's on that
instance.  Once a back end runs out of time on a patrol grid, it is not given the larger grids of
the same robot count.  ``--fairness per-region`` uses the paper's per-region completion fairness
(one environment goal per robot and region) instead of the default one goal per robot, and writes
``benchmark_backends_per-region.*``.

Run ``python experiments/benchmark_backends.py`` (about 20 minutes with the defaults);
``--quick`` for a few small instances.  Writes ``experiments/results/benchmark_backends.md``
and ``.csv``.
"""

from __future__ import annotations

import argparse
import csv
import statistics
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _common import EXAMPLES, RESULTS, command_line, header  # noqa: E402

from mrsynth.compare.families import patrol  # noqa: E402
from mrsynth.compare.runner import Limits, run_one  # noqa: E402
from mrsynth.compare.specs import Run, Spec  # noqa: E402
from mrsynth.encodings import FAIRNESS  # noqa: E402
from mrsynth.loading import LoadOptions  # noqa: E402

BACKENDS = ("explicit", "pysat", "z3", "z3-qe")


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


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--timeout", type=float, default=60.0, help="seconds per run")
    parser.add_argument("--repeats", type=int, default=3, help="timings per instance (median)")
    parser.add_argument("--solvers", nargs="+", default=list(BACKENDS), choices=BACKENDS)
    parser.add_argument("--max-robots", type=int, default=4)
    parser.add_argument("--max-side", type=int, default=5)
    parser.add_argument("--quick", action="store_true", help="a few small instances")
    parser.add_argument("--match", default="", help="only instances whose name contains this")
    parser.add_argument("--fairness", choices=FAIRNESS, default="per-robot",
                        help="interleaved: the form of the completion-fairness assumption")
    parser.add_argument("--out", type=Path, default=RESULTS, help="where to write the results")
    args = parser.parse_args(argv)
    args.command = command_line("benchmark_backends.py", argv)
    limits = Limits(timeout=args.timeout, verify_timeout=args.timeout)
    load = LoadOptions(fairness=args.fairness)
    rows = []
    given_up: set[tuple[str, int]] = set()
    for label, spec, motion, group in instances(args.quick, args.max_robots, args.max_side):
        if args.match not in label:
            continue
        row = {"instance": label}
        for backend in args.solvers:
            if group is not None and (backend, group) in given_up:
                row[backend] = "skipped"
                continue
            times, status = [], None
            for _ in range(args.repeats):
                result = run_one(Run(spec, motion, "binary", backend, load), limits)
                status = result.status
                row["bits"] = result.state_bits
                if result.seconds is None:
                    break
                if result.verified is not True:
                    status = f"not verified ({result.verified})"
                    break
                seconds = result.seconds + (result.verify_seconds or 0.0)
                times.append(seconds)
                row[f"{backend} states"] = result.strategy_states
                if seconds > 10:  # long runs: one timing is enough
                    break
            if times:
                row[backend] = statistics.median(times)
                row[f"{backend} answer"] = status
            else:
                row[backend] = status
                if group is not None:
                    given_up.add((backend, group))
            print(f"{label:40s} {backend:8s} {row[backend]}", flush=True)
        rows.append(row)
    write(rows, args)
    return 0


def write(rows, args) -> None:
    args.out.mkdir(parents=True, exist_ok=True)
    solvers = args.solvers
    lines = [header("Back ends side by side", args.command),
             f"Seconds: realizability plus the strategy plus its independent verification, "
             f"binary region encoding, {args.fairness} completion fairness; median of "
             f"{args.repeats} runs (one for runs over 10 s), each in its own process, time limit "
             f"{args.timeout:g} s. Ratio: the back end's median over the fastest back end's on "
             "the instance (1.0 = fastest).", "",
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
    name = ("benchmark_backends" + ("_quick" if args.quick else "")
            + (f"_{args.fairness}" if args.fairness != "per-robot" else ""))
    (args.out / f"{name}.md").write_text("\n".join(lines) + "\n")
    with open(args.out / f"{name}.csv", "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(csv_rows[0]))
        writer.writeheader()
        writer.writerows(csv_rows)


if __name__ == "__main__":
    sys.exit(main())
