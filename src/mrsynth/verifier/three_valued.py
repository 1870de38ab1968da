"""Kleene's strong three-valued evaluation of bit-level formulas under partial assignments.

The checker's own partial evaluator (it shares no code with the solvers): :func:`evaluate3` gives
the value of a formula when only some variables are known, :func:`restrict` the residual formula,
and :func:`allowed_assignments` enumerates the completions that satisfy a formula, pruning a branch
as soon as the formula is definitely false.

References
----------
S. C. Kleene. Introduction to Metamathematics, section 64 (strong three-valued logic), 1952.

Examples
--------
>>> from mrsynth.logic import ast
>>> f = ast.And((ast.Var("a"), ast.Var("b")))
>>> evaluate3(f, {("a", False): True})
>>> evaluate3(f, {("a", False): False})
False
>>> sorted(d[("b", False)] for d in allowed_assignments(f, {("a", False): True}, [("b", False)]))
[True]
"""

from __future__ import annotations

from collections.abc import Collection, Iterator, Mapping, Sequence

from ..errors import SpecError
from ..logic import ast

Key = tuple[str, bool]
"""A variable occurrence: ``(name, primed)``."""


def evaluate3(f: ast.Formula, env: Mapping[Key, bool]) -> bool | None:
    """Kleene's strong three-valued value of a bit-level formula under a partial assignment.

    Parameters
    ----------
    f
        A formula made of :class:`~mrsynth.logic.ast.Const`, ``Var``, ``Not``, ``And``, ``Or``,
        ``Implies``, ``Iff``, ``Xor``, ``AtMostOne`` and ``ExactlyOne``.
    env
        ``(name, primed) -> bool`` for the variables whose value is known; the others are unknown.

    Returns
    -------
    bool or None
        ``True`` or ``False`` when every completion of ``env`` gives that value as far as the
        strong Kleene rules can tell, ``None`` (unknown) otherwise.  On a total assignment the
        result equals :func:`mrsynth.logic.ast.evaluate`.

    Raises
    ------
    SpecError
        If ``f`` contains a node that has no place in a bit-level game (integer terms,
        comparisons, robot propositions).
    """
    if isinstance(f, ast.Const):
        return f.value
    if isinstance(f, ast.Var):
        value = env.get((f.name, f.primed))
        return None if value is None else bool(value)
    if isinstance(f, ast.Not):
        value = evaluate3(f.arg, env)
        return None if value is None else not value
    if isinstance(f, (ast.And, ast.Or)):
        absorbing = isinstance(f, ast.Or)      # false absorbs a conjunction, true a disjunction
        unknown = False
        for a in f.args:
            value = evaluate3(a, env)
            if value is absorbing:
                return absorbing
            unknown |= value is None
        return None if unknown else not absorbing
    if isinstance(f, ast.Implies):
        left = evaluate3(f.left, env)
        if left is False:
            return True
        right = evaluate3(f.right, env)
        if right is True:
            return True
        if left is True and right is False:
            return False
        return None
    if isinstance(f, (ast.Iff, ast.Xor)):
        left = evaluate3(f.left, env)
        if left is None:
            return None
        right = evaluate3(f.right, env)
        if right is None:
            return None
        return (left == right) if isinstance(f, ast.Iff) else (left != right)
    if isinstance(f, (ast.AtMostOne, ast.ExactlyOne)):
        true = unknown = 0
        for a in f.args:
            value = evaluate3(a, env)
            if value is True:
                true += 1
                if true >= 2:
                    return False
            elif value is None:
                unknown += 1
        if isinstance(f, ast.AtMostOne):
            return True if true + unknown <= 1 else None
        if unknown == 0:
            return true == 1
        return None
    raise SpecError(f"not a bit-level formula: {short_text(f)}",
                    expected="Boolean connectives over Boolean variables")


def restrict(f: ast.Formula, env: Mapping[Key, bool]) -> ast.Formula:
    """The residual formula of ``f`` once the variables of ``env`` are fixed.

    The result is a :class:`~mrsynth.logic.ast.Const` exactly when :func:`evaluate3` is not
    ``None`` (the folding follows the strong Kleene rules and nothing more), otherwise a formula
    over the variables ``env`` leaves unknown that agrees with ``f`` on every completion.

    Parameters
    ----------
    f
        A bit-level formula (see :func:`evaluate3`).
    env
        ``(name, primed) -> bool`` for the known variables.

    Raises
    ------
    SpecError
        If ``f`` is not a bit-level formula.
    """
    memo: dict[int, ast.Formula] = {}

    def go(g: ast.Formula) -> ast.Formula:
        # Bit-blasted formulas share sub-formulas; memoize by identity within this one call
        # (dataclass hashing would re-hash whole subtrees).
        key = id(g)
        out = memo.get(key)
        if out is None:
            out = memo[key] = _restrict_node(g, go, env)
        return out

    return go(f)


def _restrict_node(g, go, env: Mapping[Key, bool]) -> ast.Formula:
    if isinstance(g, ast.Const):
        return g
    if isinstance(g, ast.Var):
        value = env.get((g.name, g.primed))
        return g if value is None else (ast.TRUE if value else ast.FALSE)
    if isinstance(g, ast.Not):
        arg = go(g.arg)
        return ast.Const(not arg.value) if isinstance(arg, ast.Const) else (
            g if arg is g.arg else ast.Not(arg))
    if isinstance(g, (ast.And, ast.Or)):
        absorbing = isinstance(g, ast.Or)      # false absorbs a conjunction, true a disjunction
        rest: list[ast.Formula] = []
        for a in g.args:
            r = go(a)
            if isinstance(r, ast.Const):
                if r.value == absorbing:
                    return r
                continue
            rest.append(r)
        if not rest:
            return ast.Const(not absorbing)
        if len(rest) == 1:
            return rest[0]
        return type(g)(tuple(rest))
    if isinstance(g, ast.Implies):
        left, right = go(g.left), go(g.right)
        if isinstance(left, ast.Const):
            return right if left.value else ast.TRUE
        if isinstance(right, ast.Const):
            return ast.TRUE if right.value else ast.Not(left)
        return ast.Implies(left, right)
    if isinstance(g, (ast.Iff, ast.Xor)):
        left, right = go(g.left), go(g.right)
        flip = isinstance(g, ast.Xor)
        if isinstance(left, ast.Const) and isinstance(right, ast.Const):
            return ast.Const((left.value == right.value) != flip)
        if isinstance(left, ast.Const) or isinstance(right, ast.Const):
            const, other = (left, right) if isinstance(left, ast.Const) else (right, left)
            return other if const.value != flip else ast.Not(other)
        return type(g)(left, right)
    if isinstance(g, (ast.AtMostOne, ast.ExactlyOne)):
        true = 0
        unknown: list[ast.Formula] = []
        for a in g.args:
            r = go(a)
            if isinstance(r, ast.Const):
                if r.value:
                    true += 1
                    if true >= 2:
                        return ast.FALSE
            else:
                unknown.append(r)
        if true == 1:
            # Every remaining argument must be false.
            if not unknown:
                return ast.TRUE
            if len(unknown) == 1:
                return ast.Not(unknown[0])
            return ast.And(tuple(ast.Not(u) for u in unknown))
        if isinstance(g, ast.AtMostOne):
            return ast.TRUE if len(unknown) <= 1 else ast.AtMostOne(tuple(unknown))
        if not unknown:
            return ast.FALSE
        return unknown[0] if len(unknown) == 1 else ast.ExactlyOne(tuple(unknown))
    raise SpecError(f"not a bit-level formula: {short_text(g)}",
                    expected="Boolean connectives over Boolean variables")


def allowed_assignments(
    formula: ast.Formula,
    fixed: Mapping[Key, bool],
    free: Sequence[Key],
    *,
    exclude: Collection[Sequence[int | bool]] = (),
) -> Iterator[dict[Key, bool]]:
    """Every assignment to ``free`` that, together with ``fixed``, satisfies ``formula``.

    Backtracking over the free bits with the formula partially evaluated (:func:`restrict`,
    strong Kleene folding) at each step: a branch is cut as soon as the formula is definitely
    false, and once it is definitely true the remaining bits are enumerated without evaluation.
    The next bit to branch on is the first one, in the order of ``free``, that the residual
    formula still mentions (bits it does not mention cannot make it false), so that a
    contradiction between two distant bits is found without enumerating the bits between them.
    Nothing is cached between calls.

    Parameters
    ----------
    formula
        A bit-level formula over the keys of ``fixed`` and ``free``.
    fixed
        ``(name, primed) -> bool`` for the known variables.
    free
        The variables to enumerate, as ``(name, primed)``; put related bits next to each other
        (for instance in the order the game declares them) for the best pruning.
    exclude
        Assignments to skip, each a sequence of 0/1 (or bools) in ``free`` order.  A subtree
        whose every completion is excluded is not visited, so that looking for an *uncovered*
        move costs time in the number of covered moves, not in ``2**len(free)``.

    Yields
    ------
    dict
        ``(name, primed) -> bool`` over ``free`` (a fresh dict each time); each satisfying
        assignment once, ``False`` explored before ``True`` on every bit.

    Raises
    ------
    SpecError
        If ``formula`` is not bit-level, or mentions a variable that is neither fixed nor free.
    ValueError
        If a key is both fixed and free, or listed twice in ``free``.
    """
    free = list(free)
    if len(set(free)) != len(free):
        raise ValueError("a free variable is listed twice")
    both = [k for k in free if k in fixed]
    if both:
        raise ValueError(f"variables both fixed and free: {both}")
    covered = list({tuple(bool(b) for b in t) for t in exclude if len(t) == len(free)})
    partial: dict[Key, bool] = {}

    def search(residual: ast.Formula, remaining: tuple[int, ...],
               covered: list[tuple[bool, ...]]) -> Iterator[dict[Key, bool]]:
        if isinstance(residual, ast.Const) and not residual.value:
            return
        if len(covered) == 1 << len(remaining):       # every completion is excluded
            return
        if isinstance(residual, ast.Const):
            if not remaining:
                yield dict(partial)
                return
            index = remaining[0]
        else:
            mentioned = variable_keys(residual)
            index = next((i for i in remaining if free[i] in mentioned), None)
            if index is None:
                names = sorted(f"{name}'" if primed else name for name, primed in mentioned)
                raise SpecError("formula mentions variables that are neither fixed nor free: "
                                + ", ".join(names))
        rest = tuple(i for i in remaining if i != index)
        key = free[index]
        for value in (False, True):
            below = [t for t in covered if t[index] == value]
            sub = residual if isinstance(residual, ast.Const) else restrict(residual, {key: value})
            partial[key] = value
            yield from search(sub, rest, below)
            del partial[key]

    yield from search(restrict(formula, fixed), tuple(range(len(free))), covered)


def variable_keys(f: ast.Formula) -> set[Key]:
    """The ``(name, primed)`` pairs of the variables of ``f``, visiting shared nodes once."""
    seen: set[int] = set()
    keys: set[Key] = set()
    stack = [f]
    while stack:
        g = stack.pop()
        if id(g) in seen:
            continue
        seen.add(id(g))
        if isinstance(g, ast.Var):
            keys.add((g.name, g.primed))
        else:
            stack.extend(ast.children(g))
    return keys


def short_text(f) -> str:
    """A formula as text, shortened for messages."""
    try:
        text = ast.to_text(f)
    except (TypeError, KeyError):
        text = repr(f)
    return text if len(text) <= 80 else text[:77] + "..."
