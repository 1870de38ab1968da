"""Symbolic controllers: built from the bdd fixpoint, checked by the symbolic verifier (and their
expansions by the explicit one), written and read back, refused when broken."""

from __future__ import annotations

import copy
import json
import os
import subprocess
import sys

import pytest
from hypothesis import HealthCheck, given, settings

import gamegen
import hand_solved
import mrsynth
from mrsynth.controller.symbolic import (SymbolicController, current_name, next_name,
                                         read_symbolic, write_symbolic)
from mrsynth.errors import SolverError
from mrsynth.game.bits import bit_blast, int_variable
from mrsynth.game.game import Game
from mrsynth.logic import ast
from mrsynth.solvers import synthesize
from mrsynth.solvers.symbolic_extract import choose_controller
from mrsynth.verifier import verify
from mrsynth.verifier.symbolic import verify_symbolic

REALIZABLE = [make for make, expected in hand_solved.EXPECTED.items() if expected]
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SPEC = os.path.join(ROOT, "tests", "data", "slugs", "integers.structuredslugs")


def _symbolic(bitgame) -> SymbolicController:
    result = synthesize(bitgame, "bdd", controller="symbolic")
    assert result.realizable and result.strategy is None
    assert result.stats["controller"] == "symbolic"
    return result.symbolic


def _all_checks(bitgame, controller: SymbolicController, tmp_path) -> None:
    report = verify_symbolic(bitgame, controller)
    assert report.ok, report.problems
    expanded = controller.expand()
    explicit = verify(bitgame, expanded)
    assert explicit.ok, explicit.problems
    assert report.checked["reachable_nodes"] == len(expanded)
    # just in time: every edge of the expansion is the controller's next move
    for node in expanded.nodes.values():
        for succ in node.successors:
            target = expanded.nodes[succ]
            x = expanded.input_part(target)
            assert controller.next_move(node.state, x, node.goal) == (
                expanded.output_part(target), target.goal)
    reach = controller.reachable()
    assert controller._expand_dicts(reach) == expanded.nodes   # the wide-state path agrees
    path = tmp_path / "controller.json"
    write_symbolic(controller, path)
    back = read_symbolic(path, bitgame)
    assert back.expand().nodes == expanded.nodes
    assert verify_symbolic(bitgame, back).ok


@pytest.mark.parametrize("encoding", ["binary", "onehot"])
@pytest.mark.parametrize("make", REALIZABLE, ids=lambda f: f.__name__)
def test_hand_solved_symbolic_controllers(make, encoding, tmp_path):
    bitgame = bit_blast(make(), encoding)
    _all_checks(bitgame, _symbolic(bitgame), tmp_path)


@settings(max_examples=60, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(gamegen.games())
def test_random_games_symbolic_controllers(tmp_path, game):
    bitgame = bit_blast(game, "binary")
    result = synthesize(bitgame, "bdd", controller="symbolic")
    if result.realizable:
        _all_checks(bitgame, result.symbolic, tmp_path)
    else:   # a symbolic counterstrategy: tests/test_symbolic_counterstrategy.py
        assert result.counterstrategy is None and result.symbolic.kind == "counterstrategy"


# ---------------------------------------------------------------------- broken controllers
def _names(c: SymbolicController):
    n, k = len(c.variables), c.n_inputs
    cur = [current_name(i) for i in range(n)]
    nxt = [next_name(i) for i in range(n)]
    return cur, nxt[:k], nxt[k:]


def _one_move(c: SymbolicController, j: int = 0):
    """A reachable state of goal ``j`` and a move the relation answers, as a cube."""
    reach = c.reachable()[j]
    cur, xp, _ = _names(c)
    taken = reach & c.relations[j]
    a = c.bdd.pick(c.bdd.exist([v for v in taken.support if v not in cur + xp], taken),
                   care_vars=cur + xp)
    return c.bdd.cube(a)


def _broken(c: SymbolicController, **changes) -> SymbolicController:
    out = copy.copy(c)
    for key, value in changes.items():
        setattr(out, key, value)
    return out


def test_a_missing_move_is_refused():
    bitgame = bit_blast(hand_solved.copy_with_assumption(), "binary")
    c = _symbolic(bitgame)
    move = _one_move(c)
    broken = _broken(c, relations=[c.relations[0] & ~move] + c.relations[1:])
    report = verify_symbolic(bitgame, broken)
    assert not report.ok
    assert any("no reply" in p for p in report.problems)


def test_a_move_outside_rho_s_is_refused():
    bitgame = bit_blast(hand_solved.copy_with_assumption(), "binary")  # rho_s: y' <-> x'
    c = _symbolic(bitgame)
    b = c.bdd
    _, xp, yp = _names(c)
    move = _one_move(c)
    wrong = b.let({yp[0]: ~b.var(yp[0])}, c.relations[0] & move)  # the other reply
    broken = _broken(c, relations=[(c.relations[0] & ~move) | wrong])
    report = verify_symbolic(bitgame, broken)
    assert not report.ok
    assert any("violates rho_s" in p for p in report.problems)


def test_a_goal_never_reached_is_refused():
    """free_goal: []<>y, no constraints; a relation that always answers y' = 0 is total and safe,
    but the goal counter never moves: refused by the liveness check (a fair cycle)."""
    bitgame = bit_blast(hand_solved.free_goal(), "binary")
    c = _symbolic(bitgame)
    b = c.bdd
    _, _, yp = _names(c)
    lazy = b.exist(yp, c.relations[0]) & ~b.var(yp[0])
    broken = _broken(c, relations=[lazy])
    report = verify_symbolic(bitgame, broken)
    assert not report.ok
    assert any("never reached" in p for p in report.problems)
    assert not verify(bitgame, broken.expand()).ok      # the explicit verifier agrees


def test_a_rank_that_does_not_decrease_is_refused():
    """A counter n in 0..2 that may stay or step up (2 wraps to 0), goal []<>(n = 2): the
    controller counts up, one rank down per step; one that keeps the counter still (its rank
    never decreases) is total and safe but refused."""
    bitgame = bit_blast(_lazy_counter(), "binary")
    c = _symbolic(bitgame)
    b = c.bdd
    cur, xp, yp = _names(c)
    n_in = c.n_inputs
    still = b.true
    for k, v in enumerate(yp):
        still &= b.apply("<=>", b.var(v), b.var(cur[n_in + k]))
    rho = _rho(bitgame, b)
    lazy = []
    for rel in c.relations:
        stay = b.exist(yp, rel) & still & rho
        lazy.append(stay | (rel & ~b.exist(yp, stay)))
    broken = _broken(c, relations=lazy)
    report = verify_symbolic(bitgame, broken)
    assert not report.ok
    assert any("never reached" in p for p in report.problems)
    assert not verify(bitgame, broken.expand()).ok


def _lazy_counter() -> Game:
    n, np_ = ast.IntVar("n"), ast.IntVar("n", True)
    step = ast.disj(ast.Compare("=", np_, n), ast.Compare("=", np_, ast.Add(n, ast.IntConst(1))),
                    ast.conj(ast.Compare("=", n, ast.IntConst(2)),
                             ast.Compare("=", np_, ast.IntConst(0))))
    return Game(hand_solved.X, (int_variable("n", "sys", 0, 2),),
                sys_init=(ast.Compare("=", n, ast.IntConst(0)),), sys_safety=(step,),
                sys_liveness=(ast.Compare("=", n, ast.IntConst(2)),))


def _rho(bitgame, b):
    """rho_s of the game in the controller's manager (for building broken controllers)."""
    index = {name: k for k, name in enumerate(bitgame.state_bits)}

    def go(f):
        if isinstance(f, ast.Const):
            return b.true if f.value else b.false
        if isinstance(f, ast.Var):
            k = index[f.name]
            return b.var(next_name(k) if f.primed else current_name(k))
        args = [go(a) for a in ast.children(f)]
        if isinstance(f, ast.Not):
            return ~args[0]
        if isinstance(f, ast.And):
            out = b.true
            for a in args:
                out &= a
            return out
        if isinstance(f, ast.Or):
            out = b.false
            for a in args:
                out |= a
            return out
        if isinstance(f, ast.Implies):
            return ~args[0] | args[1]
        if isinstance(f, ast.Iff):
            return b.apply("<=>", args[0], args[1])
        if isinstance(f, ast.Xor):
            return b.apply("xor", args[0], args[1])
        raise AssertionError(f)

    out = b.true
    for f in bitgame.game.sys_safety:
        out &= go(f)
    return out


def test_missing_initial_states_and_a_wrong_goal_are_refused():
    bitgame = bit_blast(hand_solved.copy_with_assumption(), "binary")
    c = _symbolic(bitgame)
    report = verify_symbolic(bitgame, _broken(c, init=c.bdd.false))
    assert not report.ok and any("initial" in p for p in report.problems)
    report = verify_symbolic(bitgame, _broken(c, goals=[c.bdd.true]))
    assert not report.ok and any("differs from the game" in p for p in report.problems)


def test_a_controller_of_another_game_is_refused():
    c = _symbolic(bit_blast(hand_solved.copy_with_assumption(), "binary"))
    other = bit_blast(hand_solved.counter_with_range(), "binary")
    with pytest.raises(mrsynth.errors.StrategyError):
        verify_symbolic(other, c)


# ---------------------------------------------------------------------- choice, API, CLI
def test_auto_keeps_small_games_explicit_and_large_ones_symbolic():
    bitgame = bit_blast(hand_solved.two_goals_need_memory(), "binary")
    result = synthesize(bitgame, "bdd", controller="auto", minimize=False)
    assert result.strategy is not None and result.symbolic is None
    assert result.stats["controller"] == "explicit"
    assert "within the explicit budget" in result.stats["controller_reason"]
    # the budget counts the explicit machine actually built: exactly its moves fit, one less not
    moves = sum(len(n.successors) for n in result.strategy.nodes.values())
    assert result.stats["strategy_moves"] == moves > 0
    assert f"{len(result.strategy)} states and {moves} moves" in result.stats["controller_reason"]
    fits = synthesize(bitgame, "bdd", controller="auto", explicit_budget=moves)
    assert fits.stats["controller"] == "explicit" and fits.symbolic is None
    over = synthesize(bitgame, "bdd", controller="auto", explicit_budget=moves - 1)
    assert over.stats["controller"] == "symbolic" and over.strategy is None
    assert isinstance(over.symbolic, SymbolicController)
    assert f"budget of {moves - 1} moves" in over.stats["controller_reason"]
    c = _symbolic(bitgame)
    stats: dict = {}
    assert choose_controller(c, stats, budget=0)[0] == "symbolic"
    assert stats["reachable_moves"] == c.count()["moves"] > 0


def test_symbolic_needs_the_bdd_back_end():
    bitgame = bit_blast(hand_solved.free_goal(), "binary")
    with pytest.raises(SolverError, match="bdd back end"):
        synthesize(bitgame, "explicit", controller="symbolic")
    result = synthesize(bitgame, "explicit", controller="auto")
    assert result.stats["controller"] == "explicit"
    assert "keeps no BDDs" in result.stats["controller_reason"]


def test_api_symbolic_round_trip(tmp_path):
    result = mrsynth.synthesize(SPEC, "bdd", controller="symbolic")
    assert isinstance(result.controller, SymbolicController) and result.verified
    assert {"fixpoint", "extraction", "verification"} <= set(result.timings)
    path = tmp_path / "s.json"
    result.write(path)
    assert mrsynth.verify(SPEC, path).ok
    game, back = mrsynth.api.load_with_strategy(SPEC, path)
    assert isinstance(back, SymbolicController)
    assert back.meta.get("spec_sha256") == result.controller.meta.get("spec_sha256")
    assert len(result.to_networkx()) == len(back.expand())


def test_api_realizability_only_and_the_answer_first():
    told = []
    result = mrsynth.synthesize(SPEC, "bdd", strategy=False, on_answer=told.append)
    assert told == [True] and result.controller is None and "extraction" not in result.timings


def _cli(*args):
    env = dict(os.environ)
    return subprocess.run([sys.executable, "-m", "mrsynth.cli", *args], capture_output=True,
                          text=True, env=env, cwd=ROOT)


def test_cli_symbolic_controller_file(tmp_path):
    out = tmp_path / "s.json"
    run = _cli("synth", SPEC, "--solver", "bdd", "--controller", "symbolic", "-o", str(out))
    assert run.returncode == 10, run.stderr
    lines = run.stdout.splitlines()
    assert lines[0] == "REALIZABLE" and "symbolic" in run.stdout and "verified" in run.stdout
    assert json.loads(out.read_text())["format"] == "mrsynth-symbolic-controller"
    run = _cli("verify", SPEC, str(out))
    assert run.returncode == 0 and "VERIFIED" in run.stdout, run.stdout + run.stderr
    run = _cli("synth", SPEC, "--json", "--solver", "bdd", "--controller", "symbolic")
    record = json.loads(run.stdout)
    assert record["controller"] == "symbolic" and record["controller_reason"]
    assert {"fixpoint", "extraction", "verification"} <= set(record["timings"])


def test_cli_realizability_and_errors():
    run = _cli("synth", SPEC, "--realizability")
    assert run.returncode == 10 and run.stdout.splitlines()[0] == "REALIZABLE"
    assert "strategy" not in run.stdout
    run = _cli("synth", SPEC, "--solver", "explicit", "--controller", "symbolic")
    assert run.returncode == 2 and "bdd back end" in run.stderr
    assert "Traceback" not in run.stderr


def test_cli_show_and_simulate_expand_a_symbolic_file(tmp_path):
    task = os.path.join(ROOT, "examples", "corridor.yaml")
    out = tmp_path / "s.json"
    run = _cli("synth", task, "--solver", "bdd", "--controller", "symbolic", "-o", str(out))
    assert run.returncode == 10, run.stderr
    dot = tmp_path / "s.dot"
    run = _cli("show", task, str(out), "--dot", str(dot))
    assert run.returncode == 0, run.stderr
    assert "->" in dot.read_text()
    run = _cli("simulate", task, "--strategy", str(out), "--steps", "10")
    assert run.returncode == 0, run.stderr
    assert "strategy of" in run.stdout
