"""How long the robots take to move between regions: the workspace's time model.

A motion from region ``a`` into an adjacent region ``b`` follows the path the simulator's motion
controllers drive (:class:`mrsynth.sim.motion.GateController`): from ``a``'s interior point to the
*crossing point* of the two regions (the midpoint of their shared edge) and on to ``b``'s interior
point.  Its time is the length of that path over the robot's speed.  The time between two regions
that are not adjacent is that of the quickest chain of motions (Dijkstra over the adjacency graph).

These are estimates for choosing between replies (:mod:`mrsynth.solvers.timed_extract`), not the
simulated times: a robot that goes on through ``b`` without stopping cuts the corner at ``b``'s
interior point, and the simulator's robots slow down before the points where they stop.

The speed of a robot is its task file's optional ``speed`` (length units per second), by default
:data:`DEFAULT_SPEED`; a time model without speeds measures time in length units.

Examples
--------
>>> from mrsynth.workspace import grid_workspace
>>> ws = grid_workspace(1, 3)
>>> motion_time(ws, "r1", "r2", speed=2.0)
0.5
>>> travel_times(ws, speed=1.0)["r1"]["r3"]
2.0
"""

from __future__ import annotations

import math

from ..errors import WorkspaceError
from .regions import Point, Workspace

#: the speed of a robot whose task gives none (length units per second)
DEFAULT_SPEED = 1.0


def crossing_point(workspace: Workspace, a: str, b: str) -> Point:
    """The midpoint of the boundary adjacent regions ``a`` and ``b`` share (their longest common
    segment, where the simulator's gate is).

    Raises
    ------
    WorkspaceError
        If the regions are not adjacent.
    """
    (p, q) = workspace.shared_edge(a, b)
    return ((p[0] + q[0]) / 2, (p[1] + q[1]) / 2)


def check_speed(speed: object) -> float:
    """``speed`` as a float if it is a positive finite number; raise :class:`ValueError` if not."""
    if isinstance(speed, bool) or not isinstance(speed, (int, float)) \
            or not math.isfinite(speed) or speed <= 0:
        raise ValueError(f"a speed must be a positive number, not {speed!r}")
    return float(speed)


def motion_time(workspace: Workspace, a: str, b: str, *, speed: float = DEFAULT_SPEED) -> float:
    """The time of one motion from ``a`` into the adjacent region ``b`` (0 when ``a == b``).

    Raises
    ------
    WorkspaceError
        If the regions are different and not adjacent.
    """
    if a == b:
        return 0.0
    speed = check_speed(speed)
    gate = crossing_point(workspace, a, b)
    length = (math.dist(workspace.interior_point(a), gate)
              + math.dist(gate, workspace.interior_point(b)))
    return length / speed


def motion_times(workspace: Workspace, *, speed: float = DEFAULT_SPEED
                 ) -> dict[tuple[str, str], float]:
    """The time of every motion between adjacent regions, both directions."""
    out: dict[tuple[str, str], float] = {}
    for a in workspace.names:
        for b in workspace.neighbours(a):
            out[(a, b)] = motion_time(workspace, a, b, speed=speed)
    return out


def travel_times(workspace: Workspace, *, speed: float = DEFAULT_SPEED
                 ) -> dict[str, dict[str, float]]:
    """The quickest time from every region to every region it can reach (itself at 0)."""
    import networkx as nx

    graph = nx.DiGraph()
    graph.add_nodes_from(workspace.names)
    for (a, b), t in motion_times(workspace, speed=speed).items():
        graph.add_edge(a, b, weight=t)
    return {a: dict(lengths) for a, lengths in nx.all_pairs_dijkstra_path_length(graph)}


class TravelTimes:
    """The travel times of each robot at its speed, computed when first asked for.

    Parameters
    ----------
    workspace
        The regions.
    speeds
        Robot name -> speed (``None``: :data:`DEFAULT_SPEED`).

    Raises
    ------
    WorkspaceError
        A speed that is not a positive number.
    """

    def __init__(self, workspace: Workspace, speeds: dict[str, float | None]) -> None:
        self.workspace = workspace
        self.speeds: dict[str, float] = {}
        for robot, speed in speeds.items():
            try:
                self.speeds[robot] = DEFAULT_SPEED if speed is None else check_speed(speed)
            except ValueError as err:
                raise WorkspaceError(f"robot {robot}: {err}") from None
        self._tables: dict[float, dict[str, dict[str, float]]] = {}

    def __repr__(self) -> str:
        return f"TravelTimes({len(self.workspace.names)} regions, speeds {self.speeds})"

    def of(self, robot: str) -> dict[str, dict[str, float]]:
        """Region -> region -> quickest time of ``robot`` (regions it cannot reach are missing)."""
        speed = self.speeds[robot]
        if speed not in self._tables:
            self._tables[speed] = travel_times(self.workspace, speed=speed)
        return self._tables[speed]

    def time(self, robot: str, a: str, b: str) -> float:
        """The quickest time of ``robot`` from ``a`` to ``b`` (``inf`` when it cannot reach it)."""
        return self.of(robot).get(a, {}).get(b, math.inf)
