"""The options of the CEGAR back ends (pysat, z3): every method, on or off, gives the known answer
and a verified strategy or counterstrategy (the defaults are covered by test_backends.py)."""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, given, settings

import gamegen
import hand_solved
from test_backends import _check
from mrsynth.errors import SolverError
from mrsynth.game.bits import bit_blast
from mrsynth.solvers import synthesize

#: one method at a time, and all of them at once
VARIANTS = [{"answer_cubes": False}, {"answer_form": "relative"}, {"answer_form": "constant"},
            {"minimize": False}, {"minimize": False, "answer_form": "relative"}]
IDS = ["-".join(f"{k}={v}" for k, v in o.items()) for o in VARIANTS]


@pytest.mark.parametrize("options", VARIANTS, ids=IDS)
@pytest.mark.parametrize("make", list(hand_solved.EXPECTED), ids=lambda f: f.__name__)
def test_pysat_methods_hand_solved(make, options):
    bitgame = bit_blast(make())
    result = synthesize(bitgame, "pysat", options=options)
    assert result.realizable is hand_solved.EXPECTED[make]
    _check(bitgame, result)


#: the z3 back end's own options (``cpre_method`` is covered by test_backends.py)
Z3_VARIANTS = [{"z3_solver": "sat"}, {"z3_solver": "sat", "minimize": False}]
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
    _agree_with_reference(game, "pysat", VARIANTS[1:])


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(gamegen.games())
def test_z3_methods_agree_on_random_games(game):
    _agree_with_reference(game, "z3", Z3_VARIANTS + [VARIANTS[-1]])


@pytest.mark.parametrize("solver, options", [("pysat", {"answer_form": "x"}),
                                             ("pysat", {"sat_solver": "no-such-solver"}),
                                             ("z3", {"answer_form": "values"}),
                                             ("z3", {"z3_solver": "x"}),
                                             ("z3", {"cpre_method": "x"})])
def test_unknown_option_values_are_refused(solver, options):
    with pytest.raises(SolverError):
        synthesize(bit_blast(hand_solved.free_goal()), solver, options=options)
