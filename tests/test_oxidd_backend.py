"""The oxidd back end beyond the conformance suite (tests/test_backends.py runs it there): the
same winning regions and controllers as the bdd back end, its options, symbolic controllers
refused, and the back end reported unavailable when ``oxidd`` does not import."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

import hand_solved
from mrsynth.cli import main
from mrsynth.errors import SolverError
from mrsynth.game.bits import bit_blast
from mrsynth.solvers import get_backend, synthesize
from mrsynth.solvers.fixpoint import winning_region
from mrsynth.spec.loading import LoadOptions, load_bitgame

pytest.importorskip("oxidd", reason="the oxidd back end needs the oxidd package (extra 'oxidd')")

EX2 = Path(__file__).resolve().parents[1] / "examples" / "example2.yaml"


def _machine(controller):
    """A controller as comparable data: each node's state, goal and successors' states."""
    return sorted((n.state, n.goal, tuple(sorted(controller.nodes[t].state for t in n.successors)))
                  for n in controller.nodes.values())


@pytest.mark.parametrize("motion", ["one-at-a-time", "interleaved"])
def test_same_controllers_as_bdd(motion):
    """Both back ends pick the least reply in the game's bit order: the very same machines."""
    bitgame = load_bitgame(EX2, LoadOptions(motion=motion))
    ours, theirs = synthesize(bitgame, "oxidd"), synthesize(bitgame, "bdd")
    assert ours.realizable is theirs.realizable is (motion == "interleaved")
    kind = "strategy" if ours.realizable else "counterstrategy"
    assert _machine(getattr(ours, kind)) == _machine(getattr(theirs, kind))


@pytest.mark.parametrize("options", [{}, {"threads": 2}, {"order": "declaration"},
                                     {"cache_size": 1024}])
@pytest.mark.parametrize("make", list(hand_solved.EXPECTED), ids=lambda f: f.__name__)
def test_same_winning_region_as_bdd(make, options):
    bitgame = bit_blast(make())
    ours, theirs = get_backend("oxidd")(bitgame, **options), get_backend("bdd")(bitgame)
    a, b = winning_region(ours), winning_region(theirs)
    assert list(ours.states(a.z)) == list(theirs.states(b.z))
    assert list(ours.states(a.z_care)) == list(theirs.states(b.z_care))


@pytest.mark.parametrize("options, message", [({"order": "random"}, "unknown variable order"),
                                              ({"threads": 0}, "must be positive")])
def test_bad_options_are_refused(options, message):
    with pytest.raises(SolverError, match=message):
        get_backend("oxidd")(bit_blast(next(iter(hand_solved.EXPECTED))()), **options)


def test_symbolic_controllers_are_refused_and_auto_builds_an_explicit_one(capsys):
    bitgame = load_bitgame(EX2, LoadOptions(motion="interleaved"))
    with pytest.raises(SolverError, match="symbolic controllers need the bdd back end"):
        synthesize(bitgame, "oxidd", controller="symbolic")
    result = synthesize(bitgame, "oxidd", controller="auto")
    assert result.strategy is not None and result.symbolic is None
    assert result.stats["controller"] == "explicit"
    assert "oxidd" in result.stats["controller_reason"]
    code = main(["synth", str(EX2), "--solver", "oxidd", "--controller", "symbolic"])
    out, err = capsys.readouterr()
    assert code == 2 and out == ""
    assert err.strip().count("\n") == 0 and "symbolic controllers need the bdd back end" in err


def test_reported_unavailable_without_oxidd(monkeypatch):
    """With ``oxidd`` not importable the name is refused with the reason, not a traceback."""
    for name in ("oxidd", "oxidd.bcdd", "oxidd.util"):
        monkeypatch.setitem(sys.modules, name, None)
    monkeypatch.delitem(sys.modules, "mrsynth.solvers.oxidd_backend", raising=False)
    with pytest.raises(SolverError, match="back end 'oxidd' is not available"):
        get_backend("oxidd")


@pytest.mark.parametrize("spec, motion, fairness", [
    (str(EX2), "one-at-a-time", "per-robot"), (str(EX2), "interleaved", "per-robot"),
    ("patrol:2:2x3", "interleaved", "per-region"), ("patrol:3:2x2", "interleaved", "per-robot")])
def test_one_and_two_threads_give_the_same_winning_region(spec, motion, fairness):
    """BDDs are canonical: the engine's threads and cache change the time, never the answer."""
    from mrsynth.comparison.specs import Spec

    bitgame = Spec.parse(spec).bitgame(motion, "binary", LoadOptions(fairness=fairness))
    regions = []
    for options in ({"threads": 1, "cache_size": 1 << 10}, {"threads": 2, "cache_size": 1 << 18},
                    {}):
        backend = get_backend("oxidd")(bitgame, **options)
        fp = winning_region(backend)
        regions.append((list(backend.states(fp.z)), list(backend.states(fp.z_care))))
    assert regions[0] == regions[1] == regions[2] and regions[0][0]


def test_default_threads_and_cache_grow_with_the_game(monkeypatch):
    from mrsynth.solvers import oxidd_backend as ox

    assert ox.default_threads(16) == 1                      # small games: one thread
    monkeypatch.setattr(ox.os, "sched_getaffinity", lambda pid: {0, 1, 2, 3}, raising=False)
    assert ox.default_threads(24) == 2                      # large: at most 2
    monkeypatch.setattr(ox.os, "sched_getaffinity", lambda pid: {0}, raising=False)
    assert ox.default_threads(24) == 1                      # never more than the cores
    assert [ox.default_cache_size(b) for b in (7, 16, 20, 22, 23, 24, 32)] == \
        [1 << 18, 1 << 18, 1 << 18, 1 << 20, 1 << 21, 1 << 22, 1 << 22]
