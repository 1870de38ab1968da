"""A multi-robot task: workspace, robots and the user's GR(1) formulas over robot propositions.

The formulas use :class:`~mrsynth.spec.ast.Prop` atoms (``robot1.in(r4)``, ``robot1.heading(r2)``,
``robot1.glass``); a motion encoding (:mod:`mrsynth.encodings`) turns a task into a
:class:`~mrsynth.spec.game.Game`.  Task files are read by :func:`mrsynth.spec.taskfile.load_task`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from ..workspace import Workspace
from . import ast


@dataclass(frozen=True)
class Robot:
    """A robot: its start region, its sensors (environment Booleans) and actions (system Booleans)."""

    name: str
    start: str
    sensors: tuple[str, ...] = ()
    actions: tuple[str, ...] = ()


SECTIONS = ("env_init", "env_safety", "env_liveness", "sys_init", "sys_safety", "sys_liveness")


@dataclass(frozen=True)
class Task:
    """Everything a task file says.

    ``proximity`` is the paper's proximity rule: no two robots are ever in one region.
    Each formula section is a tuple of lines, conjoined (a liveness line is one goal).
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

    def robot(self, name: str) -> Robot:
        for r in self.robots:
            if r.name == name:
                return r
        raise KeyError(name)
