"""Parametrised task families for benchmarks and scaling experiments.

``patrol(k, rows, cols)``: k robots on a rows x cols grid; robot i patrols two opposite corners
(even robots the main diagonal r1 <-> rN, odd ones the anti-diagonal), starting from distinct
cells, under the proximity rule.  With ``sensors`` each robot also senses an alarm during which
it must keep a beacon on (one environment and one system Boolean per robot), as in
``examples/patrol_3x3.yaml``.
"""

from __future__ import annotations

from ..errors import SpecError
from ..logic import ast
from ..task.task import Robot, Task
from ..workspace import grid_workspace


def _starts(k: int, rows: int, cols: int) -> list[int]:
    """Distinct start cells (0-based): the corners first, then the rest row by row."""
    n = rows * cols
    corners = [0, cols - 1, n - 1, n - cols]
    order = list(dict.fromkeys(corners + list(range(n))))
    if k > n:
        raise SpecError(f"{k} robots do not fit on a {rows}x{cols} grid")
    return order[:k]


def patrol(k: int, rows: int, cols: int, *, sensors: bool = False) -> Task:
    """The patrol task of ``k`` robots on a ``rows`` x ``cols`` grid."""
    if k < 1 or rows < 1 or cols < 1:
        raise SpecError("a patrol needs at least one robot and one cell")
    workspace = grid_workspace(rows, cols)
    names = workspace.names
    n = rows * cols
    diagonals = [(names[0], names[n - 1]), (names[cols - 1], names[n - cols])]
    robots, sys_safety, env_liveness, sys_liveness = [], [], [], []
    for i, start in enumerate(_starts(k, rows, cols)):
        name = f"robot{i + 1}"
        robots.append(Robot(name, names[start], ("alarm",) if sensors else (),
                            ("beacon",) if sensors else ()))
        for corner in diagonals[i % 2]:
            sys_liveness.append(ast.Prop(name, "in", corner))
        if sensors:
            sys_safety.append(ast.Iff(ast.Prop(name, "alarm", primed=True),
                                      ast.Prop(name, "beacon", primed=True)))
            env_liveness.append(ast.neg(ast.Prop(name, "alarm")))
    return Task(workspace=workspace, robots=tuple(robots), sys_safety=tuple(sys_safety),
                env_liveness=tuple(env_liveness), sys_liveness=tuple(sys_liveness),
                name=f"patrol-{k}r-{rows}x{cols}" + ("-sensors" if sensors else ""))
