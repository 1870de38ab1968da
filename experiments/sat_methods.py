"""The SAT and SMT back ends' methods, one variant at a time, against the BDD back end.

Each variant is a set of options of the pysat or z3 back end (see their ``options``); every
variant solves the same small set of games (the paper's Examples 1 and 2 and the patrol family),
each run in a process of its own under a time limit, one run at a time: the fixpoint, then the
strategy (extraction and minimisation), then its independent verification.  The table gives the
phases' seconds, the solver calls (in the fixpoint and in all), the cubes learned in the fixpoint
(losing, answered) and the strategy's size, and each variant's total time over the ``bdd`` back
end's on the same instance (measured side by side in one run: read the ratios, not the seconds).

Run ``python experiments/sat_methods.py --name sat_methods_variants`` (every variant);
``--variants`` and ``--instances`` choose a part (``--variants bdd pysat-per-move pysat
z3-per-move z3`` for the defaults before and after).  Writes
``experiments/results/NAME_table.md`` and ``NAME.csv`` (``--name``, default ``sat_methods``);
the notes on the attempts are ``experiments/results/sat_methods.md``.
"""

from __future__ import annotations

import argparse
import csv
import multiprocessing
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _common import EXAMPLES, RESULTS, command_line, fmt_seconds, header  # noqa: E402

#: name -> (back end, options, what it tries); the variants of the options since removed are in
#: ``experiments/results/sat_methods.md`` ("Removed options")
VARIANTS = {
    "bdd": ("bdd", {}, "the yardstick"),
    "pysat-per-move": ("pysat", {"answer_cubes": False},
                       "pysat, strategy moves answered one by one (each move and option its own "
                       "preferred-reply search), as before"),
    "pysat": ("pysat", {}, "pysat defaults: strategy moves of a state answered at once by reply "
                           "templates"),
    "pysat-answer-relative": ("pysat", {"answer_form": "relative"},
                              "+ extraction templates with integer outputs as copies too"),
    "pysat-answer-constant": ("pysat", {"answer_form": "constant"},
                              "+ extraction templates of constants (ties only)"),
    "z3-per-move": ("z3", {"answer_cubes": False}, "z3, strategy moves answered one by one"),
    "z3": ("z3", {}, "z3 defaults (the same methods as pysat)"),
    "z3-sat": ("z3", {"z3_solver": "sat"}, "z3 with its incremental SAT solver (QF_FD)"),
}
#: variants run on the large instances too (the others only on the small ones)
LARGE_VARIANTS = ("bdd", "pysat-per-move", "pysat", "z3")
#: label -> (spec text, motion, large?)
INSTANCES = {
    "example1 interleaved": ("example1", "interleaved", False),
    "example2 interleaved": ("example2", "interleaved", False),
    "example2 one-at-a-time": ("example2", "one-at-a-time", False),
    "patrol-2r-3x3 interleaved": ("patrol:2:3x3", "interleaved", False),
    "patrol-3r-2x3 interleaved": ("patrol:3:2x3", "interleaved", True),
    "patrol-3r-3x3 interleaved": ("patrol:3:3x3", "interleaved", True),
}
COUNTS = ("sat_calls", "losing_cubes", "answered_cubes")


def _spec(text: str):
    from mrsynth.comparison.specs import Spec

    return Spec.parse(text) if text.startswith("patrol:") else Spec.from_path(
        EXAMPLES / f"{text}.yaml")


def _run(conn, spec_text: str, motion: str, solver: str, options: dict) -> None:
    """A run's process: fixpoint, strategy, minimisation, verification, each timed."""
    try:
        from mrsynth.spec.loading import LoadOptions
        from mrsynth.controller.minimize import minimize_result
        from mrsynth.solvers.extract import extract_counterstrategy, extract_strategy
        from mrsynth.solvers.fixpoint import env_winning_region
        from mrsynth.solvers.registry import get_backend
        from mrsynth.solvers.synthesis import SynthesisResult, is_realizable, solve_fixpoint
        from mrsynth.verifier import verify

        bitgame = _spec(spec_text).bitgame(motion, "binary", LoadOptions())
        t0 = time.perf_counter()
        backend = get_backend(solver)(bitgame, **options)
        fp = solve_fixpoint(backend)
        realizable = is_realizable(backend, fp)
        t1 = time.perf_counter()
        fix_stats = dict(backend.stats())
        result = SynthesisResult(realizable=realizable, solver=solver, seconds=0.0)
        if realizable:
            result.strategy = extract_strategy(backend, fp)
        else:
            efp = env_winning_region(backend)
            result.counterstrategy = extract_counterstrategy(backend, fp, efp)
        controller = result.strategy or result.counterstrategy
        extracted = len(controller)
        minimize_result(bitgame, result)
        controller = result.strategy or result.counterstrategy
        t2 = time.perf_counter()
        ok = verify(bitgame, controller).ok
        t3 = time.perf_counter()
        stats = backend.stats()
        conn.send({"realizable": realizable, "fixpoint": t1 - t0, "strategy": t2 - t1,
                   "verify": t3 - t2, "total": t3 - t0, "verified": ok,
                   "states": len(controller), "extracted": extracted,
                   **{f"fix_{k}": fix_stats.get(k) for k in COUNTS},
                   "all_sat_calls": stats.get("sat_calls")})
    except Exception as err:  # noqa: BLE001 - a failed run becomes its row
        conn.send({"error": f"{type(err).__name__}: {err}"})


def run_one(spec_text: str, motion: str, solver: str, options: dict, timeout: float) -> dict:
    ctx = multiprocessing.get_context("spawn")
    parent, child = ctx.Pipe(duplex=False)
    proc = ctx.Process(target=_run, args=(child, spec_text, motion, solver, options), daemon=True)
    proc.start()
    child.close()
    out = {"error": "timeout"}
    if parent.poll(timeout):
        try:
            out = parent.recv()
        except EOFError:
            out = {"error": "died"}
    proc.kill()
    proc.join()
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--variants", nargs="+", choices=list(VARIANTS), default=list(VARIANTS))
    parser.add_argument("--instances", nargs="+", choices=list(INSTANCES),
                        default=list(INSTANCES))
    parser.add_argument("--timeout", type=float, default=60.0, help="seconds per run")
    parser.add_argument("--out", type=Path, default=RESULTS)
    parser.add_argument("--name", default="sat_methods",
                        help="the outputs are NAME_table.md and NAME.csv")
    args = parser.parse_args(argv)
    command = command_line("sat_methods.py", argv)
    rows = []
    timed_out: set[tuple[str, int]] = set()
    for label in args.instances:
        spec_text, motion, large = INSTANCES[label]
        robots = int(spec_text.split(":")[1]) if spec_text.startswith("patrol:") else 0
        for name in args.variants:
            solver, options, _ = VARIANTS[name]
            if large and name not in LARGE_VARIANTS:
                continue
            if (name, robots) in timed_out:
                res = {"error": "skipped (a smaller grid timed out)"}
            else:
                res = run_one(spec_text, motion, solver, options, args.timeout)
                if res.get("error") == "timeout" and robots:
                    timed_out.add((name, robots))
            rows.append({"instance": label, "variant": name, **res})
            print(f"{label:28s} {name:16s} "
                  + (res["error"] if "error" in res else
                     f"{res['total']:.2f} s (fix {res['fixpoint']:.2f}) calls "
                     f"{res['all_sat_calls']} verified {res['verified']}"), flush=True)
    write(rows, args, command)
    return 0


def write(rows, args, command: str) -> None:
    args.out.mkdir(parents=True, exist_ok=True)
    bdd = {r["instance"]: r.get("total") for r in rows if r["variant"] == "bdd"}
    lines = [header("SAT and SMT methods, variant by variant", command),
             f"Seconds: fixpoint (with the realizability check), strategy (extraction and "
             f"minimisation), independent verification; binary region encoding, per-robot "
             f"completion fairness; one run per cell, each in its own process, one at a time, "
             f"time limit {args.timeout:g} s.  Calls: solver calls in the fixpoint / in all; "
             f"cubes: learned in the fixpoint.  Ratio: total over bdd's total on the instance.",
             "", "Variants:", ""]
    lines += [f"- `{n}`: {VARIANTS[n][2]} (options `{VARIANTS[n][1]}`)" for n in args.variants]
    lines += ["", "| instance | variant | fixpoint s | strategy s | verify s | total s | ratio "
              "to bdd | calls fixpoint / all | losing cubes | answered cubes | states (extracted)"
              " | verified |", "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        if "error" in r:
            lines.append(f"| {r['instance']} | {r['variant']} | {r['error']} | | | | | | | | | |")
            continue
        base = bdd.get(r["instance"])
        ratio = f"{r['total'] / base:.1f}" if base else "-"
        calls = (f"{r['fix_sat_calls']} / {r['all_sat_calls']}" if r.get("fix_sat_calls")
                 is not None else "-")
        lines.append(
            f"| {r['instance']} | {r['variant']} | {fmt_seconds(r['fixpoint'])} | "
            f"{fmt_seconds(r['strategy'])} | {fmt_seconds(r['verify'])} | "
            f"{fmt_seconds(r['total'])} | {ratio} | {calls} | {r.get('fix_losing_cubes') or '-'} | "
            f"{r.get('fix_answered_cubes') or '-'} | {r['states']} ({r['extracted']}) | "
            f"{r['verified']} |")
    (args.out / f"{args.name}_table.md").write_text("\n".join(lines) + "\n")
    keys = sorted({k for r in rows for k in r})
    with open(args.out / f"{args.name}.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=keys)
        w.writeheader()
        w.writerows(rows)


if __name__ == "__main__":
    sys.exit(main())
