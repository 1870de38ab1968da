"""Run a strategy as a hybrid controller in the physics world (Raman & Kress-Gazit, Sec. III-E).

"Given an automaton ..., all relevant controllers are invoked simultaneously to bring about an
instantaneous change in state."  The executor keeps the current strategy node and, per robot,
the region it is *sensed* in and the region its motion controller is *activating*; between
discrete steps the physics runs at a fixed time step.

Interleaved motion (SEMANTICS.md 2b)
    A robot's sensed region ``c_i`` changes only when its centre has entered the activated region
    ``a_i`` (a *completion*).  A discrete step happens whenever an input changes (a completion or
    a sensor event) or when the decision period has passed since the last step; the step takes
    the strategy's transition to the successor whose input bits are the sensed regions and
    sensor values, and sets every robot's controller to the successor's ``a_i``.  At most one
    completion per step (the interleaving assumption): robots that arrive in the same tick are
    completed in consecutive steps, at the same time.
One robot at a time (SEMANTICS.md 2a)
    Motion is instantaneous in the game: a step that changes ``loc_i`` sends robot ``i`` to the
    new region, and the next step waits for its arrival.  Steps happen on arrival, on a sensor
    event or when the decision period has passed, never while a robot is on its way.
Counterstrategy (unrealizable specifications)
    The environment's winning play is acted out: at each node the counterstrategy chooses the
    next inputs (sensor values and, with interleaved motion, which completion happens); the
    simulator makes a completing robot arrive, holds every other moving robot before the shared
    edge, and takes the step on arrival (or at the decision period when nothing completes).  The
    system's replies, which the counterstrategy leaves open, are chosen by the executor: one that
    meets the goal the goal monitor waits for if there is one, otherwise one at random (seeded).

Checks (each raises :class:`~mrsynth.errors.SimulationError` naming the time, step and robots):
two robots sensed in one region, two robot bodies touching, a robot outside the workspace, an
observed state without a transition in the strategy, and an activation the motion controllers
cannot carry out (a region not adjacent, two robots moving in one step one at a time).
"""

from __future__ import annotations

import logging
import math
from collections import deque
from dataclasses import dataclass
from typing import TYPE_CHECKING, Sequence

from ..controller.strategy import Strategy, StrategyNode
from ..encodings import names
from ..errors import SimulationError
from ..game.bits import BitGame
from ..workspace import geometry
from .abstraction import DiscreteModel, NodeView
from .environment import Environment, ScriptedEnvironment
from .goals import GoalMonitor
from .motion import GateController, MotionController
from .trace import RobotSnapshot, Trace, TraceStep
from .world import World, WorldOptions

if TYPE_CHECKING:
    import numpy as np

log = logging.getLogger(__name__)

_EPS = 1e-9


@dataclass(frozen=True, kw_only=True)
class ExecutorOptions:
    """When steps happen and when a run ends.

    Attributes
    ----------
    decision_period
        Seconds after the last discrete step at which a step happens although no input changed.
    max_steps
        The run ends after this many discrete steps (the start not counted).
    max_time
        The run ends at this simulated time (``None``: 20 s per step, a guard against a run in
        which nothing happens).
    sample_period
        Seconds between two recorded positions (for drawing).
    stop_after_visits
        End the run as soon as the goal monitor has seen every system goal this many times.
    arrival_depth
        How deep (in robot radii, measured from the edge it crossed) a robot's centre must be
        inside the activated region for the arrival to count.  With 0 a centre that has just
        crossed the edge completes the motion, and a strategy that sends the robot straight
        back makes it chatter on the edge; the default 1 means the whole disc has crossed.
    goal_rounds
        How the goal monitor counts a round (:class:`mrsynth.sim.goals.GoalMonitor`):
        ``round-robin`` (the goals in their order) or ``any`` (every goal once, in any order).
    """

    decision_period: float = 0.5
    max_steps: int = 200
    max_time: float | None = None
    sample_period: float = 0.1
    stop_after_visits: int | None = None
    arrival_depth: float = 1.0
    goal_rounds: str = "round-robin"

    def __post_init__(self) -> None:
        if not self.decision_period > 0:
            raise SimulationError(f"decision period {self.decision_period!r} is not positive")
        if isinstance(self.max_steps, bool) or not isinstance(self.max_steps, int) \
                or self.max_steps < 0:
            raise SimulationError(f"max_steps must be an integer >= 0, got {self.max_steps!r}")
        if self.max_time is not None and not self.max_time > 0:
            raise SimulationError(f"max_time {self.max_time!r} is not positive")
        if not self.sample_period > 0:
            raise SimulationError(f"sample period {self.sample_period!r} is not positive")
        if not 0 <= self.arrival_depth <= 5:
            raise SimulationError(f"arrival depth {self.arrival_depth!r} is not in [0, 5] radii")
        if self.goal_rounds not in GoalMonitor.ORDERS:
            raise SimulationError(f"goal rounds {self.goal_rounds!r}: use one of "
                                  f"{', '.join(GoalMonitor.ORDERS)}")


class Executor:
    """Play a strategy or counterstrategy in a pymunk world.

    Parameters
    ----------
    bitgame
        The bit-level game of a task (from a task file or :func:`mrsynth.encodings.encode_bits`).
    strategy
        A strategy (then ``environment`` gives the sensors) or a counterstrategy (then it is the
        environment, and ``environment`` must be ``None``).
    environment
        The sensor model; ``None`` with a strategy means sensors that stay false.
    rng
        The run's only source of randomness: start positions and the system's replies to a
        counterstrategy.
    world_options, options
        The physics and the stepping.
    controller
        The motion controller (default: :class:`~mrsynth.sim.motion.GateController`).

    Raises
    ------
    SimulationError
        When the game was not made from a task, or the environment does not fit the kind of
        strategy.
    """

    def __init__(self, bitgame: BitGame, strategy: Strategy, *,
                 environment: Environment | None = None, rng: np.random.Generator,
                 world_options: WorldOptions = WorldOptions(),
                 options: ExecutorOptions = ExecutorOptions(),
                 controller: MotionController | None = None) -> None:
        self.model = DiscreteModel(bitgame)
        if tuple(strategy.variables) != tuple(bitgame.state_bits):
            raise SimulationError("the strategy's variables are not the game's state bits "
                                  "(another encoding or region encoding?)")
        if strategy.kind == "counterstrategy" and environment is not None:
            raise SimulationError("a counterstrategy is the environment: give no other one")
        self.strategy = strategy
        self.counter = strategy.kind == "counterstrategy"
        self.environment = environment if environment is not None or self.counter else \
            ScriptedEnvironment(self.model.sensors, description="sensors stay false")
        self.options = options
        world_rng, self._choice_rng = rng.spawn(2)
        self.world = World(self.model.workspace, self.model.starts, world_rng, world_options)
        self.controller = controller if controller is not None else GateController(
            self.model.workspace, self.world.speed, self.world.radius)
        self.monitor = GoalMonitor(len(self.model.goal_labels), self.options.goal_rounds)
        self._max_time = options.max_time if options.max_time is not None else \
            20.0 * max(options.max_steps, 1)
        self._successor_index: dict[int, dict[tuple[int, ...], int]] = {}
        self.trace = Trace(
            spec=self.model.task.name, motion=self.model.motion, kind=strategy.kind,
            environment=("counterstrategy" if self.counter else self.environment.description),
            robots=self.model.robots,
            regions={r.name: r.polygon for r in self.model.workspace.regions},
            radius=self.world.radius, dt=self.world.dt, goals=self.model.goal_labels,
            meta={"sensors": {names.proposition(r.name, s): [r.name, s]
                              for r in self.model.task.robots for s in r.sensors},
                  "decision_period": options.decision_period,
                  "speed": self.world.speed})
        robots = self.model.robots
        self.here: dict[str, str] = dict(self.model.starts)
        self.target: dict[str, str] = dict(self.model.starts)
        self.sensors: dict[str, bool] = {s: False for s in self.model.sensors}
        self.node: StrategyNode | None = None
        self.view: NodeView | None = None
        self.steps = 0
        self._last_step_time = 0.0
        self._pending: deque[str] = deque()
        self._next_sample = 0.0
        self._regions: dict[str, str | None] = {r: None for r in robots}
        self._env_move: tuple[dict[str, str], dict[str, bool]] | None = None
        self._rejected: dict[str, bool] | None = None
        options_used = bitgame.source.meta.get("options")
        self._one_completion = getattr(options_used, "at_most_one_completion", True)

    # ------------------------------------------------------------------ public
    def run(self) -> Trace:
        """Simulate until the step or time budget is spent, the goals are visited or the
        counterstrategy reaches a dead end.

        Returns
        -------
        Trace
            The run.

        Raises
        ------
        SimulationError
            When a check fails; the partial trace is the error's ``trace`` attribute.
        """
        self._start()
        stop = None
        while stop is None:
            stop = self._stop_reason()
            if stop is None:
                self._tick()
        self.trace.stopped_by = stop
        self.trace.visits = list(self.monitor.visits)
        self.trace.meta["goals_met"] = list(self.monitor.met)
        self._sample(force=True)
        log.info("simulated %d steps, %.1f s (%s)", self.steps, self.world.time, stop)
        return self.trace

    # ------------------------------------------------------------------ start
    def _start(self) -> None:
        strategy = self.strategy
        if not strategy.initial:
            raise SimulationError("the strategy has no initial node")
        starts = self.model.starts
        if self.counter:
            pick = int(self._choice_rng.integers(len(strategy.initial)))
            node = strategy.nodes[strategy.initial[pick]]
        else:
            self.sensors = dict(self.environment.initial())
            key = self.model.input_bits(starts, self.sensors)
            matches = [strategy.nodes[i] for i in strategy.initial
                       if self.model.input_part(strategy.nodes[i]) == key]
            if not matches and not self.environment.strict:
                matches = [strategy.nodes[i] for i in strategy.initial
                           if self.model.view(strategy, strategy.nodes[i]).sensed == starts]
            if not matches:
                raise SimulationError(
                    "no initial node of the strategy matches the start: robots in "
                    + ", ".join(f"{r} {starts[r]}" for r in self.model.robots)
                    + (", sensors " + ", ".join(f"{s}={int(v)}" for s, v in self.sensors.items())
                       if self.sensors else ""))
            node = matches[0]
        view = self.model.view(strategy, node)
        if view.sensed != starts:
            raise SimulationError(f"the initial node {node.id} puts the robots in {view.sensed}, "
                                  f"not at their starts {starts}")
        self.sensors = dict(view.sensors)
        self._enter(node, view)
        self._record("start", ())
        self._sample(force=True)

    # ------------------------------------------------------------------ the loop
    def _stop_reason(self) -> str | None:
        if self.counter and self._env_move is None:
            return "dead end"
        goal = self.options.stop_after_visits
        if goal is not None and self.monitor.rounds >= goal:
            return "goals"
        if self.steps >= self.options.max_steps:
            return "steps"
        if self.world.time >= self._max_time - _EPS:
            return "time"
        return None

    def _tick(self) -> None:
        world = self.world
        for r in self.model.robots:
            pos = world.position(r)
            v = self.controller.velocity(
                pos, self.here[r], self.target[r],
                inside_target=self.model.workspace.region_at(pos) == self.target[r],
                hold=self._held(r))
            world.set_velocity(r, v)
        contacts = world.step()
        if contacts:
            a, b = sorted(contacts[0], key=self.model.robots.index)
            self._fail(f"robots {a} and {b} touch at {self._where(a)} and {self._where(b)}",
                       (a, b))
        closest = world.closest_pair()
        if closest is not None and closest[0] < -1e-6 * world.size:
            _, a, b = closest
            self._fail(f"robots {a} and {b} overlap at {self._where(a)} and {self._where(b)}",
                       (a, b))
        self._regions = {r: world.region_of(r) for r in self.model.robots}
        for r, region in self._regions.items():
            if region is None:
                self._fail(f"robot {r} left the workspace at {self._where(r)}", (r,))
        self._sample()
        for r in self.model.robots:
            if self.here[r] != self.target[r] and r not in self._pending and self._arrived(r):
                self._pending.append(r)
        if self.counter:
            self._counter_tick()
        elif self.model.interleaved:
            self._interleaved_tick()
        else:
            self._one_at_a_time_tick()

    def _arrived(self, robot: str) -> bool:
        """Whether ``robot``'s centre is inside its activated region, ``arrival_depth`` radii
        beyond the edge it crossed."""
        here, target = self.here[robot], self.target[robot]
        if self._regions[robot] != target:
            return False
        depth = self.options.arrival_depth * self.world.radius
        if depth <= 0 or not self.model.workspace.adjacent(here, target):
            return True
        edge = self.model.workspace.shared_edge(here, target)
        return geometry.point_segment_distance(self.world.position(robot), edge) >= depth

    def _due(self) -> bool:
        return self.world.time - self._last_step_time >= self.options.decision_period - _EPS

    def _sensors_changed(self, sensors_now: dict[str, bool]) -> bool:
        """Whether the environment's sensors differ from the last step's (a proposal the strategy
        did not admit counts as no change until the environment proposes something else)."""
        return sensors_now != self.sensors and sensors_now != self._rejected

    def _held(self, robot: str) -> bool:
        """Whether the counterstrategy withholds ``robot``'s completion in its next move."""
        if not (self.counter and self.model.interleaved) or self._env_move is None:
            return False
        sensed_next, _ = self._env_move
        return self.here[robot] != self.target[robot] and sensed_next[robot] == self.here[robot]

    # ---- interleaved motion, strategy
    def _interleaved_tick(self) -> None:
        sensors_now = self.environment.sensors_at(self.world.time)
        changed = self._sensors_changed(sensors_now)
        if not (self._pending or changed or self._due()):
            return
        first = True
        while (first or self._pending) and self.steps < self.options.max_steps:
            causes = []
            sensed_next = dict(self.here)
            # one completion per step, unless the game drops the interleaving assumption
            for _ in range(min(1, len(self._pending)) if self._one_completion
                           else len(self._pending)):
                r = self._pending.popleft()
                if self.target[r] != self.here[r] and self._arrived(r):
                    sensed_next[r] = self.target[r]
                    causes.append(f"completion {r}")
            sensors_next = sensors_now if first else dict(self.sensors)
            causes += [f"sensor {s}" for s in self.model.sensors
                       if sensors_next[s] != self.sensors[s]]
            self._strategy_step(sensed_next, sensors_next, causes)
            first = False
        self._last_step_time = self.world.time

    # ---- one robot at a time, strategy
    def _one_at_a_time_tick(self) -> None:
        arrived = self._arrivals()
        if any(self.here[r] != self.target[r] for r in self.model.robots):
            return
        sensors_now = self.environment.sensors_at(self.world.time)
        changed = self._sensors_changed(sensors_now)
        if not (arrived or changed or self._due()):
            return
        causes = [f"arrival {r}" for r in arrived]
        causes += [f"sensor {s}" for s in self.model.sensors if sensors_now[s] != self.sensors[s]]
        self._strategy_step(dict(self.here), sensors_now, causes)
        self._last_step_time = self.world.time

    def _arrivals(self) -> list[str]:
        """One robot at a time: the robots that arrived in this tick (their region is updated)."""
        arrived = []
        while self._pending:
            r = self._pending.popleft()
            self.here[r] = self.target[r]
            arrived.append(r)
        if arrived:
            self._check_regions()
        return arrived

    def _strategy_step(self, sensed_next: dict[str, str], sensors_next: dict[str, bool],
                       causes: list[str]) -> None:
        self._check_regions(sensed_next)
        succ = self._successor(sensed_next, sensors_next)
        if succ is None and not self.environment.strict and sensors_next != self.sensors:
            succ = self._successor(sensed_next, self.sensors)
            if succ is not None:
                log.debug("t=%.2f: the strategy does not admit sensors %s; kept %s",
                          self.world.time, sensors_next, self.sensors)
                self._rejected = dict(sensors_next)
                sensors_next = dict(self.sensors)
                causes = [c for c in causes if not c.startswith("sensor ")]
        if succ is None:
            inputs = ", ".join([f"{r} in {sensed_next[r]}" for r in self.model.robots]
                               * self.model.interleaved
                               + [f"{s}={int(v)}" for s, v in sensors_next.items()])
            self._fail(f"strategy node {self.node.id} has no transition for the observed inputs "
                       f"({inputs or 'none'})", self.model.robots)
        self._take(succ, sensed_next, causes or ["period"])

    def _successor(self, sensed: dict[str, str], sensors: dict[str, bool]) -> StrategyNode | None:
        index = self._successor_index.get(self.node.id)
        if index is None:
            index = {}
            for sid in self.node.successors:
                index.setdefault(self.model.input_part(self.strategy.nodes[sid]), sid)
            self._successor_index[self.node.id] = index
        sid = index.get(self.model.input_bits(sensed, sensors))
        return None if sid is None else self.strategy.nodes[sid]

    # ---- counterstrategy
    def _counter_tick(self) -> None:
        sensed_next, sensors_next = self._env_move
        if self.model.interleaved:
            completing = [r for r in self.model.robots if sensed_next[r] != self.here[r]]
            if not all(self._arrived(r) for r in completing):
                return
            if not (completing or self._due()):
                return
            self._pending.clear()
            causes = [f"completion {r}" for r in completing]
        else:
            arrived = self._arrivals()
            if any(self.here[r] != self.target[r] for r in self.model.robots):
                return
            if not (arrived or self._due()):
                return
            causes = [f"arrival {r}" for r in arrived]
        causes += [f"sensor {s}" for s in self.model.sensors
                   if sensors_next[s] != self.sensors[s]]
        self._check_regions(sensed_next if self.model.interleaved else None)
        choices = [self.strategy.nodes[s] for s in self.node.successors]
        self._take(self._system_reply(choices), sensed_next if self.model.interleaved
                   else dict(self.here), causes or ["period"])
        self._last_step_time = self.world.time

    def _system_reply(self, choices: list[StrategyNode]) -> StrategyNode:
        """The system's answer to the counterstrategy's move.

        Preferred: a reply that meets the goal the goal monitor waits for; then one that brings
        the robots of that goal's ``robot.in(region)`` propositions closest to their regions;
        ties are broken at random (with the run's generator).
        """
        awaited = self.monitor.pointer
        places = self.model.goal_places[awaited]

        def score(node: StrategyNode) -> tuple[int, int]:
            met = self.model.goals_met(self.node.state, node.state)[awaited]
            view = self.model.view(self.strategy, node)
            dist = min((self.model.hops(view.activated[r], g) for r, g in places), default=0)
            return (0 if met else 1, dist)

        scores = [score(n) for n in choices]
        best = min(scores)
        pool = [n for n, s in zip(choices, scores) if s == best]
        return pool[int(self._choice_rng.integers(len(pool)))]

    # ---- the common part of a step
    def _take(self, succ: StrategyNode, sensed_next: dict[str, str], causes: list[str]) -> None:
        view = self.model.view(self.strategy, succ)
        if self.model.interleaved and view.sensed != sensed_next:
            self._fail(f"strategy node {succ.id} senses the robots in {view.sensed}, but they are "
                       f"in {sensed_next}", self.model.robots)
        met = self.monitor.observe(self.model.goals_met(self.node.state, succ.state),
                                   changed=succ.state != self.node.state)
        self.steps += 1
        self.here = dict(sensed_next)
        self.sensors = dict(view.sensors)
        self._enter(succ, view)
        self._record(", ".join(causes), met)

    def _enter(self, node: StrategyNode, view: NodeView) -> None:
        """Make ``node`` current: set the controllers, check they can do what it asks."""
        old_target = dict(self.target)
        self.node, self.view = node, view
        self.target = dict(view.activated)
        ws = self.model.workspace
        for r in self.model.robots:
            t, h = self.target[r], self.here[r]
            if t != h and not ws.adjacent(h, t):
                self._fail(f"strategy node {node.id} activates {t} for {r}, which is not adjacent "
                           f"to its region {h}", (r,))
        if not self.model.interleaved:
            moving = [r for r in self.model.robots if self.target[r] != old_target[r]]
            if len(moving) > 1 and self.steps > 0:
                self._fail(f"strategy node {node.id} moves {', '.join(moving)} at once, one robot "
                           "at a time", tuple(moving))
        if self.counter:
            if node.successors:
                move = self.strategy.nodes[node.successors[0]]
                nxt = self.model.view(self.strategy, move)
                self._env_move = (nxt.sensed, nxt.sensors)
                if self.model.interleaved:
                    for r in self.model.robots:
                        if nxt.sensed[r] not in (self.here[r], self.target[r]):
                            self._fail(f"the counterstrategy senses {r} in {nxt.sensed[r]}, "
                                       f"neither its region {self.here[r]} nor its activation "
                                       f"{self.target[r]}", (r,))
            else:
                self._env_move = None

    # ------------------------------------------------------------------ checks
    def _check_regions(self, sensed: dict[str, str] | None = None) -> None:
        sensed = self.here if sensed is None else sensed
        seen: dict[str, str] = {}
        for r in self.model.robots:
            region = sensed[r]
            if region in seen:
                self._fail(f"robots {seen[region]} and {r} are both sensed in {region}",
                           (seen[region], r))
            seen[region] = r

    def _where(self, robot: str) -> str:
        x, y = self.world.position(robot)
        return f"({x:.3f}, {y:.3f})"

    def _fail(self, message: str, robots: Sequence[str]) -> None:
        t = self.world.time
        err = SimulationError(f"t = {t:.2f} s, step {self.steps}: {message}")
        err.time, err.step, err.robots = t, self.steps, tuple(robots)
        self.trace.error = str(err)
        self.trace.stopped_by = "error"
        self.trace.visits = list(self.monitor.visits)
        self._sample(force=True)
        err.trace = self.trace
        raise err

    # ------------------------------------------------------------------ recording
    def _record(self, event: str, met: tuple[int, ...]) -> None:
        world = self.world
        robots = {r: RobotSnapshot(world.position(r), self.here[r], self.target[r],
                                   self.here[r] != self.target[r])
                  for r in self.model.robots}
        self.trace.steps.append(TraceStep(
            step=self.steps, time=world.time, node=self.node.id, event=event, robots=robots,
            sensors=dict(self.sensors), actions=dict(self.view.actions), goals_met=met))
        goal = self.options.stop_after_visits
        if goal is not None and self.trace.goals_done_time is None and self.monitor.rounds >= goal:
            self.trace.goals_done_time = world.time

    def _sample(self, *, force: bool = False) -> None:
        t = self.world.time
        if force or t >= self._next_sample - _EPS:
            ps = tuple(self.world.position(r) for r in self.model.robots)
            if not (self.trace.samples and math.isclose(self.trace.samples[-1][0], t)):
                self.trace.samples.append((t, ps))
            if not force:
                self._next_sample = t + self.options.sample_period


def generators(seed: int) -> tuple[np.random.Generator, np.random.Generator]:
    """The run's generator and the environment's, both from ``seed`` and independent.

    Runs with one seed under different motion models see the same environment (its generator
    is not shared with the start positions or the system's choices).
    """
    import numpy as np

    run, env = np.random.SeedSequence(seed).spawn(2)
    return np.random.default_rng(run), np.random.default_rng(env)


def simulate(bitgame: BitGame, strategy: Strategy, *, environment: Environment | None = None,
             rng: np.random.Generator, world_options: WorldOptions = WorldOptions(),
             options: ExecutorOptions = ExecutorOptions()) -> Trace:
    """Run an :class:`Executor` to its end; return the trace.

    Raises
    ------
    SimulationError
        When a check fails (the partial trace is the error's ``trace`` attribute).
    """
    return Executor(bitgame, strategy, environment=environment, rng=rng,
                    world_options=world_options, options=options).run()
