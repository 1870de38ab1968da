"""The paper's realizability table: Examples 1 and 2, one robot at a time and interleaved.

Raman & Kress-Gazit (ICRA 2014), Section V: Example 2 cannot be realized when robots move one at
a time (the environment toggles glass every step, so robot 1 must move every step and robot 2
never may), and can be with interleaved motion; Example 1 can be either way, and the paper's
slugs automaton for it (interleaved) has 204 states.  This script solves both examples under
both motion encodings, both region encodings and every back end (each run in a process of its
own, with a time limit), verifies every strategy and counterstrategy, and writes

* ``experiments/results/realizability.md``: the table, and sentences computed from its rows;
* ``experiments/results/realizability.csv``: every row with all its figures and its provenance,
  appended as the runs finish (a sweep, :mod:`mrsynth.comparison.sweep`: ``--workers``,
  ``--scheduler``, ``--resume``).

Run ``python experiments/realizability_table.py`` (``--help`` for the options).  Exit status 3
when back ends or region encodings disagree, 4 when a controller fails verification.
"""

from __future__ import annotations

import argparse
import sys
from collections import defaultdict
from typing import Sequence

import _common

from mrsynth.comparison import Limits, Spec, disagreements, plan, to_markdown
from mrsynth.comparison.backends import BACKENDS
from mrsynth.comparison.rows import Row, verification_failures
from mrsynth.comparison.sweep import Job
from mrsynth.encodings import MOTIONS
from mrsynth.solvers import SOLVERS

#: the paper's strategy size for Example 1, interleaved, with slugs
PAPER_EXAMPLE1_STATES = 204

EXAMPLES = {"example1": "Example 1", "example2": "Example 2"}
MOTION_WORDS = {"one-at-a-time": "one robot at a time", "interleaved": "with interleaved motion"}


def _answer_word(answers: set[bool]) -> str:
    if answers == {True}:
        return "realizable"
    if answers == {False}:
        return "unrealizable"
    return "answered inconsistently (realizable and unrealizable)"


def summarize(rows: Sequence[Row]) -> list[str]:
    """Sentences that say what the table shows, computed from its rows."""
    out: list[str] = []
    by: dict[tuple[str, str], list[Row]] = defaultdict(list)
    for r in rows:
        by[(r.spec, r.encoding)].append(r)
    for spec in dict.fromkeys(r.spec for r in rows):
        name = next((v for k, v in EXAMPLES.items() if k in spec), spec)
        parts = []
        for motion in MOTIONS[::-1]:
            group = by.get((spec, motion), [])
            if not group:
                continue
            answered = [r for r in group if r.realizable is not None]
            answers = {r.realizable for r in answered}
            backends = sorted({r.backend for r in answered})
            regions = sorted({r.region_encoding for r in answered})
            text = (f"{_answer_word(answers)} {MOTION_WORDS.get(motion, motion)} "
                    f"({len(answered)} of {len(group)} runs answered, by "
                    f"{', '.join(backends) or 'no back end'} in "
                    f"{' and '.join(regions) or 'no'} region encoding"
                    f"{'s' if len(regions) > 1 else ''})") if answered else \
                f"not decided {MOTION_WORDS.get(motion, motion)} (no run finished)"
            parts.append(text)
        out.append(f"{name} is " + "; and ".join(parts) + ".")
    checked = [r for r in rows if r.verified is not None]
    ok = [r for r in checked if r.verified is True]
    out.append(f"{len(ok)} of {len(checked)} controllers checked by the independent verifier "
               f"hold" + (f"; {len(checked) - len(ok)} did not finish or failed"
                          if len(ok) < len(checked) else "") + ".")
    ex1 = [r for r in rows if "example1" in r.spec and r.encoding == "interleaved"
           and r.strategy_kind == "strategy"]
    if ex1:
        sizes = sorted(r.strategy_states for r in ex1)
        smallest = min(ex1, key=lambda r: r.strategy_states)
        before = sorted(r.stats.get("strategy_states_unminimized", r.strategy_states) for r in ex1)
        out.append(f"Example 1's interleaved strategies have {sizes[0]} to {sizes[-1]} states "
                   f"after minimisation ({before[0]} to {before[-1]} as extracted; smallest: "
                   f"{smallest.backend}, {smallest.region_encoding} regions), against "
                   f"{PAPER_EXAMPLE1_STATES} in the paper's slugs automaton: "
                   f"{sizes[0] / PAPER_EXAMPLE1_STATES:.1f} to "
                   f"{sizes[-1] / PAPER_EXAMPLE1_STATES:.1f} times as many (a size depends on "
                   "the back end's winning region and its choice of replies).")
    one = [r for r in rows if "example1" in r.spec and r.encoding == "one-at-a-time"
           and r.strategy_kind == "strategy"]
    if one:
        sizes = sorted(r.strategy_states for r in one)
        out.append(f"One robot at a time, Example 1's strategies have {sizes[0]} to "
                   f"{sizes[-1]} states.")
    fails = disagreements(rows)
    if fails:
        out.append("DISAGREEMENTS: " + "; ".join(str(d) for d in fails) + ".")
    return out


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--examples", nargs="+", choices=list(EXAMPLES), default=list(EXAMPLES))
    p.add_argument("--solvers", nargs="+", default=list(SOLVERS), metavar="SOLVER",
                   choices=list(BACKENDS),
                   help=f"back ends (default: {' '.join(SOLVERS)}; any of {', '.join(BACKENDS)})")
    _common.add_run_options(p, timeout=300.0)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    specs = [Spec(label=f"examples/{name}.yaml", path=str(_common.EXAMPLES / f"{name}.yaml"))
             for name in args.examples]
    runs = plan(specs, motions=args.encodings, region_encodings=args.region_encodings,
                backends=args.solvers)
    out = _common.out_dir(args.out)
    rows = _common.sweep(args, [Job(r) for r in runs],
                         Limits(timeout=args.timeout, memory_mb=args.memory_mb),
                         out / "realizability.csv", "realizability")
    command = _common.command_line("realizability_table.py", argv)
    text = _common.header(
        "Realizability of the paper's examples", command,
        [f"Every run in a process of its own ({_common.sweep_words(args)}), time limit "
         f"{args.timeout:g} s, memory limit "
         f"{args.memory_mb} MiB; seconds are the solver's own time (fixpoint and controller).  "
         "`(counter)` marks a counterstrategy.", ""])
    text += to_markdown(rows) + "\n" + "\n\n".join(summarize(rows)) + "\n"
    (out / "realizability.md").write_text(text)
    print(text)
    print(f"written: {out / 'realizability.md'}, {out / 'realizability.csv'}")
    status = 0
    for r in verification_failures(rows):
        print(f"VERIFICATION FAILED: {r.spec} {r.encoding} {r.region_encoding} {r.backend}: "
              f"{r.message}", file=sys.stderr)
        status = 4
    for d in disagreements(rows):
        print(str(d), file=sys.stderr)
        status = 3
    return status


if __name__ == "__main__":
    sys.exit(main())
