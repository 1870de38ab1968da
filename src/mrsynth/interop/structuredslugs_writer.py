"""Writer of slugs' structured input format, ``.structuredslugs``.

The file is meant for slugs' translator (``tools/StructuredSlugsParser/compiler.py``), so it only
uses what that translator reads:

* integer and enumeration variables are declared ``x: lo...hi`` and enumeration labels are
  written as their integer values (the labels go to a ``# mrsynth: labels`` comment, which
  slugs skips and :func:`~mrsynth.interop.read_structuredslugs` reads back);
* ``AtMostOne`` and ``ExactlyOne``, which slugs lacks, are expanded into plain operators
  (pairwise exclusions);
* every nested binary Boolean operator is put in parentheses, since slugs' operators associate
  to the left and rank ``^`` below ``|``, unlike most tools;
* the next value is written with primes, ``x'``.

Names must be valid words for slugs' tokenizer; negative numbers, which the translator cannot
handle (it has no unary minus, and a negative lower bound makes its numeral encoding loop
forever), are refused with an :class:`~mrsynth.errors.UnsupportedError`.
"""

from __future__ import annotations

import json
from itertools import combinations

from ..errors import SpecError, UnsupportedError
from .bit_groups import regroup
from ..logic import ast
from ..game.bits import BitGame
from ..game.game import Game
from .sections import HEADERS, formula_sections, header_comments
from .structuredslugs import KEYWORDS, NAME_RE


def expand_cardinality(f: ast.Formula) -> ast.Formula:
    """``f`` with every ``AtMostOne`` / ``ExactlyOne`` replaced by pairwise exclusions."""

    def go(g):
        if isinstance(g, (ast.AtMostOne, ast.ExactlyOne)):
            args = [go(a) for a in g.args]
            at_most = [ast.Not(ast.And((a, b))) for a, b in combinations(args, 2)]
            if isinstance(g, ast.ExactlyOne):
                if not args:
                    return ast.Const(False)
                some = args[0] if len(args) == 1 else ast.Or(tuple(args))
                return some if not at_most else ast.And((some, *at_most))
            if not at_most:
                return ast.Const(True)
            return at_most[0] if len(at_most) == 1 else ast.And(tuple(at_most))
        if isinstance(g, ast.Not):
            return ast.Not(go(g.arg))
        if isinstance(g, (ast.And, ast.Or)):
            return type(g)(tuple(go(a) for a in g.args))
        if isinstance(g, (ast.Implies, ast.Iff, ast.Xor)):
            return type(g)(go(g.left), go(g.right))
        return g

    return go(f)


def _check_name(name: str) -> None:
    if "@" in name:   # slugs' compiler refuses '@' in a declared name: it is its own bit mark
        raise UnsupportedError(
            f"the bit {name!r} cannot be written in structuredslugs: '@' marks the bits slugs "
            "makes of an integer variable, and slugs' compiler refuses it in a name",
            expected="the task file (or the .structuredslugs file) the .slugsin was exported "
                     "from, exported to structuredslugs; or the .slugsin as it is")
    if not NAME_RE.match(name) or name in KEYWORDS:
        raise SpecError(
            f"variable name {name!r} cannot be written in structuredslugs",
            expected="a word of letters, digits, '_' and '.', not starting with a digit and not "
                     "a keyword (" + " ".join(KEYWORDS) + ")")


def _term(t) -> str:
    if isinstance(t, ast.IntConst):
        if t.value < 0:
            raise UnsupportedError(f"negative number {t.value} (slugs has no unary minus)",
                                   expected="non-negative numbers")
        return str(t.value)
    if isinstance(t, ast.IntVar):
        return t.name + ("'" if t.primed else "")
    if isinstance(t, ast.Add):
        return f"{_term(t.left)} + {_term(t.right)}"
    raise SpecError(f"not an integer term: {t!r}")


def to_structuredslugs(f: ast.Formula) -> str:
    """Print one formula in structuredslugs' infix syntax.

    Every operand that is itself a binary operator or a comparison is put in parentheses, so the
    text reads the same under slugs' precedence (left-associative, ``^`` below ``|``) and under
    any other usual convention.
    """
    seps = {ast.And: " & ", ast.Or: " | ", ast.Xor: " ^ ", ast.Implies: " -> ", ast.Iff: " <-> "}

    def go(g, nested: bool) -> str:
        if isinstance(g, ast.Const):
            return "TRUE" if g.value else "FALSE"
        if isinstance(g, ast.Var):
            return g.name + ("'" if g.primed else "")
        if isinstance(g, ast.Not):
            return "!" + go(g.arg, True)
        if isinstance(g, (ast.AtMostOne, ast.ExactlyOne)):
            return go(expand_cardinality(g), nested)
        if isinstance(g, ast.Compare):
            text = f"{_term(g.left)} {g.op} {_term(g.right)}"
        elif isinstance(g, (ast.And, ast.Or)):
            if len(g.args) <= 1:
                return go(g.args[0] if g.args else ast.Const(isinstance(g, ast.And)), nested)
            text = seps[type(g)].join(go(a, True) for a in g.args)
        elif type(g) in seps:
            text = go(g.left, True) + seps[type(g)] + go(g.right, True)
        else:
            raise SpecError(f"cannot write {g!r} in structuredslugs", expected="a game formula")
        return f"({text})" if nested else text

    return go(f, False)


def write_structuredslugs(game: Game) -> str:
    """The ``.structuredslugs`` text of a finite-domain game.

    Parameters
    ----------
    game
        A :class:`~mrsynth.game.game.Game` (not a :class:`~mrsynth.game.bits.BitGame`: write the
        bit level with :func:`~mrsynth.interop.write_slugsin`).

    Returns
    -------
    str
        The file's text; slugs' translator and :func:`~mrsynth.interop.read_structuredslugs`
        read it back to the same variables and, formula by formula, equivalent formulas.

    Raises
    ------
    SpecError
        The game does not validate, or a name is not a structuredslugs word.  slugs' integer
        bits (``x@0.lo.hi``, ``x@1``, ...) are written as the integer variables they encode
        (:func:`mrsynth.interop.bit_groups.regroup`); another name with ``@`` is refused.
    UnsupportedError
        A negative bound or number, which slugs' translator cannot handle.
    """
    if isinstance(game, BitGame):
        raise TypeError("write_structuredslugs takes a Game; write a BitGame with write_slugsin")
    if any("@" in v.name for v in game.variables):   # slugs' integer bits (from a .slugsin)
        game = regroup(game) or game
    game.validate()
    out = header_comments(game, format_name="structuredslugs")
    for var in game.variables:
        _check_name(var.name)
        if var.domain is not None and var.domain.labels is not None:
            out.append(f"# mrsynth: labels {var.name} {json.dumps(list(var.domain.labels))}")
    out.append("")
    for part, group in (("inputs", game.inputs), ("outputs", game.outputs)):
        out.append(HEADERS[part])
        for var in group:
            if var.domain is None:
                out.append(var.name)
                continue
            if var.domain.lo < 0:
                raise UnsupportedError(
                    f"variable {var.name!r} has the negative bound {var.domain.lo}; slugs' "
                    "translator only handles non-negative ranges", expected="lo >= 0")
            out.append(f"{var.name}: {var.domain.lo}...{var.domain.hi}")
        out.append("")
    out.extend(formula_sections(game, to_structuredslugs))
    return "\n".join(out)
