"""The time model: motion times from the geometry, robot speeds from the task file."""

import math

import pytest

from mrsynth.encodings import encode
from mrsynth.errors import SpecError
from mrsynth.task.taskfile import load_task
from mrsynth.workspace import Region, Workspace, grid_workspace
from mrsynth.workspace.timing import (TravelTimes, crossing_point, motion_time, motion_times,
                                      travel_times)


def test_grid_motion_is_one_side_over_the_speed():
    ws = grid_workspace(2, 2, size=2.0)
    assert crossing_point(ws, "r1", "r2") == pytest.approx((2.0, 3.0))
    assert motion_time(ws, "r1", "r2", speed=4.0) == pytest.approx(0.5)
    assert motion_time(ws, "r1", "r1") == 0.0
    assert set(motion_times(ws)) == {("r1", "r2"), ("r2", "r1"), ("r1", "r3"), ("r3", "r1"),
                                     ("r2", "r4"), ("r4", "r2"), ("r3", "r4"), ("r4", "r3")}
    # the diagonal takes two motions
    assert travel_times(ws, speed=1.0)["r1"]["r4"] == pytest.approx(4.0)


def test_a_long_corridor_takes_longer_than_a_short_detour():
    # a: the unit square; b: a corridor 1 x 4 to its right; c: a unit square above a
    ws = Workspace((Region("a", ((0, 0), (1, 0), (1, 1), (0, 1))),
                    Region("b", ((1, 0), (5, 0), (5, 1), (1, 1))),
                    Region("c", ((0, 1), (1, 1), (1, 2), (0, 2))))).validate()
    times = travel_times(ws, speed=1.0)
    assert times["a"]["b"] == pytest.approx(0.5 + math.dist((1, 0.5), (3, 0.5)))
    assert times["a"]["c"] == pytest.approx(1.0)
    assert times["b"]["c"] == pytest.approx(times["b"]["a"] + times["a"]["c"])


def test_travel_times_per_robot_speed_and_unreachable():
    ws = Workspace((Region("a", ((0, 0), (1, 0), (1, 1), (0, 1))),
                    Region("b", ((1, 0), (2, 0), (2, 1), (1, 1))),
                    Region("far", ((5, 5), (6, 5), (6, 6), (5, 6))))).validate()
    tt = TravelTimes(ws, {"fast": 2.0, "slow": None})
    assert tt.time("fast", "a", "b") == pytest.approx(0.5)
    assert tt.time("slow", "a", "b") == pytest.approx(1.0)
    assert tt.time("slow", "a", "far") == math.inf


def _task_file(tmp_path, speed_text):
    path = tmp_path / "t.yaml"
    path.write_text("workspace:\n  grid: {rows: 1, cols: 3}\nrobots:\n"
                    f"  - {{name: robot1, start: r1{speed_text}}}\n"
                    "sys_liveness: [robot1.in(r3)]\n", encoding="utf-8")
    return path


def test_speed_in_the_task_file_reaches_the_game(tmp_path):
    task = load_task(_task_file(tmp_path, ", speed: 4"))
    assert task.robots[0].speed == 4.0
    game = encode(task, "interleaved")
    assert game.meta["travel_times"].time("robot1", "r1", "r3") == pytest.approx(0.5)
    default = encode(load_task(_task_file(tmp_path, "")), "one-at-a-time")
    assert default.meta["travel_times"].time("robot1", "r1", "r3") == pytest.approx(2.0)


@pytest.mark.parametrize("value", ["0", "-1", "'fast'", "true", ".nan", "[1]"])
def test_a_speed_that_is_not_a_positive_number_is_refused_where_it_stands(tmp_path, value):
    with pytest.raises(SpecError) as info:
        load_task(_task_file(tmp_path, f", speed: {value}"))
    err = info.value
    assert (err.line, err.column) == (4, 38)
    assert "speed" in str(err)
