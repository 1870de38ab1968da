"""Env goals with disjoint guards decided in one inner fixpoint give the same sets, rank by rank,
as one inner fixpoint per goal; and every back end's answer stays the explicit reference's."""

from __future__ import annotations

import gamegen
import pytest
from hypothesis import HealthCheck, assume, given, settings

from mrsynth.game.bits import bit_blast
from mrsynth.logic import ast
from mrsynth.solvers.extract import extract_counterstrategy, extract_strategy
from mrsynth.solvers.fixpoint import care_formula, env_winning_region, winning_region
from mrsynth.solvers.goal_groups import env_goal_groups, guard
from mrsynth.solvers.registry import get_backend
from mrsynth.solvers.synthesis import initial_states_win
from mrsynth.spec.loading import LoadOptions, load_bitgame
from mrsynth.verifier import verify

a, b, c = ast.Var("a", False), ast.Var("b", False), ast.Var("c", True)


def test_guard_is_read_off_the_negated_goal():
    assert guard(ast.Implies(a, c)) == a                       # !(a -> c') = a & !c'
    assert guard(ast.Or((a, c))) == ast.neg(a)                 # !(a | c') = !a & !c'
    assert guard(ast.Not(ast.And((a, c)))) == a                # !!(a & c') = a & c'
    assert guard(ast.Implies(ast.And((a, b)), c)) == ast.And((a, b))
    assert guard(ast.Or((ast.Not(a), ast.Not(b), c))) == ast.And((a, b))
    assert guard(c) is None                                    # only the next step
    assert guard(ast.Iff(a, c)) is None                        # nothing current is implied
    assert guard(ast.And((a, c))) is None                      # !(a & c') implies nothing current


def _patrol(tmp_path, robots: int, fairness: str):
    rows = "\n".join(f"  - {{name: r{k}, start: r{s}}}" for k, s in enumerate((1, 3, 9)[:robots]))
    path = tmp_path / "patrol.yaml"
    path.write_text(f"name: patrol\nworkspace:\n  grid: {{rows: 3, cols: 3}}\nrobots:\n{rows}\n"
                    "sys_liveness:\n  - r0.in(r9)\n  - r0.in(r1)\n")
    return load_bitgame(path, LoadOptions(fairness=fairness))


@pytest.mark.parametrize("solver", ["explicit", "bdd"])
def test_per_region_fairness_groups_by_robot_or_region(tmp_path, solver):
    bitgame = _patrol(tmp_path, 2, "per-region")
    backend = get_backend(solver)(bitgame)
    care = backend.from_formula(care_formula(bitgame.game))
    groups = env_goal_groups(backend, care)
    assert sorted(i for g in groups for i in g.members) == list(range(18))
    assert [len(g.members) for g in groups] == [9, 9]           # the fewest groups: 2 lines
    for g in groups:                                            # pairwise disjoint guards
        for x, p in enumerate(g.sets):
            for q in g.sets[x + 1:]:
                assert backend.is_empty(backend.conj(p, q))


def test_per_robot_fairness_has_no_joint_group(tmp_path):
    bitgame = _patrol(tmp_path, 2, "per-robot")
    backend = get_backend("bdd")(bitgame)
    groups = env_goal_groups(backend, backend.from_formula(care_formula(bitgame.game)))
    assert not any(g.joint for g in groups) and len(groups) == 2


def _grouped_backend(solver, game):
    """``solver``'s back end on ``game``, which has a joint group of env goals (else rejected)."""
    if solver == "oxidd":
        pytest.importorskip("oxidd")
    bitgame = bit_blast(game)
    # asked of the explicit back end, before any BDD exists: a rejected example's frames must
    # not hold BDDs of a manager that may be collected before them
    listed = get_backend("explicit")(bitgame)
    assume(any(g.joint for g in env_goal_groups(listed, listed.from_formula(
        care_formula(bitgame.game)))))
    return get_backend(solver)(bitgame)


def _ranks(backend, fp):
    return [[(y, xs) for y, xs in zip(r.y, r.x)] for r in fp.goals]


@pytest.mark.parametrize("solver", ["explicit", "bdd", "oxidd"])
@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                  HealthCheck.filter_too_much])
@given(game=gamegen.guarded_games())
def test_groups_give_the_same_sets_rank_by_rank(solver, game):
    """Rounds iteration: every Y and X set with groups equals the one without; each-goal
    iteration (another chaotic order): the same winning region."""
    backend = _grouped_backend(solver, game)
    grouped = winning_region(backend)
    plain = winning_region(backend, group_goals=False)
    assert backend.equal(grouped.z, plain.z)
    assert len(grouped.goals) == len(plain.goals)
    for r, s in zip(grouped.goals, plain.goals):
        assert len(r.y) == len(s.y)
        for y1, y2 in zip(r.y, s.y):
            assert backend.equal(y1, y2)
        for xs1, xs2 in zip(r.x, s.x):
            assert all(backend.equal(x1, x2) for x1, x2 in zip(xs1, xs2))
    for keep in (True, False):
        each = winning_region(backend, y_update="each-goal", keep_ranks=keep)
        assert backend.equal(each.z, plain.z)


@pytest.mark.parametrize("solver", ["pysat", "z3", "bdd"])
@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                  HealthCheck.filter_too_much])
@given(game=gamegen.guarded_games(max_bools=1))
def test_grouped_answers_are_the_references_and_strategies_verify(solver, game):
    """Every back end, grouping on, against the explicit reference with grouping off; the
    strategy from the grouped ranks passes the independent verifier."""
    bitgame = bit_blast(game)
    reference = get_backend("explicit")(bitgame)
    ref_fp = winning_region(reference, group_goals=False)
    expected = initial_states_win(reference, ref_fp.z)
    backend = get_backend(solver)(bitgame)
    for y_update in ("rounds", "each-goal"):
        fp = winning_region(backend, y_update=y_update)
        assert initial_states_win(backend, fp.z) == expected, y_update
    if expected:
        strategy = extract_strategy(backend, winning_region(backend))
        report = verify(bitgame, strategy)
        assert report.ok, report.problems



# ------------------------------------------------------------------ the environment's side
def _env_sets(backend, efp):
    return [(layer.below, layer.yb, layer.xb) for layer in efp.layers]


@pytest.mark.parametrize("solver", ["explicit", "bdd", "oxidd"])
@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                  HealthCheck.filter_too_much])
@given(game=gamegen.guarded_games())
def test_env_groups_give_the_same_iterates(solver, game):
    """The counterstrategy's fixpoint: every layer's Yb and every Xb iterate, goal by goal, the
    same with groups as without (lengths included: a counterstrategy's ranks are these)."""
    backend = _grouped_backend(solver, game)
    grouped = env_winning_region(backend)
    plain = env_winning_region(backend, group_goals=False)
    assert backend.equal(grouped.zb, plain.zb)
    assert len(grouped.layers) == len(plain.layers)
    for (below1, yb1, xb1), (below2, yb2, xb2) in zip(_env_sets(backend, grouped),
                                                      _env_sets(backend, plain)):
        assert backend.equal(below1, below2)
        assert len(yb1) == len(yb2) and all(backend.equal(u, v) for u, v in zip(yb1, yb2))
        for per_goal1, per_goal2 in zip(xb1, xb2):
            assert len(per_goal1) == len(per_goal2)
            for its1, its2 in zip(per_goal1, per_goal2):
                assert len(its1) == len(its2), "the iterates of one env goal differ in number"
                assert all(backend.equal(u, v) for u, v in zip(its1, its2))


@pytest.mark.parametrize("solver", ["explicit", "bdd"])
@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                  HealthCheck.filter_too_much])
@given(game=gamegen.guarded_games(max_bools=1))
def test_grouped_counterstrategies_verify(solver, game):
    """Unrealizable guarded games: the counterstrategy from the grouped env fixpoint passes the
    independent verifier, and the env's region is the complement of the reference's Z."""
    bitgame = bit_blast(game)
    reference = get_backend("explicit")(bitgame)
    ref_fp = winning_region(reference, group_goals=False)
    assume(not initial_states_win(reference, ref_fp.z))
    backend = get_backend(solver)(bitgame)
    fp = winning_region(backend)
    efp = env_winning_region(backend)
    care = backend.from_formula(care_formula(bitgame.game))
    assert backend.equal(backend.conj(efp.zb, care), backend.conj(backend.neg(fp.z), care))
    counter = extract_counterstrategy(backend, fp, efp)
    report = verify(bitgame, counter)
    assert report.ok, report.problems


def test_env_groups_save_epre_on_a_per_region_patrol(tmp_path):
    """An unrealizable per-region patrol (robot r0 may never enter r9, its goal): one ``epre``
    per group and iterate instead of one per goal, the same counterstrategy's sets."""
    bitgame = _patrol(tmp_path, 2, "per-region")
    path = tmp_path / "patrol.yaml"
    path.write_text(path.read_text() + "sys_safety:\n  - \"!r0.in(r9)'\"\n")
    bitgame = load_bitgame(path, LoadOptions(fairness="per-region"))
    backend = get_backend("bdd")(bitgame)
    assert not initial_states_win(backend, winning_region(backend).z)
    grouped = env_winning_region(backend)
    plain = env_winning_region(backend, group_goals=False)
    assert backend.equal(grouped.zb, plain.zb)
    assert grouped.iterations["x"] < plain.iterations["x"] / 2, (grouped.iterations,
                                                                 plain.iterations)
