"""Bounded synthesis (:mod:`mrsynth.bounded`): smallest controllers, checked independently.

Every controller is checked by :func:`mrsynth.verifier.verify`; minimality is checked against an
exhaustive search and, on 1-bit games, against a brute force over every memoryless machine that
shares nothing with the library but the verifier.
"""

from __future__ import annotations

import itertools
from pathlib import Path

import pytest
from hypothesis import HealthCheck, assume, given, settings

import gamegen
import hand_solved
from mrsynth.bounded import ENCODINGS, bounded_synthesize
from mrsynth.bounded.graph import winning_graph
from mrsynth.bounded.sat_search import SatSearch
from mrsynth.bounded.search import ExhaustiveSearch
from mrsynth.errors import SolverError
from mrsynth.spec.loading import LoadOptions, load_bitgame
from mrsynth.solvers import get_backend, synthesize
from mrsynth.solvers.fixpoint import winning_region
from mrsynth.logic import ast
from mrsynth.game.bits import bit_blast, int_variable
from mrsynth.game.game import Game, InitSemantics, Variable
from mrsynth.controller.strategy import Strategy, StrategyNode
from mrsynth.verifier import verify

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"

#: the encodings that minimise memory states (qbf minimises controller states instead:
#: tests/test_bounded_qbf.py)
MEMORY_ENCODINGS = tuple(e for e in ENCODINGS if e != "qbf")

x, y = ast.Var("x"), ast.Var("y")
xp, yp = ast.Var("x", True), ast.Var("y", True)


def hub() -> Game:
    """Output s in 0..2: from 0 go to 1 or 2, from there back to 0; goals []<>(s=1), []<>(s=2).

    Needs two memory states: in state s = 0 (with the input the environment may freeze) a
    memoryless controller always picks the same spoke.
    """
    s, sp = ast.IntVar("s"), ast.IntVar("s", True)
    eq = lambda t, v: ast.Compare("=", t, ast.IntConst(v))
    return Game((Variable("x", "env"),), (int_variable("s", "sys", 0, 2),), sys_init=(eq(s, 0),),
                sys_safety=(ast.implies(eq(s, 0), ast.neg(eq(sp, 0))),
                            ast.implies(ast.neg(eq(s, 0)), eq(sp, 0))),
                sys_liveness=(eq(s, 1), eq(s, 2)))


def stay_and_rise() -> Game:
    """1-bit input and output; rho_s = y -> !y'; goals []<>(!y & !y') and []<>(!y & y').

    Needs two memory states: the environment may keep x = 0, and in state (0, 0) after x' = 0 a
    memoryless controller always stays low or always rises.
    """
    return Game((Variable("x", "env"),), (Variable("y", "sys"),),
                sys_safety=(ast.implies(y, ast.neg(yp)),),
                sys_liveness=(ast.conj(ast.neg(y), ast.neg(yp)), ast.conj(ast.neg(y), yp)))


def detour() -> Game:
    """Position p: hub H=0, spokes A=1, B=2, a detour D=3; bit z may change only on entering D.

    H -> A or B; A, B -> H or D; D -> H.  Goals []<>(p=A), []<>(p=B); the input is always 0.
    The fixpoint strategy alternates with a goal counter in 4 nodes (H, A, H, B).  A memoryless
    controller must keep its memory in z, which only the detour can flip: H A D H' B D' (6 nodes).
    """
    p, pp = ast.IntVar("p"), ast.IntVar("p", True)
    z, zp = ast.Var("z"), ast.Var("z", True)
    at = lambda t, v: ast.Compare("=", t, ast.IntConst(v))

    def to(src, *dsts):
        return ast.implies(at(p, src), ast.disj(*(at(pp, d) for d in dsts)))

    return Game((Variable("x", "env"),), (int_variable("p", "sys", 0, 3), Variable("z", "sys")),
                env_init=(ast.neg(x),), env_safety=(ast.neg(xp),),
                sys_init=(at(p, 0), ast.neg(z)),
                sys_safety=(to(0, 1, 2), to(1, 0, 3), to(2, 0, 3), to(3, 0),
                            ast.implies(ast.Xor(z, zp), at(pp, 3))),
                sys_liveness=(at(p, 1), at(p, 2)))


def _verified(bitgame, result) -> None:
    controller = result.strategy if result.realizable else result.counterstrategy
    assert controller is not None
    report = verify(bitgame, controller)
    assert report.ok, "\n".join(report.problems)


def _memory_used(strategy: Strategy) -> int:
    return len({n.goal for n in strategy.nodes.values()})


def _check_controller(bitgame, result, reference) -> None:
    """Verified; k as reported; never larger than the fixpoint strategy ``reference``."""
    _verified(bitgame, result)
    strategy, stats = result.strategy, result.stats
    k = stats["memory_states"]
    assert strategy.meta["memory_states"] == k
    assert _memory_used(strategy) == k
    assert stats["strategy_states"] == len(strategy)
    assert k <= _memory_used(reference.strategy)


# ---------------------------------------------------------------------------- known games


@pytest.mark.parametrize("solver", MEMORY_ENCODINGS)
@pytest.mark.parametrize("make", list(hand_solved.EXPECTED), ids=lambda f: f.__name__)
def test_hand_solved(make, solver):
    bitgame = bit_blast(make())
    result = bounded_synthesize(bitgame, solver=solver)
    assert result.realizable is hand_solved.EXPECTED[make]
    assert result.solver == f"bounded-{solver}"
    if not result.realizable:
        _verified(bitgame, result)
        assert result.stats["k_tried"] == []
        return
    reference = synthesize(bitgame, "explicit")
    _check_controller(bitgame, result, reference)
    if result.stats["strategy_states_minimal"]:
        assert len(result.strategy) <= len(reference.strategy)


@pytest.mark.parametrize("make", [hub, stay_and_rise])
@pytest.mark.parametrize("solver", MEMORY_ENCODINGS)
def test_memory_needed(make, solver):
    bitgame = bit_blast(make())
    result = bounded_synthesize(bitgame, solver=solver)
    _verified(bitgame, result)
    assert result.stats["memory_states"] == 2
    assert [e["satisfiable"] for e in result.stats["k_tried"]] == [False, True]


def test_memory_is_saved_where_the_state_remembers():
    """Two goals y and !y: the fixpoint strategy counts goals, the state already holds y."""
    bitgame = bit_blast(hand_solved.two_goals_need_memory())
    result = bounded_synthesize(bitgame)
    _verified(bitgame, result)
    assert result.stats["memory_states"] == 1
    assert result.stats["fixpoint_memory_states"] == 2


@pytest.mark.parametrize("solver", ["pysat", "explicit"])
def test_fewer_memory_states_can_mean_more_nodes(solver):
    """The smallest controller by memory is not always the smallest by strategy nodes: the
    fixpoint strategy has 2 memory states and 4 nodes, every 1-state controller at least 6."""
    bitgame = bit_blast(detour())
    reference = synthesize(bitgame, "explicit").strategy
    assert (_memory_used(reference), len(reference)) == (2, 4)
    result = bounded_synthesize(bitgame, solver=solver)
    _verified(bitgame, result)
    assert result.stats["memory_states"] == 1
    assert result.stats["strategy_states"] == 6 and result.stats["strategy_states_minimal"]


@pytest.mark.parametrize("lazy", [True, False])
def test_eager_and_lazy_rankings_agree(lazy):
    for make in (hub, stay_and_rise, hand_solved.two_assumptions_one_useful,
                 hand_solved.transition_assumption, hand_solved.chase_environment_integer):
        bitgame = bit_blast(make())
        result = bounded_synthesize(bitgame, lazy=lazy)
        _verified(bitgame, result)
        eager = bounded_synthesize(bitgame, lazy=not lazy)
        assert eager.stats["memory_states"] == result.stats["memory_states"]
        assert eager.stats["strategy_states"] == result.stats["strategy_states"]


def test_robotics_semantics():
    bitgame = bit_blast(hub().with_semantics(InitSemantics.ROBOTICS))
    for solver in MEMORY_ENCODINGS:
        result = bounded_synthesize(bitgame, solver=solver)
        _verified(bitgame, result)
        assert result.stats["memory_states"] == 2


def test_example2_interleaved():
    bitgame = load_bitgame(EXAMPLES / "example2.yaml", LoadOptions(motion="interleaved"))
    result = bounded_synthesize(bitgame, solver="pysat")
    reference = synthesize(bitgame, "explicit")
    _check_controller(bitgame, result, reference)
    assert result.stats["memory_states"] == 1
    assert result.stats["strategy_states_minimal"]
    assert len(result.strategy) <= len(reference.strategy)


def test_example2_interleaved_z3():
    bitgame = load_bitgame(EXAMPLES / "example2.yaml", LoadOptions(motion="interleaved"))
    result = bounded_synthesize(bitgame, solver="z3")
    _verified(bitgame, result)
    assert result.stats["memory_states"] == 1


@pytest.mark.parametrize("make", [hub, stay_and_rise, hand_solved.chase_environment_integer])
def test_z3_pruned_by_the_winning_region(make):
    bitgame = bit_blast(make())
    result = bounded_synthesize(bitgame, solver="z3", prune=True)
    _verified(bitgame, result)
    assert result.stats["pruned_by_winning_region"] is True
    assert result.stats["memory_states"] == bounded_synthesize(bitgame).stats["memory_states"]


@pytest.mark.slow
@pytest.mark.parametrize("motion", ["interleaved", "one-at-a-time"])
def test_example1_z3(motion):
    """Example 1 needs no memory beyond its state: one memory state (the fixpoint uses four)."""
    bitgame = load_bitgame(EXAMPLES / "example1.yaml", LoadOptions(motion=motion))
    result = bounded_synthesize(bitgame, solver="z3", timeout=600)
    _verified(bitgame, result)
    assert result.stats["memory_states"] == 1
    assert result.stats["fixpoint_memory_states"] == 4


def test_example2_one_at_a_time_is_unrealizable():
    bitgame = load_bitgame(EXAMPLES / "example2.yaml", LoadOptions(motion="one-at-a-time"))
    result = bounded_synthesize(bitgame)
    assert not result.realizable
    _verified(bitgame, result)


# ---------------------------------------------------------------------------- minimality


def _graph(bitgame):
    backend = get_backend("explicit")(bitgame)
    return winning_graph(backend, winning_region(backend).z)


def _moves(game: Game, names, state):
    """Every x' allowed by rho_e in ``state``, by evaluation (shares nothing with the solvers)."""
    n_in = len(game.inputs)
    now = {(n, False): bool(v) for n, v in zip(names, state)}
    for xs in itertools.product((0, 1), repeat=n_in):
        env = dict(now)
        env.update({(n, True): bool(v) for n, v in zip(names[:n_in], xs)})
        if ast.evaluate(game.rho_e, env):
            yield xs


def memoryless_controllers(bitgame):
    """Every memoryless controller of a tiny game, as an explicit strategy.

    A memoryless controller is a table ``(state, x') -> y'`` and a choice of initial states; its
    strategy is the part of the table reachable from those states.
    """
    game = bitgame.game
    names = bitgame.state_bits
    n_in, n_out = len(bitgame.input_bits), len(bitgame.output_bits)
    states = list(itertools.product((0, 1), repeat=n_in + n_out))
    keys = [(s, xs) for s in states for xs in _moves(game, names, s)]
    outputs = list(itertools.product((0, 1), repeat=n_out))
    holds = lambda f, s: ast.evaluate(f, {(n, False): bool(v) for n, v in zip(names, s)})
    init_inputs = [s[:n_in] for s in states if s[n_in:] == (0,) * n_out and holds(game.theta_e, s)]
    if game.init_semantics is InitSemantics.ROBOTICS:
        starts = [[tuple(s for s in states if holds(game.theta_e, s) and holds(game.theta_s, s))]]
    else:
        options = [[xs + ys for ys in outputs if holds(game.theta_s, xs + ys)]
                   for xs in init_inputs]
        starts = itertools.product(*options)
    starts = list(starts)
    for table in itertools.product(outputs, repeat=len(keys)):
        delta = dict(zip(keys, table))
        for initial in starts:
            ids: dict = {}
            order = list(dict.fromkeys(initial))
            for s in order:
                ids.setdefault(s, len(ids))
            k = 0
            succ = {}
            while k < len(order):
                s = order[k]
                k += 1
                out = []
                for xs in _moves(game, names, s):
                    t = xs + delta[(s, xs)]
                    if t not in ids:
                        ids[t] = len(ids)
                        order.append(t)
                    out.append(ids[t])
                succ[ids[s]] = tuple(dict.fromkeys(out))
            nodes = {ids[s]: StrategyNode(ids[s], s, 0, succ[ids[s]]) for s in order}
            yield Strategy("strategy", names, n_in, nodes,
                           tuple(dict.fromkeys(ids[s] for s in initial)))


def _no_memoryless_controller(bitgame) -> bool:
    return not any(verify(bitgame, s).ok for s in memoryless_controllers(bitgame))


@pytest.mark.parametrize("make", [hub, stay_and_rise])
def test_one_memory_state_is_not_enough(make):
    bitgame = bit_blast(make())
    graph = _graph(bitgame)
    assert SatSearch(graph, 1, lazy=False).find([], None) is None
    assert SatSearch(graph, 1, lazy=True).find([], None) is None
    assert ExhaustiveSearch(graph, 1).run()[0] is None
    assert SatSearch(graph, 2).find([], None) is not None
    assert ExhaustiveSearch(graph, 2).run()[0] is not None


def test_few_rank_values_are_flagged_incomplete():
    """With one rank value nothing can make progress: unsatisfiable, but not a proof."""
    graph = _graph(bit_blast(hub()))
    few = SatSearch(graph, 2, rank_values=1)
    assert not few.enc.complete
    assert few.find([], None) is None
    for values in (None, 64):
        search = SatSearch(graph, 2, rank_values=values)
        assert search.enc.complete
        assert search.find([], None) is not None


def test_brute_force_agrees_on_a_one_bit_game():
    bitgame = bit_blast(stay_and_rise())
    assert _no_memoryless_controller(bitgame)
    assert bounded_synthesize(bitgame).stats["memory_states"] == 2


def test_brute_force_finds_memoryless_controllers():
    """The brute force itself is not vacuous: it accepts a memoryless controller when one exists."""
    bitgame = bit_blast(hand_solved.two_goals_need_memory())
    assert not _no_memoryless_controller(bitgame)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(gamegen.games(max_bools=1, integers=False))
def test_random_one_bit_games_minimal(game):
    """On 1-bit games the SAT answer for k agrees with the exhaustive search, and k = 2 is
    confirmed by brute force over every memoryless controller."""
    bitgame = bit_blast(game)
    result = bounded_synthesize(bitgame, solver="pysat")
    assume(result.realizable)
    _verified(bitgame, result)
    k = result.stats["memory_states"]
    exhaustive = bounded_synthesize(bitgame, solver="explicit")
    assert exhaustive.stats["memory_states"] == k
    if result.stats["strategy_states_minimal"] and exhaustive.stats["strategy_states_minimal"]:
        assert exhaustive.stats["strategy_states"] == result.stats["strategy_states"]
    if k >= 2:
        assert _no_memoryless_controller(bitgame)


# ---------------------------------------------------------------------------- random games


def _property(game, solver):
    bitgame = bit_blast(game)
    reference = synthesize(bitgame, "explicit")
    result = bounded_synthesize(bitgame, solver=solver)
    assert result.realizable == reference.realizable
    if not result.realizable:
        assert result.strategy is None
        _verified(bitgame, result)
        return
    _check_controller(bitgame, result, reference)
    if result.stats["strategy_states_minimal"] and (
            result.stats["memory_states"] == _memory_used(reference.strategy)):
        # the fixpoint strategy is one of the controllers minimised over
        assert len(result.strategy) <= len(reference.strategy)


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(gamegen.games(max_bools=1))
def test_random_games_pysat(game):
    _property(game, "pysat")


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(gamegen.games(max_bools=1, integers=False))
def test_random_games_z3(game):
    _property(game, "z3")


@pytest.mark.slow
@settings(max_examples=1000, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(gamegen.games(max_bools=2))
def test_random_games_pysat_many(game):
    _property(game, "pysat")


@pytest.mark.slow
@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(gamegen.games(max_bools=1))
def test_random_games_z3_many(game):
    _property(game, "z3")


# ---------------------------------------------------------------------------- the interface


def test_bound_exhausted():
    bitgame = bit_blast(hub())
    result = bounded_synthesize(bitgame, max_states=1)
    assert result.realizable and result.strategy is None
    assert result.stats["bounded_exhausted"] is True
    assert result.stats["memory_lower_bound"] == 2


def test_timeout_reports_what_was_refuted():
    bitgame = load_bitgame(EXAMPLES / "example2.yaml", LoadOptions(motion="interleaved"))
    result = bounded_synthesize(bitgame, solver="explicit", timeout=0.5)
    assert result.realizable
    if result.strategy is None:
        assert result.stats["timed_out"] is True
        assert result.stats["memory_lower_bound"] == 1
    else:
        _verified(bitgame, result)


def test_vacuous_game_needs_no_memory():
    bitgame = bit_blast(hand_solved.environment_init_unsatisfiable())
    result = bounded_synthesize(bitgame)
    assert result.realizable and len(result.strategy) == 0
    assert result.stats["memory_states"] == 0
    _verified(bitgame, result)


@pytest.mark.parametrize("kwargs", [{"solver": "bdd"}, {"max_states": 0}, {"max_states": 1.5},
                                    {"timeout": -1}, {"timeout": float("nan")},
                                    {"sat_solver": "nonesuch"},
                                    {"solver": "z3", "prune": True, "fixpoint_solver": "pysat"}])
def test_bad_arguments(kwargs):
    with pytest.raises(SolverError):
        bounded_synthesize(bit_blast(hub()), **kwargs)


def test_auto_takes_the_sat_encoding_and_falls_back_to_z3():
    """``auto`` solves small games with the SAT encoding and, when the winning part of the game
    is too large to list, with the z3 encoding, saying which and why."""
    small = bit_blast(hand_solved.copy_with_assumption())
    result = bounded_synthesize(small)
    assert result.solver == "bounded-pysat" and "auto" in result.stats
    _verified(small, result)


def test_auto_falls_back_to_z3_on_a_game_too_large_to_list(monkeypatch):
    from mrsynth.errors import GameTooLargeError

    def refuse(*args, **kwargs):
        raise GameTooLargeError("too many transitions to list")

    monkeypatch.setattr("mrsynth.bounded.synthesis.winning_graph", refuse)
    bitgame = bit_blast(hand_solved.copy_with_assumption())
    result = bounded_synthesize(bitgame)
    assert result.solver == "bounded-z3"
    assert "too many transitions" in result.stats["auto"]["reason"]
    _verified(bitgame, result)
