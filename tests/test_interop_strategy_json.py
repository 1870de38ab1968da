"""Explicit strategies in slugs' JSON form: mrsynth's files round-trip, slugs' own files read."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from mrsynth import __version__
from mrsynth.errors import StrategyError
from mrsynth.interop import read_slugsin
from mrsynth.controller.strategy_json import read_strategy_json, write_strategy_json
from mrsynth.game.bits import bit_blast
from mrsynth.controller.strategy import Strategy, StrategyNode

DATA = Path(__file__).parent / "data" / "slugs"


def copy_bitgame():
    return bit_blast(read_slugsin(DATA / "copy.slugsin"))


def small_strategy(**changes) -> Strategy:
    fields = dict(
        kind="strategy", variables=("x", "y"), n_inputs=1,
        nodes={0: StrategyNode(0, (0, 0), 0, (0, 2)), 1: StrategyNode(1, (1, 0), 0, (0, 2)),
               2: StrategyNode(2, (1, 1), 1, (0, 2))},
        initial=(0, 1), meta={"solver": "explicit", "encoding": "binary", "sizes": [1, 2]})
    fields.update(changes)
    return Strategy(**fields)


def same(a: Strategy, b: Strategy) -> bool:
    return (a.kind, a.variables, a.n_inputs, a.nodes, a.initial, a.meta) == \
           (b.kind, b.variables, b.n_inputs, b.nodes, b.initial, b.meta)


# ============================================================================ mrsynth's files


@pytest.mark.parametrize("kind", ["strategy", "counterstrategy"])
def test_round_trip(kind):
    s = small_strategy(kind=kind)
    text = write_strategy_json(s)
    assert same(read_strategy_json(text), s)
    assert same(read_strategy_json(text, copy_bitgame()), s)


def test_layout_is_slugs_explicit_form_plus_mrsynth():
    data = json.loads(write_strategy_json(small_strategy()))
    assert list(data) == ["version", "slugs", "variables", "nodes", "mrsynth"]
    assert data["version"] == 0
    assert data["slugs"] == f"mrsynth {__version__}"
    assert data["variables"] == ["x", "y"]
    assert list(data["nodes"]) == ["0", "1", "2"]
    assert data["nodes"]["2"] == {"rank": 1, "state": [1, 1], "trans": [0, 2]}
    assert list(data["nodes"]["2"]) == ["rank", "state", "trans"]
    assert data["mrsynth"] == {"kind": "strategy", "initial": [0, 1], "n_inputs": 1,
                               "meta": {"solver": "explicit", "encoding": "binary",
                                        "sizes": [1, 2]}}


def test_read_from_path(tmp_path):
    path = tmp_path / "s.json"
    path.write_text(write_strategy_json(small_strategy()))
    assert same(read_strategy_json(path), small_strategy())
    assert same(read_strategy_json(str(path)), small_strategy())


def test_meta_must_be_json():
    with pytest.raises(StrategyError, match="meta"):
        write_strategy_json(small_strategy(meta={"f": object()}))


# ============================================================================ slugs' files


def test_slugs_file_needs_the_game():
    with pytest.raises(StrategyError, match="bit-level game"):
        read_strategy_json(DATA / "copy_strategy_from_slugs.json")


def test_slugs_file_is_read_in_the_games_order_with_its_initial_nodes():
    bitgame = copy_bitgame()
    s = read_strategy_json(DATA / "copy_strategy_from_slugs.json", bitgame)
    assert s.kind == "strategy"
    assert s.variables == bitgame.state_bits == ("x", "y")
    assert s.n_inputs == 1
    # slugs lists y before x; states are put in the game's order
    assert {i: node.state for i, node in s.nodes.items()} == {0: (0, 0), 1: (1, 0), 2: (1, 1)}
    # initial: rank 0 and both initial conditions (here: !y)
    assert s.initial == (0, 1)
    assert s.meta == {"source": "slugs", "slugs": "0.0.1"}


def test_slugs_file_is_a_winning_strategy():
    verify = pytest.importorskip("mrsynth.verifier").verify
    bitgame = copy_bitgame()
    report = verify(bitgame, read_strategy_json(DATA / "copy_strategy_from_slugs.json", bitgame))
    assert report.ok, report.problems


def test_slugs_initial_nodes_have_rank_zero():
    data = {"version": 0, "slugs": "0.0.1", "variables": ["y", "x"],
            "nodes": {"0": {"rank": 0, "state": [0, 1], "trans": [1]},
                      "1": {"rank": 1, "state": [0, 0], "trans": [0]},
                      "2": {"rank": 0, "state": [1, 0], "trans": [0]}}}
    s = read_strategy_json(json.dumps(data), copy_bitgame())
    assert s.initial == (0,)


# ============================================================================ malformed files


@pytest.mark.parametrize("text, match", [
    ("{not json", "not JSON"),
    ("[]", "not an explicit strategy"),
    ('{"version": 3, "variables": [], "nodes": {}}', "version"),
    ('{"variables": ["x", "x"], "nodes": {}}', "distinct"),
    ('{"variables": ["x"], "nodes": {"a": {"rank": 0, "state": [0], "trans": []}}}', "node id"),
    ('{"variables": ["x"], "nodes": {"0": {"rank": 0, "state": [0]}}}', "rank, state and trans"),
    ('{"variables": ["x"], "nodes": {"0": {"rank": 0, "state": [2], "trans": []}}}', "0/1"),
    ('{"variables": ["x"], "nodes": {"0": {"rank": 0, "state": [0, 1], "trans": []}}}', "0/1"),
    ('{"variables": ["x"], "nodes": {"0": {"rank": 0, "state": [0], "trans": [4]}}}', "unknown"),
    ('{"variables": ["x"], "nodes": {"0": {"rank": "a", "state": [0], "trans": []}}}', "integer"),
    ('{"variables": ["x"], "nodes": {}, "mrsynth": {"kind": "plan"}}', "kind"),
    ('{"variables": ["x"], "nodes": {}, "mrsynth": {"kind": "strategy", "n_inputs": 2}}',
     "out of range"),
    ('{"variables": ["x"], "nodes": {}, "mrsynth": {"kind": "strategy", "n_inputs": 1, '
     '"initial": [0]}}', "unknown initial"),
])
def test_malformed_strategy_files(text, match):
    with pytest.raises(StrategyError, match=match):
        read_strategy_json(text)


def test_variables_must_be_the_games_bits():
    data = json.loads(write_strategy_json(small_strategy()))
    data["variables"] = ["x", "z"]
    with pytest.raises(StrategyError, match="not the game's bits"):
        read_strategy_json(json.dumps(data), copy_bitgame())
    data = json.loads(write_strategy_json(small_strategy(variables=("y", "x"), n_inputs=0)))
    with pytest.raises(StrategyError, match="input bits"):
        read_strategy_json(json.dumps(data), copy_bitgame())


def test_missing_file():
    with pytest.raises(StrategyError, match="cannot read"):
        read_strategy_json(DATA / "no_such_strategy.json")
