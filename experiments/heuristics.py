"""The fixpoint heuristics of the bdd back end, each switched off (or on) alone, beside slugs and omega.

Firman, Maoz, Ringert (Acta Informatica 57, 2020) list the heuristics of GR(1) solvers; the ones
mrsynth has, each measured here against the default configuration of ``bdd`` (the realizability
check only: the fixpoint and the answer, no strategy):

* ``no-recycling``: every ``nu X`` starts from Z, not from its value in the previous Z iteration
  (fixed-point recycling across Z iterations, on by default);
* ``no-early-unrealizability``: the Z iteration runs to its fixpoint even when an initial state
  is already lost (on by default);
* ``partitioned``: the transition relation as clusters with early quantification
  (``relation="partitioned"``; monolithic by default);
* ``reorder``: CUDD's dynamic reordering, group sifting with each bit grouped with its primed
  copy (off by default);
* ``no-ranks``: realizability only, without the strategy memory (``keep_ranks=False``; kept by
  default), which also takes the "each-goal" mu Y iteration (``y_update``: every env goal's
  ``nu X`` joins Y at once), as ``synth --realizability`` does; ``no-ranks rounds`` without it;
* ``each-goal``: the each-goal mu Y iteration with the strategy memory kept (not the default
  there: its finer ranks give larger strategies);
* ``cache-4M``: CUDD's computed table started at 4M entries (dd's default: 262,144);
* ``no-groups``, ``no-ranks no-groups``: every env goal its own inner fixpoint (by default env
  goals with disjoint guards are decided together, :mod:`mrsynth.solvers.goal_groups`);
* ``oxidd no-ranks``: the realizability-only configuration on the OxiDD engine;
* ``final``: what ``synth --realizability`` runs (``auto``'s back end, its choice included in
  the time).

The early fixpoint detection of the mu Y iteration (stop once ``Y = Z``) is part of every
configuration.  Peers: ``slugs --fixedPointRecycling`` (realizability only) and omega, on the
same bit-level game.  Each run is its own process with a wall-clock limit; one run per cell,
one at a time.

Usage: ``python experiments/heuristics.py [--timeout 60] [--match TEXT ...]``; writes
``experiments/results/heuristics.md`` and ``heuristics.csv``.
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _common import RESULTS, command_line, header  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent

#: (label, spec, motion, fairness)
GAMES = (
    ("example1", str(ROOT / "examples" / "example1.yaml"), "interleaved", "per-robot"),
    ("example2", str(ROOT / "examples" / "example2.yaml"), "interleaved", "per-robot"),
    ("patrol-2r-3x3 per-robot", "patrol:2:3x3", "interleaved", "per-robot"),
    ("patrol-2r-3x3 per-region", "patrol:2:3x3", "interleaved", "per-region"),
    ("patrol-3r-3x3 per-robot", "patrol:3:3x3", "interleaved", "per-robot"),
    ("patrol-3r-3x3 per-region", "patrol:3:3x3", "interleaved", "per-region"),
    ("patrol-3r-4x4 per-region", "patrol:3:4x4", "interleaved", "per-region"),
    ("patrol-4r-3x3 per-region", "patrol:4:3x3", "interleaved", "per-region"),
    ("basicEvasion", str(ROOT / "examples" / "slugs" / "basicEvasion.structuredslugs"),
     "interleaved", "per-robot"),
)

#: configuration -> (backend options, fixpoint options)
CONFIGS = {
    "default": ({}, {}),
    "no-recycling": ({}, {"recycle": False}),
    "no-early-unrealizability": ({}, {"lost": False}),
    "partitioned": ({"relation": "partitioned"}, {}),
    "reorder": ({"reorder": True}, {}),
    "no-ranks": ({}, {"keep_ranks": False}),
    "no-ranks rounds": ({}, {"keep_ranks": False, "y_update": "rounds"}),
    "each-goal": ({}, {"y_update": "each-goal"}),
    "cache-4M": ({"cache_size": 1 << 22}, {}),
    "no-groups": ({}, {"group_goals": False}),
    "no-ranks no-groups": ({}, {"keep_ranks": False, "group_goals": False}),
    "oxidd no-ranks": ({}, {"keep_ranks": False}),
    "final": (None, None),
    "slugs": (None, None),
    "omega": (None, None),
}

#: configurations on another back end than bdd
SOLVER_OF = {"oxidd no-ranks": "oxidd"}


def _bitgame(spec: str, motion: str, fairness: str):
    from mrsynth.comparison.specs import Spec
    from mrsynth.spec.loading import LoadOptions

    return Spec.parse(spec).bitgame(motion, "binary", LoadOptions(fairness=fairness))


def run_one(spec: str, motion: str, fairness: str, config: str) -> dict:
    """One run in this process: the answer and the seconds of the solve (game built before)."""
    from mrsynth.solvers.fixpoint import winning_region
    from mrsynth.solvers.registry import get_backend
    from mrsynth.solvers.synthesis import initial_states_win

    game = _bitgame(spec, motion, fairness)
    start = time.perf_counter()
    if config == "slugs":
        from mrsynth.comparison import slugs_peer

        result = slugs_peer.solve(game)
        return {"realizable": result.realizable, "seconds": result.seconds}
    if config == "omega":
        from mrsynth.comparison import omega_peer

        result = omega_peer.solve(game)
        return {"realizable": result.realizable, "seconds": time.perf_counter() - start}
    if config == "final":          # what ``synth --realizability`` runs: auto's back end
        from mrsynth.solvers.synthesis import synthesize

        result = synthesize(game, "auto", strategy=False, counterstrategy=False, minimize=False)
        return {"realizable": result.realizable, "seconds": time.perf_counter() - start,
                "solver": result.solver}
    backend_options, fixpoint_options = CONFIGS[config]
    backend = get_backend(SOLVER_OF.get(config, "bdd"))(game, **backend_options)
    options = dict(fixpoint_options)
    if options.pop("lost", True):
        options["lost"] = lambda z: not initial_states_win(backend, z)
    fp = winning_region(backend, **options)
    realizable = initial_states_win(backend, fp.z)
    return {"realizable": realizable, "seconds": time.perf_counter() - start,
            "stats": backend.stats() if hasattr(backend, "stats") else {}}


def run_isolated(game: tuple, config: str, timeout: float) -> dict:
    label, spec, motion, fairness = game
    cmd = [sys.executable, __file__, "--one", spec, motion, fairness, config]
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout + 30,
                              env=dict(os.environ, MRSYNTH_HEURISTICS_LIMIT=str(timeout)))
    except subprocess.TimeoutExpired:
        return {"status": "timeout"}
    if proc.returncode == -signal.SIGALRM:         # the child's own limit (construction included)
        return {"status": "timeout"}
    if proc.returncode != 0:
        tail = (proc.stderr.strip().splitlines() or ["?"])[-1]
        return {"status": "error", "error": tail[:200]}
    out = json.loads(proc.stdout.strip().splitlines()[-1])
    if out["seconds"] > timeout:
        return {"status": "timeout"}
    out["status"] = "realizable" if out["realizable"] else "unrealizable"
    return out


def _child(argv: list[str]) -> int:
    spec, motion, fairness, config = argv
    limit = float(os.environ.get("MRSYNTH_HEURISTICS_LIMIT", "60"))
    signal.alarm(int(limit) + 20)          # the whole child, game construction included
    out = run_one(spec, motion, fairness, config)
    print(json.dumps(out, default=str))
    return 0


def _cell(row: dict) -> str:
    if row["status"] in ("realizable", "unrealizable"):
        return f"{row['seconds']:.2f}"
    return row["status"]


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv[:1] == ["--one"]:
        return _child(argv[1:])
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--timeout", type=float, default=60.0, help="seconds per run")
    parser.add_argument("--match", nargs="+", default=[""], metavar="TEXT",
                        help="only games whose label contains one of these")
    parser.add_argument("--configs", nargs="+", choices=list(CONFIGS), default=list(CONFIGS))
    parser.add_argument("--out", type=Path, default=RESULTS)
    args = parser.parse_args(argv)
    games = [g for g in GAMES if any(m in g[0] for m in args.match)]
    rows: list[dict] = []
    for n, game in enumerate(games):
        for config in args.configs:
            result = run_isolated(game, config, args.timeout)
            rows.append({"game": game[0], "config": config, **result})
            print(f"{game[0]:28s} {config:26s} {_cell(result)}", file=sys.stderr, flush=True)
        write(args, argv, games[:n + 1], rows)       # after every game: a partial table
    return 0


def write(args, argv, games, rows) -> None:
    """``heuristics.csv`` and ``heuristics.md`` of the games run so far."""
    args.out.mkdir(parents=True, exist_ok=True)
    with (args.out / "heuristics.csv").open("w", newline="") as fh:
        writer = csv.DictWriter(fh, ["game", "config", "status", "seconds", "error"],
                                extrasaction="ignore")
        writer.writeheader()
        writer.writerows(rows)
    lines = [header("The fixpoint heuristics one by one", command_line("heuristics.py", argv)),
             "Seconds of the realizability check (the game built before the clock starts), one "
             f"run per cell, each its own process, one at a time, limit {args.timeout:g} s. "
             "bdd configurations differ from `default` in the one heuristic named.", "",
             "| game | answer | " + " | ".join(args.configs) + " |",
             "|---|---|" + "---|" * len(args.configs)]
    for game in games:
        cells = {r["config"]: r for r in rows if r["game"] == game[0]}
        answers = {r["status"] for r in cells.values()} & {"realizable", "unrealizable"}
        answer = "/".join(sorted(answers)) or "-"
        lines.append(f"| {game[0]} | {answer} | "
                     + " | ".join(_cell(cells[c]) for c in args.configs) + " |")
    (args.out / "heuristics.md").write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    sys.exit(main())
