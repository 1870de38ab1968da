"""A headless pymunk world made of a workspace's regions and a team of disc robots.

The arena's walls are the *outer* boundary of the workspace: every piece of a region's boundary
that no other region shares.  Boundaries between adjacent regions are open (the rooms of the
paper's examples are connected along their whole common wall).  Each robot is a dynamic circle
driven at the velocity the executor asks for at every tick; pymunk resolves contacts with the
walls, and a collision handler records every contact between two robots (the executor treats one
as a failed check).  Time advances in fixed steps of :attr:`WorldOptions.dt`; the only randomness is the
start position of each robot inside its start region, drawn from the numpy ``Generator`` the
caller passes in.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Mapping, Sequence

from ..errors import SimulationError
from ..workspace import Workspace, geometry

if TYPE_CHECKING:
    import numpy as np
    import pymunk

log = logging.getLogger(__name__)

Point = tuple[float, float]
Segment = tuple[Point, Point]

#: pymunk collision type of every robot shape
ROBOT_COLLISION_TYPE = 1


@dataclass(frozen=True, kw_only=True)
class WorldOptions:
    """Physical constants of a simulated world.

    Attributes
    ----------
    dt
        The fixed time step of the physics, in seconds.
    speed
        The top speed of every robot, in region sizes per second (the region size is the side of
        a square as large as the smallest region).
    radius
        The robots' radius, as a fraction of the region size.
    start_jitter
        How far from its start region's interior point a robot may start, as a fraction of the
        region size (drawn from the world's generator; 0 for the exact point).
    walls
        Whether to build the outer walls (a world without them lets robots leave the workspace,
        which the executor's checks must notice).
    """

    dt: float = 0.02
    speed: float = 0.5
    radius: float = 0.08
    start_jitter: float = 0.15
    walls: bool = True

    def __post_init__(self) -> None:
        for name in ("dt", "speed", "radius"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise SimulationError(f"world option {name} must be a positive number, "
                                      f"got {value!r}")
        if not 0 <= self.start_jitter < 0.5:
            raise SimulationError(f"start_jitter must be in [0, 0.5), got {self.start_jitter!r}")


def outer_walls(workspace: Workspace) -> list[Segment]:
    """The boundary segments of the union of the regions that belong to one region only.

    Each edge of each region, minus the parts it shares with an edge of another region.
    """
    eps = workspace.tolerance
    polys = {r.name: r.polygon for r in workspace.regions}
    walls: list[Segment] = []
    for name, poly in polys.items():
        others = [geometry.edges(polys[n]) for n in workspace.neighbours(name)]
        for edge in geometry.edges(poly):
            p, q = edge
            length = math.dist(p, q)
            covered: list[tuple[float, float]] = []
            for other_edges in others:
                for t in other_edges:
                    common = geometry.collinear_overlap(edge, t, eps)
                    if common is not None:
                        u = sorted(math.dist(p, c) / length for c in common)
                        covered.append((u[0], u[1]))
            for lo, hi in _uncovered(covered, eps / length):
                walls.append(((p[0] + lo * (q[0] - p[0]), p[1] + lo * (q[1] - p[1])),
                              (p[0] + hi * (q[0] - p[0]), p[1] + hi * (q[1] - p[1]))))
    return walls


def _uncovered(covered: Sequence[tuple[float, float]], eps: float) -> list[tuple[float, float]]:
    """The parts of ``[0, 1]`` outside the union of the ``covered`` intervals."""
    gaps, at = [], 0.0
    for lo, hi in sorted(covered):
        if lo > at + eps:
            gaps.append((at, lo))
        at = max(at, hi)
    if at < 1.0 - eps:
        gaps.append((at, 1.0))
    return gaps


def region_size(workspace: Workspace) -> float:
    """The side of a square as large as the smallest region: the world's unit of length."""
    return math.sqrt(min(r.area for r in workspace.regions))


class World:
    """The physics of one simulated run: walls and one disc per robot.

    Parameters
    ----------
    workspace
        The regions; their outer boundary becomes the walls.
    starts
        Robot name -> start region, in the order of the team.
    rng
        The generator of the start positions (the world's only randomness).
    options
        Time step, speed, radius, jitter, walls.

    Raises
    ------
    SimulationError
        On an unknown start region or two robots that cannot be placed apart.
    """

    def __init__(self, workspace: Workspace, starts: Mapping[str, str],
                 rng: np.random.Generator, options: WorldOptions = WorldOptions()) -> None:
        import pymunk

        self.workspace = workspace
        self.options = options
        self.size = region_size(workspace)
        self.radius = options.radius * self.size
        self.speed = options.speed * self.size
        self.dt = options.dt
        self.ticks = 0
        self.space = pymunk.Space()
        self.space.gravity = (0.0, 0.0)
        # pymunk's default slop (0.1 length units) is more than a robot's radius here
        self.space.collision_slop = 0.01 * self.radius
        self.walls: tuple[Segment, ...] = tuple(outer_walls(workspace)) if options.walls else ()
        for a, b in self.walls:
            seg = pymunk.Segment(self.space.static_body, a, b, 0.0)
            seg.friction = 0.0
            seg.elasticity = 0.0
            self.space.add(seg)
        self._bodies: dict[str, pymunk.Body] = {}
        self._controls: dict[str, pymunk.Body] = {}
        self._names: dict[pymunk.Shape, str] = {}
        self._contacts: list[tuple[str, str]] = []
        for robot, region in starts.items():
            if region not in workspace.names:
                raise SimulationError(f"robot {robot} starts in unknown region {region!r}")
            body = pymunk.Body(1.0, pymunk.moment_for_circle(1.0, 0.0, self.radius))
            body.position = self._start_point(region, rng)
            shape = pymunk.Circle(body, self.radius)
            shape.collision_type = ROBOT_COLLISION_TYPE
            shape.friction = 0.0
            shape.elasticity = 0.0
            # Velocity control through a kinematic control body and a pivot joint without
            # position correction (pymunk's top-down control idiom): the joint's bounded force
            # drives the robot at the control body's velocity, and contacts with the walls, which
            # are unbounded, win.  Setting body.velocity directly would push robots through
            # walls, because pymunk integrates positions before it solves contacts.
            control = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
            control.position = body.position
            joint = pymunk.PivotJoint(control, body, (0.0, 0.0), (0.0, 0.0))
            joint.max_bias = 0.0
            joint.max_force = 2.0 * body.mass * self.speed / self.dt
            self.space.add(body, shape, control, joint)
            self._bodies[robot] = body
            self._controls[robot] = control
            self._names[shape] = robot
        self.space.on_collision(ROBOT_COLLISION_TYPE, ROBOT_COLLISION_TYPE,
                                begin=self._robots_touch)

    # ------------------------------------------------------------------ set-up
    def _start_point(self, region: str, rng: np.random.Generator) -> Point:
        centre = self.workspace.interior_point(region)
        reach = self.options.start_jitter * self.size
        if reach <= 0:
            return centre
        poly = self.workspace.region(region).polygon
        for _ in range(100):
            angle, dist = rng.uniform(0.0, 2 * math.pi), reach * math.sqrt(rng.uniform())
            p = (centre[0] + dist * math.cos(angle), centre[1] + dist * math.sin(angle))
            if geometry.contains_point(poly, p, 0.0) and all(
                    geometry.point_segment_distance(p, s) > 2 * self.radius
                    for s in geometry.edges(poly)):
                return p
        return centre

    def _robots_touch(self, arbiter: pymunk.Arbiter, space: pymunk.Space, data) -> None:
        a, b = arbiter.shapes
        self._contacts.append((self._names[a], self._names[b]))

    # ------------------------------------------------------------------ state
    @property
    def robots(self) -> tuple[str, ...]:
        """The robot names, in team order."""
        return tuple(self._bodies)

    @property
    def time(self) -> float:
        """The simulated time in seconds (ticks times the time step)."""
        return self.ticks * self.dt

    def position(self, robot: str) -> Point:
        """The centre of ``robot``."""
        p = self._bodies[robot].position
        return (float(p.x), float(p.y))

    def positions(self) -> dict[str, Point]:
        """Robot name -> centre."""
        return {r: self.position(r) for r in self._bodies}

    def speed_of(self, robot: str) -> float:
        """The current speed of ``robot``."""
        return float(self._bodies[robot].velocity.length)

    def region_of(self, robot: str) -> str | None:
        """The region the centre of ``robot`` is in, or ``None`` outside the workspace."""
        return self.workspace.region_at(self.position(robot))

    def set_velocity(self, robot: str, velocity: Sequence[float]) -> None:
        """Drive ``robot`` at ``velocity`` (clipped to the top speed) from the next tick on."""
        vx, vy = float(velocity[0]), float(velocity[1])
        norm = math.hypot(vx, vy)
        if norm > self.speed:
            vx, vy = vx * self.speed / norm, vy * self.speed / norm
        self._controls[robot].velocity = (vx, vy)

    def place(self, robot: str, point: Sequence[float]) -> None:
        """Put ``robot``'s centre at ``point`` (for tests and set-ups, not during a run)."""
        for body in (self._bodies[robot], self._controls[robot]):
            body.position = (float(point[0]), float(point[1]))
        self.space.reindex_shapes_for_body(self._bodies[robot])

    def step(self) -> list[tuple[str, str]]:
        """Advance the physics by one time step.

        Returns
        -------
        list of (str, str)
            The pairs of robots that started touching during the step.
        """
        self._contacts.clear()
        self.space.step(self.dt)
        self.ticks += 1
        return list(self._contacts)

    def closest_pair(self) -> tuple[float, str, str] | None:
        """The smallest gap between two robots' discs (negative when they overlap), or ``None``."""
        names = list(self._bodies)
        best = None
        for i, a in enumerate(names):
            for b in names[i + 1:]:
                gap = math.dist(self.position(a), self.position(b)) - 2 * self.radius
                if best is None or gap < best[0]:
                    best = (gap, a, b)
        return best
