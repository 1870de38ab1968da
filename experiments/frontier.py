"""The frontier of bigger teams, one row per target: bigger interleaved teams and slugs' basicEvasion.

Every row is one command line, run as a user would run it (the default back end, ``auto``), in
its own process under the row's ``--timeout`` and a wall-clock limit a little above it:

* 3 robots on 3x3, interleaved, per-region fairness: a verified controller (``synth``) and the
  answer only (``synth --realizability``), 60 s;
* 3 robots on 4x4 and 4 robots on 3x3, interleaved, per-region: decided (``--realizability``,
  60 s) and a verified controller (180 s);
* slugs' ``examples/slugs/basicEvasion.structuredslugs``: decided by mrsynth (``--realizability``)
  and by slugs (``--fixedPointRecycling``, the binary named by ``SLUGS``) in the same run.

The patrol files are written to a temporary folder (the patrol family of
:mod:`mrsynth.comparison.families`: robots from the corners, each patrolling a diagonal).

Usage: ``python experiments/frontier.py [--timeout 60] [--match TEXT]``; writes
``experiments/results/frontier.md``.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _common import RESULTS, command_line, header  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
EVASION = ROOT / "examples" / "slugs" / "basicEvasion.structuredslugs"


def patrol_yaml(k: int, rows: int, cols: int) -> str:
    """The task file of the patrol family's ``k`` robots on ``rows`` x ``cols``."""
    n = rows * cols
    starts = list(dict.fromkeys([0, cols - 1, n - 1, n - cols] + list(range(n))))[:k]
    diagonals = [(1, n), (cols, n - cols + 1)]
    robots = "\n".join(f"  - {{name: robot{i + 1}, start: r{s + 1}}}" for i, s in enumerate(starts))
    goals = "\n".join(f"  - robot{i + 1}.in(r{c})" for i in range(k) for c in diagonals[i % 2])
    return (f"name: patrol-{k}r-{rows}x{cols}\nworkspace:\n  grid: {{rows: {rows}, cols: {cols}}}\n"
            f"robots:\n{robots}\nsys_liveness:\n{goals}\n")


def rows_to_run(folder: Path, slugs: str | None) -> list[tuple[str, list[str], float]]:
    """``(label, command, seconds allowed)`` of every row: the targets' limits (60 s to decide,
    180 s for a verified controller of the bigger teams, 10 s asked of 3 robots on 3x3 but run
    under the common limit so that a miss still gives its time)."""
    files = {}
    for k, r, c in ((3, 3, 3), (3, 4, 4), (4, 3, 3)):
        path = folder / f"patrol-{k}r-{r}x{c}.yaml"
        path.write_text(patrol_yaml(k, r, c))
        files[(k, r, c)] = str(path)
    synth = [sys.executable, "-m", "mrsynth.cli", "synth"]
    region = ["--fairness", "per-region"]
    out = [
        ("3r 3x3 per-region, verified controller (auto)", synth + [files[(3, 3, 3)]] + region, 60),
        ("3r 3x3 per-region, decided (auto --realizability)",
         synth + [files[(3, 3, 3)], "--realizability"] + region, 60),
        ("3r 4x4 per-region, decided (auto --realizability)",
         synth + [files[(3, 4, 4)], "--realizability"] + region, 60),
        ("4r 3x3 per-region, decided (auto --realizability)",
         synth + [files[(4, 3, 3)], "--realizability"] + region, 60),
        ("3r 4x4 per-region, verified controller (auto)", synth + [files[(3, 4, 4)]] + region, 180),
        ("4r 3x3 per-region, verified controller (auto)", synth + [files[(4, 3, 3)]] + region, 180),
        ("basicEvasion, decided (auto --realizability)",
         synth + [str(EVASION), "--realizability"], 60),
    ]
    if slugs:
        # slugs reads slugsin: the bit-level game written by mrsynth's writer, as in peers.py
        out.append(("basicEvasion, slugs --fixedPointRecycling",
                    [sys.executable, "-c", SLUGS_ROW, str(EVASION)], 60))
    return out


#: one run of slugs on a file, through :mod:`mrsynth.comparison.slugs_peer` (prints the answer)
SLUGS_ROW = ("import sys; from mrsynth.comparison import slugs_peer; "
             "from mrsynth.spec.loading import load_bitgame, LoadOptions; "
             "r = slugs_peer.solve(load_bitgame(sys.argv[1], LoadOptions())); "
             "print('REALIZABLE' if r.realizable else 'UNREALIZABLE'); "
             "print(f'slugs: {r.seconds:.3f} s')")


def run_row(command: list[str], timeout: float, is_slugs: bool) -> dict:
    full = command if is_slugs else command + ["--timeout", f"{timeout:g}"]
    start = time.monotonic()
    try:
        proc = subprocess.run(full, capture_output=True, text=True,
                              timeout=timeout if is_slugs else timeout + 30)
    except subprocess.TimeoutExpired:
        return {"status": "timeout" if is_slugs else "killed",
                "seconds": time.monotonic() - start, "line": ""}
    seconds = time.monotonic() - start
    text = (proc.stdout + proc.stderr).strip().splitlines()
    answer = next((line for line in proc.stdout.splitlines()
                   if line.strip() in ("REALIZABLE", "UNREALIZABLE")), "")
    if proc.returncode == 124 or (is_slugs and seconds > timeout):
        status = "timeout"
    elif answer:
        status = answer.lower()
    else:
        status = f"exit {proc.returncode}"
    verified = next((line for line in text if line.startswith(("strategy:", "slugs:"))), "")
    return {"status": status, "seconds": seconds, "line": verified or (text[-1] if text else "")}


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--timeout", type=float, default=60.0)
    parser.add_argument("--match", default="")
    parser.add_argument("--out", type=Path, default=RESULTS)
    args = parser.parse_args(argv)
    slugs = os.environ.get("SLUGS")
    loads = []
    lines = [header("The frontier: bigger interleaved teams and basicEvasion",
                    command_line("frontier.py", argv)),
             "One run per row, each its own process, one at a time, under `--timeout` (the "
             f"row's limit, at least {args.timeout:g} s; slugs: killed past it); seconds of wall clock, the interpreter's start and the "
             "game's construction included.  Load: the 1-minute load average before each row.",
             "", "| target | answer | seconds | load | last line |", "|---|---|---|---|---|"]
    with tempfile.TemporaryDirectory() as tmp:
        for label, command, limit in rows_to_run(Path(tmp), slugs):
            if args.match not in label:
                continue
            load = os.getloadavg()[0]
            loads.append(load)
            is_slugs = command[1:2] == ["-c"]
            r = run_row(command, max(limit, args.timeout), is_slugs)
            line = r["line"].replace("|", "/").replace(tmp + "/", "")[:110]
            lines.append(f"| {label} | {r['status']} | {r['seconds']:.1f} | {load:.1f} | "
                         f"{line} |")
            print(lines[-1], file=sys.stderr, flush=True)
    if not slugs:
        lines += ["", "slugs not run: set SLUGS to its binary."]
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "frontier.md").write_text("\n".join(lines) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
