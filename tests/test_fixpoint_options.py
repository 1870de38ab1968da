"""The fixpoint's options change the work, never the answer: random games against the default
explicit reference."""

from __future__ import annotations

import gamegen
import pytest
from hypothesis import HealthCheck, given, settings

from mrsynth.game.bits import bit_blast
from mrsynth.solvers.extract import REPLY_RULES, extract_strategy
from mrsynth.solvers.fixpoint import winning_region
from mrsynth.solvers.registry import get_backend
from mrsynth.solvers.symbolic_extract import extract_symbolic_strategy
from mrsynth.solvers.synthesis import initial_states_win
from mrsynth.verifier import verify
from mrsynth.verifier.symbolic import verify_symbolic

OPTIONS = ({"recycle": False}, {"keep_ranks": False}, {"recycle": False, "keep_ranks": False},
           {"y_update": "each-goal"}, {"y_update": "each-goal", "recycle": False},
           {"y_update": "rounds", "keep_ranks": False},
           {"y_update": "each-goal", "env_order": "reversed"},
           {"keep_ranks": False, "env_order": "reversed"}, {"env_order": "reversed"})


def _options(game, options: dict) -> dict:
    """``options`` with ``env_order="reversed"`` made the reversed list of the env goals."""
    out = dict(options)
    if out.get("env_order") == "reversed":
        out["env_order"] = list(range(len(game.env_goals)))[::-1]
    return out


def _answer(backend, **options) -> tuple[bool, object]:
    fp = winning_region(backend, **options)
    return initial_states_win(backend, fp.z), fp


@pytest.mark.parametrize("solver", ["explicit", "bdd"])
@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(game=gamegen.games())
def test_options_keep_the_answer_and_the_region(solver, game):
    bitgame = bit_blast(game)
    reference, ref_fp = _answer(get_backend("explicit")(bitgame), y_update="rounds")
    backend = get_backend(solver)(bitgame)
    for options in OPTIONS:
        answer, fp = _answer(backend, **_options(bitgame.game, options))
        assert answer == reference, options
        if solver == "explicit":
            assert backend.equal(fp.z, ref_fp.z), options
        if options.get("keep_ranks") is False:
            assert fp.goals == []
        else:
            assert len(fp.goals) == len(game.sys_goals)
    early, fp = _answer(backend, lost=lambda z: not initial_states_win(backend, z))
    assert early == reference and (fp.complete or not reference)


@pytest.mark.parametrize("solver", ["explicit", "bdd"])
@pytest.mark.parametrize("y_update", ["each-goal", "rounds"])
@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(game=gamegen.games())
def test_strategies_of_either_y_update_pass_the_verifier(solver, y_update, game):
    """The ranks of either Y iteration give strategies (explicit and symbolic) the independent
    verifiers accept, and the answer of the textbook iteration on the explicit reference."""
    bitgame = bit_blast(game)
    reference, _ = _answer(get_backend("explicit")(bitgame), y_update="rounds")
    backend = get_backend(solver)(bitgame)
    fp = winning_region(backend, y_update=y_update)
    assert initial_states_win(backend, fp.z) == reference
    if not reference:
        return
    for reply in REPLY_RULES:
        strategy = extract_strategy(backend, fp, reply=reply)
        report = verify(bitgame, strategy)
        assert report.ok, (reply, report.problems)
    if solver == "bdd":
        symbolic = extract_symbolic_strategy(backend, fp)
        report = verify_symbolic(bitgame, symbolic)
        assert report.ok, report.problems


def test_heuristics_experiment_smallest(tmp_path):
    import importlib.util
    import sys
    from pathlib import Path

    folder = Path(__file__).resolve().parents[1] / "experiments"
    if str(folder) not in sys.path:
        sys.path.insert(0, str(folder))
    spec = importlib.util.spec_from_file_location("experiment_heuristics", folder / "heuristics.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    assert module.main(["--match", "example2", "--configs", "default", "no-ranks",
                        "no-recycling", "--timeout", "60", "--out", str(tmp_path)]) == 0
    table = (tmp_path / "heuristics.md").read_text()
    row = next(line for line in table.splitlines() if line.startswith("| example2 |"))
    cells = [c.strip() for c in row.strip("|").split("|")]
    assert cells[1] == "realizable" and all(float(c) > 0 for c in cells[2:])
