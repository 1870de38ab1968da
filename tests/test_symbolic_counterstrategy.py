"""Symbolic counterstrategies: built from the bdd back end's environment fixpoint, checked by
their own symbolic verifier (and their expansions by the explicit one), written and read back,
refused when broken."""

from __future__ import annotations

import copy
import dataclasses
import json
import os
import subprocess
import sys

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import gamegen
import hand_solved
import mrsynth
from mrsynth.controller.symbolic import current_name, next_name
from mrsynth.controller.symbolic_counterstrategy import (SymbolicCounterstrategy,
                                                         read_symbolic_any,
                                                         write_symbolic_counterstrategy)
from mrsynth.errors import SolverError, StrategyError
from mrsynth.game.bits import bit_blast
from mrsynth.solvers import synthesize
from mrsynth.solvers.symbolic_counter_extract import choose_counterstrategy
from mrsynth.verifier import verify
from mrsynth.verifier.symbolic_counterstrategy import verify_symbolic_counterstrategy

UNREALIZABLE = [make for make, expected in hand_solved.EXPECTED.items() if not expected]
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
UNREALIZABLE_SPEC = os.path.join(ROOT, "tests", "data", "slugs",
                                 "unrealizable_liveness.structuredslugs")
EXAMPLE2 = os.path.join(ROOT, "examples", "example2.yaml")


def _symbolic(bitgame) -> SymbolicCounterstrategy:
    result = synthesize(bitgame, "bdd", controller="symbolic")
    assert not result.realizable and result.counterstrategy is None
    assert result.stats["controller"] == "symbolic"
    assert isinstance(result.symbolic, SymbolicCounterstrategy)
    return result.symbolic


def _all_checks(bitgame, counter: SymbolicCounterstrategy, tmp_path) -> None:
    report = verify_symbolic_counterstrategy(bitgame, counter)
    assert report.ok, report.problems
    assert report.kind == "counterstrategy"
    expanded = counter.expand()
    assert expanded.kind == "counterstrategy"
    explicit = verify(bitgame, expanded)
    assert explicit.ok, explicit.problems
    assert report.checked["reachable_nodes"] == len(expanded) == counter.count()["nodes"]
    # just in time: the environment's move of every node is the one its successors share
    keys = {}
    for state in counter.initial_states():
        keys[(state, counter.start(state))] = True
    frontier = list(keys)
    while frontier:
        state, memory = frontier.pop()
        move = counter.next_move(state, memory)
        assert move is not None
        for nxt, mem in counter.replies(state, memory):
            assert nxt[: counter.n_inputs] == move
            if (nxt, mem) not in keys:
                keys[(nxt, mem)] = True
                frontier.append((nxt, mem))
    assert len(keys) == len(expanded)
    path = tmp_path / "counter.json"
    write_symbolic_counterstrategy(counter, path)
    doc = json.loads(path.read_text())
    assert doc["format"] == "mrsynth-symbolic-controller" and doc["kind"] == "counterstrategy"
    back = read_symbolic_any(path, bitgame)
    assert isinstance(back, SymbolicCounterstrategy)
    assert back.expand().nodes == expanded.nodes
    assert verify_symbolic_counterstrategy(bitgame, back).ok


@pytest.mark.parametrize("encoding", ["binary", "onehot"])
@pytest.mark.parametrize("make", UNREALIZABLE, ids=lambda f: f.__name__)
def test_hand_solved_symbolic_counterstrategies(make, encoding, tmp_path):
    bitgame = bit_blast(make(), encoding)
    _all_checks(bitgame, _symbolic(bitgame), tmp_path)


@settings(max_examples=50, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(gamegen.games())
def test_random_games_symbolic_counterstrategies(tmp_path, game):
    bitgame = bit_blast(game, "binary")
    reference = synthesize(bitgame, "explicit", controller="explicit")
    result = synthesize(bitgame, "bdd", controller="symbolic")
    assert result.realizable == reference.realizable
    if not result.realizable:
        _all_checks(bitgame, result.symbolic, tmp_path)
        assert verify(bitgame, reference.counterstrategy).ok


@st.composite
def liveness_games(draw):
    """Random games with two system goals and one or two environment goals, no initial
    conditions: unrealizable ones need the counterstrategy's memory (j, i)."""
    game = draw(gamegen.games(max_bools=2))
    names = [(v.name, p) for v in game.inputs + game.outputs if v.is_bool for p in (False, True)]
    live = gamegen.formulas(names, [], max_leaves=4)
    env = tuple(draw(st.lists(live, min_size=1, max_size=2)))
    sys_goals = tuple(draw(st.lists(live, min_size=2, max_size=2)))
    return dataclasses.replace(game, env_init=(), sys_init=(), env_liveness=env,
                               sys_liveness=sys_goals).validate()


@settings(max_examples=50, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(liveness_games())
def test_random_liveness_games_symbolic_counterstrategies(tmp_path, game):
    bitgame = bit_blast(game, "binary")
    reference = synthesize(bitgame, "explicit", controller="explicit")
    result = synthesize(bitgame, "bdd", controller="symbolic")
    assert result.realizable == reference.realizable
    if not result.realizable:
        _all_checks(bitgame, result.symbolic, tmp_path)
        # the same choices as the explicit extraction: the same machine size
        assert len(result.symbolic.expand()) == len(reference.counterstrategy)


def test_example2_one_at_a_time(tmp_path):
    game = mrsynth.load(EXAMPLE2, motion="one-at-a-time")
    counter = _symbolic(game)
    assert counter.n_sys_goals * counter.n_env_goals >= 1
    _all_checks(game, counter, tmp_path)


# ---------------------------------------------------------------------- broken ones refused
def _names(c: SymbolicCounterstrategy):
    n, k = len(c.variables), c.n_inputs
    cur = [current_name(i) for i in range(n)]
    nxt = [next_name(i) for i in range(n)]
    return cur, nxt[:k], nxt[k:]


def _broken(c: SymbolicCounterstrategy, **changes) -> SymbolicCounterstrategy:
    out = copy.copy(c)
    for key, value in changes.items():
        setattr(out, key, value)
    return out


def _refused(bitgame, c, word: str) -> tuple[str, ...]:
    report = verify_symbolic_counterstrategy(bitgame, c)
    assert not report.ok
    assert any(word in p for p in report.problems), report.problems
    return report.problems


def test_a_missing_system_move_is_refused():
    bitgame = bit_blast(hand_solved.chase_without_assumption(), "binary")
    c = _symbolic(bitgame)
    assert verify_symbolic_counterstrategy(bitgame, c).ok
    b = c.bdd
    cur, xp, yp = _names(c)
    reach = c.reachable()
    k = next(k for k, r in enumerate(reach) if r & c.relations[k] != b.false)
    one = b.cube(b.pick(reach[k] & c.relations[k], care_vars=cur + xp + yp))
    relations = list(c.relations)
    relations[k] = relations[k] & ~one
    _refused(bitgame, _broken(c, relations=relations), "not in the relation")


def test_an_environment_move_outside_rho_e_is_refused():
    bitgame = bit_blast(hand_solved.environment_reads_outputs(), "binary")
    c = _symbolic(bitgame)
    assert verify_symbolic_counterstrategy(bitgame, c).ok
    _, xp, _ = _names(c)
    raise_x = c.bdd.var(xp[0])          # x' = 1 everywhere: rho_e forbids it after y = 1
    _refused(bitgame, _broken(c, moves=[raise_x] * len(c.moves)), "violates rho_e")


def test_a_play_where_the_system_meets_its_goal_is_refused():
    bitgame = bit_blast(hand_solved.copy_without_assumption(), "binary")
    c = _symbolic(bitgame)
    assert verify_symbolic_counterstrategy(bitgame, c).ok
    b = c.bdd
    _, xp, yp = _names(c)
    raise_x = b.var(xp[0])              # the environment raises x: the system copies it to y
    copy_reply = b.apply("<=>", b.var(yp[0]), b.var(xp[0]))
    broken = _broken(c, moves=[raise_x], relations=[raise_x & copy_reply])
    problems = _refused(bitgame, broken, "meets every system goal")
    assert all("rho" not in p for p in problems)      # only the play's goals are wrong


def test_a_play_that_breaks_the_assumption_is_refused():
    bitgame = bit_blast(hand_solved.wrong_assumption(), "binary")
    c = _symbolic(bitgame)
    assert verify_symbolic_counterstrategy(bitgame, c).ok
    b = c.bdd
    _, xp, yp = _names(c)
    idle = ~b.var(xp[0]) & ~b.var(xp[1])  # x1 and x2 kept false: []<>x2 broken
    reply = ~b.var(yp[0])                 # rho_s: y' -> x1'
    broken = _broken(c, moves=[idle] * len(c.moves), relations=[idle & reply] * len(c.moves))
    _refused(bitgame, broken, "avoids environment goal")


def test_a_wrong_initial_input_is_refused():
    bitgame = bit_blast(hand_solved.copy_without_assumption(), "binary")
    c = _symbolic(bitgame)
    b = c.bdd
    cur, _, _ = _names(c)
    _refused(bitgame, _broken(c, init=c.init & ~b.var(cur[1])), "initial output")
    _refused(bitgame, _broken(c, initial_input=b.false), "initial input")


def test_a_counterstrategy_of_another_game_is_refused():
    c = _symbolic(bit_blast(hand_solved.copy_without_assumption(), "binary"))
    other = bit_blast(hand_solved.chase_without_assumption(), "binary")
    with pytest.raises(StrategyError):
        verify_symbolic_counterstrategy(other, c)


# ---------------------------------------------------------------------- choice, API, CLI
def test_auto_chooses_the_counterstrategy_form_by_the_count():
    bitgame = bit_blast(hand_solved.chase_without_assumption(), "binary")
    result = synthesize(bitgame, "bdd", controller="auto")
    assert result.counterstrategy is not None and result.symbolic is None
    assert result.stats["controller"] == "explicit"
    assert "within the explicit budget" in result.stats["controller_reason"]
    moves = sum(len(n.successors) for n in result.counterstrategy.nodes.values())
    assert result.stats["strategy_moves"] == moves > 0
    fits = synthesize(bitgame, "bdd", controller="auto", explicit_budget=moves)
    assert fits.stats["controller"] == "explicit" and fits.symbolic is None
    over = synthesize(bitgame, "bdd", controller="auto", explicit_budget=moves - 1)
    assert over.stats["controller"] == "symbolic" and over.counterstrategy is None
    assert isinstance(over.symbolic, SymbolicCounterstrategy)
    assert f"budget of {moves - 1} moves" in over.stats["controller_reason"]
    c = _symbolic(bitgame)
    stats: dict = {}
    assert choose_counterstrategy(c, stats, budget=0)[0] == "symbolic"
    assert stats["reachable_moves"] == c.count()["moves"] > 0
    with pytest.raises(SolverError, match="bdd back end"):
        synthesize(bitgame, "explicit", controller="symbolic")


def test_api_symbolic_counterstrategy_round_trip(tmp_path):
    result = mrsynth.synthesize(UNREALIZABLE_SPEC, "bdd", controller="symbolic")
    assert isinstance(result.controller, SymbolicCounterstrategy) and result.verified
    path = tmp_path / "c.json"
    result.write(path)
    assert mrsynth.verify(UNREALIZABLE_SPEC, path).ok
    game, back = mrsynth.api.load_with_strategy(UNREALIZABLE_SPEC, path)
    assert isinstance(back, SymbolicCounterstrategy)
    assert len(mrsynth.api.explicit(back, game)) == len(result.controller.expand())
    assert "symbolic counterstrategy of" in repr(result)
    assert "symbolic counterstrategy of" in result._repr_html_()


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "mrsynth.cli", *args], capture_output=True,
                          text=True, env=dict(os.environ), cwd=ROOT)


def test_cli_symbolic_counterstrategy_file(tmp_path):
    out = tmp_path / "c.json"
    run = _cli("synth", EXAMPLE2, "--encoding", "one-at-a-time", "--solver", "bdd",
               "--controller", "symbolic", "-o", str(out))
    assert run.returncode == 20, run.stderr
    assert run.stdout.splitlines()[0] == "UNREALIZABLE"
    assert "counterstrategy: symbolic" in run.stdout and "verified" in run.stdout
    assert json.loads(out.read_text())["kind"] == "counterstrategy"
    run = _cli("verify", EXAMPLE2, str(out), "--encoding", "one-at-a-time")
    assert run.returncode == 0 and "VERIFIED" in run.stdout, run.stdout + run.stderr
    run = _cli("verify", EXAMPLE2, str(out), "--encoding", "one-at-a-time", "--json")
    record = json.loads(run.stdout)
    assert record["ok"] and record["kind"] == "counterstrategy" and record["states"] > 0
