"""``--solver auto``: which back end it picks, why, and that the pick solves the game."""

from __future__ import annotations

from pathlib import Path

import pytest

from mrsynth.comparison.specs import Spec
from mrsynth.spec.loading import LoadOptions
from mrsynth.solvers import auto, synthesize
from mrsynth.verifier import verify
from mrsynth.verifier.symbolic import verify_symbolic

ROOT = Path(__file__).resolve().parents[1]


def _game(spec: str, motion: str = "interleaved"):
    return Spec.parse(spec).bitgame(motion, "binary", LoadOptions())


def test_small_game_is_listed_and_the_listing_is_the_back_end():
    game = _game(str(ROOT / "examples" / "example2.yaml"))
    backend, name, choice = auto.build(game, "auto")
    assert name == "explicit" and choice.solver == "explicit"
    assert "530 transitions" in choice.reason          # the count the listing found
    assert len(backend.triple_pair) == 530


def test_game_over_the_limit_goes_to_bdd(monkeypatch):
    """The limit decides: the same game goes to bdd once its transitions exceed it."""
    game = _game(str(ROOT / "examples" / "example2.yaml"))
    monkeypatch.setattr(auto, "EXPLICIT_TRANSITIONS", 100)
    backend, name, choice = auto.build(game, "auto")
    assert name == "bdd" and type(backend).__name__ == "BddBackend"
    assert "not for the explicit back end" in choice.reason and "CUDD" in choice.reason


def test_game_slow_to_list_goes_to_bdd(monkeypatch):
    """Few transitions but much work to list them (big formulas) is a game for bdd too."""
    game = _game(str(ROOT / "examples" / "example2.yaml"))
    monkeypatch.setattr(auto, "EXPLICIT_LISTING_WORK", 1000)
    backend, name, choice = auto.build(game, "auto")
    assert name == "bdd" and "more than 1,000 formula nodes" in choice.reason


def test_large_game_goes_to_bdd():
    choice = auto.choose_backend(_game(str(ROOT / "examples" / "example1.yaml")))
    assert choice.solver == "bdd" and "CUDD" in choice.reason


def test_without_cudd_small_games_are_explicit_and_large_ones_pysat(monkeypatch):
    """Neither BDD engine installed."""
    monkeypatch.setattr(auto, "_cudd_available", lambda: False)
    monkeypatch.setattr(auto, "_oxidd_available", lambda: False)
    assert auto.choose_backend(_game(str(ROOT / "examples" / "example2.yaml"))).solver == "explicit"
    monkeypatch.setattr(auto, "EXPLICIT_BITS", 4)
    assert auto.choose_backend(_game(str(ROOT / "examples" / "example2.yaml"))).solver == "pysat"


def test_named_back_end_is_not_second_guessed():
    game = _game(str(ROOT / "examples" / "example2.yaml"))
    backend, name, choice = auto.build(game, "pysat")
    assert name == "pysat" and choice is None


@pytest.mark.parametrize("motion", ["one-at-a-time", "interleaved"])
def test_auto_answers_and_records_its_choice(motion):
    game = _game(str(ROOT / "examples" / "example2.yaml"), motion)
    result = synthesize(game, "auto")
    assert result.realizable is (motion == "interleaved")
    # one at a time: 40 transitions over 7 bits, dense, but under SMALL_TRANSITIONS: listed
    assert result.stats["auto"]["solver"] == result.solver == "explicit"
    produced = result.strategy or result.counterstrategy
    assert verify(game, produced).ok


def test_a_symbolic_controller_goes_to_bdd_at_once(monkeypatch):
    """``controller="symbolic"`` under auto: bdd, not the explicit listing that fits the game
    (which could not make one: the run used to fail there)."""
    game = _game(str(ROOT / "examples" / "example2.yaml"))      # 530 transitions: explicit
    assert auto.choose_backend(game).solver == "explicit"
    backend, name, choice = auto.build(game, "auto", symbolic=True)
    assert name == "bdd" and "symbolic controller" in choice.reason
    result = synthesize(game, "auto", controller="symbolic")
    assert result.solver == "bdd" and result.symbolic is not None
    assert result.stats["controller"] == "symbolic"
    assert verify_symbolic(game, result.symbolic).ok
    monkeypatch.setattr(auto, "_cudd_available", lambda: False)  # no CUDD: the usual rule
    assert auto.build(game, "auto", symbolic=True)[1] == "explicit"


def test_a_game_over_the_small_limit_is_not_listed_further(monkeypatch):
    """No sparse extension: past the limit a game goes to bdd whatever its density."""
    game = _game(str(ROOT / "examples" / "example2.yaml"))      # 530 transitions, 13 bits
    monkeypatch.setattr(auto, "EXPLICIT_TRANSITIONS", 529)
    assert auto.choose_backend(game).solver == "bdd"
    monkeypatch.setattr(auto, "EXPLICIT_TRANSITIONS", 530)
    assert auto.choose_backend(game).solver == "explicit"


def test_a_dense_game_goes_to_bdd(monkeypatch):
    """Few transitions but many for the state's bits: bdd, the listing stopped at the fraction."""
    game = _game(str(ROOT / "examples" / "example2.yaml"))      # 530 transitions, 13 bits
    monkeypatch.setattr(auto, "DENSE_FRACTION", 1 / 16)         # 512 < 530
    assert auto.choose_backend(game).solver == "explicit"      # small: listed all the same
    monkeypatch.setattr(auto, "SMALL_TRANSITIONS", 100)
    choice = auto.choose_backend(game)
    assert choice.solver == "bdd" and "1/16 of 2^13: a dense game" in choice.reason
    monkeypatch.setattr(auto, "DENSE_FRACTION", 1 / 8)          # 1,024 >= 530
    assert auto.choose_backend(game).solver == "explicit"


@pytest.mark.parametrize("spec, solver", [("patrol:2:4x4", "bdd"), ("patrol:2:5x5", "bdd"),
                                          ("patrol:3:2x3", "explicit"), ("patrol:2:3x4", "bdd"),
                                          ("patrol:4:2x3", "explicit")])
def test_benchmark_picks(spec, solver):
    """The per-region benchmark's picks (auto_rule.md) that do not take long to decide."""
    game = Spec.parse(spec).bitgame("interleaved", "binary", LoadOptions(fairness="per-region"))
    assert auto.choose_backend(game).solver == solver


@pytest.mark.slow
def test_three_robots_on_3x3_per_region_goes_to_bdd():
    """910,536 transitions over 24 bits: bdd (21.9 s to a verified controller against the
    explicit reference's 34.8 s, auto_rule.md)."""
    game = Spec.parse("patrol:3:3x3").bitgame("interleaved", "binary",
                                              LoadOptions(fairness="per-region"))
    choice = auto.choose_backend(game)
    assert choice.solver == "bdd" and "not for the explicit back end" in choice.reason


# ---------------------------------------------------------------- the answer only: oxidd
@pytest.fixture
def both_engines(monkeypatch):
    """CUDD and OxiDD both found (the choice only: nothing is built)."""
    monkeypatch.setattr(auto, "_cudd_available", lambda: True)
    monkeypatch.setattr(auto, "_oxidd_available", lambda: True)


def test_small_game_is_explicit_for_a_strategy_and_oxidd_for_the_answer(both_engines):
    game = _game(str(ROOT / "examples" / "example2.yaml"))            # 530 transitions
    choice = auto.choose_backend(game, strategy=True)
    assert choice.solver == "explicit" and "530 transitions" in choice.reason
    answer = auto.choose_backend(game, strategy=False)
    assert answer.solver == "oxidd" and "the answer only (13 state bits)" in answer.reason


def test_large_game_answer_only_goes_to_oxidd_and_with_a_strategy_to_bdd(both_engines):
    """Example 1 interleaved (4.4M transitions, 16 bits): dense, too many to list."""
    game = _game(str(ROOT / "examples" / "example1.yaml"))
    answer = auto.choose_backend(game, strategy=False)
    assert answer.solver == "oxidd" and "the answer only" in answer.reason
    wanted = auto.choose_backend(game, strategy=True)
    assert wanted.solver == "bdd" and "when a strategy is wanted" in wanted.reason


def test_the_answer_only_lists_nothing(both_engines, monkeypatch):
    """No listing is tried for the answer only: it would cost more than OxiDD's solve."""
    def refuse(*args, **kwargs):
        raise AssertionError("listed")

    monkeypatch.setattr(auto, "ExplicitBackend", refuse)
    game = _game(str(ROOT / "examples" / "example2.yaml"))
    assert auto.choose_backend(game, strategy=False).solver == "oxidd"
    with pytest.raises(AssertionError, match="listed"):
        auto.choose_backend(game, strategy=True)


def test_without_oxidd_the_answer_only_follows_the_strategy_rule(monkeypatch):
    monkeypatch.setattr(auto, "_cudd_available", lambda: True)
    monkeypatch.setattr(auto, "_oxidd_available", lambda: False)
    game = _game(str(ROOT / "examples" / "example1.yaml"))
    for strategy in (True, False):
        choice = auto.choose_backend(game, strategy)
        assert choice.solver == "bdd" and "when a strategy is wanted" not in choice.reason
    small = _game(str(ROOT / "examples" / "example2.yaml"))
    assert auto.choose_backend(small, strategy=False).solver == "explicit"


def test_without_cudd_oxidd_takes_the_large_games_strategy_or_not(monkeypatch):
    monkeypatch.setattr(auto, "_cudd_available", lambda: False)
    monkeypatch.setattr(auto, "_oxidd_available", lambda: True)
    large = _game(str(ROOT / "examples" / "example1.yaml"))
    for strategy, why in ((True, "dd.cudd is not available"), (False, "the answer only")):
        choice = auto.choose_backend(large, strategy)
        assert choice.solver == "oxidd" and why in choice.reason
    small = _game(str(ROOT / "examples" / "example2.yaml"))
    assert auto.choose_backend(small).solver == "explicit"
    monkeypatch.setattr(auto, "EXPLICIT_TRANSITIONS", 100)           # past the limit
    assert auto.choose_backend(small).solver == "oxidd"
    monkeypatch.setattr(auto, "_oxidd_available", lambda: False)   # neither: the bits decide
    assert auto.choose_backend(large).solver == "explicit"             # 16 bits <= 20
    monkeypatch.setattr(auto, "EXPLICIT_BITS", 4)
    assert auto.choose_backend(large).solver == "pysat"


def test_the_oxidd_finder_does_not_import_it():
    """Found on disk as dd.cudd is: importing oxidd would cost start-up on every small game."""
    import importlib.util
    import subprocess
    import sys

    code = ("import sys; from mrsynth.solvers import auto; found = auto._oxidd_available(); "
            "print(found, 'oxidd' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    installed = importlib.util.find_spec("oxidd") is not None
    assert out.stdout.split() == [str(installed), "False"]


@pytest.mark.parametrize("strategy, solver", [(False, "oxidd"), (True, "bdd")])
def test_synthesize_tells_auto_whether_a_strategy_is_wanted(strategy, solver):
    pytest.importorskip("oxidd", reason="the oxidd back end needs the oxidd package")
    game = _game(str(ROOT / "examples" / "example1.yaml"))
    result = synthesize(game, "auto", strategy=strategy, counterstrategy=strategy,
                        minimize=False)
    assert result.realizable and result.solver == result.stats["auto"]["solver"] == solver
    assert (result.strategy is not None) is strategy
