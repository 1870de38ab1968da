"""The answers the data files under tests/data/slugs state are what the solvers find.

Each file says ``# expected: REALIZABLE`` or ``# expected: UNREALIZABLE`` at the top (and
``# expected-robotics: ...`` where slugs' ``--sysInitRoboticsSemantics`` changes the answer).
Every solver of the registry is asked, and the controller it returns survives a trip through
slugs' JSON form and is then checked by the independent verifier.
"""

from __future__ import annotations

import re
from dataclasses import replace
from pathlib import Path

import pytest

from mrsynth.interop import (read_slugsin, read_structuredslugs, write_slugsin, write_structuredslugs)
from mrsynth.spec.formats import read_game_file
from mrsynth.controller.strategy_json import read_strategy_json, write_strategy_json
from mrsynth.solvers import available, synthesize
from mrsynth.game.bits import bit_blast
from mrsynth.game.game import Domain, InitSemantics, Variable
from mrsynth.verifier import verify

DATA = Path(__file__).parent / "data" / "slugs"
SPEC_FILES = sorted(p for p in DATA.iterdir() if p.suffix in (".structuredslugs", ".slugsin"))
SOLVERS = available()


def expected(path: Path, key: str = "expected") -> bool | None:
    match = re.search(rf"^# {key}: (REALIZABLE|UNREALIZABLE)$", path.read_text(), re.M)
    return None if match is None else match[1] == "REALIZABLE"


def solve(game, solver="explicit", **kwargs):
    return synthesize(bit_blast(game), solver, **kwargs)


@pytest.mark.parametrize("solver", SOLVERS)
@pytest.mark.parametrize("path", SPEC_FILES, ids=lambda p: p.name)
def test_expected_answer(path, solver):
    game = read_game_file(path)
    assert solve(game, solver, strategy=False, counterstrategy=False).realizable is expected(path)
    robotics = expected(path, "expected-robotics")
    if robotics is not None:
        result = solve(game.with_semantics(InitSemantics.ROBOTICS), solver, strategy=False,
                       counterstrategy=False)
        assert result.realizable is robotics


@pytest.mark.parametrize("path", SPEC_FILES, ids=lambda p: p.name)
def test_written_files_keep_the_answer(path):
    game = read_game_file(path)
    bitgame = bit_blast(game)
    again = read_slugsin(write_slugsin(bitgame))
    assert synthesize(bit_blast(again), "explicit").realizable is expected(path)
    if path.suffix == ".structuredslugs":
        again = read_structuredslugs(write_structuredslugs(game))
        assert synthesize(bit_blast(again), "explicit").realizable is expected(path)


@pytest.mark.parametrize("path", SPEC_FILES, ids=lambda p: p.name)
def test_controllers_survive_slugs_json(path):
    bitgame = bit_blast(read_game_file(path))
    result = synthesize(bitgame, "explicit")
    controller = result.strategy if result.realizable else result.counterstrategy
    assert controller is not None
    back = read_strategy_json(write_strategy_json(controller), bitgame)
    assert (back.kind, back.variables, back.n_inputs, back.nodes, back.initial) == (
        controller.kind, controller.variables, controller.n_inputs, controller.nodes,
        controller.initial)
    report = verify(bitgame, back)
    assert report.ok, report.problems


def test_integers_needs_its_environment_liveness():
    # the reasoning in integers.structuredslugs: without d = 2 infinitely often, the environment
    # steps c to 1 once and then stays at d = 0, and c never returns to 0
    game = read_structuredslugs(DATA / "integers.structuredslugs")
    assert not solve(replace(game, env_liveness=())).realizable


def test_add_exact_is_realizable_with_room_for_the_carry():
    # the reasoning in add_exact.structuredslugs: the sum only needs y to reach 4
    game = read_structuredslugs(DATA / "add_exact.structuredslugs")
    wider = replace(game, outputs=(Variable("y", "sys", Domain(0, 4)),))
    assert solve(wider).realizable


def test_unrealizable_liveness_is_realizable_with_a_fairness_assumption():
    game = read_structuredslugs(DATA / "unrealizable_liveness.structuredslugs")
    fair = read_structuredslugs(write_structuredslugs(game).replace(
        "[ENV_LIVENESS]\n", "[ENV_LIVENESS]\nr\n"))
    assert solve(fair).realizable
