"""Environment models of the simulator: scripted events and seeded random toggles."""

from __future__ import annotations

import numpy as np
import pytest

from mrsynth.errors import SpecError
from mrsynth.sim.environment import (RandomEnvironment, ScriptedEnvironment,
                                     load_events, parse_events)
from mrsynth.sim.executor import generators
from mrsynth.sim.goals import GoalMonitor

SENSORS = ("robot1_glass", "robot1_metal")


def test_scripted_events_set_values_from_their_time_on(tmp_path):
    path = tmp_path / "events.yaml"
    path.write_text("- {time: 2.0, robot1.glass: true}\n"
                    "- {time: 3.5, robot1.glass: false, robot1_metal: true}\n")
    env = load_events(path, SENSORS)
    assert env.initial() == {"robot1_glass": False, "robot1_metal": False}
    assert env.sensors_at(1.99) == {"robot1_glass": False, "robot1_metal": False}
    assert env.sensors_at(2.0) == {"robot1_glass": True, "robot1_metal": False}
    assert env.sensors_at(10.0) == {"robot1_glass": False, "robot1_metal": True}
    assert env.strict and "events.yaml" in env.description


@pytest.mark.parametrize("text, message", [
    ("{time: 1}", "is a list of events"),
    ("- {robot1.glass: true}", "not a mapping with a time"),
    ("- {time: soon, robot1.glass: true}", "is not a number"),
    ("- {time: 1.0, robot1.glass: 3}", "must be true or false"),
    ("- {time: 1.0, robot2.glass: true}", "unknown sensor 'robot2.glass'"),
    ("- {time: -1.0, robot1.glass: true}", "time -1.0"),
    ("- [unclosed", "not valid YAML"),
])
def test_bad_event_files_name_the_problem(tmp_path, text, message):
    path = tmp_path / "bad.yaml"
    path.write_text(text + "\n")
    with pytest.raises(SpecError, match=message):
        load_events(path, SENSORS)


def test_an_empty_event_file_means_no_events():
    assert parse_events(None, SENSORS) == []
    assert ScriptedEnvironment(SENSORS, []).sensors_at(5.0) == {s: False for s in SENSORS}


def test_random_toggles_are_a_function_of_time_and_seed():
    def env(seed):
        return RandomEnvironment(SENSORS, np.random.default_rng(seed), toggle_probability=0.5,
                                 period=0.5)

    a, b = env(7), env(7)
    late = a.sensors_at(20.0)
    assert [a.sensors_at(t / 4) for t in range(80)] == [b.sensors_at(t / 4) for t in range(80)]
    assert a.sensors_at(20.0) == late
    assert a.sensors_at(0.74) == a.sensors_at(0.5)   # constant within a slot
    values = {tuple(a.sensors_at(t / 2).values()) for t in range(100)}
    assert len(values) > 1
    assert a.initial() == {s: False for s in SENSORS}
    assert not a.strict


def test_random_environment_rejects_bad_parameters():
    with pytest.raises(SpecError):
        RandomEnvironment(SENSORS, np.random.default_rng(0), toggle_probability=1.5)
    with pytest.raises(SpecError):
        RandomEnvironment(SENSORS, np.random.default_rng(0), period=0.0)


def test_generators_are_independent_and_reproducible():
    run1, env1 = generators(3)
    run2, env2 = generators(3)
    assert run1.random() == run2.random() and env1.random() == env2.random()
    run3, env3 = generators(3)
    run3.random(100)  # using the run's generator does not change the environment's
    assert env3.random() == generators(3)[1].random()


def test_goal_monitor_counts_rounds():
    m = GoalMonitor(3)
    assert m.observe([False, True, False]) == (1,)
    assert m.visits == [0, 0, 0]            # goal 0 is awaited first
    m.observe([True, True, False])          # meets 0 and, in the same transition, 1
    assert m.visits == [1, 1, 0] and m.pointer == 2
    m.observe([True, True, True])           # 2, then round again: 0 and 1
    assert m.visits == [2, 2, 1] and m.rounds == 1
    m.observe([True, True, True])           # at most one full round per transition
    assert m.visits == [3, 3, 2]
    m.observe([True, True, True], changed=False)   # a transition that changes nothing
    assert m.visits == [3, 3, 2]
    assert m.met == [4, 5, 3]
