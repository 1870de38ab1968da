"""How much sooner robots finish their goals with interleaved motion than one at a time.

Raman & Kress-Gazit (ICRA 2014), Section V: "Allowing multiple robots to progress simultaneously
overcomes inefficiencies resulting from robots awaiting their turn to move".  This script measures
that in the simulator (:mod:`mrsynth.sim`): for each task, motion model and reply rule it
synthesizes a strategy (the fixpoint once per task and model, a strategy per reply rule, each
minimised and checked by the verifier), runs it in the physics world against the same seeded
environment, and records the simulated time until the goal monitor has seen every system goal
``--visits`` times (:class:`mrsynth.sim.goals.GoalMonitor`), and how many steps move two or more
robots at once.

Reply rules (:mod:`mrsynth.solvers.extract`): ``canonical`` keeps still what the pursued goal does
not need; ``progress`` (the default for the interleaved encoding) also advances the other goals;
``time`` takes the reply the time model (:mod:`mrsynth.workspace.timing`) says meets the next goal
soonest, the other robots heading for theirs (:mod:`mrsynth.solvers.timed_extract`).  A rule
ending in ``-any`` takes the goals in any order (the nearest not met in the round), the others
round robin.  The time measured is until the goal monitor has seen ``--visits`` full rounds of
the goals, counted in any order by default (``--rounds any``: every goal once per round, whatever
the order, so that round-robin and any-order strategies compare), and ``--visits 1`` by default:
the first full round.

What is held equal between the runs, so that a ratio measures the motion model and the reply rule
only:

* the physical world: the same regions, robot radius and top speed per robot, time step and
  start positions (drawn from the seed);
* the sensor signal: a function of the time and the seed only
  (:class:`mrsynth.sim.environment.RandomEnvironment`), so all runs see the same toggles at the
  same times;
* the decision period (a step happens at least every ``--period`` seconds) and the arrival
  criterion (a robot's centre one radius deep inside the region).

One robot at a time, a step that moves a robot waits for its arrival before the next step (the
game's motion is instantaneous); sensor changes during the move are seen at the next step.

Tasks: the paper's Example 1 (examples/example1.yaml) and the patrol family
(:func:`mrsynth.comparison.families.patrol`): ``patrol-<k>r-<rows>x<cols>`` with alarm sensors (each
robot keeps a beacon on during its alarm), ``patrol-<k>r-<rows>x<cols>-plain`` without.  A task
whose game is too large for the back end, or whose synthesis fails, is reported as such.
Example 2 is not here: it has no strategy one robot at a time.

Outputs (``experiments/results/`` or ``--out``): ``interleaving_speedup.csv`` (one row per task,
motion, reply rule and seed), ``interleaving_speedup.md`` (medians, shares of steps with two or
more robots moving, controller sizes, ratios one-at-a-time / interleaved, and the targets as
measured), ``interleaving_speedup.png`` (each seed's times, one panel per task).

Run ``python experiments/interleaving_speedup.py`` (``--help`` for the options); the quick
``--seeds 3 --tasks example1`` takes about a minute.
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
REPLIES = ("progress", "canonical", "time", "canonical-any", "time-any")
#: the one-robot-at-a-time configuration the ratios divide by (its default reply rule)
BASELINE = ("one-at-a-time", "canonical")
COLOURS = {("interleaved", "progress"): "#1f77b4", ("interleaved", "canonical"): "#7fb2d9",
           ("interleaved", "time"): "#2ca02c", ("interleaved", "time-any"): "#17becf",
           ("interleaved", "canonical-any"): "#9edae5",
           ("one-at-a-time", "canonical"): "#d62728", ("one-at-a-time", "progress"): "#f08a8b",
           ("one-at-a-time", "time"): "#ff7f0e", ("one-at-a-time", "time-any"): "#ffbb78",
           ("one-at-a-time", "canonical-any"): "#c49c94"}
DEFAULT_TASKS = ["example1", "patrol-2r-3x3", "patrol-2r-3x3-plain", "patrol-2r-4x4",
                 "patrol-2r-4x4-plain", "patrol-3r-3x3", "patrol-3r-3x3-plain", "patrol-3r-4x4",
                 "patrol-3r-4x4-plain"]
PAPER_EXAMPLE1_STATES = 204


@dataclass(frozen=True)
class Task:
    """A task of the experiment: a name and how to build its bit-level game."""

    name: str
    label: str
    spec: str  # a task file under the repository, or "patrol:k:rows:cols:sensors"

    def bitgame(self, motion: str):
        from mrsynth.comparison.families import patrol
        from mrsynth.encodings import encode_bits
        from mrsynth.spec.loading import LoadOptions, load_bitgame

        if self.spec.startswith("patrol:"):
            k, rows, cols, sensors = (int(x) for x in self.spec.split(":")[1:])
            return encode_bits(patrol(k, rows, cols, sensors=bool(sensors)), motion)
        return load_bitgame(ROOT / self.spec, LoadOptions(motion=motion))

    @property
    def is_patrol(self) -> bool:
        return self.spec.startswith("patrol:")

    @property
    def robots(self) -> int:
        return int(self.spec.split(":")[1]) if self.is_patrol else 2


def known_tasks() -> dict[str, Task]:
    """The tasks the script knows by name (patrol-KrRxC[-plain] for any k, rows, cols also works)."""
    return {"example1": Task("example1", "Example 1 (2 robots, 2x2, glass and metal)",
                             "examples/example1.yaml")}


def task_named(name: str) -> Task:
    """A known task, or a patrol ``patrol-<k>r-<rows>x<cols>`` (alarms) or ``...-plain``."""
    tasks = known_tasks()
    if name in tasks:
        return tasks[name]
    try:
        parts = name.split("-")
        plain = parts[-1] == "plain"
        _, robots, grid = parts[:-1] if plain else parts
        if _ != "patrol":
            raise ValueError(name)
        k = int(robots.rstrip("r"))
        rows, cols = (int(x) for x in grid.split("x"))
    except ValueError:
        raise SystemExit(f"unknown task {name!r}: use one of {', '.join(tasks)} or "
                         "patrol-<k>r-<rows>x<cols>[-plain]") from None
    return Task(name, f"patrol, {k} robots on {rows}x{cols}, " + ("no sensors" if plain
                                                                   else "alarms"),
                f"patrol:{k}:{rows}:{cols}:{0 if plain else 1}")


@dataclass
class Controller:
    """A strategy of one task, motion model and reply rule, with how it was made."""

    strategy: object
    nodes: int
    nodes_unminimized: int
    verified: bool
    fixpoint_seconds: float
    extract_seconds: float
    minimize_seconds: float


@dataclass
class Run:
    """One simulated run."""

    task: str
    motion: str
    reply: str
    seed: int
    seconds: float | None      # simulated time until every goal was visited N times
    steps: int
    together: int              # steps after which two or more robots move
    stopped_by: str
    wall_seconds: float


def run_one(bitgame, strategy, seed: int, args: argparse.Namespace, task: str,
            motion: str, reply: str) -> Run:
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
        stop_after_visits=args.visits, sample_period=1.0, goal_rounds=args.rounds))
    return Run(task, motion, reply, seed, trace.goals_done_time, len(trace.steps) - 1,
               moving_together(trace), trace.stopped_by, time.perf_counter() - start)


def quartiles(xs: Sequence[float]) -> tuple[float, float, float]:
    """Lower quartile, median and upper quartile (inclusive method)."""
    if len(xs) == 1:
        return xs[0], xs[0], xs[0]
    q = statistics.quantiles(xs, n=4, method="inclusive")
    return q[0], q[1], q[2]


Config = tuple[str, str]  # (motion, reply rule)


def _median_done(runs: Sequence[Run]) -> float | None:
    done = [r.seconds for r in runs if r.seconds is not None]
    return statistics.median(done) if done else None


def _share_together(runs: Sequence[Run]) -> float | None:
    steps = sum(r.steps for r in runs)
    return sum(r.together for r in runs) / steps if steps else None


def ratio(runs: Sequence[Run], task: str, config: Config, baseline: Config = BASELINE
          ) -> float | None:
    """Median time of ``baseline`` over median time of ``config`` on ``task``."""
    mine = _median_done([r for r in runs if r.task == task and (r.motion, r.reply) == config])
    base = _median_done([r for r in runs if r.task == task and (r.motion, r.reply) == baseline])
    return None if mine is None or base is None else base / mine


def summarize(runs: Sequence[Run], tasks: Sequence[Task], configs: Sequence[Config],
              controllers: dict) -> tuple[list[list[str]], list[str]]:
    """The Markdown table's rows and the sentences under it."""
    rows, sentences = [], []
    for task in tasks:
        for config in configs:
            mine = [r for r in runs if r.task == task.name and (r.motion, r.reply) == config]
            ctl = controllers.get((task.name, config))
            size = f"{ctl.nodes} ({ctl.nodes_unminimized})" if isinstance(ctl, Controller) \
                else "-"
            if not mine:
                rows.append([task.label, *config, "-", "-", "-", "-", "-", "-", size])
                continue
            done = sorted(r.seconds for r in mine if r.seconds is not None)
            steps = [r.steps for r in mine]
            share = _share_together(mine)
            if done:
                lo, med, hi = quartiles(done)
                cells = [f"{med:.1f}", f"{lo:.1f} – {hi:.1f}", f"{done[0]:.1f} – {done[-1]:.1f}"]
            else:
                cells = ["-", "-", "-"]
            rows.append([task.label, *config, f"{len(done)}/{len(mine)}", *cells,
                         f"{statistics.median(steps):.0f}",
                         "-" if share is None else f"{100 * share:.0f} %", size])
        base = [r for r in runs if r.task == task.name and (r.motion, r.reply) == BASELINE]
        for config in configs:
            if config[0] != "interleaved":
                continue
            inter = [r for r in runs if r.task == task.name and (r.motion, r.reply) == config]
            q = ratio(runs, task.name, config)
            if q is None:
                continue
            by_seed = {r.seed: r.seconds for r in base if r.seconds is not None}
            per_seed = sorted(by_seed[r.seed] / r.seconds for r in inter
                              if r.seconds is not None and r.seed in by_seed)
            faster = sum(1 for x in per_seed if x > 1)
            sentences.append(
                f"{task.label}, interleaved with {config[1]} replies: median "
                f"{_median_done(inter):.1f} s against {_median_done(base):.1f} s one robot at a "
                f"time ({BASELINE[1]} replies), a ratio of {q:.2f}; per seed "
                f"{per_seed[0]:.2f} to {per_seed[-1]:.2f} (median "
                f"{statistics.median(per_seed):.2f}), faster in {faster} of {len(per_seed)} seeds; "
                f"{100 * (_share_together(inter) or 0):.0f} % of its steps move two or more "
                "robots.")
        missing = [r for r in runs if r.task == task.name and r.seconds is None]
        if missing:
            sentences.append(f"{task.label}: {len(missing)} runs ran out of their budget "
                             f"({', '.join(f'{r.motion}/{r.reply} seed {r.seed}' for r in missing[:5])}"
                             f"{', ...' if len(missing) > 5 else ''}).")
        for config in configs:
            ctl = controllers.get((task.name, config))
            if isinstance(ctl, str):
                sentences.append(f"{task.label}, {config[0]} with {config[1]} replies: no "
                                 f"strategy ({ctl}).")
    return rows, sentences


def targets(runs: Sequence[Run], tasks: Sequence[Task], controllers: dict,
            sizes: dict[tuple[str, str], int | str]) -> list[str]:
    """The issue's targets, each as measured: met, not met, or not measured."""
    out = []
    names = {t.name: t for t in tasks}
    rules = sorted({r.reply for r in runs if r.motion == "interleaved"})
    new_rules = [r for r in rules if r.startswith("time") or r.endswith("-any")]

    def verdict(ok: bool | None) -> str:
        return {True: "met", False: "NOT met", None: "not measured"}[ok]

    # interleaved against one robot at a time, each rule against the same rule one at a time
    for want, bound, pick in [
            ("Example 1", 1.6, lambda t: t.name == "example1"),
            ("3 robots patrolling 3x3 and 4x4", 2.2, lambda t: t.is_patrol and t.robots == 3)]:
        for rule in rules:
            measured = [(t, ratio(runs, t.name, ("interleaved", rule), ("one-at-a-time", rule)))
                        for t in tasks if pick(t)]
            measured = [(t, q) for t, q in measured if q is not None]
            if not measured:
                continue
            text = "; ".join(f"{t.label}: {q:.2f}" for t, q in measured)
            ok = all(q >= bound for _, q in measured)
            out.append(f"Interleaved against one robot at a time, both with {rule} replies, "
                       f"{want}: at least {bound}x wanted; measured {text}: {verdict(ok)}.")
    # the new rules against today's progress controllers
    for rule in new_rules:
        measured = [(t, ratio(runs, t.name, ("interleaved", rule), ("interleaved", "progress")))
                    for t in tasks if t.is_patrol or t.name == "example1"]
        measured = [(t, q) for t, q in measured if q is not None]
        if not measured:
            continue
        text = "; ".join(f"{t.label}: {q:.2f}" for t, q in measured)
        ok = all(q >= 1.2 for _, q in measured)
        out.append(f"Interleaved {rule} against interleaved progress (today's default), every "
                   f"patrol and Example 1: at least 1.2x (20 % faster) wanted; measured {text}: "
                   f"{verdict(ok)}.")
    for rule in rules:
        shares = [(names[n], _share_together([r for r in runs if r.task == n
                                              and (r.motion, r.reply) == ("interleaved", rule)]))
                  for n in names if names[n].is_patrol]
        shares = [(t, x) for t, x in shares if x is not None]
        if shares:
            text = "; ".join(f"{t.label}: {100 * x:.0f} %" for t, x in shares)
            out.append(f"Steps with two or more robots moving, interleaved {rule}: {text}.")
    if sizes:
        text = "; ".join(f"{solver} {reply}: {n}" for (solver, reply), n in sorted(sizes.items()))
        numbers = [n for n in sizes.values() if isinstance(n, int)]
        ok = all(n <= PAPER_EXAMPLE1_STATES for n in numbers) if numbers else None
        out.append(f"Example 1 interleaved, at most {PAPER_EXAMPLE1_STATES} nodes after "
                   f"minimisation on every back end: measured {text}: {verdict(ok)} for the back "
                   "ends measured.")
    return out


def write_markdown(path: Path, runs, tasks, configs, args, controllers: dict,
                   sizes: dict, command: str) -> list[str]:
    """Write the Markdown report; return its sentences."""
    rows, sentences = summarize(runs, tasks, configs, controllers)
    goals = targets(runs, tasks, controllers, sizes)
    u = platform.uname()
    head = ["task", "motion", "replies", "runs done", "median s", "quartiles s", "range s",
            "median steps", "steps with 2+ moving", "nodes (as extracted)"]
    lines = [
        "# Interleaved motion against one robot at a time, in simulation", "",
        f"Generated by `{command}` on "
        f"{datetime.datetime.now().astimezone().strftime('%Y-%m-%d %H:%M %Z')}.", "",
        f"Machine: `{u.system} {u.release} {u.machine}`, {os.cpu_count()} CPUs; "
        f"Python {platform.python_version()}; load average (1, 5, 15 min) at the end: "
        f"{' '.join(f'{x:.2f}' for x in os.getloadavg())} (the machine is shared; the times "
        "below are simulated seconds, not wall time).", "",
        f"Simulated time until the goal monitor has seen {args.visits} full round(s) of the "
        f"system goals ({'in any order' if args.rounds == 'any' else 'round robin'}, "
        f"`mrsynth.sim.goals.GoalMonitor`), {len(args.seeds_list)} seeds per "
        f"task, motion model and reply rule.  All runs of a task share the world (regions, robot "
        f"radius, top speed per robot, start positions from the seed) and the random sensor "
        f"signal (each sensor toggles with probability {args.toggle_probability:g} every "
        f"{args.period:g} s, a function of the seed and the time only), with the same decision "
        f"period ({args.period:g} s) and arrival criterion.  One robot at a time, a step that "
        f"moves a robot waits for its arrival.  Strategies: solver `{args.solver}`, one "
        "fixpoint per task and motion model, one strategy per reply rule, "
        + ("simulated as extracted (not minimised)" if args.no_minimize else
           f"minimised (`mrsynth.controller.minimize`, mode `{args.minimize}`)")
        + " and checked by the verifier.  Ratios in the sentences are one robot at a time "
        f"({BASELINE[1]} replies, its default) over interleaved; in the targets, one robot at a "
        "time with the same reply rule over interleaved.  Reply rules ending in `-any` take the "
        "goals in any order.", "",
        "## Targets, as measured", "", *[f"- {g}" for g in goals], "",
        "## Runs", "",
        "| " + " | ".join(head) + " |", "|" + "---|" * len(head),
    ]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    lines += ["", "Strategies (nodes after minimisation, as extracted; seconds of the fixpoint, "
              "the extraction and the minimisation):", ""]
    for (task, config), ctl in controllers.items():
        label = next(t.label for t in tasks if t.name == task)
        if isinstance(ctl, Controller):
            lines.append(f"- {label}, {config[0]}, {config[1]}: {ctl.nodes} nodes "
                         f"({ctl.nodes_unminimized} as extracted), "
                         f"{'verified' if ctl.verified else 'VERIFICATION FAILED'}; "
                         f"{ctl.fixpoint_seconds:.1f} s + {ctl.extract_seconds:.1f} s + "
                         f"{ctl.minimize_seconds:.1f} s")
        else:
            lines.append(f"- {label}, {config[0]}, {config[1]}: no strategy ({ctl})")
    if sizes:
        lines += ["", "Example 1 interleaved on other back ends (nodes after minimisation):", ""]
        lines += [f"- {solver}, {reply}: {n}" for (solver, reply), n in sorted(sizes.items())]
    lines += ["", *[f"- {s}" for s in sentences], "",
              "The strategies are different controllers, synthesized from different games (one "
              "per motion model) with different reply rules; a ratio measures what the motion "
              "model and the reply rule let the synthesized strategy do, including how often it "
              "moves robots together (the column of steps with two or more robots moving).", "",
              "`interleaving_speedup.csv` has every run (seed, simulated seconds, steps, steps "
              "with two or more robots moving, why it stopped); `interleaving_speedup.png` "
              "shows each seed's times, one panel per task.", ""]
    path.write_text("\n".join(lines), encoding="utf-8")
    return goals + sentences


def write_csv(path: Path, runs: Sequence[Run]) -> None:
    """One row per run."""
    with path.open("w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(["task", "motion", "reply", "seed", "seconds_to_visits", "steps",
                    "steps_two_or_more_moving", "stopped_by", "wall_seconds"])
        for r in runs:
            w.writerow([r.task, r.motion, r.reply, r.seed,
                        "" if r.seconds is None else f"{r.seconds:.3f}", r.steps, r.together,
                        r.stopped_by, f"{r.wall_seconds:.2f}"])


def write_plot(path: Path, runs: Sequence[Run], tasks: Sequence[Task],
               configs: Sequence[Config], visits: int) -> None:
    """One panel per task: each seed's time per configuration, joined, and the medians."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    shown = [t for t in tasks if any(r.task == t.name for r in runs)] or list(tasks[:1])
    cols = min(3, len(shown))
    rows_n = -(-len(shown) // cols)
    fig = Figure(figsize=(4.4 * cols + 0.4, 3.8 * rows_n), layout="constrained")
    FigureCanvasAgg(fig)
    names = {"interleaved": "inter.", "one-at-a-time": "one"}
    for k, task in enumerate(shown):
        ax = fig.add_subplot(rows_n, cols, k + 1)
        mine = [r for r in runs if r.task == task.name]
        for seed in sorted({r.seed for r in mine}):
            ys = [next((r.seconds for r in mine if r.seed == seed
                        and (r.motion, r.reply) == c), None) for c in configs]
            xs = [x for x, y in zip(range(len(configs)), ys) if y is not None]
            ax.plot(xs, [y for y in ys if y is not None], color="#cccccc", linewidth=0.7,
                    zorder=1)
        for x, config in enumerate(configs):
            ys = [r.seconds for r in mine if (r.motion, r.reply) == config
                  and r.seconds is not None]
            if not ys:
                continue
            jitter = [x + 0.04 * ((j % 5) - 2) for j in range(len(ys))]
            ax.scatter(jitter, ys, s=14, color=COLOURS.get(config, "#555555"), zorder=2,
                       alpha=0.85)
            med = statistics.median(ys)
            ax.plot([x - 0.22, x + 0.22], [med, med], color="black", linewidth=2, zorder=3)
            ax.annotate(f"{med:.1f}", (x + 0.24, med), fontsize=7, va="center")
        q = ratio(runs, task.name, ("interleaved", "progress"))
        ax.set_title(task.label + ("" if q is None else f"\nratio (progress) {q:.2f}"),
                     fontsize=8)
        ax.set_xticks(range(len(configs)), [f"{names[m]}\n{r}" for m, r in configs],
                      fontsize=7)
        ax.set_xlim(-0.5, len(configs) - 0.2)
        ax.set_ylim(bottom=0)
        ax.grid(axis="y", color="#eeeeee")
        for spine in ("top", "right"):
            ax.spines[spine].set_visible(False)
        if k % cols == 0:
            ax.set_ylabel(f"simulated s until every goal is met {visits}x", fontsize=8)
    fig.savefig(path, dpi=120, facecolor="white")


def parse_args(argv: Sequence[str] | None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--tasks", nargs="+", default=DEFAULT_TASKS,
                   help="example1, patrol-<k>r-<rows>x<cols>[-plain] (default: "
                        + " ".join(DEFAULT_TASKS) + ")")
    p.add_argument("--replies", nargs="+", choices=REPLIES, default=list(REPLIES),
                   help="reply rules of the interleaved strategies (default: all)")
    p.add_argument("--one-at-a-time-replies", nargs="+", choices=REPLIES,
                   default=list(REPLIES),
                   help="reply rules one robot at a time (default: all)")
    p.add_argument("--seeds", type=int, default=20, help="seeds 0..N-1 (default 20)")
    p.add_argument("--visits", type=int, default=1,
                   help="full rounds of the system goals to wait for (default 1)")
    p.add_argument("--rounds", choices=("any", "round-robin"), default="any",
                   help="how the goal monitor counts a round: every goal once in any order "
                        "(default) or the goals in their order")
    p.add_argument("--solver", default="explicit", help="back end (default explicit)")
    p.add_argument("--size-solvers", nargs="*", default=[], metavar="SOLVER",
                   help="also build Example 1's interleaved strategies with these back ends and "
                        "report their sizes after minimisation")
    p.add_argument("--minimize", choices=("keep-progress", "smallest"), default="keep-progress",
                   help="minimisation mode of mrsynth.controller.minimize (default keep-progress)")
    p.add_argument("--no-minimize", action="store_true",
                   help="simulate the strategies as extracted (sizes are reported either way)")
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


def controllers_of(bitgame, solver: str, replies: Sequence[str], *, minimized: bool = True,
                   mode: str = "keep-progress") -> dict[str, Controller | str]:
    """One fixpoint, then a minimised, verified strategy per reply rule (or why there is none)."""
    from mrsynth.errors import MrsynthError
    from mrsynth.controller.minimize import minimize
    from mrsynth.solvers import get_backend
    from mrsynth.solvers.extract import extract_strategy
    from mrsynth.solvers.fixpoint import winning_region
    from mrsynth.solvers.synthesis import is_realizable
    from mrsynth.verifier import verify

    start = time.perf_counter()
    try:
        backend = get_backend(solver)(bitgame)
        fp = winning_region(backend)
    except MrsynthError as err:
        return {reply: f"{type(err).__name__}: {err}" for reply in replies}
    except MemoryError:
        return {reply: "out of memory" for reply in replies}
    if not is_realizable(backend, fp):
        return {reply: "unrealizable" for reply in replies}
    fixpoint_seconds = time.perf_counter() - start
    out: dict[str, Controller | str] = {}
    for reply in replies:
        t0 = time.perf_counter()
        rule, _, order = reply.partition("-")
        try:
            extracted = extract_strategy(backend, fp, reply=rule,
                                         goal_order="any" if order == "any" else "round-robin")
        except MrsynthError as err:
            out[reply] = f"{type(err).__name__}: {err}"
            continue
        except MemoryError:
            out[reply] = "out of memory"
            continue
        t1 = time.perf_counter()
        small = minimize(bitgame, extracted, mode=mode) if minimized else extracted
        t2 = time.perf_counter()
        out[reply] = Controller(small, len(small), len(extracted), verify(bitgame, small).ok,
                                fixpoint_seconds, t1 - t0, t2 - t1)
    return out


def main(argv: Sequence[str] | None = None) -> int:
    """Run the experiment; write the CSV, Markdown and PNG; print the targets and sentences."""
    args = parse_args(argv)
    tasks = [task_named(n) for n in args.tasks]
    configs: list[Config] = [("interleaved", r) for r in args.replies] + [
        ("one-at-a-time", r) for r in args.one_at_a_time_replies]
    if BASELINE not in configs:
        configs.append(BASELINE)
    args.out.mkdir(parents=True, exist_ok=True)
    runs: list[Run] = []
    controllers: dict[tuple[str, Config], Controller | str] = {}
    command = "python experiments/interleaving_speedup.py" + (
        " " + " ".join(argv) if argv else "")
    if argv is None and len(sys.argv) > 1:
        command = "python experiments/interleaving_speedup.py " + " ".join(sys.argv[1:])

    def report(sizes: dict) -> list[str]:
        """Write the CSV, Markdown and PNG of the runs so far; return the sentences."""
        write_csv(args.out / "interleaving_speedup.csv", runs)
        sentences = write_markdown(args.out / "interleaving_speedup.md", runs, tasks, configs,
                                   args, controllers, sizes, command)
        write_plot(args.out / "interleaving_speedup.png", runs, tasks, configs, args.visits)
        return sentences

    for task in tasks:
        for motion in MOTIONS:
            replies = [r for m, r in configs if m == motion]
            made = controllers_of(task.bitgame(motion), args.solver, replies,
                                  minimized=not args.no_minimize, mode=args.minimize)
            bitgame = task.bitgame(motion)
            for reply, ctl in made.items():
                controllers[(task.name, (motion, reply))] = ctl
                if not isinstance(ctl, Controller):
                    print(f"{task.name} {motion} {reply}: no strategy ({ctl})", file=sys.stderr)
                    continue
                print(f"{task.name} {motion} {reply}: {ctl.nodes} nodes ({ctl.nodes_unminimized} "
                      f"as extracted), verified {ctl.verified}", flush=True)
                if not ctl.verified:
                    continue
                for seed in args.seeds_list:
                    runs.append(run_one(bitgame, ctl.strategy, seed, args, task.name, motion,
                                        reply))
        report({})  # the tasks so far, in case a later one does not finish
    sizes: dict[tuple[str, str], int | str] = {}
    ex1 = [t for t in tasks if t.name == "example1"]
    if ex1:
        for (name, (motion, reply)), ctl in controllers.items():
            if name == "example1" and motion == "interleaved" and isinstance(ctl, Controller):
                sizes[(args.solver, reply)] = ctl.nodes
        for solver in args.size_solvers:
            for reply, ctl in controllers_of(ex1[0].bitgame("interleaved"), solver,
                                             args.replies, mode=args.minimize).items():
                sizes[(solver, reply)] = ctl.nodes if isinstance(ctl, Controller) else ctl
                print(f"example1 interleaved {solver} {reply}: {sizes[(solver, reply)]} nodes",
                      flush=True)
    if args.no_minimize:
        sizes = {}  # the paper's 204 states compare with minimised controllers only
    for s in report(sizes):
        print(s)
    return 0


if __name__ == "__main__":
    sys.exit(main())
