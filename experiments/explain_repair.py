"""What ``mrsynth explain`` suggests, and what it costs against one ``synth``.

Instances: the paper's Example 2 one robot at a time, the door task of the README (one robot,
three rooms, "door open -> go to r3", interleaved) and the patrol family with an alarm sensor
(``mrsynth.comparison.families.patrol(k, rows, cols, sensors=True)``) made unrealizable by one
line, ``robot1.alarm' -> !robot1.heading(rN)'`` (robot 1 may not head for its far corner during
an alarm), interleaved.  Per instance: the suggestions (best first) and the median of
``--runs`` runs of ``mrsynth.synthesize`` (strategy and verification, as ``synth``) and of
``mrsynth.explain`` (core, story, suggestions; no simulation), run one after the other in this
process, wall clock and CPU seconds, and their ratio.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path
from typing import Sequence

from _common import EXAMPLES, RESULTS, command_line, header

import mrsynth
from mrsynth.comparison.families import patrol
from mrsynth.logic import ast


def patrol_alarm_text(k: int, rows: int, cols: int) -> str:
    """The patrol task with alarms as a task file, plus the line that makes it unrealizable."""
    task = patrol(k, rows, cols, sensors=True)
    far = task.workspace.names[-1]
    lines = [f"name: {task.name}-alarm-blocks-{far}",
             f"workspace:\n  grid: {{rows: {rows}, cols: {cols}}}", "robots:"]
    for r in task.robots:
        lines.append(f"  - {{name: {r.name}, start: {r.start}, sensors: [{', '.join(r.sensors)}],"
                     f" actions: [{', '.join(r.actions)}]}}")
    for section in ("env_liveness", "sys_safety", "sys_liveness"):
        formulas = [ast.to_text(f) for f in getattr(task, section)]
        if section == "sys_safety":
            formulas.append(f"robot1.alarm' -> !robot1.heading({far})'")
        lines.append(f"{section}:")
        lines += [f'  - "{f}"' for f in formulas]
    return "\n".join(lines) + "\n"


DOOR = Path(__file__).resolve().parent.parent / "tests" / "data" / "explain" / "door.yaml"


def _timed(fn):
    w, c = time.perf_counter(), time.process_time()
    out = fn()
    return out, time.perf_counter() - w, time.process_time() - c


def measure(name: str, path: Path, motion: str, runs: int) -> dict:
    synth_w, synth_c, expl_w, expl_c = [], [], [], []
    e = None
    for _ in range(runs):
        r, w, c = _timed(lambda: mrsynth.synthesize(str(path), motion=motion))
        assert not r.realizable and r.verified
        synth_w.append(w)
        synth_c.append(c)
        e, w, c = _timed(lambda: mrsynth.explain(str(path), motion=motion))
        expl_w.append(w)
        expl_c.append(c)
    med = statistics.median
    return {"instance": name, "motion": motion, "kind": e.kind,
            "core": [c.name or f"{c.section}:{c.line}" for c in e.core],
            "suggestions": e.suggestions, "synth_wall": med(synth_w), "synth_cpu": med(synth_c),
            "explain_wall": med(expl_w), "explain_cpu": med(expl_c), "stats": e.stats}


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--runs", type=int, default=3)
    p.add_argument("--patrol", nargs=3, type=int, action="append", metavar=("K", "ROWS", "COLS"),
                   help="a patrol instance (default: 1 3 3)")
    p.add_argument("--out", type=Path, default=RESULTS)
    args = p.parse_args(argv)
    rows = []
    with tempfile.TemporaryDirectory() as scratch:
        instances = [("example2", EXAMPLES / "example2.yaml", "one-at-a-time"),
                     ("door", DOOR, "interleaved")]
        for k, r, c in args.patrol or [(1, 3, 3)]:
            path = Path(scratch) / f"patrol-{k}r-{r}x{c}-alarm.yaml"
            path.write_text(patrol_alarm_text(k, r, c))
            instances.append((f"patrol-{k}r-{r}x{c}-sensors + alarm line", path, "interleaved"))
        for name, path, motion in instances:
            rows.append(measure(name, path, motion, args.runs))
            print(f"{name}: explain {rows[-1]['explain_wall']:.1f} s, synth "
                  f"{rows[-1]['synth_wall']:.1f} s (wall, medians)")
    lines = [header("explain: suggestions and time against synth",
                    command_line("explain_repair.py", argv),
                    ["Medians of %d runs each, synthesize (strategy, verified) and explain (core, "
                     "story, suggestions, no simulation) one after the other in one process; "
                     "wall clock and CPU (process) seconds.  The machine is shared (2 cores, "
                     "other work running), so wall times are inflated; the CPU ratio is the "
                     "steadier figure." % args.runs]),
             "| instance | motion | kind | core | synth s (wall / cpu) | explain s (wall / cpu) "
             "| explain / synth (cpu) | repair checks | repair s |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['instance']} | {r['motion']} | {r['kind']} | "
                     f"{', '.join(r['core'])} | {r['synth_wall']:.2f} / {r['synth_cpu']:.2f} | "
                     f"{r['explain_wall']:.2f} / {r['explain_cpu']:.2f} | "
                     f"{r['explain_cpu'] / r['synth_cpu']:.2g} | {r['stats'].get('repair_checks')}"
                     f" | {r['stats'].get('repair_seconds', 0):.2f} |")
    lines.append("")
    for r in rows:
        lines += [f"## {r['instance']} ({r['motion']})", ""]
        for s in r["suggestions"]:
            lines.append(f"* `{s.section}` {s.action}: `{s.formula}` ({s.why}"
                         + (f"; excludes {s.excluded} environment transitions)"
                            if s.excluded is not None else ")"))
        lines.append("")
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "explain_repair.md").write_text("\n".join(lines), encoding="utf-8")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
