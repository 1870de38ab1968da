"""One conformance suite for every back end in the registry.

Known answers (the hand-solved games of :mod:`hand_solved`, in both integer encodings), agreement
of every back end with the explicit reference on random games, and every strategy and
counterstrategy checked by the independent verifier.  Strategies are minimised (the default of
``synthesize``) and built with both reply rules (canonical, the default for these games, and
progress).
"""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import gamegen
import hand_solved
from mrsynth.solvers import SOLVERS, synthesize
from mrsynth.solvers.registry import METHODS
from mrsynth.logic import ast
from mrsynth.game.bits import bit_blast
from mrsynth.solvers.extract import GOAL_ORDERS, REPLY_RULES
from mrsynth.verifier import verify

#: every reply rule with every goal order it follows (progress replies are round-robin only)
REPLIES_AND_ORDERS = [(r, o) for r in REPLY_RULES for o in GOAL_ORDERS
                      if not (r == "progress" and o == "any")]


def _unavailable(name: str) -> str | None:
    """Why the back end ``name`` cannot be used here (its library does not import), or None."""
    from mrsynth.errors import SolverError
    from mrsynth.solvers import get_backend

    try:
        get_backend(name)
    except SolverError as exc:
        return str(exc)
    return None


def _skip_unless_available(name: str):
    reason = _unavailable(name)
    return pytest.mark.skipif(reason is not None, reason=reason or "")


#: every back end, the z3 back end's second cpre method, the BDD back end's partitioned
#: relations with dynamic reordering, and the bdd back end's algorithms on OxiDD (an extra: its
#: tests are skipped, with the reason, where ``oxidd`` is not installed)
CONFIGS = [(name, {}) for name in SOLVERS] + [("z3", {"cpre_method": "qe"}),
                                              ("bdd", {"relation": "partitioned", "reorder": True}),
                                              ("oxidd", {})]
CONFIG_IDS = [name + ("-" + "-".join(map(str, o.values())) if o else "") for name, o in CONFIGS]
CONFIG_PARAMS = [pytest.param(c, id=i, marks=_skip_unless_available(c[0]))
                 for c, i in zip(CONFIGS, CONFIG_IDS)]
#: the back ends the random games compare with the explicit reference: those installed
AGREE_CONFIGS = [c for c in CONFIGS[1:] if _unavailable(c[0]) is None]
#: the back ends that build the same controllers as explicit, least reply first
BDD_LIKE = ("bdd", "oxidd")


def _check(bitgame, result) -> None:
    controller = result.strategy if result.realizable else result.counterstrategy
    assert controller is not None
    report = verify(bitgame, controller)
    assert report.ok, "\n".join(report.problems)


@pytest.mark.parametrize("config", CONFIG_PARAMS)
@pytest.mark.parametrize("encoding", ["binary", "onehot"])
@pytest.mark.parametrize("make", list(hand_solved.EXPECTED), ids=lambda f: f.__name__)
def test_hand_solved(make, encoding, config):
    name, options = config
    bitgame = bit_blast(make(), encoding)
    result = synthesize(bitgame, name, options=options)
    assert result.realizable is hand_solved.EXPECTED[make]
    _check(bitgame, result)


@pytest.mark.parametrize("config", CONFIG_PARAMS)
@pytest.mark.parametrize("make", list(hand_solved.EXPECTED), ids=lambda f: f.__name__)
def test_hand_solved_progress_replies(make, config):
    """The progress reply rule (binary integers; canonical is the default above)."""
    name, options = config
    bitgame = bit_blast(make())
    result = synthesize(bitgame, name, options=options, reply="progress")
    assert result.realizable is hand_solved.EXPECTED[make]
    _check(bitgame, result)
    if result.strategy is not None:
        assert result.strategy.meta["reply"] == "progress"
        assert len(result.strategy) <= result.stats["strategy_states_unminimized"]


@pytest.mark.parametrize("config", CONFIG_PARAMS)
@pytest.mark.parametrize("rule", [r for r in REPLIES_AND_ORDERS if r != ("canonical", "round-robin")
                                  and r != ("progress", "round-robin")], ids=str)
@pytest.mark.parametrize("make", list(hand_solved.EXPECTED), ids=lambda f: f.__name__)
def test_hand_solved_time_replies_and_goal_orders(make, rule, config):
    """Time-aware replies and goals in any order (their strategies verified independently)."""
    name, options = config
    bitgame = bit_blast(make())
    result = synthesize(bitgame, name, options=options, reply=rule[0], goal_order=rule[1])
    assert result.realizable is hand_solved.EXPECTED[make]
    _check(bitgame, result)
    if result.strategy is not None:
        assert (result.strategy.meta["reply"], result.strategy.meta["goal_order"]) == rule


def test_strategy_replays_against_game():
    """Every transition of the explicit solver's strategy is allowed by the game (by evaluation)."""
    bitgame = bit_blast(hand_solved.two_goals_need_memory())
    strategy = synthesize(bitgame, "explicit").strategy
    names = bitgame.state_bits
    game = bitgame.game
    for node in strategy.nodes.values():
        for t in node.successors:
            nxt = strategy.nodes[t].state
            env = {(n, False): bool(v) for n, v in zip(names, node.state)}
            env.update({(n, True): bool(v) for n, v in zip(names, nxt)})
            assert ast.evaluate(game.rho_e, env) and ast.evaluate(game.rho_s, env)
    # the memory is used: the same state appears with both goals
    states = [n.state for n in strategy.nodes.values()]
    assert len(states) > len(set(states)) or len(strategy.nodes) >= 2


def _agree(game, encoding="binary", configs=AGREE_CONFIGS, reply="canonical",
           goal_order="round-robin"):
    bitgame = bit_blast(game, encoding)
    reference = synthesize(bitgame, "explicit", reply=reply, goal_order=goal_order)
    _check(bitgame, reference)
    for name, options in configs:
        result = synthesize(bitgame, name, options=options, reply=reply, goal_order=goal_order)
        assert result.realizable == reference.realizable, (name, options)
        _check(bitgame, result)


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(gamegen.games(), st.sampled_from(REPLIES_AND_ORDERS))
def test_random_games_agree(game, rule):
    _agree(game, reply=rule[0], goal_order=rule[1])


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(gamegen.games())
def test_random_games_agree_onehot(game):
    _agree(game, "onehot")


@pytest.mark.slow
@pytest.mark.parametrize("config", CONFIG_PARAMS[1:])
def test_random_games_agree_many(config):
    """5,000 random games per back end against the explicit reference, both reply rules (one
    back end a test, so that ``-k "many and bdd"`` runs one of them)."""

    @settings(max_examples=5000, deadline=None, suppress_health_check=[HealthCheck.too_slow])
    @given(gamegen.games(max_bools=3), st.sampled_from(REPLIES_AND_ORDERS))
    def agree(game, rule):
        _agree(game, configs=[config], reply=rule[0], goal_order=rule[1])

    agree()


PAPER = [("example2.yaml", "one-at-a-time", False), ("example2.yaml", "interleaved", True),
         ("example1.yaml", "one-at-a-time", True), ("example1.yaml", "interleaved", True)]


#: every (example, back end) pair but z3's quantifier elimination on Example 1 interleaved, which
#: takes minutes and is measured by experiments/benchmark_backends.py instead
def _paper_marks(spec, motion, config):
    # z3's cube learning decides Example 1 interleaved in 30-60 s: slow (pysat decides it here,
    # and z3 the other examples, the hand-solved and the random games)
    slow = spec == "example1.yaml" and motion == "interleaved" and config[0] == "z3"
    return [_skip_unless_available(config[0])] + ([pytest.mark.slow] if slow else [])


PAPER_RUNS = [pytest.param(spec, motion, expected, config, marks=_paper_marks(spec, motion, config),
                           id=f"{spec[:-5]}-{motion}-{config[0]}{'-qe' if config[1] else ''}")
              for spec, motion, expected in PAPER for config in CONFIGS
              if not (spec == "example1.yaml" and motion == "interleaved" and config[1])]


@pytest.mark.parametrize("region_encoding", ["binary", "onehot"])
@pytest.mark.parametrize("spec,motion,expected,config", PAPER_RUNS)
def test_paper_examples(spec, motion, expected, region_encoding, config):
    """The paper's result: Example 2 needs interleaving, Example 1 is realizable either way."""
    from pathlib import Path

    from mrsynth.spec.loading import LoadOptions, load_bitgame

    name, options = config
    path = Path(__file__).resolve().parent.parent / "examples" / spec
    bitgame = load_bitgame(path, LoadOptions(motion=motion, region_encoding=region_encoding))
    small = spec == "example2.yaml" or name in BDD_LIKE  # Example 1's strategies: BDDs are fast
    # Example 1 interleaved with progress replies (the default) takes seconds to minimise; it is
    # test_example1_interleaved_both_replies' job
    reply = "canonical" if spec == "example1.yaml" and motion == "interleaved" else None
    result = synthesize(bitgame, name, options=options, strategy=small, counterstrategy=small,
                        reply=reply)
    assert result.realizable is expected
    if small:
        _check(bitgame, result)


@pytest.mark.parametrize("config", CONFIG_PARAMS)
def test_example2_interleaved_every_reply_rule(config):
    """Example 2 interleaved under every reply rule and goal order on every back end: one
    fixpoint, a strategy per rule, each verified and minimised (the default's through
    ``synthesize``)."""
    from pathlib import Path

    from mrsynth.controller.minimize import minimize
    from mrsynth.solvers import get_backend
    from mrsynth.solvers.extract import extract_strategy
    from mrsynth.solvers.fixpoint import winning_region
    from mrsynth.spec.loading import LoadOptions, load_bitgame

    name, options = config
    path = Path(__file__).resolve().parent.parent / "examples" / "example2.yaml"
    bitgame = load_bitgame(path, LoadOptions(motion="interleaved"))
    backend = get_backend(name)(bitgame, **options)
    fp = winning_region(backend)
    for reply, goal_order in REPLIES_AND_ORDERS:
        strategy = extract_strategy(backend, fp, reply=reply, goal_order=goal_order)
        for controller in (strategy, minimize(bitgame, strategy)):
            report = verify(bitgame, controller)
            assert report.ok, (reply, goal_order, report.problems)
    result = synthesize(bitgame, name, options=options)
    assert result.realizable
    _check(bitgame, result)


def _wide_game(n_noise: int, assumption: bool):
    """A request/grant game beside ``n_noise`` input bits the system must copy.

    ``grant'`` only after ``req``; goal []<>grant; with ``assumption``, []<>req; the outputs start
    at 0.  Realizable exactly with the assumption (without it the environment never requests,
    and its counterstrategy is one move per step, whatever the noise).  Its state space
    has 2 * (n_noise + 1) bits, but every set of the fixpoint is a few literals over req, grant.
    """
    from mrsynth.game.game import Game, Variable

    req, grant = ast.Var("req"), ast.Var("grant")
    noise = [f"n{i}" for i in range(n_noise)]
    copies = [f"m{i}" for i in range(n_noise)]
    env = tuple(Variable(v, "env") for v in ["req"] + noise)
    sys = tuple(Variable(v, "sys") for v in ["grant"] + copies)
    safety = tuple(ast.Iff(ast.Var(m, True), ast.Var(n, True)) for n, m in zip(noise, copies))
    return Game(env, sys, sys_init=tuple(ast.neg(ast.Var(v)) for v in ["grant"] + copies),
                sys_safety=safety + (ast.Implies(ast.Var("grant", True), req),),
                env_liveness=(req,) if assumption else (), sys_liveness=(grant,))


# z3's quantifier elimination is left out of the unrealizable game: eliminating the 25 input
# bits of the environment's fixpoint did not finish in 10 minutes (the cube learning needs 0.3 s).
WIDE_CASES = [pytest.param(c, a, id=f"{i}-{'realizable' if a else 'unrealizable'}",
                           marks=_skip_unless_available(c[0]))
              for c, i in zip(CONFIGS[1:], CONFIG_IDS[1:]) for a in (True, False)
              if a or i != "z3-qe"]


@pytest.mark.parametrize("config,assumption", WIDE_CASES)
def test_state_space_too_large_to_list(config, assumption):
    """50 state bits (2^50 states, 2^25 environment moves in each): the explicit reference
    refuses the game; the SAT and SMT back ends decide it, since their sets stay small."""
    from mrsynth.errors import GameTooLargeError

    bitgame = bit_blast(_wide_game(24, assumption))
    assert len(bitgame.state_bits) == 50
    with pytest.raises(GameTooLargeError):
        synthesize(bitgame, "explicit")
    name, options = config
    # a realizable game's strategy would list 2^25 inputs per node: realizability only there
    result = synthesize(bitgame, name, options=options, strategy=False)
    assert result.realizable is assumption
    # replies are learned as ties m' <-> n', not per value of the 24 copied bits
    assert result.stats.get("answered_cubes", 0) <= 50
    if not assumption:
        _check(bitgame, result)
        assert len(result.counterstrategy.nodes) <= 8
    # the same game, small enough to list, gets the same answer from the reference
    small = bit_blast(_wide_game(2, assumption))
    assert synthesize(small, "explicit").realizable is assumption


def test_explicit_memory_budget_refuses_before_listing():
    """The explicit back end estimates each enumeration step and refuses one over its budget with
    a clear error (instead of growing until the machine kills it); with room it decides."""
    from mrsynth.errors import GameTooLargeError
    from mrsynth.solvers.explicit_backend import ExplicitBackend, default_memory_budget

    bitgame = bit_blast(_wide_game(8, True))
    with pytest.raises(GameTooLargeError, match="memory budget"):
        ExplicitBackend(bitgame, memory_budget=10_000)
    assert synthesize(bitgame, "explicit", strategy=False).realizable is True
    assert default_memory_budget() > 2**28


def _refined_options(backend, fp, state):
    """Progress-style options for ``state``: each class target with groups of set memberships."""
    from mrsynth.solvers.base import InSet

    ranks = fp.goals[0]
    sets = [InSet(fp.z)] + [InSet(y) for y in ranks.y] + [InSet(x) for row in ranks.x for x in row]
    groups = [sets[k:k + 2] for k in range(0, len(sets), 2)]
    return [(InSet(fp.z_care), groups), (ast.TRUE, groups[::-1])]


@pytest.mark.parametrize("name", ["explicit", "bdd", "pysat", "z3",
                                  pytest.param("oxidd", marks=_skip_unless_available("oxidd"))])
@pytest.mark.parametrize("make", list(hand_solved.EXPECTED), ids=lambda f: f.__name__)
def test_batched_refined_answers_match_the_one_move_at_a_time_default(make, name):
    """Each back end's ``answer_moves_refined`` gives, move by move, the option of the default
    (one ``sys_reply`` per move and formula tried) and a reply meeting the same narrowed target;
    bdd and explicit give the very same reply (the least), as the default does on them."""
    from mrsynth.solvers import get_backend
    from mrsynth.solvers.base import Backend
    from mrsynth.solvers.fixpoint import winning_region

    bitgame = bit_blast(make())
    backend = get_backend(name)(bitgame)
    fp = winning_region(backend)
    if not fp.complete:
        return
    for state in list(backend.states(fp.z))[:12]:
        options = _refined_options(backend, fp, state)
        fast = backend.answer_moves_refined(state, options)
        slow = Backend.answer_moves_refined(backend, state, options)
        assert [(x, k) for x, _, k in fast] == [(x, k) for x, _, k in slow]
        if name in ("explicit",) + BDD_LIKE:
            assert fast == slow
        for (x, y, k), (_, y_slow, _) in zip(fast, slow):
            if k is None:
                continue
            nxt = tuple(x) + tuple(y)
            nxt_slow = tuple(x) + tuple(y_slow)
            for group in options[k][1]:
                # the first formula of a group a reply meets is the one the narrowing took
                firsts = [next((n for n, f in enumerate(group) if backend.contains(f.set, s)),
                               None) for s in (nxt, nxt_slow)]
                assert firsts[0] == firsts[1], (state, x, group)


@pytest.mark.parametrize("reply", [r if r != "time" else pytest.param(r, marks=pytest.mark.slow)
                                   for r in REPLY_RULES])
@pytest.mark.parametrize("name", ["bdd", pytest.param("explicit", marks=pytest.mark.slow),
                                  pytest.param("pysat", marks=pytest.mark.slow),
                                  pytest.param("oxidd", marks=_skip_unless_available("oxidd"))])
def test_example1_interleaved_both_replies(name, reply):
    """Example 1 interleaved, both reply rules, minimised and verified; ``smallest`` is within the
    paper's 204 states."""
    from pathlib import Path

    from mrsynth.spec.loading import LoadOptions, load_bitgame

    path = Path(__file__).resolve().parent.parent / "examples" / "example1.yaml"
    bitgame = load_bitgame(path, LoadOptions(motion="interleaved"))
    result = synthesize(bitgame, name, reply=reply)
    assert result.realizable and result.stats["reply"] == reply
    _check(bitgame, result)
    assert len(result.strategy) <= result.stats["strategy_states_unminimized"]
    small = synthesize(bitgame, name, reply=reply, minimize="smallest")
    _check(bitgame, small)
    assert len(small.strategy) <= 204


def test_default_reply_rule_by_motion_and_back_end():
    from pathlib import Path

    from mrsynth.spec.loading import LoadOptions, load_bitgame
    from mrsynth.solvers.synthesis import default_reply

    path = Path(__file__).resolve().parent.parent / "examples" / "example2.yaml"
    inter = load_bitgame(path, LoadOptions(motion="interleaved"))
    one = load_bitgame(path, LoadOptions(motion="one-at-a-time"))
    assert [default_reply(inter, s) for s in ("explicit", "bdd", "pysat", "z3")] == [
        "progress", "progress", "canonical", "canonical"]
    assert [default_reply(one, s) for s in ("explicit", "bdd", "pysat", "z3")] == ["canonical"] * 4
    made = synthesize(inter, "auto")
    assert (made.stats["reply"], made.stats["goal_order"]) == ("progress", "round-robin")
    timed = synthesize(inter, "auto", reply="time")
    assert (timed.stats["reply"], timed.stats["goal_order"]) == ("time", "any")
    assert synthesize(inter, "auto", reply="progress").stats["goal_order"] == "round-robin"
    assert (default_reply(inter, "oxidd"), default_reply(one, "oxidd")) == ("progress", "canonical")
    assert synthesize(inter, "auto", reply="canonical").stats["reply"] == "canonical"
    slugs = sorted((path.parent.parent / "tests" / "data" / "slugs").glob("*.structuredslugs"))
    if slugs:  # a slugs file has no motion model
        assert default_reply(load_bitgame(slugs[0]), "bdd") == "canonical"


# ---------------------------------------------------------------------- back ends on extras
#: the back ends on optional libraries (pyproject's extras): the same known answers, random-game
#: agreement and verification; skipped, with the reason, where the library is not installed
def _method_param(name):
    return pytest.param(name, id=name, marks=_skip_unless_available(name))


METHOD_PARAMS = [_method_param(name) for name in METHODS]


@pytest.mark.parametrize("name", METHOD_PARAMS)
@pytest.mark.parametrize("encoding", ["binary", "onehot"])
@pytest.mark.parametrize("make", list(hand_solved.EXPECTED), ids=lambda f: f.__name__)
def test_method_hand_solved(make, encoding, name):
    bitgame = bit_blast(make(), encoding)
    for reply, goal_order in REPLIES_AND_ORDERS:
        result = synthesize(bitgame, name, reply=reply, goal_order=goal_order)
        assert result.realizable is hand_solved.EXPECTED[make]
        _check(bitgame, result)


@pytest.mark.parametrize("name", METHOD_PARAMS)
def test_method_random_games_agree(name):
    @settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
    @given(gamegen.games(), st.sampled_from(REPLIES_AND_ORDERS),
           st.sampled_from(["binary", "onehot"]))
    def agree(game, rule, encoding):
        _agree(game, encoding, configs=[(name, {})], reply=rule[0], goal_order=rule[1])

    agree()


@pytest.mark.slow
@pytest.mark.parametrize("name", METHOD_PARAMS)
@pytest.mark.parametrize("motion,expected", [("one-at-a-time", False), ("interleaved", True)])
def test_method_example2(name, motion, expected):
    """The paper's Example 2 (a minute with interpolation one robot at a time, more than five
    interleaved, on a loaded machine)."""
    from pathlib import Path

    from mrsynth.spec.loading import LoadOptions, load_bitgame

    path = Path(__file__).resolve().parent.parent / "examples" / "example2.yaml"
    bitgame = load_bitgame(path, LoadOptions(motion=motion))
    result = synthesize(bitgame, name)
    assert result.realizable is expected
    _check(bitgame, result)


#: copied bits of the wide game per method: each DepQBF query of ``qbf`` grows exponentially
#: with them (6 bits: 0.2 / 0.7 s, 8 bits: 5.6 / 21 s, 12 bits: not done in 15 minutes)
WIDE_BITS = {"qbf": 6}


@pytest.mark.parametrize("name", METHOD_PARAMS)
@pytest.mark.parametrize("assumption", [True, False])
def test_method_state_space_too_large_to_list(name, assumption):
    """The request/grant game of test_state_space_too_large_to_list, with 12 copied bits (fewer
    where a method's queries grow exponentially with them, :data:`WIDE_BITS`)."""
    bitgame = bit_blast(_wide_game(WIDE_BITS.get(name, 12), assumption))
    result = synthesize(bitgame, name, strategy=False)
    assert result.realizable is assumption
    if not assumption:
        _check(bitgame, result)
