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
VARIANTS = [{"answer_cubes": False}, {"reply_form": "relative"}, {"reply_form": "booleans"},
            {"answer_form": "relative"}, {"answer_form": "constant"}, {"answer_frames": True},
            {"dont_care": "care"}, {"expand_moves": True},
            {"reply_form": "relative", "answer_frames": True, "dont_care": "care",
             "expand_moves": True}]
IDS = ["-".join(f"{k}={v}" for k, v in o.items()) for o in VARIANTS]


@pytest.mark.parametrize("options", VARIANTS, ids=IDS)
@pytest.mark.parametrize("make", list(hand_solved.EXPECTED), ids=lambda f: f.__name__)
def test_pysat_methods_hand_solved(make, options):
    bitgame = bit_blast(make())
    result = synthesize(bitgame, "pysat", options=options)
    assert result.realizable is hand_solved.EXPECTED[make]
    _check(bitgame, result)


@pytest.mark.parametrize("options", [VARIANTS[0], VARIANTS[-1]], ids=[IDS[0], IDS[-1]])
@pytest.mark.parametrize("make", [hand_solved.copy_without_assumption,
                                  hand_solved.two_goals_need_memory,
                                  hand_solved.chase_environment_integer],
                         ids=lambda f: f.__name__)
def test_z3_methods_hand_solved(make, options):
    bitgame = bit_blast(make())
    result = synthesize(bitgame, "z3", options=options)
    assert result.realizable is hand_solved.EXPECTED[make]
    _check(bitgame, result)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(gamegen.games())
def test_pysat_methods_agree_on_random_games(game):
    bitgame = bit_blast(game)
    reference = synthesize(bitgame, "explicit")
    for options in (VARIANTS[-1], {"expand_moves": True}, {"answer_form": "relative"}):
        result = synthesize(bitgame, "pysat", options=options)
        assert result.realizable == reference.realizable, options
        _check(bitgame, result)


@pytest.mark.parametrize("options", [{"reply_form": "values"}, {"answer_form": "x"},
                                     {"dont_care": "reachable"}])
def test_unknown_option_values_are_refused(options):
    with pytest.raises(SolverError):
        synthesize(bit_blast(hand_solved.free_goal()), "pysat", options=options)
