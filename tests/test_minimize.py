"""Minimising explicit strategies: never larger, never rejected where the original was accepted."""

from __future__ import annotations

from dataclasses import replace

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import gamegen
import hand_solved
from mrsynth.controller import minimize as minimize_module
from mrsynth.controller.minimize import minimize, refine
from mrsynth.solvers import synthesize
from mrsynth.solvers.extract import REPLY_RULES
from mrsynth.game.bits import bit_blast
from mrsynth.controller.strategy import Strategy, StrategyNode
from mrsynth.verifier import verify


def _doubled(strategy: Strategy) -> Strategy:
    """The same strategy with every node twice: the copy of node n answers as n does, but leads
    into the copies; the initial nodes are the originals."""
    shift = max(strategy.nodes, default=-1) + 1
    nodes = dict(strategy.nodes)
    for n, node in strategy.nodes.items():
        nodes[n + shift] = StrategyNode(n + shift, node.state, node.goal,
                                        tuple(t + shift for t in node.successors))
    # the originals go to the copies on their first edge, so both halves are reachable
    for n, node in strategy.nodes.items():
        if node.successors:
            first, *rest = node.successors
            nodes[n] = replace(node, successors=(first + shift, *rest))
    return replace(strategy, nodes=nodes)


@pytest.mark.parametrize("make", [m for m, ok in hand_solved.EXPECTED.items() if ok],
                         ids=lambda f: f.__name__)
def test_duplicated_nodes_are_merged(make):
    """A strategy with each node doubled shrinks back to at most its size, and verifies."""
    bitgame = bit_blast(make())
    strategy = synthesize(bitgame, "explicit", minimize=False).strategy
    doubled = _doubled(strategy)
    assert verify(bitgame, doubled).ok
    small = minimize(bitgame, doubled, merge=False)
    assert len(small) <= len(strategy)
    assert verify(bitgame, small).ok
    assert small.meta["strategy_states_unminimized"] == len(doubled)


def test_refinement_keeps_memory_apart():
    """Two nodes of one state that answer differently stay two classes."""
    states = {0: (0,), 1: (1,), 2: (0,), 3: (1,)}
    succ = {0: [1], 1: [2], 2: [3], 3: [3]}
    block = refine(states, succ)
    assert block[0] != block[2]   # 0 -> 1 -> 2 -> ... differs from 2 -> 3 -> 3 -> ...
    assert len(set(block.values())) == 4
    succ[3] = [2]
    block = refine(states, succ)   # now 0 -> 1 -> 2 -> 3 -> 2 ...: 0 ~ 2 and 1 ~ 3
    assert block[0] == block[2] and block[1] == block[3]


def test_memory_is_needed_and_kept():
    """[]<>y and []<>!y: merging the nodes of one state blindly would break liveness (the
    check can fail), and minimisation keeps what the goals need."""
    bitgame = bit_blast(hand_solved.two_goals_need_memory())
    strategy = synthesize(bitgame, "explicit", minimize=False).strategy
    small = minimize(bitgame, strategy)
    assert verify(bitgame, small).ok
    assert len(small) <= len(strategy)


def test_liveness_check_is_what_keeps_merges_sound(monkeypatch):
    """With the liveness check switched off, rewiring produces strategies the verifier rejects
    (on the Example-like game below); with it on, never."""
    bitgame = bit_blast(hand_solved.two_goals_need_memory())
    strategy = synthesize(bitgame, "explicit", minimize=False).strategy
    monkeypatch.setattr(minimize_module._Rewirer, "_live_through", lambda self, u, b: True)
    broken = minimize(bitgame, strategy)
    assert not verify(bitgame, broken).ok


def test_keep_progress_never_raises_a_rank():
    """keep-progress: every edge of the minimised strategy enters a node whose ranks are those
    of a node the extracted strategy entered from a node of the same state and memory, or lower."""
    from mrsynth.solvers import get_backend
    from mrsynth.solvers.extract import RANKS, extract_strategy
    from mrsynth.solvers.fixpoint import winning_region

    bitgame = bit_blast(hand_solved.two_assumptions_one_useful())
    backend = get_backend("explicit")(bitgame)
    strategy = extract_strategy(backend, winning_region(backend))
    ranks = strategy.meta[RANKS]
    best: dict = {}
    for n, node in strategy.nodes.items():
        for t in node.successors:
            key = (node.state, node.goal, strategy.nodes[t].state[: strategy.n_inputs])
            best.setdefault(key, []).append(tuple(ranks[t]))
    small = minimize(bitgame, strategy)
    assert RANKS not in small.meta
    assert verify(bitgame, small).ok
    rank_of = {(node.state, node.goal): tuple(ranks[n]) for n, node in strategy.nodes.items()}
    for node in small.nodes.values():
        for t in node.successors:
            target = small.nodes[t]
            key = (node.state, node.goal, target.state[: small.n_inputs])
            mine = rank_of[(target.state, target.goal)]
            assert any(all(x <= y for x, y in zip(mine, old)) for old in best[key])


def test_unknown_mode_is_an_error():
    from mrsynth.errors import MrsynthError

    bitgame = bit_blast(hand_solved.two_goals_need_memory())
    strategy = synthesize(bitgame, "explicit", minimize=False).strategy
    with pytest.raises(MrsynthError):
        minimize(bitgame, strategy, mode="tiny")


def test_counterstrategy_unchanged():
    bitgame = bit_blast(hand_solved.environment_reads_outputs())
    result = synthesize(bitgame, "explicit")
    counter = result.counterstrategy
    assert minimize(bitgame, counter) is counter


def test_bounded_controller_minimised():
    """Bounded synthesis' controllers are minimised too and still verify."""
    from mrsynth.bounded import bounded_synthesize
    from mrsynth.controller.minimize import minimize_result

    bitgame = bit_blast(hand_solved.two_goals_need_memory())
    result = bounded_synthesize(bitgame, solver="explicit")
    before = len(result.strategy)
    minimize_result(bitgame, result)
    assert verify(bitgame, result.strategy).ok
    assert len(result.strategy) <= before == result.stats["strategy_states_unminimized"]


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(gamegen.games(), st.sampled_from(REPLY_RULES), st.booleans())
def test_minimisation_keeps_acceptance_and_never_grows(game, reply, doubled):
    """Property: a strategy the verifier accepts stays accepted after minimisation, with at most
    as many nodes (also from a strategy with every node doubled)."""
    bitgame = bit_blast(game)
    result = synthesize(bitgame, "explicit", reply=reply, counterstrategy=False, minimize=False)
    if not result.realizable:
        return
    strategy = _doubled(result.strategy) if doubled else result.strategy
    assert verify(bitgame, strategy).ok
    sizes = {}
    for merge, mode in ((False, "smallest"), (True, "keep-progress"), (True, "smallest")):
        small = minimize(bitgame, strategy, merge=merge, mode=mode)
        sizes[merge, mode] = len(small)
        assert len(small) <= len(strategy)
        report = verify(bitgame, small)
        assert report.ok, "\n".join(report.problems)
    assert sizes[True, "smallest"] <= sizes[True, "keep-progress"] <= sizes[False, "smallest"]


@settings(max_examples=200, deadline=None)
@given(st.integers(1, 12).flatmap(lambda n: st.tuples(
    st.just(n), st.sets(st.tuples(st.integers(0, n - 1), st.integers(0, n - 1)), max_size=30),
    st.integers(0, n - 1), st.integers(0, n - 1))))
def test_bit_set_searches_agree_with_networkx(graph):
    """The rewirer's two-ended path search and its reachable sets, against networkx."""
    import networkx as nx

    n, edges, source, target = graph
    g = nx.DiGraph()
    g.add_nodes_from(range(10, 10 + n))     # node ids need not be bit positions
    g.add_edges_from((10 + a, 10 + b) for a, b in edges)
    rewirer = object.__new__(minimize_module._Rewirer)
    rewirer.bit = {10 + k: k for k in range(n)}
    rewirer.budget = 10 ** 9
    rewirer.width = minimize_module.bit_set_words(n)
    rewirer.avoid_out = [[sum(1 << (t - 10) for t in g.successors(10 + k)) for k in range(n)]]
    rewirer.avoid_in = [[sum(1 << (t - 10) for t in g.predecessors(10 + k)) for k in range(n)]]
    s, t = 10 + source, 10 + target
    assert rewirer._path(s, t, 0) == nx.has_path(g, s, t)
    ahead = rewirer._reach(s, 0, forward=True)
    assert {10 + k for k in range(n) if ahead >> k & 1} == nx.descendants(g, s) | {s}
    back = rewirer._reach(s, 0, forward=False)
    assert {10 + k for k in range(n) if back >> k & 1} == nx.ancestors(g, s) | {s}


def _classes(block: dict) -> list[list[int]]:
    out: dict = {}
    for n, b in block.items():
        out.setdefault(b, []).append(n)
    return sorted(sorted(c) for c in out.values())


@settings(max_examples=300, deadline=None)
@given(st.integers(1, 14).flatmap(lambda n: st.tuples(
    st.lists(st.integers(0, 3), min_size=n, max_size=n),
    st.lists(st.lists(st.integers(0, n - 1), max_size=4), min_size=n, max_size=n))),
    st.booleans())
def test_hopcroft_refinement_is_moores(graph, one_per_state):
    """Hopcroft's refinement gives Moore's classes on graphs with one successor per state (as a
    strategy's, one per environment move), and never coarser ones on any graph."""
    labels, successors = graph
    states = {n: (label,) for n, label in enumerate(labels)}
    succ = {}
    for n, ts in enumerate(successors):
        if one_per_state:
            ts = list({states[t]: t for t in ts}.values())
        succ[n] = ts
    fast, slow = _classes(refine(states, succ)), _classes(minimize_module.refine_moore(states, succ))
    if one_per_state:
        assert fast == slow
    assert all(any(set(c) <= set(d) for d in slow) for c in fast)


def test_retargeting_skipped_when_it_cannot_pay():
    """A budget below the set-up cost: step 2 is skipped, with a note, and the result is that
    of the partition refinement alone."""
    bitgame = bit_blast(hand_solved.two_goals_need_memory())
    strategy = _doubled(synthesize(bitgame, "explicit", minimize=False).strategy)
    notes: dict = {}
    small = minimize(bitgame, strategy, merge_budget=1, stats=notes)
    assert notes["retarget"] == "skipped: budget" and notes["removed"] == 0
    assert notes["refine"] == "hopcroft"
    assert len(small) == len(minimize(bitgame, strategy, merge=False))
    assert verify(bitgame, small).ok
    full: dict = {}
    minimize(bitgame, strategy, stats=full)
    assert full["retarget"] == "done" and 0 < full["work"] <= full["budget"]
    off: dict = {}
    minimize(bitgame, strategy, merge=False, stats=off)
    assert off["retarget"] == "off"


def test_retargeting_stops_when_the_budget_is_spent():
    """A budget that pays for the set-up and a little more: step 2 stops, says so, and the
    strategy still verifies, between the refined and the fully minimised sizes."""
    bitgame = bit_blast(hand_solved.two_goals_need_memory())
    strategy = _doubled(synthesize(bitgame, "explicit", minimize=False).strategy)
    full: dict = {}
    smallest = minimize(bitgame, strategy, stats=full)
    refined = minimize(bitgame, strategy, merge=False)
    setup = minimize_module.construction_cost(
        full["nodes_refined"], sum(len(n.successors) for n in refined.nodes.values()),
        len(bitgame.game.sys_goals), len(bitgame.game.env_goals))
    notes: dict = {}
    small = minimize(bitgame, strategy, merge_budget=setup + 1, stats=notes)
    assert notes["retarget"] == "stopped: budget"
    assert verify(bitgame, small).ok
    assert len(smallest) <= len(small) <= len(refined)


def test_minimize_result_reports_what_it_did():
    bitgame = bit_blast(hand_solved.two_goals_need_memory())
    result = synthesize(bitgame, "explicit")
    notes = result.stats["minimize"]
    assert notes["retarget"] in {"done", "stopped: budget", "skipped: budget"}
    assert result.stats["strategy_states_minimized"] == len(result.strategy)
