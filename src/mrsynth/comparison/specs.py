"""What a comparison solves: specifications (files or in-memory tasks) and the runs over them.

A :class:`Spec` is a task file, a slugs file or an in-memory :class:`~mrsynth.task.task.Task`
(such as :func:`mrsynth.comparison.families.patrol`); a :class:`Run` is one spec under one motion
encoding, one region encoding and one solver.  Both are small picklable values, so that a run can
be sent to the child process that carries it out, which builds the game itself.

Examples
--------
>>> spec = Spec.parse("patrol:2:3x3")
>>> spec.label, spec.motion_applies
('patrol-2r-3x3', True)
>>> Spec.parse("game.slugsin").motion_applies
False
>>> len(plan([spec], motions=["interleaved"], region_encodings=["binary", "onehot"],
...           backends=["pysat", "z3"]))
4
"""

from __future__ import annotations

import hashlib
import os
import re
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Iterable, Sequence

from ..encodings import EncodingOptions, encode
from ..errors import SpecError
from ..game.bits import BitGame, bit_blast
from ..game.game import InitSemantics
from ..spec.formats import read_game_file
from ..spec.loading import LoadOptions, is_task_file, load_bitgame
from ..task.task import Task
from ..task.taskfile import load_task
from .families import patrol

#: the text of the encoding column where the motion encoding does not apply (slugs files)
NO_MOTION = "-"

_FAMILY = re.compile(r"^patrol:(\d+):(\d+)x(\d+)(:sensors)?$")


@dataclass(frozen=True)
class Spec:
    """A specification to compare: a file (``path``) or an in-memory task (``task``).

    Attributes
    ----------
    label
        How rows name it (the path as given, or the task's name).
    path
        A task file (``.yaml``) or slugs file (``.structuredslugs``, ``.slugsin``).
    task
        An in-memory task (exclusive with ``path``).
    """

    label: str
    path: str | None = None
    task: Task | None = None

    def __post_init__(self) -> None:
        if (self.path is None) == (self.task is None):
            raise SpecError("a compared spec is a file or a task, exactly one of them")

    @classmethod
    def from_path(cls, path: str | os.PathLike) -> "Spec":
        return cls(label=str(path), path=str(path))

    @classmethod
    def from_task(cls, task: Task, label: str | None = None) -> "Spec":
        return cls(label=label or task.name, task=task)

    @classmethod
    def parse(cls, text: str) -> "Spec":
        """A spec from the command line: a file path, or ``patrol:K:RxC[:sensors]``."""
        m = _FAMILY.match(text)
        if m:

            k, rows, cols = (int(g) for g in m.groups()[:3])
            return cls.from_task(patrol(k, rows, cols, sensors=bool(m.group(4))))
        if text.startswith("patrol:"):
            raise SpecError(f"bad family spec {text!r}", expected="patrol:K:RxC or "
                            "patrol:K:RxC:sensors, such as patrol:2:3x3")
        return cls.from_path(text)

    def check(self) -> None:
        """Read the spec's file, to report a bad file before any run starts.

        Raises
        ------
        SpecError
            For a file that does not parse (with its location).
        OSError
            For a file that cannot be read.
        """
        if self.path is None:
            return
        if is_task_file(self.path):

            load_task(self.path)
        else:

            read_game_file(self.path)

    def content_hash(self) -> str:
        """SHA-256 (hex) of what the spec says: the file's bytes, or the in-memory task's text.

        Raises
        ------
        OSError
            For a file that cannot be read.
        """

        data = Path(self.path).read_bytes() if self.path is not None else repr(self.task).encode()
        return hashlib.sha256(data).hexdigest()

    @property
    def motion_applies(self) -> bool:
        """Whether the spec is a task (so a motion encoding applies), not a slugs game."""
        return self.task is not None or is_task_file(self.path)

    def bitgame(self, motion: str | None, region_encoding: str,
                options: LoadOptions | None = None) -> BitGame:
        """Build the bit-level game (``motion`` is ignored for slugs files).

        Raises
        ------
        SpecError
            As :func:`mrsynth.spec.loading.load_bitgame` and :func:`mrsynth.encodings.encode_bits`.
        """
        base = options or LoadOptions()
        if self.task is not None:


            enc = EncodingOptions(region_encoding=region_encoding,
                                  at_most_one_completion=base.at_most_one_completion,
                                  fairness=base.fairness)
            game = encode(self.task, motion, enc)
            if base.robotics_semantics:
                game = replace(game, init_semantics=InitSemantics.ROBOTICS)
            return bit_blast(game, region_encoding)
        opts = LoadOptions(motion=motion or base.motion, region_encoding=region_encoding,
                           at_most_one_completion=base.at_most_one_completion,
                           fairness=base.fairness, robotics_semantics=base.robotics_semantics)
        return load_bitgame(Path(self.path), opts)


@dataclass(frozen=True)
class Run:
    """One cell of a comparison: a spec, a motion encoding, a region encoding and a solver.

    ``motion`` is ``None`` for slugs files, where no motion encoding applies.
    """

    spec: Spec
    motion: str | None
    region_encoding: str
    backend: str
    load_options: LoadOptions = LoadOptions()

    @property
    def encoding_label(self) -> str:
        return self.motion or NO_MOTION

    @property
    def game_key(self) -> tuple[str, str, str]:
        """Runs with equal keys solve the same game: their answers must agree."""
        return (self.spec.label, self.encoding_label, self.region_encoding)

    def bitgame(self) -> BitGame:
        return self.spec.bitgame(self.motion, self.region_encoding, self.load_options)


def plan(specs: Iterable[Spec], *, motions: Sequence[str], region_encodings: Sequence[str],
         backends: Sequence[str], load_options: LoadOptions | None = None) -> list[Run]:
    """Every combination, in the order spec, motion, region encoding, solver.

    A slugs file gets one run per region encoding and solver (no motion encoding applies).
    """
    opts = load_options or LoadOptions()
    runs = []
    for spec in specs:
        for motion in (motions if spec.motion_applies else (None,)):
            for regions in region_encodings:
                for backend in backends:
                    runs.append(Run(spec, motion, regions, backend, opts))
    return runs
