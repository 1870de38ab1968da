"""Games from specification files: the loading functions of :mod:`mrsynth.api`.

Kept apart from the rest of the API so that a command that only loads and solves a game (``mrsynth
synth``) imports only what that needs.
"""

from __future__ import annotations

import os
from typing import Any, Callable, Union

from ..errors import MrsynthError
from ..game.bits import BitGame
from ..spec.loading import load_bitgame, load_task_text
from ..spec.provenance import merge

PathLike = Union[str, os.PathLike]
GameLike = Union[BitGame, PathLike]


def given_options(motion, region_encoding, fairness, at_most_one_completion, robotics_semantics
           ) -> dict[str, Any]:
    return {"motion": motion, "region_encoding": region_encoding, "fairness": fairness,
            "at_most_one_completion": at_most_one_completion,
            "robotics_semantics": robotics_semantics}


def load(path: PathLike | dict, *, motion: str | None = None, region_encoding: str | None = None,
         fairness: str | None = None, at_most_one_completion: bool | None = None,
         robotics_semantics: bool | None = None,
         check: Callable[..., None] | None = None) -> BitGame:
    """Read a task file (``.yaml``), a slugs file or a gr1c ``.spc`` file; build its bit-level game.

    Parameters
    ----------
    path
        The specification file; or a task as a dict (the task file's mapping, as
        ``yaml.safe_load`` gives it); or a task file's text when it holds a line break (as
        :func:`loads`).
    motion
        ``"interleaved"`` (default: activation and completion apart) or ``"one-at-a-time"``;
        task files only.
    region_encoding
        ``"binary"`` (default) or ``"onehot"``: how region and integer variables become bits.
    fairness
        ``"per-robot"`` (default) or ``"per-region"`` completion fairness (interleaved only).
    at_most_one_completion
        The interleaving assumption (default ``True``).
    robotics_semantics
        Every state satisfying both initial conditions must be winning (default ``False``).
    check
        Called with counters during the construction; it may raise to stop it (as
        :func:`synthesize` does with its timeout), see :func:`mrsynth.spec.loading.load_bitgame`.

    Returns
    -------
    BitGame
        The game; its ``meta`` records the file, its hash and these options.

    Raises
    ------
    SpecError
        The file is malformed or of an unknown kind (with file, line and column);
        :class:`~mrsynth.errors.GameSizeError` when a task's game is over the size limit of
        :mod:`mrsynth.task.size`.
    OSError
        The file cannot be read.
    """

    options = merge(given_options(motion, region_encoding, fairness, at_most_one_completion,
                           robotics_semantics), None)
    if isinstance(path, dict):
        import yaml

        text = yaml.safe_dump(path, sort_keys=False, default_flow_style=False)
        return load_task_text(text, options, filename="<dict>")
    if isinstance(path, str) and "\n" in path:
        return load_task_text(path, options)
    if not isinstance(path, (str, os.PathLike)):
        raise MrsynthError(f"load takes a path, a task file's text or a dict, not "
                           f"{type(path).__name__}")
    return load_bitgame(path, options, check=check)


def loads(text: str, *, motion: str | None = None, region_encoding: str | None = None,
          fairness: str | None = None, at_most_one_completion: bool | None = None,
          robotics_semantics: bool | None = None) -> BitGame:
    """The bit-level game of a task file's text (YAML), with the options of :func:`load`.

    Errors name the text ``<text>`` with the line and column inside it.

    Examples
    --------
    >>> game = loads("workspace: {grid: {rows: 1, cols: 2}}\n"
    ...              "robots: [{name: robot1, start: r1}]\n"
    ...              "sys_liveness: [robot1.in(r2)]\n")
    >>> game
    BitGame('task', interleaved, binary regions: 1 robot, 2 regions, 2 variables, 2 state bits (1 env, 1 sys), goals 1 env, 1 sys)
    """
    if not isinstance(text, str):
        raise MrsynthError(f"loads takes a task file's text, not {type(text).__name__}")
    options = merge(given_options(motion, region_encoding, fairness, at_most_one_completion,
                           robotics_semantics), None)
    return load_task_text(text, options)


def game_of(game_or_path: GameLike, check: Callable[..., None] | None = None,
          **given: Any) -> BitGame:
    if isinstance(game_or_path, BitGame):
        if any(v is not None for v in given.values()):
            raise MrsynthError("load options apply to a file, not to a game already built "
                               "(pass the path, or load the game with them)")
        return game_or_path
    return load(game_or_path, check=check, **given)


def game_summary(bitgame: BitGame) -> dict[str, Any]:
    """The size of a game: variables, bits and goals."""
    src = bitgame.source
    return {
        "name": src.name,
        "variables": len(src.variables),
        "inputs": len(src.inputs),
        "outputs": len(src.outputs),
        "bits": len(bitgame.state_bits),
        "input_bits": len(bitgame.input_bits),
        "output_bits": len(bitgame.output_bits),
        "env_goals": len(src.env_liveness),
        "sys_goals": len(src.sys_liveness),
    }
