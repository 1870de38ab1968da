"""The parts of a specification that an explanation may blame, each one a *candidate*.

A candidate is one line of the task or slugs file (an initial, safety or liveness line of one
side), or a named group of the constraints a motion encoding generates for a task file.  Each
candidate knows where its formulas sit in the bit-level game (``(part, index)`` pairs into
:attr:`BitGame.game <mrsynth.game.bits.BitGame>`), so that a game without some candidates can be
built by leaving those formulas out.  Formulas that belong to no candidate (the range and
exactly-one constraints of bit-blasting) are always kept.

Generated groups of a task file, by the formulas the encodings of :mod:`mrsynth.encodings`
write before the user's lines (told apart by the robots whose region variables a formula
mentions, as listed in :mod:`mrsynth.encodings.names`):

===============  ===========================  ==============================================
side / section   group                        formulas
===============  ===========================  ==============================================
sys_safety       "<robot>'s topology"         the moves of one robot's region variables
sys_safety       "one robot at a time"        ``atmostone(loc_1' != loc_1, ...)``
sys_safety       "no two robots in one        ``loc_i' != loc_j'``, ``a_i' != a_j'``,
                 region"                      ``a_i' != c_j'`` (proximity)
env_safety       "<robot>'s completion"       ``c_i' = c_i | c_i' = a_i``
env_safety       "at most one completion      ``atmostone(c_1' != c_1, ...)``
                 per step"
env_liveness     "<robot>'s fairness"         ``c_i' = a_i | a_i' != a_i`` (or per region)
===============  ===========================  ==============================================

The start regions (``loc_i = start``, ``a_i = start``, ``c_i = start``) are no candidates: they
are the set-up the task is about, not a requirement one could drop, and they stay in every game.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import yaml

from ..encodings import names
from ..game.bits import BitGame
from ..game.game import Game, InitSemantics
from ..interop.sections import split_sections
from ..logic import ast
from ..task.task import Task

#: The parts each side of the game owns.
SIDES: dict[str, tuple[str, ...]] = {
    "sys": ("sys_init", "sys_safety", "sys_liveness"),
    "env": ("env_init", "env_safety", "env_liveness"),
}

#: The section name of generated groups in reports.
MOTION = "motion"

Slot = tuple[str, int]


@dataclass(frozen=True)
class Candidate:
    """One line of the specification file, or one named group of generated constraints.

    Attributes
    ----------
    part
        The game part the formulas belong to (``sys_safety``, ``env_init``, ...).
    slots
        ``(part, index)`` of each formula in the bit-level game.
    line
        The 1-based line of the file (``None`` for a group, or a game that came from no file).
    formula
        The line's text as written (a group: a description of its formulas).
    group
        The group's name (``None`` for a line of the file).
    file
        The file the line is in (``None`` for a group, or a game that came from no file).
    """

    part: str
    slots: tuple[Slot, ...]
    line: int | None = None
    formula: str = ""
    group: str | None = None
    file: str | None = field(default=None, compare=False)

    @property
    def section(self) -> str:
        """The file's section (``sys_safety``, ...); ``motion`` for a generated group."""
        return MOTION if self.is_group else self.part

    @property
    def name(self) -> str | None:
        """A generated group's name (``None`` for a line)."""
        return self.group

    @property
    def is_group(self) -> bool:
        return self.group is not None

    @property
    def is_liveness(self) -> bool:
        return self.part.endswith("_liveness")

    def to_json(self) -> dict[str, Any]:
        """``{"section", "line", "formula"}``, or ``{"section": "motion", "name"}`` for a group."""
        if self.is_group:
            return {"section": MOTION, "name": self.group, "part": self.part}
        return {"section": self.part, "line": self.line, "formula": self.formula}

    def label(self, file: str | None = None) -> str:
        """A one-line reference: ``file:line section: formula`` or ``motion: name``."""
        if self.is_group:
            return f"motion: {self.group}"
        where = ":".join(str(p) for p in (file, self.line) if p is not None)
        return f"{where + ' ' if where else ''}{self.part}: {self.formula}"


def candidates(bitgame: BitGame, side: str = "sys") -> tuple[Candidate, ...]:
    """The candidates of one side (``"sys"`` guarantees or ``"env"`` assumptions) of a game.

    Under slugs' robotics initial semantics (every state of both initial conditions must win)
    leaving out a system initial line can make a game harder, so those lines are no candidates
    there and stay in every game.

    Parameters
    ----------
    bitgame
        A game from :func:`mrsynth.spec.loading.load_bitgame` or :func:`mrsynth.encodings.encode_bits`
        (the file's lines are found through ``bitgame.source.meta``), or any bit-blasted game
        (its lines are then numbered by position only, ``line`` ``None``).
    """
    src, game = bitgame.source, bitgame.game
    task = src.meta.get("task")
    task = task if isinstance(task, Task) else None
    lines = _file_lines(src, task)
    path = (task.source if task is not None else None) or src.meta.get("file") \
        or bitgame.meta.get("spec_file")
    path = str(path) if path and lines else None
    out: list[Candidate] = []
    for part in SIDES[side]:
        if part == "sys_init" and src.init_semantics is InitSemantics.ROBOTICS:
            continue
        offset = len(getattr(game, part)) - len(getattr(src, part))
        formulas = getattr(src, part)
        user = getattr(task, part) if task is not None else formulas
        generated = len(formulas) - len(user)
        if generated and not part.endswith("_init"):
            out.extend(_groups(part, formulas[:generated], offset, task))
        located = lines.get(part, [])
        for k, f in enumerate(user):
            line, text = located[k] if k < len(located) else (None, ast.to_text(f))
            out.append(Candidate(part, ((part, offset + generated + k),), line, text,
                                 file=path if line is not None else None))
    return tuple(out)


def restrict(bitgame: BitGame, dropped: list[Candidate] | tuple[Candidate, ...],
             **replace_parts: tuple[ast.Formula, ...]) -> BitGame:
    """``bitgame`` without the formulas of ``dropped`` (and with any part replaced outright)."""

    gone = {slot for c in dropped for slot in c.slots}
    game = bitgame.game
    parts = {}
    for part in SIDES["sys"] + SIDES["env"]:
        formulas = getattr(game, part)
        parts[part] = tuple(f for k, f in enumerate(formulas) if (part, k) not in gone)
    parts.update(replace_parts)
    return replace(bitgame, game=replace(game, **parts))


# ----------------------------------------------------------------------------- groups


def _robot_of(task: Task) -> dict[str, str]:
    out = {}
    for r in task.robot_names:
        for v in (names.sensed(r), names.activation(r), names.location(r)):
            out[v] = r
    return out


def _group_name(part: str, f: ast.Formula, robots: list[str]) -> str:
    if part == "sys_safety":
        if isinstance(f, ast.AtMostOne):
            return "one robot at a time"
        if len(robots) == 1:
            return f"{robots[0]}'s topology"
        return "no two robots in one region"
    if part == "env_safety":
        if isinstance(f, ast.AtMostOne):
            return "at most one completion per step"
        return f"{robots[0]}'s completion" if len(robots) == 1 else "completion"
    return f"{robots[0]}'s fairness" if len(robots) == 1 else "fairness"


def _groups(part: str, formulas, offset: int, task: Task | None) -> list[Candidate]:
    """The named groups of a part's generated formulas (in order of first appearance)."""
    if task is None:
        return [Candidate(part, ((part, offset + k),), None, ast.to_text(f))
                for k, f in enumerate(formulas)]
    owner = _robot_of(task)
    slots: dict[str, list[Slot]] = {}
    for k, f in enumerate(formulas):
        robots = sorted({owner[a.name] for a in ast.atoms(f) if a.name in owner},
                        key=task.robot_names.index)
        name = _group_name(part, f, robots)
        slots.setdefault(name, []).append((part, offset + k))
    return [Candidate(part, tuple(s), None, f"{len(s)} generated formula{'s' * (len(s) != 1)}",
                      name) for name, s in slots.items()]


# ----------------------------------------------------------------------------- file lines


def _file_lines(src: Game, task: Task | None) -> dict[str, list[tuple[int, str]]]:
    """Per part, the 1-based line and text of each line of the file the game came from.

    A reader that records them itself (``meta["lines"]``, as gr1c's ``.spc`` reader does, whose
    sections are not lines) is taken at its word.
    """
    if task is None and isinstance(src.meta.get("lines"), dict):
        return src.meta["lines"]
    path = task.source if task is not None else src.meta.get("file")
    if not path or not os.path.isfile(path):
        return {}
    try:
        text = Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError):
        return {}
    if task is not None:
        return _yaml_lines(text)

    doc = split_sections(text, path, format_name=src.meta.get("format", "slugs"))
    return {part: [(ln.number, ln.text) for ln in lines] for part, lines in doc.lines.items()}


def _yaml_lines(text: str) -> dict[str, list[tuple[int, str]]]:
    """The line and text of each item of the formula sections of a task file (already valid)."""
    root = yaml.compose(text, Loader=yaml.SafeLoader)
    out: dict[str, list[tuple[int, str]]] = {}
    if not isinstance(root, yaml.MappingNode):
        return out
    for key, value in root.value:
        if isinstance(value, yaml.SequenceNode) and key.value in SIDES["sys"] + SIDES["env"]:
            out[key.value] = [(item.start_mark.line + 1, str(item.value).strip())
                              for item in value.value]
    return out
