"""The record of a simulated run, and its JSON form.

A :class:`Trace` holds one :class:`TraceStep` per discrete step (the time, the strategy node,
what caused the step, and per robot its position, sensed region, activated region and whether it
is moving; the sensor values; the system goals the step's transition met) and the robots'
positions sampled at a fixed period between steps, for drawing.  It also keeps the workspace's
polygons, so that a trace file can be drawn without the task.

JSON layout (``version`` 1)::

    {"version": 1, "spec": ..., "motion": ..., "kind": "strategy" | "counterstrategy",
     "environment": ..., "robots": [...], "radius": r, "dt": dt,
     "regions": {"r1": [[x, y], ...], ...}, "goals": ["robot2.in(r4)", ...],
     "steps": [{"step": k, "time": t, "node": id, "event": ..., "sensors": {...},
                "goals_met": [j, ...],
                "robots": {"robot1": {"position": [x, y], "sensed": "r1",
                                      "activated": "r2", "moving": true}, ...}}, ...],
     "samples": [[t, [[x1, y1], [x2, y2], ...]], ...],
     "visits": [...], "outcome": ..., "stopped_by": ...}
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..errors import SimulationError

TRACE_VERSION = 1

Point = tuple[float, float]


@dataclass(frozen=True)
class RobotSnapshot:
    """One robot at one discrete step."""

    position: Point
    sensed: str
    activated: str
    moving: bool


@dataclass(frozen=True)
class TraceStep:
    """One discrete step: the state after the step's transition.

    ``event`` says what caused the step: ``"start"``, ``"completion robot1"``,
    ``"sensor robot1_glass"``, ``"period"`` or, one robot at a time, ``"arrival robot1"``;
    several causes are joined with ``", "``.  ``goals_met`` are the indices of the system goals
    the transition into this step satisfies.
    """

    step: int
    time: float
    node: int
    event: str
    robots: dict[str, RobotSnapshot]
    sensors: dict[str, bool]
    actions: dict[str, bool] = field(default_factory=dict)
    goals_met: tuple[int, ...] = ()

    def moving(self) -> tuple[str, ...]:
        """The robots that are moving after this step."""
        return tuple(r for r, s in self.robots.items() if s.moving)


@dataclass
class Trace:
    """A simulated run.

    Attributes
    ----------
    spec, motion, kind, environment
        What was simulated: the task's name, the motion model, ``"strategy"`` or
        ``"counterstrategy"``, and a description of the environment.
    robots
        Robot names in team order.
    regions
        Region name -> polygon.
    radius, dt
        The robots' radius and the physics time step.
    goals
        The system goals' text, in game order.
    steps
        The discrete steps, the first one the start.
    samples
        ``(time, positions)`` with positions in robot order, at the sampling period.
    visits
        How often the goal monitor saw each goal met (see
        :class:`mrsynth.sim.goals.GoalMonitor`).
    stopped_by
        Why the run ended: ``"steps"``, ``"time"``, ``"goals"`` or ``"dead end"``.
    error
        The message of the check that failed, or ``None``.
    """

    spec: str
    motion: str
    kind: str
    environment: str
    robots: tuple[str, ...]
    regions: dict[str, tuple[Point, ...]]
    radius: float
    dt: float
    goals: tuple[str, ...]
    steps: list[TraceStep] = field(default_factory=list)
    samples: list[tuple[float, tuple[Point, ...]]] = field(default_factory=list)
    visits: list[int] = field(default_factory=list)
    goals_done_time: float | None = None
    stopped_by: str = ""
    error: str | None = None
    meta: dict[str, Any] = field(default_factory=dict)

    @property
    def duration(self) -> float:
        """The simulated time of the run: the last sample or step."""
        times = [s.time for s in self.steps[-1:]] + [t for t, _ in self.samples[-1:]]
        return max(times, default=0.0)

    # ------------------------------------------------------------------ JSON
    def to_dict(self) -> dict[str, Any]:
        """The JSON-ready form (see the module docstring)."""

        def pt(p: Point) -> list[float]:
            return [round(float(p[0]), 5), round(float(p[1]), 5)]

        return {
            "version": TRACE_VERSION, "spec": self.spec, "motion": self.motion,
            "kind": self.kind, "environment": self.environment, "robots": list(self.robots),
            "radius": self.radius, "dt": self.dt,
            "regions": {n: [pt(p) for p in poly] for n, poly in self.regions.items()},
            "goals": list(self.goals),
            "steps": [{
                "step": s.step, "time": round(s.time, 6), "node": s.node, "event": s.event,
                "sensors": dict(s.sensors), "actions": dict(s.actions),
                "goals_met": list(s.goals_met),
                "robots": {r: {"position": pt(o.position), "sensed": o.sensed,
                               "activated": o.activated, "moving": o.moving}
                           for r, o in s.robots.items()},
            } for s in self.steps],
            "samples": [[round(t, 6), [pt(p) for p in ps]] for t, ps in self.samples],
            "visits": list(self.visits), "goals_done_time": self.goals_done_time,
            "stopped_by": self.stopped_by, "error": self.error, "meta": self.meta,
        }

    def to_json(self) -> str:
        """The JSON text."""
        return json.dumps(self.to_dict(), indent=1, sort_keys=False)

    def write(self, path: str | os.PathLike) -> None:
        """Write the JSON text to ``path``."""
        Path(path).write_text(self.to_json() + "\n", encoding="utf-8")

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> "Trace":
        """A trace from its JSON form.

        Raises
        ------
        SimulationError
            When ``data`` is not a trace of a known version.
        """
        if not isinstance(data, dict) or data.get("version") != TRACE_VERSION:
            raise SimulationError("not a simulation trace of version 1")
        try:
            steps = [TraceStep(
                step=s["step"], time=s["time"], node=s["node"], event=s["event"],
                sensors=dict(s["sensors"]), actions=dict(s.get("actions", {})),
                goals_met=tuple(s.get("goals_met", ())),
                robots={r: RobotSnapshot(tuple(o["position"]), o["sensed"], o["activated"],
                                         bool(o["moving"]))
                        for r, o in s["robots"].items()},
            ) for s in data["steps"]]
            return cls(
                spec=data["spec"], motion=data["motion"], kind=data["kind"],
                environment=data["environment"], robots=tuple(data["robots"]),
                regions={n: tuple(tuple(p) for p in poly) for n, poly in data["regions"].items()},
                radius=data["radius"], dt=data["dt"], goals=tuple(data["goals"]), steps=steps,
                samples=[(t, tuple(tuple(p) for p in ps)) for t, ps in data["samples"]],
                visits=list(data.get("visits", [])),
                goals_done_time=data.get("goals_done_time"),
                stopped_by=data.get("stopped_by", ""), error=data.get("error"),
                meta=dict(data.get("meta", {})))
        except (KeyError, TypeError, ValueError) as err:
            raise SimulationError(f"malformed simulation trace: {err}") from err


def read_trace(path: str | os.PathLike) -> Trace:
    """Read a trace written by :meth:`Trace.write`.

    Raises
    ------
    SimulationError
        When the file is not a trace.
    OSError
        When it cannot be read.
    """
    try:
        data = json.loads(Path(path).read_text(encoding="utf-8"))
    except json.JSONDecodeError as err:
        raise SimulationError(f"{path}: not JSON: {err}") from err
    return Trace.from_dict(data)
