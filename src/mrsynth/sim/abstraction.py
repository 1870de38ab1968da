"""The discrete side of a simulated run: reading and writing the states of a strategy.

A :class:`DiscreteModel` knows, for a bit-level game made from a task by a motion encoding,
which game variables are the robots' regions and sensors, how to build the input bits of an
observation (sensed regions and sensor values) and how to read the regions a strategy node
activates.  It also evaluates the system goals on a transition, for the goal monitor.

Variable names follow :mod:`mrsynth.encodings.names`: interleaved motion has the environment's
``c_<robot>`` (sensed region) and the system's ``a_<robot>`` (activation); one robot at a time has
the system's ``loc_<robot>``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping, Sequence

from ..controller.strategy import Strategy, StrategyNode
from ..encodings import names
from ..errors import SimulationError
from ..game.bits import BitGame
from ..logic import ast
from ..task.task import Task


INTERLEAVED, ONE_AT_A_TIME = "interleaved", "one-at-a-time"


@dataclass(frozen=True)
class NodeView:
    """What a strategy node says about the robots, decoded.

    ``sensed`` is the region each robot is sensed in (interleaved: ``c_i``; one at a time: the
    ``loc_i`` of the node), ``activated`` the region it is driven to (``a_i``; one at a time
    ``loc_i`` again), ``sensors`` and ``actions`` the Boolean inputs and outputs.
    """

    sensed: dict[str, str]
    activated: dict[str, str]
    sensors: dict[str, bool]
    actions: dict[str, bool]


class DiscreteModel:
    """The robots' variables of a bit-level game made from a task.

    Parameters
    ----------
    bitgame
        A game made by :func:`mrsynth.encodings.encode_bits` or
        :func:`mrsynth.spec.loading.load_bitgame` from a task file.

    Raises
    ------
    SimulationError
        When the game was not made from a task (a slugs file has no workspace to simulate).
    """

    def __init__(self, bitgame: BitGame) -> None:
        import networkx as nx

        meta = bitgame.source.meta
        task = meta.get("task")
        if not isinstance(task, Task) or meta.get("motion") not in (INTERLEAVED, ONE_AT_A_TIME):
            raise SimulationError("only games made from a task file can be simulated: this one "
                                  "has no workspace and robots")
        self.bitgame = bitgame
        self.task: Task = task
        self.motion: str = meta["motion"]
        self.robots: tuple[str, ...] = task.robot_names
        self.workspace = task.workspace
        self.regions: tuple[str, ...] = task.workspace.names
        if self.motion == INTERLEAVED:
            self.sensed_var = {r: names.sensed(r) for r in self.robots}
            self.activation_var = {r: names.activation(r) for r in self.robots}
        else:
            self.sensed_var = {r: names.location(r) for r in self.robots}
            self.activation_var = dict(self.sensed_var)
        region_vars = set(self.sensed_var.values()) | set(self.activation_var.values())
        self.sensors: tuple[str, ...] = tuple(
            v.name for v in bitgame.source.inputs if v.is_bool and v.name not in region_vars)
        self.actions: tuple[str, ...] = tuple(
            v.name for v in bitgame.source.outputs if v.is_bool and v.name not in region_vars)
        self.sensor_owner = {names.proposition(r.name, s): r.name
                             for r in task.robots for s in r.sensors}
        self._n_inputs = len(bitgame.input_bits)
        self._goals = bitgame.game.sys_goals
        self._bits = bitgame.state_bits
        # the encodings add no system goals, so the game's goals are the task's, in order
        user = task.sys_liveness if len(task.sys_liveness) == len(bitgame.game.sys_liveness) \
            else ()
        if not bitgame.game.sys_liveness:
            self.goal_labels: tuple[str, ...] = ("true",)
            self.goal_formulas: tuple[ast.Formula | None, ...] = (None,)
        elif user:
            self.goal_labels = tuple(ast.to_text(f) for f in user)
            self.goal_formulas = tuple(user)
        else:
            self.goal_labels = tuple(ast.to_text(f) for f in bitgame.game.sys_liveness)
            self.goal_formulas = (None,) * len(bitgame.game.sys_liveness)
        graph = self.workspace.adjacency()
        self._hops = {a: dict(d) for a, d in nx.all_pairs_shortest_path_length(graph)}
        #: per goal, the (robot, region) pairs of its ``robot.in(region)`` propositions
        self.goal_places: tuple[tuple[tuple[str, str], ...], ...] = tuple(
            () if f is None else tuple(dict.fromkeys(
                (a.robot, a.arg) for a in ast.atoms(f)
                if isinstance(a, ast.Prop) and a.name in ("in", "heading")))
            for f in self.goal_formulas)

    def hops(self, a: str, b: str) -> int:
        """The number of region changes on a shortest path from region ``a`` to ``b``."""
        return self._hops[a][b]

    @property
    def interleaved(self) -> bool:
        """Whether motion is interleaved (activation and completion apart)."""
        return self.motion == INTERLEAVED

    @property
    def starts(self) -> dict[str, str]:
        """Robot -> start region."""
        return {r.name: r.start for r in self.task.robots}

    # ------------------------------------------------------------------ bits
    def _value(self, variable: str, value: str | bool) -> int | bool:
        dom = self.bitgame.source.variable(variable).domain
        return value if dom is None else dom.index_of(value)

    def input_bits(self, sensed: Mapping[str, str], sensors: Mapping[str, bool]
                   ) -> tuple[int, ...]:
        """The input part of a state: the sensed regions (interleaved only) and sensor values."""
        values: dict[str, int | bool] = {s: bool(sensors[s]) for s in self.sensors}
        if self.interleaved:
            for r in self.robots:
                values[self.sensed_var[r]] = self._value(self.sensed_var[r], sensed[r])
        bits = self.bitgame.encode_values(values)
        return tuple(int(bits[b]) for b in self.bitgame.input_bits)

    def view(self, strategy: Strategy, node: StrategyNode) -> NodeView:
        """The decoded robot regions, sensors and actions of ``node``."""
        values = self.bitgame.decode_state(node.state)
        for r in self.robots:
            if values.get(self.sensed_var[r]) is None or values.get(self.activation_var[r]) is None:
                raise SimulationError(f"strategy node {node.id} has no valid region for {r}")
        return NodeView(
            sensed={r: str(values[self.sensed_var[r]]) for r in self.robots},
            activated={r: str(values[self.activation_var[r]]) for r in self.robots},
            sensors={s: bool(values[s]) for s in self.sensors},
            actions={a: bool(values[a]) for a in self.actions},
        )

    def goals_met(self, state: Sequence[int], nxt: Sequence[int]) -> list[bool]:
        """Which system goals the transition ``state -> nxt`` satisfies."""
        env = {(n, False): bool(v) for n, v in zip(self._bits, state)}
        env.update({(n, True): bool(v) for n, v in zip(self._bits, nxt)})
        return [bool(ast.evaluate(g, env)) for g in self._goals]

    def input_part(self, node: StrategyNode) -> tuple[int, ...]:
        """The input bits of ``node``."""
        return tuple(node.state[: self._n_inputs])
