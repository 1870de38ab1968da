"""Tests of the independent strategy checker (mrsynth.verifier).

Tiny Boolean games are built by hand, with hand-built (or brute-force explored) strategies: a
correct strategy passes, and each kind of defect is caught with its own problem.
"""

from __future__ import annotations

import itertools
from dataclasses import replace

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mrsynth.errors import SpecError, StrategyError
from mrsynth.logic import ast
from mrsynth.logic.ast import (FALSE, TRUE, And, AtMostOne, Const, ExactlyOne, Iff, Implies, Not,
                              Or, Var, Xor)
from mrsynth.game.bits import BitGame, bit_blast, int_variable
from mrsynth.game.game import Game, InitSemantics, boolean_inputs, boolean_outputs
from mrsynth.controller.strategy import Strategy, StrategyNode
from mrsynth.verifier import (Report, allowed_assignments, evaluate3, format_report, restrict,
                            verify, verify_counterstrategy, verify_strategy)

# ============================================================================ helpers


def v(name: str, primed: bool = False) -> Var:
    return Var(name, primed)


def make_game(inputs, outputs, **parts) -> BitGame:
    """A Boolean game; ``parts`` are further :class:`Game` fields."""
    game = Game(inputs=boolean_inputs(inputs), outputs=boolean_outputs(outputs), **parts)
    bg = bit_blast(game)
    assert bg.state_bits == tuple(inputs) + tuple(outputs)
    return bg


def make_strategy(bg: BitGame, nodes: dict, initial, kind="strategy", meta=None) -> Strategy:
    """``nodes``: id -> (state, successors)."""
    return Strategy(kind=kind, variables=bg.state_bits, n_inputs=len(bg.input_bits),
                    nodes={i: StrategyNode(i, tuple(s), 0, tuple(succ))
                           for i, (s, succ) in nodes.items()},
                    initial=tuple(initial), meta=dict(meta or {}))


def edge_env(bg: BitGame, s, t) -> dict:
    env = {(b, False): bool(x) for b, x in zip(bg.state_bits, s)}
    env.update({(b, True): bool(x) for b, x in zip(bg.state_bits, t)})
    return env


def brute_env_moves(bg: BitGame, state) -> list[tuple[int, ...]]:
    """Every environment move allowed by rho_e from ``state``, by brute force."""
    n = len(bg.input_bits)
    out = []
    for move in itertools.product((0, 1), repeat=n):
        t = tuple(move) + (0,) * len(bg.output_bits)
        if ast.evaluate(bg.game.rho_e, edge_env(bg, state, t)):
            out.append(tuple(move))
    return out


def explore(bg: BitGame, starts, step) -> Strategy:
    """A strategy by forward exploration: ``step(state, memory, move) -> (outputs, memory)``.

    ``starts`` is a list of ``(state, memory)``; nodes are the distinct ``(state, memory)`` pairs.
    """
    ids: dict = {}
    order: list = []

    def node_id(key):
        if key not in ids:
            ids[key] = len(ids)
            order.append(key)
        return ids[key]

    initial = [node_id((tuple(s), m)) for s, m in starts]
    succ: dict[int, list[int]] = {}
    k = 0
    while k < len(order):
        state, mem = order[k]
        nid = ids[(state, mem)]
        succ[nid] = []
        for move in brute_env_moves(bg, state):
            outputs, mem2 = step(state, mem, move)
            t = node_id((tuple(move) + tuple(outputs), mem2))
            succ[nid].append(t)
        k += 1
    nodes = {ids[key]: (key[0], succ[ids[key]]) for key in order}
    return make_strategy(bg, nodes, initial)


def problems_with(report: Report, *words: str) -> list[str]:
    return [p for p in report.problems if all(w in p for w in words)]


# ============================================================================ games


def arbiter_game(**changes) -> BitGame:
    """Two clients request (r1, r2), the arbiter grants (g1, g2), never both at once.

    A request stays until granted (rho_e reads the current grant), a grant needs a request.
    """
    parts = dict(
        sys_init=(Not(v("g1")), Not(v("g2"))),
        env_safety=(Implies(And((v("r1"), Not(v("g1")))), v("r1", True)),
                    Implies(And((v("r2"), Not(v("g2")))), v("r2", True))),
        sys_safety=(Not(And((v("g1", True), v("g2", True)))),
                    Implies(v("g1", True), v("r1", True)),
                    Implies(v("g2", True), v("r2", True))),
        sys_liveness=(Implies(v("r1"), v("g1")), Implies(v("r2"), v("g2"))),
    )
    parts.update(changes)
    return make_game(["r1", "r2"], ["g1", "g2"], **parts)


def round_robin(state, mem, move):
    """Serve client ``mem`` first if it asks, then the other; switch turns every step."""
    r1, r2 = move
    if mem == 0:
        g1, g2 = r1, int(r2 and not r1)
    else:
        g2, g1 = r2, int(r1 and not r2)
    return (g1, g2), 1 - mem


def priority(state, mem, move):
    """Always serve client 1 first: starves client 2 while client 1 keeps asking."""
    r1, r2 = move
    return (r1, int(r2 and not r1)), 0


def arbiter_strategy(bg: BitGame, step=round_robin) -> Strategy:
    starts = [((r1, r2, 0, 0), 0) for r1 in (0, 1) for r2 in (0, 1)]
    return explore(bg, starts, step)


# ============================================================================ three-valued logic

NAMES = ("a", "b", "c")
KEYS = [(n, p) for n in NAMES for p in (False, True)]

atoms_st = st.one_of(st.sampled_from([TRUE, FALSE]),
                     st.builds(Var, st.sampled_from(NAMES), st.booleans()))


def _extend(children):
    args = st.lists(children, min_size=1, max_size=4).map(tuple)
    return st.one_of(
        st.builds(Not, children),
        st.builds(And, args), st.builds(Or, args),
        st.builds(Implies, children, children), st.builds(Iff, children, children),
        st.builds(Xor, children, children),
        st.builds(AtMostOne, args), st.builds(ExactlyOne, args),
    )


formulas = st.recursive(atoms_st, _extend, max_leaves=12)
partial_envs = st.dictionaries(st.sampled_from(KEYS), st.booleans())


def completions(env: dict):
    unknown = [k for k in KEYS if k not in env]
    for values in itertools.product((False, True), repeat=len(unknown)):
        yield {**env, **dict(zip(unknown, values))}


@given(formulas, st.fixed_dictionaries({k: st.booleans() for k in KEYS}))
def test_evaluate3_agrees_with_evaluate_on_total_assignments(f, env):
    assert evaluate3(f, env) == bool(ast.evaluate(f, env))
    residual = restrict(f, env)
    assert residual == Const(bool(ast.evaluate(f, env)))


@given(formulas, partial_envs)
def test_evaluate3_is_sound_on_partial_assignments(f, env):
    value = evaluate3(f, env)
    full = {bool(ast.evaluate(f, c)) for c in completions(env)}
    if value is not None:
        assert full == {value}
    residual = restrict(f, env)
    # The residual is constant exactly when the Kleene value is known.
    assert isinstance(residual, Const) == (value is not None)
    if isinstance(residual, Const):
        assert residual.value == value
    assert ast.variables(residual) <= set(KEYS) - set(env)
    for c in completions(env):
        assert bool(ast.evaluate(residual, c)) == bool(ast.evaluate(f, c))


def test_evaluate3_kleene_cases():
    a, b = v("a"), v("b")
    assert evaluate3(Or((a, b)), {("a", False): True}) is True
    assert evaluate3(Implies(a, b), {("b", False): True}) is True
    assert evaluate3(Iff(a, b), {("a", False): True}) is None
    assert evaluate3(AtMostOne((a, b, v("c"))), {("a", False): True, ("b", False): True}) is False
    assert evaluate3(ExactlyOne((a, b)), {("a", False): False, ("b", False): False}) is False
    # Kleene logic is not complete: a & !a is unknown, not false, while a is unknown.
    assert evaluate3(And((a, Not(a))), {}) is None


def test_evaluate3_rejects_integer_formulas():
    f = ast.Compare("=", ast.IntVar("n"), ast.IntConst(1))
    with pytest.raises(SpecError):
        evaluate3(f, {})
    with pytest.raises(SpecError):
        restrict(f, {})


@given(formulas, st.sets(st.sampled_from(KEYS)), st.data())
def test_allowed_assignments_is_exact(f, free_set, data):
    free = [k for k in KEYS if k in free_set]
    fixed = {k: data.draw(st.booleans()) for k in KEYS if k not in free_set}
    exclude = data.draw(st.sets(st.tuples(*[st.sampled_from((0, 1))] * len(free)), max_size=6))
    got = [tuple(d[k] for k in free) for d in allowed_assignments(f, fixed, free, exclude=exclude)]
    assert len(got) == len(set(got))
    expected = set()
    for values in itertools.product((False, True), repeat=len(free)):
        if ast.evaluate(f, {**fixed, **dict(zip(free, values))}) and \
                tuple(int(x) for x in values) not in exclude:
            expected.add(values)
    assert set(got) == expected


def test_allowed_assignments_scales_with_covered_moves():
    """30 free bits, formula true: finding the one uncovered move does not enumerate 2**30."""
    free = [(f"x{k}", True) for k in range(30)]
    covered = {tuple((j >> k) & 1 for k in range(30)) for j in range(4096)}
    first = next(allowed_assignments(TRUE, {}, free, exclude=covered))
    assert tuple(int(first[k]) for k in free) == (0,) * 29 + (1,)
    # Fix 29 bits by a conjunction: exactly 2 moves, exclude one of them.
    g = And(tuple(Not(Var(n, p)) for n, p in free[1:]))
    moves = list(allowed_assignments(g, {}, free, exclude={(0,) * 30}))
    assert moves == [{**{k: False for k in free}, free[0]: True}]


def test_allowed_assignments_branches_on_the_bits_the_formula_mentions():
    """x0' and x29' contradict each other: found without enumerating the 28 bits between."""
    free = [(f"x{k}", True) for k in range(30)]
    a, b = Var("x0", True), Var("x29", True)
    assert list(allowed_assignments(And((Xor(a, b), Iff(a, b))), {}, free)) == []
    # With the contradiction gone, the other bits are still enumerated.
    assert len(list(allowed_assignments(And((Iff(a, b),) + tuple(Not(Var(n, p)) for n, p in
                                                                free[1:29])), {}, free))) == 2


def test_allowed_assignments_rejects_unknown_variables():
    with pytest.raises(SpecError, match="neither fixed nor free"):
        list(allowed_assignments(And((v("a"), v("b"))), {}, [("a", False)]))
    with pytest.raises(ValueError):
        list(allowed_assignments(v("a"), {("a", False): True}, [("a", False)]))


# ============================================================================ system strategies


def test_round_robin_arbiter_is_correct():
    bg = arbiter_game()
    strat = arbiter_strategy(bg)
    report = verify_strategy(bg, strat)
    assert report.ok, format_report(report)
    assert report.checked["nodes"] == len(strat.nodes)
    assert report.checked["edges"] == sum(len(n.successors) for n in strat.nodes.values())
    assert report.checked["env_moves"] == report.checked["edges"]
    assert report.checked["unreachable_nodes"] == 0
    assert verify(bg, strat) == report
    assert format_report(report).startswith("strategy: OK")


def test_robotics_semantics_needs_every_initial_state():
    bg = arbiter_game(sys_init=(Not(And((v("g1"), v("g2")))),),
                      init_semantics=InitSemantics.ROBOTICS)
    # Only the states with no grant are initial: the ones with a single grant are missing.
    report = verify_strategy(bg, arbiter_strategy(bg))
    assert not report.ok
    missing = problems_with(report, "no initial node for the initial state")
    assert len(missing) == 8            # 4 inputs x 2 outputs with a single grant
    assert all("robotics" in p for p in missing)
    # Starting from every state of the initial conditions fixes it (the strategy is memoryless
    # apart from the turn, and round robin does not care where it starts).
    starts = [((r1, r2, g1, g2), 0) for r1, r2, g1, g2 in itertools.product((0, 1), repeat=4)
              if not (g1 and g2)]
    report = verify_strategy(bg, explore(bg, starts, round_robin))
    assert report.ok, format_report(report)


def test_robotics_semantics_rejects_initial_nodes_outside_theta():
    bg = arbiter_game(init_semantics=InitSemantics.ROBOTICS)
    starts = [((r1, r2, 0, 0), 0) for r1 in (0, 1) for r2 in (0, 1)] + [((1, 0, 1, 0), 0)]
    report = verify_strategy(bg, explore(bg, starts, round_robin))
    assert problems_with(report, "initial node", "violates sys_init")


def test_missing_initial_input_is_caught():
    bg = arbiter_game()
    strat = arbiter_strategy(bg)
    dropped = next(i for i in strat.initial if strat.nodes[i].state[:2] == (1, 0))
    strat.initial = tuple(i for i in strat.initial if i != dropped)
    report = verify_strategy(bg, strat)
    assert not report.ok
    (problem,) = report.problems
    assert "no initial node for the initial input {r1=1, r2=0}" in problem


def test_initial_input_without_any_system_output_is_a_problem():
    """theta_s unsatisfiable for x = 1: no strategy can cover it."""
    bg = make_game(["x"], ["y"], sys_init=(Not(v("x")),))
    strat = make_strategy(bg, {0: ((0, 0), [0, 1]), 1: ((1, 0), [0, 1])}, [0])
    report = verify_strategy(bg, strat)
    assert problems_with(report, "no initial node for the initial input {x=1}")


def test_unsatisfiable_theta_e_makes_the_empty_strategy_correct():
    bg = make_game(["x"], ["y"], env_init=(FALSE,), sys_liveness=(FALSE,))
    assert verify_strategy(bg, make_strategy(bg, {}, [])).ok


def test_missing_env_move_is_caught():
    bg = arbiter_game()
    strat = arbiter_strategy(bg)
    nid = strat.initial[0]
    node = strat.nodes[nid]
    removed = node.successors[-1]
    strat.nodes[nid] = replace(node, successors=node.successors[:-1])
    report = verify_strategy(bg, strat)
    assert not report.ok
    move = strat.nodes[removed].state[:2]
    hits = problems_with(report, f"node {nid} ", "no successor for the environment move",
                         f"r1={move[0]}, r2={move[1]}")
    assert len(hits) == 1, report.problems


def test_successor_violating_rho_s_is_caught():
    bg = arbiter_game()
    strat = arbiter_strategy(bg)
    # Grant both clients: swap a successor for a fresh node with g1 = g2 = 1.
    nid = strat.initial[0]
    node = strat.nodes[nid]
    bad_id = max(strat.nodes) + 1
    target = strat.nodes[node.successors[-1]]
    strat.nodes[bad_id] = StrategyNode(bad_id, target.state[:2] + (1, 1), 0, target.successors)
    strat.nodes[nid] = replace(node, successors=node.successors[:-1] + (bad_id,))
    report = verify_strategy(bg, strat)
    assert problems_with(report, f"edge {nid} -> {bad_id} violates sys_safety", "g1=1, g2=1")


def test_edge_violating_rho_e_is_caught():
    bg = arbiter_game()
    strat = arbiter_strategy(bg)
    # A node where client 1 asks and is not served: the request must stay.
    nid, node = next((i, n) for i, n in strat.nodes.items() if n.state[0] == 1 and n.state[2] == 0)
    bad = next(i for i, n in strat.nodes.items() if n.state[0] == 0)
    strat.nodes[nid] = replace(node, successors=node.successors + (bad,))
    report = verify_strategy(bg, strat)
    assert problems_with(report, f"edge {nid} -> {bad} violates env_safety",
                         "the environment may not move to {r1=0")


def test_two_successors_for_one_move_are_caught():
    bg = make_game(["x"], ["y"])
    strat = make_strategy(bg, {0: ((0, 0), [0, 1, 2]), 1: ((0, 1), [0, 2]), 2: ((1, 0), [0, 2])},
                          [0, 2])
    report = verify_strategy(bg, strat)
    assert problems_with(report, "node 0 {x=0, y=0} has 2 successors [0, 1]")


def test_starving_priority_arbiter_has_a_bad_cycle():
    bg = arbiter_game()
    report = verify_strategy(bg, arbiter_strategy(bg, priority))
    assert not report.ok
    (problem,) = report.problems
    assert "a cycle avoids system goal G2 (r2 -> g2) while the environment meets all its goals" \
        in problem
    # An environment assumption that client 1 eventually stops asking rescues it.
    bg = arbiter_game(env_liveness=(Not(v("r1")),))
    report = verify_strategy(bg, arbiter_strategy(bg, priority))
    assert report.ok, format_report(report)


def toggle_game(env_liveness=()) -> BitGame:
    """The system must change y infinitely often: a transition-based goal y ^ y'."""
    return make_game(["x"], ["y"], sys_liveness=(Xor(v("y"), v("y", True)),),
                     env_liveness=env_liveness)


def test_transition_based_liveness_is_evaluated_on_edges():
    bg = toggle_game()
    toggler = explore(bg, [((0, 0), 0), ((1, 0), 0)],
                      lambda s, m, move: ((1 - s[1],), 0))
    assert verify_strategy(bg, toggler).ok
    # Keeping y constant never meets the goal.
    keeper = explore(bg, [((0, 0), 0), ((1, 0), 0)], lambda s, m, move: ((s[1],), 0))
    report = verify_strategy(bg, keeper)
    assert problems_with(report, "a cycle avoids system goal G1 (y ^ y')")
    # Copying x into y meets the goal exactly on the edges where x changes: wrong against any
    # environment, right against one that must change x infinitely often (x ^ x').
    copier_starts = [((0, 0), 0), ((1, 1), 0)]
    copier = explore(bg, copier_starts, lambda s, m, move: ((move[0],), 0))
    report = verify_strategy(bg, copier)
    assert problems_with(report, "a cycle avoids system goal G1")
    bg2 = toggle_game(env_liveness=(Xor(v("x"), v("x", True)),))
    assert verify_strategy(bg2, explore(bg2, copier_starts, lambda s, m, move: ((move[0],), 0))).ok


def test_stuck_environment_needs_no_successor():
    """rho_e allows no move once y holds: the system wins by reaching y."""
    bg = make_game(["x"], ["y"], sys_init=(Not(v("y")),), env_safety=(Not(v("y")),),
                   sys_liveness=(FALSE,))
    strat = make_strategy(bg, {0: ((0, 0), [2, 3]), 1: ((1, 0), [2, 3]),
                               2: ((0, 1), []), 3: ((1, 1), [])}, [0, 1])
    report = verify_strategy(bg, strat)
    assert report.ok, format_report(report)
    # Without that environment safety the dead ends miss both environment moves.
    bg = make_game(["x"], ["y"], sys_init=(Not(v("y")),), sys_liveness=(FALSE,))
    report = verify_strategy(bg, strat)
    assert len(problems_with(report, "has no successor for the environment move")) == 4


def test_structural_defects_are_reported_not_raised():
    bg = make_game(["x"], ["y"])
    strat = make_strategy(bg, {0: ((0, 0), [0, 7]), 1: ((1, 0, 1), [0])}, [0, 9])
    report = verify_strategy(bg, strat)
    assert problems_with(report, "node 0 has a successor 7 that does not exist")
    assert problems_with(report, "node 1 has state [1, 0, 1]")
    assert problems_with(report, "initial node 9 does not exist")


def test_strategy_that_does_not_fit_the_game_raises():
    bg = make_game(["x"], ["y"])
    other = make_game(["x"], ["z"])
    strat = make_strategy(other, {0: ((0, 0), [0])}, [0])
    with pytest.raises(StrategyError, match="unknown z"):
        verify_strategy(bg, strat)
    with pytest.raises(StrategyError, match="expected a counterstrategy"):
        verify_counterstrategy(bg, make_strategy(bg, {}, []))
    swapped = Strategy("strategy", ("y", "x"), 1, {}, ())
    with pytest.raises(StrategyError, match="another order"):
        verify(bg, swapped)


def test_problems_are_capped_per_check():
    bg = make_game([f"x{k}" for k in range(6)], ["y"])
    strat = make_strategy(bg, {0: ((0,) * 7, [])}, [0])
    report = verify_strategy(bg, strat, max_per_check=5)
    assert len(problems_with(report, "no initial node for the initial input")) == 5
    assert problems_with(report, "more initial problems")


def test_integer_game_messages_decode_values():
    game = Game(inputs=(int_variable("c", "env", 0, 2, ["r1", "r2", "r3"]),),
                outputs=boolean_outputs(["y"]))
    bg = bit_blast(game)
    strat = Strategy("strategy", bg.state_bits, len(bg.input_bits), {}, ())
    report = verify_strategy(bg, strat)
    texts = " ".join(report.problems)
    assert "{c=r1}" in texts and "{c=r3}" in texts
    assert len(report.problems) == 3       # the range constraint excludes the 4th bit pattern


# ------------------------------------------------------------------ random mutations


def local_defect(bg: BitGame, strat: Strategy) -> bool:
    """Whether ``strat`` is wrong for a reason the brute-force oracle sees (everything but
    liveness): initial conditions, edge safety, a missing or doubled environment move."""
    g = bg.game
    for i in strat.initial:
        s = strat.nodes[i].state
        init_env = {(b, False): bool(x) for b, x in zip(bg.state_bits, s)}
        if not (ast.evaluate(g.theta_e, init_env) and ast.evaluate(g.theta_s, init_env)):
            return True
    initial_inputs = {strat.nodes[i].state[:2] for i in strat.initial}
    for x in itertools.product((0, 1), repeat=2):
        env = {(b, False): bool(val) for b, val in zip(bg.input_bits, x)}
        if ast.evaluate(g.theta_e, env) and x not in initial_inputs:
            return True
    for node in strat.nodes.values():
        moves = [strat.nodes[t].state[:2] for t in node.successors]
        if len(moves) != len(set(moves)):
            return True
        if set(brute_env_moves(bg, node.state)) - set(moves):
            return True
        for t in node.successors:
            env = edge_env(bg, node.state, strat.nodes[t].state)
            if not (ast.evaluate(g.rho_e, env) and ast.evaluate(g.rho_s, env)):
                return True
    return False


def bad_cycle_oracle(bg: BitGame, strat: Strategy) -> bool:
    """Whether some cycle meets every environment goal and misses a system goal, by plain
    reachability (no SCC algorithm): two edges lie on a common cycle of the graph ``A`` of the
    edges missing a system goal when each one's source reaches the other's in ``A``.

    Like the verifier, edges that break rho_e are no plays and are left out.
    """
    g = bg.game

    def holds(f, e):
        return bool(ast.evaluate(f, edge_env(bg, strat.nodes[e[0]].state, strat.nodes[e[1]].state)))

    edges = [(i, t) for i, n in strat.nodes.items() for t in set(n.successors)]
    edges = [e for e in edges if holds(g.rho_e, e)]
    for goal in g.sys_goals:
        avoid = [e for e in edges if not holds(goal, e)]
        reach = {}
        for u in strat.nodes:
            seen, stack = {u}, [u]
            while stack:
                w = stack.pop()
                for a, b in avoid:
                    if a == w and b not in seen:
                        seen.add(b)
                        stack.append(b)
            reach[u] = seen
        on_cycle = [(a, b) for a, b in avoid if a in reach[b]]
        for anchor, _ in on_cycle:
            same = [e for e in on_cycle if e[0] in reach[anchor] and anchor in reach[e[0]]]
            if all(any(holds(je, e) for e in same) for je in g.env_goals):
                return True
    return False


CORRECT_ARBITERS = {
    "round-robin": (dict(), round_robin),
    "priority, client 1 fair": (dict(env_liveness=(Not(v("r1")),)), priority),
}


@settings(max_examples=80, deadline=None)
@given(st.sampled_from(sorted(CORRECT_ARBITERS)), st.data())
def test_random_mutations_of_a_correct_strategy(which, data):
    changes, step = CORRECT_ARBITERS[which]
    bg = arbiter_game(**changes)
    strat = arbiter_strategy(bg, step)
    assert verify_strategy(bg, strat).ok
    nid = data.draw(st.sampled_from(sorted(strat.nodes)))
    node = strat.nodes[nid]
    mutation = data.draw(st.sampled_from(["delete-edge", "redirect-edge", "flip-output",
                                          "flip-input"]))
    if mutation in ("delete-edge", "redirect-edge"):
        k = data.draw(st.integers(0, len(node.successors) - 1))
        removed = node.successors[k]
        if mutation == "delete-edge":
            replacement: tuple[int, ...] = ()
        else:
            replacement = (data.draw(st.sampled_from(sorted(strat.nodes))),)
        strat.nodes[nid] = replace(node, successors=node.successors[:k] + replacement
                                   + node.successors[k + 1:])
        move = strat.nodes[removed].state[:2]
        others = [strat.nodes[t].state[:2] for t in strat.nodes[nid].successors]
        # The removed edge was the only answer to a move rho_e allows: surely wrong.
        if move in brute_env_moves(bg, node.state) and move not in others:
            report = verify_strategy(bg, strat)
            assert problems_with(report, f"node {nid} ", "no successor for the environment move")
    else:
        bit = data.draw(st.sampled_from([2, 3] if mutation == "flip-output" else [0, 1]))
        state = list(node.state)
        state[bit] = 1 - state[bit]
        strat.nodes[nid] = replace(node, state=tuple(state))
    report = verify_strategy(bg, strat)
    liveness = [p for p in report.problems if p.startswith("a cycle avoids")]
    # The liveness verdict agrees with a reachability oracle ...
    assert bool(liveness) == bad_cycle_oracle(bg, strat), report.problems
    # ... and the other checks with brute force: they neither miss a defect nor cry wolf.
    others = [p for p in report.problems if p not in liveness]
    assert bool(others) == local_defect(bg, strat), report.problems


# ============================================================================ counterstrategies


def guarded_game(**changes) -> BitGame:
    """The system wants y infinitely often but may set y only when the environment sets x."""
    parts = dict(sys_safety=(Implies(v("y", True), v("x", True)),), sys_liveness=(v("y"),))
    parts.update(changes)
    return make_game(["x"], ["y"], **parts)


def never_x(bg: BitGame, **kw) -> Strategy:
    """The environment keeps x false: y must stay false."""
    return make_strategy(bg, {0: ((0, 0), [0]), 1: ((0, 1), [0])}, [0, 1],
                         kind="counterstrategy", **kw)


def test_correct_counterstrategy_passes():
    bg = guarded_game()
    report = verify_counterstrategy(bg, never_x(bg))
    assert report.ok, format_report(report)
    assert report.kind == "counterstrategy"
    assert verify(bg, never_x(bg)) == report
    assert format_report(report).startswith("counterstrategy: OK")


def test_counterstrategy_missing_initial_output_is_caught():
    bg = guarded_game()
    strat = never_x(bg)
    strat.initial = (0,)
    report = verify_counterstrategy(bg, strat)
    (problem,) = report.problems
    assert "no initial input x" in problem
    assert "lacks an initial node for the output {y=1}" in problem


def test_counterstrategy_robotics_needs_one_initial_node():
    bg = guarded_game(init_semantics=InitSemantics.ROBOTICS)
    strat = never_x(bg)
    strat.initial = (1,)
    assert verify_counterstrategy(bg, strat).ok
    strat.initial = ()
    assert problems_with(verify_counterstrategy(bg, strat), "no initial node satisfies")


def test_counterstrategy_initial_inputs_without_system_outputs():
    bg = guarded_game(sys_init=(Not(v("x")),))
    # For x = 1 no output satisfies theta_s: the environment wins at once.
    strat = make_strategy(bg, {}, [], kind="counterstrategy", meta={"initial_inputs": [1]})
    assert verify_counterstrategy(bg, strat).ok
    strat.meta["initial_inputs"] = [0]
    assert problems_with(verify_counterstrategy(bg, strat), "input {x=0} lacks an initial node")
    strat.meta.pop("initial_inputs")
    assert problems_with(verify_counterstrategy(bg, strat), "no initial node and no meta")
    strat.meta["initial_inputs"] = [1, 1]
    assert problems_with(verify_counterstrategy(bg, strat), "expected 1 values 0/1")


def test_counterstrategy_missing_reply_is_caught():
    bg = guarded_game()
    # The environment sets x: the system may answer y' = 0 or 1; only 0 is a successor.
    strat = make_strategy(bg, {0: ((1, 0), [0]), 1: ((1, 1), [0])}, [0, 1],
                          kind="counterstrategy")
    report = verify_counterstrategy(bg, strat)
    assert problems_with(report, "the system reply {y=1} allowed by sys_safety has no successor")


def test_counterstrategy_reply_violating_rho_s_is_caught():
    bg = guarded_game()
    strat = make_strategy(bg, {0: ((0, 0), [0, 1]), 1: ((0, 1), [0, 1])}, [0, 1],
                          kind="counterstrategy")
    report = verify_counterstrategy(bg, strat)
    assert problems_with(report, "edge 0 -> 1 violates sys_safety")
    # A cycle of system-illegal edges is no evidence against the environment's liveness.
    assert not problems_with(report, "a cycle")


def test_counterstrategy_move_violating_rho_e_is_caught():
    bg = guarded_game(env_safety=(Not(v("x", True)),), sys_liveness=(FALSE,))
    strat = make_strategy(bg, {0: ((0, 0), [2, 3]), 1: ((0, 1), [2, 3]), 2: ((1, 0), [2, 3]),
                               3: ((1, 1), [2, 3])}, [0, 1], kind="counterstrategy")
    report = verify_counterstrategy(bg, strat)
    assert problems_with(report, "edge 0 -> 2 violates env_safety")
    assert not problems_with(report, "a cycle")   # FALSE is never met: the cycles are fine


def test_counterstrategy_disagreeing_moves_are_caught():
    bg = guarded_game()
    strat = make_strategy(bg, {0: ((0, 0), [0, 1]), 1: ((1, 0), [0])}, [0],
                          kind="counterstrategy")
    report = verify_counterstrategy(bg, strat)
    assert problems_with(report, "disagree on the environment's move")


def dead_end_game() -> BitGame:
    """The system has no legal reply when the environment sets x; rho_e forbids x' after y."""
    return make_game(["x"], ["y"], env_safety=(Implies(v("y"), Not(v("x", True))),),
                     sys_safety=(Not(v("x", True)),), sys_liveness=(v("y"),))


def test_counterstrategy_dead_ends():
    bg = dead_end_game()
    nodes = {0: ((0, 0), []), 1: ((0, 1), [2, 3]), 2: ((0, 0), []), 3: ((0, 1), [2, 3])}
    meta = {"dead_end_moves": {0: [1], "2": [1]}}       # string keys, as JSON gives them
    # From y = 1 the environment may not set x; it plays x' = 0 and y = 1 recurs: no good.
    strat = make_strategy(bg, nodes, [0, 1], kind="counterstrategy", meta=meta)
    report = verify_counterstrategy(bg, strat)
    assert problems_with(report, "a cycle meets every system goal: nodes 3")
    assert not problems_with(report, "dead")
    # Starting only in y = 0 is not allowed (theta_s admits y = 1) ...
    strat = make_strategy(bg, {0: ((0, 0), [])}, [0], kind="counterstrategy", meta=meta)
    assert problems_with(verify_counterstrategy(bg, strat),
                         "lacks an initial node for the output {y=1}")
    # ... but with y = 0 forced initially, the dead end wins at once.
    bg = make_game(["x"], ["y"], sys_init=(Not(v("y")),), sys_safety=(Not(v("x", True)),))
    assert verify_counterstrategy(bg, strat).ok
    strat.meta = {}
    assert problems_with(verify_counterstrategy(bg, strat),
                         "node 0 {x=0, y=0} has no successors and meta['dead_end_moves']")
    strat.meta = {"dead_end_moves": {0: [0]}}
    assert problems_with(verify_counterstrategy(bg, strat), "the system may reply {y=0}")


def test_counterstrategy_with_stuck_environment_is_caught():
    bg = make_game(["x"], ["y"], sys_init=(v("y"), Not(v("x"))), env_safety=(Not(v("y")),))
    strat = make_strategy(bg, {0: ((0, 1), [])}, [0], kind="counterstrategy")
    report = verify_counterstrategy(bg, strat)
    assert problems_with(report, "the environment has no move allowed by env_safety at node 0")
    strat.meta = {"dead_end_moves": {0: [1]}}
    assert problems_with(verify_counterstrategy(bg, strat), "violates env_safety")


def test_counterstrategy_cycle_meeting_system_goals_is_caught():
    bg = guarded_game()
    # The environment always sets x: the system answers y and meets its goal.
    strat = make_strategy(bg, {0: ((1, 0), [0, 1]), 1: ((1, 1), [0, 1])}, [0, 1],
                          kind="counterstrategy", meta={"initial_inputs": [1]})
    report = verify_counterstrategy(bg, strat)
    (problem,) = report.problems
    assert problem.startswith("a cycle meets every system goal: nodes 0, 1")


def test_counterstrategy_cycle_avoiding_an_env_goal_is_caught():
    bg = guarded_game(env_liveness=(v("x"),))
    report = verify_counterstrategy(bg, never_x(bg))
    (problem,) = report.problems
    assert problem.startswith("a cycle avoids environment goal G1 (x): nodes 0")


def test_counterstrategy_transition_based_goals():
    """The environment must change x infinitely often (x ^ x'), the system y infinitely often
    (y ^ y') but may change y only while x stays.  Toggling x every step wins for the
    environment, and the verdict depends on evaluating both goals on edges."""
    bg = make_game(["x"], ["y"], env_liveness=(Xor(v("x"), v("x", True)),),
                   sys_safety=(Implies(Xor(v("x"), v("x", True)), Iff(v("y"), v("y", True))),),
                   sys_liveness=(Xor(v("y"), v("y", True)),))
    toggle = make_strategy(bg, {0: ((0, 0), [2]), 1: ((0, 1), [3]), 2: ((1, 0), [0]),
                                3: ((1, 1), [1])}, [0, 1], kind="counterstrategy")
    report = verify_counterstrategy(bg, toggle)
    assert report.ok, format_report(report)
    # Keeping x still lets the system change y and misses the environment's goal.
    still = make_strategy(bg, {0: ((0, 0), [0, 1]), 1: ((0, 1), [0, 1])}, [0, 1],
                          kind="counterstrategy")
    report = verify_counterstrategy(bg, still)
    assert problems_with(report, "a cycle avoids environment goal G1 (x ^ x')")
    assert problems_with(report, "a cycle meets every system goal")


def test_unknown_kind_raises():
    bg = make_game(["x"], ["y"])
    strat = make_strategy(bg, {}, [], kind="policy")
    with pytest.raises(StrategyError, match="unknown strategy kind"):
        verify(bg, strat)
