"""Reading a game file by its suffix."""

from __future__ import annotations

import os
from pathlib import Path

from ..errors import UnsupportedError
from ..game.game import Game
from ..interop.slugsin import read_slugsin
from ..interop.structuredslugs import read_structuredslugs
from ..interop.spc import read_spc

#: File suffix -> reader.
READERS = {
    ".structuredslugs": read_structuredslugs,
    ".slugsin": read_slugsin,
    ".spc": read_spc,
}


def read_game_file(path: str | os.PathLike) -> Game:
    """Read a ``.structuredslugs``, ``.slugsin`` or gr1c ``.spc`` file, chosen by its suffix.

    Raises
    ------
    UnsupportedError
        Any other suffix.
    SpecError
        Whatever the reader finds wrong in the file.
    """
    path = Path(path)
    reader = READERS.get(path.suffix.lower())
    if reader is None:
        raise UnsupportedError(f"cannot tell the format of {path.name}", file=str(path),
                               expected="a file ending in " + " or ".join(READERS))
    return reader(path)
