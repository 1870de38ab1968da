"""Bit-level formulas as z3 terms, for the z3 back end and the SMT encoding of bounded synthesis.

The two differ only in what a variable stands for: the back end maps each state bit to a Boolean
constant (now or next), the bounded encoding to an application of an uninterpreted function, and
the back end also has :class:`~mrsynth.solvers.base.InSet` leaves (sets that are already terms).
So the caller passes the variables (``var``) and, optionally, the other leaves (``leaf``).

>>> import z3
>>> from mrsynth.logic import ast
>>> ctx = z3.Context()
>>> f = ast.Implies(ast.Var("a"), ast.Var("b", primed=True))
>>> to_z3(f, lambda name, primed: z3.Bool(name + "'" * primed, ctx), ctx)
Implies(a, b')
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Callable

from ..errors import SolverError
from ..logic import ast

if TYPE_CHECKING:
    import z3


def to_z3(f: Any, var: Callable[[str, bool], Any], ctx: z3.Context, *,
          memo: dict[int, Any] | None = None,
          leaf: Callable[[Any], Any] | None = None,
          integer: Callable[[Any], Any] | None = None) -> z3.BoolRef:
    """The z3 term of the bit-level formula ``f`` in context ``ctx``.

    Parameters
    ----------
    f
        A formula of :mod:`mrsynth.logic.ast` over Boolean variables (no integers, no robot
        propositions), possibly with leaves that only ``leaf`` knows.
    var
        ``var(name, primed)``: the term of the variable ``name`` (in the next step if ``primed``).
    ctx
        The z3 context of the terms.
    memo
        Terms already built, by ``id`` of the subformula; shared subformulas are translated
        once.  Default: a new one for this call.  A memo holds for one ``var`` and ``leaf`` only,
        and only while the formulas it was filled from are alive (ids are reused).
    leaf
        The term of any other node (the z3 back end's :class:`~mrsynth.solvers.base.InSet`), or
        ``None`` when it is not one either.
    integer
        The term of an :class:`~mrsynth.logic.ast.IntVar` or :class:`~mrsynth.logic.ast.IntConst`
        (z3 integers, or bit-vectors of one width: then comparisons are unsigned); with it,
        :class:`~mrsynth.logic.ast.Compare` and :class:`~mrsynth.logic.ast.Add` are compiled
        as z3 (dis)equalities, comparisons and sums.  Default: integer terms are refused.

    Raises
    ------
    SolverError
        On a node that is neither a bit-level formula nor a leaf ``leaf`` knows.
    """
    import z3

    if memo is None:
        memo = {}

    def go(g):
        key = id(g)
        if key in memo:
            return memo[key]
        if isinstance(g, ast.Const):
            r = z3.BoolVal(g.value, ctx)
        elif isinstance(g, ast.Var):
            r = var(g.name, g.primed)
        elif isinstance(g, ast.Not):
            r = z3.Not(go(g.arg))
        elif isinstance(g, ast.And):
            r = z3.And([go(a) for a in g.args]) if g.args else z3.BoolVal(True, ctx)
        elif isinstance(g, ast.Or):
            r = z3.Or([go(a) for a in g.args]) if g.args else z3.BoolVal(False, ctx)
        elif isinstance(g, ast.Implies):
            r = z3.Implies(go(g.left), go(g.right))
        elif isinstance(g, ast.Iff):
            r = go(g.left) == go(g.right)
        elif isinstance(g, ast.Xor):
            r = z3.Xor(go(g.left), go(g.right))
        elif isinstance(g, (ast.AtMostOne, ast.ExactlyOne)):
            kids = [go(a) for a in g.args]
            if not kids:
                r = z3.BoolVal(isinstance(g, ast.AtMostOne), ctx)
            elif isinstance(g, ast.AtMostOne):
                r = z3.AtMost(*kids, 1) if len(kids) > 1 else z3.BoolVal(True, ctx)
            else:
                r = z3.PbEq([(k, 1) for k in kids], 1) if len(kids) > 1 else kids[0]
        elif isinstance(g, ast.Compare) and integer is not None:
            r = _compare(g.op, term(g.left), term(g.right))
        else:
            r = leaf(g) if leaf is not None else None
            if r is None:
                raise SolverError(f"not a bit-level formula: {g!r}")
        memo[key] = r
        return r

    def term(t):
        if isinstance(t, ast.Add):
            return term(t.left) + term(t.right)
        if isinstance(t, (ast.IntVar, ast.IntConst)):
            return integer(t)
        raise SolverError(f"not an integer term: {t!r}")

    return go(f)


def _compare(op: str, a, b):
    import z3

    if z3.is_bv(a):
        fn = {"=": lambda: a == b, "!=": lambda: a != b, "<": lambda: z3.ULT(a, b),
              "<=": lambda: z3.ULE(a, b), ">": lambda: z3.UGT(a, b), ">=": lambda: z3.UGE(a, b)}
    else:
        fn = {"=": lambda: a == b, "!=": lambda: a != b, "<": lambda: a < b,
              "<=": lambda: a <= b, ">": lambda: a > b, ">=": lambda: a >= b}
    if op not in fn:
        raise SolverError(f"unknown comparison {op!r}")
    return fn[op]()
