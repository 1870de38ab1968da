"""The oxidd back end against the bdd back end: the time to the answer and to a verified controller.

Both back ends run the same fixpoint (:mod:`mrsynth.solvers.fixpoint`) and the same extraction
(:mod:`mrsynth.solvers.extract`) with the same variable order (:mod:`mrsynth.solvers.bdd_order`);
only the BDD engine differs (CUDD through ``dd.cudd``, OxiDD's ``oxidd.bcdd`` on one thread).  Two
modes per game: ``answer`` (realizability only, ``strategy=False``) and ``controller`` (the
strategy or counterstrategy as ``mrsynth synth`` builds it, minimised, then checked by the
independent verifier; the time is synthesis plus verification).  Every run is a process of its own
under a time limit (killed when it overruns), the back ends interleaved in each round; the
table gives the medians of ``--runs`` rounds and the ratio oxidd / bdd.

Usage: ``python experiments/oxidd_backend.py [--runs 3] [--timeout 120] [--match TEXT]``; writes
``experiments/results/oxidd_backend.md``.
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

from _common import EXAMPLES, RESULTS, command_line, fmt_ratio, header  # noqa: E402

#: (label, spec, motion, fairness)
GAMES = (
    ("example1 interleaved", str(EXAMPLES / "example1.yaml"), "interleaved", "per-robot"),
    ("example2 one-at-a-time", str(EXAMPLES / "example2.yaml"), "one-at-a-time", "per-robot"),
    ("example2 interleaved", str(EXAMPLES / "example2.yaml"), "interleaved", "per-robot"),
    ("patrol-2r-3x3 per-region", "patrol:2:3x3", "interleaved", "per-region"),
    ("patrol-3r-3x3 per-robot", "patrol:3:3x3", "interleaved", "per-robot"),
    ("patrol-3r-3x3 per-region", "patrol:3:3x3", "interleaved", "per-region"),
)
SOLVERS = ("bdd", "oxidd")
MODES = ("answer", "controller")

#: ``--options``: the engine settings compared, to the answer (realizability only) on these games
OPTION_GAMES = (
    ("example1 interleaved", str(EXAMPLES / "example1.yaml"), "interleaved", "per-robot"),
    ("patrol-2r-3x3 per-region", "patrol:2:3x3", "interleaved", "per-region"),
    ("patrol-3r-3x3 per-robot", "patrol:3:3x3", "interleaved", "per-robot"),
    ("patrol-3r-3x3 per-region", "patrol:3:3x3", "interleaved", "per-region"),
    ("patrol-3r-4x4 per-region", "patrol:3:4x4", "interleaved", "per-region"),
)
#: (label, keyword options of the back end); ``{}`` is the back end's defaults
OPTION_SETS = (
    ("1 thread, cache 2^18", {"threads": 1, "cache_size": 1 << 18}),
    ("1 thread, cache 2^22", {"threads": 1, "cache_size": 1 << 22}),
    ("2 threads, cache 2^18", {"threads": 2, "cache_size": 1 << 18}),
    ("2 threads, cache 2^20", {"threads": 2, "cache_size": 1 << 20}),
    ("2 threads, cache 2^22", {"threads": 2, "cache_size": 1 << 22}),
    ("defaults", {}),
)


def child(spec: str, motion: str, fairness: str, solver: str, mode: str,
          options: dict | None = None) -> dict:
    """One run in this process (the game built before the clock starts); ``options`` are the
    back end's keyword options (none: its defaults)."""
    from mrsynth.comparison.specs import Spec
    from mrsynth.solvers import synthesize
    from mrsynth.spec.loading import LoadOptions
    from mrsynth.verifier import verify

    bitgame = Spec.parse(spec).bitgame(motion, "binary", LoadOptions(fairness=fairness))
    start = time.perf_counter()
    build = mode == "controller"
    result = synthesize(bitgame, solver, strategy=build, counterstrategy=build,
                        options=options or None)
    out = {"realizable": result.realizable, "bits": len(bitgame.state_bits)}
    if build:
        controller = result.strategy if result.realizable else result.counterstrategy
        report = verify(bitgame, controller)
        out.update(verified=report.ok, states=len(controller))
    out["seconds"] = time.perf_counter() - start
    return out


def run(spec: str, motion: str, fairness: str, solver: str, mode: str, timeout: float,
        options: dict | None = None) -> dict:
    """:func:`child` in a fresh process; ``{"timeout": True}`` when it overran."""
    cmd = [sys.executable, __file__, "--child",
           json.dumps([spec, motion, fairness, solver, mode, options])]
    try:
        done = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout,
                              env=dict(os.environ), check=False)
    except subprocess.TimeoutExpired:
        return {"timeout": True}
    if done.returncode != 0:
        return {"error": done.stderr.strip().splitlines()[-1:] or ["?"]}
    return json.loads(done.stdout.strip().splitlines()[-1])


def _cell(runs: list[dict]) -> tuple[str, float | None]:
    done = [r["seconds"] for r in runs if "seconds" in r]
    if len(done) < len(runs):
        return ("timeout" if any(r.get("timeout") for r in runs) else "error"), None
    m = statistics.median(done)
    return f"{m:.2f}", m


def compare_options(args: argparse.Namespace, argv: list[str]) -> int:
    """The oxidd back end to the answer under each of :data:`OPTION_SETS`, the settings
    interleaved in each round; ratios to the first setting."""
    from mrsynth.solvers.oxidd_backend import default_cache_size, default_threads

    load_before = os.getloadavg()
    names = [name for name, _ in OPTION_SETS]
    lines = [header("OxiDD's engine settings", command_line("oxidd_backend.py", argv)),
             f"Seconds to the answer (realizability only, `synthesize(strategy=False)`, the game "
             f"built before the clock starts; median of {args.runs} runs, each its own process, "
             f"the settings interleaved in each round; limit {args.timeout:.0f} s a run) of the "
             "oxidd back end under each setting; in brackets the ratio to the first column.  "
             "`defaults`: the back end's own (`default_threads(bits)` threads, "
             "`default_cache_size(bits)` cache entries; the last two columns).", "",
             "| game | bits | answer | " + " | ".join(names) + " | defaults' threads | "
             "defaults' cache |",
             "|---|---|---|" + "---|" * (len(names) + 2)]
    for label, spec, motion, fairness in OPTION_GAMES:
        if args.match not in label:
            continue
        got: dict[str, list[dict]] = {}
        for _ in range(args.runs):
            for name, options in OPTION_SETS:
                got.setdefault(name, []).append(run(spec, motion, fairness, "oxidd", "answer",
                                                    args.timeout, options))
        every = [r for rs in got.values() for r in rs if "realizable" in r]
        answers = {r["realizable"] for r in every}
        answer = ("DIFFER" if len(answers) > 1 else
                  "realizable" if answers == {True} else "unrealizable" if answers else "-")
        bits = every[0]["bits"] if every else None
        cells = {name: _cell(rs) for name, rs in got.items()}
        first = cells[names[0]][1]
        shown = [text if value is None or not first else f"{text} ({value / first:.2f})"
                 for text, value in (cells[name] for name in names)]
        cache = "-" if bits is None else f"2^{default_cache_size(bits).bit_length() - 1}"
        threads = "-" if bits is None else default_threads(bits)
        lines.append(f"| {label} | {bits or '-'} | {answer} | " + " | ".join(shown)
                     + f" | {threads} | {cache} |")
        print(lines[-1], file=sys.stderr, flush=True)
    load_after = os.getloadavg()
    lines += ["", "Load average (1, 5, 15 min) before the runs: "
              + " ".join(f"{x:.2f}" for x in load_before) + "; after: "
              + " ".join(f"{x:.2f}" for x in load_after) + "."]
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "oxidd_options.md").write_text("\n".join(lines) + "\n")
    return 0


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--timeout", type=float, default=120.0)
    parser.add_argument("--match", default="")
    parser.add_argument("--out", type=Path, default=RESULTS)
    parser.add_argument("--child", help=argparse.SUPPRESS)
    parser.add_argument("--options", action="store_true",
                        help="compare the engine's settings (threads, cache) instead; writes "
                             "oxidd_options.md")
    args = parser.parse_args(argv)
    if args.child:
        print(json.dumps(child(*json.loads(args.child))))
        return 0
    if args.options:
        return compare_options(args, argv)
    load_before = os.getloadavg()
    lines = [header("The oxidd back end against bdd", command_line("oxidd_backend.py", argv)),
             f"Seconds (median of {args.runs} runs, each its own process, bdd and oxidd "
             f"interleaved; limit {args.timeout:.0f} s a run) to the answer (realizability "
             "only) and to a verified controller (synthesis with the strategy or "
             "counterstrategy, minimised, plus the independent verifier).  `answer` is the "
             "answer of both back ends (they must agree, else `DIFFER`); `states` the "
             "controller's size (bdd / oxidd).", "",
             "| game | bits | answer | bdd | oxidd | oxidd / bdd | bdd, controller | "
             "oxidd, controller | oxidd / bdd | states | verified |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for label, spec, motion, fairness in GAMES:
        if args.match not in label:
            continue
        got: dict[tuple[str, str], list[dict]] = {}
        for _ in range(args.runs):
            for mode in MODES:
                for solver in SOLVERS:
                    got.setdefault((solver, mode), []).append(
                        run(spec, motion, fairness, solver, mode, args.timeout))
        every = [r for rs in got.values() for r in rs if "realizable" in r]
        answers = {r["realizable"] for r in every}
        answer = ("DIFFER" if len(answers) > 1 else
                  "realizable" if answers == {True} else "unrealizable" if answers else "-")
        bits = every[0]["bits"] if every else "-"
        cells = {k: _cell(v) for k, v in got.items()}

        def ratio(mode: str) -> str:
            b, o = cells[("bdd", mode)][1], cells[("oxidd", mode)][1]
            return fmt_ratio(o / b) if b and o is not None else "-"

        states = " / ".join(str(next((r["states"] for r in got[(s, "controller")]
                                      if "states" in r), "-")) for s in SOLVERS)
        checked = [r.get("verified") for s in SOLVERS for r in got[(s, "controller")]
                   if "verified" in r]
        verified = "-" if not checked else "all" if all(checked) else "FAILED"
        lines.append(f"| {label} | {bits} | {answer} | {cells[('bdd', 'answer')][0]} | "
                     f"{cells[('oxidd', 'answer')][0]} | {ratio('answer')} | "
                     f"{cells[('bdd', 'controller')][0]} | {cells[('oxidd', 'controller')][0]} | "
                     f"{ratio('controller')} | {states} | {verified} |")
        print(lines[-1], file=sys.stderr, flush=True)
    load_after = os.getloadavg()
    lines += ["", "Load average (1, 5, 15 min) before the runs: "
              + " ".join(f"{x:.2f}" for x in load_before) + "; after: "
              + " ".join(f"{x:.2f}" for x in load_after) + "."]
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "oxidd_backend.md").write_text("\n".join(lines) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
