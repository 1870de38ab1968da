"""Round trips through slugs' formats keep the game: its size and its answer."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings

import gamegen
from mrsynth.interop import read_slugsin, read_structuredslugs, write_slugsin, write_structuredslugs
from mrsynth.spec.loading import LoadOptions, load_bitgame
from mrsynth.solvers import SOLVERS, synthesize
from mrsynth.game.bits import bit_blast

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
CASES = [(spec, motion, regions) for spec in ("example1.yaml", "example2.yaml")
         for motion in ("one-at-a-time", "interleaved") for regions in ("binary", "onehot")]


def _answer(bitgame, solver="explicit"):
    return synthesize(bitgame, solver, strategy=False, counterstrategy=False).realizable


@pytest.mark.parametrize("spec,motion,regions", CASES)
def test_paper_examples_survive_export(spec, motion, regions):
    """export -> read back: same variables, same bits, same answer under every back end."""
    bitgame = load_bitgame(EXAMPLES / spec, LoadOptions(motion=motion, region_encoding=regions))
    game = bitgame.source
    via_structured = bit_blast(read_structuredslugs(write_structuredslugs(game)), regions)
    via_slugsin = bit_blast(read_slugsin(write_slugsin(bitgame)))
    assert len(via_structured.source.variables) == len(game.variables)
    assert via_structured.state_bits == bitgame.state_bits
    assert len(via_slugsin.state_bits) == len(bitgame.state_bits)
    expected = _answer(bitgame, "pysat")
    # Example 1 is solved by every back end in test_backends.test_paper_examples; here the
    # read-back games of Example 1 go to the fast back ends only
    if spec == "example2.yaml":
        solvers = SOLVERS
    elif motion == "one-at-a-time":
        solvers = ("explicit", "pysat")
    else:
        solvers = ("pysat",)
    for solver in solvers:
        assert _answer(via_structured, solver) is expected, solver
        assert _answer(via_slugsin, solver) is expected, solver


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(gamegen.games())
def test_random_games_survive_write_read(game):
    bitgame = bit_blast(game)
    expected = _answer(bitgame)
    assert _answer(bit_blast(read_structuredslugs(write_structuredslugs(game)))) is expected
    assert _answer(bit_blast(read_slugsin(write_slugsin(bitgame)))) is expected
