"""Whole simulated runs of synthesized strategies and counterstrategies."""

from __future__ import annotations

from pathlib import Path

import pytest

from mrsynth.comparison.families import patrol
from mrsynth.encodings import encode_bits
from mrsynth.errors import SimulationError
from mrsynth.spec.loading import LoadOptions, load_bitgame
from mrsynth.sim.abstraction import DiscreteModel
from mrsynth.sim.environment import RandomEnvironment, ScriptedEnvironment, SensorEvent
from mrsynth.sim.executor import Executor, ExecutorOptions, generators, simulate
from mrsynth.sim.report import environment_story, moving_together, unmeetable_goals
from mrsynth.sim.trace import Trace, read_trace
from mrsynth.solvers import synthesize
from mrsynth.workspace import Region, Workspace

EXAMPLES = Path(__file__).parent.parent / "examples"


@pytest.fixture(scope="module")
def example2():
    out = {}
    for motion in ("interleaved", "one-at-a-time"):
        bg = load_bitgame(EXAMPLES / "example2.yaml", LoadOptions(motion=motion))
        result = synthesize(bg, "explicit")
        out[motion] = (bg, result.strategy or result.counterstrategy)
    return out


def random_run(bitgame, strategy, seed, steps, **options):
    run_rng, env_rng = generators(seed)
    env = RandomEnvironment(DiscreteModel(bitgame).sensors, env_rng)
    return simulate(bitgame, strategy, environment=env, rng=run_rng,
                    options=ExecutorOptions(max_steps=steps, **options))


def workspace_of(trace: Trace) -> Workspace:
    return Workspace(tuple(Region(n, p) for n, p in trace.regions.items()))


def check_trace(trace: Trace) -> None:
    """What every trace must show: distinct sensed regions, robots inside their sensed region or
    one activated since they were last sensed to arrive (a motion called off midway drives the
    robot back through the region it had entered), at most one completion per step
    (interleaved)."""
    ws = workspace_of(trace)
    since_arrival = {r: {trace.steps[0].robots[r].activated} for r in trace.robots}
    for prev, step in zip(trace.steps, trace.steps[1:]):
        sensed = [step.robots[r].sensed for r in trace.robots]
        assert len(set(sensed)) == len(sensed), f"step {step.step}: a shared region"
        for r in trace.robots:
            snap = step.robots[r]
            if snap.sensed != prev.robots[r].sensed:
                since_arrival[r] = set()
            since_arrival[r] |= {prev.robots[r].activated, snap.activated}
            assert ws.region_at(snap.position) in {snap.sensed} | since_arrival[r]
            assert snap.moving == (snap.sensed != snap.activated)
        if trace.motion == "interleaved":
            changed = [r for r in trace.robots if prev.robots[r].sensed != step.robots[r].sensed]
            assert len(changed) <= 1


def test_example2_interleaved_robots_move_at_once_and_never_share_a_region(example2, tmp_path):
    """The paper's point: robot 1 answers the glass while robot 2 is on its way to r4.  The glass
    comes on while robot 2 leaves r6 and goes off again later; from then on the sensor toggles at
    random."""
    bg, strategy = example2["interleaved"]
    assert strategy.meta["reply"] == "progress"       # the default on explicit and bdd
    events = [SensorEvent(0.6, (("robot1_glass", True),)),
              SensorEvent(3.0, (("robot1_glass", False),))]
    env = ScriptedEnvironment(DiscreteModel(bg).sensors, events)
    run_rng, _ = generators(1)
    trace = simulate(bg, strategy, environment=env, rng=run_rng,
                     options=ExecutorOptions(max_steps=30))
    check_trace(trace)
    assert moving_together(trace) > 0, "no step in which both robots move"
    assert trace.visits[0] >= 1
    trace = random_run(bg, strategy, seed=1, steps=120)
    path = tmp_path / "ex2.json"
    trace.write(path)
    back = read_trace(path)
    assert len(back.steps) == 121
    assert moving_together(back) == len([s for s in back.steps[1:] if len(s.moving()) == 2])
    check_trace(back)
    assert back.error is None and back.stopped_by == "steps"
    assert back.visits[0] >= 1                     # robot 2 has visited r4
    assert any("sensor robot1_glass" in s.event for s in back.steps)


def test_example2_progress_keeps_robot2_in_r4_and_canonical_shuttles_it(example2):
    """Progress and time replies: once in r4 robot 2 stays there (its goal holds at every step)
    while robot 1 answers the glass; canonical replies send it back and forth between r4 and
    r5."""
    bg, strategy = example2["interleaved"]  # the default: time replies, goals in any order
    canonical = synthesize(bg, "explicit", reply="canonical").strategy
    progress = synthesize(bg, "explicit", reply="progress").strategy
    for rule, controller in (("progress", progress), ("time", strategy),
                             ("canonical", canonical)):
        trace = random_run(bg, controller, seed=2, steps=120)
        check_trace(trace)
        where = [s.robots["robot2"].sensed for s in trace.steps]
        first = where.index("r4")
        left_r4 = any(w != "r4" for w in where[first:])
        assert left_r4 == (rule == "canonical"), rule


def test_runs_are_reproducible(example2):
    bg, strategy = example2["interleaved"]
    a = random_run(bg, strategy, seed=4, steps=40).to_dict()
    b = random_run(bg, strategy, seed=4, steps=40).to_dict()
    c = random_run(bg, strategy, seed=5, steps=40).to_dict()
    assert a == b
    assert a != c


def test_trace_json_round_trip(example2):
    bg, strategy = example2["interleaved"]
    trace = random_run(bg, strategy, seed=2, steps=15)
    again = Trace.from_dict(trace.to_dict())
    assert again.to_dict() == trace.to_dict()
    with pytest.raises(SimulationError, match="not a simulation trace"):
        Trace.from_dict({"version": 99})


def test_example2_one_at_a_time_counterstrategy(example2):
    bg, counter = example2["one-at-a-time"]
    assert counter.kind == "counterstrategy"
    run_rng, _ = generators(0)
    trace = simulate(bg, counter, rng=run_rng, options=ExecutorOptions(max_steps=40))
    check_trace(trace)
    assert trace.kind == "counterstrategy"
    # robot 2 never reaches r4, robot 1 shuttles as the glass toggles
    assert all(s.robots["robot2"].sensed != "r4" for s in trace.steps)
    glass = [s.sensors["robot1_glass"] for s in trace.steps]
    toggles = sum(a != b for a, b in zip(glass, glass[1:]))
    assert toggles >= 30
    # one robot at a time
    assert all(len(s.moving()) <= 1 for s in trace.steps)
    model = DiscreteModel(bg)
    story = environment_story(trace, model, unmeetable_goals(model, counter))
    assert "toggles robot1_glass at every step" in story
    assert "robot2 never reaches r4" in story
    assert "robot2.in(r4) is never met" in story


def test_an_interleaved_counterstrategy_holds_a_robot_at_the_boundary(tmp_path):
    task = tmp_path / "door.yaml"
    task.write_text("""
name: door
workspace: {grid: {rows: 1, cols: 3}}
robots: [{name: robot1, start: r1, sensors: [door]}]
sys_safety: ["robot1.door' -> robot1.heading(r1)'"]
sys_liveness: [robot1.in(r3)]
""")
    bg = load_bitgame(task)
    result = synthesize(bg, "explicit")
    assert not result.realizable
    run_rng, _ = generators(0)
    trace = simulate(bg, result.counterstrategy, rng=run_rng,
                     options=ExecutorOptions(max_steps=16))
    check_trace(trace)
    assert all(s.robots["robot1"].sensed == "r1" for s in trace.steps)
    assert any(s.robots["robot1"].activated == "r2" for s in trace.steps)
    assert max(p[0][0] for _, p in trace.samples) < 1.0 - trace.radius   # held before the edge
    story = environment_story(trace, DiscreteModel(bg))
    assert "holds back robot1's completion" in story
    assert "robot1 never reaches r3" in story


@pytest.mark.parametrize("motion", ["interleaved", "one-at-a-time"])
def test_patrol_runs_until_every_goal_is_visited(motion):
    bg = encode_bits(patrol(2, 2, 3), motion)
    strategy = synthesize(bg, "explicit").strategy
    trace = random_run(bg, strategy, seed=0, steps=400, stop_after_visits=2)
    check_trace(trace)
    assert trace.stopped_by == "goals"
    assert min(trace.visits) >= 2
    assert trace.goals_done_time == pytest.approx(trace.steps[-1].time)
    together = moving_together(trace)
    if motion == "one-at-a-time":
        assert together == 0
    else:
        assert together > 0


def test_a_slugs_game_cannot_be_simulated():
    slugs = Path(__file__).parent / "data" / "slugs"
    files = sorted(slugs.glob("*.structuredslugs"))
    if not files:
        pytest.skip("no slugs files")
    bg = load_bitgame(files[0])
    with pytest.raises(SimulationError, match="only games made from a task file"):
        DiscreteModel(bg)


def test_stop_reasons(example2):
    bg, strategy = example2["interleaved"]
    run_rng, _ = generators(0)
    trace = Executor(bg, strategy, rng=run_rng,
                     options=ExecutorOptions(max_steps=1000, max_time=3.0)).run()
    assert trace.stopped_by == "time"
    assert trace.duration == pytest.approx(3.0, abs=0.05)
    with pytest.raises(SimulationError):
        ExecutorOptions(decision_period=0)
