"""Writers of slugs' input formats: what they write reads back to the same game.

Round trips are checked on games built by hand (and on random formulas): the same variables,
the same bits after :func:`~mrsynth.game.bits.bit_blast`, and every formula equivalent to the
original, by evaluating both with :func:`~mrsynth.logic.ast.evaluate` on every assignment of the
bits (or values) they mention.
"""

from __future__ import annotations

import itertools
from dataclasses import replace
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mrsynth.errors import SpecError, UnsupportedError
from mrsynth.interop import (read_slugsin, read_structuredslugs, to_slugsin, to_structuredslugs, write_slugsin, write_structuredslugs)
from mrsynth.interop.sections import SECTIONS
from mrsynth.logic import ast
from mrsynth.logic.ast import (Add, And, AtMostOne, Compare, Const, ExactlyOne, Iff, Implies,
                              IntConst, IntVar, Not, Or, Var, Xor)
from mrsynth.game.bits import bit_blast
from mrsynth.game.game import Domain, Game, InitSemantics, Variable

DATA = Path(__file__).parent / "data" / "slugs"
PARTS = ("env_init", "sys_init", "env_safety", "sys_safety", "env_liveness", "sys_liveness")
TRUE, FALSE = Const(True), Const(False)


def v(name: str, primed: bool = False) -> Var:
    return Var(name, primed)


def n(name: str, primed: bool = False) -> IntVar:
    return IntVar(name, primed)


def eq(term, value: int) -> Compare:
    return Compare("=", term, IntConst(value))


# ============================================================================ equivalence


def assert_equivalent(f: ast.Formula, g: ast.Formula, domains: dict | None = None) -> None:
    """``f`` and ``g`` agree on every assignment of the variables they mention.

    ``domains`` maps an integer variable to its values; every other variable is Boolean.
    """
    domains = domains or {}
    keys = sorted(ast.variables(f) | ast.variables(g))
    values = [domains.get(name, (False, True)) for name, _ in keys]
    for combo in itertools.product(*values):
        env = dict(zip(keys, combo))
        assert ast.evaluate(f, env) == ast.evaluate(g, env), (ast.to_text(f), ast.to_text(g), env)


def assert_same_game(original: Game, back: Game) -> None:
    """Same variables and semantics, and part by part equivalent formulas at the bit level."""
    assert back.inputs == original.inputs and back.outputs == original.outputs
    assert back.init_semantics is original.init_semantics
    assert back.name == original.name
    bits_a, bits_b = bit_blast(original), bit_blast(back)
    assert bits_a.state_bits == bits_b.state_bits
    domains = {v.name: v.domain.values() for v in original.variables if v.domain is not None}
    for part in PARTS:
        fa, fb = getattr(original, part), getattr(back, part)
        assert len(fa) == len(fb), part
        for x, y in zip(fa, fb):
            assert_equivalent(x, y, domains)
        ba, bb = getattr(bits_a.game, part), getattr(bits_b.game, part)
        assert len(ba) == len(bb), part
        for x, y in zip(ba, bb):
            assert_equivalent(x, y)


def assert_same_bit_game(bitgame, back: Game) -> None:
    game = bitgame.game if hasattr(bitgame, "game") else bitgame
    assert back.inputs == game.inputs and back.outputs == game.outputs
    assert back.init_semantics is game.init_semantics
    for part in PARTS:
        fa, fb = getattr(game, part), getattr(back, part)
        assert len(fa) == len(fb), part
        for x, y in zip(fa, fb):
            assert_equivalent(x, y)


# ============================================================================ games by hand

BOOLEAN_GAME = Game(
    inputs=(Variable("a", "env"), Variable("b", "env")),
    outputs=(Variable("p", "sys"), Variable("q", "sys"), Variable("r", "sys")),
    env_init=(Not(v("a")), TRUE),
    sys_init=(ExactlyOne((v("p"), v("q"), v("r"))),),
    env_safety=(Implies(Implies(v("a"), v("b")), v("a", True)),
                Iff(Xor(v("a"), v("b", True)), Or((v("p"), FALSE)))),
    sys_safety=(AtMostOne((v("p", True), v("q", True), And((v("p"), v("a", True))))),
                Implies(v("a", True), Implies(v("p", True), v("q", True))),
                Xor(Xor(v("p", True), v("q", True)), v("r", True)),
                Iff(Iff(v("a"), v("b", True)), v("p", True)),
                Not(Not(v("q", True))),
                Or((And((v("a"), v("b"))), Xor(v("p"), Or((v("q"), v("r", True))))))),
    env_liveness=(Or((v("a"), Not(v("b")))),),
    sys_liveness=(And((v("p"), v("q", True))), ExactlyOne((v("p"),)), AtMostOne(())),
    name="booleans",
)

INTEGER_GAME = Game(
    inputs=(Variable("x", "env", Domain(0, 2)), Variable("e", "env")),
    outputs=(Variable("loc", "sys", Domain(0, 3, ("r1", "r2", "r3", "r4"))),
             Variable("k", "sys", Domain(2, 6))),
    env_init=(eq(n("x"), 0),),
    sys_init=(eq(n("loc"), 1), Compare(">=", n("k"), IntConst(3))),
    env_safety=(Or((Compare("!=", n("x", True), n("x")), v("e"))),
                Compare("<=", Add(n("x", True), IntConst(1)), IntConst(3))),
    sys_safety=(Implies(v("e", True), Compare("=", n("loc", True), n("x", True))),
                Or((Compare("<", Add(n("k", True), n("x", True)), Add(n("k"), IntConst(2))),
                    Compare(">", n("k"), IntConst(5)))),
                ExactlyOne((eq(n("loc", True), 0), eq(n("loc", True), 3), v("e", True)))),
    env_liveness=(v("e"),),
    sys_liveness=(eq(n("loc"), 3), Compare("=", Add(n("loc"), n("k")), IntConst(7))),
    init_semantics=InitSemantics.ROBOTICS,
    name="integers",
)


@pytest.mark.parametrize("game", [BOOLEAN_GAME, INTEGER_GAME], ids=lambda g: g.name)
def test_structuredslugs_round_trip(game):
    text = write_structuredslugs(game)
    assert_same_game(game, read_structuredslugs(text))


@pytest.mark.parametrize("game", [BOOLEAN_GAME, INTEGER_GAME], ids=lambda g: g.name)
@pytest.mark.parametrize("encoding", ["binary", "onehot"])
def test_slugsin_round_trip(game, encoding):
    bitgame = bit_blast(game, encoding)
    back = read_slugsin(write_slugsin(bitgame))
    assert_same_bit_game(bitgame, back)
    assert len(back.variables) == len(bitgame.state_bits)
    assert back.name == game.name


def test_written_structuredslugs_is_for_slugs():
    text = write_structuredslugs(INTEGER_GAME)
    lines = text.splitlines()
    first = next(k for k, line in enumerate(lines) if line.startswith("["))
    # no comment inside a section (slugs' translator mistakes one in [INPUT] for a variable)
    assert not any(line.lstrip().startswith("#") for line in lines[first:])
    assert all(line.startswith("#") or not line for line in lines[:first])
    assert "x: 0...2" in lines and "loc: 0...3" in lines and "k: 2...6" in lines
    # labels are written as integer values, and kept in a comment slugs skips
    assert '# mrsynth: labels loc ["r1", "r2", "r3", "r4"]' in lines
    assert "r1" not in "\n".join(lines[first:])
    # no cardinality operators and no mrsynth-only syntax
    body = "\n".join(lines[first:])
    for word in ("atmostone", "exactlyone", "next(", "true", "false"):
        assert word not in body
    assert [line for line in lines if line.startswith("[")] == list(SECTIONS)


def test_written_slugsin_uses_slugs_bit_names():
    game = read_structuredslugs(DATA / "integers.structuredslugs")
    text = write_slugsin(bit_blast(game))
    assert "[INPUT]\nd@0.0.2\nd@1\n" in text
    assert "[OUTPUT]\nc@0.0.5\nc@1\nc@2\nfull\n" in text


def test_cardinality_is_expanded_into_plain_operators():
    args = (v("a"), v("b"), And((v("c"), v("a", True))), v("d"))
    for f in (AtMostOne(args), ExactlyOne(args), AtMostOne(args[:1]), ExactlyOne(args[:1]),
              AtMostOne(()), ExactlyOne(())):
        infix = to_structuredslugs(f)
        assert "one" not in infix
        text = "[INPUT]\na\nb\nc\nd\n[SYS_LIVENESS]\n"
        (back,) = read_structuredslugs(text + infix + "\n").sys_liveness
        assert_equivalent(f, back)
        (back,) = read_slugsin(text + to_slugsin(f) + "\n").sys_liveness
        assert_equivalent(f, back)


def test_slugsin_shares_repeated_subformulas_in_a_buffer():
    shared = Or((v("a"), And((v("b"), v("c", True)))))
    f = And((Implies(shared, v("d")), Iff(shared, Not(v("d"))), Xor(v("a"), shared)))
    text = to_slugsin(f)
    assert text.startswith("$ 2 ")
    assert text.count("c'") == 1
    (back,) = read_slugsin("[INPUT]\na\nb\nc\nd\n[SYS_TRANS]\n" + text + "\n").sys_safety
    assert_equivalent(f, back)
    assert "$" not in to_slugsin(And((v("a"), Not(v("a")), v("a"))))


def test_slugsin_sequential_counter_is_linear():
    args = tuple(And((v(f"a{k}"), v(f"b{k}"))) for k in range(40))
    text = to_slugsin(ExactlyOne(args))
    assert len(text.split()) < 40 * 20


@pytest.mark.parametrize("path", sorted(DATA.glob("*.structuredslugs")), ids=lambda p: p.name)
def test_structuredslugs_data_files_round_trip(path):
    game = read_structuredslugs(path)
    back = read_structuredslugs(write_structuredslugs(game))
    assert_same_game(game, back)


@pytest.mark.parametrize("path", sorted(DATA.glob("*.s*")), ids=lambda p: p.name)
def test_data_files_round_trip_through_slugsin(path):
    game = read_structuredslugs(path) if path.suffix == ".structuredslugs" else read_slugsin(path)
    bitgame = bit_blast(game)
    assert_same_bit_game(bitgame, read_slugsin(write_slugsin(bitgame)))


# ============================================================================ writer errors


def test_negative_numbers_are_refused():
    game = Game(inputs=(Variable("x", "env", Domain(-1, 2)),), outputs=())
    with pytest.raises(UnsupportedError, match="negative"):
        write_structuredslugs(game)
    game = Game(inputs=(Variable("x", "env", Domain(0, 2)),), outputs=(),
                env_init=(Compare(">", n("x"), IntConst(-1)),))
    with pytest.raises(UnsupportedError, match="negative"):
        write_structuredslugs(game)


@pytest.mark.parametrize("name", ["X", "next", "TRUE", "a-b", "x@1", "1a", "a b"])
def test_structuredslugs_names_must_be_slugs_words(name):
    with pytest.raises(SpecError, match="cannot be written"):
        write_structuredslugs(Game(inputs=(Variable(name, "env"),), outputs=()))


@pytest.mark.parametrize("name", ["0", "&", "?", "a b", "#a", "[a", "a'"])
def test_slugsin_names_must_be_slugs_tokens(name):
    with pytest.raises(SpecError, match="cannot be written"):
        write_slugsin(Game(inputs=(Variable(name, "env"),), outputs=()))


def test_writers_check_their_argument():
    with pytest.raises(TypeError):
        write_structuredslugs(bit_blast(BOOLEAN_GAME))
    with pytest.raises(SpecError, match="bit-level"):
        write_slugsin(INTEGER_GAME)
    with pytest.raises(TypeError):
        write_slugsin("not a game")
    with pytest.raises(SpecError):
        write_structuredslugs(replace(BOOLEAN_GAME, env_init=(v("p"),)))   # does not validate


# ============================================================================ random formulas

BOOL_ATOMS = [v(name, primed) for name in ("a", "b", "g") for primed in (False, True)]
INT_ATOMS = [n(name, primed) for name in ("x", "y") for primed in (False, True)]
DOMAINS = {"x": range(0, 3), "y": range(1, 4)}
RANDOM_HEAD = "[INPUT]\na\nb\nx: 0...2\n[OUTPUT]\ng\ny: 1...3\n[SYS_TRANS]\n"

terms = st.recursive(
    st.sampled_from(INT_ATOMS) | st.integers(0, 4).map(IntConst),
    lambda t: st.tuples(t, t).map(lambda p: Add(*p)), max_leaves=3)
comparisons = st.builds(Compare, st.sampled_from(sorted(ast.COMPARISONS)), terms, terms)


def formulas(atoms):
    return st.recursive(atoms, lambda f: st.one_of(
        f.map(Not),
        st.lists(f, min_size=2, max_size=3).map(lambda xs: And(tuple(xs))),
        st.lists(f, min_size=2, max_size=3).map(lambda xs: Or(tuple(xs))),
        st.tuples(f, f).map(lambda p: Xor(*p)),
        st.tuples(f, f).map(lambda p: Implies(*p)),
        st.tuples(f, f).map(lambda p: Iff(*p)),
        st.lists(f, max_size=3).map(lambda xs: AtMostOne(tuple(xs))),
        st.lists(f, max_size=3).map(lambda xs: ExactlyOne(tuple(xs))),
    ), max_leaves=6)


BOOL_FORMULAS = formulas(st.sampled_from(BOOL_ATOMS + [TRUE, FALSE]))
MIXED_FORMULAS = formulas(st.sampled_from(BOOL_ATOMS + [TRUE, FALSE]) | comparisons)


@settings(max_examples=80, deadline=None)
@given(MIXED_FORMULAS)
def test_random_formulas_round_trip_through_structuredslugs(f):
    (back,) = read_structuredslugs(RANDOM_HEAD + to_structuredslugs(f) + "\n").sys_safety
    assert_equivalent(f, back, DOMAINS)


@settings(max_examples=80, deadline=None)
@given(BOOL_FORMULAS)
def test_random_formulas_round_trip_through_slugsin(f):
    (back,) = read_slugsin("[INPUT]\na\nb\n[OUTPUT]\ng\n[SYS_TRANS]\n" + to_slugsin(f) + "\n") \
        .sys_safety
    assert_equivalent(f, back)


# ============================================================================ the examples

EXAMPLES = sorted((Path(__file__).parent.parent / "examples").glob("*.yaml"))


def assert_agree_on_samples(f: ast.Formula, g: ast.Formula, rng, samples: int = 300) -> None:
    keys = sorted(ast.variables(f) | ast.variables(g))
    for _ in range(samples):
        env = {key: rng.random() < 0.5 for key in keys}
        assert ast.evaluate(f, env) == ast.evaluate(g, env), env


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.name)
def test_encoded_examples_round_trip(path):
    import random

    from mrsynth.spec.loading import load_bitgame

    bitgame = load_bitgame(path)
    game = bitgame.source
    back = read_structuredslugs(write_structuredslugs(game))
    assert back.inputs == game.inputs and back.outputs == game.outputs
    again = bit_blast(back)
    assert again.state_bits == bitgame.state_bits
    bits_back = read_slugsin(write_slugsin(bitgame))
    assert bits_back.inputs == bitgame.game.inputs and bits_back.outputs == bitgame.game.outputs
    rng = random.Random(2014)
    for part in PARTS:
        original = getattr(bitgame.game, part)
        for other in (getattr(again.game, part), getattr(bits_back, part)):
            assert len(other) == len(original), part
            for f, g in zip(original, other):
                assert_agree_on_samples(f, g, rng)
