"""The omega peer: its translation of transition-based goals keeps every game's winner.

Skipped when omega (``pip install 'mrsynth[peers]'``) is not installed.
"""

from __future__ import annotations

import os

import pytest
from hypothesis import HealthCheck, given, settings

pytest.importorskip("omega.games.gr1")

import gamegen  # noqa: E402
import hand_solved  # noqa: E402
from mrsynth.comparison import omega_peer  # noqa: E402
from mrsynth.comparison.specs import Spec  # noqa: E402
from mrsynth.solvers import synthesize  # noqa: E402
from mrsynth.logic import ast  # noqa: E402
from mrsynth.game.bits import bit_blast  # noqa: E402
from mrsynth.game.game import Game, Variable  # noqa: E402

EXAMPLES = os.path.join(os.path.dirname(__file__), "..", "examples")


@pytest.mark.parametrize("memory", omega_peer.MEMORY_MODES)
@pytest.mark.parametrize("encoding", ["binary", "onehot"])
@pytest.mark.parametrize("make", list(hand_solved.EXPECTED), ids=lambda f: f.__name__)
def test_hand_solved(make, encoding, memory):
    result = omega_peer.solve(bit_blast(make(), encoding), memory=memory)
    assert result.realizable is hand_solved.EXPECTED[make]
    assert result.solver == "omega" and result.seconds > 0


def _agree(game, memory):
    bitgame = bit_blast(game)
    assert omega_peer.solve(bitgame, memory=memory).realizable == \
        synthesize(bitgame, "explicit", strategy=False, counterstrategy=False).realizable


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(gamegen.games())
def test_random_games_agree_with_mrsynth(game):
    _agree(game, "auto")


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(gamegen.games())
def test_random_games_agree_with_system_memory_bits(game):
    _agree(game, "system")


def test_memory_bits_by_owner():
    """A transition goal reading y' needs a system bit even when it is the environment's."""
    x, y = Variable("x", "env"), Variable("y", "sys")
    xp, yp = ast.Var("x", True), ast.Var("y", True)
    game = Game((x,), (y,), env_liveness=(xp, ast.Iff(xp, yp), ast.Var("x")),
                sys_liveness=(ast.Xor(ast.Var("y"), yp),))
    og = omega_peer.to_omega(bit_blast(game))
    assert og.env_memory == ["me0"] and og.sys_memory == ["mx1", "ms0"]
    og = omega_peer.to_omega(bit_blast(game), memory="system")
    assert og.env_memory == [] and len(og.sys_memory) == 3


def test_env_goal_on_next_outputs_cannot_be_faked():
    """An assumption []<>(y' & x') is recorded by a system bit (it reads y').

    The system must keep y' = x' and reach []<>!y; the environment keeps x true forever, which
    meets its assumption and leaves y true: unrealizable.  Were the recording bit the system's
    to choose, the system would keep it false, break the assumption and win vacuously; forced
    to the transition's value, it cannot.
    """
    x, y = Variable("x", "env"), Variable("y", "sys")
    xp, yp = ast.Var("x", True), ast.Var("y", True)
    game = Game((x,), (y,), sys_safety=(ast.Iff(yp, xp),), env_liveness=(ast.conj(yp, xp),),
                sys_liveness=(ast.neg(ast.Var("y")),))
    bitgame = bit_blast(game)
    reference = synthesize(bitgame, "explicit").realizable
    assert reference is False
    assert omega_peer.solve(bitgame).realizable is reference


@pytest.mark.parametrize("motion,expected", [("one-at-a-time", False), ("interleaved", True)])
@pytest.mark.parametrize("regions", ["binary", "onehot"])
def test_example2(motion, expected, regions):
    bitgame = Spec.from_path(os.path.join(EXAMPLES, "example2.yaml")).bitgame(motion, regions)
    assert omega_peer.solve(bitgame).realizable is expected


def test_initial_semantics_differ_as_in_mrsynth():
    """The same game is realizable forall-exists and not under the robotics semantics."""
    assert omega_peer.solve(bit_blast(hand_solved.frozen_output_forall_exists())).realizable
    assert not omega_peer.solve(bit_blast(hand_solved.frozen_output_robotics())).realizable
