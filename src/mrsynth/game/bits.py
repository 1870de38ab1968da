"""Bit-blasting of finite-domain games to Boolean games behind one variable pool.

Two encodings of an integer or enumeration variable ``x`` in ``lo..hi``:

``binary``
    ``ceil(log2(hi - lo + 1))`` bits holding ``value - lo``, least significant first, named as
    slugs names them (``x@0.lo.hi``, ``x@1``, ...); a variable with one value has no bits.  When the size is not a power of two the owner
    of ``x`` gets a range constraint: on its value in its initial condition and on its next value
    in its safety (SEMANTICS.md section 1).
``onehot``
    One bit per value (``x@=label``) and an exactly-one constraint, placed like the range constraint.

The result is a :class:`BitGame`: a :class:`~mrsynth.game.game.Game` whose variables are all
Boolean, plus the layout to translate states back to finite-domain values.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Callable, Iterable, Literal, Mapping, Sequence

from ..errors import SpecError
from ..logic import ast
from . import summary
from .game import Domain, Game, Variable

Encoding = Literal["binary", "onehot"]
ENCODINGS: tuple[str, ...] = ("binary", "onehot")


def _width(size: int) -> int:
    return (size - 1).bit_length()


@dataclass(frozen=True)
class VarLayout:
    """Where one finite-domain variable lives among the bits."""

    variable: Variable
    bits: tuple[str, ...]
    encoding: Encoding

    def value_condition(self, value: int, primed: bool) -> ast.Formula:
        """The bit-level formula ``variable = value``."""
        dom = self.variable.domain
        if dom is None:
            bit = ast.Var(self.bits[0], primed)
            return bit if value else ast.neg(bit)
        if not dom.lo <= value <= dom.hi:
            return ast.FALSE
        if self.encoding == "onehot":
            return ast.Var(self.bits[value - dom.lo], primed)
        offset = value - dom.lo
        lits = []
        for k, name in enumerate(self.bits):
            bit = ast.Var(name, primed)
            lits.append(bit if (offset >> k) & 1 else ast.neg(bit))
        return ast.conj(*lits)

    def domain_constraint(self, primed: bool) -> ast.Formula:
        """The range (binary) or exactly-one (one-hot) constraint; ``true`` when none is needed."""
        dom = self.variable.domain
        if dom is None:
            return ast.TRUE
        if self.encoding == "onehot":
            return ast.ExactlyOne(tuple(ast.Var(b, primed) for b in self.bits))
        if dom.size == 1 << len(self.bits):
            return ast.TRUE
        return ast.disj(*(self.value_condition(v, primed) for v in dom.values()))

    def decode(self, bits: Mapping[str, bool]) -> int | bool | None:
        """The value the bits hold, or ``None`` for a pattern outside the domain."""
        dom = self.variable.domain
        if dom is None:
            return bool(bits[self.bits[0]])
        if self.encoding == "onehot":
            on = [k for k, b in enumerate(self.bits) if bits[b]]
            return dom.lo + on[0] if len(on) == 1 else None
        offset = sum(1 << k for k, b in enumerate(self.bits) if bits[b])
        value = dom.lo + offset
        return value if value <= dom.hi else None

    def encode(self, value: int | bool) -> dict[str, bool]:
        dom = self.variable.domain
        if dom is None:
            return {self.bits[0]: bool(value)}
        if self.encoding == "onehot":
            return {b: (k == value - dom.lo) for k, b in enumerate(self.bits)}
        offset = value - dom.lo
        return {b: bool((offset >> k) & 1) for k, b in enumerate(self.bits)}


@dataclass(frozen=True)
class BitGame:
    """A Boolean game (``game``) obtained from a finite-domain one (``source``).

    ``game.inputs`` are the environment's bits X, ``game.outputs`` the system's bits Y.  A state is
    a tuple of 0/1 over :attr:`state_bits` (inputs first, then outputs).
    """

    game: Game
    source: Game
    layouts: tuple[VarLayout, ...]
    encoding: Encoding
    meta: dict = field(default_factory=dict, compare=False, hash=False)

    def __repr__(self) -> str:
        return summary.bitgame_line(self)

    def _repr_html_(self) -> str:
        return summary.html_table(f"BitGame {self.source.name!r}", summary.bitgame_facts(self))

    @property
    def input_bits(self) -> tuple[str, ...]:
        return tuple(v.name for v in self.game.inputs)

    @property
    def output_bits(self) -> tuple[str, ...]:
        return tuple(v.name for v in self.game.outputs)

    @property
    def state_bits(self) -> tuple[str, ...]:
        return self.input_bits + self.output_bits

    def layout(self, name: str) -> VarLayout:
        for lay in self.layouts:
            if lay.variable.name == name:
                return lay
        raise KeyError(name)

    def decode_state(self, state: Sequence[int]) -> dict[str, int | bool | str | None]:
        """Finite-domain values (enumeration labels where there are labels) of a bit state."""
        bits = dict(zip(self.state_bits, (bool(b) for b in state)))
        out: dict[str, int | bool | str | None] = {}
        for lay in self.layouts:
            value = lay.decode(bits)
            dom = lay.variable.domain
            out[lay.variable.name] = dom.label(value) if (dom and value is not None) else value
        return out

    def encode_values(self, values: Mapping[str, int | bool]) -> dict[str, bool]:
        bits: dict[str, bool] = {}
        for lay in self.layouts:
            if lay.variable.name in values:
                bits.update(lay.encode(values[lay.variable.name]))
        return bits


def bit_blast(game: Game, encoding: Encoding = "binary", *,
              check: Callable[..., None] | None = None) -> BitGame:
    """Translate ``game`` to a Boolean game with the given integer encoding.

    ``check``, when given, is called with ``formulas="k/n"`` before each formula is translated
    (a deadline's check: it may raise to stop the translation).

    Raises
    ------
    SpecError
        On an unknown encoding or a formula that does not type-check.
    """
    if encoding not in ENCODINGS:
        raise SpecError(f"unknown variable encoding {encoding!r}", expected=" or ".join(ENCODINGS))
    game.validate()
    layouts: list[VarLayout] = []
    for v in game.variables:
        if v.is_bool:
            layouts.append(VarLayout(v, (v.name,), encoding))
        elif encoding == "onehot":
            labels = [str(v.domain.label(x)) for x in v.domain.values()]
            layouts.append(VarLayout(v, tuple(f"{v.name}@={lab}" for lab in labels), encoding))
        else:
            width = _width(v.domain.size)
            names = ([f"{v.name}@0.{v.domain.lo}.{v.domain.hi}"] if width else []) + \
                [f"{v.name}@{k}" for k in range(1, width)]
            layouts.append(VarLayout(v, tuple(names), encoding))
    by_name = {lay.variable.name: lay for lay in layouts}
    all_bits = [b for lay in layouts for b in lay.bits]
    if len(set(all_bits)) != len(all_bits):
        raise SpecError("two variables bit-blast to the same bit name")

    translator = _Translator(by_name)
    total = sum(len(part) for part in (game.env_init, game.sys_init, game.env_safety,
                                       game.sys_safety, game.env_liveness, game.sys_liveness))
    done = [0]

    def tr(f: ast.Formula) -> ast.Formula:
        if check is not None:
            check(formulas=f"{done[0]:,}/{total:,}")
        done[0] += 1
        return translator.formula(f)

    def constraints(owner: str, primed: bool) -> list[ast.Formula]:
        out = []
        for lay in layouts:
            if lay.variable.owner == owner:
                c = lay.domain_constraint(primed)
                if c != ast.TRUE:
                    out.append(c)
        return out

    bool_game = Game(
        inputs=tuple(Variable(b, "env") for lay in layouts if lay.variable.owner == "env" for b in lay.bits),
        outputs=tuple(Variable(b, "sys") for lay in layouts if lay.variable.owner == "sys" for b in lay.bits),
        env_init=tuple(constraints("env", False)) + tuple(tr(f) for f in game.env_init),
        sys_init=tuple(constraints("sys", False)) + tuple(tr(f) for f in game.sys_init),
        env_safety=tuple(constraints("env", True)) + tuple(tr(f) for f in game.env_safety),
        sys_safety=tuple(constraints("sys", True)) + tuple(tr(f) for f in game.sys_safety),
        env_liveness=tuple(tr(f) for f in game.env_liveness),
        sys_liveness=tuple(tr(f) for f in game.sys_liveness),
        init_semantics=game.init_semantics,
        name=game.name,
    )
    return BitGame(game=bool_game, source=game, layouts=tuple(layouts), encoding=encoding,
                   meta=dict(game.meta))


class _Translator:
    """Finite-domain formula -> bit-level formula, by value tables of integer terms."""

    def __init__(self, layouts: Mapping[str, VarLayout]) -> None:
        self.layouts = layouts
        self.conditions: dict[tuple[str, int, bool], ast.Formula] = {}

    def condition(self, lay: VarLayout, value: int, primed: bool) -> ast.Formula:
        """``lay.value_condition(value, primed)``, made once per translation."""
        key = (lay.variable.name, value, primed)
        found = self.conditions.get(key)
        if found is None:
            found = self.conditions[key] = lay.value_condition(value, primed)
        return found

    def formula(self, f: ast.Formula) -> ast.Formula:
        if isinstance(f, ast.Const):
            return f
        if isinstance(f, ast.Var):
            return ast.Var(self.layouts[f.name].bits[0], f.primed)
        if isinstance(f, ast.Not):
            return ast.neg(self.formula(f.arg))
        if isinstance(f, ast.And):
            return ast.conj(*(self.formula(a) for a in f.args))
        if isinstance(f, ast.Or):
            return ast.disj(*(self.formula(a) for a in f.args))
        if isinstance(f, (ast.AtMostOne, ast.ExactlyOne)):
            return type(f)(tuple(self.formula(a) for a in f.args))
        if isinstance(f, (ast.Implies, ast.Iff, ast.Xor)):
            return type(f)(self.formula(f.left), self.formula(f.right))
        if isinstance(f, ast.Compare):
            return self.compare(f)
        raise SpecError(f"cannot bit-blast {ast.to_text(f)}")

    def table(self, t: ast.Term) -> dict[int, ast.Formula]:
        """``value -> condition`` for every value the term can take."""
        if isinstance(t, ast.IntConst):
            return {t.value: ast.TRUE}
        if isinstance(t, ast.IntVar):
            lay = self.layouts[t.name]
            return {v: self.condition(lay, v, t.primed) for v in lay.variable.domain.values()}
        if isinstance(t, ast.Add):
            left, right = self.table(t.left), self.table(t.right)
            out: dict[int, list[ast.Formula]] = {}
            for a, ca in left.items():
                for b, cb in right.items():
                    out.setdefault(a + b, []).append(ast.conj(ca, cb))
            return {v: ast.disj(*cs) for v, cs in out.items()}
        raise SpecError(f"not an integer term: {t!r}")

    def compare(self, f: ast.Compare) -> ast.Formula:
        if f.op in ("=", "!=") and {type(f.left), type(f.right)} == {ast.IntVar, ast.IntConst}:
            # the table's one matching row, without listing the variable's domain
            var, const = (f.left, f.right) if isinstance(f.left, ast.IntVar) else (f.right, f.left)
            lay = self.layouts[var.name]
            if lay.variable.domain.lo <= const.value <= lay.variable.domain.hi:
                cond = self.condition(lay, const.value, var.primed)
                pair = (cond, ast.TRUE) if var is f.left else (ast.TRUE, cond)
                eq = ast.disj(ast.conj(*pair))
            else:
                eq = ast.disj()
            return eq if f.op == "=" else ast.neg(eq)
        left, right = self.table(f.left), self.table(f.right)
        if f.op in ("=", "!="):
            eq = ast.disj(*(ast.conj(c, right[v]) for v, c in left.items() if v in right))
            return eq if f.op == "=" else ast.neg(eq)
        test = ast.COMPARISONS[f.op]
        return ast.disj(*(ast.conj(ca, cb) for a, ca in left.items() for b, cb in right.items()
                          if test(a, b)))


def int_variable(name: str, owner: str, lo: int, hi: int,
                 labels: Iterable[str] | None = None) -> Variable:
    """A finite-domain variable ``name`` in ``lo..hi`` (an enumeration with ``labels``)."""
    return Variable(name, owner, Domain(lo, hi, tuple(labels) if labels is not None else None))


def with_bits(bitgame: BitGame, **changes) -> BitGame:
    return replace(bitgame, **changes)
