"""An LTLMoP map: its regions and their adjacency, the obstacles and the boundary.

Regions are drawn as every workspace is (:func:`mrsynth.sim.render.draw_regions`), with the
adjacency as dashed lines between interior points; obstacles are hatched grey and the boundary
(LTLMoP's outline of the map, no region) is a thin dashed line.
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING

from ..sim.render import draw_regions
from ..workspace.ltlmop_regions import LtlmopMap
from .png import figure_png
from .workspace import ADJACENCY

if TYPE_CHECKING:
    from matplotlib.figure import Figure

OBSTACLE = "#9a9a9a"
BOUNDARY = "#555555"


def map_figure(ltlmop_map: LtlmopMap, *, title: str | None = None) -> Figure:
    """A figure of ``ltlmop_map``."""
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch, Polygon

    ws = ltlmop_map.workspace
    fig = Figure(figsize=(7.5, 5.2))
    ax = fig.add_axes((0.02, 0.04, 0.66, 0.86))
    draw_regions(ax, {r.name: r.polygon for r in ws.regions}, label_size=9)
    for name, poly in ltlmop_map.obstacles.items():
        ax.add_patch(Polygon(poly, closed=True, facecolor="#dddddd", edgecolor=OBSTACLE,
                             hatch="///", linewidth=0.8, zorder=1))
    points = {n: ws.interior_point(n) for n in ws.names}
    for a, b in sorted(ws.adjacency().edges()):
        (x0, y0), (x1, y1) = points[a], points[b]
        ax.plot([x0, x1], [y0, y1], color=ADJACENCY, linewidth=1.0, linestyle=(0, (4, 3)),
                zorder=3)
    for x, y in points.values():
        ax.plot([x], [y], marker="o", markersize=3, color=ADJACENCY, zorder=3)
    outlines = [poly for poly in ltlmop_map.obstacles.values()]
    if ltlmop_map.boundary:
        ax.add_patch(Polygon(ltlmop_map.boundary, closed=True, fill=False, edgecolor=BOUNDARY,
                             linewidth=0.8, linestyle=(0, (2, 2)), zorder=2))
        outlines.append(ltlmop_map.boundary)
    if outlines:  # widen the view to what draw_regions did not see
        xs = [p[0] for poly in outlines for p in poly] + list(ax.get_xlim())
        ys = [p[1] for poly in outlines for p in poly] + list(ax.get_ylim())
        pad = 0.02 * max(max(xs) - min(xs), max(ys) - min(ys))
        ax.set_xlim(min(xs) - pad, max(xs) + pad)
        ax.set_ylim(min(ys) - pad, max(ys) + pad)
    handles = [Line2D([], [], color=ADJACENCY, linestyle=(0, (4, 3)), label="adjacent")]
    if ltlmop_map.obstacles:
        handles.append(Patch(facecolor="#dddddd", edgecolor=OBSTACLE, hatch="///",
                             label="obstacle: " + ", ".join(ltlmop_map.obstacles)))
    if ltlmop_map.boundary:
        handles.append(Line2D([], [], color=BOUNDARY, linestyle=(0, (2, 2)), label="boundary"))
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8,
              frameon=False)
    ax.set_title(title or f"{len(ws.regions)} regions", fontsize=11)
    return fig


def map_png(ltlmop_map: LtlmopMap, path: str | os.PathLike | None = None, *,
            title: str | None = None, dpi: int = 110) -> bytes:
    """The PNG of :func:`map_figure`; written to ``path`` when given."""
    return figure_png(map_figure(ltlmop_map, title=title), path, dpi=dpi)
