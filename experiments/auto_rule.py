"""How well ``--solver auto`` picks: every back end and ``auto`` per game, to the answer and to a
verified controller, and auto's ratio to the fastest.

Two modes per game, as ``mrsynth synth`` runs them: ``answer`` (``--realizability``: the fixpoint
only, ``synthesize(strategy=False)``) and ``controller`` (the strategy or counterstrategy,
minimised, then checked by the independent verifier; the time is synthesis plus verification).
``auto`` is told which (:func:`mrsynth.solvers.auto.build`'s ``strategy``), and its rule counts
the game (transitions listed, state bits) and that, never the clock.  Each run is a process of
its own (the game built before the clock starts; the libraries a back end loads, dd.cudd or
oxidd, load on the clock, as they do for a user) under a time limit; the back ends are
interleaved in each round; a back end that overran the limit on a game is not run again there,
and one that took over :data:`ONE_TIMING` seconds is timed once.  The table gives the medians
and ``auto / fastest`` (fastest: the least median of explicit, bdd and oxidd).

The runs are kept in ``auto_rule_runs.json`` (``--solvers auto`` re-runs auto alone against the
kept runs of the others).  Usage: ``python experiments/auto_rule.py [--runs 3] [--timeout 60]
[--match TEXT] [--modes answer controller] [--solvers explicit bdd oxidd auto]``; writes
``experiments/results/auto_rule.md``.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _common import EXAMPLES, RESULTS, command_line, fmt_ratio, fmt_seconds, header  # noqa: E402

#: (label, spec, motion, fairness, modes): the back-end benchmark's games
#: (``benchmark_backends.py --fairness per-region``) and the 3-robot patrols
GAMES = tuple(
    [(f"{name} {motion}", str(EXAMPLES / f"{name}.yaml"), motion, "per-robot",
      ("answer", "controller"))
     for name in ("example1", "example2") for motion in ("one-at-a-time", "interleaved")]
    + [(f"patrol-{k}r-{grid} per-region", f"patrol:{k}:{grid}", "interleaved", "per-region",
        ("answer", "controller"))
       for k, grid in ((2, "2x2"), (2, "2x3"), (2, "3x3"), (2, "3x4"), (2, "4x4"), (2, "4x5"),
                       (3, "2x2"), (3, "2x3"), (4, "2x3"))]
    + [(f"patrol-3r-{grid} {fairness}", f"patrol:3:{grid}", "interleaved", fairness, modes)
       for grid, modes in (("3x3", ("answer", "controller")), ("3x4", ("answer",)),
                           ("4x4", ("answer",)))
       for fairness in ("per-robot", "per-region")])
SOLVERS = ("explicit", "bdd", "oxidd", "auto")
MODES = ("answer", "controller")
#: a run longer than this many seconds is not repeated
ONE_TIMING = 20.0


def child(spec: str, motion: str, fairness: str, solver: str, mode: str) -> dict:
    """One run in this process (the game built before the clock starts)."""
    from mrsynth.comparison.specs import Spec
    from mrsynth.solvers import synthesize
    from mrsynth.spec.loading import LoadOptions
    from mrsynth.verifier import verify

    bitgame = Spec.parse(spec).bitgame(motion, "binary", LoadOptions(fairness=fairness))
    start = time.perf_counter()
    build = mode == "controller"
    result = synthesize(bitgame, solver, strategy=build, counterstrategy=build)
    out = {"realizable": result.realizable, "bits": len(bitgame.state_bits),
           "solver": result.solver}
    if "auto" in result.stats:
        out["reason"] = result.stats["auto"]["reason"]
    if "transitions" in result.stats:
        out["transitions"] = result.stats["transitions"]
    if build:
        controller = result.strategy if result.realizable else result.counterstrategy
        out["verified"] = verify(bitgame, controller).ok
    out["seconds"] = time.perf_counter() - start
    return out


def run(spec: str, motion: str, fairness: str, solver: str, mode: str, timeout: float) -> dict:
    """:func:`child` in a fresh process; ``{"timeout": True}`` when it overran."""
    cmd = [sys.executable, __file__, "--child", json.dumps([spec, motion, fairness, solver, mode])]
    try:
        done = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout,
                              env=dict(os.environ), check=False)
    except subprocess.TimeoutExpired:
        return {"timeout": True}
    if done.returncode != 0:
        return {"error": (done.stderr.strip().splitlines() or ["?"])[-1]}
    return json.loads(done.stdout.strip().splitlines()[-1])


def measure(args: argparse.Namespace, kept: dict) -> dict:
    """Run the games; ``kept`` (runs file contents) is updated and saved after each game."""
    for label, spec, motion, fairness, modes in GAMES:
        if args.match not in label:
            continue
        for mode in modes:
            if mode not in args.modes:
                continue
            key = f"{label} | {mode}"
            got = kept.setdefault(key, {})
            for solver in args.solvers:
                got[solver] = []
            for _ in range(args.runs):
                for solver in args.solvers:
                    runs = got[solver]
                    if runs and ("seconds" not in runs[-1] or runs[-1]["seconds"] > ONE_TIMING):
                        continue
                    runs.append(run(spec, motion, fairness, solver, mode, args.timeout))
            print(key, {s: [round(r["seconds"], 2) if "seconds" in r else r
                            for r in got[s]] for s in args.solvers}, file=sys.stderr, flush=True)
            args.runs_file.write_text(json.dumps(kept, indent=1) + "\n")
    return kept


def _median(runs: list[dict]) -> float | None:
    done = [r["seconds"] for r in runs if "seconds" in r and r.get("verified", True)]
    return statistics.median(done) if done and len(done) == len(runs) else None


def _cell(runs: list[dict]) -> str:
    m = _median(runs)
    if m is not None:
        return fmt_seconds(m)
    if any(r.get("timeout") for r in runs):
        return "timeout"
    if any(r.get("verified") is False for r in runs):
        return "NOT VERIFIED"
    return "error" if runs else "-"


def table(kept: dict, timeout: float) -> tuple[list[str], list[str]]:
    """The Markdown table and the sentences under it."""
    backends = SOLVERS[:-1]
    lines = ["| game | mode | bits | transitions | answer | " + " | ".join(backends)
             + " | auto | auto picked | auto / fastest |",
             "|---|---|---|---|---|" + "---|" * (len(backends) + 3)]
    ratios: list[tuple[float, str]] = []
    missing = []
    for key, got in kept.items():
        label, mode = key.split(" | ")
        every = [r for runs in got.values() for r in runs if "realizable" in r]
        answers = {r["realizable"] for r in every}
        answer = ("DIFFER" if len(answers) > 1 else "realizable" if answers == {True}
                  else "unrealizable" if answers else "-")
        bits = next((r["bits"] for r in every), "-")
        listed = next((r["transitions"] for r in got.get("explicit", []) if "transitions" in r),
                      None)
        med = {s: _median(got.get(s, [])) for s in SOLVERS}
        done = [med[s] for s in backends if med[s] is not None]
        fastest = min(done) if done else None
        picks = sorted({r["solver"] for r in got.get("auto", []) if "solver" in r})
        ratio = med["auto"] / fastest if fastest and med["auto"] is not None else None
        if ratio is not None:
            ratios.append((ratio, key))
        elif fastest is not None:
            missing.append(key)
        lines.append(f"| {label} | {mode} | {bits} | "
                     f"{'-' if listed is None else f'{listed:,}'} | {answer} | "
                     + " | ".join(_cell(got.get(s, [])) for s in backends)
                     + f" | {_cell(got.get('auto', []))} | {', '.join(picks) or '-'} | "
                     f"{fmt_ratio(ratio)} |")
    words = []
    if ratios:
        worst, where = max(ratios)
        within = sum(r <= 1.2 for r, _ in ratios)
        verdict = "met" if within == len(ratios) and not missing else "not met"
        words.append(f"Target (auto within 1.2x of the fastest back end on every game): "
                     f"**{verdict}**: {within} of {len(ratios)} rows where auto and another back "
                     f"end finished are within 1.2x; median ratio "
                     f"{statistics.median(r for r, _ in ratios):.2f}, worst {worst:.2f} "
                     f"({where}).")
    if missing:
        words.append(f"auto gave no timing (limit {timeout:.0f} s) where another back end "
                     "did: " + "; ".join(missing) + ".")
    return lines, words


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--timeout", type=float, default=60.0)
    parser.add_argument("--match", default="")
    parser.add_argument("--modes", nargs="+", choices=MODES, default=list(MODES))
    parser.add_argument("--solvers", nargs="+", choices=SOLVERS, default=list(SOLVERS))
    parser.add_argument("--out", type=Path, default=RESULTS)
    parser.add_argument("--table-only", action="store_true",
                        help="run nothing: write the table from the kept runs")
    parser.add_argument("--child", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.child:
        print(json.dumps(child(*json.loads(args.child))))
        return 0
    args.out.mkdir(parents=True, exist_ok=True)
    args.runs_file = args.out / "auto_rule_runs.json"
    kept = json.loads(args.runs_file.read_text()) if args.runs_file.exists() else {}
    load_before = os.getloadavg()
    if not args.table_only:
        measure(args, kept)
    load_after = os.getloadavg()
    order = {f"{g[0]} | {m}": i for i, g in enumerate(GAMES) for m in MODES}
    kept = dict(sorted(kept.items(), key=lambda kv: (kv[0].split(" | ")[1],
                                                     order.get(kv[0], len(order)))))
    lines, words = table(kept, args.timeout)
    text = header("How auto picks a back end", command_line("auto_rule.py", argv), [
        f"Seconds: median of up to {args.runs} runs, each its own process, the back ends "
        f"interleaved in each round (limit {args.timeout:.0f} s a run; a back end that overran "
        f"is not run again on that game, one that took over {ONE_TIMING:.0f} s is timed once).  "
        "The game is built before the clock starts; the libraries a back end loads (dd.cudd, "
        "oxidd) load on the clock, as for a user.  "
        "`answer`: realizability only (`synth --realizability`); `controller`: the strategy or "
        "counterstrategy, minimised, plus the independent verifier.  `transitions`: what the "
        "explicit back end listed; `auto picked`: the back end auto ran; `auto / fastest`: "
        "auto's median over the least of explicit, bdd and oxidd.", ""])
    footer = ["", "Load average (1, 5, 15 min) before the runs: "
              + " ".join(f"{x:.2f}" for x in load_before) + "; after: "
              + " ".join(f"{x:.2f}" for x in load_after) + "."]
    (args.out / "auto_rule.md").write_text(text + "\n".join(lines) + "\n\n" + "\n".join(words)
                                           + "\n" + "\n".join(footer) + "\n")
    print("\n".join(words))
    return 0


if __name__ == "__main__":
    sys.exit(main())
