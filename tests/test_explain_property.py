"""Property: on random games the core is unrealizable and 1-minimal, checked with the explicit
reference whichever back end found it; realizable games are said to be realizable."""

from __future__ import annotations

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from gamegen import games
from mrsynth.explanation.core import decide
from mrsynth.explanation.candidates import restrict
from mrsynth.explanation.report import explain
from mrsynth.game.bits import bit_blast

SOLVERS = ["explicit", "pysat"]


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(games(), st.sampled_from(SOLVERS))
def test_core_is_unrealizable_and_minimal(game, solver):
    bitgame = bit_blast(game)
    realizable = decide(bitgame, "explicit", early=False)
    e = explain(bitgame, solver=solver, simulate=False)
    assert e.realizable == realizable
    if realizable:
        assert e.core == [] and e.kind is None
        return
    cands = list(e.candidates)
    core = [cands.index(c) for c in e.core]
    out = [c for k, c in enumerate(cands) if k not in core]
    assert not decide(restrict(bitgame, out), "explicit", early=False)
    for k in core:
        assert decide(restrict(bitgame, out + [cands[k]]), "explicit", early=False)
    assert e.kind == ("livelock" if any(c.is_liveness for c in e.core) else "deadlock")
    assert e.verified


@settings(max_examples=60, deadline=None)
@given(games(), st.sampled_from(SOLVERS))
def test_early_loss_gives_the_same_answer(game, solver):
    bitgame = bit_blast(game)
    assert decide(bitgame, solver) == decide(bitgame, solver, early=False)


@settings(max_examples=200, deadline=None)
@given(st.integers(1, 30).flatmap(lambda n: st.tuples(
    st.just(n), st.lists(st.frozensets(st.integers(0, n - 1), max_size=4), min_size=1,
                         max_size=4))))
def test_minimisers_give_a_1_minimal_set(case):
    """ddmin and deletion on a monotone property "contains one of these sets"."""
    from mrsynth.explanation.core import MonotoneOracle, ddmin, deletion

    n, targets = case
    for minimise in (ddmin, deletion):
        oracle = MonotoneOracle(lambda keep: any(t <= keep for t in targets))
        found = frozenset(minimise(range(n), oracle))
        assert any(t <= found for t in targets)
        assert all(not any(t <= found - {e} for t in targets) for e in found)
