"""A figure as PNG bytes, written to a file when asked: the one output path of the pictures."""

from __future__ import annotations

import io
import os
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from matplotlib.figure import Figure



def figure_png(fig: Figure, path: str | os.PathLike | None = None, *, dpi: int) -> bytes:
    """The PNG bytes of ``fig`` (on the Agg canvas); also written to ``path`` when given."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    FigureCanvasAgg(fig)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    data = buf.getvalue()
    if path is not None:
        with open(path, "wb") as out:
            out.write(data)
    return data
