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
