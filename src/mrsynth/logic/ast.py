"""Formula AST of GR(1) specifications.

Formulas are immutable, hashable trees.  The next operator is not a node: it is pushed down to
the variables at construction time (``next(a & b)`` is ``a' & b'``), which is all GR(1) needs,
since a specification only ever relates the current step to the next one.

Boolean formulas are made of :class:`Const`, :class:`Var`, :class:`Not`, :class:`And`,
:class:`Or`, :class:`Implies`, :class:`Iff`, :class:`Xor`, the cardinality constraints
:class:`AtMostOne` and :class:`ExactlyOne`, and comparisons :class:`Compare` between integer
terms (:class:`IntConst`, :class:`IntVar`, :class:`Add`).  Task files add :class:`Prop`, a
robot-level proposition (``robot1.in(r4)``) that a motion encoding replaces by variables.

Examples
--------
>>> f = Implies(Var("glass", primed=True), Var("carrying", primed=True))
>>> to_text(f)
"glass' -> carrying'"
>>> evaluate(f, {("glass", True): True, ("carrying", True): False})
False
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Iterable, Iterator, Mapping, Union

from ..errors import TemporalFormError

Position = tuple[int, int]


@dataclass(frozen=True)
class Const:
    """``true`` or ``false``."""

    value: bool


@dataclass(frozen=True)
class Var:
    """A Boolean variable, now (``primed=False``) or in the next step (``primed=True``)."""

    name: str
    primed: bool = False
    pos: Position | None = field(default=None, compare=False, hash=False, repr=False)


@dataclass(frozen=True)
class Not:
    arg: "Formula"


@dataclass(frozen=True)
class And:
    args: tuple["Formula", ...]


@dataclass(frozen=True)
class Or:
    args: tuple["Formula", ...]


@dataclass(frozen=True)
class Implies:
    left: "Formula"
    right: "Formula"


@dataclass(frozen=True)
class Iff:
    left: "Formula"
    right: "Formula"


@dataclass(frozen=True)
class Xor:
    left: "Formula"
    right: "Formula"


@dataclass(frozen=True)
class AtMostOne:
    """At most one of ``args`` holds (compiled by each back end with its own cardinality encoding)."""

    args: tuple["Formula", ...]


@dataclass(frozen=True)
class ExactlyOne:
    """Exactly one of ``args`` holds."""

    args: tuple["Formula", ...]


@dataclass(frozen=True)
class IntConst:
    value: int


@dataclass(frozen=True)
class IntVar:
    """An integer (or enumeration) variable used as a term."""

    name: str
    primed: bool = False
    pos: Position | None = field(default=None, compare=False, hash=False, repr=False)


@dataclass(frozen=True)
class Add:
    left: "Term"
    right: "Term"


@dataclass(frozen=True)
class Compare:
    """``left op right`` with ``op`` one of ``= != < <= > >=``."""

    op: str
    left: "Term"
    right: "Term"


@dataclass(frozen=True)
class Prop:
    """A robot-level proposition of a task file, such as ``robot1.in(r4)`` or ``robot1.glass``.

    ``name`` is ``in``, ``heading`` or the name of a sensor or action; ``arg`` is the region for
    ``in`` and ``heading``.  Motion encodings replace every :class:`Prop` by game variables.
    """

    robot: str
    name: str
    arg: str | None = None
    primed: bool = False
    pos: Position | None = field(default=None, compare=False, hash=False, repr=False)


Term = Union[IntConst, IntVar, Add]
Formula = Union[
    Const, Var, Not, And, Or, Implies, Iff, Xor, AtMostOne, ExactlyOne, Compare, Prop
]

TRUE = Const(True)
FALSE = Const(False)

COMPARISONS: dict[str, Callable[[int, int], bool]] = {
    "=": lambda a, b: a == b,
    "!=": lambda a, b: a != b,
    "<": lambda a, b: a < b,
    "<=": lambda a, b: a <= b,
    ">": lambda a, b: a > b,
    ">=": lambda a, b: a >= b,
}


# ----------------------------------------------------------------------------- constructors


def conj(*args: Formula) -> Formula:
    """Conjunction with flattening and constant folding."""
    out: list[Formula] = []
    for a in args:
        if isinstance(a, Const):
            if not a.value:
                return FALSE
            continue
        if isinstance(a, And):
            out.extend(a.args)
        else:
            out.append(a)
    if not out:
        return TRUE
    if len(out) == 1:
        return out[0]
    return And(tuple(out))


def disj(*args: Formula) -> Formula:
    """Disjunction with flattening and constant folding."""
    out: list[Formula] = []
    for a in args:
        if isinstance(a, Const):
            if a.value:
                return TRUE
            continue
        if isinstance(a, Or):
            out.extend(a.args)
        else:
            out.append(a)
    if not out:
        return FALSE
    if len(out) == 1:
        return out[0]
    return Or(tuple(out))


def neg(a: Formula) -> Formula:
    """Negation with constant folding and double-negation removal."""
    if isinstance(a, Const):
        return Const(not a.value)
    if isinstance(a, Not):
        return a.arg
    return Not(a)


def implies(a: Formula, b: Formula) -> Formula:
    if isinstance(a, Const):
        return b if a.value else TRUE
    if isinstance(b, Const) and b.value:
        return TRUE
    return Implies(a, b)


def iff(a: Formula, b: Formula) -> Formula:
    return Iff(a, b)


# ----------------------------------------------------------------------------- traversal


def children(f: Formula | Term) -> tuple:
    """The direct sub-formulas and sub-terms of ``f``."""
    if isinstance(f, (And, Or, AtMostOne, ExactlyOne)):
        return f.args
    if isinstance(f, Not):
        return (f.arg,)
    if isinstance(f, (Implies, Iff, Xor, Add, Compare)):
        return (f.left, f.right)
    return ()


def walk(f: Formula | Term) -> Iterator[Formula | Term]:
    """Every node of ``f``, parents before children."""
    stack = [f]
    while stack:
        node = stack.pop()
        yield node
        stack.extend(reversed(children(node)))


def atoms(f: Formula | Term) -> Iterator[Var | IntVar | Prop]:
    """Every variable occurrence and robot proposition in ``f``."""
    for node in walk(f):
        if isinstance(node, (Var, IntVar, Prop)):
            yield node


def variables(f: Formula | Term) -> set[tuple[str, bool]]:
    """The set of ``(name, primed)`` pairs of the variables ``f`` mentions."""
    return {(a.name, a.primed) for a in atoms(f) if not isinstance(a, Prop)}


def map_atoms(f, fn: Callable):
    """Rebuild ``f`` with every :class:`Var`, :class:`IntVar` and :class:`Prop` replaced by ``fn(atom)``."""
    if isinstance(f, (Var, IntVar, Prop)):
        return fn(f)
    if isinstance(f, (Const, IntConst)):
        return f
    if isinstance(f, Not):
        return Not(map_atoms(f.arg, fn))
    if isinstance(f, (And, Or, AtMostOne, ExactlyOne)):
        return type(f)(tuple(map_atoms(a, fn) for a in f.args))
    if isinstance(f, Compare):
        return Compare(f.op, map_atoms(f.left, fn), map_atoms(f.right, fn))
    if isinstance(f, (Implies, Iff, Xor, Add)):
        return type(f)(map_atoms(f.left, fn), map_atoms(f.right, fn))
    raise TypeError(f"not a formula: {f!r}")


def prime(f):
    """``next(f)``: every variable of ``f`` moved to the next step.

    Raises
    ------
    TemporalFormError
        If ``f`` already mentions a primed variable (GR(1) has no ``next(next(...))``).
    """

    def shift(atom):
        if atom.primed:
            line, column = atom.pos or (None, None)
            raise TemporalFormError(
                f"nested next operator on {getattr(atom, 'name', atom)!s}",
                line=line, column=column,
                expected="at most one next operator on a variable",
            )
        return _replace_primed(atom, True)

    return map_atoms(f, shift)


def _replace_primed(atom, primed: bool):
    if isinstance(atom, Prop):
        return Prop(atom.robot, atom.name, atom.arg, primed, pos=atom.pos)
    return type(atom)(atom.name, primed, pos=atom.pos)


def is_primed(f) -> bool:
    """True when ``f`` mentions a variable in the next step."""
    return any(a.primed for a in atoms(f))


# ----------------------------------------------------------------------------- semantics


def evaluate(f, env: Mapping[tuple[str, bool], bool | int]):
    """Evaluate ``f`` under ``env``, which maps ``(name, primed)`` to a Boolean or an integer.

    This is the reference semantics of formulas; the independent verifier relies on it.
    """
    if isinstance(f, Const):
        return f.value
    if isinstance(f, (Var, IntVar)):
        return env[(f.name, f.primed)]
    if isinstance(f, IntConst):
        return f.value
    if isinstance(f, Not):
        return not evaluate(f.arg, env)
    if isinstance(f, And):
        return all(evaluate(a, env) for a in f.args)
    if isinstance(f, Or):
        return any(evaluate(a, env) for a in f.args)
    if isinstance(f, Implies):
        return (not evaluate(f.left, env)) or bool(evaluate(f.right, env))
    if isinstance(f, Iff):
        return bool(evaluate(f.left, env)) == bool(evaluate(f.right, env))
    if isinstance(f, Xor):
        return bool(evaluate(f.left, env)) != bool(evaluate(f.right, env))
    if isinstance(f, AtMostOne):
        return sum(bool(evaluate(a, env)) for a in f.args) <= 1
    if isinstance(f, ExactlyOne):
        return sum(bool(evaluate(a, env)) for a in f.args) == 1
    if isinstance(f, Add):
        return evaluate(f.left, env) + evaluate(f.right, env)
    if isinstance(f, Compare):
        return COMPARISONS[f.op](evaluate(f.left, env), evaluate(f.right, env))
    raise TypeError(f"cannot evaluate {f!r}")


# ----------------------------------------------------------------------------- printing

_PRECEDENCE = {Iff: 1, Implies: 2, Or: 3, Xor: 3, And: 4, Not: 6}


def to_text(f, *, prime_mark: str = "'") -> str:
    """Print ``f`` in the infix syntax of task files and structuredslugs."""

    def term(t) -> str:
        if isinstance(t, IntConst):
            return str(t.value)
        if isinstance(t, IntVar):
            return t.name + (prime_mark if t.primed else "")
        if isinstance(t, Add):
            return f"{term(t.left)} + {term(t.right)}"
        raise TypeError(t)

    def go(g, outer: int) -> str:
        if isinstance(g, Const):
            return "TRUE" if g.value else "FALSE"
        if isinstance(g, Var):
            return g.name + (prime_mark if g.primed else "")
        if isinstance(g, Prop):
            base = f"{g.robot}.{g.name}" + (f"({g.arg})" if g.arg is not None else "")
            return base + (prime_mark if g.primed else "")
        if isinstance(g, Compare):
            text = f"{term(g.left)} {g.op} {term(g.right)}"
            return f"({text})" if outer > 0 else text
        if isinstance(g, Not):
            return "!" + go(g.arg, 6)
        if isinstance(g, (AtMostOne, ExactlyOne)):
            name = "atmostone" if isinstance(g, AtMostOne) else "exactlyone"
            return f"{name}(" + ", ".join(go(a, 0) for a in g.args) + ")"
        prec = _PRECEDENCE[type(g)]
        if isinstance(g, And):
            text = " & ".join(go(a, prec + 1) for a in g.args)
        elif isinstance(g, Or):
            text = " | ".join(go(a, prec + 1) for a in g.args)
        elif isinstance(g, Xor):
            text = f"{go(g.left, prec + 1)} ^ {go(g.right, prec + 1)}"
        elif isinstance(g, Implies):
            text = f"{go(g.left, prec + 1)} -> {go(g.right, prec)}"
        elif isinstance(g, Iff):
            text = f"{go(g.left, prec + 1)} <-> {go(g.right, prec + 1)}"
        else:
            raise TypeError(g)
        return f"({text})" if prec < outer else text

    return go(f, 0)


def conjuncts(fs: Iterable[Formula]) -> Formula:
    """The conjunction of a section's lines."""
    return conj(*fs)


def split_conjuncts(formulas: Iterable[Formula]) -> list[Formula]:
    """The top-level conjuncts of ``formulas``, nested conjunctions flattened, ``true`` dropped."""
    out: list[Formula] = []
    for f in formulas:
        if isinstance(f, And):
            out.extend(split_conjuncts(f.args))
        elif f != TRUE:
            out.append(f)
    return out
