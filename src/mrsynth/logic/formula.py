"""The formula parser of task files.

The syntax is close to slugs' structuredslugs (grammar in ``formula.lark``):

=====================  ===========================================
``!a``, ``~a``         not
``a & b``              and (also ``&&`` and ``/\\``)
``a | b``, ``a ^ b``   or (also ``||`` and ``\\/``), exclusive or
``a -> b``             implies (also ``-->``), right associative
``a <-> b``            if and only if (also ``<-->``)
``a'``, ``next(a)``    the next step; pushed down to the propositions
``TRUE``, ``FALSE``    constants (also ``true``, ``false``)
``robot1.in(r4)``      robot 1 is in region r4
``robot1.heading(r2)`` robot 1 is heading to (activating) region r2
``robot1.glass``       a sensor or an action of robot 1
``[] f``, ``G f``      always: allowed only as the whole of a safety line, which means it
                       already (``[](robot1.glass -> robot1.heading(r2)')``)
``[]<> f``, ``GF f``   always eventually: allowed only as the whole of a liveness line, which
                       means it already (also ``[] <> f``, ``G F f``)
=====================  ===========================================

A temporal operator anywhere else (``<>`` in a safety line, ``[]`` inside a formula, any in an
initial condition) is a :class:`~mrsynth.errors.TemporalFormError` at its line and column: a
GR(1) task says in which section a formula stands what it is, and these operators may only
repeat it (as LTLMoP, TuLiP and Spectra users write them).

Precedence, tightest first: ``'``/``next`` > ``!`` > ``&`` > ``|``/``^`` > ``->`` > ``<->``.
Whether a robot, region, sensor or action exists is not checked here but by
:meth:`mrsynth.task.task.Task.validate`, which knows the task.

Examples
--------
>>> from mrsynth.logic import ast
>>> ast.to_text(parse_formula("robot1.glass' -> robot1.carrying_glass'"))
"robot1.glass' -> robot1.carrying_glass'"
>>> ast.to_text(parse_formula("!a.x | next(a.y & a.in(r1))"))
"!a.x | a.y' & a.in(r1)'"
"""

from __future__ import annotations

import functools
import importlib.resources
import re
from typing import Callable

import lark

from ..errors import FormulaSyntaxError, SpecError, TemporalFormError
from . import ast

#: Words that cannot name a robot, region, sensor or action.
KEYWORDS = frozenset({"next", "TRUE", "FALSE", "true", "false"})

#: The robot-level propositions that take a region argument.
REGION_PROPOSITIONS = ("in", "heading")

Locator = Callable[[int], tuple[int, int]]

_WORDS = {
    "IFF": "'<->'",
    "IMPLIES": "'->'",
    "OR": "'|'",
    "XOR": "'^'",
    "AND": "'&'",
    "NOT": "'!'",
    "ALWAYS": "'[]'",
    "EVENTUALLY": "'<>'",
    "ALWAYS_EVENTUALLY": "'GF'",
    "PRIME": '"\'"',
    "LPAR": "'('",
    "RPAR": "')'",
    "DOT": "'.'",
    "NEXT": "'next'",
    "TRUE": "'TRUE'",
    "FALSE": "'FALSE'",
    "$END": "the end of the formula",
}
_ORDER = ["NAME", "NOT", "LPAR", "NEXT", "TRUE", "FALSE", "DOT", "PRIME", "BINARY",
          "AND", "OR", "XOR", "IMPLIES", "IFF", "RPAR", "$END"]
_BINARY = {"AND", "OR", "XOR", "IMPLIES", "IFF"}
_OPERAND = {"NAME", "NOT", "LPAR", "NEXT", "TRUE", "FALSE"}
_TEMPORAL = {"ALWAYS", "EVENTUALLY", "ALWAYS_EVENTUALLY"}

#: What a leading temporal operator may say in each kind of section ("[]" or "[]<>").
_SECTION_OPERATOR = {"safety": "[]", "liveness": "[]<>"}


class _Temporal:
    """A temporal operator met while parsing (``op`` is ``[]``, ``<>`` or ``[]<>``); it never
    leaves this module: :func:`_strip_temporal` removes it or raises."""

    def __init__(self, op: str, body, pos: tuple[int, int], text: str) -> None:
        self.op, self.body, self.pos, self.text = op, body, pos, text


@functools.lru_cache(maxsize=1)
def _parser() -> lark.Lark:
    """The LALR parser of ``formula.lark`` (built once; lark parsers are not modified by use)."""
    grammar = importlib.resources.files("mrsynth.logic").joinpath("formula.lark").read_text(
        encoding="utf-8")
    return lark.Lark(grammar, parser="lalr", start="start", propagate_positions=False)


def _default_locator(text: str) -> Locator:
    def locate(index: int) -> tuple[int, int]:
        line = text.count("\n", 0, index) + 1
        column = index - (text.rfind("\n", 0, index) + 1) + 1
        return (line, column)

    return locate


def parse_formula(text: str, *, file: str | None = None, locate: Locator | None = None,
                  section: str | None = None) -> ast.Formula:
    """Parse one formula of a task file into :mod:`mrsynth.logic.ast` nodes.

    Parameters
    ----------
    text
        The formula.
    file
        The file name put into errors.
    locate
        Maps a 0-based index into ``text`` to the 1-based ``(line, column)`` reported in errors
        and stored as ``pos`` of every :class:`~mrsynth.logic.ast.Prop`; by default the line and
        column inside ``text``.
    section
        The task-file section the formula stands in (``sys_safety``, ``env_liveness``, ...):
        a leading ``[]``/``G`` is allowed on a safety line and a leading ``[]<>``/``GF`` on a
        liveness line, where they mean what the section means; no temporal operator elsewhere.

    Raises
    ------
    FormulaSyntaxError
        If ``text`` does not parse, with what was expected at the first wrong token.
    TemporalFormError
        If a next operator applies to something already in the next step, or a temporal
        operator stands where the section does not mean it.
    """
    where = locate or _default_locator(text)
    if not text.strip():
        line, column = where(0)
        raise FormulaSyntaxError("empty formula", file=file, line=line, column=column,
                                 expected="a formula such as robot1.in(r1)")
    try:
        tree = _parser().parse(text)
    except lark.exceptions.UnexpectedInput as err:
        raise _syntax_error(text, err, file, where) from None
    try:
        formula = _ToAst(where).transform(tree)
    except lark.exceptions.VisitError as err:
        if isinstance(err.orig_exc, SpecError):
            raise err.orig_exc.located(file=file) from None
        raise
    try:
        return _strip_temporal(formula, section)
    except SpecError as err:
        raise err.located(file=file) from None


def _strip_temporal(formula, section: str | None) -> ast.Formula:
    """``formula`` without the leading temporal operator its ``section`` allows.

    Raises
    ------
    TemporalFormError
        A temporal operator anywhere else, at its line and column.
    """
    kind = section.rsplit("_", 1)[-1] if section else None
    allowed = _SECTION_OPERATOR.get(kind)
    where = f"a {kind} line" if kind in _SECTION_OPERATOR else \
        "an initial condition" if kind == "init" else "this formula"
    means = {"safety": "a safety line already holds at every step ([])",
             "liveness": "a liveness line already holds infinitely often ([]<>)",
             "init": "an initial condition speaks of the first state only"}.get(kind)
    if isinstance(formula, _Temporal):
        op, body, text = formula.op, formula.body, formula.text
        if op == "[]" and isinstance(body, _Temporal) and body.op == "<>":
            op, body, text = "[]<>", body.body, f"{text}{body.text}"   # [] <> f, G F f
        if op == allowed:
            _no_temporal(body, where, means, allowed)
            return body
        line, column = formula.pos
        hint = (f"{allowed} in front of the whole line, or no operator" if allowed
                else "no temporal operator")
        raise TemporalFormError(f"{text} cannot stand in {where}"
                                + (f": {means}" if means else ""),
                                line=line, column=column, expected=hint)
    _no_temporal(formula, where, means, allowed)
    return formula


def _no_temporal(formula, where: str, means: str | None, allowed: str | None) -> None:
    """Raise at the first temporal operator inside ``formula``."""
    stack = [formula]
    while stack:
        node = stack.pop()
        if isinstance(node, _Temporal):
            line, column = node.pos
            raise TemporalFormError(
                f"{node.text} inside {where}" + (f": {means}" if means else ""),
                line=line, column=column,
                expected=f"{allowed} in front of the whole line, the line in parentheses "
                         f"({allowed}(...)), or no operator" if allowed
                else "no temporal operator")
        stack.extend(ast.children(node))


def _syntax_error(text: str, err: lark.exceptions.UnexpectedInput, file: str | None,
                  where: Locator) -> FormulaSyntaxError:
    """The error for the first token that does not fit, with the exact set of tokens that would.

    The expected set in lark's exception comes from the LALR state after the reductions the
    offending token triggered, which loses alternatives (in ``(a & b`` it would offer only
    ``<->`` and ``)``); replaying the parse interactively and asking for the acceptable tokens
    before each one gives the full set.
    """
    expected = _replay_expected(text)
    if isinstance(err, lark.exceptions.UnexpectedCharacters):
        index = err.pos_in_stream
        message = f"unexpected character {text[index]!r}"
    elif isinstance(err, lark.exceptions.UnexpectedToken) and err.token.type != "$END":
        token = err.token
        index = token.start_pos
        what = ("name" if token.type == "NAME" else "operator" if token.type in _BINARY
                else "keyword" if token.type in ("NEXT", "TRUE", "FALSE") else "token")
        message = f"unexpected {what} {str(token)!r}"
    else:
        index = len(text.rstrip())
        message = "unexpected end of formula"
    if expected is None:
        expected = set(getattr(err, "expected", None) or getattr(err, "allowed", None) or ())
    line, column = where(index)
    return FormulaSyntaxError(message, file=file, line=line, column=column,
                              expected=_describe(expected, text[:index]))


def _replay_expected(text: str) -> set[str] | None:
    """The terminals the parser accepts just before the first wrong token of ``text``."""
    interactive = _parser().parse_interactive(text)
    tokens = interactive.lexer_thread.lex(interactive.parser_state)
    while True:
        try:
            token = next(tokens)
        except StopIteration:
            break
        except lark.exceptions.UnexpectedInput:
            return interactive.accepts()  # the lexer failed: the parser state is intact
        before = interactive.accepts()
        try:
            interactive.feed_token(token)
        except lark.exceptions.UnexpectedInput:
            return before  # a failed feed leaves a half-reduced state behind
    before = interactive.accepts()
    try:
        interactive.feed_eof()
    except lark.exceptions.UnexpectedInput:
        return before
    return None


def _describe(expected: set[str], before: str) -> str | None:
    """Lark's expected terminals in words."""
    if not expected:
        return None
    names = set(expected)
    last = re.search(r"\.\s*([A-Za-z_][A-Za-z0-9_]*)\s*$", before)
    if last and last.group(1) not in REGION_PROPOSITIONS:
        names.discard("LPAR")  # only in(...) and heading(...) take an argument
    if _BINARY <= names:
        names -= _BINARY
        names.add("BINARY")
    words = []
    if _OPERAND <= names:
        names -= _OPERAND | _TEMPORAL
        words.append("a proposition such as robot1.in(r1), '!', '(', 'next', 'TRUE' or 'FALSE'")
    for name in sorted(names, key=lambda n: _ORDER.index(n) if n in _ORDER else len(_ORDER)):
        if name == "NAME":
            words.append(_name_word(before))
        elif name == "BINARY":
            words.append("an operator (& | ^ -> <->)")
        else:
            words.append(_WORDS.get(name, name))
    if len(words) == 1:
        return words[0]
    return ", ".join(words[:-1]) + " or " + words[-1]


def _name_word(before: str) -> str:
    head = before.rstrip()
    if head.endswith("."):
        return "a sensor or action name, in(...) or heading(...)"
    if re.search(r"\.\s*(in|heading)\s*\(\s*$", head):
        return "a region name"
    return "a robot name"


class _ToAst(lark.Transformer):
    """Parse tree -> :mod:`mrsynth.logic.ast`, keeping the file position of every proposition."""

    def __init__(self, where: Locator) -> None:
        super().__init__(visit_tokens=False)
        self.where = where

    def _pos(self, token: lark.Token) -> tuple[int, int]:
        return self.where(token.start_pos)

    @staticmethod
    def _flat(kind, left, right):
        args: list = []
        for side in (left, right):
            args.extend(side.args if isinstance(side, kind) else (side,))
        return kind(tuple(args))

    def iff_(self, items):
        left, _, right = items
        return ast.Iff(left, right)

    def implies_(self, items):
        left, _, right = items
        return ast.Implies(left, right)

    def or_(self, items):
        return self._flat(ast.Or, items[0], items[2])

    def xor_(self, items):
        return ast.Xor(items[0], items[2])

    def and_(self, items):
        return self._flat(ast.And, items[0], items[2])

    def not_(self, items):
        return ast.Not(items[1])

    def _temporal(self, op: str, items) -> _Temporal:
        token, body = items
        return _Temporal(op, body, self._pos(token), str(token))

    def always_(self, items):
        return self._temporal("[]", items)

    def eventually_(self, items):
        return self._temporal("<>", items)

    def always_eventually_(self, items):
        return self._temporal("[]<>", items)

    def _next(self, f, token: lark.Token):
        for atom in ast.atoms(f):
            if atom.primed:
                line, column = self._pos(token)
                raise TemporalFormError(
                    f"next operator applied to {ast.to_text(atom)}, which is already in the "
                    "next step", line=line, column=column,
                    expected="at most one next operator on a proposition")
        return ast.prime(f)

    def prime_(self, items):
        return self._next(items[0], items[1])

    def next_(self, items):
        return self._next(items[2], items[0])

    def group(self, items):
        return items[1]

    def true_(self, items):
        return ast.TRUE

    def false_(self, items):
        return ast.FALSE

    def prop(self, items):
        robot, _, name = items
        if str(name) in REGION_PROPOSITIONS:
            line, column = self.where(name.end_pos)
            raise FormulaSyntaxError(
                f"{robot}.{name} needs a region", line=line, column=column,
                expected=f"a region in parentheses, such as {robot}.{name}(r1)")
        return ast.Prop(str(robot), str(name), None, False, pos=self._pos(robot))

    def prop_arg(self, items):
        robot, _, name, lpar, region, _ = items
        if str(name) not in REGION_PROPOSITIONS:
            line, column = self._pos(lpar)
            raise FormulaSyntaxError(
                f"only in(...) and heading(...) take a region, not {robot}.{name}",
                line=line, column=column,
                expected=f"{robot}.in({region}), {robot}.heading({region}) or {robot}.{name}")
        return ast.Prop(str(robot), str(name), str(region), False, pos=self._pos(robot))

    def bare_name(self, items):
        (name,) = items
        line, column = self._pos(name)
        raise FormulaSyntaxError(
            f"{name!s} is not a robot proposition", line=line, column=column,
            expected=f"robot.{name}, robot.in(region) or robot.heading(region), with the "
                     "robot's name")
