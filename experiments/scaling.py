"""What interleaving costs: k robots patrolling R x C grids, both motion encodings, every back end.

The paper's Section IV-B asks what the interleaved abstraction (activation and completion as
separate events, twice the region variables) costs over motion one robot at a time.  This script
answers with numbers on the patrol family (:func:`mrsynth.comparison.families.patrol`: robot i
patrols two opposite corners, no two robots in one cell; optionally an alarm sensor and a beacon
per robot): k = 2..4 robots (any number with ``--max-robots``) on grids from 2x2 up to 6x6
(up to 8x8 with ``--max-grid``), both motion encodings, both region encodings, every back end
of the registry, each run in a process of its own under a time limit (default 60 s).  Once a back
end times out (or is too large, or runs out of memory) on an instance, the larger grids for the
same number of robots, motion and region encoding are skipped for that back end.  The runs are a
sweep (:mod:`mrsynth.comparison.sweep`): on a local Dask cluster (``--workers``), a running one
(``--scheduler``) or one at a time (``--workers 0``); every row is appended to ``scaling.csv``
as it arrives, and ``--resume`` carries on an interrupted sweep.

Outputs, in ``experiments/results/`` (or ``--out``):

* ``scaling.csv``: every run (skipped ones with status ``skipped``), with its provenance;
* ``scaling.md``: the cost table (per instance, region encoding and back end: state bits and
  seconds one robot at a time and interleaved, and their ratios), sentences computed from it, and
  every row;
* ``scaling.png``: solve time against state bits, one panel per number of robots, one line per
  back end and encoding.

With ``--fairness per-region`` the files are ``scaling_per-region.*``.

Run ``python experiments/scaling.py``; for a quick run, e.g.
``python experiments/scaling.py --max-robots 2 --max-grid 2x3 --timeout 10 --solvers pysat``.
"""

from __future__ import annotations

import argparse
import re
import statistics
import sys
from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import _common

from mrsynth.comparison import Limits, Spec, disagreements, to_markdown
from mrsynth.comparison.backends import BACKENDS
from mrsynth.comparison.families import patrol
from mrsynth.comparison.rows import OUT_OF_MEMORY, TIMEOUT, TOO_LARGE, Row, from_csv
from mrsynth.comparison.specs import Run
from mrsynth.comparison.sweep import Job, give_up_after
from mrsynth.encodings import FAIRNESS, MOTIONS
from mrsynth.spec.loading import LoadOptions
from mrsynth.solvers import SOLVERS
from mrsynth.game.bits import ENCODINGS

#: the grids of the sweep, smallest first
GRIDS: tuple[tuple[int, int], ...] = ((2, 2), (2, 3), (3, 3), (3, 4), (4, 4), (4, 5), (5, 5),
                                      (5, 6), (6, 6), (6, 7), (7, 7), (7, 8), (8, 8))
#: statuses after which a back end skips the larger grids
BLOCKING = (TIMEOUT, TOO_LARGE, OUT_OF_MEMORY)
ONE, INTER = "one-at-a-time", "interleaved"


@dataclass(frozen=True)
class Instance:
    robots: int
    rows: int
    cols: int
    sensors: bool

    @property
    def grid(self) -> str:
        return f"{self.rows}x{self.cols}"

    def spec(self) -> Spec:
        return Spec.from_task(patrol(self.robots, self.rows, self.cols, sensors=self.sensors))


def instances(min_robots: int, max_robots: int, max_rows: int, max_cols: int,
              sensors: Sequence[bool]) -> list[Instance]:
    """The sweep's instances, by robots, then sensors, then grid size (a robot needs a free cell)."""
    return [Instance(k, r, c, s) for k in range(min_robots, max_robots + 1) for s in sensors
            for r, c in GRIDS if r <= max_rows and c <= max_cols and r * c > k]


def _grid(text: str) -> tuple[int, int]:
    try:
        r, c = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a grid: {text!r} (expected RxC, e.g. 4x4)")
    return r, c


# ---------------------------------------------------------------------------- analysis


@dataclass
class Pair:
    """One instance, region encoding and back end, under both motion encodings."""

    instance: Instance
    regions: str
    backend: str
    one: Row | None
    inter: Row | None

    @property
    def both_done(self) -> bool:
        return bool(self.one and self.inter and self.one.seconds is not None
                    and self.inter.seconds is not None and self.one.realizable is not None
                    and self.inter.realizable is not None)

    @property
    def time_ratio(self) -> float | None:
        if not self.both_done or not self.one.seconds:
            return None
        return self.inter.seconds / self.one.seconds

    @property
    def bits_ratio(self) -> float | None:
        if not (self.one and self.inter and self.one.state_bits and self.inter.state_bits):
            return None
        return self.inter.state_bits / self.one.state_bits

    def states_ratio(self) -> float | None:
        """Ratio of reachable states (the explicit back end counts them)."""
        try:
            return self.inter.stats["states"] / self.one.stats["states"]
        except (AttributeError, KeyError, TypeError, ZeroDivisionError):
            return None


def pairs(rows: dict[tuple, Row]) -> list[Pair]:
    keys = sorted({(k[0], k[2], k[3]) for k in rows},
                  key=lambda t: (t[0].robots, t[0].sensors, t[0].rows * t[0].cols, t[0].rows,
                                 t[1], t[2]))
    return [Pair(i, reg, b, rows.get((i, ONE, reg, b)), rows.get((i, INTER, reg, b)))
            for i, reg, b in keys]


def _cell(row: Row | None) -> str:
    if row is None:
        return "-"
    if row.seconds is not None and row.realizable is not None:
        return _common.fmt_seconds(row.seconds)
    return row.status


def cost_table(ps: Sequence[Pair]) -> str:
    head = ["robots", "grid", "sensors", "regions", "back end", "bits one-at-a-time",
            "bits interleaved", "bits ratio", "s one-at-a-time", "s interleaved", "time ratio",
            "answers (one / interleaved)"]
    lines = ["| " + " | ".join(head) + " |", "|" + "|".join("---" for _ in head) + "|"]
    for p in ps:
        i = p.instance

        def ans(r):
            return "-" if r is None or r.realizable is None else ("R" if r.realizable else "U")
        lines.append("| " + " | ".join([
            str(i.robots), i.grid, "yes" if i.sensors else "no", p.regions, p.backend,
            str(p.one.state_bits if p.one and p.one.state_bits else "-"),
            str(p.inter.state_bits if p.inter and p.inter.state_bits else "-"),
            _common.fmt_ratio(p.bits_ratio), _cell(p.one), _cell(p.inter),
            _common.fmt_ratio(p.time_ratio), f"{ans(p.one)} / {ans(p.inter)}"]) + " |")
    return "\n".join(lines) + "\n"


def _span(values: Sequence[float]) -> str:
    values = sorted(values)
    if len(values) == 1:
        return f"{values[0]:.3g}"
    if f"{values[0]:.3g}" == f"{values[-1]:.3g}":
        return f"{values[0]:.3g} (all {len(values)} instances)"
    return (f"{values[0]:.3g} to {values[-1]:.3g} (median {statistics.median(values):.3g}, "
            f"{len(values)} instances)")


def summarize(ps: Sequence[Pair], results: dict[tuple, Row], timeout: float) -> list[str]:
    """Sentences that answer Section IV-B from the data."""
    out: list[str] = []
    done = [p for p in ps if p.both_done]
    if not done:
        return ["No instance was solved under both motion encodings within the time limit, so "
                "no ratio can be given."]
    by_enc: dict[tuple[str, str], list[Pair]] = defaultdict(list)
    for p in done:
        by_enc[(p.backend, p.regions)].append(p)
    for (backend, regions), group in sorted(by_enc.items()):
        ratios = [p.time_ratio for p in group if p.time_ratio is not None]
        if not ratios:
            continue
        text = (f"{backend}, {regions} regions: interleaved takes {_span(ratios)} times as long "
                f"as one robot at a time")
        trends = []
        for k in sorted({p.instance.robots for p in group}):
            seq = [p for p in group if p.instance.robots == k and p.time_ratio is not None
                   and not p.instance.sensors]
            if len(seq) >= 2:
                trends.append(f"{k} robots: {seq[0].time_ratio:.3g} on {seq[0].instance.grid} "
                              f"to {seq[-1].time_ratio:.3g} on {seq[-1].instance.grid}")
            elif len(seq) == 1:
                trends.append(f"{k} robots: {seq[0].time_ratio:.3g} on {seq[0].instance.grid} "
                              f"only")
        if trends:
            text += "; by grid size, " + "; ".join(trends)
        out.append(text + ".")
    for regions in sorted({p.regions for p in ps}):
        bits = [p.bits_ratio for p in ps if p.regions == regions and p.bits_ratio is not None]
        if bits:
            out.append(f"State bits, {regions} regions: the interleaved game has {_span(bits)} "
                       f"times the bits of the one-at-a-time game (one more region variable per "
                       f"robot: the sensed completion c_i beside the activation a_i).")
    states = [p.states_ratio() for p in ps if p.backend == "explicit" and p.states_ratio()]
    if states:
        out.append(f"Reachable states (counted by the explicit back end): interleaved has "
                   f"{_span(states)} times as many.")
    reach = _reach(results)
    if reach:
        out.append(f"Largest game finished within {timeout:g} s, in state bits: "
                   + "; ".join(reach) + ".")
    answers = defaultdict(set)
    for r in results.values():
        if r.realizable is not None:
            answers[r.encoding].add(r.realizable)
    words = {frozenset({True}): "realizable", frozenset({False}): "unrealizable"}
    out.append("Answers: " + "; ".join(
        f"every finished {m} run is {words.get(frozenset(a), 'realizable or unrealizable')}"
        for m, a in sorted(answers.items())) + ".")
    return out


def _reach(results: dict[tuple, Row]) -> list[str]:
    """Per back end and encoding, the finished game with the most state bits."""
    best: dict[tuple[str, str, str], tuple] = {}
    for (i, _, _, _), r in results.items():
        if r.realizable is None or r.state_bits is None:
            continue
        key = (r.backend, r.encoding, r.region_encoding)
        size = (r.state_bits, i.robots, i.rows * i.cols)
        if key not in best or size > best[key][0]:
            best[key] = (size, i)
    return [f"{b} {m} {reg}: {size[0]} bits ({i.robots} robots on {i.grid})"
            for (b, m, reg), (size, i) in sorted(best.items())]


def plot(results: dict[tuple, Row], path, timeout: float) -> None:
    """Solve time against state bits, a panel per number of robots."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = list(results.values())
    ks = sorted({i.robots for i, _, _, _ in results})
    fig, axes = plt.subplots(1, len(ks), figsize=(5.5 * len(ks), 4.5), squeeze=False,
                             sharey=True)
    colors = {b: f"C{n}" for n, b in enumerate(sorted({r.backend for r in rows}))}
    styles = {ONE: "--", INTER: "-"}
    markers = {"binary": "o", "onehot": "s"}
    for ax, k in zip(axes[0], ks):
        lines: dict[tuple, list[tuple[int, float]]] = defaultdict(list)
        for (i, _, _, _), r in results.items():
            if i.robots == k and r.seconds is not None and r.realizable is not None:
                lines[(r.backend, r.encoding, r.region_encoding)].append((r.state_bits,
                                                                          r.seconds))
        for (b, m, reg), pts in sorted(lines.items()):
            pts.sort()
            ax.plot([p[0] for p in pts], [p[1] for p in pts], linestyle=styles.get(m, ":"),
                    marker=markers.get(reg, "x"), color=colors[b], label=f"{b}, {m}, {reg}")
        ax.axhline(timeout, color="grey", linewidth=0.8, linestyle=":")
        ax.set_yscale("log")
        ax.set_xlabel("state bits")
        ax.set_title(f"{k} robots (patrol)")
        ax.grid(True, which="both", alpha=0.3)
    axes[0][0].set_ylabel("solve time [s] (dotted: time limit)")
    handles, labels = [], []
    for ax in axes[0]:
        for h, lab in zip(*ax.get_legend_handles_labels()):
            if lab not in labels:
                handles.append(h)
                labels.append(lab)
    fig.legend(handles, labels, loc="center left", bbox_to_anchor=(1.0, 0.5),
               fontsize="small", frameon=False)
    fig.tight_layout()
    fig.savefig(path, dpi=120, bbox_inches="tight")
    plt.close(fig)


# ---------------------------------------------------------------------------- main


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--min-robots", type=int, default=2, metavar="K")
    p.add_argument("--max-robots", type=int, default=4, metavar="K", help="default 4")
    p.add_argument("--max-grid", type=_grid, default=(6, 6), metavar="RxC",
                   help="largest grid (default 6x6); the grids are " +
                        ", ".join(f"{r}x{c}" for r, c in GRIDS))
    p.add_argument("--fairness", choices=FAIRNESS, default="per-robot",
                   help="interleaved: the form of the completion-fairness assumption (default "
                        "per-robot; another form writes scaling_FORM.*)")
    p.add_argument("--sensors", choices=("no", "yes", "both"), default="no",
                   help="an alarm sensor and a beacon per robot (default no)")
    p.add_argument("--solvers", nargs="+", default=list(SOLVERS), metavar="SOLVER",
                   choices=list(BACKENDS),
                   help=f"back ends (default: {' '.join(SOLVERS)}; any of "
                        f"{', '.join(BACKENDS)})")
    p.add_argument("--encodings", nargs="+", choices=MOTIONS, default=list(MOTIONS))
    p.add_argument("--region-encodings", nargs="+", choices=ENCODINGS, default=list(ENCODINGS))
    p.add_argument("--timeout", type=float, default=60.0, metavar="S",
                   help="seconds per run (default 60)")
    p.add_argument("--verify-timeout", type=float, default=30.0, metavar="S",
                   help="seconds to verify each controller (default 30; not part of the time)")
    p.add_argument("--no-verify", action="store_true")
    p.add_argument("--realizability-only", action="store_true",
                   help="time the winning region only, no controller")
    p.add_argument("--memory-mb", type=int, default=4096, metavar="M")
    p.add_argument("--out", metavar="DIR", help="output folder (default experiments/results)")
    p.add_argument("--no-progress", action="store_true")
    _common.add_sweep_arguments(p)
    p.add_argument("--rerender", action="store_true",
                   help="run nothing: rebuild scaling.md and scaling.png from the scaling.csv "
                        "in the output folder (give the --timeout it ran with)")
    return p


def sweep(args: argparse.Namespace, solvers: Sequence[str], results: Path) -> dict[tuple, Row]:
    """Run every cell of the sweep (skipping after failures); rows by (instance, motion, ...)."""
    sensors = {"no": [False], "yes": [True], "both": [False, True]}[args.sensors]
    todo = instances(args.min_robots, args.max_robots, *args.max_grid, sensors)
    limits = Limits(timeout=args.timeout, verify_timeout=args.verify_timeout,
                    memory_mb=args.memory_mb, verify=not args.no_verify,
                    strategy=not args.realizability_only)
    load = LoadOptions(fairness=args.fairness)
    cells = [(i, m, reg, b) for i in todo for m in args.encodings for reg in args.region_encodings
             for b in solvers]
    jobs: list[Job] = []
    last: dict[tuple, tuple[int, str]] = {}  # a line of the sweep -> its latest job, grid
    specs = {i: i.spec() for i in todo}
    for inst, motion, regions, backend in cells:
        line = (inst.robots, inst.sensors, motion, regions, backend)
        before = last.get(line)
        jobs.append(Job(Run(specs[inst], motion, regions, backend, load),
                        after=before[0] if before else None,
                        skip_if=give_up_after(BLOCKING, before[1]) if before else None))
        last[line] = (len(jobs) - 1, inst.grid)
    rows = _common.sweep(args, jobs, limits, results, "scaling")
    return dict(zip(cells, rows))


_LABEL = re.compile(r"^patrol-(\d+)r-(\d+)x(\d+)(-sensors)?$")


def results_from_csv(path) -> dict[tuple, Row]:
    """The rows of an earlier run's scaling.csv, keyed as :func:`sweep` keys them."""
    out: dict[tuple, Row] = {}
    for row in from_csv(Path(path).read_text()):
        m = _LABEL.match(row.spec)
        if not m:
            continue
        inst = Instance(int(m.group(1)), int(m.group(2)), int(m.group(3)), bool(m.group(4)))
        out[(inst, row.encoding, row.region_encoding, row.backend)] = row
    return out


def write(results: dict[tuple, Row], out: Path, timeout: float, head: str,
          name: str = "scaling") -> list[str]:
    """NAME.md and .png from the rows (NAME.csv is the sweep's); returns the sentences."""
    rows = list(results.values())
    ps = pairs(results)
    sentences = summarize(ps, results, timeout)
    text = head + "## Cost of interleaving\n\n" + cost_table(ps) + "\n"
    text += "\n".join(f"- {s}" for s in sentences) + "\n\n"
    text += "![solve time against state bits](scaling.png)\n\n## Every run\n\n"
    text += to_markdown(rows)
    text = text.replace("](scaling.png)", f"]({name}.png)")
    (out / f"{name}.md").write_text(text)
    plot(results, out / f"{name}.png", timeout)
    return sentences


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    from mrsynth.comparison import backends

    out = _common.out_dir(args.out)
    name = "scaling" + (f"_{args.fairness}" if args.fairness != "per-robot" else "")
    if args.rerender:
        results = results_from_csv(out / f"{name}.csv")
        old = (out / f"{name}.md").read_text() if (out / f"{name}.md").exists() else ""
        head = old.split("## Cost of interleaving")[0] if old else ""
        note = (f"Tables, sentences and plot re-rendered from {name}.csv by "
                f"`python experiments/scaling.py --rerender` on {_common.machine()['date']}; "
                f"the runs are those above.\n\n")
        head = head.split("Tables, sentences and plot re-rendered")[0] + note
    else:
        solvers = []
        for solver in args.solvers:
            reason = backends.unavailable_reason(solver)
            if reason:
                print(f"{solver}: {reason}, skipped")
            else:
                solvers.append(solver)
        results = sweep(args, solvers, out / f"{name}.csv")
        command = _common.command_line("scaling.py", argv)
        head = _common.header(
            "What interleaved motion costs: patrol scaling (Section IV-B)", command,
            [f"Patrol family, {args.min_robots}..{args.max_robots} robots, grids up to "
             f"{args.max_grid[0]}x{args.max_grid[1]}, sensors: {args.sensors}, {args.fairness} "
             f"completion fairness; back ends "
             f"{', '.join(solvers)}; time limit {args.timeout:g} s per run (a back end skips "
             f"the larger grids once it ran out of time, memory or size), memory limit "
             f"{args.memory_mb} MiB; seconds are the solver's own time"
             + (" for the winning region only" if args.realizability_only else
                " (winning region and controller)") + f"; {_common.sweep_words(args)}.", ""])
    sentences = write(results, out, args.timeout, head, name)
    print("\n".join(sentences))
    print(f"written: {out / (name + '.md')}, {out / (name + '.csv')}, {out / (name + '.png')}")
    status = 0
    for d in disagreements(list(results.values())):
        print(str(d), file=sys.stderr)
        status = 3
    return status


if __name__ == "__main__":
    sys.exit(main())
