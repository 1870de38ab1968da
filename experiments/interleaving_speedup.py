"""How much sooner robots finish their goals with interleaved motion than one at a time.

Raman & Kress-Gazit (ICRA 2014), Section V: "Allowing multiple robots to progress simultaneously
overcomes inefficiencies resulting from robots awaiting their turn to move".  This script measures
that in the simulator (:mod:`mrsynth.sim`): for each task and seed it synthesizes a strategy under
each motion model (once per task and model), runs it in the physics world against the same
seeded environment, and records the simulated time until the goal monitor has seen every system
goal ``--visits`` times (:class:`mrsynth.sim.goals.GoalMonitor`).

What is held equal between the two models, so that the ratio measures the motion model only:

* the physical world: the same regions, robot radius and top speed per robot, time step and
  start positions (drawn from the seed);
* the sensor signal: a function of the time and the seed only
  (:class:`mrsynth.sim.environment.RandomEnvironment`), so both runs see the same toggles at the
  same times;
* the decision period (a step happens at least every ``--period`` seconds) and the arrival
  criterion (a robot's centre one radius deep inside the region).

One robot at a time, a step that moves a robot waits for its arrival before the next step (the
game's motion is instantaneous); sensor changes during the move are seen at the next step.

Tasks: the paper's Example 1 (examples/example1.yaml) and the patrol family
(:func:`mrsynth.compare.families.patrol`) with alarm sensors, 2 robots on a 3x3 grid by default.
Example 2 is not here: it has no strategy one robot at a time.

Outputs (``experiments/results/`` or ``--out``): ``interleaving_speedup.csv`` (one row per task,
motion and seed), ``interleaving_speedup.md`` (medians per task and motion, the ratio
one-at-a-time / interleaved), ``interleaving_speedup.png`` (each seed's two times, joined).

Run ``python experiments/interleaving_speedup.py`` (``--help`` for the options); the quick
``--seeds 3 --tasks example1`` takes well under a minute.
"""

from __future__ import annotations

import argparse
import csv
import datetime
import os
import platform
import statistics
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

ROOT = Path(__file__).resolve().parent.parent
RESULTS = ROOT / "experiments" / "results"
MOTIONS = ("interleaved", "one-at-a-time")
COLOURS = {"interleaved": "#1f77b4", "one-at-a-time": "#d62728"}


@dataclass(frozen=True)
class Task:
    """A task of the experiment: a name and how to build its bit-level game."""

    name: str
    label: str
    spec: str  # a task file under the repository, or "patrol:k:rows:cols"

    def bitgame(self, motion: str):
        from mrsynth.compare.families import patrol
        from mrsynth.encodings import encode_bits
        from mrsynth.loading import LoadOptions, load_bitgame

        if self.spec.startswith("patrol:"):
            k, rows, cols = (int(x) for x in self.spec.split(":")[1:])
            return encode_bits(patrol(k, rows, cols, sensors=True), motion)
        return load_bitgame(ROOT / self.spec, LoadOptions(motion=motion))


def known_tasks() -> dict[str, Task]:
    """The tasks the script knows by name (patrol-KrRxC for any k, rows, cols also works)."""
    return {
        "example1": Task("example1", "Example 1 (2 robots, 2x2, glass and metal)",
                         "examples/example1.yaml"),
        "patrol-2r-3x3": Task("patrol-2r-3x3", "patrol, 2 robots on 3x3, alarms",
                              "patrol:2:3:3"),
    }


def task_named(name: str) -> Task:
    """A known task, or a patrol ``patrol-<k>r-<rows>x<cols>``."""
    tasks = known_tasks()
    if name in tasks:
        return tasks[name]
    try:
        _, robots, grid = name.split("-")
        k = int(robots.rstrip("r"))
        rows, cols = (int(x) for x in grid.split("x"))
    except ValueError:
        raise SystemExit(f"unknown task {name!r}: use one of {', '.join(tasks)} or "
                         "patrol-<k>r-<rows>x<cols>") from None
    return Task(name, f"patrol, {k} robots on {rows}x{cols}, alarms", f"patrol:{k}:{rows}:{cols}")


@dataclass
class Run:
    """One simulated run."""

    task: str
    motion: str
    seed: int
    seconds: float | None      # simulated time until every goal was visited N times
    steps: int
    together: int              # steps after which two or more robots move
    stopped_by: str
    wall_seconds: float


def run_one(bitgame, strategy, seed: int, args: argparse.Namespace, task: str,
            motion: str) -> Run:
    """Simulate one seed; the goal time is ``None`` when the budget ran out first."""
    from mrsynth.sim.abstraction import DiscreteModel
    from mrsynth.sim.environment import RandomEnvironment
    from mrsynth.sim.executor import ExecutorOptions, generators, simulate
    from mrsynth.sim.report import moving_together

    start = time.perf_counter()
    run_rng, env_rng = generators(seed)
    env = RandomEnvironment(DiscreteModel(bitgame).sensors, env_rng,
                            toggle_probability=args.toggle_probability, period=args.period)
    trace = simulate(bitgame, strategy, environment=env, rng=run_rng, options=ExecutorOptions(
        decision_period=args.period, max_steps=args.max_steps, max_time=args.max_time,
        stop_after_visits=args.visits, sample_period=1.0))
    return Run(task, motion, seed, trace.goals_done_time, len(trace.steps) - 1,
               moving_together(trace), trace.stopped_by, time.perf_counter() - start)


def quartiles(xs: Sequence[float]) -> tuple[float, float, float]:
    """Lower quartile, median and upper quartile (inclusive method)."""
    if len(xs) == 1:
        return xs[0], xs[0], xs[0]
    q = statistics.quantiles(xs, n=4, method="inclusive")
    return q[0], q[1], q[2]


def summarize(runs: Sequence[Run], tasks: Sequence[Task]) -> tuple[list[list[str]], list[str]]:
    """The Markdown table's rows and the sentences under it."""
    rows, sentences = [], []
    for task in tasks:
        by_motion = {m: [r for r in runs if r.task == task.name and r.motion == m]
                     for m in MOTIONS}
        medians = {}
        for m in MOTIONS:
            done = [r.seconds for r in by_motion[m] if r.seconds is not None]
            steps = [r.steps for r in by_motion[m]]
            together = sum(r.together for r in by_motion[m]) / max(sum(steps), 1)
            if done:
                lo, med, hi = quartiles(sorted(done))
                medians[m] = med
                cells = [f"{med:.1f}", f"{lo:.1f} – {hi:.1f}",
                         f"{min(done):.1f} – {max(done):.1f}"]
            else:
                cells = ["-", "-", "-"]
            rows.append([task.label, m, f"{len(done)}/{len(by_motion[m])}", *cells,
                         f"{statistics.median(steps):.0f}" if steps else "-",
                         f"{100 * together:.0f} %"])
        pairs = [(a.seconds, b.seconds) for a in by_motion["one-at-a-time"]
                 for b in by_motion["interleaved"]
                 if a.seed == b.seed and a.seconds is not None and b.seconds is not None]
        if len(medians) == 2 and pairs:
            ratio = medians["one-at-a-time"] / medians["interleaved"]
            per_seed = sorted(a / b for a, b in pairs)
            faster = sum(1 for a, b in pairs if b < a)
            sentences.append(
                f"{task.label}: median {medians['interleaved']:.1f} s interleaved against "
                f"{medians['one-at-a-time']:.1f} s one robot at a time, a ratio of "
                f"{ratio:.2f} (one-at-a-time / interleaved); per seed the ratio runs from "
                f"{per_seed[0]:.2f} to {per_seed[-1]:.2f} (median "
                f"{statistics.median(per_seed):.2f}), and interleaved motion is faster in "
                f"{faster} of {len(pairs)} seeds.")
        inter = by_motion["interleaved"]
        together = sum(r.together for r in inter)
        total = sum(r.steps for r in inter)
        if inter and together <= 0.02 * max(total, 1):
            sentences.append(
                f"{task.label}: the interleaved strategy moves two robots at once after only "
                f"{together} of its {total} steps, so its robots take turns as they must one at a "
                "time, and interleaving has nothing to gain: the two times compare two "
                "strategies' decision steps, not two motion models.")
        missing = [r for r in runs if r.task == task.name and r.seconds is None]
        if missing:
            sentences.append(f"{task.label}: {len(missing)} runs ran out of their budget "
                             f"({', '.join(f'{r.motion} seed {r.seed}' for r in missing[:5])}"
                             f"{', ...' if len(missing) > 5 else ''}).")
    return rows, sentences


def write_markdown(path: Path, runs, tasks, args, synth: dict, command: str) -> list[str]:
    """Write the Markdown report; return its sentences."""
    rows, sentences = summarize(runs, tasks)
    u = platform.uname()
    head = ["task", "motion", "runs done", "median s", "quartiles s", "range s",
            "median steps", "steps with 2+ moving"]
    lines = [
        "# Interleaved motion against one robot at a time, in simulation", "",
        f"Generated by `{command}` on "
        f"{datetime.datetime.now().astimezone().strftime('%Y-%m-%d %H:%M %Z')}.", "",
        f"Machine: `{u.system} {u.release} {u.machine}`, {os.cpu_count()} CPUs; "
        f"Python {platform.python_version()}.", "",
        f"Simulated time until every system goal has been visited {args.visits} times "
        f"(round robin, `mrsynth.sim.goals.GoalMonitor`), {len(args.seeds_list)} seeds per "
        f"task and motion model.  Both models run in the same world (same regions, robot "
        f"radius, top speed per robot, start positions from the seed), against the same random "
        f"sensor signal (each sensor toggles with probability {args.toggle_probability:g} every "
        f"{args.period:g} s, a function of the seed and the time only), with the same decision "
        f"period ({args.period:g} s) and arrival criterion.  One robot at a time, a step that "
        f"moves a robot waits for its arrival.  Strategies: solver `{args.solver}`, "
        "synthesized once per task and motion model.", "",
        "| " + " | ".join(head) + " |", "|" + "---|" * len(head),
    ]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    lines += ["", "Strategies:", ""]
    lines += [f"- {t.label}, {m}: {n} nodes, synthesized in {s:.1f} s"
              for (t, m), (n, s) in synth.items()]
    lines += ["", *[f"- {s}" for s in sentences], "",
              "The two strategies are different controllers, synthesized from different games; "
              "a ratio measures what the motion model lets the synthesized strategy do, "
              "including how often it chooses to move robots together (last column).", "",
              "`interleaving_speedup.csv` has every run (seed, simulated seconds, steps, steps "
              "with two or more robots moving, why it stopped); `interleaving_speedup.png` "
              "shows each seed's two times joined by a line.", ""]
    path.write_text("\n".join(lines), encoding="utf-8")
    return sentences


def write_csv(path: Path, runs: Sequence[Run]) -> None:
    """One row per run."""
    with path.open("w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(["task", "motion", "seed", "seconds_to_visits", "steps",
                    "steps_two_or_more_moving", "stopped_by", "wall_seconds"])
        for r in runs:
            w.writerow([r.task, r.motion, r.seed,
                        "" if r.seconds is None else f"{r.seconds:.3f}", r.steps, r.together,
                        r.stopped_by, f"{r.wall_seconds:.2f}"])


def write_plot(path: Path, runs: Sequence[Run], tasks: Sequence[Task], visits: int) -> None:
    """One panel per task: each seed's time under both models, joined, and the medians."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(3.6 * len(tasks) + 0.4, 4.0), layout="constrained")
    FigureCanvasAgg(fig)
    axes = [fig.add_subplot(1, len(tasks), k + 1) for k in range(len(tasks))]
    for ax, task in zip(axes, tasks):
        mine = [r for r in runs if r.task == task.name]
        seeds = sorted({r.seed for r in mine})
        for seed in seeds:
            pair = {r.motion: r.seconds for r in mine if r.seed == seed}
            if all(pair.get(m) is not None for m in MOTIONS):
                ax.plot([0, 1], [pair[m] for m in MOTIONS], color="#bbbbbb", linewidth=0.8,
                        zorder=1)
        for x, m in enumerate(MOTIONS):
            ys = [r.seconds for r in mine if r.motion == m and r.seconds is not None]
            if not ys:
                continue
            jitter = [x + 0.04 * ((k % 5) - 2) for k in range(len(ys))]
            ax.scatter(jitter, ys, s=16, color=COLOURS[m], zorder=2, alpha=0.85)
            med = statistics.median(ys)
            ax.plot([x - 0.22, x + 0.22], [med, med], color="black", linewidth=2, zorder=3)
            ax.annotate(f"{med:.1f} s", (x + 0.24, med), fontsize=8, va="center")
        done = {m: [r.seconds for r in mine if r.motion == m and r.seconds is not None]
                for m in MOTIONS}
        if all(done.values()):
            ratio = statistics.median(done["one-at-a-time"]) / statistics.median(
                done["interleaved"])
            ax.set_title(f"{task.label}\nratio of medians {ratio:.2f}", fontsize=9)
        else:
            ax.set_title(task.label, fontsize=9)
        ax.set_xticks([0, 1], ["interleaved", "one at a time"], fontsize=9)
        ax.set_xlim(-0.5, 1.75)
        ax.set_ylim(bottom=0)
        ax.grid(axis="y", color="#eeeeee")
        for spine in ("top", "right"):
            ax.spines[spine].set_visible(False)
    axes[0].set_ylabel(f"simulated s until every goal is visited {visits}x", fontsize=9)
    fig.savefig(path, dpi=140, facecolor="white")


def parse_args(argv: Sequence[str] | None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--tasks", nargs="+", default=["example1", "patrol-2r-3x3"],
                   help="example1, patrol-<k>r-<rows>x<cols> (default: example1 patrol-2r-3x3)")
    p.add_argument("--seeds", type=int, default=20, help="seeds 0..N-1 (default 20)")
    p.add_argument("--visits", type=int, default=2,
                   help="visits of every system goal to wait for (default 2)")
    p.add_argument("--solver", default="explicit", help="back end (default explicit)")
    p.add_argument("--period", type=float, default=0.5,
                   help="decision period and sensor slot, seconds (default 0.5)")
    p.add_argument("--toggle-probability", type=float, default=0.2,
                   help="chance that a sensor toggles per slot (default 0.2)")
    p.add_argument("--max-steps", type=int, default=5000, help="step budget per run")
    p.add_argument("--max-time", type=float, default=1200.0,
                   help="simulated-time budget per run, seconds")
    p.add_argument("--out", type=Path, default=RESULTS, help="output folder")
    args = p.parse_args(argv)
    args.seeds_list = list(range(args.seeds))
    return args


def main(argv: Sequence[str] | None = None) -> int:
    """Run the experiment; write the CSV, Markdown and PNG; print the sentences."""
    from mrsynth.solvers import synthesize

    args = parse_args(argv)
    tasks = [task_named(n) for n in args.tasks]
    args.out.mkdir(parents=True, exist_ok=True)
    runs: list[Run] = []
    synth: dict[tuple[Task, str], tuple[int, float]] = {}
    for task in tasks:
        for motion in MOTIONS:
            bitgame = task.bitgame(motion)
            result = synthesize(bitgame, args.solver)
            if not result.realizable:
                print(f"{task.name} is unrealizable {motion}: skipped", file=sys.stderr)
                continue
            synth[(task, motion)] = (len(result.strategy), result.seconds)
            print(f"{task.name} {motion}: strategy of {len(result.strategy)} nodes "
                  f"({result.seconds:.1f} s)", flush=True)
            for seed in args.seeds_list:
                runs.append(run_one(bitgame, result.strategy, seed, args, task.name, motion))
    command = "python experiments/interleaving_speedup.py" + (
        " " + " ".join(argv) if argv else "")
    if argv is None and len(sys.argv) > 1:
        command = "python experiments/interleaving_speedup.py " + " ".join(sys.argv[1:])
    write_csv(args.out / "interleaving_speedup.csv", runs)
    sentences = write_markdown(args.out / "interleaving_speedup.md", runs, tasks, args, synth,
                               command)
    write_plot(args.out / "interleaving_speedup.png", runs, tasks, args.visits)
    for s in sentences:
        print(s)
    return 0


if __name__ == "__main__":
    sys.exit(main())
