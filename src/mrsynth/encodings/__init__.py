"""Motion encodings: pure functions from a :class:`~mrsynth.task.task.Task` to a GR(1) game.

:func:`encode` gives the finite-domain :class:`~mrsynth.game.game.Game` (region variables are
enumerations); :func:`encode_bits` bit-blasts it with the chosen region encoding.  Nothing here
holds a solver: an encoding only writes formulas.  The variable names are listed in
:mod:`mrsynth.encodings.names`.

Examples
--------
>>> from mrsynth.task.taskfile import parse_task
>>> task = parse_task('''
... workspace: {grid: {rows: 1, cols: 2}}
... robots: [{name: bot, start: r1}]
... sys_liveness: [bot.in(r2)]
... ''')
>>> game = encode(task, "interleaved")
>>> [v.name for v in game.inputs], [v.name for v in game.outputs]
(['c_bot'], ['a_bot'])
>>> encode_bits(task, "one-at-a-time", EncodingOptions(region_encoding="onehot")).output_bits
('loc_bot@=r1', 'loc_bot@=r2')
"""

from __future__ import annotations

from ..errors import SpecError
from ..game.bits import BitGame, bit_blast
from ..game.game import Game
from ..task.task import Task
from . import names
from .interleaved import encode_interleaved
from .one_at_a_time import encode_one_at_a_time
from .options import FAIRNESS, MOTIONS, EncodingOptions

__all__ = ["EncodingOptions", "FAIRNESS", "MOTIONS", "encode", "encode_bits",
           "encode_interleaved", "encode_one_at_a_time", "names"]


def encode(task: Task, motion: str = "interleaved", options: EncodingOptions | None = None
           ) -> Game:
    """The finite-domain GR(1) game of ``task`` under ``motion``.

    Parameters
    ----------
    task
        The task (its formulas over robot propositions).
    motion
        ``"interleaved"`` (SEMANTICS.md section 2b) or ``"one-at-a-time"`` (section 2a).
    options
        The encoding options; the defaults when ``None``.

    Raises
    ------
    SpecError
        On an unknown motion, or formulas that do not fit the game (located in the task file).
    """
    options = EncodingOptions() if options is None else options
    if not isinstance(options, EncodingOptions):
        raise SpecError(f"not encoding options: {options!r}", expected="an EncodingOptions")
    if motion not in MOTIONS:
        raise SpecError(f"unknown motion {motion!r}", expected=" or ".join(MOTIONS))
    build = encode_interleaved if motion == "interleaved" else encode_one_at_a_time
    try:
        return build(task, options)
    except SpecError as err:
        raise err.located(file=task.source)


def encode_bits(task: Task, motion: str = "interleaved", options: EncodingOptions | None = None
                ) -> BitGame:
    """The Boolean game of ``task``: :func:`encode`, bit-blasted with ``options.region_encoding``.

    Raises
    ------
    SpecError
        As :func:`encode`.
    """
    options = EncodingOptions() if options is None else options
    game = encode(task, motion, options)
    try:
        return bit_blast(game, options.region_encoding)
    except SpecError as err:
        raise err.located(file=task.source)
