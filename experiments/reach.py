"""How far each tool goes: the largest interleaved team and grid (per-region fairness) decided
within a time limit, by mrsynth, slugs and omega on the same games.

The patrol family (robots from the corners, each patrolling a diagonal; interleaved motion,
one completion-fairness goal per robot and region) is climbed in order of size; each tool
climbs on its own and stops at its first row past the limit (a larger game is not tried once a
smaller one overran).  Every run is its own process, one at a time, through
:mod:`heuristics`'s runner: ``final`` is what ``mrsynth synth --realizability`` runs (auto's
back end), ``slugs`` is ``slugs --fixedPointRecycling`` on the bit-level game mrsynth writes
(set ``SLUGS`` to its binary), ``omega`` is omega's GR(1) solver on the same bits.  Seconds: the
solve, the game built before the clock starts (slugs: its own run; omega: translation and solve);
``wall``: the whole process, construction and start-up included.

Usage: ``python experiments/reach.py [--timeout 600] [--tools final slugs omega]``; writes
``experiments/results/reach.md``.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _common import RESULTS, command_line, header  # noqa: E402
from heuristics import run_isolated  # noqa: E402

#: (robots, grid) in the order climbed: each step adds a robot or grows the grid
LADDER = ((3, "2x3"), (3, "3x3"), (3, "4x4"), (4, "3x3"), (4, "4x4"), (5, "3x3"), (5, "4x4"),
          (6, "3x3"))
TOOLS = ("final", "slugs", "omega")
NAMES = {"final": "mrsynth (auto, --realizability)", "slugs": "slugs --fixedPointRecycling",
         "omega": "omega"}


def climb(tool: str, timeout: float, ladder=LADDER) -> list[dict]:
    """The rows of ``tool`` up the ladder, stopping after its first row that did not decide."""
    rows = []
    for k, grid in ladder:
        game = (f"patrol-{k}r-{grid}", f"patrol:{k}:{grid}", "interleaved", "per-region")
        load = os.getloadavg()[0]
        start = time.monotonic()
        got = run_isolated(game, tool, timeout)
        got.update(game=game[0], wall=time.monotonic() - start, load=load)
        rows.append(got)
        print(tool, got, file=sys.stderr, flush=True)
        if got["status"] not in ("realizable", "unrealizable"):
            break
    return rows


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--timeout", type=float, default=600.0, help="seconds per run")
    parser.add_argument("--tools", nargs="+", choices=TOOLS, default=list(TOOLS))
    parser.add_argument("--start", type=int, default=0,
                        help="first rung of the ladder to try (0: 3 robots on 2x3)")
    parser.add_argument("--out", type=Path, default=RESULTS)
    args = parser.parse_args(argv)
    if "slugs" in args.tools and not os.environ.get("SLUGS"):
        parser.error("slugs: set SLUGS to its binary, or leave slugs out of --tools")
    ladder = LADDER[args.start:]
    lines = [header("How far each tool goes: interleaved patrols, per-region fairness",
                    command_line("reach.py", argv)),
             f"Each tool climbs the ladder alone and stops at its first row past {args.timeout:g} s; "
             "one run per cell, each its own process, one at a time, nothing else running.  "
             "`seconds`: the solve (game built before); `wall`: the process; `load`: the 1-minute "
             "load average before the run.", ""]
    summary = []
    table = ["| tool | game | answer | seconds | wall | load |", "|---|---|---|---|---|---|"]
    for tool in args.tools:
        rows = climb(tool, args.timeout, ladder)
        decided = [r for r in rows if r["status"] in ("realizable", "unrealizable")]
        for r in rows:
            seconds = f"{r['seconds']:.1f}" if "seconds" in r and r["status"] != "timeout" else "-"
            table.append(f"| {NAMES[tool]} | {r['game']} | {r['status']} | {seconds} | "
                         f"{r['wall']:.1f} | {r['load']:.1f} |")
        largest = decided[-1]["game"] if decided else "none of the ladder"
        summary.append(f"- {NAMES[tool]}: largest decided within {args.timeout:g} s: **{largest}**"
                       + (f"; next row {rows[-1]['game']}: {rows[-1]['status']}"
                          if len(rows) > len(decided) else "; the whole ladder decided"))
    lines += summary + [""] + table
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "reach.md").write_text("\n".join(lines) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
