"""PartRestriction: a conjunction restricted to a state cluster by cluster is the BDD of the
conjunction restricted to it, for random conjuncts over current and next bits, every state."""

from __future__ import annotations

import itertools

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

dd_cudd = pytest.importorskip("dd.cudd")

from mrsynth.solvers.restriction import PartRestriction  # noqa: E402

CURRENT = ["a", "b", "c", "d"]
NEXT = ["a'", "b'", "c'"]
NAMES = CURRENT + NEXT


def _expr(draw, depth: int) -> str:
    if depth == 0 or draw(st.booleans()):
        return draw(st.sampled_from(NAMES + ["TRUE", "FALSE"]))
    op = draw(st.sampled_from(["&", "|", "^", "->"]))
    left, right = _expr(draw, depth - 1), _expr(draw, depth - 1)
    neg = "!" if draw(st.booleans()) else ""
    return f"{neg}(({left}) {op} ({right}))"


@st.composite
def conjuncts(draw):
    return [_expr(draw, 3) for _ in range(draw(st.integers(0, 6)))]


@settings(max_examples=80, deadline=None)
@given(conjuncts())
def test_restriction_equals_the_conjunction_restricted(texts):
    bdd = dd_cudd.BDD()
    bdd.declare(*NAMES)
    parts = [bdd.add_expr(t) for t in texts]
    whole = bdd.true
    for p in parts:
        whole &= p
    r = PartRestriction(bdd, parts, {n: k for k, n in enumerate(CURRENT)})
    # every state twice: the second time from the caches
    for _ in range(2):
        for state in itertools.product((0, 1), repeat=len(CURRENT)):
            values = {n: bool(v) for n, v in zip(CURRENT, state)}
            assert r.at(state) == bdd.let(values, whole), (texts, state)


def test_clusters_merge_into_the_widest_that_reads_their_bits():
    bdd = dd_cudd.BDD()
    bdd.declare(*NAMES)
    parts = [bdd.add_expr(t) for t in ("a -> a'", "(a & b) -> b'", "a' | b'", "c -> !c'")]
    r = PartRestriction(bdd, parts, {n: k for k, n in enumerate(CURRENT)})
    # {a} joins {a, b}; "a' | b'" reads no current bit (kept apart, conjoined always); {c} alone
    assert len(r) == 2
    assert r.at((1, 0, 1, 0)) == bdd.add_expr("a' & !c'")
