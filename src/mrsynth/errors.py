"""The one exception hierarchy of mrsynth.

Every error a user can provoke with bad input is a :class:`MrsynthError`.  Errors about
input files carry the file, line and column they point at and what was expected there, so
that the command line can print exactly one message ``file:line:column: message``.
"""

from __future__ import annotations


class MrsynthError(Exception):
    """Base class of every error mrsynth raises on purpose."""


class SpecError(MrsynthError, ValueError):
    """A specification, task or strategy file is malformed.

    Parameters
    ----------
    message
        What is wrong, in the user's words.
    file, line, column
        Where it is (1-based line and column); any of them may be unknown.
    expected
        What would have been accepted there, if that can be said.
    """

    def __init__(
        self,
        message: str,
        *,
        file: str | None = None,
        line: int | None = None,
        column: int | None = None,
        expected: str | None = None,
    ) -> None:
        super().__init__(message)
        self.message = message
        self.file = file
        self.line = line
        self.column = column
        self.expected = expected

    def located(self, *, file: str | None = None, line: int | None = None,
                column: int | None = None) -> "SpecError":
        """Fill in location fields that are still unknown and return ``self``."""
        if self.file is None:
            self.file = file
        if self.line is None:
            self.line = line
        if self.column is None:
            self.column = column
        return self

    def __str__(self) -> str:
        where = ":".join(
            str(part)
            for part in (self.file or "<input>", self.line, self.column)
            if part is not None
        )
        text = f"{where}: {self.message}"
        if self.expected:
            text += f" (expected {self.expected})"
        return text


class FormulaSyntaxError(SpecError):
    """A formula does not parse."""


class UnknownNameError(SpecError):
    """A formula names a robot, region, variable or proposition that does not exist."""


class TemporalFormError(SpecError):
    """A formula uses a next operator (or a variable) where GR(1) forbids it."""


class WorkspaceError(SpecError):
    """The workspace is not a partition into adjacent polygonal regions."""


class UnsupportedError(SpecError):
    """The input uses a feature of another tool that mrsynth deliberately does not support."""


class GameSizeError(SpecError):
    """A task's game would be larger than the size limit allows building
    (:mod:`mrsynth.task.size`)."""


class SolverError(MrsynthError):
    """A back end cannot solve the game it was given."""


class GameTooLargeError(SolverError):
    """The explicit reference solver refuses a game over its size limit."""


class StrategyError(MrsynthError):
    """A strategy cannot be built, read or executed."""


class SimulationError(MrsynthError):
    """A simulated run broke one of the checks that guard it."""


class SynthesisTimeout(SolverError):
    """Solving ran past its deadline (see :class:`mrsynth.solvers.progress.Monitor`).

    ``progress`` is the last :class:`~mrsynth.solvers.progress.Progress` reached, ``limit`` the
    time limit in seconds.
    """

    def __init__(self, message: str, *, progress=None, limit: float | None = None) -> None:
        super().__init__(message)
        self.progress = progress
        self.limit = limit


class OptionsConflictError(MrsynthError):
    """An option given by the caller contradicts the one a strategy file was made with."""


class PlayError(MrsynthError):
    """A move of an interactive play (``mrsynth play``) is malformed: an unknown name, a value
    outside the variable's domain, a request without the state it was made in."""


class IllegalMoveError(PlayError):
    """A move of an interactive play that the task does not allow at this step.

    Attributes
    ----------
    broken
        The lines (as :meth:`mrsynth.explain.candidates.Candidate.to_json` gives them) the move
        breaks; empty when it breaks none but the controller lists no such step.
    """

    def __init__(self, message: str, broken: tuple = ()) -> None:
        super().__init__(message)
        self.broken = tuple(broken)


class StaleStateError(PlayError):
    """A move of an interactive play chosen in a state that is no longer the current one."""
