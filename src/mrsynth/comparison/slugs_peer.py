"""Peer: decide realizability with the ``slugs`` binary, when one is on ``PATH``.

The bit-level game is written with :func:`mrsynth.interop.write_slugsin` (slugs' own bit
names, so both tools read the same bits) and given to ``slugs --fixedPointRecycling``: with no
strategy option slugs checks realizability only, and fixed-point recycling is its fastest way to
do so; with the robotics initial semantics also ``--sysInitRoboticsSemantics``.  slugs writes its verdict on
stderr as ``RESULT: Specification is realizable.`` or ``... unrealizable.``.  The time is the
wall time of the slugs process (including its start and parsing), measured here.

References
----------
R. Ehlers, V. Raman. Slugs: Extensible GR(1) synthesis. CAV 2016.
"""

from __future__ import annotations

import functools
import os
import shutil
import subprocess
import tempfile
import time

from ..errors import SolverError
from ..game.bits import BitGame
from ..game.game import InitSemantics
from ..interop.slugsin_writer import write_slugsin
from ..solvers.synthesis import SynthesisResult
from .lifetime import die_with_parent

#: the environment variables that name the slugs binary, first found wins (default: ``slugs``
#: on PATH); ``SLUGS`` is what ``shared/tools/build-slugs``-style build notes export
SLUGS_ENVS = ("MRSYNTH_SLUGS", "SLUGS")
SLUGS_ENV = SLUGS_ENVS[0]

REALIZABLE_LINE = "RESULT: Specification is realizable."
UNREALIZABLE_LINE = "RESULT: Specification is unrealizable."


def slugs_binary() -> str | None:
    """The path of the slugs binary: ``$MRSYNTH_SLUGS``, ``$SLUGS`` or ``slugs`` on PATH, else
    ``None``."""
    named = next((os.environ[v] for v in SLUGS_ENVS if os.environ.get(v)), "slugs")
    return shutil.which(named)


def unavailable_reason() -> str | None:
    """Why slugs cannot run here, or ``None`` when it can."""
    if slugs_binary() is None:
        return "slugs: not found on PATH"
    return None


def solve(bitgame: BitGame, *, strategy: bool = False) -> SynthesisResult:
    """Decide realizability of ``bitgame`` with slugs (``strategy`` is ignored: none is built).

    Raises
    ------
    SolverError
        When slugs is not found, fails, or prints no verdict.
    """

    binary = slugs_binary()
    if binary is None:
        raise SolverError("slugs: not found on PATH")
    text = write_slugsin(bitgame)
    with tempfile.TemporaryDirectory(prefix="mrsynth-slugs-") as tmp:
        path = os.path.join(tmp, "game.slugsin")
        with open(path, "w") as fh:
            fh.write(text)
        # without a strategy option slugs checks realizability only; fixed-point recycling is
        # its fastest way to do so (the same recycling mrsynth's fixpoint does)
        cmd = [binary, "--fixedPointRecycling"]
        if bitgame.game.init_semantics is InitSemantics.ROBOTICS:
            cmd.append("--sysInitRoboticsSemantics")
        cmd.append(path)
        start = time.perf_counter()
        # slugs goes with the run's process when that is killed at the time limit
        proc = subprocess.run(cmd, capture_output=True, text=True, check=False,
                              preexec_fn=functools.partial(die_with_parent, os.getpid()))
        seconds = time.perf_counter() - start
    lines = {line.strip() for line in (proc.stderr + "\n" + proc.stdout).splitlines()}
    if REALIZABLE_LINE in lines:
        realizable = True
    elif UNREALIZABLE_LINE in lines:
        realizable = False
    else:
        tail = (proc.stderr or proc.stdout).strip().splitlines()[-3:]
        raise SolverError(f"slugs exited {proc.returncode} without a verdict: {' | '.join(tail)}")
    return SynthesisResult(realizable=realizable, solver="slugs", seconds=seconds,
                           stats={"returncode": proc.returncode})
