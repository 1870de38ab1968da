"""A play of a strategy as a sensor event file that ``mrsynth simulate`` replays in physics.

In a play the user decides when each robot completes its motion; in the simulator a robot
completes when its body arrives.  The event times are therefore found by acting the play out
in the simulator itself: the play's sensor values are given to an
:class:`~mrsynth.sim.executor.Executor` step by step, each change once the robots are sensed
where the play had them before that step (and at least one decision period after the last
change), and the times at which the changes were made are written down.  A run of ``mrsynth
simulate SPEC --environment EVENTS.yaml`` with the same seed and decision period sees the same
sensor values at the same times, so it is that run again: the robots visit the regions of the
play, in its order.  A play that holds a robot back while a sensor changes (a completion the
physics makes at once) is followed as far as the physics allows; a change the robots cannot
catch up with is made after :data:`WAIT` seconds all the same.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Sequence

from ..controller.strategy import StrategyNode
from ..errors import PlayError
from ..sim.abstraction import DiscreteModel
from ..sim.executor import Executor, ExecutorOptions, generators
from ..sim.trace import Trace

#: Simulated seconds a sensor change waits for the robots to reach the play's regions.
WAIT = 10.0


@dataclass
class _Follow:
    """An environment that gives the play's sensor values, one step after another."""

    plan: list[tuple[dict[str, str], dict[str, bool]]]
    period: float
    strict: bool = True
    description: str = "the play"
    executor: Executor | None = None
    cursor: int = 0
    since: float = 0.0
    changes: list[tuple[float, int, dict[str, bool]]] = field(default_factory=list)

    @property
    def done(self) -> bool:
        return self.cursor >= len(self.plan) - 1

    def initial(self) -> dict[str, bool]:
        return dict(self.plan[0][1])

    def sensors_at(self, time: float) -> dict[str, bool]:
        here = self.executor.here if self.executor is not None else {}
        while not self.done:
            sensed, sensors = self.plan[self.cursor]
            nxt_sensed, nxt_sensors = self.plan[self.cursor + 1]
            waited = time - self.since
            if nxt_sensors == sensors:  # a completion, or nothing: wait for the robots
                if here == nxt_sensed or nxt_sensed == sensed or waited > WAIT:
                    self.cursor += 1
                    continue
                break
            if (here == sensed and waited >= self.period) or waited > WAIT:
                self.cursor += 1
                self.since = time
                self.changes.append((time, self.cursor, {s: v for s, v in nxt_sensors.items()
                                                         if v != sensors[s]}))
            break
        return dict(self.plan[self.cursor][1])


@dataclass
class Recording:
    """The timed sensor events of a play and the simulated run they came from."""

    initial: dict[str, bool]
    events: list[tuple[float, int, dict[str, bool]]]
    trace: Trace
    seed: int
    period: float

    def yaml(self, model: DiscreteModel, *, spec: str | None = None) -> str:
        """The event file: ``- {time: t, robot1.glass: true}`` a line, with the replay command."""
        owner = {s: f"{model.sensor_owner[s]}.{s[len(model.sensor_owner[s]) + 1:]}"
                 if s in model.sensor_owner else s for s in model.sensors}
        cmd = (f"mrsynth simulate {spec or 'SPEC'} --encoding {model.motion} "
               f"--environment EVENTS.yaml --seed {self.seed} --period {self.period:g}")
        lines = ["# The environment's moves of a play (mrsynth play), timed in the simulator.",
                 f"# Replay: {cmd}"]

        def entry(t: float, values: dict[str, bool], note: str) -> str:
            body = ", ".join([f"time: {t:.3f}"] + [f"{owner[s]}: {'true' if v else 'false'}"
                                                    for s, v in values.items()])
            return f"- {{{body}}}  # {note}"

        if self.initial:
            lines.append(entry(0.0, self.initial, "the start"))
        for t, k, values in self.events:
            lines.append(entry(t, values, f"step {k} of the play"))
        if not self.initial and not self.events:
            lines.append("[]")
        return "\n".join(lines) + "\n"


def record(bitgame, strategy, nodes: Sequence[StrategyNode], *, seed: int = 0,
           period: float = 0.5) -> Recording:
    """Act the play ``nodes`` (a path of ``strategy`` from an initial node) out in the simulator.

    Parameters
    ----------
    bitgame, strategy
        The game of a task file and its strategy.
    nodes
        The play's nodes, the start first.
    seed, period
        The run's seed and decision period (``simulate --seed``, ``--period``).

    Raises
    ------
    PlayError
        For a counterstrategy (acted out by ``simulate --environment counterstrategy``).
    SimulationError
        When the game has no workspace, or a check of the run fails.
    """
    if strategy.kind != "strategy":
        raise PlayError("an unrealizable task has no strategy to replay: the environment's "
                        "counterstrategy is acted out by mrsynth simulate --environment "
                        "counterstrategy")
    model = DiscreteModel(bitgame)
    plan = []
    for node in nodes:
        view = model.view(strategy, node)
        plan.append((dict(view.sensed), dict(view.sensors)))
    changes = sum(1 for a, b in zip(plan, plan[1:]) if a[1] != b[1])
    limit = 4.0 + 3.0 * (len(plan) + changes)
    for _ in range(4):
        follow = _Follow(plan, period)
        run_rng, _ = generators(seed)
        executor = Executor(bitgame, strategy, environment=follow, rng=run_rng,
                            options=ExecutorOptions(decision_period=period, max_steps=100_000,
                                                    max_time=limit))
        follow.executor = executor
        trace = executor.run()
        if follow.done:
            break
        limit *= 2
    # floor to the millisecond: the replay sees each change at the tick the recording made it
    events = [(math.floor(t * 1000) / 1000, k, v) for t, k, v in follow.changes]
    return Recording(dict(plan[0][1]), events, trace, seed, period)
