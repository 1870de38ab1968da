"""Minimisation and verification of the benchmark game's controller: this tree against another.

The benchmark game of the bigger-teams issue (3 robots on 3x3, interleaved, per-region fairness,
:func:`frontier.patrol_yaml`) and Example 1 interleaved (progress and canonical replies): the
unminimised strategy is extracted once with this tree's ``bdd`` back end and pickled; then, each
measurement in its own process, with this tree and with ``--old-src`` (another checkout's
``src``) in turns, run after run: the strategy minimised (``keep-progress``, and ``smallest`` for
Example 1: the 204 states of ``tests/test_backends.py``), the minimised strategy verified, and
the extracted strategy verified.  Medians of ``--runs`` runs; the nodes, work units and the
re-targeting's end (``done`` or ``stopped: budget``) of the last run.

Outputs (``experiments/results/`` or ``--out``): ``minimize_verify_speed.md``.

Run ``python experiments/minimize_verify_speed.py --old-src OLD/src`` (OLD: e.g.
``git archive BASE src | tar -x -C OLD``).
"""

from __future__ import annotations

import argparse
import json
import os
import pickle
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Sequence

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _common import EXAMPLES, RESULTS, ROOT, command_line, header  # noqa: E402
from frontier import patrol_yaml  # noqa: E402

SRC = ROOT / "src"

#: instance -> (what to load, load options, synthesis options, minimisation modes)
INSTANCES = {
    "patrol-3r-3x3-per-region": ("patrol", {"fairness": "per-region"}, {}, ("keep-progress",)),
    "example1-progress": ("example1", {"motion": "interleaved"}, {"reply": "progress"},
                          ("keep-progress", "smallest")),
    "example1-canonical": ("example1", {"motion": "interleaved"}, {"reply": "canonical"},
                           ("keep-progress", "smallest")),
}

#: the child's work: minimise and verify, or verify, one pickled strategy; one JSON line
CHILD = r"""
import json, pickle, sys, time
what, path, mode = sys.argv[1:4]
bitgame, strategy = pickle.load(open(path, "rb"))
from mrsynth.verifier import verify
out = {}
if what == "minimize":
    from mrsynth.controller.minimize import minimize
    t = time.perf_counter()
    small = minimize(bitgame, strategy, mode=mode, stats=out)
    out["minimize"] = time.perf_counter() - t
    t = time.perf_counter()
    out["ok"] = verify(bitgame, small).ok
    out.update(verify=time.perf_counter() - t, nodes=len(small))
else:
    t = time.perf_counter()
    out["ok"] = verify(bitgame, strategy).ok
    out.update(verify=time.perf_counter() - t, nodes=len(strategy))
print(json.dumps(out))
"""


def build(instance: str, folder: Path) -> tuple[Path, int]:
    """Extract the unminimised strategy of ``instance`` with this tree; pickle it."""
    from mrsynth.solvers import synthesize
    from mrsynth.spec.loading import LoadOptions, load_bitgame

    source, load, options, _ = INSTANCES[instance]
    if source == "patrol":
        spec = folder / "p3r3x3.yaml"
        spec.write_text(patrol_yaml(3, 3, 3))
    else:
        spec = EXAMPLES / f"{source}.yaml"
    bitgame = load_bitgame(spec, LoadOptions(**load))
    result = synthesize(bitgame, "bdd", minimize=False, **options)
    path = folder / f"{instance}.pkl"
    path.write_bytes(pickle.dumps((bitgame, result.strategy)))
    return path, len(result.strategy)


def child(src: Path, what: str, path: Path, mode: str, timeout: float) -> dict:
    """One measurement in a fresh process with ``src`` first on the path."""
    env = dict(os.environ, PYTHONPATH=str(src))
    try:
        out = subprocess.run([sys.executable, "-c", CHILD, what, str(path), mode], env=env,
                             capture_output=True, text=True, timeout=timeout, check=True)
    except subprocess.TimeoutExpired:
        return {"timeout": timeout}
    except subprocess.CalledProcessError as err:
        return {"error": err.stderr.strip().splitlines()[-1] if err.stderr else "failed"}
    return json.loads(out.stdout.strip().splitlines()[-1])


def _median(runs: list[dict], key: str) -> float | None:
    values = [r[key] for r in runs if key in r]
    return statistics.median(values) if values else None


def _seconds(value: float | None) -> str:
    return "-" if value is None else f"{value:.2f}"


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--instances", nargs="+", default=list(INSTANCES), choices=list(INSTANCES))
    p.add_argument("--old-src", type=Path, help="another checkout's src/ to compare with")
    p.add_argument("--runs", type=int, default=3, help="runs per measurement (median)")
    p.add_argument("--timeout", type=float, default=600.0, help="seconds per measurement")
    p.add_argument("--out", type=Path, default=RESULTS)
    args = p.parse_args(argv)
    trees = [("this", SRC)] + ([("old", args.old_src.resolve())] if args.old_src else [])
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for instance in args.instances:
            start = time.perf_counter()
            path, size = build(instance, Path(tmp))
            print(f"{instance}: {size} nodes extracted in {time.perf_counter() - start:.1f} s",
                  flush=True)
            jobs = [("minimize", mode) for mode in INSTANCES[instance][3]] + [("verify", "-")]
            for what, mode in jobs:
                runs: dict[str, list[dict]] = {name: [] for name, _ in trees}
                for _ in range(args.runs):
                    for name, src in trees:  # the trees in turns, run after run
                        runs[name].append(child(src, what, path, mode, args.timeout))
                for name, _ in trees:
                    last = runs[name][-1]
                    rows.append({"instance": instance, "extracted": size, "what": what,
                                 "mode": mode, "tree": name,
                                 "minimize": _median(runs[name], "minimize"),
                                 "verify": _median(runs[name], "verify"), **{
                                     k: last.get(k) for k in ("nodes", "ok", "retarget", "work",
                                                              "removed", "timeout", "error")}})
                    print(json.dumps(rows[-1]), flush=True)
    lines = [header("Minimisation and verification of the benchmark game's controller",
                    command_line("minimize_verify_speed.py", argv),
                    [f"Medians of {args.runs} runs, each its own process, the trees in turns; "
                     "the machine has 2 cores shared with other work (see the load)."]),
             "| instance | extracted | step | mode | tree | minimise s | verify s | nodes | "
             "verified | re-targeting | work units | removed |",
             "|---|---:|---|---|---|---:|---:|---:|---|---|---:|---:|"]
    for r in rows:
        if "timeout" in r and r["timeout"]:
            r["retarget"] = f"timeout {r['timeout']:.0f} s"
        lines.append(f"| {r['instance']} | {r['extracted']} | {r['what']} | {r['mode']} | "
                     f"{r['tree']} | {_seconds(r['minimize'])} | {_seconds(r['verify'])} | "
                     f"{r['nodes'] or '-'} | {r['ok']} | {r['retarget'] or '-'} | "
                     f"{r['work'] or '-'} | {r['removed'] if r['removed'] is not None else '-'} |")
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "minimize_verify_speed.md").write_text("\n".join(lines) + "\n")
    print(f"wrote {args.out / 'minimize_verify_speed.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
