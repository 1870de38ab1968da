"""Formulas over a step of a bit-level game as fast Python predicates.

:func:`mrsynth.logic.ast.evaluate` is the reference semantics, and it dispatches on the node type
at every node of every evaluation.  Code that evaluates the same formulas over many steps
(minimisation asks for the goals and ``rho_s`` on thousands of edges) uses
:func:`step_predicate` instead: the formula is translated once into one Python expression over
the two state tuples (``s[3] and not t[5]``), compiled with :func:`compile`, and called.  Only
Boolean connectives over the given bit names are translated (the generated text holds nothing but
indices, operators and constants); any other formula, or one whose text would be very large,
gets a predicate that calls :func:`~mrsynth.logic.ast.evaluate`, with the same answers.

Examples
--------
>>> from mrsynth.logic import ast
>>> f = ast.Or((ast.Var("a"), ast.Not(ast.Var("b", primed=True))))
>>> p = step_predicate(f, ("a", "b"))
>>> p((0, 0), (0, 0)), p((0, 1), (0, 1))
(True, False)
"""

from __future__ import annotations

from typing import Callable, Sequence

from . import ast

StepPredicate = Callable[[Sequence[int], Sequence[int]], bool]

#: formulas whose Python text would be longer than this are evaluated by the reference instead
MAX_TEXT = 1_000_000


class _Untranslatable(Exception):
    pass


def _text(f, index: dict[str, int], budget: list[int]) -> str:
    budget[0] -= 1
    if budget[0] < 0:
        raise _Untranslatable("too large")
    if isinstance(f, ast.Const):
        return "True" if f.value else "False"
    if isinstance(f, ast.Var):
        k = index.get(f.name)
        if k is None:
            raise _Untranslatable(f.name)
        return f"{'t' if f.primed else 's'}[{k}]"
    if isinstance(f, ast.Not):
        return f"(not {_text(f.arg, index, budget)})"
    if isinstance(f, (ast.And, ast.Or)):
        if not f.args:
            return "True" if isinstance(f, ast.And) else "False"
        op = " and " if isinstance(f, ast.And) else " or "
        return "(" + op.join(f"bool({_text(a, index, budget)})" for a in f.args) + ")"
    if isinstance(f, ast.Implies):
        return f"((not {_text(f.left, index, budget)}) or bool({_text(f.right, index, budget)}))"
    if isinstance(f, (ast.Iff, ast.Xor)):
        op = "==" if isinstance(f, ast.Iff) else "!="
        return (f"(bool({_text(f.left, index, budget)}) {op} "
                f"bool({_text(f.right, index, budget)}))")
    if isinstance(f, (ast.AtMostOne, ast.ExactlyOne)):
        op = "<=" if isinstance(f, ast.AtMostOne) else "=="
        items = ", ".join(f"bool({_text(a, index, budget)})" for a in f.args)
        return f"(sum(({items},)) {op} 1)"
    raise _Untranslatable(type(f).__name__)


def _reference(f, names: Sequence[str]) -> StepPredicate:
    names = tuple(names)

    def holds(s: Sequence[int], t: Sequence[int]) -> bool:
        env = {(n, False): bool(v) for n, v in zip(names, s)}
        env.update({(n, True): bool(v) for n, v in zip(names, t)})
        return bool(ast.evaluate(f, env))
    return holds


def step_predicate(f, names: Sequence[str]) -> StepPredicate:
    """``f`` as a function of the current and next state tuples (bits in the order of ``names``).

    Parameters
    ----------
    f
        A formula over ``names``, current and primed.
    names
        The state bits, in the order of the tuples the predicate will be given.
    """
    index = {n: k for k, n in enumerate(names)}
    try:
        text = _text(f, index, [MAX_TEXT // 8])
        if len(text) > MAX_TEXT:
            raise _Untranslatable("too large")
        code = compile(f"lambda s, t: bool({text})", "<mrsynth formula>", "eval")
    except (_Untranslatable, RecursionError, SyntaxError, MemoryError):
        return _reference(f, names)
    return eval(code, {"__builtins__": {"bool": bool, "sum": sum}})
