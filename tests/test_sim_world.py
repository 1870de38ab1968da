"""The physics world and the motion controllers of the simulator."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mrsynth.errors import SimulationError
from mrsynth.sim.motion import GateController
from mrsynth.sim.world import World, WorldOptions, outer_walls, region_size
from mrsynth.workspace import Region, Workspace, grid_workspace


def total_length(segments):
    return sum(math.dist(a, b) for a, b in segments)


def test_the_outer_walls_of_a_grid_are_its_perimeter():
    walls = outer_walls(grid_workspace(2, 3))
    assert total_length(walls) == pytest.approx(10.0)
    # no wall lies inside: every wall point is on the bounding box
    for a, b in walls:
        for x, y in (a, b):
            assert x in (0.0, 3.0) or y in (0.0, 2.0)


def test_the_outer_walls_of_regions_that_share_part_of_an_edge():
    # a wide room under two narrow ones; the middle of its top edge is shared with neither
    ws = Workspace((
        Region("low", ((0, 0), (4, 0), (4, 1), (0, 1))),
        Region("left", ((0, 1), (1, 1), (1, 2), (0, 2))),
        Region("right", ((3, 1), (4, 1), (4, 2), (3, 2))),
    ))
    walls = outer_walls(ws)
    # low: bottom 4, sides 1 + 1, top 4 minus the two shared unit pieces -> 8;
    # left and right: 3 each (their bottom edges are shared)
    assert total_length(walls) == pytest.approx(14.0)
    assert any(a[1] == 1.0 and b[1] == 1.0 and {a[0], b[0]} == {1.0, 3.0} for a, b in walls)


def test_start_positions_come_from_the_generator_only():
    ws = grid_workspace(2, 2)
    starts = {"a": "r1", "b": "r4"}

    def positions(seed):
        return World(ws, starts, np.random.default_rng(seed)).positions()

    assert positions(3) == positions(3)
    assert positions(3) != positions(4)
    for name, region in starts.items():
        assert ws.region_at(positions(3)[name]) == region
    exact = World(ws, starts, np.random.default_rng(3), WorldOptions(start_jitter=0.0))
    assert exact.position("a") == pytest.approx(ws.centroid("r1"))


def test_robot_size_and_speed_scale_with_the_regions():
    ws = grid_workspace(1, 2, size=2.0)
    assert region_size(ws) == pytest.approx(2.0)
    w = World(ws, {"a": "r1"}, np.random.default_rng(0), WorldOptions(radius=0.1, speed=0.5))
    assert w.radius == pytest.approx(0.2)
    assert w.speed == pytest.approx(1.0)


def test_velocity_is_clipped_to_the_top_speed_and_time_is_fixed_steps():
    w = World(grid_workspace(1, 3), {"a": "r1"}, np.random.default_rng(0),
              WorldOptions(start_jitter=0.0, dt=0.05))
    for _ in range(10):
        w.set_velocity("a", (100.0, 0.0))
        w.step()
    assert w.time == pytest.approx(0.5)
    assert w.speed_of("a") == pytest.approx(w.speed)
    assert w.position("a")[0] == pytest.approx(0.5 + w.speed * 0.5, abs=0.05)


def test_a_robot_stops_at_a_wall():
    w = World(grid_workspace(1, 1), {"a": "r1"}, np.random.default_rng(0),
              WorldOptions(start_jitter=0.0))
    for _ in range(200):
        w.set_velocity("a", (0.0, -w.speed))
        w.step()
    assert w.position("a")[1] == pytest.approx(w.radius, abs=1e-3)


def test_touching_robots_are_reported():
    w = World(grid_workspace(1, 2), {"a": "r1", "b": "r2"}, np.random.default_rng(0),
              WorldOptions(start_jitter=0.0))
    contacts = []
    for _ in range(200):
        w.set_velocity("a", (w.speed, 0.0))
        w.set_velocity("b", (-w.speed, 0.0))
        contacts += w.step()
        if contacts:
            break
    assert contacts and set(contacts[0]) == {"a", "b"}
    gap, *_ = w.closest_pair()
    assert gap <= 1e-3


def test_bad_world_options():
    with pytest.raises(SimulationError, match="dt"):
        WorldOptions(dt=0.0)
    with pytest.raises(SimulationError, match="start_jitter"):
        WorldOptions(start_jitter=0.7)
    with pytest.raises(SimulationError, match="unknown region"):
        World(grid_workspace(1, 2), {"a": "r9"}, np.random.default_rng(0))


def drive(controller, world, robot, here, target, *, hold=False, ticks=400):
    for _ in range(ticks):
        pos = world.position(robot)
        v = controller.velocity(pos, here, target,
                                inside_target=world.region_of(robot) == target, hold=hold)
        world.set_velocity(robot, v)
        world.step()


def test_the_gate_controller_crosses_at_the_shared_edge_and_stops_at_the_centre():
    ws = grid_workspace(2, 2)
    w = World(ws, {"a": "r1"}, np.random.default_rng(5))
    c = GateController(ws, w.speed, w.radius)
    drive(c, w, "a", "r1", "r2")
    assert w.region_of("a") == "r2"
    assert w.position("a") == pytest.approx(ws.centroid("r2"), abs=0.02 * w.radius + 1e-3)
    assert w.speed_of("a") < 1e-2 * w.speed


def test_holding_stops_before_the_shared_edge():
    ws = grid_workspace(1, 2)
    w = World(ws, {"a": "r1"}, np.random.default_rng(5))
    c = GateController(ws, w.speed, w.radius)
    drive(c, w, "a", "r1", "r2", hold=True)
    x, _ = w.position("a")
    assert w.region_of("a") == "r1"
    assert 1.0 - 3 * w.radius < x < 1.0 - w.radius


def test_no_controller_between_regions_that_are_not_adjacent():
    ws = grid_workspace(2, 2)
    c = GateController(ws, 0.5, 0.08)
    with pytest.raises(SimulationError, match="not adjacent"):
        c.velocity((0.5, 1.5), "r1", "r4", inside_target=False)
