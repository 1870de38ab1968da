"""Reader of slugs' structured input format, ``.structuredslugs``.

Follows slugs' translator ``tools/StructuredSlugsParser/compiler.py`` and its grammar
``grammar.wi`` (repository VerifiableRobotics/slugs):

* ``[INPUT]`` and ``[OUTPUT]`` declare one variable a line: ``name`` (a Boolean) or
  ``name: a...b`` (an integer in ``a..b``, a :class:`~mrsynth.game.game.Domain`).  Names are
  slugs' words (letters, digits, ``_`` and ``.``, not starting with a digit) without ``@`` and
  ``'``, and not one of the keywords ``X F G U W next TRUE FALSE LEASTSIGNIFICANTBITOVERWRITES``.
* A formula line is infix (precedence and associativity in ``structuredslugs.lark``; note that,
  as in slugs, every binary operator associates to the left, so ``a -> b -> c`` is
  ``(a -> b) -> c``).  ``x'``, ``next(f)``, ``X f`` and ``() f`` are next values.  ``#`` starts a
  comment (slugs only skips whole comment lines; a trailing comment is an mrsynth leniency).
* Integers take part in comparisons ``= != < <= > >=`` between sums ``+`` of integer variables
  and non-negative numerals.  slugs computes ``+`` with a ripple-carry adder whose result has
  one more bit than its longer operand, and compares bit vectors of different lengths by
  padding with zeros, so its arithmetic is exact: it never wraps around.  mrsynth evaluates
  ``+`` over the integers (``Add``), which is the same.
* As in slugs, a line that already is a slugsin formula (prefix notation over Boolean variables,
  or any line holding ``$``) is read as one, and slugs' bit names of an integer variable
  (``x@0.a.b``, ``x@1``, ...) may appear as Booleans; mrsynth turns such a bit into the
  disjunction of the values of ``x`` whose offset ``value - a`` has that bit set.
* Not supported (``UnsupportedError``): subtraction ``-``, multiplication ``*``,
  ``LEASTSIGNIFICANTBITOVERWRITES`` (slugs' translator rejects the first two as well), the
  temporal operators ``[] <> G F U W`` inside a section, and the sections of slugs extensions.

The initial conditions have slugs' default forall-exists semantics.  Negative bounds
(``x: -2...3``) are read, although slugs' translator cannot handle them (it loops forever on a
negative lower bound); the writer refuses them.
"""

from __future__ import annotations

import functools
import os
import re

from lark import Lark, Token, Transformer, v_args
from lark.exceptions import UnexpectedCharacters, UnexpectedToken
from lark.lexer import Lexer

from ..errors import FormulaSyntaxError, SpecError, UnknownNameError, UnsupportedError
from ..logic import ast
from ..game.game import Domain, Game, Variable
from .sections import (FORMULA_PARTS, Document, SourceLine, build_game, grammar,
                       labels_directives, load_source, split_sections)
from .slugsin import flatten, parse_prefix
from .slugsin import tokenize as tokenize_prefix

#: Words slugs' tokenizer reserves, and the token each becomes.
KEYWORDS: dict[str, str] = {
    "next": "NEXT", "X": "NEXT", "TRUE": "TRUE", "FALSE": "FALSE", "U": "UNTIL", "W": "UNTIL",
    "G": "ALWAYS", "F": "EVENTUALLY", "LEASTSIGNIFICANTBITOVERWRITES": "LSBOVERWRITE",
}

#: What a variable name of structuredslugs looks like.
NAME_RE = re.compile(r"[A-Za-z_.][A-Za-z0-9_.]*\Z")

_DECLARATION = re.compile(
    r"(?P<name>[^\s:]+)\s*(?::\s*(?P<lo>[+-]?\d+)\s*\.\.\.\s*(?P<hi>[+-]?\d+))?\s*\Z")

# terminal -> how an error message names it, in the order messages list them
_READABLE = {
    "BOOLID": "a Boolean variable", "NUMID": "an integer variable", "INT": "a number",
    "TRUE": "'TRUE'", "FALSE": "'FALSE'", "NOT": "'!'", "NEXT": "'next'", "LPAR": "'('",
    "RPAR": "')'", "RBRACK": "']'", "AND": "'&'", "OR": "'|'", "XOR": "'^'", "IMPLIES": "'->'",
    "IFF": "'<->'", "EQ": "'='", "NE": "'!='", "LT": "'<'", "LE": "'<='", "GT": "'>'",
    "GE": "'>='", "PLUS": "'+'", "$END": "the end of the line",
    "LBRACK": "'['", "MINUS": "'-'", "TIMES": "'*'", "UNTIL": "'U'", "ALWAYS": "'[]'",
    "EVENTUALLY": "'<>'", "LSBOVERWRITE": "'LEASTSIGNIFICANTBITOVERWRITES'",
}
_COMPARATORS = {"EQ", "NE", "LT", "LE", "GT", "GE"}
# tokens the grammar accepts only to reject them precisely; not worth suggesting
_UNSUPPORTED = {"UNTIL", "ALWAYS", "EVENTUALLY", "LBRACK", "MINUS", "TIMES", "LSBOVERWRITE"}


def slugs_bit_names(name: str, lo: int, hi: int) -> list[str]:
    """The bits slugs' translator gives ``name: lo...hi`` (none when ``lo == hi``)."""
    width = 0
    while 2 ** width <= hi - lo:
        width += 1
    return [f"{name}@{k}" + (f".{lo}.{hi}" if k == 0 else "") for k in range(width)]


# ----------------------------------------------------------------------------- parser


class _TokenList(Lexer):
    """A lark lexer that hands on the tokens the reader typed (``parse`` is given a list)."""

    def __init__(self, lexer_conf) -> None:  # noqa: D107 - lark's interface
        pass

    def lex(self, data):
        yield from data


def _unsupported(token: Token, what: str, why: str = "") -> UnsupportedError:
    return UnsupportedError(f"{what} is not supported{why}", line=token.line, column=token.column,
                            expected="a GR(1) formula: Boolean operators, comparisons and +")


def _pos(token: Token) -> tuple[int, int]:
    return (token.line, token.column)


@v_args(inline=True)
class _ToAst(Transformer):
    """Parse tree -> :mod:`mrsynth.logic.ast` (stateless; used inside the LALR parser)."""

    def iff_op(self, a, _op, b):
        return ast.Iff(a, b)

    def implies_op(self, a, _op, b):
        return ast.Implies(a, b)

    def xor_op(self, a, _op, b):
        return ast.Xor(a, b)

    def or_op(self, a, _op, b):
        return flatten(ast.Or, a, b)

    def and_op(self, a, _op, b):
        return flatten(ast.And, a, b)

    def binary_temporal(self, _a, op, _b):
        raise _unsupported(op, f"the temporal operator {op.value}", " inside a GR(1) section")

    def unary_temporal(self, op, _a):
        raise _unsupported(op, f"the temporal operator {op.value}", " inside a GR(1) section")

    def not_op(self, _op, a):
        return ast.Not(a)

    def next_op(self, *tokens):
        return tokens[0]

    def next_op_apply(self, _op, a):
        return ast.prime(a)

    def true_const(self, _tok):
        return ast.Const(True)

    def false_const(self, _tok):
        return ast.Const(False)

    def parens(self, _open, inner, _close):
        return inner

    def bool_var(self, tok):
        primed = tok.value.endswith("'")
        return ast.Var(tok.value[:-1] if primed else tok.value, primed, pos=_pos(tok))

    def comparison(self, left, op, right):
        return ast.Compare(op.value, left, right)

    def add(self, left, _op, right):
        return ast.Add(left, right)

    def subtract(self, _left, op, _right):
        raise _unsupported(op, "subtraction", " (slugs' translator rejects it too)")

    def multiply(self, _left, op, _right):
        raise _unsupported(op, "multiplication", " (slugs' translator rejects it too)")

    def lsb_overwrite(self, _left, op, _right):
        raise _unsupported(op, "the slugs extension LEASTSIGNIFICANTBITOVERWRITES")

    def int_var(self, tok):
        primed = tok.value.endswith("'")
        return ast.IntVar(tok.value[:-1] if primed else tok.value, primed, pos=_pos(tok))

    def int_const(self, tok):
        return ast.IntConst(int(tok.value))


@functools.lru_cache(maxsize=None)
def _lexer() -> Lark:
    return Lark(grammar("structuredslugs.lark"), parser="lalr", lexer="basic", start="lexemes")


@functools.lru_cache(maxsize=None)
def _parser() -> Lark:
    return Lark(grammar("structuredslugs.lark"), parser="lalr", lexer=_TokenList,
                start="formula", transformer=_ToAst())


# ----------------------------------------------------------------------------- reader


class _Reader:
    """The state of reading one file: its declarations."""

    def __init__(self, doc: Document) -> None:
        self.doc = doc
        self.filename = doc.filename
        self.inputs: list[Variable] = []
        self.outputs: list[Variable] = []
        self.kinds: dict[str, Variable] = {}
        self.bits: dict[str, tuple[Variable, int]] = {}

    # -------------------------------------------------------------- declarations
    def declare(self) -> None:
        seen: dict[str, int] = {}
        for part, owner, target in (("inputs", "env", self.inputs),
                                    ("outputs", "sys", self.outputs)):
            for line in self.doc.lines[part]:
                var = self._declaration(line, owner)
                if var.name in seen:
                    raise SpecError(
                        f"variable {var.name!r} is declared twice (first on line {seen[var.name]})",
                        file=self.filename, line=line.number, column=line.column,
                        expected="a name not declared before (inputs and outputs share one "
                                 "name space)")
                seen[var.name] = line.number
                target.append(var)
        labels = labels_directives(self.doc)
        for group in (self.inputs, self.outputs):
            for k, var in enumerate(group):
                if var.name in labels and var.domain is not None \
                        and len(labels[var.name]) == var.domain.size:
                    domain = Domain(var.domain.lo, var.domain.hi, labels[var.name])
                    group[k] = var = Variable(var.name, var.owner, domain)
                self.kinds[var.name] = var
                if var.domain is not None:
                    bits = slugs_bit_names(var.name, var.domain.lo, var.domain.hi)
                    for k_bit, bit in enumerate(bits):
                        self.bits[bit] = (var, k_bit)

    def _declaration(self, line: SourceLine, owner: str) -> Variable:
        text = line.raw.split("#", 1)[0].strip()
        match = _DECLARATION.match(text)
        if match is None:
            raise FormulaSyntaxError(
                f"cannot read the declaration {text!r}", file=self.filename, line=line.number,
                column=line.column, expected="a name, or name: a...b with integers a <= b")
        name = match["name"]
        problem = None
        if "'" in name or "@" in name:
            problem = "must not contain ' or @"
        elif name in KEYWORDS:
            problem = "is a keyword of structuredslugs"
        elif not NAME_RE.match(name):
            problem = "is not a word of letters, digits, '_' and '.' that starts with a non-digit"
        if problem:
            raise FormulaSyntaxError(f"the variable name {name!r} {problem}", file=self.filename,
                                     line=line.number, column=line.column,
                                     expected="a name such as glass_1 or loc.robot1")
        if match["lo"] is None:
            return Variable(name, owner)
        lo, hi = int(match["lo"]), int(match["hi"])
        if lo > hi:
            raise SpecError(f"empty integer range {lo}...{hi} of {name!r}", file=self.filename,
                            line=line.number, column=line.column + match.start("lo"),
                            expected="a...b with a <= b")
        return Variable(name, owner, Domain(lo, hi))

    # -------------------------------------------------------------- formulas
    def formula(self, line: SourceLine) -> ast.Formula:
        words = line.text.split()
        if self._looks_like_prefix(words):
            tokens = tokenize_prefix(line, self.filename)
            f = parse_prefix(tokens, self._resolve_prefix, filename=self.filename, line=line)
        else:
            f = self._infix(line)
        if self.bits and any(a.name in self.bits for a in ast.atoms(f) if isinstance(a, ast.Var)):
            f = ast.map_atoms(f, self._expand_bit)
        return f

    def _is_boolean(self, word: str) -> bool:
        base = word[:-1] if word.endswith("'") else word
        var = self.kinds.get(base)
        return (var is not None and var.is_bool) or base in self.bits

    def _looks_like_prefix(self, words: list[str]) -> bool:
        """slugs' ``isValidRecursiveSlugsProperty``: is this line already a slugsin formula?"""
        if "$" in words:
            return True
        depth = 0
        for word in reversed(words):
            if word in ("|", "&", "^"):
                if depth < 2:
                    return False
                depth -= 1
            elif word == "!":
                pass
            elif word in ("0", "1") or self._is_boolean(word):
                depth += 1
            else:
                return False
        return depth == 1

    def _resolve_prefix(self, tok: Token) -> ast.Formula:
        if not self._is_boolean(tok.value):
            raise UnknownNameError(
                f"unknown Boolean variable {tok.value.rstrip(chr(39))!r} in a prefix-notation line",
                file=self.filename, line=tok.line, column=tok.column,
                expected="a Boolean variable (or a bit x@k of an integer variable)")
        primed = tok.value.endswith("'")
        return ast.Var(tok.value[:-1] if primed else tok.value, primed, pos=_pos(tok))

    def _expand_bit(self, atom):
        if not isinstance(atom, ast.Var) or atom.name not in self.bits:
            return atom
        var, k = self.bits[atom.name]
        dom = var.domain
        values = [v for v in dom.values() if ((v - dom.lo) >> k) & 1]
        return ast.disj(*(ast.Compare("=", ast.IntVar(var.name, atom.primed, pos=atom.pos),
                                      ast.IntConst(v)) for v in values))

    def _typed_tokens(self, line: SourceLine) -> list[Token]:
        out: list[Token] = []
        try:
            for t in _lexer().lex(line.raw):
                kind = t.type
                if kind == "NAME":
                    kind = KEYWORDS.get(t.value) or self._name_type(t, line)
                out.append(Token(kind, t.value, line=line.number, column=t.column,
                                 end_line=line.number, end_column=t.end_column))
        except UnexpectedCharacters as err:
            raise FormulaSyntaxError(f"unexpected character {err.char!r}", file=self.filename,
                                     line=line.number, column=err.column,
                                     expected="an operator, a variable, a number or a bracket") \
                from None
        return out

    def _name_type(self, t: Token, line: SourceLine) -> str:
        base = t.value[:-1] if t.value.endswith("'") else t.value
        var = self.kinds.get(base)
        if var is not None:
            return "BOOLID" if var.is_bool else "NUMID"
        if base in self.bits:
            return "BOOLID"
        raise UnknownNameError(f"unknown variable {base!r}", file=self.filename,
                               line=line.number, column=t.column,
                               expected="a variable declared in [INPUT] or [OUTPUT]")

    def _infix(self, line: SourceLine) -> ast.Formula:
        tokens = self._typed_tokens(line)
        try:
            return _parser().parse(tokens)
        except UnexpectedToken as err:
            raise self._syntax_error(err, tokens, line) from None
        except SpecError as err:
            raise err.located(file=self.filename)

    def _syntax_error(self, err: UnexpectedToken, tokens: list[Token],
                      line: SourceLine) -> SpecError:
        tok = err.token
        expected = sorted(err.expected or ())
        shown = [e for e in _READABLE if e in expected and e not in _UNSUPPORTED]
        readable = ", ".join(dict.fromkeys(_READABLE[e] for e in shown))
        index = next((k for k, t in enumerate(tokens) if t is tok), len(tokens))
        previous = tokens[index - 1] if index > 0 else None
        at_end = tok.type == "$END"
        column = len(line.raw.rstrip()) + 1 if at_end else tok.column
        if previous is not None and previous.type == "NUMID" and set(expected) <= (
                _COMPARATORS | {"PLUS", "MINUS", "TIMES", "LSBOVERWRITE", "RPAR"}):
            return SpecError(f"integer variable {previous.value!r} used as a Boolean",
                             file=self.filename, line=previous.line, column=previous.column,
                             expected=f"a comparison such as {previous.value} = "
                                      f"{self.kinds[previous.value.rstrip(chr(39))].domain.lo}")
        if tok.type == "BOOLID" and "NUMID" in expected and "BOOLID" not in expected:
            return SpecError(f"Boolean variable {tok.value!r} used as an integer",
                             file=self.filename, line=tok.line, column=tok.column,
                             expected="an integer variable or a number")
        what = "unexpected end of the formula" if at_end else f"unexpected {tok.value!r}"
        return FormulaSyntaxError(what, file=self.filename, line=line.number, column=column,
                                  expected=readable or None)


def read_structuredslugs(path_or_text: str | os.PathLike, *, filename: str | None = None) -> Game:
    """Read a ``.structuredslugs`` file (or its text) into a :class:`~mrsynth.game.game.Game`.

    Parameters
    ----------
    path_or_text
        A path, or the text itself (a string with a line break is text).
    filename
        The name errors report (defaults to the path).

    Returns
    -------
    Game
        A validated finite-domain game: Booleans, and integers ``x: a...b`` as
        ``Variable(x, owner, Domain(a, b))``; slugs' forall-exists initial semantics.

    Raises
    ------
    FormulaSyntaxError, UnknownNameError, TemporalFormError, UnsupportedError, SpecError
        Located at the file, line and column of the problem.

    Examples
    --------
    >>> text = "[INPUT]\\nx: 0...2\\n[OUTPUT]\\ny\\n[SYS_TRANS]\\ny' <-> x' + 1 > 2\\n"
    >>> g = read_structuredslugs(text)
    >>> ast.to_text(g.sys_safety[0])
    "y' <-> (x' + 1 > 2)"
    """
    text, filename = load_source(path_or_text, filename)
    doc = split_sections(text, filename, format_name="structuredslugs")
    reader = _Reader(doc)
    reader.declare()
    parts = {part: [reader.formula(line) for line in doc.lines[part]]
             for part in FORMULA_PARTS}
    return build_game(doc, reader.inputs, reader.outputs, parts, format_name="structuredslugs")
