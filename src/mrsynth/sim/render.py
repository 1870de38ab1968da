"""Pictures of a simulated run: a PNG in the spirit of the paper's Fig. 3, and an animated GIF.

Drawing is an adapter over a :class:`~mrsynth.sim.trace.Trace` (it needs nothing else): the
regions with their labels, each robot's trajectory in its own colour and marker (robot 1 a red
square and robot 2 a green triangle, as in the paper), larger markers where a robot changes state
(enters a region, gets a new activation or senses something), and every sensor event marked and
labelled.  Figures are made with matplotlib's object interface on the Agg canvas (no pyplot, no
display); the GIF's frames are put together with pillow.
"""

from __future__ import annotations

import io
import logging
import math
import os
import textwrap
from dataclasses import dataclass
from typing import TYPE_CHECKING, Mapping, Sequence

from ..workspace import Region, Workspace
from .trace import Trace, TraceStep
from .world import outer_walls

if TYPE_CHECKING:
    import numpy as np
    from matplotlib.figure import Figure

log = logging.getLogger(__name__)

#: (colour, marker) per robot in team order: the paper's red square and green triangle first
STYLES: tuple[tuple[str, str], ...] = (
    ("#d62728", "s"), ("#2ca02c", "^"), ("#1f77b4", "o"), ("#ff7f0e", "D"),
    ("#9467bd", "v"), ("#8c564b", "P"), ("#e377c2", "X"), ("#17becf", "*"),
)
REGION_FILL = "#f4f1ea"
REGION_EDGE = "#9a948a"
WALL = "#3b3833"


def style(k: int) -> tuple[str, str]:
    """The colour and marker of the ``k``-th robot (0-based)."""
    return STYLES[k % len(STYLES)]


@dataclass(frozen=True)
class Mark:
    """A point where a robot changes state (drawn with a larger marker)."""

    time: float
    robot: int
    position: tuple[float, float]
    label: str | None  # a sensor event's text, or None for a motion event


def state_changes(trace: Trace) -> list[Mark]:
    """Every step at which a robot enters a region, is activated elsewhere or senses a change.

    Sensor events carry a label such as ``glass`` or ``no glass``, attributed to the robot whose
    sensor it is (the sensor variable ``<robot>_<sensor>``).
    """
    marks: list[Mark] = []
    robots = trace.robots
    for prev, step in zip(trace.steps, trace.steps[1:]):
        for k, r in enumerate(robots):
            a, b = prev.robots[r], step.robots[r]
            if a.sensed != b.sensed or a.activated != b.activated:
                marks.append(Mark(step.time, k, b.position, None))
        labels: dict[int, list[str]] = {}
        for sensor, value in step.sensors.items():
            if prev.sensors.get(sensor) == value:
                continue
            robot, name = _sensor_owner(trace, sensor)
            owner = robots.index(robot) if robot in robots else 0
            labels.setdefault(owner, []).append(name if value else f"no {name}")
        for owner, texts in labels.items():
            marks.append(Mark(step.time, owner, step.robots[robots[owner]].position,
                              ", ".join(sorted(texts, key=lambda x: x.startswith("no ")))))
    return marks


def _sensor_owner(trace: Trace, sensor: str) -> tuple[str, str]:
    """The robot a sensor variable belongs to and the sensor's own name."""
    known = trace.meta.get("sensors", {}).get(sensor)
    if known:
        return known[0], known[1]
    for r in sorted(trace.robots, key=len, reverse=True):
        if sensor.startswith(r + "_"):
            return r, sensor[len(r) + 1:]
    return trace.robots[0], sensor


def _positions(trace: Trace) -> tuple[np.ndarray, np.ndarray]:
    """Sample times and positions (time x robot x 2), steps merged in."""
    import numpy as np

    rows = [(t, ps) for t, ps in trace.samples]
    rows += [(s.time, tuple(s.robots[r].position for r in trace.robots)) for s in trace.steps]
    rows.sort(key=lambda row: row[0])
    times = np.array([t for t, _ in rows], dtype=float)
    pos = np.array([ps for _, ps in rows], dtype=float).reshape(len(rows), len(trace.robots), 2)
    return times, pos


def _draw_workspace(ax, trace: Trace, *, label_size: float = 11) -> None:
    draw_regions(ax, trace.regions, label_size=label_size)


def draw_regions(ax, regions: Mapping[str, Sequence[Sequence[float]]], *,
                 label_size: float = 11) -> None:
    """Draw a workspace on ``ax``: the regions filled and named, the outer walls, equal axes.

    Parameters
    ----------
    ax
        A matplotlib axes.
    regions
        Region name -> polygon (a list of ``(x, y)`` corners).
    label_size
        Font size of the region names.
    """
    from matplotlib.patches import Polygon

    for name, poly in regions.items():
        ax.add_patch(Polygon(poly, closed=True, facecolor=REGION_FILL, edgecolor=REGION_EDGE,
                             linewidth=0.8, zorder=0))
        x, y = _label_point(poly)
        ax.text(x, y, name, ha="left", va="top", fontsize=label_size, color="#8a8378",
                style="italic", zorder=1)
    walls = _outline(regions)
    for (a, b) in walls:
        ax.plot([a[0], b[0]], [a[1], b[1]], color=WALL, linewidth=2.2, solid_capstyle="round",
                zorder=2)
    xs = [p[0] for poly in regions.values() for p in poly]
    ys = [p[1] for poly in regions.values() for p in poly]
    pad = 0.04 * max(max(xs) - min(xs), max(ys) - min(ys))
    ax.set_xlim(min(xs) - pad, max(xs) + pad)
    ax.set_ylim(min(ys) - pad, max(ys) + pad)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    for spine in ax.spines.values():
        spine.set_visible(False)


def _label_point(poly) -> tuple[float, float]:
    """Where a region's name goes: inside the region, near its top-left corner."""
    import numpy as np

    pts = np.asarray(poly, dtype=float)
    xmin, ymin = pts.min(axis=0)
    xmax, ymax = pts.max(axis=0)
    pad = 0.06 * min(xmax - xmin, ymax - ymin)
    corner = pts[np.argmin((pts[:, 0] - xmin) + (ymax - pts[:, 1]))]
    return (float(corner[0] + pad), float(corner[1] - pad))


def _outline(regions: Mapping[str, Sequence[Sequence[float]]]
             ) -> list[tuple[tuple[float, float], tuple[float, float]]]:
    """The outer walls, recomputed from the polygons (edges no other region shares)."""

    ws = Workspace(tuple(Region(n, p) for n, p in regions.items()))
    return outer_walls(ws)


def _window(times: np.ndarray, t0: float, t1: float) -> np.ndarray:
    return (times >= t0 - 1e-9) & (times <= t1 + 1e-9)


def draw_run(ax, trace: Trace, t0: float, t1: float, *, marks: Sequence[Mark],
             history: bool = True, label_events: bool = True, marker_every: float = 0.6) -> None:
    """Draw the run between times ``t0`` and ``t1`` on the matplotlib axes ``ax``.

    The trajectory before ``t0`` is drawn faint (``history``), the part in the window in full
    colour with small markers every ``marker_every`` seconds, the state changes in the window
    with large markers, and the robots where they are at ``t1`` with their true size.
    """
    import numpy as np
    from matplotlib.patches import Circle

    _draw_workspace(ax, trace)
    times, pos = _positions(trace)
    scale = max(trace.radius, 1e-6)
    for k, _ in enumerate(trace.robots):
        colour, marker = style(k)
        if history and t0 > times[0]:
            before = times <= t0 + 1e-9
            ax.plot(pos[before, k, 0], pos[before, k, 1], color=colour, alpha=0.22,
                    linewidth=1.0, zorder=3)
        sel = _window(times, t0, t1)
        if not sel.any():
            continue
        ax.plot(pos[sel, k, 0], pos[sel, k, 1], color=colour, linewidth=1.4, zorder=4)
        ts = times[sel]
        picks = np.unique(np.searchsorted(ts, np.arange(ts[0], ts[-1] + 1e-9, marker_every)))
        picks = picks[picks < len(ts)]
        ax.plot(pos[sel, k, 0][picks], pos[sel, k, 1][picks], linestyle="none", marker=marker,
                markersize=3.2, color=colour, zorder=5)
        last = np.flatnonzero(sel)[-1]
        ax.add_patch(Circle(tuple(pos[last, k]), scale, facecolor=colour, alpha=0.25,
                            edgecolor=colour, linewidth=0.8, zorder=6))
        ax.plot(*pos[last, k], marker=marker, markersize=9, color=colour,
                markeredgecolor="black", markeredgewidth=0.8, zorder=8)
    seen_labels: dict[tuple[int, str], int] = {}
    all_y = [p[1] for poly in trace.regions.values() for p in poly]
    mid_y = (min(all_y) + max(all_y)) / 2
    for m in marks:
        if not (t0 + 1e-9 < m.time <= t1 + 1e-9 or (t0 <= 1e-9 and m.time <= t1 + 1e-9)):
            continue  # a mark on the boundary of two windows belongs to the earlier one
        colour, marker = style(m.robot)
        if m.label is None:
            ax.plot(*m.position, marker=marker, markersize=7.5, color=colour,
                    markeredgecolor="white", markeredgewidth=0.6, zorder=7)
            continue
        ax.plot(*m.position, marker="*", markersize=11, color="#f2b701",
                markeredgecolor="black", markeredgewidth=0.6, zorder=9)
        if not label_events:
            continue
        key = (m.robot, m.label)
        if key in seen_labels or len(seen_labels) >= 4:
            continue  # a label is written once per window; later identical events are stars
        k = seen_labels[key] = len(seen_labels)
        # labels point into the workspace, away from the nearer of its top and bottom walls,
        # staggered so that the labels of one window do not cover each other
        below = m.position[1] > mid_y
        dy = -(15 + 13 * k) if below else 12 + 13 * k
        ax.annotate(m.label, xy=m.position, xytext=(6 + 4 * k, dy), textcoords="offset points",
                    fontsize=7, color="black", zorder=10, va="center",
                    bbox=dict(boxstyle="round,pad=0.18", facecolor="white", edgecolor=colour,
                              linewidth=0.7, alpha=0.92),
                    arrowprops=dict(arrowstyle="-", color=colour, linewidth=0.7,
                                    shrinkA=0, shrinkB=3))


def window_caption(trace: Trace, t0: float, t1: float, *, first: bool = False,
                   limit: int = 3) -> str:
    """What happens between ``t0`` and ``t1``, in a few words: who enters which region, who
    senses what (at most ``limit`` items, then an ellipsis)."""
    items: list[str] = []
    steps = trace.steps
    for prev, step in zip(steps, steps[1:]):
        if not (t0 + 1e-9 < step.time <= t1 + 1e-9 or (first and step.time <= t1 + 1e-9
                                                          and step.time >= t0)):
            continue
        for sensor, value in step.sensors.items():
            if prev.sensors.get(sensor) != value:
                robot, name = _sensor_owner(trace, sensor)
                items.append(f"{robot} senses {name}" if value else f"{robot} stops sensing {name}")
        for r in trace.robots:
            if prev.robots[r].sensed != step.robots[r].sensed:
                items.append(f"{r} enters {step.robots[r].sensed}")
    if not items and first and steps:
        items = [", ".join(f"{r} in {steps[0].robots[r].sensed}" for r in trace.robots)]
    if len(items) > limit:
        items = items[:limit] + ["…"]
    return "; ".join(items)


def _cut_times(trace: Trace, panels: int) -> list[tuple[float, float]]:
    """Panel windows: the run cut at steps into ``panels`` windows of about equal time."""
    end = trace.duration
    if panels <= 1 or end <= 0:
        return [(0.0, end)]
    step_times = sorted({s.time for s in trace.steps})
    cuts = [0.0]
    for k in range(1, panels):
        want = end * k / panels
        t = min(step_times, key=lambda x: abs(x - want)) if step_times else want
        cuts.append(max(t, cuts[-1]))
    cuts.append(end)
    return list(zip(cuts, cuts[1:]))


def _legend(fig: Figure, trace: Trace) -> None:
    from matplotlib.lines import Line2D

    handles = [Line2D([], [], color=style(k)[0], marker=style(k)[1], markersize=7, label=r)
               for k, r in enumerate(trace.robots)]
    handles.append(Line2D([], [], linestyle="none", marker="*", markersize=10, color="#f2b701",
                          markeredgecolor="black", label="sensor event"))
    fig.legend(handles=handles, loc="outside lower center", ncol=len(handles), frameon=False,
               fontsize=9)


SENSOR_COLOURS = ("#f2b701", "#7fb3d5", "#f1948a", "#a9dfbf", "#d7bde2", "#f8c471")


def _intervals(times: Sequence[float], flags: Sequence[bool], end: float
               ) -> list[tuple[float, float]]:
    """The ``(start, length)`` of every maximal run of true ``flags`` (a step function)."""
    out, start = [], None
    for t, f in zip(list(times) + [end], list(flags) + [False]):
        if f and start is None:
            start = t
        elif not f and start is not None:
            out.append((start, t - start))
            start = None
    return out


def draw_timeline(ax, trace: Trace) -> None:
    """The discrete side of the run over time: each robot's sensed region (solid) and, while it
    moves, the region it is activating (dotted), the sensors' on-intervals shaded, and the
    intervals in which two or more robots move at once as a grey bar on top."""
    order = list(trace.regions)
    used = {s.robots[r].sensed for s in trace.steps for r in trace.robots}
    used |= {s.robots[r].activated for s in trace.steps for r in trace.robots}
    regions = [n for n in order if n in used]
    level = {n: k for k, n in enumerate(regions)}
    times = [s.time for s in trace.steps]
    end = max(trace.duration, times[-1] if times else 0.0)
    top = len(regions) - 0.5
    shaded = 0
    for sensor in sorted({n for s in trace.steps for n in s.sensors}):
        spans = _intervals(times, [s.sensors.get(sensor, False) for s in trace.steps], end)
        if not spans:
            continue
        robot, name = _sensor_owner(trace, sensor)
        ax.broken_barh(spans, (-0.5, top + 0.5), alpha=0.22, zorder=0,
                       facecolors=SENSOR_COLOURS[shaded % len(SENSOR_COLOURS)],
                       label=f"{robot} senses {name}")
        shaded += 1
    for k, r in enumerate(trace.robots):
        colour, marker = style(k)
        ys = [level[s.robots[r].sensed] for s in trace.steps]
        offset = 0.06 * (k - (len(trace.robots) - 1) / 2)
        ax.step(times + [end], [y + offset for y in ys] + [ys[-1] + offset], where="post",
                color=colour, linewidth=1.6, zorder=3)
        changes = [0] + [i for i in range(1, len(ys)) if ys[i] != ys[i - 1]]
        ax.plot([times[i] for i in changes], [ys[i] + offset for i in changes],
                linestyle="none", marker=marker, markersize=4.5, color=colour, zorder=4)
        for i, s in enumerate(trace.steps):
            if s.robots[r].moving:
                t1 = times[i + 1] if i + 1 < len(times) else end
                y = level[s.robots[r].activated] + offset
                ax.plot([s.time, t1], [y, y], color=colour, linewidth=1.2, linestyle=":",
                        zorder=2)
    together = [sum(o.moving for o in s.robots.values()) >= 2 for s in trace.steps]
    spans = _intervals(times, together, end)
    if len(trace.robots) > 1:
        ax.broken_barh(spans, (top + 0.1, 0.3), facecolors="#555555", zorder=3,
                       label="two or more robots move at once")
    ax.set_yticks(range(len(regions)), regions, fontsize=8)
    ax.set_ylim(-0.6, top + 0.5)
    ax.set_xlim(0, end if end > 0 else 1.0)   # a run of no steps: an empty time axis
    ax.set_xlabel("time (s)", fontsize=8)
    ax.tick_params(axis="x", labelsize=8)
    ax.set_title("sensed region (solid) and activated region while moving (dotted)",
                 fontsize=8.5, loc="left")
    if ax.get_legend_handles_labels()[0]:
        ax.legend(loc="upper right", fontsize=7, frameon=True, framealpha=0.9,
                  bbox_to_anchor=(1.0, 1.28), ncol=3)
    for spine in ("top", "right"):
        ax.spines[spine].set_visible(False)


def render_png(trace: Trace, path: str | os.PathLike, *, panels: int | None = None,
               title: str | None = None, captions: Sequence[str] | None = None,
               windows: Sequence[tuple[float, float]] | None = None, timeline: bool = True,
               dpi: int = 150) -> None:
    """Draw ``trace`` to a PNG file: one map panel per time window and a timeline.

    Parameters
    ----------
    trace
        The run.
    path
        The PNG file to write.
    panels
        How many windows to cut the run into (default: 6 when the run has more than 12 steps,
        else 1), as the six panels (a)-(f) of the paper's Fig. 3.
    title
        The figure's title (default: the spec, motion model and environment).
    captions
        One caption per panel (default: the window's times).
    windows
        Explicit ``(t0, t1)`` windows instead of ``panels``.
    timeline
        Add the timeline of regions, activations and sensors under the panels.
    dpi
        Resolution.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    if windows is None:
        if panels is None:
            panels = 6 if len(trace.steps) > 12 else 1
        windows = _cut_times(trace, panels)
    windows = list(windows)
    n = len(windows)
    cols = 3 if n > 4 else n if n <= 3 else 2
    rows = math.ceil(n / cols)
    xs = [p[0] for poly in trace.regions.values() for p in poly]
    ys = [p[1] for poly in trace.regions.values() for p in poly]
    aspect = (max(ys) - min(ys)) / max(max(xs) - min(xs), 1e-9)
    panel_w = 3.7 if cols > 1 else 5.0
    panel_h = panel_w * aspect + 0.3
    n_regions = len({s.robots[r].sensed for s in trace.steps for r in trace.robots}
                    | {s.robots[r].activated for s in trace.steps for r in trace.robots})
    line_h = (0.9 + 0.22 * n_regions) if timeline else 0.0
    fig = Figure(figsize=(panel_w * cols, rows * panel_h + line_h + 0.75),
                 layout="constrained")
    FigureCanvasAgg(fig)
    grid = fig.add_gridspec(rows + (1 if timeline else 0), cols,
                            height_ratios=[panel_h] * rows + ([line_h] if timeline else []))
    marks = state_changes(trace)
    letters = "abcdefghijklmnopqrstuvwxyz"
    for k, (t0, t1) in enumerate(windows):
        ax = fig.add_subplot(grid[k // cols, k % cols])
        draw_run(ax, trace, t0, t1, marks=marks, history=True)
        prefix = f"({letters[k]}) " if n > 1 else ""
        head = f"{prefix}t = {t0:.1f} – {t1:.1f} s"
        caption = captions[k] if captions and k < len(captions) else \
            window_caption(trace, t0, t1, first=k == 0)
        if caption:
            head += "\n" + textwrap.fill(caption, width=int(13 * panel_w))
        ax.set_title(head, fontsize=8, loc="left")
    if timeline:
        draw_timeline(fig.add_subplot(grid[rows, :]), trace)
    fig.suptitle(title or _default_title(trace), fontsize=10.5)
    _legend(fig, trace)
    fig.savefig(path, dpi=dpi, facecolor="white")
    log.info("wrote %s", path)


def _default_title(trace: Trace) -> str:
    who = "counterstrategy (the environment's winning play)" if trace.kind == "counterstrategy" \
        else trace.environment
    return (f"{trace.spec}: {trace.motion} motion, {len(trace.steps) - 1} steps, "
            f"{trace.duration:.1f} s — {who}")


def render_gif(trace: Trace, path: str | os.PathLike, *, frames: int = 60, fps: float = 8.0,
               trail: float | None = None, dpi: int = 72) -> None:
    """Animate ``trace`` into a GIF of ``frames`` frames.

    Each frame shows the robots at their true size, a fading trail of the last ``trail`` seconds
    (default: a tenth of the run, at least 3 s), each robot's activated region tinted in its
    colour, and the time, step and sensor values.
    """
    import numpy as np
    from PIL import Image
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.patches import Circle, Polygon

    times, pos = _positions(trace)
    end = trace.duration
    frames = max(2, int(frames))
    trail = trail if trail is not None else max(3.0, end / 10)
    xs = [p[0] for poly in trace.regions.values() for p in poly]
    ys = [p[1] for poly in trace.regions.values() for p in poly]
    aspect = (max(ys) - min(ys)) / max(max(xs) - min(xs), 1e-9)
    map_h, head = 4.6 * aspect, 0.4
    fig = Figure(figsize=(4.6, map_h + head))
    canvas = FigureCanvasAgg(fig)
    images = []
    step_times = np.array([s.time for s in trace.steps])
    for f in range(frames):
        t = end * f / (frames - 1)
        fig.clear()
        ax = fig.add_axes((0.01, 0.01, 0.98, map_h / (map_h + head) - 0.02))
        _draw_workspace(ax, trace, label_size=10)
        k_step = max(int(np.searchsorted(step_times, t + 1e-9, side="right")) - 1, 0)
        step: TraceStep = trace.steps[k_step]
        for k, r in enumerate(trace.robots):
            colour, marker = style(k)
            active = step.robots[r].activated
            if step.robots[r].moving and active in trace.regions:
                ax.add_patch(Polygon(trace.regions[active], closed=True, facecolor=colour,
                                     alpha=0.12, edgecolor="none", zorder=0.5))
            sel = (times >= t - trail) & (times <= t + 1e-9)
            if sel.any():
                ax.plot(pos[sel, k, 0], pos[sel, k, 1], color=colour, linewidth=1.3, alpha=0.8,
                        zorder=3)
            i = max(int(np.searchsorted(times, t + 1e-9, side="right")) - 1, 0)
            ax.add_patch(Circle(tuple(pos[i, k]), trace.radius, facecolor=colour, alpha=0.35,
                                edgecolor=colour, zorder=5))
            ax.plot(*pos[i, k], marker=marker, markersize=8, color=colour,
                    markeredgecolor="black", markeredgewidth=0.7, zorder=6)
        on = [".".join(_sensor_owner(trace, s)) for s, v in step.sensors.items() if v]
        fig.text(0.03, 0.975, f"t = {t:5.1f} s   step {step.step}", fontsize=9, va="top",
                 family="monospace")
        fig.text(0.97, 0.975, ("sensing: " + ", ".join(on)) if on else "sensing: nothing",
                 fontsize=8, va="top", ha="right")
        canvas.draw()
        rgba = np.asarray(canvas.buffer_rgba())
        images.append(Image.fromarray(rgba[..., :3].copy()).convert(
            "P", palette=Image.Palette.ADAPTIVE, colors=64))
    buf = io.BytesIO()
    images[0].save(buf, format="GIF", save_all=True, append_images=images[1:],
                   duration=int(round(1000 / fps)), loop=0, optimize=True)
    with open(path, "wb") as fh:
        fh.write(buf.getvalue())
    log.info("wrote %s (%d frames, %d bytes)", path, frames, len(buf.getvalue()))
