"""Compiled step predicates give the reference semantics' answers."""

from __future__ import annotations

import itertools

from hypothesis import given, settings
from hypothesis import strategies as st

import gamegen
from mrsynth.logic import ast
from mrsynth.logic import predicate
from mrsynth.logic.predicate import step_predicate

NAMES = ("a", "b", "c")
ATOMS = [(n, p) for n in NAMES for p in (False, True)]


def _cardinality(children):
    return st.one_of(children, st.lists(children, min_size=0, max_size=3).map(
        lambda a: st.sampled_from([ast.AtMostOne(tuple(a)), ast.ExactlyOne(tuple(a))])).flatmap(
        lambda s: s))


def _agree(f, pred) -> None:
    for bits in itertools.product((0, 1), repeat=2 * len(NAMES)):
        s, t = bits[:len(NAMES)], bits[len(NAMES):]
        env = {(n, False): bool(v) for n, v in zip(NAMES, s)}
        env.update({(n, True): bool(v) for n, v in zip(NAMES, t)})
        assert pred(s, t) is bool(ast.evaluate(f, env)), (ast.to_text(f), s, t)


@settings(max_examples=300, deadline=None)
@given(_cardinality(gamegen.formulas(ATOMS, [], max_leaves=10)))
def test_compiled_predicate_agrees_with_evaluate(f):
    _agree(f, step_predicate(f, NAMES))


def test_the_predicate_is_compiled_code_not_the_reference():
    """The fast path is taken for Boolean formulas (so the agreement test above tests it)."""
    f = ast.Xor(ast.Var("a"), ast.Var("c", primed=True))
    assert step_predicate(f, NAMES).__code__.co_filename == "<mrsynth formula>"


def test_untranslatable_or_huge_formulas_fall_back_to_the_reference(monkeypatch):
    comparison = ast.Compare("=", ast.IntVar("a"), ast.IntConst(1))
    assert step_predicate(comparison, NAMES).__code__.co_filename != "<mrsynth formula>"
    unknown = ast.Var("z")
    assert step_predicate(ast.Or((unknown, ast.TRUE)), NAMES).__code__.co_filename != \
        "<mrsynth formula>"
    monkeypatch.setattr(predicate, "MAX_TEXT", 40)
    big = ast.And(tuple(ast.Var(n, p) for n, p in ATOMS))
    pred = step_predicate(big, NAMES)
    assert pred.__code__.co_filename != "<mrsynth formula>"
    _agree(big, pred)


def test_deep_formulas_compile_or_fall_back_with_the_same_answers():
    f = ast.Var("a")
    for k in range(100):  # more parentheses than Python's parser nests
        f = ast.Not(ast.Or((f, ast.Var(NAMES[k % 3], primed=k % 2 == 1))))
    _agree(f, step_predicate(f, NAMES))
