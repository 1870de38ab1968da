"""The line and section structure shared by slugs' two input formats.

Both ``.structuredslugs`` and ``.slugsin`` files are read line by line, as slugs reads them
(``GR1Context::init`` in ``src/synthesisContextBasics.cpp`` and ``performConversion`` in
``tools/StructuredSlugsParser/compiler.py``): a line is trimmed; an empty line or one whose first
character is ``#`` is skipped; a line starting with ``[`` switches to the section it names; every
other line belongs to the current section.  A section may appear several times; its lines are
appended.

mrsynth writes facts that slugs has no syntax for into comments that slugs skips, one per line,
before the first section: ``# mrsynth: name <game name>``, ``# mrsynth: semantics robotics`` and
``# mrsynth: labels <variable> <JSON list of labels>``.  The readers honour them, so that a game
written by mrsynth reads back unchanged; slugs ignores them.
"""

from __future__ import annotations

import functools
import importlib.resources
import json
import logging
import os
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

from .. import __version__
from ..errors import FormulaSyntaxError, SpecError, UnsupportedError
from ..game.game import Game, InitSemantics

logger = logging.getLogger(__name__)

#: Section header -> the name of the part of :class:`~mrsynth.game.game.Game` it fills
#: (``inputs`` and ``outputs`` hold declarations).
SECTIONS: dict[str, str] = {
    "[INPUT]": "inputs",
    "[OUTPUT]": "outputs",
    "[ENV_INIT]": "env_init",
    "[SYS_INIT]": "sys_init",
    "[ENV_TRANS]": "env_safety",
    "[SYS_TRANS]": "sys_safety",
    "[ENV_LIVENESS]": "env_liveness",
    "[SYS_LIVENESS]": "sys_liveness",
}

#: The part of a game -> its section header (the inverse of :data:`SECTIONS`).
HEADERS: dict[str, str] = {part: header for header, part in SECTIONS.items()}

#: The formula parts of a game, in the order slugs' files list their sections.
FORMULA_PARTS: tuple[str, ...] = tuple(part for part in SECTIONS.values()
                                       if part not in ("inputs", "outputs"))

#: Sections of slugs extensions that mrsynth names in its error message.
EXTENSION_SECTIONS = ("[OBSERVABLE_INPUT]", "[UNOBSERVABLE_INPUT]", "[CONTROLLABLE_INPUT]")

_DIRECTIVE = re.compile(r"#\s*mrsynth:\s*(?P<key>[A-Za-z_]+)\s*(?P<value>.*)$")


@dataclass(frozen=True)
class SourceLine:
    """One content line: its 1-based number, its raw text and the column its content starts at."""

    number: int
    raw: str
    column: int

    @property
    def text(self) -> str:
        return self.raw.strip()


@dataclass
class Document:
    """A file cut into sections, plus the ``# mrsynth:`` directives found in its comments."""

    filename: str | None
    lines: dict[str, list[SourceLine]] = field(
        default_factory=lambda: {k: [] for k in SECTIONS.values()})
    directives: list[tuple[str, str, int]] = field(default_factory=list)

    def directive(self, key: str) -> list[tuple[str, int]]:
        """The values (and line numbers) of every directive ``key``."""
        return [(value, number) for k, value, number in self.directives if k == key]


@functools.lru_cache(maxsize=None)
def grammar(name: str) -> str:
    """The text of one of this package's lark grammars."""
    return importlib.resources.files(__package__).joinpath(name).read_text(encoding="utf-8")


def load_source(path_or_text: str | os.PathLike, filename: str | None) -> tuple[str, str | None]:
    """Return the text to read and the file name to report.

    A :class:`os.PathLike` is always a path.  A string is text when it holds a line break (every
    non-empty specification does) or is empty, and a path otherwise.

    Raises
    ------
    SpecError
        The path cannot be read.
    """
    if isinstance(path_or_text, os.PathLike) or (
        isinstance(path_or_text, str) and path_or_text and "\n" not in path_or_text
    ):
        path = Path(path_or_text)
        try:
            text = path.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as err:
            raise SpecError(f"cannot read {path}: {err}", file=filename or str(path)) from err
        return text, filename or str(path)
    if not isinstance(path_or_text, str):
        raise TypeError(f"expected a path or the text of a file, not {type(path_or_text).__name__}")
    return path_or_text, filename


def split_sections(text: str, filename: str | None, *, format_name: str) -> Document:
    """Cut ``text`` into the eight sections of slugs' GR(1) format.

    Raises
    ------
    UnsupportedError
        A section header other than the eight (slugs extensions such as ``[OBSERVABLE_INPUT]``,
        or a misspelling).
    FormulaSyntaxError
        A content line before the first section header.
    """
    doc = Document(filename)
    current: str | None = None
    for number, raw in enumerate(text.splitlines(), start=1):
        stripped = raw.strip()
        column = len(raw) - len(raw.lstrip()) + 1
        if not stripped:
            continue
        if stripped.startswith("#"):
            match = _DIRECTIVE.match(stripped)
            if match:
                doc.directives.append((match["key"], match["value"].strip(), number))
            continue
        if stripped.startswith("["):
            header = stripped
            if format_name == "structuredslugs":
                header = header.split("#", 1)[0].strip()
            if header not in SECTIONS:
                known = " ".join(SECTIONS)
                which = ("a slugs extension" if header in EXTENSION_SECTIONS
                         else "not a section of slugs' GR(1) format")
                raise UnsupportedError(
                    f"section {header} is not supported by mrsynth ({which})",
                    file=filename, line=number, column=column, expected=f"one of {known}")
            current = SECTIONS[header]
            continue
        if current is None:
            raise FormulaSyntaxError(
                "line outside of any section", file=filename, line=number, column=column,
                expected="a section header such as [INPUT] first")
        doc.lines[current].append(SourceLine(number, raw, column))
    return doc


def game_name(doc: Document) -> str:
    """The game's name: the ``name`` directive, else the file's stem, else ``game``."""
    names = doc.directive("name")
    if names:
        return names[-1][0]
    if doc.filename:
        return Path(doc.filename).stem or "game"
    return "game"


def labels_directives(doc: Document) -> dict[str, tuple[str, ...]]:
    """Variable name -> enumeration labels, from ``# mrsynth: labels <name> <JSON list>``."""
    out: dict[str, tuple[str, ...]] = {}
    for value, number in doc.directive("labels"):
        name, _, rest = value.partition(" ")
        try:
            labels = json.loads(rest)
        except json.JSONDecodeError:
            labels = None
        if not name or not isinstance(labels, list) or not all(isinstance(x, str) for x in labels):
            logger.warning("%s:%d: ignoring malformed labels directive", doc.filename or "<input>",
                           number)
            continue
        out[name] = tuple(labels)
    return out


def init_semantics(doc: Document) -> InitSemantics:
    """The initial semantics: slugs' default unless a ``semantics`` directive says otherwise."""
    values = doc.directive("semantics")
    if values:
        try:
            return InitSemantics(values[-1][0])
        except ValueError:
            logger.warning("%s:%d: ignoring unknown semantics %r", doc.filename or "<input>",
                           values[-1][1], values[-1][0])
    return InitSemantics.FORALL_EXISTS


def header_comments(game: Game, *, format_name: str) -> list[str]:
    """The comment lines a writer puts before the first section."""
    name = " ".join(str(game.name).split())
    lines = [f"# {format_name} written by mrsynth {__version__}", f"# mrsynth: name {name}"]
    if game.init_semantics is InitSemantics.ROBOTICS:
        lines.append("# mrsynth: semantics robotics")
        lines.append("#   (run slugs with --sysInitRoboticsSemantics for the same reading)")
    return lines


def formula_sections(game: Game, write: Callable[[Any], str]) -> list[str]:
    """The lines of the six formula sections of ``game`` (:data:`FORMULA_PARTS` order): each
    header, then its formulas as ``write`` writes them, one a line, then a blank line."""
    out: list[str] = []
    for part in FORMULA_PARTS:
        out.append(HEADERS[part])
        out.extend(write(f) for f in getattr(game, part))
        out.append("")
    return out


def build_game(doc: Document, inputs, outputs, parts: dict[str, list], *, format_name: str) -> Game:
    """Assemble and validate the game a reader found; validation errors carry the file name.

    Raises
    ------
    SpecError
        Whatever :meth:`~mrsynth.game.game.Game.validate` finds (unknown names, a next operator
        or variable where GR(1) forbids it), located in ``doc.filename``.
    """
    game = Game(
        inputs=tuple(inputs),
        outputs=tuple(outputs),
        env_init=tuple(parts["env_init"]),
        sys_init=tuple(parts["sys_init"]),
        env_safety=tuple(parts["env_safety"]),
        sys_safety=tuple(parts["sys_safety"]),
        env_liveness=tuple(parts["env_liveness"]),
        sys_liveness=tuple(parts["sys_liveness"]),
        init_semantics=init_semantics(doc),
        name=game_name(doc),
        meta={"format": format_name, "file": doc.filename},
    )
    try:
        game.validate()
    except SpecError as err:
        raise err.located(file=doc.filename)
    logger.debug("%s: %s game %r with %d inputs, %d outputs, %d+%d goals",
                 doc.filename or "<input>", format_name, game.name, len(game.inputs),
                 len(game.outputs), len(game.env_liveness), len(game.sys_liveness))
    return game
