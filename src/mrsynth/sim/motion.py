"""Motion controllers: the continuous side of the activation of a region (paper, Sec. III-E).

The paper's simulation used "naive controllers [that] set the robot's velocity towards the
centroid of the next region".  :class:`GateController` does that through the middle of the
boundary the two regions share, so that a robot crosses into the activated region where the
regions are adjacent and never cuts a corner through a third region:

* target = the region the robot is in: drive to the region's interior point and stop there
  (holding still);
* target = an adjacent region, robot not in it yet: drive to the *gate*, a point just inside the
  target behind the midpoint of the shared edge;
* robot inside the target: drive to the target's interior point and stop there;
* ``hold=True`` (an environment that withholds a completion): drive to a point just before the
  shared edge, on the robot's side, and stop there.

Controllers are stateless: the velocity is a function of the position and the two regions.
Straight lines stay inside convex regions; for non-convex ones a robot may brush a wall.
"""

from __future__ import annotations

import math
from typing import Protocol

from ..errors import SimulationError
from ..workspace import Workspace

Point = tuple[float, float]


class MotionController(Protocol):
    """What the executor asks of a motion controller."""

    def velocity(self, position: Point, here: str, target: str, *, inside_target: bool,
                 hold: bool = False) -> Point:
        """The velocity that moves a robot at ``position`` from region ``here`` to ``target``."""


class GateController:
    """Drive through the midpoint of the shared edge, then to the region's interior point.

    Parameters
    ----------
    workspace
        The regions.
    speed
        The top speed (length per second).
    radius
        The robot's radius: the gate lies this far inside the target, the hold point
        ``radius + margin`` before the edge, and robots slow down within this distance of a
        point where they stop.
    """

    def __init__(self, workspace: Workspace, speed: float, radius: float) -> None:
        self.workspace = workspace
        self.speed = speed
        self.radius = radius
        self._gates: dict[tuple[str, str], tuple[Point, Point]] = {}
        self._centres = {n: workspace.interior_point(n) for n in workspace.names}

    def gate(self, here: str, target: str) -> tuple[Point, Point]:
        """The gate into ``target`` and the hold point before it, from region ``here``.

        Raises
        ------
        SimulationError
            When the regions are not adjacent: no motion controller connects them.
        """
        key = (here, target)
        if key not in self._gates:
            if not self.workspace.adjacent(here, target):
                raise SimulationError(f"no motion controller from {here} to {target}: the regions "
                                      "are not adjacent")
            (p, q) = self.workspace.shared_edge(here, target)
            mid = ((p[0] + q[0]) / 2, (p[1] + q[1]) / 2)
            length = math.dist(p, q)
            nx, ny = -(q[1] - p[1]) / length, (q[0] - p[0]) / length
            c = self._centres[target]
            if (c[0] - mid[0]) * nx + (c[1] - mid[1]) * ny < 0:
                nx, ny = -nx, -ny
            into = self.radius
            back = min(self.radius * 2.5, length / 2)
            self._gates[key] = ((mid[0] + into * nx, mid[1] + into * ny),
                                (mid[0] - back * nx, mid[1] - back * ny))
        return self._gates[key]

    def velocity(self, position: Point, here: str, target: str, *, inside_target: bool,
                 hold: bool = False) -> Point:
        """The velocity for a robot at ``position``, sensed in ``here`` and activating ``target``.

        Parameters
        ----------
        position
            The robot's centre.
        here
            The region the robot is sensed in (the one it left, while it moves).
        target
            The activated region.
        inside_target
            Whether the robot's centre is already inside ``target``.
        hold
            Stop before the shared edge instead of crossing it.
        """
        if target == here or inside_target:
            return self._towards(position, self._centres[target], stop=True)
        gate, hold_point = self.gate(here, target)
        if hold:
            return self._towards(position, hold_point, stop=True)
        return self._towards(position, gate, stop=False)

    def _towards(self, position: Point, point: Point, *, stop: bool) -> Point:
        dx, dy = point[0] - position[0], point[1] - position[1]
        dist = math.hypot(dx, dy)
        if dist < 1e-9:
            return (0.0, 0.0)
        speed = self.speed
        if stop:
            if dist < 0.02 * self.radius:
                return (0.0, 0.0)
            speed = min(speed, self.speed * dist / self.radius)
        return (speed * dx / dist, speed * dy / dist)
