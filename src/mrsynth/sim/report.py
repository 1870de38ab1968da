"""Words about a simulated run: the summary the command line prints.

For a counterstrategy run, :func:`environment_story` says what the environment did (which
sensors it toggled, which completions it held back) and which system goals were never met, e.g.
"the environment toggles robot1_glass at every step from t = 1.7 s and robot2 never reaches r4:
the system's goal robot2.in(r4) is never met".
"""

from __future__ import annotations

from collections import deque
from typing import Sequence

from ..controller.strategy import Strategy
from ..logic import ast
from .abstraction import DiscreteModel
from .trace import Trace

STOPS = {"steps": "step budget spent", "time": "time budget spent",
         "goals": "every goal visited often enough", "dead end": "the system has no move left",
         "error": "a check failed"}


def moving_together(trace: Trace) -> int:
    """The number of steps (the start not counted) after which two or more robots move."""
    return sum(1 for s in trace.steps[1:] if len(s.moving()) >= 2)


def unmeetable_goals(model: DiscreteModel, strategy: Strategy) -> list[int]:
    """The system goals that no transition reachable in ``strategy`` meets.

    For a counterstrategy these are goals the environment denies in every play, whatever the
    system does.
    """
    met = [False] * len(model.goal_labels)
    seen = set(strategy.initial)
    queue = deque(strategy.initial)
    while queue:
        nid = queue.popleft()
        node = strategy.nodes[nid]
        for sid in node.successors:
            for j, m in enumerate(model.goals_met(node.state, strategy.nodes[sid].state)):
                met[j] = met[j] or m
            if sid not in seen:
                seen.add(sid)
                queue.append(sid)
    return [j for j, m in enumerate(met) if not m]


def _goal_sentence(label: str, formula) -> str:
    if isinstance(formula, ast.Prop) and formula.name == "in":
        return f"{formula.robot} never reaches {formula.arg}"
    if isinstance(formula, ast.Prop) and formula.name == "heading":
        return f"{formula.robot} never heads to {formula.arg}"
    return f"{label} never holds"


def environment_story(trace: Trace, model: DiscreteModel,
                      unmeetable: Sequence[int] = ()) -> str:
    """One sentence on what the environment did in a run and which goals it denied."""
    acts = []
    steps = trace.steps
    for sensor in model.sensors:
        toggles = [b.time for a, b in zip(steps, steps[1:])
                   if a.sensors[sensor] != b.sensors[sensor]]
        if not toggles:
            continue
        after = [s for s in steps[1:] if s.time >= toggles[0] - 1e-9]
        if len(toggles) >= 4 and len(toggles) >= 0.9 * len(after):
            acts.append(f"toggles {sensor} at every step from t = {toggles[0]:.1f} s")
        else:
            acts.append(f"toggles {sensor} {len(toggles)} time{'s' * (len(toggles) != 1)}")
    if model.interleaved:
        for r in model.robots:
            waits = sum(1 for a, b in zip(steps, steps[1:])
                        if a.robots[r].moving and b.robots[r].sensed == a.robots[r].sensed)
            if waits:
                acts.append(f"holds back {r}'s completion for {waits} step{'s' * (waits != 1)}")
    if not acts:
        head = "the environment does nothing but wait"
    elif len(acts) == 1:
        head = f"the environment {acts[0]}"
    else:
        head = f"the environment {', '.join(acts[:-1])} and {acts[-1]}"
    clauses = [head]
    if trace.stopped_by == "dead end":
        clauses.append(f"after {len(steps) - 1} steps its move leaves the system no move its "
                       "safety allows")
    met = trace.meta.get("goals_met", [])
    never = [j for j, count in enumerate(met) if count == 0]
    if never:
        parts = [_goal_sentence(model.goal_labels[j], model.goal_formulas[j]) for j in never]
        goals = ", ".join(model.goal_labels[j] for j in never)
        plural = len(never) > 1
        clause = (f"{' and '.join(parts)}: the system's goal{'s' * plural} {goals} "
                  f"{'are' if plural else 'is'} never met")
        if set(never) <= set(unmeetable):
            clause += " (nor in any play of the counterstrategy)"
        if len(clauses) == 1 and len(acts) <= 1:
            return f"{head} and {clause}"
        clauses.append(clause)
    elif trace.visits:
        low = min(range(len(trace.visits)), key=lambda j: trace.visits[j])
        clauses.append(f"the goal monitor saw {model.goal_labels[low]} {trace.visits[low]} "
                       f"time{'s' * (trace.visits[low] != 1)}")
    return "; ".join(clauses)


def summary_lines(trace: Trace, model: DiscreteModel, *, unmeetable: Sequence[int] = ()
                  ) -> list[str]:
    """The lines the command line prints after a run."""
    n = len(trace.steps) - 1
    lines = [f"{n} steps, {trace.duration:.1f} s simulated "
             f"({STOPS.get(trace.stopped_by, trace.stopped_by)})"]
    if len(trace.robots) > 1:
        lines.append(f"steps with two or more robots moving: {moving_together(trace)} of {n}")
    visits = ", ".join(f"{g} {v}x" for g, v in zip(trace.goals, trace.visits))
    lines.append(f"goals visited: {visits}")
    if trace.goals_done_time is not None:
        lines.append(f"every goal visited as often as asked by t = {trace.goals_done_time:.1f} s")
    if trace.kind == "counterstrategy":
        lines.append(environment_story(trace, model, unmeetable))
    return lines
