"""The controller's extraction on the bdd back end, before and after, on the benchmark game.

Runs ``mrsynth synth SPEC --solver bdd --json`` (default ``--controller auto``) on each game
with two source trees, interleaved run by run (A, B, A, B, ...), each run a process of its own,
and reports the medians of the phases the JSON's ``timings`` give (fixpoint, extraction,
minimisation, verification, solve) with the ratios B/A, and what the runs chose (``controller``,
``controller_reason``, the states before and after minimisation).  The trees are given as
``--tree NAME=SRC_DIR`` (a directory holding the ``mrsynth`` package, put first on
``PYTHONPATH``); the first is the reference of the ratios.

Games: the paper's Example 1 interleaved (``examples/example1.yaml``, its default fairness) and
3 robots on 3x3, interleaved, per-region fairness (the benchmark of issue 25, written by
:func:`frontier.patrol_yaml`).

Writes ``experiments/results/extraction_speed.md`` (``--out``).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import EXAMPLES, RESULTS, ROOT, command_line, fmt_ratio, fmt_seconds, header  # noqa: E402
from frontier import patrol_yaml  # noqa: E402

PHASES = ("fixpoint", "extraction", "minimisation", "verification", "solve")


def games(workdir: Path) -> list[tuple[str, Path, list[str]]]:
    """``(name, spec, extra synth arguments)`` of the games measured."""
    p3 = workdir / "p3r3x3.yaml"
    p3.write_text(patrol_yaml(3, 3, 3))
    return [("Example 1 interleaved", EXAMPLES / "example1.yaml", []),
            ("3 robots 3x3 interleaved, per-region", p3, ["--fairness", "per-region"])]


def run_once(src: str, spec: Path, extra: list[str], timeout: float) -> dict | None:
    """One ``synth --json`` run with ``src`` first on the path; ``None`` past ``timeout``."""
    env = dict(os.environ, PYTHONPATH=src)
    try:
        done = subprocess.run([sys.executable, "-m", "mrsynth.cli", "synth", str(spec),
                               "--solver", "bdd", "--json", *extra], capture_output=True,
                              text=True, env=env, cwd=ROOT, timeout=timeout)
    except subprocess.TimeoutExpired:
        return None
    if not done.stdout.strip():
        raise RuntimeError(f"synth failed with {src}: {done.stderr[-2000:]}")
    return json.loads(done.stdout)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tree", action="append", required=True, metavar="NAME=SRC_DIR",
                    help="a source tree to run (two or more; the first is the reference)")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--timeout", type=float, default=1800.0)
    ap.add_argument("--only", choices=("benchmark", "example1"), default=None)
    ap.add_argument("--out", default=str(RESULTS / "extraction_speed.md"))
    args = ap.parse_args(argv)
    trees = [t.split("=", 1) for t in args.tree]
    with tempfile.TemporaryDirectory() as tmp:
        chosen = games(Path(tmp))
        if args.only == "example1":
            chosen = chosen[:1]
        elif args.only == "benchmark":
            chosen = chosen[1:]
        rows = []
        for name, spec, extra in chosen:
            runs: dict[str, list[dict]] = {t: [] for t, _ in trees}
            for _ in range(args.repeats):
                for tree, src in trees:
                    record = run_once(src, spec, extra, args.timeout)
                    if record is not None:
                        runs[tree].append(record)
                    print(f"{name} / {tree}: "
                          f"{record['timings'] if record else 'timeout'}", file=sys.stderr)
            rows.append((name, runs))
            write_table(rows, trees, args.out, argv)   # after each game: partial results kept
    return 0


def write_table(rows: list[tuple[str, dict[str, list[dict]]]], trees: list[list[str]], out: str,
                argv: list[str] | None) -> None:
    """Write (and print) the Markdown table of the games measured so far."""
    ref = trees[0][0]
    lines = ["| game | tree | runs | " + " | ".join(PHASES) + " | controller | states "
             "(minimised / built) | controller_reason |",
             "|---|---|---|" + "---|" * len(PHASES) + "---|---|---|"]
    medians: dict[tuple[str, str], dict[str, float]] = {}
    for name, runs in rows:
        for tree, _ in trees:
            got = runs[tree]
            med = {p: statistics.median(r["timings"].get(p, 0.0) for r in got) for p in PHASES} \
                if got else {}
            medians[(name, tree)] = med
            last = got[-1] if got else {}
            cells = [fmt_seconds(med.get(p)) if got else "timeout" for p in PHASES]
            states = (f"{last.get('strategy_states')} / {last.get('strategy_states_unminimized')}"
                      if last.get("strategy_states") is not None else "-")
            lines.append(f"| {name} | {tree} | {len(got)} | " + " | ".join(cells) +
                         f" | {last.get('controller', '-')} | {states} | "
                         f"{last.get('controller_reason', '-')} |")
        for tree, _ in trees[1:]:
            a, b = medians[(name, ref)], medians[(name, tree)]
            cells = [fmt_ratio(b[p] / a[p]) if a.get(p) and b.get(p) else "-" for p in PHASES]
            lines.append(f"| {name} | {tree}/{ref} | | " + " | ".join(cells) + " | | | |")
    text = header("Extraction on the bdd back end, before and after",
                  command_line("extraction_speed.py", argv),
                  ["Each cell: the median over the runs of the phase's seconds from "
                   "`synth --json` (`timings`); runs interleaved tree by tree; ratio rows: "
                   "the tree's median over the reference's.", ""])
    Path(out).write_text(text + "\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    raise SystemExit(main())
