"""The verifier's compiled formulas: numpy code written once per formula, run on many
assignments at once.

The checker's own compiler (it shares no code with the solvers, nor with
:mod:`mrsynth.logic.predicate`): :func:`compile_formula` turns a bit-level formula into a Python
function, generated as source text and compiled once, with one argument per variable occurrence
``(name, primed)`` and one numpy operation per node of the formula (a node shared by several
parents is computed once).  Each argument is a Python ``bool`` or a numpy Boolean array; numpy
broadcasts the two, so one call evaluates the formula on every edge of a strategy
(:meth:`Compiled.on_columns`), or on every assignment of a node's free bits with the node's own
bits fixed (:meth:`Compiled.allowed`).  On a total assignment the value is two-valued and equals
:func:`mrsynth.logic.ast.evaluate`; partial assignments with too many free bits to list are left to
the Kleene evaluation of :mod:`.three_valued`.

Examples
--------
>>> import numpy as np
>>> from mrsynth.logic import ast
>>> f = compile_formula(ast.Implies(ast.Var("a"), ast.Var("b", True)))
>>> f.keys
(('a', False), ('b', True))
>>> f.on_columns({("a", False): np.array([True, True, False]),
...               ("b", True): np.array([True, False, False])}, 3).tolist()
[True, False, True]
>>> f.allowed({("a", False): True}, [("b", True)]).tolist()
[1]
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any, Callable

from ..errors import SpecError
from ..logic import ast
from .three_valued import Key, short_text

if TYPE_CHECKING:
    import numpy as np

#: the most free bits :meth:`Compiled.allowed` lists at once (2**16 assignments); beyond, the
#: checks enumerate moves with the Kleene search of :mod:`.three_valued`
MAX_LISTED_BITS = 16

#: the most fixed bits a piece of a :class:`Listing` reads: its listings are kept by their values
#: (at most ``2**LEAF_READS`` of them), a larger part of the formula is cut at its connective
LEAF_READS = 8

#: the most bytes of pieces' values a :class:`Listing` keeps (beyond, they are recomputed)
MAX_KEPT_BYTES = 64 << 20


class Compiled:
    """A bit-level formula compiled to one numpy function (see the module docstring).

    Attributes
    ----------
    formula
        The formula.
    keys
        Its variable occurrences ``(name, primed)``, sorted: the function's arguments.
    source
        The generated Python source (for reading and for tests).
    """

    def __init__(self, formula: ast.Formula) -> None:
        import numpy as np

        self.formula = formula
        lines: list[str] = []
        names: dict[int, str] = {}
        keys: dict[Key, str] = {}

        def ref(g: ast.Formula) -> str:
            # iterative post-order over the DAG, one line per distinct node
            stack: list[tuple[ast.Formula, bool]] = [(g, False)]
            while stack:
                node, ready = stack.pop()
                if id(node) in names:
                    continue
                kids = _children(node)
                if not ready:
                    stack.append((node, True))
                    stack.extend((k, False) for k in kids if id(k) not in names)
                    continue
                names[id(node)] = self._line(node, [names[id(k)] for k in kids], keys, lines)
            return names[id(g)]

        root = ref(formula)
        self.keys: tuple[Key, ...] = tuple(sorted(keys))
        params = ", ".join(keys[k] for k in self.keys)
        body = "\n".join(f"    {line}" for line in lines)
        self.source = f"def compiled(np, {params}):\n{body}\n    return {root}\n"
        scope: dict[str, Any] = {}
        exec(compile(self.source, f"<verifier formula {short_text(formula)}>", "exec"), scope)
        self._function: Callable[..., Any] = scope["compiled"]
        self._np = np

    @staticmethod
    def _line(node: ast.Formula, args: list[str], keys: dict[Key, str], lines: list[str]) -> str:
        """The name of ``node``'s value, after adding the line that computes it (if any)."""
        if isinstance(node, ast.Const):
            return "True" if node.value else "False"
        if isinstance(node, ast.Var):
            return keys.setdefault((node.name, node.primed), f"x{len(keys)}")
        name = f"v{len(lines)}"
        if isinstance(node, ast.Not):
            lines.append(f"{name} = np.logical_not({args[0]})")
        elif isinstance(node, (ast.And, ast.Or)):
            if not args:
                return "True" if isinstance(node, ast.And) else "False"
            op = "np.logical_and" if isinstance(node, ast.And) else "np.logical_or"
            # one line per argument: no nesting for the parser to bound
            lines.append(f"{name} = {op}({args[0]}, {args[1] if len(args) > 1 else args[0]})")
            lines.extend(f"{name} = {op}({name}, {a})" for a in args[2:])
        elif isinstance(node, ast.Implies):
            lines.append(f"{name} = np.logical_or(np.logical_not({args[0]}), {args[1]})")
        elif isinstance(node, ast.Iff):
            lines.append(f"{name} = np.logical_not(np.logical_xor({args[0]}, {args[1]}))")
        elif isinstance(node, ast.Xor):
            lines.append(f"{name} = np.logical_xor({args[0]}, {args[1]})")
        elif isinstance(node, (ast.AtMostOne, ast.ExactlyOne)):
            # counted as integers (numpy adds Booleans as "or"), one line per argument
            lines.append(f"{name} = 0")
            lines.extend(f"{name} = {name} + {a}" for a in args)
            cmp = "np.less_equal" if isinstance(node, ast.AtMostOne) else "np.equal"
            lines.append(f"{name} = {cmp}({name}, 1)")
        else:
            raise SpecError(f"not a bit-level formula: {short_text(node)}",
                            expected="Boolean connectives over Boolean variables")
        return name

    def __call__(self, values: Mapping[Key, Any]) -> Any:
        """The value under ``values`` (``key -> bool or Boolean array``; every key of
        :attr:`keys` given)."""
        return self._function(self._np, *(values[k] for k in self.keys))

    def on_columns(self, columns: Mapping[Key, Any], size: int) -> "np.ndarray":
        """The value on ``size`` assignments at once, as a Boolean array of that length."""
        np = self._np
        out = np.asarray(self(columns), dtype=bool)
        return np.broadcast_to(out, (size,)) if out.shape != (size,) else out

    def allowed(self, fixed: Mapping[Key, bool], free: Sequence[Key]) -> "np.ndarray":
        """The assignments of ``free`` (at most :data:`MAX_LISTED_BITS`) that satisfy the
        formula with ``fixed``, as sorted indices: bit ``i`` of ``free`` is bit
        ``len(free) - 1 - i`` of the index (the first free bit is the most significant, so the
        order is that of the assignments read as words, ``False`` first).

        Raises
        ------
        SpecError
            When the formula mentions a variable that is neither fixed nor free.
        ValueError
            For more than :data:`MAX_LISTED_BITS` free bits.
        """
        np = self._np
        k = len(free)
        if k > MAX_LISTED_BITS:
            raise ValueError(f"{k} free bits are too many to list")
        index = np.arange(1 << k, dtype=np.int64)
        values: dict[Key, Any] = dict(fixed)
        for i, key in enumerate(free):
            values[key] = ((index >> (k - 1 - i)) & 1).astype(bool)
        missing = [key for key in self.keys if key not in values]
        if missing:
            names = sorted(f"{n}'" if p else n for n, p in missing)
            raise SpecError("formula mentions variables that are neither fixed nor free: "
                            + ", ".join(names))
        return np.flatnonzero(self.on_columns(values, 1 << k))


class Listing:
    """The assignments of ``free`` that satisfy a formula, for many assignments of its other
    bits: :meth:`Compiled.allowed` made proportionate to what each part of the formula reads.

    A part of the formula that reads at most ``leaf_reads`` fixed bits (a *piece*) is compiled
    once, and its values on all ``2**len(free)`` assignments of the free bits are kept by the
    values of the fixed bits it reads; above the pieces, the connectives are applied to those
    arrays (one numpy operation per connective and argument).  The children of a conjunction or
    disjunction are grouped into as few pieces as their reads allow.  So a node of a strategy
    whose state differs from the nodes before only in bits a few pieces read costs a few
    look-ups and one operation per connective above them, where the whole formula compiled
    costs one operation per node of the formula.  The result is the same as
    :meth:`Compiled.allowed`'s (the tests compare the two).

    Parameters
    ----------
    formula
        A bit-level formula.
    free
        Its free bits, at most :data:`MAX_LISTED_BITS`, in the order of :meth:`Compiled.allowed`.
    leaf_reads
        The most fixed bits a piece reads (:data:`LEAF_READS` by default; 0 cuts the formula at
        every connective that reads a fixed bit).

    Raises
    ------
    ValueError
        For more than :data:`MAX_LISTED_BITS` free bits.
    SpecError
        If the formula contains a node that has no place in a bit-level game.
    """

    def __init__(self, formula: ast.Formula, free: Sequence[Key],
                 leaf_reads: int | None = None) -> None:
        import numpy as np

        k = len(free)
        if k > MAX_LISTED_BITS:
            raise ValueError(f"{k} free bits are too many to list")
        self._np = np
        self.free = tuple(free)
        self.size = 1 << k
        self.leaf_reads = LEAF_READS if leaf_reads is None else leaf_reads
        index = np.arange(self.size, dtype=np.int64)
        self.columns = {key: ((index >> (k - 1 - i)) & 1).astype(bool)
                        for i, key in enumerate(self.free)}
        self._reads = self._fixed_reads(formula)
        #: the bits the formula reads that are not free: every call gives them
        self.fixed_keys = tuple(sorted(self._reads[id(formula)]))
        self._pieces: dict[int, Any] = {}
        self.root = self._piece(formula)
        #: bytes of the pieces' values kept so far (at most :data:`MAX_KEPT_BYTES`)
        self.kept_bytes = 0

    def _fixed_reads(self, formula: ast.Formula) -> dict[int, frozenset]:
        """id(node) -> the variable occurrences the node reads that are not free."""
        free = set(self.free)
        reads: dict[int, frozenset] = {}
        stack: list[tuple[ast.Formula, bool]] = [(formula, False)]
        while stack:
            node, ready = stack.pop()
            if id(node) in reads:
                continue
            kids = _children(node)
            if not ready:
                stack.append((node, True))
                stack.extend((c, False) for c in kids if id(c) not in reads)
                continue
            if isinstance(node, ast.Var):
                key = (node.name, node.primed)
                reads[id(node)] = frozenset(() if key in free else (key,))
            else:
                reads[id(node)] = frozenset().union(*(reads[id(c)] for c in kids))
        return reads

    def _leaf(self, formula: ast.Formula, reads: frozenset) -> tuple:
        compiled = Compiled(formula)
        return ("leaf", compiled, tuple(sorted(reads)),
                tuple(key for key in compiled.keys if key not in reads), {})

    def _piece(self, node: ast.Formula) -> tuple:
        """The node as a piece, or as its connective over its children's pieces."""
        out = self._pieces.get(id(node))
        if out is not None:
            return out
        reads = self._reads[id(node)]
        kids = _children(node)
        if len(reads) <= self.leaf_reads or not kids:
            out = self._leaf(node, reads)
        elif isinstance(node, (ast.And, ast.Or)):
            # the children that fit in a piece go in as few as their reads allow, in order
            parts: list[tuple] = []
            group: list[ast.Formula] = []
            together: frozenset = frozenset()
            for kid in kids:
                kid_reads = self._reads[id(kid)]
                if len(kid_reads) > self.leaf_reads:
                    parts.append(self._piece(kid))
                    continue
                if group and len(together | kid_reads) > self.leaf_reads:
                    parts.append(self._leaf(type(node)(tuple(group)), together))
                    group, together = [], frozenset()
                group.append(kid)
                together |= kid_reads
            if group:
                parts.append(self._leaf(type(node)(tuple(group)), together))
            out = (type(node).__name__, parts)
        else:
            out = (type(node).__name__, [self._piece(kid) for kid in kids])
        self._pieces[id(node)] = out
        return out

    def allowed(self, fixed: Mapping[Key, bool]) -> "np.ndarray":
        """The assignments of :attr:`free` that satisfy the formula with ``fixed`` (which gives
        every other bit it reads), as sorted indices (as :meth:`Compiled.allowed`).

        Raises
        ------
        SpecError
            When the formula mentions a variable that is neither fixed nor free.
        """
        np = self._np
        missing = [key for key in self.fixed_keys if key not in fixed]
        if missing:
            names = sorted(f"{n}'" if p else n for n, p in missing)
            raise SpecError("formula mentions variables that are neither fixed nor free: "
                            + ", ".join(names))
        value = self._value(self.root, fixed, {})
        return np.flatnonzero(np.broadcast_to(np.asarray(value, dtype=bool), (self.size,)))

    def _value(self, piece: tuple, fixed: Mapping[Key, bool], seen: dict[int, Any]) -> Any:
        """The piece's values on all assignments of the free bits (an array, or a bool)."""
        np = self._np
        done = seen.get(id(piece))
        if done is not None:
            return done
        kind = piece[0]
        if kind == "leaf":
            _, compiled, reads, free, memo = piece
            key = tuple(fixed[k] for k in reads)
            out = memo.get(key)
            if out is None:
                values = {k: fixed[k] for k in reads}
                values.update((k, self.columns[k]) for k in free)
                out = compiled(values)
                out = bool(out) if np.ndim(out) == 0 else np.asarray(out, dtype=bool)
                cost = 1 if isinstance(out, bool) else out.nbytes
                if self.kept_bytes + cost <= MAX_KEPT_BYTES:
                    memo[key] = out
                    self.kept_bytes += cost
        else:
            out = _apply(np, kind, [self._value(p, fixed, seen) for p in piece[1]])
        seen[id(piece)] = out
        return out


def _apply(np, kind: str, args: list) -> Any:
    """The connective ``kind`` (a class name of :mod:`mrsynth.logic.ast`) on Boolean arrays or
    bools."""
    if kind == "Not":
        return np.logical_not(args[0])
    if kind == "And":
        out: Any = True
        for a in args:
            out = np.logical_and(out, a)
        return out
    if kind == "Or":
        out = False
        for a in args:
            out = np.logical_or(out, a)
        return out
    if kind == "Implies":
        return np.logical_or(np.logical_not(args[0]), args[1])
    if kind == "Iff":
        return np.logical_not(np.logical_xor(args[0], args[1]))
    if kind == "Xor":
        return np.logical_xor(args[0], args[1])
    count: Any = 0
    for a in args:
        count = count + np.asarray(a, dtype=np.int64)
    return np.less_equal(count, 1) if kind == "AtMostOne" else np.equal(count, 1)


def compile_formula(formula: ast.Formula) -> Compiled:
    """``formula`` compiled (see :class:`Compiled`).

    Raises
    ------
    SpecError
        If ``formula`` contains a node that has no place in a bit-level game.
    """
    return Compiled(formula)


def index_of(assignment: Sequence[bool | int]) -> int:
    """The index :meth:`Compiled.allowed` gives an assignment of the free bits (in their order)."""
    out = 0
    for b in assignment:
        out = out << 1 | bool(b)
    return out


def assignment_at(index: int, free: Sequence[Key]) -> dict[Key, bool]:
    """The assignment of ``free`` numbered ``index`` (the inverse of :func:`index_of`)."""
    k = len(free)
    return {key: bool(index >> (k - 1 - i) & 1) for i, key in enumerate(free)}


def _children(node: ast.Formula) -> tuple:
    if isinstance(node, (ast.Const, ast.Var)):
        return ()
    if isinstance(node, ast.Not):
        return (node.arg,)
    if isinstance(node, (ast.And, ast.Or, ast.AtMostOne, ast.ExactlyOne)):
        return tuple(node.args)
    if isinstance(node, (ast.Implies, ast.Iff, ast.Xor)):
        return (node.left, node.right)
    return ()  # not bit-level: Compiled._line says so
