"""How well ``--solver auto`` picks: its choice beside the explicit and bdd back ends' times.

Reads the runs file of a back-end benchmark (``benchmark_backends.py``; the default is the one
with the paper's per-region fairness) that timed ``explicit``, ``bdd`` and ``auto`` side by side,
and writes ``auto_rule.md``: per instance, the number of transitions the explicit back end listed
(``auto`` lists a game explicitly when it has at most
:data:`mrsynth.solvers.auto.EXPLICIT_TRANSITIONS`), the back end ``auto`` picked, the three
median times and the ratio of ``auto``'s median to the faster of the two others (1.0: the right
pick at no cost).  Nothing is run: this only re-reads the benchmark.

Run ``python experiments/benchmark_backends.py --solvers explicit bdd auto --fairness per-region
--workers 0`` first, then ``python experiments/auto_rule.py``.
"""

from __future__ import annotations

import argparse
import csv
import json
import statistics
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _common import RESULTS, command_line, fmt_ratio, fmt_seconds, header  # noqa: E402

from mrsynth.solvers.auto import (EXPLICIT_LISTING_WORK, EXPLICIT_TRANSITIONS,  # noqa: E402
                                  SPARSE_FRACTION, SPARSE_LISTING_WORK, SPARSE_TRANSITIONS)

SOLVED = ("realizable", "unrealizable")


def _label(row: dict) -> str:
    spec = row["spec"]
    name = Path(spec).stem if spec.endswith((".yaml", ".structuredslugs", ".slugsin")) else spec
    return f"{name} {row['encoding']}"


def collect(path: Path) -> dict[str, dict]:
    """Per instance: the median time of each back end and what auto chose."""
    out: dict[str, dict] = {}
    for row in csv.DictReader(path.open()):
        case = out.setdefault(_label(row), {"times": {}, "transitions": None, "pick": None,
                                            "bits": None})
        if row.get("state_bits"):
            case["bits"] = int(row["state_bits"])
        if row["status"] not in SOLVED or row["verified"] != "True":
            continue
        seconds = float(row["seconds"]) + float(row["verify_seconds"] or 0.0)
        case["times"].setdefault(row["backend"], []).append(seconds)
        stats = json.loads(row["stats"] or "{}")
        if row["backend"] == "explicit" and "transitions" in stats:
            case["transitions"] = stats["transitions"]
        if row["backend"] == "auto" and "auto" in stats:
            case["pick"] = stats["auto"]["solver"]
    return out


def table(cases: dict[str, dict]) -> tuple[str, list[str]]:
    lines = ["| instance | transitions | auto picked | explicit s | bdd s | auto s | "
             "auto / faster of the two | the rule now picks | its pick / faster |",
             "|---|---|---|---|---|---|---|---|---|"]
    now_ratios = []
    totals = {"explicit": 0.0, "bdd": 0.0, "auto": 0.0, "best": 0.0}
    ratios, counted = [], 0
    for label, case in cases.items():
        med = {b: statistics.median(ts) for b, ts in case["times"].items()}
        best = min((med[b] for b in ("explicit", "bdd") if b in med), default=None)
        ratio = med["auto"] / best if best and "auto" in med else None
        if ratio is not None:
            ratios.append(ratio)
        if all(b in med for b in ("explicit", "bdd", "auto")):
            counted += 1
            for b in ("explicit", "bdd", "auto"):
                totals[b] += med[b]
            totals["best"] += best
        tr = case["transitions"]
        now = rule_pick(tr, case["bits"]) if case["pick"] else None
        now_ratio = med[now] / best if now in med and best else None
        if now_ratio is not None:
            now_ratios.append(now_ratio)
        lines.append(f"| {label} | {'-' if tr is None else f'{tr:,}'} | {case['pick'] or '-'} | "
                     f"{fmt_seconds(med.get('explicit'))} | {fmt_seconds(med.get('bdd'))} | "
                     f"{fmt_seconds(med.get('auto'))} | {fmt_ratio(ratio)} | {now or '-'} | "
                     f"{fmt_ratio(now_ratio)} |")
    words = []
    if counted:
        words.append(f"Over the {counted} instances all three finished: explicit "
                     f"{totals['explicit']:.1f} s, bdd {totals['bdd']:.1f} s, auto "
                     f"{totals['auto']:.1f} s, the faster of explicit and bdd on each "
                     f"{totals['best']:.1f} s.")
    if ratios:
        words.append(f"auto / faster of the two: median {statistics.median(ratios):.2f}, worst "
                     f"{max(ratios):.2f} ({len(ratios)} instances).")
    if now_ratios:
        words.append(f"The rule now, on the same times (its pick's median over the faster of the "
                     f"two; no new runs): median {statistics.median(now_ratios):.2f}, worst "
                     f"{max(now_ratios):.2f} ({len(now_ratios)} instances).")
    return "\n".join(lines) + "\n", words


def rule_pick(transitions: int | None, bits: int | None) -> str:
    """What :func:`mrsynth.solvers.auto.choose_backend` picks from the counts (transitions, bits;
    the listing-work limits aside): explicit for small or sparse games, bdd otherwise."""
    if transitions is None or bits is None:
        return "bdd"
    sparse = min(SPARSE_TRANSITIONS, int(SPARSE_FRACTION * 2 ** bits))
    return "explicit" if transitions <= max(EXPLICIT_TRANSITIONS, sparse) else "bdd"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--runs", type=Path, default=RESULTS / "benchmark_backends_per-region_runs.csv",
                   help="the benchmark's runs file (default: %(default)s)")
    p.add_argument("--out", type=Path, default=RESULTS / "auto_rule.md")
    args = p.parse_args(argv)
    if not args.runs.exists():
        p.error(f"{args.runs}: no such runs file; run benchmark_backends.py first")
    cases = collect(args.runs)
    body, words = table(cases)
    text = header("How auto picks a back end", command_line("auto_rule.py", argv), [
        f"Read from `{args.runs.name}`.  auto lists a game with the explicit back end when it "
        f"has at most {EXPLICIT_TRANSITIONS:,} transitions and listing it evaluates at most "
        f"{EXPLICIT_LISTING_WORK:,} formula nodes, or when it is sparse: at most "
        f"{SPARSE_TRANSITIONS:,} transitions and 1/{round(1 / SPARSE_FRACTION)} of 2^bits (listing "
        f"work at most {SPARSE_LISTING_WORK:,}); it takes bdd otherwise.  'auto picked' is what "
        "auto picked in the benchmark's runs, 'the rule now picks' what the present rule picks "
        "from the same counts.  Seconds: median of the benchmark's repeats, realizability, "
        "strategy and verification.", ""])
    args.out.write_text(text + body + "\n" + "\n".join(words) + "\n")
    print("\n".join(words))
    print(f"written: {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
