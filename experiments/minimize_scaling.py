"""Minimisation and verification at scale: this tree against another, on the same controllers.

For each instance (the paper's Examples 1 and 2 interleaved, patrols of
:func:`mrsynth.comparison.families.patrol`, gr1c's arbiter of Piterman, Pnueli and Sa'ar 2006
converted to structuredslugs) the unminimised strategy is extracted once with this tree and
pickled; then, each in its own process, with this tree's code and, with ``--old-src``, with
another checkout's (``PYTHONPATH``), the strategy is minimised in each mode (seconds, nodes, the
verifier's verdict) and verified as extracted (seconds).  Counterstrategies given with
``--counter SPEC`` are verified only.  Both trees load the pickles: they must share the
``Strategy`` and ``BitGame`` types (true of the layout since ``controller/``).

Outputs (``experiments/results/`` or ``--out``): ``minimize_scaling.md`` and ``.json``.

Run ``python experiments/minimize_scaling.py --old-src /path/to/old/src`` (``--help``).
"""

from __future__ import annotations

import argparse
import json
import os
import pickle
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Sequence

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _common import EXAMPLES, RESULTS, ROOT, command_line, machine  # noqa: E402

SRC = ROOT / "src"
MODES = ("keep-progress", "smallest")

#: the child's work: minimise (or verify) one pickled controller, print one JSON line
CHILD = r"""
import inspect, json, pickle, sys, time
what, path, mode = sys.argv[1:4]
bitgame, strategy = pickle.load(open(path, "rb"))
from mrsynth.verifier import verify
out = {}
if what == "minimize":
    from mrsynth.controller.minimize import minimize
    kw = {}
    if "stats" in inspect.signature(minimize).parameters:
        kw["stats"] = out
    t = time.perf_counter()
    small = minimize(bitgame, strategy, mode=mode, **kw)
    out.update(seconds=time.perf_counter() - t, nodes=len(small), verified=verify(bitgame, small).ok)
else:
    t = time.perf_counter()
    report = verify(bitgame, strategy)
    out.update(seconds=time.perf_counter() - t, ok=report.ok, nodes=len(strategy))
print(json.dumps(out))
"""


def build(instance: str, folder: Path) -> tuple[Path, int, float]:
    """Extract the unminimised controller of ``instance`` with this tree; pickle it."""
    from mrsynth.comparison.families import patrol
    from mrsynth.encodings import encode_bits
    from mrsynth.solvers import synthesize
    from mrsynth.spec.loading import LoadOptions, load_bitgame

    if instance.startswith("example"):
        bitgame, solver = load_bitgame(EXAMPLES / f"{instance}.yaml",
                                       LoadOptions(motion="interleaved")), "explicit"
    elif instance.startswith("patrol"):
        _, k, grid, *alarm = instance.split("-")
        rows, cols = map(int, grid.split("x"))
        bitgame = encode_bits(patrol(int(k), rows, cols, sensors=bool(alarm)), "interleaved")
        solver = "bdd"
    else:
        bitgame, solver = load_bitgame(Path(instance)), "bdd"
    start = time.perf_counter()
    result = synthesize(bitgame, solver, minimize=False)
    seconds = time.perf_counter() - start
    controller = result.strategy if result.realizable else result.counterstrategy
    path = folder / f"{Path(instance).stem}.pkl"
    path.write_bytes(pickle.dumps((bitgame, controller)))
    return path, len(controller), seconds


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


def _cell(r: dict, key: str) -> str:
    if "timeout" in r:
        return f"> {r['timeout']:.0f} s"
    if "error" in r:
        return "error"
    value = r.get(key)
    if isinstance(value, float):
        return f"{value:.2f}"
    return "" if value is None else str(value)


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--instances", nargs="+",
                   default=["example1", "example2", "patrol-2-3x3", "patrol-2-3x3-alarm",
                            "patrol-2-4x4-alarm"],
                   help="example1/example2, patrol-K-RxC[-alarm], or a slugs file")
    p.add_argument("--counter", nargs="*", default=[], help="specs whose counterstrategy to "
                   "verify (task or slugs files, interleaved)")
    p.add_argument("--old-src", type=Path, help="another checkout's src/ to compare with")
    p.add_argument("--timeout", type=float, default=600.0, help="seconds per measurement")
    p.add_argument("--out", type=Path, default=RESULTS)
    args = p.parse_args(argv)
    trees = [("new", SRC)] + ([("old", args.old_src)] if args.old_src else [])
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for instance in [*args.instances, *args.counter]:
            path, nodes, extract = build(instance, Path(tmp))
            row = {"instance": Path(instance).stem, "extracted": nodes,
                   "extract_s": round(extract, 2)}
            for tree, src in trees:
                row[f"verify_{tree}"] = child(src, "verify", path, "", args.timeout)
                if instance in args.counter:
                    continue
                for mode in MODES:
                    row[f"{mode}_{tree}"] = child(src, "minimize", path, mode, args.timeout)
            print(json.dumps(row), flush=True)
            rows.append(row)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "minimize_scaling.json").write_text(json.dumps(rows, indent=1) + "\n")
    m = machine()
    lines = ["# Minimisation and verification at scale", "",
             f"Generated by `{command_line('minimize_scaling.py', argv)}` on {m['date']} "
             f"(commit {m['commit']}; load {m['load']}; {m['cpus']} CPUs, shared: other work "
             "ran at the same time, read the seconds as rough, the ratios in one row as "
             "measured side by side)." + (f"  old: `{args.old_src}`." if args.old_src else ""),
             "", "Each cell is one run in its own process; nodes after minimisation, the "
             "verifier's verdict on the minimised machine, and the re-targeting step's note.", ""]
    head = ["instance", "extracted", "mode"]
    for tree, _ in trees:
        head += [f"{tree} s", f"{tree} nodes", f"{tree} verified"]
    head += ["re-targeting (new)"]
    lines += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for row in rows:
        for mode in MODES:
            if f"{mode}_new" not in row:
                continue
            cells = [row["instance"], str(row["extracted"]), mode]
            for tree, _ in trees:
                r = row[f"{mode}_{tree}"]
                cells += [_cell(r, "seconds"), _cell(r, "nodes"),
                          {True: "yes", False: "NO"}.get(r.get("verified"), "")]
            cells.append(_cell(row[f"{mode}_new"], "retarget"))
            lines.append("| " + " | ".join(cells) + " |")
    lines += ["", "Verification of the extracted (unminimised) controller, seconds:", ""]
    head = ["instance", "kind", "nodes"] + [f"{tree} s" for tree, _ in trees]
    lines += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for row in rows:
        kind = "counterstrategy" if "keep-progress_new" not in row else "strategy"
        lines.append("| " + " | ".join([row["instance"], kind, str(row["extracted"])] + [
            _cell(row[f"verify_{tree}"], "seconds") for tree, _ in trees]) + " |")
    (args.out / "minimize_scaling.md").write_text("\n".join(lines) + "\n", encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
