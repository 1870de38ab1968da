"""Load a specification file of any supported kind into a bit-level game.

Task files (``.yaml``/``.yml``) go through a motion encoding; slugs files (``.structuredslugs``,
``.slugsin``) and gr1c files (``.spc``) are games already.  Shared by the command line,
:mod:`mrsynth.comparison` and :mod:`mrsynth.sim`.
"""

from __future__ import annotations

import hashlib
import os
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Callable

from ..encodings import EncodingOptions, encode
from ..errors import SpecError
from ..game.bits import BitGame, bit_blast
from ..game.game import InitSemantics
from ..task.taskfile import load_task, parse_task
from .formats import READERS, read_game_file

TASK_SUFFIXES = (".yaml", ".yml")


@dataclass(frozen=True)
class LoadOptions:
    """How to turn a file into a bit-level game.

    ``motion`` and the encoding options apply to task files; ``region_encoding`` is also the
    encoding of a slugs file's integer variables; ``robotics_semantics`` switches any game to
    slugs' ``--sysInitRoboticsSemantics``.
    """

    motion: str = "interleaved"
    region_encoding: str = "binary"
    at_most_one_completion: bool = True
    fairness: str = "per-robot"
    robotics_semantics: bool = False


def file_sha256(path: str | os.PathLike) -> str:
    """The SHA-256 (hex) of a file's bytes: the content hash strategies record of their spec."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def _encode(task, options: LoadOptions, where: str):
    enc = EncodingOptions(region_encoding=options.region_encoding,
                          at_most_one_completion=options.at_most_one_completion,
                          fairness=options.fairness)
    try:
        return encode(task, options.motion, enc)
    except SpecError as err:
        raise err.located(file=where)


def _bits(game, options: LoadOptions, where: str, check=None) -> BitGame:
    if options.robotics_semantics:
        game = replace(game, init_semantics=InitSemantics.ROBOTICS)
    try:
        if check is not None:
            check(step="bit-blasting")
        return bit_blast(game, options.region_encoding, check=check)
    except SpecError as err:
        raise err.located(file=where)


def load_task_text(text: str, options: LoadOptions = LoadOptions(), *,
                   filename: str = "<text>") -> BitGame:
    """The bit-level game of a task file's text (YAML); ``filename`` names it in errors.

    The game's ``meta`` records ``spec_file`` as ``filename`` and the SHA-256 of the text.

    Raises
    ------
    SpecError
        Anything wrong in the text, with its line and column.
    """
    bitgame = _bits(_encode(parse_task(text, filename), options, filename), options, filename)
    bitgame.meta.update({"spec_file": filename, "load_options": options,
                         "spec_sha256": hashlib.sha256(text.encode("utf-8")).hexdigest()})
    return bitgame


def is_task_file(path: str | os.PathLike) -> bool:
    return Path(path).suffix.lower() in TASK_SUFFIXES


def load_bitgame(path: str | os.PathLike, options: LoadOptions = LoadOptions(), *,
                 check: Callable[..., None] | None = None) -> BitGame:
    """Read ``path`` and build its bit-level game.

    ``check``, when given, is called with counters (``step``, ``formulas``) between the steps
    of the construction and before each formula is bit-blasted: a deadline's check
    (:meth:`mrsynth.solvers.progress.Monitor.check` with the stage ``"load"``), which may
    raise to stop the construction.  A task file is read with the size limit of
    :mod:`mrsynth.task.size`.

    The game's ``meta`` records the file (``spec_file``), its SHA-256 (``spec_sha256``) and
    ``options`` (``load_options``), which strategies made from it carry into their files
    (:mod:`mrsynth.spec.provenance`).

    Raises
    ------
    SpecError
        For an unknown file kind or anything wrong inside the file (with its location).
    """
    suffix = Path(path).suffix.lower()
    if suffix in TASK_SUFFIXES:
        task = load_task(path)
        if check is not None:
            check(step="motion encoding")
        game = _encode(task, options, str(path))
    else:
        if suffix not in READERS:
            raise SpecError(f"unknown kind of specification file {Path(path).name!r}",
                            file=str(path), expected="a task file (.yaml), a slugs file "
                            "(.structuredslugs, .slugsin) or a gr1c file (.spc)")
        game = read_game_file(path)
    bitgame = _bits(game, options, str(path), check=check)
    bitgame.meta.update({"spec_file": str(path), "load_options": options,
                         "spec_sha256": file_sha256(path)})
    return bitgame
