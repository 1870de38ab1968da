"""The verifier's compiled formulas (mrsynth.verifier.compiled) against the reference semantics.

The compiled evaluation agrees with :func:`mrsynth.logic.ast.evaluate` on random formulas and
assignments, its listing of a node's moves with the Kleene search of
:mod:`mrsynth.verifier.three_valued`; the verifier reaches the same verdicts, and refuses the same
broken strategies, with moves listed from compiled formulas as with the Kleene search; and the
verifier's code shares nothing with the solvers'.
"""

from __future__ import annotations

import itertools
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import gamegen
import test_layout
import test_verify
from mrsynth.errors import SpecError
from mrsynth.game.bits import bit_blast
from mrsynth.logic import ast
from mrsynth.solvers import synthesize
from mrsynth.verifier import checker, compiled as compiled_module, verify
from mrsynth.verifier.compiled import Listing, assignment_at, compile_formula, index_of
from mrsynth.verifier.three_valued import allowed_assignments

KEYS = [("a", False), ("b", False), ("c", False), ("a", True), ("b", True), ("d", True)]


def _formulas():
    """Random bit-level formulas over KEYS, with the cardinality nodes too."""
    leaf = st.one_of(st.sampled_from([ast.Var(n, p) for n, p in KEYS]),
                     st.sampled_from([ast.TRUE, ast.FALSE]))

    def extend(children):
        lists = st.lists(children, min_size=0, max_size=4).map(tuple)
        return st.one_of(
            children.map(ast.Not),
            lists.map(ast.And), lists.map(ast.Or),
            lists.map(ast.AtMostOne), lists.map(ast.ExactlyOne),
            st.tuples(children, children).map(lambda p: ast.Implies(*p)),
            st.tuples(children, children).map(lambda p: ast.Iff(*p)),
            st.tuples(children, children).map(lambda p: ast.Xor(*p)),
        )

    return st.recursive(leaf, extend, max_leaves=12)


@settings(max_examples=300, deadline=None)
@given(_formulas())
def test_compiled_agrees_with_the_reference_on_every_assignment(f):
    """All 64 assignments of KEYS at once (as columns) and one at a time (as scalars)."""
    compiled = compile_formula(f)
    rows = list(itertools.product([False, True], repeat=len(KEYS)))
    expected = [bool(ast.evaluate(f, dict(zip(KEYS, row)))) for row in rows]
    columns = {k: np.array([row[i] for row in rows]) for i, k in enumerate(KEYS)}
    assert compiled.on_columns(columns, len(rows)).tolist() == expected
    for row, want in zip(rows[::7], expected[::7]):
        assert bool(compiled(dict(zip(KEYS, row)))) is want


@settings(max_examples=300, deadline=None)
@given(_formulas(), st.lists(st.booleans(), min_size=len(KEYS), max_size=len(KEYS)),
       st.sets(st.integers(0, len(KEYS) - 1)),
       st.sets(st.tuples(*[st.booleans()] * 3), max_size=4))
def test_listed_moves_are_those_of_the_kleene_search(f, values, free_at, excluded):
    """The assignments of the free keys that satisfy ``f`` (a gap list of the checks), listed from
    the compiled formula, are those :func:`allowed_assignments` enumerates."""
    free = [KEYS[i] for i in sorted(free_at)]
    fixed = {k: v for i, (k, v) in enumerate(zip(KEYS, values)) if i not in free_at}
    compiled = compile_formula(f)
    listed = [assignment_at(i, free) for i in compiled.allowed(fixed, free).tolist()]
    reference = list(allowed_assignments(f, fixed, free))
    assert sorted(map(sorted, map(dict.items, listed))) == \
        sorted(map(sorted, map(dict.items, reference)))
    assert all(index_of([d[k] for k in free]) == compiled.allowed(fixed, free).tolist()[n]
               for n, d in enumerate(listed))
    # excluded assignments, as the move checks pass them, are skipped alike
    exclude = [t[: len(free)] for t in excluded if len(free) == 3]
    bits = checker.Checker.__new__(checker.Checker)
    bits.compiled, bits.listed, bits.max_listed_bits = {}, {}, 16
    bits.listings, bits.listing_pieces = {}, True
    ours = [tuple(d[k] for k in free) for d in bits._gaps(f, fixed, free, exclude)]
    theirs = [tuple(d[k] for k in free)
              for d in allowed_assignments(f, fixed, free, exclude=exclude)]
    assert sorted(ours) == sorted(theirs)


@settings(max_examples=300, deadline=None)
@given(_formulas(), st.lists(st.lists(st.booleans(), min_size=len(KEYS), max_size=len(KEYS)),
                             min_size=1, max_size=4),
       st.sets(st.integers(0, len(KEYS) - 1)), st.integers(0, 3))
def test_listing_by_pieces_is_the_whole_formulas(f, rows, free_at, leaf_reads):
    """A :class:`Listing` (the formula cut into pieces of at most ``leaf_reads`` fixed bits,
    their values kept) lists the same assignments as the whole compiled formula, for several
    fixed assignments in turn (the kept values of the earlier ones reused)."""
    free = [KEYS[i] for i in sorted(free_at)]
    listing = Listing(f, free, leaf_reads)
    whole = compile_formula(f)
    for values in rows + rows[:1]:
        fixed = {k: v for i, (k, v) in enumerate(zip(KEYS, values)) if i not in free_at}
        assert listing.allowed(fixed).tolist() == whole.allowed(fixed, free).tolist()


def test_listing_names_missing_bits():
    f = ast.And((ast.Var("a"), ast.Var("b", True)))
    with pytest.raises(SpecError, match="neither fixed nor free"):
        Listing(f, [("b", True)]).allowed({})
    with pytest.raises(ValueError):
        Listing(f, [(f"x{k}", True) for k in range(17)])


def test_compiled_refuses_non_boolean_formulas():
    with pytest.raises(SpecError):
        compile_formula(ast.Compare("=", ast.IntVar("n"), ast.IntConst(1)))


def test_wide_formulas_compile():
    """A conjunction of thousands of literals (as bit-blasted safety formulas are) compiles
    without nesting the generated code."""
    f = ast.And(tuple(ast.Var(f"x{k}") for k in range(5000)))
    compiled = compile_formula(f)
    assert bool(compiled({k: True for k in compiled.keys}))
    assert not bool(compiled({**{k: True for k in compiled.keys}, ("x4999", False): False}))


@pytest.fixture(params=["listed", "whole", "pieces", "kleene"])
def move_listing(request, monkeypatch):
    """Each test below four times: moves listed from compiled formulas by pieces (the default),
    by the whole formula, by pieces cut at every connective that reads a fixed bit, and by the
    Kleene search."""
    if request.param == "kleene":
        monkeypatch.setattr(checker, "MAX_LISTED_BITS", -1)
    elif request.param == "whole":
        monkeypatch.setattr(checker, "LISTING_PIECES", False)
    elif request.param == "pieces":
        monkeypatch.setattr(compiled_module, "LEAF_READS", 0)
    return request.param


# every test of the verifier's suite (the broken strategies it must refuse included, and the
# random mutations of correct strategies), run again with both ways of listing moves; the tests of
# three_valued itself do not depend on it
_VERIFY_TESTS = sorted(name for name in dir(test_verify) if name.startswith("test_")
                       and not name.startswith(("test_evaluate3", "test_allowed_assignments")))


@pytest.mark.parametrize("name", _VERIFY_TESTS)
def test_verify_suite_under_both_listings(name, move_listing):
    getattr(test_verify, name)()


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                 HealthCheck.function_scoped_fixture])
@given(gamegen.games())
def test_same_verdicts_with_both_listings(monkeypatch, game):
    """On random games, the strategy or counterstrategy and a copy with one successor dropped:
    the same verdict and the same kinds of problems both ways."""
    bitgame = bit_blast(game)
    result = synthesize(bitgame, "explicit", minimize=False)
    controller = result.strategy if result.realizable else result.counterstrategy
    candidates = [controller]
    nodes = [n for n in controller.nodes.values() if n.successors]
    if nodes:
        node = nodes[0]
        broken = dict(controller.nodes)
        broken[node.id] = replace(node, successors=node.successors[1:])
        candidates.append(replace(controller, nodes=broken))
    for candidate in candidates:
        listed = verify(bitgame, candidate)
        with monkeypatch.context() as m:
            m.setattr(checker, "MAX_LISTED_BITS", -1)
            kleene = verify(bitgame, candidate)
        with monkeypatch.context() as m:
            m.setattr(compiled_module, "LEAF_READS", 0)
            pieces = verify(bitgame, candidate)
        assert (listed.ok, listed.checked, len(listed.problems)) == \
            (kleene.ok, kleene.checked, len(kleene.problems)) == \
            (pieces.ok, pieces.checked, len(pieces.problems))
    assert verify(bitgame, controller).ok


def test_verifier_shares_no_code_with_the_solvers():
    """No module of mrsynth.verifier imports mrsynth.solvers or the solvers' compiled
    predicates (mrsynth.logic.predicate), directly or through another module."""
    mods = test_layout.modules()
    edges: dict[str, set[str]] = {}
    for importer, imported, _, _ in test_layout.import_edges(mods):
        edges.setdefault(importer, set()).add(imported)
    seen, stack = set(), [m for m in mods if m.startswith("mrsynth.verifier")]
    while stack:
        m = stack.pop()
        if m in seen:
            continue
        seen.add(m)
        stack.extend(edges.get(m, ()))
    assert not {m for m in seen if m.startswith("mrsynth.solvers")
                or m == "mrsynth.logic.predicate"}


@pytest.mark.parametrize("leaf_reads", [0, compiled_module.LEAF_READS])
def test_pieces_refuse_every_missing_move(monkeypatch, leaf_reads):
    """Example 1 interleaved (env_safety a conjunction with a cardinality constraint, cut into
    pieces): the strategy with any one environment move dropped at a node is
    refused for that move, however the formula is cut (one node: each verification takes about
    a second)."""
    from pathlib import Path

    from mrsynth.spec.loading import LoadOptions, load_bitgame

    monkeypatch.setattr(compiled_module, "LEAF_READS", leaf_reads)
    path = Path(__file__).resolve().parent.parent / "examples" / "example1.yaml"
    bitgame = load_bitgame(path, LoadOptions(motion="interleaved"))
    strategy = synthesize(bitgame, "bdd", reply="canonical", minimize=False).strategy
    assert verify(bitgame, strategy).ok
    nodes = [n for n in strategy.nodes.values() if len(n.successors) > 1][1::211][:1]
    assert nodes
    for node in nodes:
        for k in range(len(node.successors)):
            broken = dict(strategy.nodes)
            broken[node.id] = replace(node, successors=node.successors[:k]
                                      + node.successors[k + 1:])
            report = verify(bitgame, replace(strategy, nodes=broken))
            assert not report.ok
            assert any(f"node {node.id} " in p and "no successor for the environment move" in p
                       for p in report.problems), report.problems
