"""The options of the CEGAR back ends (pysat, z3): every method, on or off, gives the known answer
and a verified strategy or counterstrategy (the defaults are covered by test_backends.py)."""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, given, settings

import gamegen
import hand_solved
from test_backends import _check
from mrsynth.errors import SolverError
from mrsynth.game.bits import bit_blast, int_variable
from mrsynth.game.game import Game
from mrsynth.logic import ast
from mrsynth.solvers import synthesize
from mrsynth.solvers.registry import get_backend
from mrsynth.solvers.synthesis import solve_fixpoint

#: one method at a time, and all of them at once
VARIANTS = [{"answer_cubes": False}, {"reply_form": "relative"}, {"reply_form": "booleans"},
            {"answer_form": "relative"}, {"answer_form": "constant"}, {"answer_frames": True},
            {"dont_care": "care"}, {"expand_moves": True}, {"cube_terms": "variables"},
            {"cube_terms": "relations"}, {"cube_terms": "variables", "refine_bits": True},
            {"reply_form": "relative", "answer_frames": True, "dont_care": "care",
             "expand_moves": True, "cube_terms": "relations"}]
IDS = ["-".join(f"{k}={v}" for k, v in o.items()) for o in VARIANTS]


@pytest.mark.parametrize("options", VARIANTS, ids=IDS)
@pytest.mark.parametrize("make", list(hand_solved.EXPECTED), ids=lambda f: f.__name__)
def test_pysat_methods_hand_solved(make, options):
    bitgame = bit_blast(make())
    result = synthesize(bitgame, "pysat", options=options)
    assert result.realizable is hand_solved.EXPECTED[make]
    _check(bitgame, result)


#: the z3 back end's own options, with the cube terms they change
Z3_VARIANTS = [{"cube_terms": "variables"}, {"cube_terms": "relations", "refine_bits": True},
               {"z3_ints": True}, {"z3_ints": True, "cube_terms": "variables"},
               {"z3_ints": True, "cube_terms": "relations", "refine_bits": True},
               {"z3_core_minimize": True}]
Z3_IDS = ["-".join(f"{k}={v}" for k, v in o.items()) for o in Z3_VARIANTS]


@pytest.mark.parametrize("options", [VARIANTS[0], VARIANTS[-1]] + Z3_VARIANTS,
                         ids=[IDS[0], IDS[-1]] + Z3_IDS)
@pytest.mark.parametrize("make", [hand_solved.copy_without_assumption,
                                  hand_solved.two_goals_need_memory,
                                  hand_solved.chase_environment_integer],
                         ids=lambda f: f.__name__)
def test_z3_methods_hand_solved(make, options):
    bitgame = bit_blast(make())
    result = synthesize(bitgame, "z3", options=options)
    assert result.realizable is hand_solved.EXPECTED[make]
    _check(bitgame, result)


def _agree_with_reference(game, solver, variants) -> None:
    """Every variant of ``solver`` answers ``game`` as the explicit reference, verified."""
    bitgame = bit_blast(game)
    reference = synthesize(bitgame, "explicit")
    for options in variants:
        result = synthesize(bitgame, solver, options=options)
        assert result.realizable == reference.realizable, options
        _check(bitgame, result)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(gamegen.games())
def test_pysat_methods_agree_on_random_games(game):
    _agree_with_reference(game, "pysat", (
        VARIANTS[-1], {"expand_moves": True}, {"answer_form": "relative"},
        {"cube_terms": "variables"}, {"cube_terms": "relations"},
        {"cube_terms": "relations", "refine_bits": True}))


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(gamegen.games())
def test_z3_cube_terms_agree_on_random_games(game):
    _agree_with_reference(game, "z3", Z3_VARIANTS)


@pytest.mark.parametrize("options", [{"reply_form": "values"}, {"answer_form": "x"},
                                     {"dont_care": "reachable"}, {"cube_terms": "values"}])
def test_unknown_option_values_are_refused(options):
    with pytest.raises(SolverError):
        synthesize(bit_blast(hand_solved.free_goal()), "pysat", options=options)


def test_z3_ints_needs_cegar():
    with pytest.raises(SolverError):
        synthesize(bit_blast(hand_solved.free_goal()), "z3",
                   options={"z3_ints": True, "cpre_method": "qe"})


def _frozen_pair() -> Game:
    """e (environment) and s (system) in 0..3 never change; goal []<>(s != e).  Lost exactly
    where s = e: four states, one equality."""
    e, s = ast.IntVar("e"), ast.IntVar("s")
    return Game((int_variable("e", "env", 0, 3),), (int_variable("s", "sys", 0, 3),),
                env_safety=(ast.Compare("=", ast.IntVar("e", True), e),),
                sys_safety=(ast.Compare("=", ast.IntVar("s", True), s),),
                sys_liveness=(ast.Compare("!=", s, e),))


@pytest.mark.parametrize("backend, extra", [("pysat", {}), ("z3", {}), ("z3", {"z3_ints": True})],
                         ids=["pysat", "z3", "z3-ints"])
def test_relations_learn_an_equality_as_one_cube(backend, extra):
    bitgame = bit_blast(_frozen_pair())
    reference = synthesize(bitgame, "explicit")
    losing = {}
    for terms in ("bits", "relations"):
        options = {"cube_terms": terms, **extra}
        result = synthesize(bitgame, backend, options=options)
        assert result.realizable == reference.realizable
        _check(bitgame, result)
        b = get_backend(backend)(bitgame, **options)
        solve_fixpoint(b)
        losing[terms] = b.stats()["losing_cubes"]
    assert losing["relations"] < losing["bits"], losing
