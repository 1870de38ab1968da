"""Which picture format a file name asks for, and writing a figure in it.

The suffix decides: ``.png`` (raster, at the given dpi), ``.svg`` and ``.pdf`` (vector), all
written by matplotlib; any other suffix is refused by name, so that no file holds a format its
name does not say.
"""

from __future__ import annotations

import io
import os
from pathlib import Path
from typing import TYPE_CHECKING

from ..errors import MrsynthError

if TYPE_CHECKING:
    from matplotlib.figure import Figure

#: suffix -> matplotlib's format name
FORMATS = {".png": "png", ".svg": "svg", ".pdf": "pdf"}


def picture_format(path: str | os.PathLike, option: str = "the picture") -> str:
    """The format ``path``'s suffix asks for.

    Raises
    ------
    MrsynthError
        A suffix that is not one of :data:`FORMATS`, naming ``option`` and the suffixes.
    """
    suffix = Path(path).suffix.lower()
    if suffix not in FORMATS:
        raise MrsynthError(f"{option} {path}: cannot write {suffix or 'a file without a suffix'}"
                           f"; the supported suffixes are {', '.join(FORMATS)}")
    return FORMATS[suffix]


def write_figure(fig: Figure, path: str | os.PathLike, *, dpi: int,
                 option: str = "the picture") -> bytes:
    """Write ``fig`` to ``path`` in the format of its suffix; return the bytes written."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    fmt = picture_format(path, option)
    FigureCanvasAgg(fig)
    buf = io.BytesIO()
    metadata = {"Creator": "mrsynth"} if fmt in ("svg", "pdf") else None
    fig.savefig(buf, format=fmt, dpi=dpi, metadata=metadata)
    data = buf.getvalue()
    with open(path, "wb") as out:
        out.write(data)
    return data
