"""Motion encodings: the variables they make and what their constraints allow, state by state."""

from __future__ import annotations

import itertools
import random
from pathlib import Path

import pytest

from mrsynth.encodings import MOTIONS, EncodingOptions, encode, encode_bits
from mrsynth.errors import SpecError, TemporalFormError
from mrsynth.logic import ast
from mrsynth.game.game import Domain
from mrsynth.task.taskfile import load_task, parse_task

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


@pytest.fixture(scope="module")
def example1():
    return load_task(EXAMPLES / "example1.yaml")


@pytest.fixture(scope="module")
def example2():
    return load_task(EXAMPLES / "example2.yaml")


R = {f"r{k + 1}": k for k in range(9)}  # region name -> enumeration value


def state(now: dict, nxt: dict) -> dict:
    """An ``ast.evaluate`` environment from the current and the next values."""
    env = {(name, False): value for name, value in now.items()}
    env.update({(name, True): value for name, value in nxt.items()})
    return env


def holds(formulas, env) -> bool:
    return all(ast.evaluate(f, env) for f in formulas)


# ----------------------------------------------------------------------------- variables


def test_interleaved_variables_of_example1(example1):
    game = encode(example1, "interleaved")
    assert [v.name for v in game.inputs] == [
        "c_robot1", "c_robot2", "robot1_glass", "robot1_metal", "robot2_glass", "robot2_metal"]
    assert [v.name for v in game.outputs] == [
        "a_robot1", "a_robot2", "robot1_carrying_glass", "robot1_carrying_metal",
        "robot2_carrying_glass", "robot2_carrying_metal"]
    regions = Domain(0, 3, ("r1", "r2", "r3", "r4"))
    assert game.variable("c_robot1").domain == regions
    assert game.variable("a_robot2").domain == regions
    assert game.variable("robot1_glass").is_bool and game.variable("robot1_glass").owner == "env"
    assert game.variable("robot2_carrying_metal").owner == "sys"
    assert game.name == "example1"
    assert game.meta["motion"] == "interleaved"
    assert game.meta["robots"] == ("robot1", "robot2")
    assert game.meta["regions"] == ("r1", "r2", "r3", "r4")
    assert game.meta["task"] is example1
    assert game.meta["region_variables"]["robot1"] == {"in": "c_robot1", "heading": "a_robot1"}


def test_one_at_a_time_variables_of_example2(example2):
    game = encode(example2, "one-at-a-time")
    assert [v.name for v in game.inputs] == ["robot1_glass"]
    assert [v.name for v in game.outputs] == ["loc_robot1", "loc_robot2"]
    assert game.variable("loc_robot1").domain == Domain(0, 5, ("r1", "r2", "r3", "r4", "r5",
                                                               "r6"))
    assert game.meta["region_variables"]["robot2"] == {"in": "loc_robot2",
                                                       "heading": "loc_robot2"}


# (example, motion, region encoding) -> (input bits, output bits)
BIT_COUNTS = {
    ("example1", "interleaved", "binary"): (2 * 2 + 4, 2 * 2 + 4),
    ("example1", "interleaved", "onehot"): (2 * 4 + 4, 2 * 4 + 4),
    ("example1", "one-at-a-time", "binary"): (4, 2 * 2 + 4),
    ("example1", "one-at-a-time", "onehot"): (4, 2 * 4 + 4),
    ("example2", "interleaved", "binary"): (2 * 3 + 1, 2 * 3),
    ("example2", "interleaved", "onehot"): (2 * 6 + 1, 2 * 6),
    ("example2", "one-at-a-time", "binary"): (1, 2 * 3),
    ("example2", "one-at-a-time", "onehot"): (1, 2 * 6),
}


@pytest.mark.parametrize("key", sorted(BIT_COUNTS), ids="-".join)
def test_bit_counts(key, example1, example2):
    name, motion, encoding = key
    task = {"example1": example1, "example2": example2}[name]
    bits = encode_bits(task, motion, EncodingOptions(region_encoding=encoding))
    assert (len(bits.input_bits), len(bits.output_bits)) == BIT_COUNTS[key]
    assert bits.encoding == encoding and bits.meta["motion"] == motion
    if encoding == "binary" and motion == "interleaved":
        top = len(task.workspace.names) - 1
        width = top.bit_length()
        assert bits.input_bits[:width] == (f"c_robot1@0.0.{top}",) + tuple(
            f"c_robot1@{k}" for k in range(1, width))
    if encoding == "onehot":
        region_var = "c_robot1" if motion == "interleaved" else "loc_robot1"
        assert f"{region_var}@=r1" in bits.state_bits


def test_binary_range_constraint_only_when_regions_are_not_a_power_of_two(example1, example2):
    # 6 regions in 3 bits: the owner of each region variable gets a range constraint
    g2 = encode_bits(example2, "interleaved").game
    g1 = encode_bits(example1, "interleaved").game
    assert len(g2.env_init) == len(encode(example2, "interleaved").env_init) + 2
    assert len(g1.env_init) == len(encode(example1, "interleaved").env_init)


def test_section_sizes(example1, example2):
    g = encode(example1, "interleaved")
    n, k = 2, 4
    assert len(g.env_init) == n
    assert len(g.sys_init) == n + 2  # starts + the user's two lines
    assert len(g.env_safety) == n + 1  # completion per robot + interleaving
    assert len(g.sys_safety) == n * k + 1 + n * (n - 1) + 4  # topology, collisions, user
    assert len(g.env_liveness) == n
    assert len(g.sys_liveness) == 4
    per_region = encode(example1, "interleaved", EncodingOptions(fairness="per-region"))
    assert len(per_region.env_liveness) == n * k
    simultaneous = encode(example1, "interleaved", EncodingOptions(at_most_one_completion=False))
    assert len(simultaneous.env_safety) == n
    g = encode(example2, "one-at-a-time")
    assert len(g.sys_init) == 2 and g.env_init == () and g.env_safety == ()
    assert len(g.sys_safety) == 2 * 6 + 1 + 1 + 2
    assert g.env_liveness == ()


def test_user_sections_come_after_the_generated_parts(example2):
    g = encode(example2, "interleaved")
    assert ast.to_text(g.sys_safety[-2]) == "robot1_glass' -> (a_robot1' = 1)"
    assert ast.to_text(g.sys_safety[-1]) == "!robot1_glass' -> (a_robot1' = 0)"
    assert ast.to_text(g.sys_liveness[0]) == "c_robot2 = 3"
    g = encode(example2, "one-at-a-time")
    assert ast.to_text(g.sys_safety[-1]) == "!robot1_glass' -> (loc_robot1' = 0)"
    assert ast.to_text(g.sys_liveness[0]) == "loc_robot2 = 3"


def test_positions_survive_the_encoding(example2):
    g = encode(example2, "interleaved")
    lines = (EXAMPLES / "example2.yaml").read_text().splitlines()
    line = next(k for k, text in enumerate(lines, 1) if "\"!robot1.glass'" in text)
    column = lines[line - 1].index("robot1") + 1
    atoms = list(ast.atoms(g.sys_safety[-1]))
    assert [a.pos for a in atoms] == [(line, column), (line, column + 17)]


# ----------------------------------------------------------------------------- interleaved


def ex2_now(c1="r1", c2="r6", a1=None, a2=None, glass=False):
    return {"c_robot1": R[c1], "c_robot2": R[c2], "a_robot1": R[a1 or c1],
            "a_robot2": R[a2 or c2], "robot1_glass": glass}


def test_interleaved_example2_initial_state(example2):
    g = encode(example2, "interleaved")
    ok = state(ex2_now(), {})
    assert holds(g.env_init, ok) and holds(g.sys_init, ok)
    assert not holds(g.env_init, state(ex2_now(c1="r2"), {}))
    assert not holds(g.sys_init, state(ex2_now(a2="r5"), {}))


def test_interleaved_example2_two_robots_activate_at_once(example2):
    g = encode(example2, "interleaved")
    now = ex2_now()
    nxt = {"c_robot1": R["r1"], "c_robot2": R["r6"], "a_robot1": R["r2"], "a_robot2": R["r5"],
           "robot1_glass": True}
    env = state(now, nxt)
    assert holds(g.env_safety, env) and holds(g.sys_safety, env)
    # one-at-a-time motion forbids both robots moving in one step
    one = encode(example2, "one-at-a-time")
    env = state({"loc_robot1": R["r1"], "loc_robot2": R["r6"], "robot1_glass": False},
                {"loc_robot1": R["r2"], "loc_robot2": R["r5"], "robot1_glass": True})
    assert not holds(one.sys_safety, env)
    env = state({"loc_robot1": R["r1"], "loc_robot2": R["r6"], "robot1_glass": False},
                {"loc_robot1": R["r2"], "loc_robot2": R["r6"], "robot1_glass": True})
    assert holds(one.sys_safety, env)


def test_interleaved_topology_is_about_the_sensed_next_region(example2):
    g = encode(example2, "interleaved")
    base = {"c_robot1": R["r1"], "c_robot2": R["r6"], "a_robot2": R["r6"],
            "robot1_glass": False}
    for target, allowed in [("r1", True), ("r2", True), ("r4", True), ("r5", False),
                            ("r3", False), ("r6", False)]:
        env = state(ex2_now(), {**base, "a_robot1": R[target]})
        ok = all(ast.evaluate(f, env) for f in g.sys_safety[:12])  # the topology part
        assert ok == allowed, target
    # robot 1 arrives in r2 (its activation) in the next step: r5 and r3 become reachable
    now = ex2_now(a1="r2")
    nxt = {**base, "c_robot1": R["r2"], "a_robot1": R["r5"]}
    assert holds(g.env_safety, state(now, nxt))
    assert all(ast.evaluate(f, state(now, nxt)) for f in g.sys_safety[:12])
    # but not from r1 if it does not arrive: no diagonal jump r1 -> r5
    nxt = {**base, "c_robot1": R["r1"], "a_robot1": R["r5"]}
    assert not all(ast.evaluate(f, state(now, nxt)) for f in g.sys_safety[:12])


def test_interleaved_collision_avoidance(example2):
    g = encode(example2, "interleaved")
    now = ex2_now(c1="r1", c2="r3", a2="r2")
    # robot 2 arrives in r2; robot 1 may not activate r2 (a_1' = c_2')
    nxt = {"c_robot1": R["r1"], "c_robot2": R["r2"], "a_robot1": R["r2"], "a_robot2": R["r2"],
           "robot1_glass": True}
    assert holds(g.env_safety, state(now, nxt))
    assert not holds(g.sys_safety, state(now, nxt))
    # robot 2 still on its way to r2: robot 1 activating r2 too is a_1' = a_2'
    nxt = {"c_robot1": R["r1"], "c_robot2": R["r3"], "a_robot1": R["r2"], "a_robot2": R["r2"],
           "robot1_glass": True}
    assert not holds(g.sys_safety, state(now, nxt))
    # robot 2 turns back to r3: fine
    nxt = {**nxt, "a_robot2": R["r3"]}
    assert holds(g.sys_safety, state(now, nxt))
    # without the proximity rule there is no collision avoidance
    free = parse_task((EXAMPLES / "example2.yaml").read_text().replace("proximity: true",
                                                                        "proximity: false"), "x")
    g_free = encode(free, "interleaved")
    nxt = {**nxt, "a_robot2": R["r2"]}
    assert holds(g_free.sys_safety, state(now, nxt))


def test_interleaved_completion_and_interleaving(example2):
    g = encode(example2, "interleaved")
    now = ex2_now(a1="r2", a2="r5")
    stay = {"c_robot1": R["r1"], "c_robot2": R["r6"], "a_robot1": 0, "a_robot2": 0,
            "robot1_glass": False}
    assert holds(g.env_safety, state(now, stay))
    assert holds(g.env_safety, state(now, {**stay, "c_robot1": R["r2"]}))
    assert holds(g.env_safety, state(now, {**stay, "c_robot2": R["r5"]}))
    # both complete at once: only without the interleaving assumption
    both = {**stay, "c_robot1": R["r2"], "c_robot2": R["r5"]}
    assert not holds(g.env_safety, state(now, both))
    free = encode(load_task(EXAMPLES / "example2.yaml"), "interleaved",
                  EncodingOptions(at_most_one_completion=False))
    assert holds(free.env_safety, state(now, both))
    # a robot cannot arrive anywhere but where it was heading
    assert not holds(g.env_safety, state(now, {**stay, "c_robot1": R["r4"]}))


@pytest.mark.parametrize("fairness", ["per-robot", "per-region"])
def test_interleaved_fairness(example2, fairness):
    g = encode(example2, "interleaved", EncodingOptions(fairness=fairness))
    now = ex2_now(a1="r2")
    keep = {"c_robot1": R["r1"], "c_robot2": R["r6"], "a_robot1": R["r2"], "a_robot2": R["r6"],
            "robot1_glass": True}
    robot1_goals = [f for f in g.env_liveness if "robot1" in ast.to_text(f)]
    # still on the way and still activating r2: robot 1's fairness goal(s) not met
    assert not holds(robot1_goals, state(now, keep))
    # arrival meets it
    assert holds(robot1_goals, state(now, {**keep, "c_robot1": R["r2"]}))
    if fairness == "per-robot":
        # so does a change of activation (the system gave up on r2)
        assert holds(robot1_goals, state(now, {**keep, "a_robot1": R["r1"]}))


def test_the_two_fairness_forms_agree_on_arrivals(example1):
    """Along any step, per-region fairness (all goals) holds iff the activation completes or
    robot i stays; checked exhaustively over one robot's current and next values."""
    per_region = encode(example1, "interleaved", EncodingOptions(fairness="per-region"))
    goals = [f for f in per_region.env_liveness if "robot1" in ast.to_text(f)]
    for a, c_next in itertools.product(range(4), repeat=2):
        env = {("a_robot1", False): a, ("c_robot1", True): c_next}
        assert holds(goals, env) == (c_next == a)


# ----------------------------------------------------------------------------- one at a time


def test_one_at_a_time_topology_and_proximity(example1):
    g = encode(example1, "one-at-a-time")
    acts = {f"robot{k}_{a}": False for k in (1, 2) for a in ("carrying_glass", "carrying_metal")}
    sens = {f"robot{k}_{s}": False for k in (1, 2) for s in ("glass", "metal")}
    now = {"loc_robot1": R["r1"], "loc_robot2": R["r4"], **acts, **sens}

    def ok(l1, l2):
        return holds(g.sys_safety, state(now, {**now, "loc_robot1": R[l1], "loc_robot2": R[l2]}))

    assert ok("r1", "r4") and ok("r2", "r4") and ok("r3", "r4") and ok("r1", "r2")
    assert not ok("r4", "r4")            # diagonal jump, and into robot 2
    assert not ok("r2", "r3")            # both move
    now2 = {**now, "loc_robot2": R["r2"]}
    assert not holds(g.sys_safety, state(now2, {**now2, "loc_robot1": R["r2"]}))  # collision
    assert holds(g.sys_init, state(now, {}))
    assert not holds(g.sys_init, state({**now, "robot1_carrying_glass": True}, {}))


def test_one_at_a_time_in_is_a_system_variable_so_env_safety_may_not_read_it_next():
    text = ((EXAMPLES / "example2.yaml").read_text()
            + "env_safety:\n  - robot1.in(r1)' -> robot1.glass'\n")
    task = parse_task(text, "e.yaml")
    encode(task, "interleaved")  # c_robot1' is the environment's: fine
    with pytest.raises(TemporalFormError) as info:
        encode(task, "one-at-a-time")
    line = text.count("\n")
    assert str(info.value) == (
        f"e.yaml:{line}:5: robot1.in(r1)' is not allowed in env_safety with one-at-a-time motion "
        "(expected nothing the system sets in the next step: the environment moves first)")


# ----------------------------------------------------------------------------- bits agree


@pytest.mark.parametrize("motion", MOTIONS)
@pytest.mark.parametrize("encoding", ["binary", "onehot"])
def test_bit_level_constraints_agree_with_finite_domain_ones(example2, motion, encoding):
    """On random steps inside the domains, each part of the bit-blasted game evaluates like the
    finite-domain game (the domain constraints are extra lines at the front)."""
    rng = random.Random(7)
    game = encode(example2, motion)
    bits = encode_bits(example2, motion, EncodingOptions(region_encoding=encoding))
    for _ in range(150):
        now = {v.name: (rng.random() < 0.5) if v.is_bool else rng.choice(v.domain.values())
               for v in game.variables}
        nxt = {v.name: (rng.random() < 0.5) if v.is_bool else rng.choice(v.domain.values())
               for v in game.variables}
        fd = state(now, nxt)
        bit_env = state(bits.encode_values(now), bits.encode_values(nxt))
        for part in ("env_init", "sys_init", "env_safety", "sys_safety", "env_liveness",
                     "sys_liveness"):
            extra = len(getattr(bits.game, part)) - len(getattr(game, part))
            assert extra >= 0
            assert holds(getattr(bits.game, part)[:extra], bit_env)  # domains hold
            for f, b in zip(getattr(game, part), getattr(bits.game, part)[extra:]):
                assert ast.evaluate(f, fd) == ast.evaluate(b, bit_env), (part, ast.to_text(f))


# ----------------------------------------------------------------------------- options


def test_options_and_motions_are_checked(example2):
    with pytest.raises(SpecError, match="unknown motion 'teleport'"):
        encode(example2, "teleport")
    with pytest.raises(SpecError, match="unknown region encoding 'gray'"):
        EncodingOptions(region_encoding="gray")
    with pytest.raises(SpecError, match="unknown fairness form"):
        EncodingOptions(fairness="weak")
    with pytest.raises(TypeError):
        EncodingOptions("binary")  # keyword-only
    assert MOTIONS == ("interleaved", "one-at-a-time")


def test_single_robot_has_no_interleaving_constraint():
    task = parse_task("workspace: {grid: {rows: 1, cols: 3}}\nrobots: [{name: bot, start: r2}]\n",
                      "x")
    g = encode(task, "interleaved")
    assert not any(isinstance(f, ast.AtMostOne) for f in g.env_safety)
    assert ast.to_text(g.sys_safety[1]) == \
        "(c_bot' = 1) -> (a_bot' = 1) | (a_bot' = 0) | (a_bot' = 2)"
    g = encode(task, "one-at-a-time")
    assert not any(isinstance(f, ast.AtMostOne) for f in g.sys_safety)
