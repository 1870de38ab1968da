"""A strategy or counterstrategy drawn as a graph, or written as Graphviz DOT.

Each node is labelled with what it says about the robots: under interleaved motion
``robot1 r1>r2`` (sensed in r1, activating r2; ``robot1 r1`` when it stays), one robot at a time
``robot1 r1``; then the robot's sensors that are on, in brackets (``[glass]``), and its actions
that are on (``+carrying_glass``).  Its colour is the goal counter
(the system goal the strategy pursues next; for a counterstrategy its memory), initial nodes
have a thick black border.  An edge is labelled with the environment's move where it differs
from the node it leaves: completions (``robot1@r2``) and sensor values (``glass``, ``!glass``).
For games that are not made from a task the labels are the variables' values.

The layout is networkx's (``spring_layout`` with a fixed seed, so the picture is the same on
every run); no Graphviz binary is needed.  :func:`controller_dot` writes DOT by hand for those
who have Graphviz.
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING, Any

from ..controller.graph import to_networkx
from ..controller.strategy import Strategy
from ..game.bits import BitGame
from ..task.task import Task
from .png import figure_png

if TYPE_CHECKING:
    from matplotlib.figure import Figure

#: goal-counter colours (colour-blind-safe, Okabe-Ito)
GOAL_COLOURS = ("#e69f00", "#56b4e9", "#009e73", "#f0e442", "#0072b2", "#d55e00", "#cc79a7",
                "#999999")


def goal_colour(goal: int) -> str:
    """The fill colour of goal counter ``goal``."""
    return GOAL_COLOURS[goal % len(GOAL_COLOURS)]


def goal_label(goal: int, kind: str = "strategy") -> str:
    """``goal G1`` for goal counter 0 of a strategy (goals counted from 1, as the workspace
    picture labels them); ``memory 0`` for a counterstrategy's memory."""
    return f"goal G{goal + 1}" if kind == "strategy" else f"memory {goal}"


def _short(value: Any) -> str:
    if value is True:
        return "1"
    if value is False:
        return "0"
    return str(value)


class Labeller:
    """Node and edge texts of a controller graph (see the module docstring)."""

    def __init__(self, bitgame: BitGame | None) -> None:
        self.task = None
        self.motion = None
        if bitgame is not None:
            meta = bitgame.source.meta

            if isinstance(meta.get("task"), Task):
                self.task, self.motion = meta["task"], meta.get("motion")

    def node(self, inputs: dict[str, Any], outputs: dict[str, Any]) -> str:
        if self.task is None:
            return "\n".join(f"{k}={_short(v)}" for k, v in outputs.items())

        lines = []
        for robot in self.task.robots:
            r = robot.name
            if self.motion == "interleaved":
                c, a = inputs.get(f"{r}.in"), outputs.get(f"{r}.heading")
                lines.append(f"{r} {c}" if c == a else f"{r} {c}>{a}")
            else:
                lines.append(f"{r} {outputs.get(f'{r}.in')}")
            sensed = [x for x in robot.sensors if inputs.get(f"{r}.{x}")]
            on = [act for act in robot.actions if outputs.get(f"{r}.{act}")]
            if sensed:
                lines[-1] += " [" + ",".join(sensed) + "]"
            if on:
                lines[-1] += " +" + ",".join(on)
        return "\n".join(lines)

    def edge(self, before: dict[str, Any], move: dict[str, Any]) -> str:

        parts = []
        robots = {f"{r.name}.in": r.name for r in self.task.robots} if self.task else {}
        sensors = {f"{r.name}.{s}": s for r in self.task.robots
                   for s in r.sensors} if self.task else {}
        for k, v in move.items():
            if before.get(k) == v:
                continue
            if k in robots:
                parts.append(f"{robots[k]}@{v}")
            elif isinstance(v, bool):
                parts.append(sensors.get(k, k) if v else "!" + sensors.get(k, k))
            else:
                parts.append(f"{k}={v}")
        return " ".join(parts)


def _graph(strategy: Strategy, bitgame: BitGame | None):
    bitgame = bitgame if bitgame is not None else strategy.bitgame
    graph = to_networkx(strategy, bitgame)
    labels = Labeller(bitgame)
    for n, d in graph.nodes(data=True):
        d["label"] = labels.node(d["inputs"], d["outputs"])
    for a, b, d in graph.edges(data=True):
        d["label"] = labels.edge(graph.nodes[a]["inputs"], d["move"])
    return graph


def controller_figure(strategy: Strategy, bitgame: BitGame | None = None, *,
                      title: str | None = None, edge_labels: bool | None = None) -> Figure:
    """A figure of the controller graph.

    Parameters
    ----------
    strategy
        A strategy or counterstrategy.
    bitgame
        Its game (default ``strategy.bitgame``), for labels in terms of regions.
    title
        The figure's title; default: the kind and size.
    edge_labels
        Draw edge labels; default: when there are at most 150 edges.
    """
    import networkx as nx
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    graph = _graph(strategy, bitgame)
    n = graph.number_of_nodes()
    size = min(6 + 0.35 * n ** 0.5 * 3, 22)
    fig = Figure(figsize=(size * 1.25, size))
    FigureCanvasAgg(fig)
    ax = fig.add_axes((0.01, 0.01, 0.98, 0.93))
    ax.set_axis_off()
    pos = nx.spring_layout(graph, seed=1, k=2.2 / max(n, 1) ** 0.5, iterations=200)
    show_edge_labels = graph.number_of_edges() <= 150 if edge_labels is None else edge_labels
    small = n > 60
    node_size = 180 if small else 2600  # also the margin where arrows stop
    goals = sorted({d["goal"] for _, d in graph.nodes(data=True)})
    initial = [v for v, d in graph.nodes(data=True) if d["initial"]]
    if graph.number_of_edges() <= 500:
        nx.draw_networkx_edges(graph, pos, ax=ax, node_size=node_size, edge_color="#777777",
                               width=0.8, arrowsize=10, connectionstyle="arc3,rad=0.12")
    else:  # one patch per arrow would take minutes: straight lines without heads
        nx.draw_networkx_edges(graph, pos, ax=ax, arrows=False, edge_color="#777777",
                               width=0.3, alpha=0.25)
    if small:
        nx.draw_networkx_nodes(graph, pos, ax=ax, node_size=node_size, edgecolors="#333333",
                               linewidths=0.8, node_color=[goal_colour(d["goal"])
                                                           for _, d in graph.nodes(data=True)])
    else:  # each node a box around its label, filled with its goal's colour
        for g in goals:
            for first in (True, False):
                chosen = {v: d["label"] for v, d in graph.nodes(data=True)
                          if d["goal"] == g and d["initial"] == first}
                if chosen:
                    nx.draw_networkx_labels(
                        graph, pos, labels=chosen, ax=ax, font_size=6.5,
                        bbox={"boxstyle": "round,pad=0.4", "fc": goal_colour(g),
                              "ec": "black" if first else "#333333",
                              "lw": 2.6 if first else 0.8})
    if small and initial:
        nx.draw_networkx_nodes(graph, pos, nodelist=initial, ax=ax, node_size=node_size,
                               node_color="none", edgecolors="black", linewidths=2.8)
    if show_edge_labels:
        nx.draw_networkx_edge_labels(graph, pos, ax=ax, font_size=5.5, label_pos=0.5,
                                     connectionstyle="arc3,rad=0.12",
                                     edge_labels={(a, b): d["label"]
                                                  for a, b, d in graph.edges(data=True)
                                                  if d["label"]},
                                     bbox={"boxstyle": "round,pad=0.1", "fc": "white",
                                           "ec": "none", "alpha": 0.8})
    from matplotlib.patches import Patch

    handles = [Patch(facecolor=goal_colour(g), edgecolor="#333333",
                     label=goal_label(g, strategy.kind)) for g in goals]
    handles.append(Patch(facecolor="white", edgecolor="black", linewidth=2.5, label="initial"))
    ax.legend(handles=handles, loc="lower right", fontsize=8 if n <= 60 else 16, frameon=True)
    ax.set_title(title or f"{strategy.kind}: {n} nodes, {graph.number_of_edges()} edges",
                 fontsize=11 if n <= 60 else 22)
    return fig


def controller_png(strategy: Strategy, bitgame: BitGame | None = None,
                   path: str | os.PathLike | None = None, *, dpi: int = 100,
                   title: str | None = None) -> bytes:
    """The PNG of :func:`controller_figure`; written to ``path`` when given."""
    return figure_png(controller_figure(strategy, bitgame, title=title), path, dpi=dpi)


def _quote(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'


def controller_dot(strategy: Strategy, bitgame: BitGame | None = None, *,
                   name: str = "controller") -> str:
    """The controller graph in Graphviz DOT (labels and colours as in the PNG)."""
    graph = _graph(strategy, bitgame)
    lines = [f"digraph {_quote(name)} {{", "  node [shape=box, style=\"rounded,filled\", "
             "fontname=\"Helvetica\", fontsize=10];", "  edge [fontname=\"Helvetica\", "
             "fontsize=8];"]
    for v, d in graph.nodes(data=True):
        extra = ", penwidth=3" if d["initial"] else ""
        label = f"{v} ({goal_label(d['goal'], strategy.kind)})\n{d['label']}"
        lines.append(f"  {v} [label={_quote(label)}, fillcolor={_quote(goal_colour(d['goal']))}"
                     f"{extra}];")
    for a, b, d in graph.edges(data=True):
        label = f" [label={_quote(d['label'])}]" if d["label"] else ""
        lines.append(f"  {a} -> {b}{label};")
    lines.append("}")
    return "\n".join(lines) + "\n"
