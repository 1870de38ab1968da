"""Bounded synthesis by the QBF encoding (:mod:`mrsynth.bounded.qbf_encoding`).

Every test runs twice: with DepQBF (pyqbf), skipped naming the missing module where pyqbf is not
installed, and with a QBF solver by universal expansion into SAT (``tests/qbf_expansion.py``),
exact on games with few input bits, which checks the encoding independently of DepQBF.  Every
controller is checked by the independent verifier; the fewest controller states are checked
against the controllers of the other encodings (none may have fewer strategy nodes).
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings

import gamegen
import hand_solved
from qbf_expansion import expand_and_solve
from test_bounded import detour, hub, stay_and_rise
from mrsynth.bounded import bounded_synthesize
from mrsynth.bounded.qbf_encoding import QbfEncoding, solve_depqbf
from mrsynth.errors import SolverError
from mrsynth.game.bits import bit_blast
from mrsynth.game.game import InitSemantics
from mrsynth.solvers import synthesize
from mrsynth.spec.loading import LoadOptions, load_bitgame
from mrsynth.verifier import verify

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
HAVE_PYQBF = importlib.util.find_spec("pyqbf") is not None
NO_PYQBF = pytest.mark.skipif(not HAVE_PYQBF,
                              reason="No module named 'pyqbf' (pip install .[qbf])")
DEPQBF = pytest.param("depqbf", id="depqbf", marks=NO_PYQBF)
#: DepQBF where it takes over ten seconds (hub's 7 states refuted: half a minute)
DEPQBF_SLOW = pytest.param("depqbf", id="depqbf", marks=[NO_PYQBF, pytest.mark.slow])


def _expansion(formula, deadline, stats):
    stats["qbf_calls"] = stats.get("qbf_calls", 0) + 1
    return expand_and_solve(formula)


def _use(name: str, monkeypatch) -> str:
    if name == "expansion":
        monkeypatch.setattr("mrsynth.bounded.synthesis.solve_depqbf", _expansion)
    return name


@pytest.fixture(params=[DEPQBF, "expansion"])
def qbf(request, monkeypatch):
    """Which QBF solver answers the encoding."""
    return _use(request.param, monkeypatch)


@pytest.fixture(params=[DEPQBF_SLOW, "expansion"])
def qbf_slow(request, monkeypatch):
    """Which QBF solver answers the encoding, DepQBF marked slow."""
    return _use(request.param, monkeypatch)


def _verified(bitgame, result) -> None:
    controller = result.strategy if result.realizable else result.counterstrategy
    assert controller is not None
    report = verify(bitgame, controller)
    assert report.ok, "\n".join(report.problems)


def _check(bitgame, result, *, others=("pysat", "explicit")) -> None:
    """Verified, sizes as reported, and no controller of another encoding with fewer nodes."""
    _verified(bitgame, result)
    strategy, stats = result.strategy, result.stats
    assert stats["strategy_states"] == len(strategy)
    assert stats["memory_states"] == strategy.meta["memory_states"]
    assert stats["memory_states"] == max(
        sum(1 for m in strategy.nodes.values() if m.state == n.state)
        for n in strategy.nodes.values())
    assert len(strategy) <= stats["fixpoint_strategy_states"]
    assert stats["strategy_states_minimal"]
    for other in others:
        rival = bounded_synthesize(bitgame, solver=other)
        assert len(strategy) <= len(rival.strategy), other


@pytest.mark.parametrize("make", list(hand_solved.EXPECTED), ids=lambda f: f.__name__)
def test_hand_solved(make, qbf):
    bitgame = bit_blast(make())
    result = bounded_synthesize(bitgame, solver="qbf")
    assert result.realizable is hand_solved.EXPECTED[make]
    assert result.solver == "bounded-qbf"
    if not result.realizable:
        _verified(bitgame, result)
        assert result.stats["k_tried"] == []
        return
    if result.stats["memory_states"] == 0:
        assert len(result.strategy) == 0
        return
    _check(bitgame, result)


@pytest.mark.parametrize("make, nodes, memory", [(stay_and_rise, 6, 2), (detour, 4, 2)])
def test_fewest_states(make, nodes, memory, qbf):
    """The smallest controllers by nodes; detour's has 2 memory states where 1 would do with
    6 nodes (``pysat`` minimises memory first)."""
    bitgame = bit_blast(make())
    result = bounded_synthesize(bitgame, solver="qbf")
    _check(bitgame, result)
    assert (result.stats["strategy_states"], result.stats["memory_states"]) == (nodes, memory)
    tried = {e["controller_states"]: e["satisfiable"] for e in result.stats["k_tried"]}
    assert tried[nodes] is True and tried[nodes - 1] is False


def test_fewest_states_hub(qbf_slow):
    test_fewest_states(hub, 8, 2, qbf_slow)


def test_robotics_semantics(qbf_slow):
    bitgame = bit_blast(hub().with_semantics(InitSemantics.ROBOTICS))
    result = bounded_synthesize(bitgame, solver="qbf")
    _check(bitgame, result)


def test_bound_exhausted(qbf):
    bitgame = bit_blast(hub())
    result = bounded_synthesize(bitgame, solver="qbf", max_states=5)
    assert result.realizable and result.strategy is None
    assert result.stats["bounded_exhausted"] is True
    assert result.stats["controller_states_lower_bound"] == 6


def test_refuted_below_the_smallest():
    """The formula itself: false for 7 states of hub, true for 8 (the expansion's answer)."""
    bitgame = bit_blast(hub())
    assert expand_and_solve(QbfEncoding(bitgame, 7).qbf()) is None
    assert expand_and_solve(QbfEncoding(bitgame, 8).qbf()) is not None


@NO_PYQBF
@pytest.mark.parametrize("make", [stay_and_rise, detour, hand_solved.transition_assumption,
                                  hand_solved.two_assumptions_one_useful])
def test_depqbf_agrees_with_the_expansion(make):
    """True and false answers and outermost models (checked by the controllers decoded from
    them in the other tests) from the two solvers, on the same formulas."""
    bitgame = bit_blast(make())
    for n in range(1, 6):
        formula = QbfEncoding(bitgame, n).qbf()
        assert (solve_depqbf(formula, None, {}) is None) == (expand_and_solve(formula) is None), n


def test_missing_pyqbf_is_a_solver_error(monkeypatch):
    import builtins

    real = builtins.__import__

    def refuse(name, *args, **kwargs):
        if name.startswith("pyqbf"):
            raise ImportError("No module named 'pyqbf'")
        return real(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", refuse)
    with pytest.raises(SolverError, match="pyqbf"):
        bounded_synthesize(bit_blast(hub()), solver="qbf")


def _property(game) -> None:
    bitgame = bit_blast(game)
    reference = synthesize(bitgame, "explicit")
    result = bounded_synthesize(bitgame, solver="qbf")
    assert result.realizable == reference.realizable
    if not result.realizable:
        assert result.strategy is None
        _verified(bitgame, result)
        return
    if result.stats["memory_states"] == 0:
        return
    _check(bitgame, result, others=("pysat",))
    assert len(result.strategy) <= len(reference.strategy)


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(gamegen.games(max_bools=1, integers=False))
def test_random_games_expansion(game):
    """Random games against the explicit reference, answered by the expansion."""
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr("mrsynth.bounded.synthesis.solve_depqbf", _expansion)
        _property(game)


@NO_PYQBF
@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(gamegen.games(max_bools=1, integers=False))
def test_random_games_depqbf(game):
    """Random games against the explicit reference, answered by DepQBF."""
    _property(game)


@pytest.mark.slow
@NO_PYQBF
def test_example2_interleaved():
    bitgame = load_bitgame(EXAMPLES / "example2.yaml", LoadOptions(motion="interleaved"))
    result = bounded_synthesize(bitgame, solver="qbf", timeout=600)
    _verified(bitgame, result)
    assert result.stats["strategy_states"] <= 14
