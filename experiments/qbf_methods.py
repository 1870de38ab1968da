"""The QBF and interpolation methods against bdd, pysat and z3; bounded synthesis beside them.

Every back end of ``METHODS`` (the fixpoint with ``cpre`` by 2QBF queries, ``qbf``; with losing
states generalised by Craig interpolants, ``interpolation``) and the ``bdd``, ``pysat`` and
``z3`` back ends solve the same games, each run in a process of its own under a time limit, one
run at a time: the fixpoint, the strategy (extraction and minimisation) and its independent
verification.  Games: the paper's Examples 1 and 2 under both motion models, the patrol family
with 2 robots on a 3x3 grid, and two games of the wide-input family (``crowd``,
:mod:`mrsynth.comparison.wide`).  Bounded synthesis (:func:`mrsynth.bounded.bounded_synthesize`)
runs with each of its encodings on Example 1 and Example 2 interleaved and the 2-robot patrols
(its smallest controller verified).

Run ``python experiments/qbf_methods.py`` (``--timeout``, ``--only`` to choose solvers); writes
``experiments/results/qbf_methods.md`` and ``qbf_methods.csv``.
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

#: label -> spec text (an example's name, ``patrol:K:RxC`` or ``crowd:P:C``) and motion model
GAMES = {
    "example1 one-at-a-time": ("example1", "one-at-a-time"),
    "example1 interleaved": ("example1", "interleaved"),
    "example2 one-at-a-time": ("example2", "one-at-a-time"),
    "example2 interleaved": ("example2", "interleaved"),
    "patrol-2r-3x3 interleaved": ("patrol:2:3x3", "interleaved"),
    "patrol-2r-4x4 interleaved": ("patrol:2:4x4", "interleaved"),
    "crowd-2p-8": ("crowd:2:8", None),
    "crowd-1p-16": ("crowd:1:16", None),
    "crowd-3p-8": ("crowd:3:8", None),
}
FIXPOINT_SOLVERS = ("bdd", "pysat", "z3", "interpolation", "qbf")
#: games on which only some fixpoint solvers run (the 4x4 patrol: the fixpoint time bounded
#: synthesis is measured against)
SOLVERS_OF = {"patrol-2r-4x4 interleaved": ("bdd",)}
#: bounded synthesis: label -> game label, and the encodings tried
BOUNDED_GAMES = {
    "example1 interleaved": "example1 interleaved",
    "example2 interleaved": "example2 interleaved",
    "patrol-2r-3x3 interleaved": "patrol-2r-3x3 interleaved",
    "patrol-2r-4x4 interleaved": "patrol-2r-4x4 interleaved",
}
BOUNDED_SOLVERS = ("pysat", "z3", "qbf")
COUNTS = ("sat_calls", "losing_cubes", "answered_cubes", "qbf_calls", "interpolants",
          "interpolant_fallbacks")


def _bitgame(spec_text: str, motion: str | None):
    from mrsynth.game.bits import bit_blast
    from mrsynth.spec.loading import LoadOptions

    if spec_text.startswith("crowd:"):
        from mrsynth.comparison.wide import crowd

        _, people, cells = spec_text.split(":")
        return bit_blast(crowd(int(people), int(cells)))
    from mrsynth.comparison.specs import Spec

    spec = (Spec.parse(spec_text) if spec_text.startswith("patrol:")
            else Spec.from_path(EXAMPLES / f"{spec_text}.yaml"))
    return spec.bitgame(motion, "binary", LoadOptions())


def _run_fixpoint(conn, spec_text: str, motion: str | None, solver: str) -> None:
    """A run's process: fixpoint, strategy, minimisation, verification, each timed."""
    try:
        from mrsynth.controller.minimize import minimize_result
        from mrsynth.solvers.extract import extract_counterstrategy, extract_strategy
        from mrsynth.solvers.fixpoint import env_winning_region
        from mrsynth.solvers.registry import get_backend
        from mrsynth.solvers.synthesis import SynthesisResult, is_realizable, solve_fixpoint
        from mrsynth.verifier import verify

        bitgame = _bitgame(spec_text, motion)
        t0 = time.perf_counter()
        backend = get_backend(solver)(bitgame)
        fp = solve_fixpoint(backend)
        realizable = is_realizable(backend, fp)
        t1 = time.perf_counter()
        fix_stats = dict(backend.stats())
        if spec_text.startswith("crowd:"):  # realizability only, as wide_inputs.py
            conn.send({"realizable": realizable, "fixpoint": t1 - t0, "strategy": None,
                       "verify": None, "total": t1 - t0, "verified": None, "states": None,
                       **{f"fix_{k}": fix_stats.get(k) for k in COUNTS}})
            return
        result = SynthesisResult(realizable=realizable, solver=solver, seconds=0.0)
        if realizable:
            result.strategy = extract_strategy(backend, fp)
        else:
            result.counterstrategy = extract_counterstrategy(backend, fp,
                                                             env_winning_region(backend))
        minimize_result(bitgame, result)
        controller = result.strategy or result.counterstrategy
        t2 = time.perf_counter()
        ok = verify(bitgame, controller).ok
        t3 = time.perf_counter()
        conn.send({"realizable": realizable, "fixpoint": t1 - t0, "strategy": t2 - t1,
                   "verify": t3 - t2, "total": t3 - t0, "verified": ok,
                   "states": len(controller),
                   **{f"fix_{k}": fix_stats.get(k) for k in COUNTS}})
    except Exception as err:  # noqa: BLE001 - a failed run becomes its row
        conn.send({"error": f"{type(err).__name__}: {err}"})


def _run_bounded(conn, spec_text: str, motion: str | None, solver: str) -> None:
    try:
        from mrsynth.bounded import bounded_synthesize
        from mrsynth.verifier import verify

        bitgame = _bitgame(spec_text, motion)
        t0 = time.perf_counter()
        result = bounded_synthesize(bitgame, solver=solver)
        t1 = time.perf_counter()
        ok = verify(bitgame, result.strategy).ok if result.strategy is not None else None
        conn.send({"realizable": result.realizable, "total": t1 - t0, "verified": ok,
                   "memory": result.stats.get("memory_states"),
                   "states": result.stats.get("strategy_states"),
                   "minimal": result.stats.get("strategy_states_minimal"),
                   "calls": len(result.stats.get("k_tried", ())),
                   "fixpoint": result.stats.get("fixpoint_seconds")})
    except Exception as err:  # noqa: BLE001
        conn.send({"error": f"{type(err).__name__}: {err}"})


def _preload() -> None:
    """Import what the runs use once, in the parent: each run is a fork of it, so that the
    time limit is the solver's and not the imports' (seconds each on a loaded machine)."""
    import mrsynth.bounded  # noqa: F401
    import mrsynth.comparison.specs  # noqa: F401
    import mrsynth.comparison.wide  # noqa: F401
    import mrsynth.controller.minimize  # noqa: F401
    import mrsynth.solvers.extract  # noqa: F401
    import mrsynth.spec.loading  # noqa: F401
    import mrsynth.verifier  # noqa: F401
    from mrsynth.errors import SolverError
    from mrsynth.solvers.registry import get_backend

    for name in FIXPOINT_SOLVERS:
        try:
            get_backend(name)
        except SolverError:
            pass


def run_one(target, args: tuple, timeout: float) -> dict:
    ctx = multiprocessing.get_context("fork")
    parent, child = ctx.Pipe(duplex=False)
    proc = ctx.Process(target=target, args=(child, *args), daemon=True)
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
    parser.add_argument("--timeout", type=float, default=60.0, help="seconds per run")
    parser.add_argument("--only", nargs="+", help="run only these solvers")
    parser.add_argument("--out", type=Path, default=RESULTS)
    parser.add_argument("--rerender", action="store_true",
                        help="write qbf_methods.md again from qbf_methods.csv (no runs)")
    args = parser.parse_args(argv)
    command = command_line("qbf_methods.py", argv)
    if args.rerender:
        rows, bounded = read_csv(args.out / "qbf_methods.csv")
        write(rows, bounded, args, command, csv_too=False)
        return 0
    keep = (lambda s: s in args.only) if args.only else (lambda s: True)
    _preload()
    rows, bounded = [], []
    for label, (spec_text, motion) in GAMES.items():
        for solver in filter(keep, SOLVERS_OF.get(label, FIXPOINT_SOLVERS)):
            res = run_one(_run_fixpoint, (spec_text, motion, solver), args.timeout)
            rows.append({"game": label, "solver": solver, **res})
            print(label, solver, res.get("error") or f"{res['total']:.2f} s", flush=True)
    for label, game in BOUNDED_GAMES.items():
        spec_text, motion = GAMES[game]
        for solver in filter(keep, BOUNDED_SOLVERS):
            res = run_one(_run_bounded, (spec_text, motion, solver), args.timeout)
            bounded.append({"game": label, "solver": solver, **res})
            print("bounded", label, solver, res.get("error") or f"{res['total']:.2f} s",
                  flush=True)
    write(rows, bounded, args, command)
    return 0


def read_csv(path: Path) -> tuple[list[dict], list[dict]]:
    """The rows of a run written by :func:`write` (numbers back as numbers, empty cells left out)."""
    def value(v: str):
        if v in ("True", "False"):
            return v == "True"
        try:
            return int(v)
        except ValueError:
            try:
                return float(v)
            except ValueError:
                return v

    rows: list[dict] = []
    bounded: list[dict] = []
    with open(path, newline="") as fh:
        for r in csv.DictReader(fh):
            row = {k: value(v) for k, v in r.items() if v != "" and k != "kind"}
            (rows if r["kind"] == "fixpoint" else bounded).append(row)
    return rows, bounded


def write(rows, bounded, args, command: str, *, csv_too: bool = True) -> None:
    args.out.mkdir(parents=True, exist_ok=True)
    bdd = {r["game"]: r.get("total") for r in rows if r["solver"] == "bdd"}
    lines = [header("QBF and interpolation methods against bdd, pysat and z3", command),
             f"One run per cell (no medians: read the ratios, measured side by side in one run), "
             f"each in its own process (forked after the imports), one at a time (`--workers 0`), time limit "
             f"{args.timeout:g} s, on a shared machine (2 cores, other work running).  Seconds: "
             f"fixpoint (with the realizability check), strategy (extraction and minimisation), "
             f"independent verification; binary region encoding; the `crowd` games realizability only (fixpoint), as in wide_inputs.md.  Ratio: total over bdd's.  "
             f"Counts are of the fixpoint.",
             "", "| game | solver | fixpoint s | strategy s | verify s | total s | ratio to bdd "
             "| SAT calls | QBF calls | losing sets | answered cubes | interpolants (fallbacks) "
             "| states | verified |", "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        if "error" in r:
            lines.append(f"| {r['game']} | {r['solver']} | {r['error']} |" + " |" * 11)
            continue
        base = bdd.get(r["game"])
        ratio = f"{r['total'] / base:.1f}" if base else "-"
        itp = (f"{r['fix_interpolants']} ({r['fix_interpolant_fallbacks']})"
               if r.get("fix_interpolants") is not None else "-")
        lines.append(
            f"| {r['game']} | {r['solver']} | {fmt_seconds(r['fixpoint'])} | "
            f"{fmt_seconds(r.get('strategy'))} | {fmt_seconds(r.get('verify'))} | "
            f"{fmt_seconds(r['total'])} | {ratio} | {r.get('fix_sat_calls') or '-'} | "
            f"{r.get('fix_qbf_calls') or '-'} | {r.get('fix_losing_cubes') or '-'} | "
            f"{r.get('fix_answered_cubes') or '-'} | {itp} | {r.get('states', '-')} | "
            f"{r.get('verified', '-')} |")
    lines += ["", "Bounded synthesis (the smallest controller; seconds of the whole call, its "
              "winning region included):", "",
              "| game | encoding | total s | ratio to bdd's synthesis | memory states "
              "| strategy states | minimal | solver calls | verified |",
              "|---|---|---|---|---|---|---|---|---|"]
    for r in bounded:
        if "error" in r:
            lines.append(f"| {r['game']} | {r['solver']} | {r['error']} |" + " |" * 6)
            continue
        base = bdd.get(r["game"])
        ratio = f"{r['total'] / base:.1f}" if base else "-"
        lines.append(f"| {r['game']} | {r['solver']} | {fmt_seconds(r['total'])} | {ratio} | "
                     f"{r.get('memory')} | {r.get('states', '-')} | {r.get('minimal', '-')} | "
                     f"{r.get('calls', '-')} | {r.get('verified', '-')} |")
    lines += ["", "Minimal: the memory states (pysat, z3: the smallest k; pysat also the fewest "
              "nodes among k-state controllers) or, for qbf, the controller's states (strategy "
              "nodes, over all controllers) proved smallest; z3 does not minimise nodes."]
    missing = sorted({r["solver"] for r in rows if "No module named" in str(r.get("error", ""))})
    if missing:
        lines += ["", f"Not installed on the machine of this run: {', '.join(missing)} (its "
                  f"library; `pip install .[qbf]` builds pyqbf's solvers from source).  Its rows "
                  f"are the import error, not a measurement."]
    lines += ["", "Targets, as measured in this run:", ""] + targets(rows, bounded)
    (args.out / "qbf_methods.md").write_text("\n".join(lines) + "\n")
    if not csv_too:
        return
    keys = sorted({k for r in rows + bounded for k in r} | {"kind"})
    with open(args.out / "qbf_methods.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=keys)
        w.writeheader()
        w.writerows([{"kind": "fixpoint", **r} for r in rows]
                    + [{"kind": "bounded", **r} for r in bounded])


def _total(rows, game, solver):
    return next((r.get("total") for r in rows
                 if r["game"] == game and r["solver"] == solver and "error" not in r), None)


def targets(rows, bounded) -> list[str]:
    """The issue's targets, each met or not, from this run's rows."""
    out = []
    ex1 = [(r["total"], r["solver"]) for r in bounded
           if r["game"] == "example1 interleaved" and "error" not in r]
    best = min(ex1, default=None)
    out.append(f"- Bounded synthesis of Example 1 interleaved in 5 s: "
               + ("not met (no encoding finished)" if best is None else
                  f"{'met' if best[0] <= 5 else 'not met'} (best {best[0]:.1f} s, {best[1]})"))
    for game in ("patrol-2r-3x3 interleaved", "patrol-2r-4x4 interleaved"):
        base = _total(rows, game, "bdd")
        done = sorted((r["total"], r["solver"]) for r in bounded
                      if r["game"] == game and "error" not in r)
        if base is None or not done:
            out.append(f"- Bounded synthesis of {game} within 10x of the fixpoint (bdd's "
                       f"synthesis): not met (" + ("bdd did not finish" if base is None else
                                                   "no encoding finished") + ")")
        else:
            t, s = done[0]
            out.append(f"- Bounded synthesis of {game} within 10x of the fixpoint (bdd's "
                       f"synthesis): {'met' if t <= 10 * base else 'not met'} ({s} "
                       f"{t / base:.1f}x)")
    patrol = "patrol-2r-3x3 interleaved"
    base = _total(rows, patrol, "bdd")
    new = [(t, s) for s in ("qbf", "interpolation") if (t := _total(rows, patrol, s)) is not None]
    if base is None or not new:
        out.append("- A QBF or interpolation method within 3x of bdd on the median patrol game "
                   f"({patrol}): not met (" + ("bdd did not finish" if base is None else
                                               "neither method finished") + ")")
    else:
        t, s = min(new)
        out.append(f"- A QBF or interpolation method within 3x of bdd on the median patrol game "
                   f"({patrol}): {'met' if t <= 3 * base else 'not met'} ({s} {t / base:.1f}x)")
    wins = []
    for r in rows:
        b = _total(rows, r["game"], "bdd")
        if r["solver"] != "bdd" and "error" not in r and b is not None and r["total"] * 10 <= b:
            wins.append(f"{r['game']} ({r['solver']}, {b / r['total']:.0f}x)")
    out.append("- A family where a SAT/QBF/SMT method beats bdd by 10x: "
               + (("met: " + ", ".join(wins)) if wins else "not met on these games"))
    faster = [r for r in rows if r["solver"] in ("qbf", "interpolation") and "error" not in r
              and all(_total(rows, r["game"], s) is None or r["total"] < _total(rows, r["game"], s)
                      for s in ("bdd", "pysat", "z3"))]
    out.append("- Where `auto` should pick a new method: "
               + ("on " + ", ".join(f"{r['game']} ({r['solver']})" for r in faster)
                  + " a new method was fastest; one game is not a counted rule, `auto` unchanged"
                  if faster else "nowhere (no new method was the fastest on any game), so "
                                 "`auto` keeps its rule"))
    return out


if __name__ == "__main__":
    sys.exit(main())
