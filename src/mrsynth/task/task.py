"""A multi-robot task: workspace, robots and the user's GR(1) formulas over robot propositions.

The formulas use :class:`~mrsynth.logic.ast.Prop` atoms (``robot1.in(r4)``, ``robot1.heading(r2)``,
``robot1.glass``); a motion encoding (:mod:`mrsynth.encodings`) turns a task into a
:class:`~mrsynth.game.game.Game`.  Task files are read by :func:`mrsynth.task.taskfile.load_task`.

A :class:`Task` checks itself when it is made (:meth:`Task.validate`): every name a formula uses
exists, and every section mentions only what GR(1) lets it mention, as far as that can be said
without choosing a motion encoding.
"""

from __future__ import annotations

import html
import re
from dataclasses import dataclass, field

from ..errors import SpecError, TemporalFormError, UnknownNameError
from ..workspace import Workspace
from ..workspace.timing import check_speed
from ..logic import ast
from ..logic.formula import KEYWORDS, REGION_PROPOSITIONS

#: Words that cannot name a robot, sensor or action: the formula keywords, ``in`` and ``heading``.
RESERVED = KEYWORDS | frozenset(REGION_PROPOSITIONS)

_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")


def check_name(name: object, what: str) -> str:
    """Return ``name`` if it can name a robot, sensor or action; raise :class:`SpecError` if not."""
    if not isinstance(name, str) or not _NAME.match(name):
        raise SpecError(f"invalid {what} name {name!r}",
                        expected="a name of letters, digits and '_' that starts with a letter")
    if name in RESERVED:
        raise SpecError(f"{name!r} is a reserved word and cannot name a {what}",
                        expected="another name")
    return name


@dataclass(frozen=True)
class Robot:
    """A robot: its start region, its sensors (environment Booleans) and actions (system Booleans).

    ``speed`` is its top speed in length units per second for the time model
    (:mod:`mrsynth.workspace.timing`); ``None`` for the default.
    """

    name: str
    start: str
    sensors: tuple[str, ...] = ()
    actions: tuple[str, ...] = ()
    speed: float | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "sensors", tuple(self.sensors))
        object.__setattr__(self, "actions", tuple(self.actions))

    def validate(self) -> "Robot":
        """Check the robot's names; return ``self``.

        Raises
        ------
        SpecError
            An invalid or reserved name, or a sensor or action named twice.
        """
        check_name(self.name, "robot")
        if self.speed is not None:
            try:
                check_speed(self.speed)
            except ValueError as err:
                raise SpecError(f"robot {self.name}: {err}",
                                expected="a positive number of length units per second") from None
        seen: set[str] = set()
        for kind, names in (("sensor", self.sensors), ("action", self.actions)):
            for n in names:
                check_name(n, kind)
                if n in seen:
                    raise SpecError(f"robot {self.name} has two sensors or actions named {n!r}",
                                    expected="distinct sensor and action names")
                seen.add(n)
        return self


SECTIONS = ("env_init", "env_safety", "env_liveness", "sys_init", "sys_safety", "sys_liveness")


@dataclass(frozen=True)
class Task:
    """Everything a task file says.

    ``proximity`` is the paper's proximity rule: no two robots are ever in one region.
    Each formula section is a tuple of lines, conjoined (a liveness line is one goal).
    ``source`` is the file the task came from (put into every error).

    Raises
    ------
    SpecError
        When made with inconsistent parts; see :meth:`validate`.
    """

    workspace: Workspace
    robots: tuple[Robot, ...]
    proximity: bool = True
    env_init: tuple[ast.Formula, ...] = ()
    env_safety: tuple[ast.Formula, ...] = ()
    env_liveness: tuple[ast.Formula, ...] = ()
    sys_init: tuple[ast.Formula, ...] = ()
    sys_safety: tuple[ast.Formula, ...] = ()
    sys_liveness: tuple[ast.Formula, ...] = ()
    name: str = "task"
    source: str | None = None
    meta: dict = field(default_factory=dict, compare=False, hash=False)

    def __post_init__(self) -> None:
        for part in ("robots",) + SECTIONS:
            object.__setattr__(self, part, tuple(getattr(self, part)))
        self.validate()

    def __repr__(self) -> str:
        counts = ", ".join(f"{s} {len(getattr(self, s))}" for s in SECTIONS if getattr(self, s))
        n = len(self.robots)
        return (f"Task({self.name!r}: {n} robot{'' if n == 1 else 's'} "
                f"({', '.join(self.robot_names)}), {len(self.workspace.regions)} regions"
                + (f"; {counts}" if counts else "") + ")")

    def _repr_html_(self) -> str:
        rows = [("robot " + r.name, f"starts in {r.start}"
                 + (f"; senses {', '.join(r.sensors)}" if r.sensors else "")
                 + (f"; acts {', '.join(r.actions)}" if r.actions else "")) for r in self.robots]
        rows.append(("regions", ", ".join(self.workspace.names)))
        rows.append(("proximity", "no two robots in one region" if self.proximity else "off"))
        for section in SECTIONS:
            for k, f in enumerate(getattr(self, section)):
                rows.append((section if k == 0 else "", ast.to_text(f)))
        body = "".join(f"<tr><th style=\"text-align:left\">{html.escape(a)}</th>"
                       f"<td style=\"text-align:left\"><code>{html.escape(b)}</code></td></tr>"
                       for a, b in rows)
        return f"<table><caption>Task {html.escape(repr(self.name))}</caption>{body}</table>"

    @property
    def robot_names(self) -> tuple[str, ...]:
        """The robot names in task order."""
        return tuple(r.name for r in self.robots)

    def robot(self, name: str) -> Robot:
        """The robot called ``name`` (``KeyError`` when there is none)."""
        for r in self.robots:
            if r.name == name:
                return r
        raise KeyError(name)

    def sections(self) -> dict[str, tuple[ast.Formula, ...]]:
        """Section name -> its formulas, in :data:`SECTIONS` order."""
        return {s: getattr(self, s) for s in SECTIONS}

    # ------------------------------------------------------------------ validation
    def validate(self) -> "Task":
        """Check robots, start regions and every proposition of every formula; return ``self``.

        Raises
        ------
        SpecError
            Bad or repeated robot, sensor or action names; two robots starting in one region
            under the proximity rule.
        UnknownNameError
            A start region, or a robot, region, sensor or action in a formula, that does not
            exist.
        TemporalFormError
            ``env_init`` mentions anything but current sensors, ``sys_init`` a next step, or
            ``env_safety`` a robot's next action or heading.
        """
        try:
            self._validate()
        except SpecError as err:
            raise err.located(file=self.source)
        return self

    def _validate(self) -> None:
        if not isinstance(self.workspace, Workspace):
            raise SpecError("the task has no workspace")
        if not self.robots:
            raise SpecError("the task has no robots", expected="at least one robot")
        regions = self.workspace.names
        starts: dict[str, str] = {}
        seen: set[str] = set()
        for robot in self.robots:
            robot.validate()
            if robot.name in seen:
                raise SpecError(f"robot {robot.name!r} is defined twice",
                                expected="distinct robot names")
            seen.add(robot.name)
            if robot.start not in regions:
                raise UnknownNameError(f"unknown start region {robot.start!r} of {robot.name}",
                                       expected="one of " + ", ".join(regions))
            if self.proximity and robot.start in starts:
                raise SpecError(
                    f"{starts[robot.start]} and {robot.name} both start in {robot.start}, but the "
                    "proximity rule keeps robots in different regions",
                    expected="different start regions, or proximity: false")
            starts[robot.start] = robot.name
        for section in SECTIONS:
            for formula in getattr(self, section):
                for atom in ast.atoms(formula):
                    if isinstance(atom, ast.Prop):
                        self._check_prop(atom)
                        self._check_section(atom, section)

    def _check_prop(self, prop: ast.Prop) -> None:
        line, column = prop.pos or (None, None)
        try:
            robot = self.robot(prop.robot)
        except KeyError:
            raise UnknownNameError(f"unknown robot {prop.robot!r}", line=line, column=column,
                                   expected="one of " + ", ".join(self.robot_names)) from None
        if prop.name in REGION_PROPOSITIONS:
            if prop.arg not in self.workspace.names:
                raise UnknownNameError(
                    f"unknown region {prop.arg!r} in {prop.robot}.{prop.name}({prop.arg})",
                    line=line, column=column,
                    expected="one of " + ", ".join(self.workspace.names))
            return
        if prop.arg is not None:
            raise SpecError(f"only in(...) and heading(...) take a region, not {prop.name}",
                            line=line, column=column, expected=f"{prop.robot}.{prop.name}")
        if prop.name not in robot.sensors + robot.actions:
            known = robot.sensors + robot.actions + tuple(f"{p}(region)" for p in
                                                          REGION_PROPOSITIONS)
            raise UnknownNameError(f"{robot.name} has no sensor or action {prop.name!r}",
                                   line=line, column=column, expected="one of " + ", ".join(known))

    def _check_section(self, prop: ast.Prop, section: str) -> None:
        line, column = prop.pos or (None, None)
        text = ast.to_text(prop)
        is_sensor = prop.name in self.robot(prop.robot).sensors
        if section == "env_init" and (prop.primed or not is_sensor):
            raise TemporalFormError(
                f"{text} is not allowed in env_init", line=line, column=column,
                expected="sensors in the current step only; start regions come from 'start'")
        if section == "sys_init" and prop.primed:
            raise TemporalFormError(
                f"{text} is not allowed in sys_init", line=line, column=column,
                expected="no next operator in an initial condition")
        if section == "env_safety" and prop.primed and (
                prop.name == "heading" or not (is_sensor or prop.name == "in")):
            raise TemporalFormError(
                f"{text} is not allowed in env_safety", line=line, column=column,
                expected="no next action or heading: the environment moves before the robots")
