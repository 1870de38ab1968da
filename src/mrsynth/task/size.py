"""A counted estimate of the game a task becomes, checked before anything is built.

Building the game of a task writes, for every robot, formulas over its region variables for
every region (topology, fairness, the range of the variable), each as long as the variable has
bits.  The work and memory of that construction (and the size of the game the solve gets) grow
with

    regions x robots x bits,   bits = max(1, ceil(log2 regions))

which :func:`estimate` counts from the numbers alone.  A grid is checked against the limit
(:data:`DEFAULT_LIMIT`, or the environment variable :data:`LIMIT_VARIABLE`) before its regions
are made, so that ``grid: {rows: 1, cols: 100000000000}`` is refused at once, with a message
that says what the limit is and how to raise it.  At the default limit, building takes about
3 KB per unit of the estimate (measured on one-row grids), a few GB at most.
"""

from __future__ import annotations

import os
from typing import Mapping

from ..errors import GameSizeError

#: the environment variable that sets the limit (a positive integer, or 0 for none)
LIMIT_VARIABLE = "MRSYNTH_MAX_GAME_SIZE"

#: the default limit on :func:`estimate`: 1,000,000 is a 20,000-cell grid for 3 robots, or
#: 300x300 for one; about 3 GB while building
DEFAULT_LIMIT = 1_000_000


def bits(regions: int) -> int:
    """The bits of one region variable in the binary encoding (at least 1)."""
    return max(1, (regions - 1).bit_length())


def estimate(regions: int, robots: int) -> int:
    """``regions x robots x bits``: the count the limit applies to."""
    return regions * max(robots, 1) * bits(regions)


def limit(environ: Mapping[str, str] | None = None) -> int | None:
    """The limit: :data:`LIMIT_VARIABLE` when set (``0``: none), else :data:`DEFAULT_LIMIT`.

    Raises
    ------
    GameSizeError
        The variable is set to something other than a non-negative integer.
    """
    text = (os.environ if environ is None else environ).get(LIMIT_VARIABLE)
    if text is None or not text.strip():
        return DEFAULT_LIMIT
    try:
        value = int(text.strip().replace("_", ""))
    except ValueError:
        value = -1
    if value < 0:
        raise GameSizeError(f"{LIMIT_VARIABLE}={text!r} is not a size limit",
                            expected="a non-negative integer (0: no limit)")
    return value or None


def check(regions: int, robots: int, *, what: str, max_size: int | None) -> None:
    """Raise unless a game of ``regions`` regions and ``robots`` robots fits ``max_size``.

    ``what`` names the workspace in the message (``"a 1 x 2000 grid"``); ``None`` means no
    limit.

    Raises
    ------
    GameSizeError
        Over the limit; the message gives the estimate, the limit and how to raise it.
    """
    if max_size is None:
        return
    size = estimate(regions, robots)
    if size > max_size:
        raise GameSizeError(
            f"{what} of {regions:,} regions for {robots} robot(s) is too large to build: "
            f"regions x robots x bits = {regions:,} x {max(robots, 1)} x {bits(regions)} = "
            f"{size:,}, over the size limit {max_size:,}; raise it with the environment "
            f"variable {LIMIT_VARIABLE}=N (0: no limit)")
