"""Plane geometry of simple polygons: orientation, simplicity, triangulation, clipping, overlap.

Everything here works on sequences of ``(x, y)`` points with one absolute tolerance ``eps``
(the caller scales it to the size of the workspace), so that regions drawn by hand with
coordinates such as ``0.1 + 0.2`` still meet exactly where they look like they meet.

All functions are pure; none keeps state between calls.
"""

from __future__ import annotations

from typing import Sequence


Point = tuple[float, float]
Segment = tuple[Point, Point]


def signed_area(poly: Sequence[Point]) -> float:
    """The shoelace area of ``poly``: positive when its vertices run counter-clockwise."""
    import numpy as np

    pts = np.asarray(poly, dtype=float)
    x, y = pts[:, 0], pts[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def centroid(poly: Sequence[Point]) -> Point:
    """The area centroid of a simple polygon (it may lie outside a non-convex one)."""
    import numpy as np

    pts = np.asarray(poly, dtype=float)
    x, y = pts[:, 0], pts[:, 1]
    xn, yn = np.roll(x, -1), np.roll(y, -1)
    cross = x * yn - xn * y
    area = 0.5 * cross.sum()
    cx = float(((x + xn) * cross).sum() / (6.0 * area))
    cy = float(((y + yn) * cross).sum() / (6.0 * area))
    return (cx, cy)


def cross(o: Point, a: Point, b: Point) -> float:
    """The z component of ``(a - o) x (b - o)``: positive when ``o, a, b`` turn left."""
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def _dist(a: Point, b: Point) -> float:
    import numpy as np

    return float(np.hypot(a[0] - b[0], a[1] - b[1]))


def point_segment_distance(p: Point, seg: Segment) -> float:
    """Euclidean distance from ``p`` to the closed segment ``seg``."""
    a, b = seg
    dx, dy = b[0] - a[0], b[1] - a[1]
    length2 = dx * dx + dy * dy
    if length2 == 0.0:
        return _dist(p, a)
    t = ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / length2
    t = min(1.0, max(0.0, t))
    return _dist(p, (a[0] + t * dx, a[1] + t * dy))


def segments_touch(s: Segment, t: Segment, eps: float) -> bool:
    """True when the closed segments ``s`` and ``t`` come within ``eps`` of each other."""
    (a, b), (c, d) = s, t
    d1, d2 = cross(a, b, c), cross(a, b, d)
    d3, d4 = cross(c, d, a), cross(c, d, b)
    len_s, len_t = max(_dist(a, b), eps), max(_dist(c, d), eps)
    # a proper crossing: each segment's end points strictly on both sides of the other's line
    if (d1 > eps * len_s and d2 < -eps * len_s or d1 < -eps * len_s and d2 > eps * len_s) and (
        d3 > eps * len_t and d4 < -eps * len_t or d3 < -eps * len_t and d4 > eps * len_t
    ):
        return True
    return min(
        point_segment_distance(c, s), point_segment_distance(d, s),
        point_segment_distance(a, t), point_segment_distance(b, t),
    ) <= eps


def edges(poly: Sequence[Point]) -> list[Segment]:
    """The closed boundary of ``poly`` as a list of segments, the last one back to the start."""
    return [(poly[k], poly[(k + 1) % len(poly)]) for k in range(len(poly))]


def simplicity_problem(poly: Sequence[Point], eps: float) -> str | None:
    """Why ``poly`` is not a simple polygon, or ``None`` when it is one.

    Checks: at least three vertices, no zero-length edge, no edge folding back onto the one
    before it, no two non-neighbouring edges touching, and an area larger than ``eps**2``.
    """
    n = len(poly)
    if n < 3:
        return f"a polygon needs at least 3 vertices, got {n}"
    segs = edges(poly)
    for k, (a, b) in enumerate(segs):
        if _dist(a, b) <= eps:
            return f"vertex {k + 1} repeats vertex {(k + 1) % n + 1}"
    for k in range(n):
        prev, here, nxt = poly[k - 1], poly[k], poly[(k + 1) % n]
        d1 = (here[0] - prev[0], here[1] - prev[1])
        d2 = (nxt[0] - here[0], nxt[1] - here[1])
        turn = d1[0] * d2[1] - d1[1] * d2[0]
        if abs(turn) <= eps * max(_dist(prev, here), _dist(here, nxt)) and (
                d1[0] * d2[0] + d1[1] * d2[1]) < 0:
            return f"the boundary folds back on itself at vertex {k + 1}"
    for i in range(n):
        for j in range(i + 2, n):
            if i == 0 and j == n - 1:
                continue  # neighbours through the closing edge
            if segments_touch(segs[i], segs[j], eps):
                return f"edges {i + 1} and {j + 1} of the boundary intersect"
    if abs(signed_area(poly)) <= eps * eps:
        return "the polygon has zero area"
    return None


def counter_clockwise(poly: Sequence[Point]) -> list[Point]:
    """The vertices of ``poly`` in counter-clockwise order."""
    pts = list(poly)
    return pts if signed_area(pts) > 0 else pts[::-1]


def drop_collinear(poly: Sequence[Point], eps: float) -> list[Point]:
    """``poly`` without the vertices that lie on the straight line through their neighbours."""
    pts = list(poly)
    changed = True
    while changed and len(pts) > 3:
        changed = False
        for k in range(len(pts)):
            prev, here, nxt = pts[k - 1], pts[k], pts[(k + 1) % len(pts)]
            if point_segment_distance(here, (prev, nxt)) <= eps:
                del pts[k]
                changed = True
                break
    return pts


def _in_closed_triangle(p: Point, a: Point, b: Point, c: Point, eps: float) -> bool:
    scale = max(_dist(a, b), _dist(b, c), _dist(c, a), eps)
    tol = eps * scale
    return cross(a, b, p) >= -tol and cross(b, c, p) >= -tol and cross(c, a, p) >= -tol


def triangulate(poly: Sequence[Point], eps: float) -> list[tuple[Point, Point, Point]]:
    """Ear-clipping triangulation of a simple polygon (counter-clockwise triangles).

    Raises
    ------
    ValueError
        If no ear can be found, which for a polygon that passed
        :func:`simplicity_problem` means a numerically degenerate input.
    """
    pts = drop_collinear(counter_clockwise(poly), eps)
    triangles: list[tuple[Point, Point, Point]] = []
    while len(pts) > 3:
        n = len(pts)
        for k in range(n):
            a, b, c = pts[k - 1], pts[k], pts[(k + 1) % n]
            if cross(a, b, c) <= eps * max(_dist(a, b), _dist(b, c)):
                continue  # reflex or flat corner
            others = (pts[m] for m in range(n) if m not in (k - 1 if k else n - 1, k, (k + 1) % n))
            if any(_in_closed_triangle(p, a, b, c, eps) for p in others):
                continue
            triangles.append((a, b, c))
            del pts[k]
            break
        else:
            raise ValueError("cannot triangulate polygon")
    triangles.append((pts[0], pts[1], pts[2]))
    return triangles


def clip_convex(subject: Sequence[Point], clip: Sequence[Point]) -> list[Point]:
    """Sutherland-Hodgman: the part of convex ``subject`` inside convex counter-clockwise ``clip``."""
    out = list(subject)
    for k in range(len(clip)):
        a, b = clip[k], clip[(k + 1) % len(clip)]
        src, out = out, []
        if not src:
            break
        for m in range(len(src)):
            p, q = src[m], src[(m + 1) % len(src)]
            cp, cq = cross(a, b, p), cross(a, b, q)
            if cp >= 0:
                out.append(p)
            if (cp >= 0) != (cq >= 0):
                t = cp / (cp - cq)
                out.append((p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])))
    return out


def bbox(poly: Sequence[Point]) -> tuple[float, float, float, float]:
    """``(xmin, ymin, xmax, ymax)`` of ``poly``."""
    xs = [p[0] for p in poly]
    ys = [p[1] for p in poly]
    return (min(xs), min(ys), max(xs), max(ys))


def _boxes_overlap(b1, b2, margin: float) -> bool:
    return (b1[0] < b2[2] - margin and b2[0] < b1[2] - margin
            and b1[1] < b2[3] - margin and b2[1] < b1[3] - margin)


def overlap_area(tri_a: Sequence[tuple[Point, Point, Point]],
                 tri_b: Sequence[tuple[Point, Point, Point]], eps: float) -> float:
    """The area two triangulated polygons share (exact up to rounding)."""
    total = 0.0
    boxes_b = [bbox(t) for t in tri_b]
    for ta in tri_a:
        box_a = bbox(ta)
        for tb, box_b in zip(tri_b, boxes_b):
            if not _boxes_overlap(box_a, box_b, eps):
                continue
            piece = clip_convex(ta, tb)
            if len(piece) >= 3:
                total += abs(signed_area(piece))
    return total


def collinear_overlap(s: Segment, t: Segment, eps: float) -> Segment | None:
    """The common part of two segments lying on one line, if it is longer than ``eps``."""
    (p, q) = s
    length = _dist(p, q)
    if length <= eps:
        return None
    ux, uy = (q[0] - p[0]) / length, (q[1] - p[1]) / length
    for r in t:
        if abs(ux * (r[1] - p[1]) - uy * (r[0] - p[0])) > eps:
            return None
    u1 = ux * (t[0][0] - p[0]) + uy * (t[0][1] - p[1])
    u2 = ux * (t[1][0] - p[0]) + uy * (t[1][1] - p[1])
    lo, hi = max(0.0, min(u1, u2)), min(length, max(u1, u2))
    if hi - lo <= eps:
        return None
    return ((p[0] + lo * ux, p[1] + lo * uy), (p[0] + hi * ux, p[1] + hi * uy))


def merge_collinear(pieces: Sequence[Segment], eps: float) -> list[Segment]:
    """Join segments that lie on one line and touch or overlap into single segments."""
    out = list(pieces)
    merged = True
    while merged:
        merged = False
        for i in range(len(out)):
            for j in range(i + 1, len(out)):
                joined = _join(out[i], out[j], eps)
                if joined is not None:
                    out[i] = joined
                    del out[j]
                    merged = True
                    break
            if merged:
                break
    return out


def _join(s: Segment, t: Segment, eps: float) -> Segment | None:
    p, q = s
    length = _dist(p, q)
    ux, uy = (q[0] - p[0]) / length, (q[1] - p[1]) / length
    for r in t:
        if abs(ux * (r[1] - p[1]) - uy * (r[0] - p[0])) > eps:
            return None
    us = [0.0, length] + [ux * (r[0] - p[0]) + uy * (r[1] - p[1]) for r in t]
    if min(us[2:]) > length + eps or max(us[2:]) < -eps:
        return None
    lo, hi = min(us), max(us)
    return ((p[0] + lo * ux, p[1] + lo * uy), (p[0] + hi * ux, p[1] + hi * uy))


def contains_point(poly: Sequence[Point], point: Point, eps: float) -> bool:
    """True when ``point`` is inside the closed polygon ``poly`` (boundary included)."""
    segs = edges(poly)
    if any(point_segment_distance(point, s) <= eps for s in segs):
        return True
    x, y = point
    inside = False
    for (a, b) in segs:
        if (a[1] > y) != (b[1] > y):
            x_cross = a[0] + (y - a[1]) * (b[0] - a[0]) / (b[1] - a[1])
            if x_cross > x:
                inside = not inside
    return inside
