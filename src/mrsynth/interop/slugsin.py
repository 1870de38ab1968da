"""Reader of slugs' plain input format, ``.slugsin``.

The format (``doc/input_formats.md`` and ``src/synthesisContextBasics.cpp`` of slugs): the
sections of :mod:`mrsynth.interop.sections`; ``[INPUT]`` and ``[OUTPUT]`` list Boolean variables,
one per line; every other line is one formula in prefix notation over the operators ``!``, ``&``,
``|``, ``^`` and the constants ``0`` and ``1``, where ``name'`` is the next value of ``name``.
``$ N e1 ... eN`` is a memory buffer whose value is its last formula, and inside it ``? i`` is
the value of its ``i``-th formula (counted from 0, and only formulas already read: slugs does
not check that and reads an unset element).  Tokens are separated by blanks.  Lines of the init
and safety sections are conjoined; each liveness line is one goal.  The initial conditions are
read with slugs' default forall-exists semantics.

Examples
--------
>>> game = read_slugsin("[INPUT]\\nx\\n[OUTPUT]\\ny\\n[SYS_TRANS]\\n$ 2 ^ x' y' | ? 0 ! ? 0\\n")
>>> [v.name for v in game.variables]
['x', 'y']
"""

from __future__ import annotations

import functools
import os
from dataclasses import dataclass, field
from typing import Callable, Sequence

from lark import Lark, Token
from lark.exceptions import UnexpectedCharacters

from ..errors import FormulaSyntaxError, SpecError, UnknownNameError
from ..logic import ast
from ..game.game import Game, Variable
from .sections import (FORMULA_PARTS, Document, SourceLine, build_game, grammar, load_source,
                       split_sections)

#: The tokens that are operators of slugsin and can therefore not name a variable.
OPERATOR_TOKENS = frozenset({"!", "&", "|", "^", "$", "?", "0", "1"})


@functools.lru_cache(maxsize=None)
def _lexer() -> Lark:
    return Lark(grammar("slugsin.lark"), parser="lalr", lexer="basic", start="lexemes")


def tokenize(line: SourceLine, filename: str | None) -> list[Token]:
    """The slugsin tokens of one line, with the line's number and 1-based columns."""
    try:
        return [Token(t.type, t.value, line=line.number, column=t.column,
                      end_line=line.number, end_column=t.end_column)
                for t in _lexer().lex(line.raw)]
    except UnexpectedCharacters as err:  # pragma: no cover - every non-blank run is a WORD
        raise FormulaSyntaxError(f"unexpected character {err.char!r}", file=filename,
                                 line=line.number, column=err.column) from None


@dataclass
class _Frame:
    """An operator of a prefix formula still waiting for operands."""

    kind: str
    token: Token
    size: int = 2
    args: list = field(default_factory=list)


def flatten(cls, left, right):
    """``cls((left, right))`` with operands of the same n-ary operator ``cls`` spliced in."""
    args = []
    for a in (left, right):
        args.extend(a.args if isinstance(a, cls) else (a,))
    return cls(tuple(args))


def _number(tokens: Sequence[Token], i: int, after: Token, what: str, filename) -> tuple[int, int]:
    if i >= len(tokens) or not tokens[i].value.isdigit():
        where = tokens[i] if i < len(tokens) else None
        raise FormulaSyntaxError(
            f"expected {what} after {after.value!r}", file=filename,
            line=after.line, column=(where.column if where else after.end_column),
            expected="a non-negative integer")
    return int(tokens[i].value), i + 1


def parse_prefix(tokens: Sequence[Token], resolve: Callable[[Token], ast.Formula], *,
                 filename: str | None, line: SourceLine) -> ast.Formula:
    """Assemble one prefix-notation formula from its tokens (iteratively: lines can be long).

    ``resolve`` turns a variable token into a formula (and raises on an unknown name).

    Raises
    ------
    FormulaSyntaxError
        Premature end of the line, stray tokens after the formula, a malformed or empty buffer,
        or a recall ``? i`` outside a buffer or of an element not read yet.
    """
    stack: list[_Frame] = []
    i = 0
    while i < len(tokens):
        tok = tokens[i]
        i += 1
        kind = tok.type
        if kind == "NOT":
            stack.append(_Frame("NOT", tok, size=1))
            continue
        if kind in ("AND", "OR", "XOR"):
            stack.append(_Frame(kind, tok))
            continue
        if kind == "BUFFER":
            size, i = _number(tokens, i, tok, "the number of memory elements", filename)
            if size == 0:
                raise FormulaSyntaxError("a memory buffer needs at least one element",
                                         file=filename, line=tok.line, column=tok.column,
                                         expected="$ N with N >= 1")
            stack.append(_Frame("BUFFER", tok, size=size))
            continue
        if kind == "RECALL":
            index, i = _number(tokens, i, tok, "a memory element", filename)
            buffer = next((f for f in reversed(stack) if f.kind == "BUFFER"), None)
            if buffer is None:
                raise FormulaSyntaxError("memory recall '?' outside of a memory buffer",
                                         file=filename, line=tok.line, column=tok.column,
                                         expected="'$ N' before '? i'")
            if index >= len(buffer.args):
                raise FormulaSyntaxError(
                    f"memory element {index} has not been stored yet", file=filename,
                    line=tok.line, column=tok.column,
                    expected=(f"an index below {len(buffer.args)}" if buffer.args
                              else "a formula before the first recall"))
            value = buffer.args[index]
        elif kind == "TRUE":
            value = ast.Const(True)
        elif kind == "FALSE":
            value = ast.Const(False)
        else:
            value = resolve(tok)
        # hand the finished formula to the operators waiting for it
        while True:
            if not stack:
                if i < len(tokens):
                    stray = tokens[i]
                    raise FormulaSyntaxError(
                        f"stray token {stray.value!r} after a complete formula", file=filename,
                        line=stray.line, column=stray.column,
                        expected="the end of the line (one formula per line)")
                return value
            top = stack[-1]
            top.args.append(value)
            if len(top.args) < top.size:
                break
            stack.pop()
            if top.kind == "NOT":
                value = ast.Not(top.args[0])
            elif top.kind == "BUFFER":
                value = top.args[-1]
            elif top.kind == "XOR":
                value = ast.Xor(*top.args)
            else:
                value = flatten(ast.And if top.kind == "AND" else ast.Or, *top.args)
    end = len(line.raw.rstrip()) + 1
    if not stack:
        raise FormulaSyntaxError("empty formula", file=filename, line=line.number, column=end,
                                 expected="a formula")
    top = stack[-1]
    missing = top.size - len(top.args)
    if top.kind == "BUFFER":
        what = f"{missing} more formula(s) for the memory buffer at column {top.token.column}"
    else:
        what = f"an operand of {top.token.value!r} at column {top.token.column}"
    raise FormulaSyntaxError("premature end of line", file=filename, line=line.number,
                             column=end, expected=what)


def _declare(doc: Document) -> tuple[list[Variable], list[Variable]]:
    seen: dict[str, int] = {}
    out: dict[str, list[Variable]] = {"env": [], "sys": []}
    for part, owner in (("inputs", "env"), ("outputs", "sys")):
        for line in doc.lines[part]:
            name = line.text
            if len(name.split()) != 1 or name in OPERATOR_TOKENS or "'" in name:
                raise FormulaSyntaxError(
                    f"{name!r} cannot name a variable", file=doc.filename, line=line.number,
                    column=line.column,
                    expected="one word without \"'\" that is not an operator of slugsin")
            if name in seen:
                raise SpecError(f"variable {name!r} is declared twice (first on line {seen[name]})",
                                file=doc.filename, line=line.number, column=line.column,
                                expected="a name not declared before (inputs and outputs share "
                                         "one name space)")
            seen[name] = line.number
            out[owner].append(Variable(name, owner))
    return out["env"], out["sys"]


def read_slugsin(path_or_text: str | os.PathLike, *, filename: str | None = None) -> Game:
    """Read a ``.slugsin`` file (or its text) into a :class:`~mrsynth.game.game.Game`.

    Parameters
    ----------
    path_or_text
        A path, or the text itself (a string with a line break is text).
    filename
        The name errors report (defaults to the path).

    Returns
    -------
    Game
        A validated game over Boolean variables, with slugs' forall-exists initial semantics
        (unless a ``# mrsynth: semantics robotics`` comment says otherwise).

    Raises
    ------
    FormulaSyntaxError, UnknownNameError, TemporalFormError, UnsupportedError, SpecError
        Located at the file, line and column of the problem.
    """
    text, filename = load_source(path_or_text, filename)
    doc = split_sections(text, filename, format_name="slugsin")
    inputs, outputs = _declare(doc)
    names = {v.name for v in inputs + outputs}

    def resolve(tok: Token) -> ast.Formula:
        primed = tok.value.endswith("'")
        base = tok.value[:-1] if primed else tok.value
        if base not in names:
            raise UnknownNameError(f"unknown variable {base!r}", file=filename, line=tok.line,
                                   column=tok.column,
                                   expected="a variable declared in [INPUT] or [OUTPUT]")
        return ast.Var(base, primed, pos=(tok.line, tok.column))

    parts: dict[str, list[ast.Formula]] = {}
    for part in FORMULA_PARTS:
        parts[part] = [parse_prefix(tokenize(line, filename), resolve, filename=filename,
                                    line=line)
                       for line in doc.lines[part]]
    return build_game(doc, inputs, outputs, parts, format_name="slugsin")
