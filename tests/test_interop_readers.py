"""Readers of slugs' input formats: structure of what they read, and located errors.

The data files under ``tests/data/slugs`` cover every operator and section; each states its
expected realizability at the top (checked against the solvers in
``test_interop_realizability.py``).  Every file under ``tests/data/slugs/malformed`` states on its
first line the error it must raise and where: ``# error: <class> <line>:<column>``.
"""

from __future__ import annotations

import itertools
import re
from pathlib import Path

import pytest

from mrsynth import errors
from mrsynth.errors import SpecError, UnsupportedError
from mrsynth.interop import read_slugsin, read_structuredslugs
from mrsynth.spec.formats import read_game_file
from mrsynth.logic import ast
from mrsynth.logic.ast import (And, Add, Compare, Const, Iff, Implies, IntConst, IntVar, Not, Or,
                              Var, Xor)
from mrsynth.game.game import Domain, InitSemantics, Variable

DATA = Path(__file__).parent / "data" / "slugs"
SPEC_FILES = sorted(p for p in DATA.iterdir() if p.suffix in (".structuredslugs", ".slugsin"))
MALFORMED = sorted((DATA / "malformed").iterdir())
TRUE, FALSE = Const(True), Const(False)


def v(name: str, primed: bool = False) -> Var:
    return Var(name, primed)


def n(name: str, primed: bool = False) -> IntVar:
    return IntVar(name, primed)


def game_text(body: str, inputs: str = "a\nb\nc\nx: 0...3\ny: 1...6") -> str:
    return f"[INPUT]\n{inputs}\n[OUTPUT]\ng\n[SYS_TRANS]\n{body}\n"


def one_formula(body: str) -> ast.Formula:
    """The single [SYS_TRANS] formula of a small structuredslugs text."""
    (f,) = read_structuredslugs(game_text(body)).sys_safety
    return f


def truth_table(f: ast.Formula, domains: dict[str, range | None]) -> list:
    keys = sorted(ast.variables(f))
    values = [domains[name] or (False, True) for name, _ in keys]
    return [ast.evaluate(f, dict(zip(keys, combo))) for combo in itertools.product(*values)]


# ============================================================================ data files


def test_every_data_file_states_its_expected_answer():
    assert SPEC_FILES, "no data files"
    for path in SPEC_FILES:
        assert re.search(r"^# expected: (REALIZABLE|UNREALIZABLE)$", path.read_text(), re.M), path


@pytest.mark.parametrize("path", SPEC_FILES, ids=lambda p: p.name)
def test_data_files_read_and_validate(path):
    game = read_game_file(path)
    assert game.validate() is game
    assert game.init_semantics is InitSemantics.FORALL_EXISTS
    assert game.name == path.stem
    assert game.meta["file"] == str(path)


def test_boolean_operators_structure():
    g = read_structuredslugs(DATA / "boolean_operators.structuredslugs")
    assert g.inputs == (Variable("r", "env"), Variable("s", "env"))
    assert g.outputs == (Variable("g", "sys"), Variable("h", "sys"))
    r, s, gg, h = v("r"), v("s"), v("g"), v("h")
    r1, s1, g1, h1 = v("r", True), v("s", True), v("g", True), v("h", True)
    assert g.env_init == (Not(r), Not(s))
    assert g.sys_init == (And((Not(gg), Not(h))),)
    assert g.env_safety == (Not(And((r1, s1))), Implies(TRUE, Implies(s1, Not(r1))))
    assert g.sys_safety == (
        Iff(g1, r1),
        Iff(h1, Xor(s1, g1)),
        Or((g1, h1, FALSE, Not(Or((r1, s1))))),
        Implies(g1, r1),
        Or((Not(r1), g1)),          # the prefix-notation line
    )
    assert g.env_liveness == (r,)
    assert g.sys_liveness == (gg, Or((h, And((Not(h), TRUE)))))


def test_integers_structure():
    g = read_structuredslugs(DATA / "integers.structuredslugs")
    assert g.inputs == (Variable("d", "env", Domain(0, 2)),)
    assert g.outputs == (Variable("c", "sys", Domain(0, 5)), Variable("full", "sys"))
    c, c1, d1 = n("c"), n("c", True), n("d", True)
    assert g.env_init == (Compare("=", n("d"), IntConst(0)),)
    assert g.env_safety == (Compare(">=", d1, IntConst(0)), Compare("<", d1, IntConst(3)))
    assert g.sys_safety[:4] == (
        Implies(Compare("<=", Add(c, d1), IntConst(5)), Compare("=", c1, Add(c, d1))),
        Implies(Compare(">", Add(c, d1), IntConst(5)), Compare("=", c1, IntConst(0))),
        Iff(v("full", True), Compare(">=", c1, IntConst(4))),
        Or((Compare("!=", c1, IntConst(5)), v("full", True))),
    )
    # | c@0.0.5' ! c@0.0.5' names slugs' bit 0 of c: a tautology over c's values
    assert all(truth_table(g.sys_safety[4], {"c": range(0, 6)}))
    assert g.env_liveness == (Compare("=", n("d"), IntConst(2)),)


def test_slugsin_boolean_operators_structure():
    g = read_slugsin(DATA / "boolean_operators.slugsin")
    r1, s1, g1, h1 = v("r", True), v("s", True), v("g", True), v("h", True)
    assert g.sys_init == (And((Not(v("g")), Not(v("h")))),)
    assert g.env_safety[0] == Not(And((r1, s1)))
    assert g.sys_safety == (
        Not(Xor(g1, r1)),
        Not(Xor(h1, Xor(s1, g1))),       # $ 2 ^ s' g' ! ^ h' ? 0
        Or((g1, h1, FALSE, Not(Or((r1, s1))))),
        Or((FALSE, TRUE)),
    )
    assert g.sys_liveness == (v("g"), Or((v("h"), Not(v("h")))))


def test_slugsin_variables_are_bits_and_inputs_come_first():
    g = read_slugsin(DATA / "integer_bits.slugsin")
    assert [x.name for x in g.inputs] == ["x@0.0.2", "x@1"]
    assert [x.name for x in g.outputs] == ["y@0.0.2", "y@1"]
    assert all(x.is_bool for x in g.variables)
    assert len(g.env_init) == len(g.sys_init) == len(g.env_safety) == 1
    assert len(g.sys_safety) == 2


# ============================================================================ operators


@pytest.mark.parametrize("text, expected", [
    ("!a", Not(v("a"))),
    ("~a", Not(v("a"))),
    ("a & b", And((v("a"), v("b")))),
    ("a && b", And((v("a"), v("b")))),
    ("a /\\ b", And((v("a"), v("b")))),
    ("a | b", Or((v("a"), v("b")))),
    ("a || b", Or((v("a"), v("b")))),
    ("a \\/ b", Or((v("a"), v("b")))),
    ("a ^ b", Xor(v("a"), v("b"))),
    ("a -> b", Implies(v("a"), v("b"))),
    ("a --> b", Implies(v("a"), v("b"))),
    ("a <-> b", Iff(v("a"), v("b"))),
    ("a <--> b", Iff(v("a"), v("b"))),
    ("TRUE", TRUE),
    ("FALSE", FALSE),
    ("a'", v("a", True)),
    ("next(a & b)", And((v("a", True), v("b", True)))),
    ("next a", v("a", True)),
    ("X a", v("a", True)),
    ("() a", v("a", True)),
    ("( ) a", v("a", True)),
    ("c & [a | b]", And((v("c"), Or((v("a"), v("b")))))),
    ("x = y", Compare("=", n("x"), n("y"))),
    ("x != 2", Compare("!=", n("x"), IntConst(2))),
    ("x < y'", Compare("<", n("x"), n("y", True))),
    ("x <= 3", Compare("<=", n("x"), IntConst(3))),
    ("x > y", Compare(">", n("x"), n("y"))),
    ("x >= y", Compare(">=", n("x"), n("y"))),
    ("x' + 1 = y", Compare("=", Add(n("x", True), IntConst(1)), n("y"))),
    ("next(x = y + 2)", Compare("=", n("x", True), Add(n("y", True), IntConst(2)))),
    ("(x + 1) = (y)", Compare("=", Add(n("x"), IntConst(1)), n("y"))),
    ("a # a trailing comment", v("a")),
])
def test_each_operator(text, expected):
    assert one_formula(text) == expected


@pytest.mark.parametrize("text, expected", [
    # slugs' binary operators all associate to the left
    ("a -> b -> c", Implies(Implies(v("a"), v("b")), v("c"))),
    ("a <-> b <-> c", Iff(Iff(v("a"), v("b")), v("c"))),
    # and ^ ranks below |, which ranks below &
    ("a | b ^ c", Xor(Or((v("a"), v("b"))), v("c"))),
    ("a ^ b | c", Xor(v("a"), Or((v("b"), v("c"))))),
    ("a & b | c", Or((And((v("a"), v("b"))), v("c")))),
    ("a -> b ^ c", Implies(v("a"), Xor(v("b"), v("c")))),
    ("a <-> b -> c", Iff(v("a"), Implies(v("b"), v("c")))),
    ("!a & b", And((Not(v("a")), v("b")))),
    ("next a & b", And((v("a", True), v("b")))),
    # comparisons bind tighter than every Boolean operator, ! included
    ("!x = 1 & a", And((Not(Compare("=", n("x"), IntConst(1))), v("a")))),
    ("x + y + 1 > 2", Compare(">", Add(n("x"), Add(n("y"), IntConst(1))), IntConst(2))),
])
def test_precedence_and_associativity_follow_slugs(text, expected):
    assert one_formula(text) == expected


def test_bit_names_of_integers_read_as_their_values():
    # y: 1...6 has slugs bits y@0.1.6, y@1, y@2 over the offset y - 1
    f = one_formula("y@1' & !y@0.1.6'")
    for y in range(1, 7):
        offset = y - 1
        assert ast.evaluate(f, {("y", True): y}) == (bool(offset & 2) and not offset & 1)
    g = one_formula("& y@2 1")      # also in prefix notation
    assert [ast.evaluate(g, {("y", False): y}) for y in range(1, 7)] == [
        bool((y - 1) & 4) for y in range(1, 7)]


def test_single_value_integer_has_no_slugs_bits():
    with pytest.raises(errors.UnknownNameError):
        read_structuredslugs(game_text("z@0.2.2", inputs="z: 2...2"))


@pytest.mark.parametrize("text, what", [
    ("x * 2 = y", "multiplication"),
    ("x LEASTSIGNIFICANTBITOVERWRITES y = 1", "LEASTSIGNIFICANTBITOVERWRITES"),
    ("x - 1 = y", "subtraction"),
    ("b & [] a", "temporal operator []"),
    ("<> a", "temporal operator <>"),
    ("G a", "temporal operator G"),
    ("F a", "temporal operator F"),
    ("a U b", "temporal operator U"),
    ("a W b", "temporal operator W"),
])
def test_slugs_operators_outside_gr1_are_unsupported(text, what):
    with pytest.raises(UnsupportedError, match=re.escape(what)) as info:
        one_formula(text)
    assert (info.value.line, info.value.column) != (None, None)


def test_long_lines_do_not_recurse():
    names = [f"v{k}" for k in range(1500)]
    text = "[INPUT]\n" + "\n".join(names) + "\n[ENV_INIT]\n" + " & ".join(names) + "\n"
    (f,) = read_structuredslugs(text).env_init
    assert isinstance(f, And) and len(f.args) == 1500
    prefix = "[INPUT]\n" + "\n".join(names) + "\n[ENV_INIT]\n" + "& " * 1499 + " ".join(names)
    (g,) = read_slugsin(prefix + "\n").env_init
    assert isinstance(g, And) and len(g.args) == 1500


# ============================================================================ sources and meta


def test_text_path_and_pathlike_sources(tmp_path):
    text = (DATA / "unrealizable.slugsin").read_text()
    target = tmp_path / "copy.slugsin"
    target.write_text(text)
    from_text = read_slugsin(text, filename="copy.slugsin")
    from_str = read_slugsin(str(target))
    from_path = read_game_file(target)
    assert from_text == from_str == from_path
    assert from_text.meta["file"] == "copy.slugsin" and from_text.name == "copy"
    assert from_path.meta["file"] == str(target)
    assert read_slugsin(text).name == "game"


def test_missing_file_is_a_spec_error(tmp_path):
    with pytest.raises(SpecError, match="cannot read"):
        read_structuredslugs(tmp_path / "absent.structuredslugs")


def test_unknown_suffix_is_unsupported(tmp_path):
    path = tmp_path / "spec.ltl"
    path.write_text("[INPUT]\na\n")
    with pytest.raises(UnsupportedError, match="format"):
        read_game_file(path)


def test_mrsynth_directives_are_read_from_comments():
    text = ("# mrsynth: name my game\n# mrsynth: semantics robotics\n"
            '# mrsynth: labels loc ["r1", "r2", "r3"]\n'
            "[OUTPUT]\nloc: 0...2\n[SYS_INIT]\nloc = 1\n")
    g = read_structuredslugs(text)
    assert g.name == "my game"
    assert g.init_semantics is InitSemantics.ROBOTICS
    assert g.outputs == (Variable("loc", "sys", Domain(0, 2, ("r1", "r2", "r3"))),)


def test_sections_may_repeat_and_be_empty():
    g = read_structuredslugs("[INPUT]\na\n[SYS_TRANS]\n[INPUT]\nb\n[ENV_INIT]\na\n[ENV_INIT]\nb\n")
    assert [x.name for x in g.inputs] == ["a", "b"]
    assert g.env_init == (v("a"), v("b"))
    assert g.sys_safety == ()


# ============================================================================ errors


def _expected_error(path: Path) -> tuple[str, int, int]:
    match = re.match(r"# error: (\w+) (\d+):(\d+)$", path.read_text().splitlines()[0])
    assert match, f"{path.name} does not say which error it expects"
    return match[1], int(match[2]), int(match[3])


@pytest.mark.parametrize("path", MALFORMED, ids=lambda p: p.name)
def test_malformed_file_raises_located_error(path):
    kind, line, column = _expected_error(path)
    with pytest.raises(SpecError) as info:
        read_game_file(path)
    err = info.value
    assert type(err) is getattr(errors, kind)
    assert (err.file, err.line, err.column) == (str(path), line, column)
    assert err.expected, "every error says what was expected"
    assert str(err).startswith(f"{path}:{line}:{column}: ")


def test_every_error_kind_has_a_malformed_file():
    kinds = {_expected_error(p)[0] for p in MALFORMED}
    assert kinds == {"FormulaSyntaxError", "UnknownNameError", "TemporalFormError",
                     "UnsupportedError", "SpecError"}
    for suffix in (".structuredslugs", ".slugsin"):
        assert {_expected_error(p)[0] for p in MALFORMED if p.suffix == suffix} == kinds


def test_syntax_errors_say_what_was_expected():
    with pytest.raises(errors.FormulaSyntaxError) as info:
        one_formula("a & | b")
    assert "a Boolean variable" in info.value.expected
    with pytest.raises(errors.FormulaSyntaxError) as info:
        read_slugsin("[INPUT]\na\n[ENV_INIT]\n$ 2 a\n")
    assert "1 more formula" in info.value.expected


def test_structuredslugs_declaration_errors():
    with pytest.raises(errors.FormulaSyntaxError, match="must not contain"):
        read_structuredslugs("[INPUT]\nx@1\n")
    with pytest.raises(errors.FormulaSyntaxError, match="not a word"):
        read_structuredslugs("[INPUT]\n1x\n")
    with pytest.raises(errors.FormulaSyntaxError, match="declaration"):
        read_structuredslugs("[INPUT]\nx: a...b\n")


def test_slugsin_buffer_errors():
    with pytest.raises(errors.FormulaSyntaxError, match="at least one element"):
        read_slugsin("[INPUT]\na\n[ENV_INIT]\n$ 0\n")
    with pytest.raises(errors.FormulaSyntaxError, match="memory element"):
        read_slugsin("[INPUT]\na\n[ENV_INIT]\n$ 1 ?\n")
    # a recall refers to the innermost buffer only
    with pytest.raises(errors.FormulaSyntaxError, match="not been stored"):
        read_slugsin("[INPUT]\na\n[ENV_INIT]\n$ 2 a $ 1 ? 0\n")
    g = read_slugsin("[INPUT]\na\n[ENV_INIT]\n$ 2 a $ 2 ! a ? 0\n")
    assert g.env_init == (Not(v("a")),)
