"""The task's words for a game: the one place that turns a game variable and its value into what
the task file says.

A motion encoding names its variables after the robots (:mod:`mrsynth.encodings.names`:
``c_robot1``, ``a_robot1``, ``loc_robot1``, ``robot1_glass``) and records in the game's ``meta``
what each stands for (``meta["words"]``: variable -> ``robot1.in``, ``robot1.heading``,
``robot1.glass``) and which line of the task file each of the user's formulas came from
(``meta["lines"]``: part -> one ``(line, text)`` or ``None`` per formula of the part).
:class:`Words` reads both; a game that came from no task (a slugs file) keeps its own names.

Every output a person or a program reads (the controller graph's attributes, the verifier's
problems, the pictures, the simulator's errors) goes through here; bit names stay in the slugs
exports and under ``--json``'s ``game``.

Examples
--------
>>> from mrsynth.game.game import Domain, Game, Variable
>>> g = Game((Variable("c_r", "env", Domain(0, 1, ("a", "b"))), Variable("r_glass", "env")), (),
...          meta={"words": {"c_r": "r.in", "r_glass": "r.glass"}})
>>> w = Words(g)
>>> w.name("c_r"), w.value("c_r", 1), w.assignment("r_glass", False)
('r.in', 'b', '!r.glass')
>>> w.values({"c_r": "a", "r_glass": True})
{'r.in': 'a', 'r.glass': True}
"""

from __future__ import annotations

from typing import Any, Mapping

from ..errors import UnknownNameError
from ..logic import ast
from .bits import BitGame
from .game import Game

#: A game part's lines: per formula, the task file's (line, text) or ``None`` (generated).
Lines = tuple[tuple[int | None, str] | None, ...]


class Words:
    """The task's names for the variables of one game (its finite-domain source game).

    Parameters
    ----------
    game
        A :class:`Game` or a :class:`BitGame` (its ``source`` is read).
    """

    def __init__(self, game: Game | BitGame) -> None:
        self.bitgame = game if isinstance(game, BitGame) else None
        self.game = game.source if isinstance(game, BitGame) else game
        meta = self.game.meta
        self.names: dict[str, str] = dict(meta.get("words", {}))
        self.variables: dict[str, str] = {}
        for var, word in self.names.items():
            self.variables.setdefault(word, var)
        self.lines: dict[str, Lines] = {p: tuple(ls) for p, ls in meta.get("lines", {}).items()}
        self.file: str | None = meta.get("file") or getattr(meta.get("task"), "source", None)

    @property
    def from_task(self) -> bool:
        """Whether the game was made from a task (else its own names are the words)."""
        return bool(self.names)

    # ------------------------------------------------------------------ variables and values
    def name(self, variable: str) -> str:
        """The task's name of a game variable (``robot1.in``); the variable's name otherwise."""
        return self.names.get(variable, variable)

    def variable(self, name: str) -> str:
        """The game variable of a task name (``robot1.in`` -> ``c_robot1``); else ``name``."""
        return self.variables.get(name, name)

    def value(self, variable: str, value: Any) -> Any:
        """A value of ``variable`` as the task writes it: a region name for a region variable."""
        if isinstance(value, bool) or not isinstance(value, int):
            return value
        try:
            dom = self.game.variable(variable).domain
        except (KeyError, UnknownNameError):
            return value
        return dom.label(value) if dom is not None and dom.lo <= value <= dom.hi else value

    def assignment(self, variable: str, value: Any) -> str:
        """``robot1.in = r3``, ``robot1.glass`` or ``!robot1.glass``."""
        name = self.name(variable)
        if isinstance(value, bool):
            return name if value else f"!{name}"
        return f"{name} = {self.value(variable, value)}"

    def values(self, values: Mapping[str, Any]) -> dict[str, Any]:
        """Values by game variable -> values by task name (region names for regions)."""
        return {self.name(v): self.value(v, x) for v, x in values.items()}

    def text(self, values: Mapping[str, Any]) -> str:
        """``{robot1.in = r1, robot1.glass}``: an assignment in the task's words."""
        return "{" + ", ".join(self.assignment(v, x) for v, x in values.items()) + "}"

    def bits_text(self, bits: Mapping[str, bool], owners: tuple[str, ...] = ("env", "sys")
                  ) -> str:
        """Bits by bit name (of the :class:`BitGame`) as :meth:`text`; a bit pattern outside its
        variable's domain is shown as ``?(0110)``."""
        if self.bitgame is None:
            return "{" + ", ".join(f"{b}={int(v)}" for b, v in bits.items()) + "}"
        parts = []
        for lay in self.bitgame.layouts:
            if lay.variable.owner not in owners or not all(b in bits for b in lay.bits):
                continue
            value = lay.decode(bits)
            if value is None:
                shown = "?(" + "".join("1" if bits[b] else "0" for b in lay.bits) + ")"
                parts.append(f"{self.name(lay.variable.name)} = {shown}")
            else:
                parts.append(self.assignment(lay.variable.name, value))
        return "{" + ", ".join(parts) + "}"

    # ------------------------------------------------------------------ formulas and lines
    def formula(self, formula: ast.Formula) -> str:
        """A formula of the game (finite-domain) in the task's words: ``c_robot1' = 2`` becomes
        ``robot1.in(r3)'``, ``robot1_glass`` becomes ``robot1.glass``."""
        return ast.to_text(self._words(formula))

    def _prop(self, variable: str, arg: str | None, primed: bool) -> ast.Formula | None:
        word = self.names.get(variable)
        if word is None or "." not in word:
            return None
        robot, name = word.split(".", 1)
        return ast.Prop(robot, name, arg, primed)

    def _term(self, t):
        if isinstance(t, ast.IntVar):
            return ast.IntVar(self.name(t.name), t.primed, pos=t.pos)
        if isinstance(t, ast.Add):
            return ast.Add(self._term(t.left), self._term(t.right))
        return t

    def _words(self, f):
        if isinstance(f, ast.Var):
            return self._prop(f.name, None, f.primed) or f
        if isinstance(f, ast.Compare) and f.op in ("=", "!=") and isinstance(f.left, ast.IntVar) \
                and isinstance(f.right, ast.IntConst):
            label = self.value(f.left.name, f.right.value)
            prop = self._prop(f.left.name, label, f.left.primed) if isinstance(label, str) else None
            if prop is not None:
                return prop if f.op == "=" else ast.Not(prop)
        if isinstance(f, ast.Compare):
            return ast.Compare(f.op, self._term(f.left), self._term(f.right))
        if isinstance(f, ast.Not):
            return ast.Not(self._words(f.arg))
        if isinstance(f, (ast.And, ast.Or, ast.AtMostOne, ast.ExactlyOne)):
            return type(f)(tuple(self._words(a) for a in f.args))
        if isinstance(f, (ast.Implies, ast.Iff, ast.Xor)):
            return type(f)(self._words(f.left), self._words(f.right))
        return f

    def line(self, part: str, index: int) -> tuple[int | None, str] | None:
        """The task file's ``(line, text)`` of formula ``index`` of ``part`` of the source game."""
        lines = self.lines.get(part, ())
        return lines[index] if 0 <= index < len(lines) else None

    def where(self, part: str, index: int, formula: ast.Formula | None = None) -> str:
        """Formula ``index`` of ``part`` of the source game as the task says it:
        ``task.yaml:13: robot1.glass' -> robot1.heading(r2)'`` (``line 13: ...`` when the file
        is not known), else the formula in the task's words, marked ``generated`` when the
        motion model added it to a task."""
        located = self.line(part, index)
        if located is not None:
            number, text = located
            if number is None:
                return text
            return f"{self.file}:{number}: {text}" if self.file else f"line {number}: {text}"
        if formula is None:
            formula = getattr(self.game, part)[index]
        kind = "generated: " if self.from_task else ""
        return f"{kind}{self.formula(formula)}"

    def describe(self, part: str, index: int, formula: ast.Formula | None = None) -> str:
        """``sys_safety task.yaml:13: robot1.glass' -> robot1.heading(r2)'`` (see :meth:`where`)."""
        return f"{part} {self.where(part, index, formula)}"
