"""Start-up of the command line: ``mrsynth synth`` of a small slugs file and ``mrsynth --help``,
this tree against another checkout, side by side.

Each command runs ``--runs`` times in a fresh interpreter, the checkouts taking turns (so that
both see the same load); the table gives the medians of wall and CPU seconds (user + system of
the child) and their ratios, a bare ``python -c pass`` beside them, and, from one ``python -X
importtime`` run of each, the modules loaded and the cumulative import time of the largest
top-level imports.  The target: ``synth`` of a small slugs file in at most a third of the
time of commit c61e4a2's version.
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from _common import RESULTS, ROOT, command_line, header

SPEC = ROOT / "tests" / "data" / "slugs" / "copy.slugsin"
COMMANDS = {"synth": ["synth", str(SPEC)], "--help": ["--help"]}


def _env(src: Path, cache: str) -> dict[str, str]:
    """The environment of a run of ``src``: its byte code cached under ``cache`` (as an
    installed package has it; this machine's shells set PYTHONDONTWRITEBYTECODE, which would
    make every run compile every module it loads)."""
    env = dict(os.environ)
    env["PYTHONPATH"] = str(src)
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    env["PYTHONPYCACHEPREFIX"] = cache
    return env


def _run(argv: list[str], env: dict[str, str]) -> tuple[float, float]:
    """Wall and CPU seconds of one child process."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    subprocess.run(argv, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                   check=False, cwd=ROOT)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu


def _imports(argv: list[str], env: dict[str, str], top: int) -> tuple[int, list[tuple[str, float]]]:
    """Modules loaded, and the ``top`` largest top-level imports (cumulative seconds)."""
    out = subprocess.run([sys.executable, "-X", "importtime", "-m", "mrsynth.cli", *argv],
                         env=env, capture_output=True, text=True, check=False, cwd=ROOT)
    rows = []
    count = 0
    for line in out.stderr.splitlines():
        if not line.startswith("import time:") or "|" not in line or "self [us]" in line:
            continue
        count += 1
        _, cumulative, name = line.split("|", 2)
        if name.startswith(" ") and not name.startswith("  "):
            rows.append((name.strip(), int(cumulative) / 1e6))
    rows.sort(key=lambda r: -r[1])
    return count, rows[:top]


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--old-src", required=True, help="the src folder of the other checkout")
    p.add_argument("--old-name", default="c61e4a2", help="its name in the table")
    p.add_argument("--runs", type=int, default=5)
    p.add_argument("--out", default=str(RESULTS / "startup.md"))
    args = p.parse_args(argv)
    trees = {args.old_name: Path(args.old_src).resolve(), "this tree": ROOT / "src"}
    times: dict[tuple[str, str], list[tuple[float, float]]] = {}
    bare: list[tuple[float, float]] = []
    cache = tempfile.mkdtemp(prefix="mrsynth-startup-pyc-")
    for command, cli in COMMANDS.items():          # one run each to write the byte code
        for src in trees.values():
            _run([sys.executable, "-m", "mrsynth.cli", *cli], _env(src, cache))
    for _ in range(args.runs):
        bare.append(_run([sys.executable, "-c", "pass"], dict(os.environ)))
        for command, cli in COMMANDS.items():
            for name, src in trees.items():
                times.setdefault((command, name), []).append(
                    _run([sys.executable, "-m", "mrsynth.cli", *cli], _env(src, cache)))
    med = {key: (statistics.median(w for w, _ in v), statistics.median(c for _, c in v))
           for key, v in times.items()}
    lines = [header("Start-up of mrsynth's command line", command_line("startup.py", argv),
                    [f"{args.runs} runs of each command in turn, medians, byte code cached (a "
                     "first run of each wrote it); the machine was shared (2 cores, other work "
                     "running: see the load)"]),
             "| command | tree | wall s | CPU s | wall ratio | CPU ratio | modules |",
             "|---|---|---|---|---|---|---|"]
    details = []
    for command, cli in COMMANDS.items():
        old = med[(command, args.old_name)]
        for name, src in trees.items():
            wall, cpu = med[(command, name)]
            count, rows = _imports(cli, _env(src, cache), 6)
            lines.append(f"| `mrsynth {' '.join(cli[:1])}` | {name} | {wall:.2f} | {cpu:.2f} | "
                         f"{wall / old[0]:.2f} | {cpu / old[1]:.2f} | {count} |")
            details.append(f"- `{command}`, {name}: " + ", ".join(f"{m} {s:.2f} s"
                                                                  for m, s in rows))
    bw = statistics.median(w for w, _ in bare)
    bc = statistics.median(c for _, c in bare)
    lines.append(f"| `python -c pass` | - | {bw:.2f} | {bc:.2f} | | | |")
    lines += ["", "Largest top-level imports (one `python -X importtime` run each, cumulative):",
              "", *details, ""]
    synth_ratio = med[("synth", "this tree")][1] / med[("synth", args.old_name)][1]
    sentence = (f"synth of {SPEC.name}: CPU {synth_ratio:.2f}x of {args.old_name} "
                f"(target at most 0.33: {'met' if synth_ratio <= 1 / 3 else 'not met'})")
    lines.append(sentence)
    Path(args.out).write_text("\n".join(lines) + "\n", encoding="utf-8")
    print(sentence)
    return 0


if __name__ == "__main__":
    sys.exit(main())
