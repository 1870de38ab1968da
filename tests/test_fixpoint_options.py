"""The fixpoint's options change the work, never the answer: random games against the default
explicit reference."""

from __future__ import annotations

import gamegen
import pytest
from hypothesis import HealthCheck, given, settings

from mrsynth.game.bits import bit_blast
from mrsynth.solvers.fixpoint import winning_region
from mrsynth.solvers.registry import get_backend
from mrsynth.solvers.synthesis import initial_states_win

OPTIONS = ({"recycle": False}, {"keep_ranks": False}, {"recycle": False, "keep_ranks": False})


def _answer(backend, **options) -> tuple[bool, object]:
    fp = winning_region(backend, **options)
    return initial_states_win(backend, fp.z), fp


@pytest.mark.parametrize("solver", ["explicit", "bdd"])
@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(game=gamegen.games())
def test_options_keep_the_answer_and_the_region(solver, game):
    bitgame = bit_blast(game)
    reference, ref_fp = _answer(get_backend("explicit")(bitgame))
    backend = get_backend(solver)(bitgame)
    for options in OPTIONS:
        answer, fp = _answer(backend, **options)
        assert answer == reference, options
        if solver == "explicit":
            assert backend.equal(fp.z, ref_fp.z), options
        if options.get("keep_ranks") is False:
            assert fp.goals == []
        else:
            assert len(fp.goals) == len(game.sys_goals)
    early, fp = _answer(backend, lost=lambda z: not initial_states_win(backend, z))
    assert early == reference and (fp.complete or not reference)
