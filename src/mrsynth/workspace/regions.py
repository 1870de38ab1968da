"""Regions as polygons, the workspace, and the grid shorthand.

Two regions are adjacent when they share a boundary segment of positive length
(SEMANTICS.md section 2); regions that meet only at a corner are not adjacent.  A
:class:`Workspace` is validated when it is made: every region is a simple polygon of positive
area and no two regions overlap in area.  The adjacency graph need not be connected: a robot
then moves within the part it starts in (:meth:`Workspace.reachable`).

Coordinates are plane coordinates with the y axis pointing up.  :func:`grid_workspace` puts
``r1`` at the top-left corner, so row 1 of a grid is the row with the largest y.

Examples
--------
>>> ws = grid_workspace(2, 2)
>>> sorted(ws.adjacency().edges())
[('r1', 'r2'), ('r1', 'r3'), ('r2', 'r4'), ('r3', 'r4')]
>>> ws.region_at((0.5, 1.5))
'r1'
"""

from __future__ import annotations

import logging
import math
import re
from dataclasses import dataclass
from functools import cached_property
from typing import TYPE_CHECKING, Iterable, Sequence

from ..errors import WorkspaceError
from . import geometry

if TYPE_CHECKING:
    import networkx as nx

log = logging.getLogger(__name__)

Point = tuple[float, float]
Segment = tuple[Point, Point]

#: Relative tolerance: coordinates closer than this times the workspace's size are equal.
RELATIVE_TOLERANCE = 1e-9

_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")


def _as_point(p, region: str, k: int) -> Point:
    try:
        x, y = p
        point = (float(x), float(y))
    except (TypeError, ValueError):
        raise WorkspaceError(f"vertex {k + 1} of region {region!r} is not a point [x, y]",
                             expected="two numbers") from None
    if not all(math.isfinite(c) for c in point):
        raise WorkspaceError(f"vertex {k + 1} of region {region!r} is not finite",
                             expected="finite coordinates")
    return point


@dataclass(frozen=True)
class Region:
    """A named simple polygon.

    ``polygon`` is the boundary's vertices in order (either orientation), without repeating the
    first vertex at the end; a repeated closing vertex is dropped and coordinates become floats.
    """

    name: str
    polygon: tuple[Point, ...]

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not _NAME.match(self.name):
            raise WorkspaceError(f"invalid region name {self.name!r}",
                                 expected="a name of letters, digits and '_' such as r1")
        try:
            vertices = list(self.polygon)
        except TypeError:
            raise WorkspaceError(f"the polygon of region {self.name!r} is not a list of points",
                                 expected="a list of [x, y] vertices") from None
        pts = [_as_point(p, self.name, k) for k, p in enumerate(vertices)]
        if len(pts) > 1 and pts[0] == pts[-1]:
            pts.pop()
        object.__setattr__(self, "polygon", tuple(pts))

    @property
    def area(self) -> float:
        """The area of the region."""
        return abs(geometry.signed_area(self.polygon))


@dataclass(frozen=True)
class Workspace:
    """Named polygonal regions, in a fixed order (the order of the region enumeration).

    Raises
    ------
    WorkspaceError
        When made from regions that are not simple polygons of positive area, that overlap,
        or that share a name.
    """

    regions: tuple[Region, ...]

    def __post_init__(self) -> None:
        object.__setattr__(self, "regions", tuple(self.regions))
        self.validate()

    # ------------------------------------------------------------------ lookups
    @property
    def names(self) -> tuple[str, ...]:
        """The region names in workspace order."""
        return tuple(r.name for r in self.regions)

    def region(self, name: str) -> Region:
        """The region called ``name`` (``KeyError`` when there is none)."""
        return self.regions[self._positions[name]]

    def index(self, name: str) -> int:
        """The position of region ``name`` in workspace order (its enumeration value)."""
        try:
            return self._positions[name]
        except KeyError:
            raise ValueError(f"{name!r} is not a region") from None

    @cached_property
    def tolerance(self) -> float:
        """The absolute tolerance of geometric tests: :data:`RELATIVE_TOLERANCE` times the size."""
        xmin, ymin, xmax, ymax = self.bounds()
        return RELATIVE_TOLERANCE * max(xmax - xmin, ymax - ymin, 1.0)

    def bounds(self) -> tuple[float, float, float, float]:
        """``(xmin, ymin, xmax, ymax)`` of all regions together."""
        boxes = [geometry.bbox(r.polygon) for r in self.regions]
        return (min(b[0] for b in boxes), min(b[1] for b in boxes),
                max(b[2] for b in boxes), max(b[3] for b in boxes))

    # ------------------------------------------------------------------ adjacency
    @cached_property
    def _positions(self) -> dict[str, int]:
        """Region name -> its position in workspace order."""
        return {r.name: k for k, r in enumerate(self.regions)}

    @cached_property
    def _shared(self) -> dict[frozenset[str], tuple[Segment, ...]]:
        """Region pair -> the merged boundary segments the two regions share."""
        eps = self.tolerance
        shared: dict[frozenset[str], tuple[Segment, ...]] = {}
        for i, j in box_pairs(self.regions, eps):
            a, b = self.regions[i], self.regions[j]
            pieces = []
            for s in geometry.edges(a.polygon):
                for t in geometry.edges(b.polygon):
                    common = geometry.collinear_overlap(s, t, eps)
                    if common is not None:
                        pieces.append(common)
            if pieces:
                shared[frozenset((a.name, b.name))] = tuple(
                    geometry.merge_collinear(pieces, eps))
        return shared

    @cached_property
    def _neighbours(self) -> dict[str, tuple[str, ...]]:
        """Region name -> its adjacent regions, in workspace order."""
        found: dict[str, list[str]] = {name: [] for name in self.names}
        for key in self._shared:
            a, b = tuple(key)
            found[a].append(b)
            found[b].append(a)
        where = self._positions
        return {name: tuple(sorted(ns, key=where.__getitem__)) for name, ns in found.items()}

    def adjacency(self) -> nx.Graph:
        """The region adjacency graph (nodes in region order); a fresh graph on every call.

        Each edge carries ``length``, the total length of the shared boundary.
        """
        import networkx as nx

        graph = nx.Graph()
        graph.add_nodes_from(self.names)
        for name_a in self.names:
            for name_b in self._neighbours[name_a]:
                if self._positions[name_b] > self._positions[name_a]:
                    key = frozenset((name_a, name_b))
                    length = sum(math.dist(p, q) for p, q in self._shared[key])
                    graph.add_edge(name_a, name_b, length=length)
        return graph

    def neighbours(self, name: str) -> tuple[str, ...]:
        """The regions adjacent to ``name``, in workspace order."""
        self.region(name)
        return self._neighbours[name]

    def adjacent(self, a: str, b: str) -> bool:
        """True when regions ``a`` and ``b`` share a boundary segment of positive length."""
        return a != b and frozenset((a, b)) in self._shared

    def shared_edge(self, a: str, b: str) -> Segment:
        """The boundary segment regions ``a`` and ``b`` share (the longest one if several).

        Raises
        ------
        WorkspaceError
            If the two regions are not adjacent.
        """
        pieces = self._shared.get(frozenset((a, b))) if a != b else None
        if not pieces:
            raise WorkspaceError(f"regions {a!r} and {b!r} are not adjacent")
        return max(pieces, key=lambda s: math.dist(*s))

    # ------------------------------------------------------------------ points
    def centroid(self, name: str) -> Point:
        """The area centroid of region ``name`` (outside the region for some non-convex ones)."""
        return geometry.centroid(self.region(name).polygon)

    def interior_point(self, name: str) -> Point:
        """A point inside region ``name``: the centroid when it is inside, else the centroid
        of the largest triangle of a triangulation."""
        poly = self.region(name).polygon
        c = geometry.centroid(poly)
        eps = self.tolerance
        if geometry.contains_point(poly, c, eps) and not any(
                geometry.point_segment_distance(c, s) <= eps for s in geometry.edges(poly)):
            return c
        tri = max(geometry.triangulate(poly, eps), key=lambda t: abs(geometry.signed_area(t)))
        return geometry.centroid(tri)

    def region_at(self, point: Sequence[float]) -> str | None:
        """The region containing ``point``, or ``None`` outside every region.

        A point on a boundary shared by several regions belongs to the first of them in
        workspace order.
        """
        p = (float(point[0]), float(point[1]))
        for r in self.regions:
            if geometry.contains_point(r.polygon, p, self.tolerance):
                return r.name
        return None

    def components(self) -> tuple[tuple[str, ...], ...]:
        """The connected parts of the adjacency graph, each in workspace order, ordered by their
        first region (one part when the workspace is connected)."""
        import networkx as nx

        parts = (sorted(c, key=self.names.index) for c in nx.connected_components(self.adjacency()))
        return tuple(tuple(c) for c in sorted(parts, key=lambda c: self.names.index(c[0])))

    def reachable(self, start: str) -> tuple[str, ...]:
        """The regions a robot starting in ``start`` can reach (its part of the workspace)."""
        return next(c for c in self.components() if start in c)

    # ------------------------------------------------------------------ validation
    def validate(self) -> "Workspace":
        """Check the regions form a partition of part of the plane; return ``self``.

        Raises
        ------
        WorkspaceError
            The first problem found, naming the region(s) concerned.
        """
        import networkx as nx

        if not self.regions:
            raise WorkspaceError("the workspace has no regions", expected="at least one region")
        seen: set[str] = set()
        for r in self.regions:
            if not isinstance(r, Region):
                raise WorkspaceError(f"not a region: {r!r}")
            if r.name in seen:
                raise WorkspaceError(f"region {r.name!r} is defined twice")
            seen.add(r.name)
        for r in self.regions:
            check_polygon(r, self.tolerance)
        pair = find_overlap(self.regions, self.tolerance)
        if pair is not None:
            raise WorkspaceError(f"regions {pair[0]!r} and {pair[1]!r} overlap",
                                 expected="regions that meet only along their boundaries")
        graph = self.adjacency()
        if not nx.is_connected(graph):
            text = " | ".join(", ".join(c) for c in self.components())
            log.info("the workspace is not connected: %s (a robot stays in its start's part)",
                     text)
        log.debug("workspace of %d regions, %d adjacencies", len(self.regions),
                  graph.number_of_edges())
        return self


def check_polygon(region: Region, eps: float) -> None:
    """Raise :class:`~mrsynth.errors.WorkspaceError` unless ``region`` is a simple polygon."""
    problem = geometry.simplicity_problem(region.polygon, eps)
    if problem is not None:
        raise WorkspaceError(f"region {region.name!r} is not a simple polygon: {problem}",
                             expected="at least 3 vertices of a non-self-intersecting boundary")


def find_overlap(regions: Iterable[Region], eps: float) -> tuple[str, str] | None:
    """The first pair of regions (in order) whose interiors overlap, or ``None``.

    Each polygon is triangulated by ear clipping and the areas of the pairwise intersections
    of the triangles (Sutherland-Hodgman clipping) are summed; regions overlap when that
    area exceeds ``eps`` times the size of the smaller region.
    """
    regions = list(regions)
    triangles = [geometry.triangulate(r.polygon, eps) for r in regions]
    for i, j in box_pairs(regions, -eps):
        a, b = regions[i], regions[j]
        area = geometry.overlap_area(triangles[i], triangles[j], eps)
        if area > eps * max(math.sqrt(min(a.area, b.area)), eps):
            return (a.name, b.name)
    return None


def box_pairs(regions: Sequence[Region], eps: float) -> list[tuple[int, int]]:
    """The pairs ``(i, j)``, ``i < j`` in order, of regions whose bounding boxes, grown by ``eps``
    on every side (shrunk when negative), overlap (strictly when ``eps`` < 0).

    A sweep along the longer side of the whole (boxes sorted by their low end on that axis)
    finds them in time about proportional to the number of pairs whose ranges on that axis
    overlap, rather than to the square of the number of regions.
    """
    boxes = [geometry.bbox(r.polygon) for r in regions]
    if not boxes:
        return []
    width = max(b[2] for b in boxes) - min(b[0] for b in boxes)
    height = max(b[3] for b in boxes) - min(b[1] for b in boxes)
    lo, hi = (0, 2) if width >= height else (1, 3)
    order = sorted(range(len(boxes)), key=lambda k: boxes[k][lo])
    pairs = []
    active: list[int] = []
    for k in order:
        bk = boxes[k]
        active = [m for m in active if not _apart(boxes[m][hi], bk[lo], eps)]
        for m in active:
            bm = boxes[m]
            if not (_apart(bm[2], bk[0], eps) or _apart(bk[2], bm[0], eps)
                    or _apart(bm[3], bk[1], eps) or _apart(bk[3], bm[1], eps)):
                pairs.append((min(k, m), max(k, m)))
        active.append(k)
    pairs.sort()
    return pairs


def _apart(high: float, low: float, eps: float) -> bool:
    """Whether an interval ending at ``high`` lies before one starting at ``low`` (grown by eps);
    with a negative ``eps``, touching counts as apart too."""
    return high < low - eps if eps >= 0 else not high > low - eps


def grid_workspace(rows: int, cols: int, *, size: float = 1.0) -> Workspace:
    """Square cells ``r1..rN`` named row by row from the top-left corner.

    Cell ``(i, j)`` (row ``i`` from the top, column ``j`` from the left, both from 0) is
    ``r{i*cols + j + 1}``, the square ``[j*size, (j+1)*size] x [(rows-1-i)*size, (rows-i)*size]``
    with the y axis pointing up.

    Raises
    ------
    WorkspaceError
        If ``rows`` or ``cols`` is not a positive integer or ``size`` is not positive.
    """
    for what, value in (("rows", rows), ("cols", cols)):
        if isinstance(value, bool) or not isinstance(value, int) or value < 1:
            raise WorkspaceError(f"grid {what} must be a positive integer, got {value!r}",
                                 expected="an integer >= 1")
    if isinstance(size, bool) or not isinstance(size, (int, float)) or not size > 0 \
            or not math.isfinite(size):
        raise WorkspaceError(f"grid cell size must be a positive number, got {size!r}",
                             expected="a number > 0")
    regions = []
    for i in range(rows):
        for j in range(cols):
            x0, y0 = j * size, (rows - 1 - i) * size
            regions.append(Region(f"r{i * cols + j + 1}",
                                  ((x0, y0), (x0 + size, y0), (x0 + size, y0 + size),
                                   (x0, y0 + size))))
    return Workspace(tuple(regions))
