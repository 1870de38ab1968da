"""SAT and SMT against BDDs on a family whose BDDs blow up: a robot in a crowded ring corridor.

The family is :func:`mrsynth.comparison.wide.crowd`: a robot drives one way round a ring corridor of
``cells`` cells to two stations, never into a person's cell; ``people`` people walk the corridor,
never share a cell, never swap cells, never step into the robot's cell, and infinitely often
leave the cell ahead of the robot free.  Every instance is realizable.  The assumption that no
two people share a cell is an all-different constraint, whose BDD is exponential in the number
of people for every variable order; as clauses it is quadratic.  The script solves the family
for growing numbers of people with mrsynth's SAT (``pysat``) and SMT (``z3``) back ends, its BDD
back end (``bdd``, its own interaction variable order) and the omega peer (TuLiP's BDD solver,
its own order), side by side in one run, and reports the ratios to ``bdd``.

Every run decides realizability only (no strategy: omega builds none), in a process of its own
under a time limit (default 60 s) and a memory limit, from the game written as
``.structuredslugs`` in ``results/wide_inputs/`` (slugs' binary integers, so every solver gets
the same bits).  Each instance is timed ``--repeats`` times (median; a run over 10 s is timed
once); once a solver gives no answer (time-out, memory) on a corridor, it skips the larger
numbers of people in that corridor.  The runs are a sweep (:mod:`mrsynth.comparison.sweep`):
``--workers 0`` runs them one at a time (the fair way to time on a shared machine); every run is
appended to ``wide_inputs.csv`` as it finishes, and ``--resume`` carries on an interrupted sweep.
``--rerender`` rewrites ``wide_inputs.md`` from the CSV without running anything.

Outputs: ``experiments/results/wide_inputs.md`` (the table, ratios to bdd, BDD node counts,
sentences computed from them, every run) and ``wide_inputs.csv``.  Exit status 3 when two
solvers disagree.

Run ``nice -n 10 python experiments/wide_inputs.py --workers 0``; quick:
``python experiments/wide_inputs.py --cells 8 --max-people 2 --solvers pysat bdd --workers 0``.
"""

from __future__ import annotations

import argparse
import csv
import re
import statistics
import sys
from collections import defaultdict
from pathlib import Path
from typing import Sequence

import _common

from mrsynth.comparison import Limits, Spec, disagreements, to_markdown
from mrsynth.comparison import backends as compare_backends
from mrsynth.comparison.rows import OUT_OF_MEMORY, SKIPPED, TIMEOUT, TOO_LARGE, Row, from_csv_record
from mrsynth.comparison.specs import Run
from mrsynth.comparison.sweep import Job
from mrsynth.comparison.wide import write_crowd
from mrsynth.spec.loading import LoadOptions

NAME = "wide_inputs"
SOLVERS = ("pysat", "z3", "bdd", "omega")
REFERENCE = "bdd"
#: a run longer than this (seconds) is timed once
ONE_TIMING = 10.0
#: statuses after which a solver skips the larger instances of a corridor
BLOCKING = (TIMEOUT, TOO_LARGE, OUT_OF_MEMORY)
_LABEL = re.compile(r"^crowd-(\d+)p-(\d+)$")


def instances(cells: Sequence[int], max_people: int, folder: Path) -> list[tuple[int, int, Spec]]:
    """``(cells, people, spec)`` for every corridor and number of people, smallest first; each
    game written to ``folder`` as ``.structuredslugs``."""
    out = []
    for c in cells:
        for n in range(1, min(max_people, c - 1) + 1):
            path = write_crowd(n, c, folder)
            out.append((c, n, Spec(label=f"crowd-{n}p-{c}", path=str(path))))
    return out


def _after_smaller(previous: Row) -> str | None:
    """Skip an instance after the same solver gave no answer on the one with a person fewer."""
    if previous.status == SKIPPED:
        return previous.message
    if previous.status in BLOCKING:
        return f"{previous.status} on {previous.spec}"
    return None


def _after_repeat(previous: Row) -> str | None:
    """Skip a repeat after a run that gave no answer or took long enough."""
    if previous.realizable is None:
        return previous.message if previous.status == SKIPPED else "no timing from the last repeat"
    if previous.seconds is not None and previous.seconds > ONE_TIMING:
        return f"one timing is enough (took {previous.seconds:.1f} s)"
    return None


def plan_jobs(cases, solvers: Sequence[str], repeats: int) -> list[Job]:
    """Every instance x solver x repeat; repeats follow one another, and the first repeat of an
    instance follows the first repeat of the instance with a person fewer (same corridor, same
    solver)."""
    jobs: list[Job] = []
    first: dict[tuple[int, str], int] = {}
    load = LoadOptions()
    for cells, _people, spec in cases:
        for solver in solvers:
            run = Run(spec, None, "binary", solver, load)
            before = first.get((cells, solver))
            jobs.append(Job(run, tag="repeat 1", after=before,
                            skip_if=_after_smaller if before is not None else None))
            first[(cells, solver)] = len(jobs) - 1
            for r in range(2, repeats + 1):
                jobs.append(Job(run, tag=f"repeat {r}", after=len(jobs) - 1,
                                skip_if=_after_repeat))
    return jobs


# ---------------------------------------------------------------------------- the table


class Cell:
    """One solver on one instance: the median of its timings, or why there is none."""

    def __init__(self, rows: list[Row]) -> None:
        done = [r for r in rows if r.realizable is not None and r.seconds is not None]
        self.rows = rows
        self.seconds = statistics.median(r.seconds for r in done) if done else None
        self.answer = done[0].realizable if done else None
        self.timings = len(done)
        first = next((r for r in rows if r.status != SKIPPED), rows[0] if rows else None)
        self.status = first.status if first is not None else "-"
        self.stats = done[0].stats if done else (first.stats if first is not None else {})
        self.bits = next((r.state_bits for r in rows if r.state_bits), None)

    def text(self) -> str:
        return _common.fmt_seconds(self.seconds) if self.seconds is not None else self.status


def collect(rows: Sequence[Row]) -> dict[str, dict[str, Cell]]:
    """instance -> solver -> its cell, instances in the order of ``rows``."""
    by: dict[str, dict[str, list[Row]]] = defaultdict(lambda: defaultdict(list))
    for r in rows:
        by[r.spec][r.backend].append(r)
    return {spec: {b: Cell(rs) for b, rs in per.items()} for spec, per in by.items()}


def _key(spec: str) -> tuple[int, int]:
    m = _LABEL.match(spec)
    return (int(m.group(2)), int(m.group(1))) if m else (0, 0)


def _nodes(cell: Cell | None) -> str:
    if cell is None or not cell.stats:
        return "-"
    n = cell.stats.get("bdd_peak_nodes") or cell.stats.get("bdd_nodes")
    return f"{n:,}" if isinstance(n, int) and n else "-"


def _ratio(a: Cell | None, b: Cell | None) -> float | None:
    if a is None or b is None or a.seconds is None or b.seconds is None or not b.seconds:
        return None
    return a.seconds / b.seconds


def table(cells: dict[str, dict[str, Cell]], solvers: Sequence[str]) -> str:
    others = [s for s in solvers if s != REFERENCE]
    head = (["instance", "cells", "people", "state bits", "answer"]
            + [f"{s} s" for s in solvers]
            + ([f"{s}/{REFERENCE}" for s in others] if REFERENCE in solvers else [])
            + [f"{s} BDD nodes" for s in solvers if s in ("bdd", "omega")]
            + [f"{s} cubes" for s in solvers if s in ("pysat", "z3")])
    lines = ["| " + " | ".join(head) + " |", "|" + "|".join("---" for _ in head) + "|"]
    for spec in sorted(cells, key=_key):
        per = cells[spec]
        m = _LABEL.match(spec)
        answers = {c.answer for c in per.values() if c.answer is not None}
        answer = ("REALIZABLE" if answers == {True} else "UNREALIZABLE" if answers == {False}
                  else "DISAGREE" if answers else "-")
        bits = next((c.bits for c in per.values() if c.bits), "-")
        row = [spec, m.group(2) if m else "-", m.group(1) if m else "-", str(bits), answer]
        row += [per[s].text() if s in per else "-" for s in solvers]
        if REFERENCE in solvers:
            row += [_common.fmt_ratio(_ratio(per.get(s), per.get(REFERENCE))) for s in others]
        row += [_nodes(per.get(s)) for s in solvers if s in ("bdd", "omega")]
        for s in solvers:
            if s in ("pysat", "z3"):
                st = per[s].stats if s in per else {}
                row.append(f"{st['losing_cubes']} + {st['answered_cubes']}"
                           if "losing_cubes" in st and per[s].seconds is not None else "-")
        lines.append("| " + " | ".join(row) + " |")
    return "\n".join(lines) + "\n"


def summarize(cells: dict[str, dict[str, Cell]], solvers: Sequence[str]) -> list[str]:
    """Sentences computed from the table: the largest instance each solver decided per
    corridor, the growth per added person, and whether SAT or SMT beat both BDD solvers 10x."""
    out = []
    corridors = sorted({_key(s)[0] for s in cells})
    for c in corridors:
        specs = sorted((s for s in cells if _key(s)[0] == c), key=_key)
        parts = []
        for b in solvers:
            done = [s for s in specs if b in cells[s] and cells[s][b].seconds is not None]
            if not done:
                parts.append(f"{b} none")
                continue
            last = done[-1]
            growth = _growth([cells[s][b].seconds for s in done])
            n = _key(last)[1]
            parts.append(f"{b} up to {n} {'person' if n == 1 else 'people'} "
                         f"({cells[last][b].text()} s"
                         + (f"; x{growth:.3g} per added person over the last three" if growth
                            else "") + ")")
        out.append(f"Ring of {c} cells: " + ", ".join(parts) + ".")
    wins = []
    for s, per in cells.items():
        bdds = [per.get(b) for b in ("bdd", "omega") if b in solvers]
        for b in ("pysat", "z3"):
            mine = per.get(b)
            if mine is None or mine.seconds is None or not bdds:
                continue
            ok = all(x is not None and (x.seconds is None and x.status in BLOCKING
                                        or x.seconds is not None and x.seconds >= 10 * mine.seconds)
                     for x in bdds)
            if ok:
                wins.append(f"{b} on {s}")
    if wins:
        out.append("SAT or SMT at least 10 times faster than both BDD solvers (or they gave no "
                   "answer): " + ", ".join(wins) + ".")
    else:
        out.append("No instance on which pysat or z3 is 10 times faster than both bdd and omega "
                   "(the target of the family is not met).")
    ratios = defaultdict(list)
    for per in cells.values():
        for b in solvers:
            r = _ratio(per.get(b), per.get(REFERENCE))
            if b != REFERENCE and r is not None:
                ratios[b].append(r)
    for b, rs in ratios.items():
        out.append(f"{b}/{REFERENCE}: median {statistics.median(rs):.3g} over {len(rs)} "
                   f"instances both decided (from {min(rs):.3g} to {max(rs):.3g}).")
    fails = disagreements([r for per in cells.values() for c in per.values() for r in c.rows])
    if fails:
        out.extend(str(d) for d in fails)
    else:
        out.append("Every solver that decided an instance agrees with every other on it.")
    return out


def _growth(seconds: list[float]) -> float | None:
    """The geometric mean of the ratios of successive timings, over the last three."""
    tail = [t for t in seconds[-4:] if t > 0]
    if len(tail) < 2:
        return None
    return statistics.geometric_mean([b / a for a, b in zip(tail, tail[1:])])


def rows_from_csv(path: Path) -> list[Row]:
    with open(path, newline="") as fh:
        return [from_csv_record(rec) for rec in csv.DictReader(fh)]


def write(rows: Sequence[Row], solvers: Sequence[str], out: Path, head: str) -> list[str]:
    cells = collect(rows)
    sentences = summarize(cells, solvers)
    text = head + table(cells, solvers) + "\n" + "\n".join(f"- {s}" for s in sentences)
    text += "\n\n## Every run\n\n" + to_markdown(list(rows))
    (out / f"{NAME}.md").write_text(text)
    return sentences


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--cells", nargs="+", type=int, default=[8, 16], metavar="C",
                   help="corridor lengths (default 8 16)")
    p.add_argument("--max-people", type=int, default=6, metavar="N",
                   help="people from 1 up to N per corridor (default 6)")
    p.add_argument("--solvers", nargs="+", default=list(SOLVERS), metavar="SOLVER",
                   choices=list(compare_backends.BACKENDS),
                   help=f"default: {' '.join(SOLVERS)}; any of "
                        f"{', '.join(compare_backends.BACKENDS)}")
    p.add_argument("--repeats", type=int, default=3, help="timings per instance (median)")
    p.add_argument("--timeout", type=float, default=60.0, metavar="S",
                   help="seconds per run (default 60)")
    p.add_argument("--memory-mb", type=int, default=4096, metavar="M")
    p.add_argument("--out", metavar="DIR", help="output folder (default experiments/results)")
    p.add_argument("--no-progress", action="store_true")
    p.add_argument("--rerender", action="store_true",
                   help=f"rewrite {NAME}.md from {NAME}.csv without running anything")
    _common.add_sweep_arguments(p)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    out = _common.out_dir(args.out)
    if args.rerender:
        rows = rows_from_csv(out / f"{NAME}.csv")
        solvers = [s for s in args.solvers if any(r.backend == s for r in rows)]
        old = (out / f"{NAME}.md").read_text() if (out / f"{NAME}.md").exists() else ""
        head = old.split("| instance |")[0].split("Re-rendered from")[0]
        head += (f"Re-rendered from {NAME}.csv by `python experiments/{NAME}.py --rerender` on "
                 f"{_common.machine()['date']}; the runs are those of the header above.\n\n")
    else:
        solvers, skipped = _common.available_solvers(args.solvers)
        cases = instances(args.cells, args.max_people, out / NAME)
        jobs = plan_jobs(cases, solvers, max(1, args.repeats))
        limits = Limits(timeout=args.timeout, memory_mb=args.memory_mb, verify=False,
                        strategy=False)
        rows = _common.sweep(args, jobs, limits, out / f"{NAME}.csv", NAME)
        head = _common.header(
            "SAT and SMT against BDDs: a robot in a crowded ring corridor",
            _common.command_line(f"{NAME}.py", argv),
            [f"Solvers: {', '.join(solvers)}.  " + " ".join(skipped), "",
             f"Family: `mrsynth.comparison.wide.crowd(people, cells)`, written to "
             f"`{NAME}/crowd-<people>p-<cells>.structuredslugs`, binary integers.  "
             f"Realizability only (no strategy); each run in a process of its own, "
             f"{_common.sweep_words(args)}, time limit {args.timeout:g} s, memory limit "
             f"{args.memory_mb} MiB; median of {args.repeats} runs (one for runs over "
             f"{ONE_TIMING:g} s); after a time-out a solver skips the larger numbers of people "
             f"in the same corridor.  Ratios: the solver's median over bdd's (above 1: slower "
             f"than bdd).  BDD nodes: bdd's peak node count, omega's nodes at the end.  "
             f"Cubes: losing + answered cubes the cube-learning cpre learned.", ""])
    sentences = write(rows, solvers, out, head)
    print("\n".join(sentences))
    print(f"written: {out / (NAME + '.md')}, {out / (NAME + '.csv')}")
    return 3 if disagreements(rows) else 0


if __name__ == "__main__":
    sys.exit(main())
