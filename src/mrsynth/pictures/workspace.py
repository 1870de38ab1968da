"""The workspace of a task: regions, adjacency, the robots' starts and their goals.

Regions are drawn as in the simulation's pictures (:func:`mrsynth.sim.render.draw_regions`);
adjacency is a dashed line between the interior points of two regions that share an edge; each
robot's start is its marker (the paper's red square and green triangle first) in its start
region; a region a system goal names (``robotK.in(r)`` or ``robotK.heading(r)`` in
``sys_liveness``) gets a ring in that robot's colour and the goal's number, ``G1``, ``G2``, ...

A workspace that is not connected is drawn as well: the regions no robot can reach from its
start are hatched, a goal ring on a region its robot cannot reach is dashed and its label
crossed (``G1 unreachable``), and the text under the map says, per robot, which regions it
cannot reach.
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING

from ..logic import ast
from ..sim.render import draw_regions, style
from ..task.task import Task
from .png import figure_png

if TYPE_CHECKING:
    from matplotlib.figure import Figure

ADJACENCY = "#6f8fb5"


def goal_places(task: Task) -> list[tuple[int, str, str]]:
    """``(goal number from 1, robot, region)`` for each region a system goal names."""
    out = []
    for k, goal in enumerate(task.sys_liveness, start=1):
        for a in dict.fromkeys(ast.atoms(goal)):
            if isinstance(a, ast.Prop) and a.name in ("in", "heading"):
                out.append((k, a.robot, a.arg))
    return list(dict.fromkeys(out))


def unreachable(task: Task) -> dict[str, tuple[str, ...]]:
    """Robot -> the regions it cannot reach from its start (empty when the workspace is
    connected)."""
    ws = task.workspace
    out = {}
    for robot in task.robots:
        part = set(ws.reachable(robot.start))
        out[robot.name] = tuple(n for n in ws.names if n not in part)
    return out


def draw_task(ax, task: Task) -> None:
    """Draw ``task``'s workspace, adjacency, starts and goals on ``ax``."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch, Polygon

    ws = task.workspace
    draw_regions(ax, {r.name: r.polygon for r in ws.regions})
    cannot = unreachable(task)
    nobody = [n for n in ws.names if all(n in c for c in cannot.values())]
    for n in nobody:
        ax.add_patch(Polygon(ws.region(n).polygon, closed=True, fill=False, hatch="///",
                             edgecolor="#b03030", linewidth=0.0, zorder=2))
    points = {n: ws.interior_point(n) for n in ws.names}
    for a, b in sorted(ws.adjacency().edges()):
        (x0, y0), (x1, y1) = points[a], points[b]
        ax.plot([x0, x1], [y0, y1], color=ADJACENCY, linewidth=1.0, linestyle=(0, (4, 3)),
                zorder=3)
    for n, (x, y) in points.items():
        ax.plot([x], [y], marker="o", markersize=3, color=ADJACENCY, zorder=3)
    xmin, ymin, xmax, ymax = ws.bounds()
    span = max(xmax - xmin, ymax - ymin)
    robots = task.robot_names
    goals = goal_places(task)
    grouped: dict[tuple[str, str], list[int]] = {}
    for k, robot, region in goals:
        grouped.setdefault((region, robot), []).append(k)
    rings: dict[str, int] = {}
    for (region, robot), numbers in grouped.items():
        colour = style(robots.index(robot))[0] if robot in robots else "black"
        (x, y), ring = points[region], rings.get(region, 0)
        rings[region] = ring + 1
        radius = span * (0.07 + 0.03 * ring)
        lost = region in cannot.get(robot, ())
        ax.add_patch(_ring((x, y), radius, colour, dashed=lost))
        ax.text(x + radius * 0.72, y + radius * 0.72,
                ",".join(f"G{k}" for k in numbers) + (" unreachable" if lost else ""),
                color=colour, fontsize=9, fontweight="bold", zorder=6, ha="left", va="bottom")
    for i, robot in enumerate(task.robots):
        colour, marker = style(i)
        x, y = points[robot.start]
        ax.plot([x], [y], marker=marker, markersize=13, color=colour, markeredgecolor="black",
                linestyle="none", zorder=7)
    handles = [Line2D([], [], marker=style(i)[1], color=style(i)[0], markeredgecolor="black",
                      linestyle="none", markersize=9,
                      label=f"{r.name} (starts {r.start})") for i, r in enumerate(task.robots)]
    handles.append(Line2D([], [], color=ADJACENCY, linestyle=(0, (4, 3)), label="adjacent"))
    if goals:
        handles.append(Line2D([], [], marker="o", markerfacecolor="none", color="#444444",
                              linestyle="none", markersize=11, label="goal region (Gk)"))
    if nobody:
        handles.append(Patch(fill=False, hatch="///", edgecolor="#b03030",
                             label="no robot can reach"))
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8,
              frameon=False)


def _robot_label(robot) -> str:
    extra = []
    if robot.sensors:
        extra.append("senses " + ", ".join(robot.sensors))
    if robot.actions:
        extra.append("acts " + ", ".join(robot.actions))
    return f"{robot.name}: " + "; ".join(extra)


def _ring(centre, radius, colour, *, dashed: bool = False):
    from matplotlib.patches import Circle

    return Circle(centre, radius, fill=False, edgecolor=colour, linewidth=2.0, zorder=5,
                  linestyle="--" if dashed else "-")


def workspace_figure(task: Task) -> Figure:
    """A figure of ``task``'s workspace with the goals listed underneath."""
    from matplotlib.figure import Figure

    ws = task.workspace
    xmin, ymin, xmax, ymax = ws.bounds()
    aspect = (ymax - ymin) / max(xmax - xmin, 1e-9)
    width = 7.5
    lines = [_robot_label(r) for r in task.robots if r.sensors or r.actions]
    lines += [f"G{k}: []<>({ast.to_text(g)})" for k, g in enumerate(task.sys_liveness, start=1)]
    lines += [f"{robot} cannot reach {', '.join(regions)} (the workspace is not connected)"
              for robot, regions in unreachable(task).items() if regions]
    text_height = 0.22 * len(lines) + 0.3
    fig = Figure(figsize=(width, 4.6 * min(max(aspect, 0.5), 1.6) + text_height))
    canvas_height = fig.get_figheight()
    ax = fig.add_axes((0.02, text_height / canvas_height, 0.62,
                       1 - (text_height + 0.45) / canvas_height))
    draw_task(ax, task)
    n = len(task.robots)
    ax.set_title(f"{task.name}: {len(ws.regions)} regions, {n} robot{'' if n == 1 else 's'}",
                 fontsize=11)
    for k, line in enumerate(lines):
        fig.text(0.03, (text_height - 0.25 - 0.22 * k) / canvas_height, line, fontsize=8,
                 family="monospace", va="bottom")
    return fig


def workspace_png(task: Task, path: str | os.PathLike | None = None, *, dpi: int = 110
                  ) -> bytes:
    """The PNG of :func:`workspace_figure`; written to ``path`` when given."""
    return figure_png(workspace_figure(task), path, dpi=dpi)
