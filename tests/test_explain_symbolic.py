"""``explain`` past the explicit budget: the story walks the symbolic counterstrategy just in time
and tells the same kind of defeat as from the explicit machine."""

from __future__ import annotations

from pathlib import Path

import pytest

from mrsynth.controller.symbolic_counterstrategy import LazyCounterstrategy
from mrsynth.explanation.report import counterstrategy, explain
from mrsynth.spec.loading import LoadOptions, load_bitgame

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"
DATA = Path(__file__).resolve().parent / "data" / "explain"


def _game(path, motion="interleaved"):
    return load_bitgame(path, LoadOptions(motion=motion))


@pytest.mark.parametrize("path, motion, kind", [
    pytest.param(EXAMPLES / "example2.yaml", "one-at-a-time", "livelock",
                 marks=pytest.mark.slow),
    (DATA / "livelock.yaml", "interleaved", "livelock"),
    (DATA / "deadlock.yaml", "interleaved", "deadlock"),
])
def test_story_from_a_symbolic_counterstrategy(path, motion, kind):
    bitgame = _game(path, motion)
    full = explain(bitgame, solver="bdd", simulate=False)
    walked = explain(bitgame, solver="bdd", simulate=False, budget=-1)
    assert full.stats["counterstrategy_form"] == "explicit"
    assert walked.stats["counterstrategy_form"] == "symbolic"
    assert walked.stats["counterstrategy_solver"] == "bdd"
    assert full.kind == walked.kind == kind
    assert [c.formula for c in walked.core] == [c.formula for c in full.core]
    assert walked.verified
    assert walked.story[0].startswith("start: ")
    ending = "livelock" if kind == "livelock" else "deadlock"
    assert walked.story[-1].endswith(ending) and full.story[-1].endswith(ending)
    assert walked.diagnosis.kind == full.diagnosis.kind
    if kind == "livelock":
        assert walked.diagnosis.goals == full.diagnosis.goals
    else:
        assert walked.diagnosis.conflict == full.diagnosis.conflict
        assert walked.env_move == full.env_move


def test_the_walk_makes_only_the_nodes_the_play_visits():
    bitgame = _game(EXAMPLES / "example2.yaml", "one-at-a-time")
    counter, solver = counterstrategy(bitgame, "bdd", budget=-1)
    assert isinstance(counter, LazyCounterstrategy) and solver == "bdd"
    expanded = counter.symbolic.expand()
    first = counter.nodes[counter.initial[0]]
    assert len(counter) <= 1 + len(first.successors) < len(expanded)
    # the nodes it makes are the expansion's: same states, same successor states
    states = {(n.state, tuple(sorted(expanded.nodes[s].state for s in n.successors)))
              for n in expanded.nodes.values()}
    made = (first.state, tuple(sorted(counter.nodes[s].state for s in first.successors)))
    assert made in states
