"""LTLMoP's region files (``.regions``) read as a workspace.

LTLMoP (github.com/VerifiableRobotics/LTLMoP, ``src/lib/regions.py`` and
``src/lib/fileMethods.py``) stores a map as headed sections: a line ``Key: # comment`` starts a
section, the lines after it (until the next header) are its data, and lines starting with ``#``
and blank lines are skipped.  The sections are

* ``Regions``: a JSON list of regions, each ``{"name", "type": "rect" | "poly", "position":
  [x, y], "size": [w, h], "points": [[x, y], ...], "holeList": [[[x, y], ...], ...], "color",
  "isObstacle"}``: a ``rect`` is its bounding box, ``position`` to ``position + size``; a
  ``poly``'s ``points`` (and holes) are relative to ``position``.  Files of LTLMoP's first
  region editor hold one tab-separated line per region instead: ``name, type, x, y, width,
  height, red, green, blue, x1, y1, x2, y2, ...``; both are read.
* ``Obstacles``: names of regions to treat as obstacles (as is ``"isObstacle": true``).
* ``Transitions``: LTLMoP's own adjacency (pairs of regions and their shared faces).
  mrsynth computes adjacency from the polygons, as for any workspace (two regions are adjacent
  when they share a boundary segment of positive length); the file's list is kept in
  :attr:`LtlmopMap.transitions` for comparison.
* ``Background``, ``CalibrationPoints``, ``Thumbnail``: pictures and calibration of LTLMoP's
  editor, ignored.

LTLMoP draws with the y axis pointing down; mrsynth's y axis points up, so every ``y`` becomes
``-y`` (the map looks as it does in LTLMoP's editor).

**Which regions a robot may be in.**  The region called ``boundary`` is the outline of the whole
map, not a place: it is left out (kept in :attr:`LtlmopMap.boundary`).  Obstacles are left out
too (:attr:`LtlmopMap.obstacles`): a robot is never in one.  mrsynth does not subtract an
obstacle from a region drawn over it, and does not create LTLMoP's ``others`` region (the part
of the boundary no region covers, which LTLMoP's decomposition adds): a map whose remaining
regions do not form a connected workspace is refused with a :class:`WorkspaceError` that says
so.  A region with holes is refused as well (mrsynth's regions are simple polygons).
"""

from __future__ import annotations

import json
import logging
import math
import os
import re
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import SpecError, WorkspaceError
from . import geometry
from .regions import Point, Region, Workspace

log = logging.getLogger(__name__)

#: The name LTLMoP gives the outline of the map.
BOUNDARY = "boundary"

_HEADER = re.compile(r"^(?P<key>\w+):\s*(?:#.*)?$")


@dataclass(frozen=True)
class LtlmopMap:
    """An LTLMoP map: the workspace a robot moves in, and what the file says besides.

    Attributes
    ----------
    workspace
        The regions a robot may be in (neither ``boundary`` nor an obstacle), in file order.
    boundary
        The outline of the map, ``None`` when the file has no region ``boundary``.
    obstacles
        Obstacle name -> polygon.
    transitions
        LTLMoP's adjacency from the ``Transitions`` section, as pairs of names (both regions
        of the workspace), sorted.
    file
        The file it was read from.
    """

    workspace: Workspace
    boundary: tuple[Point, ...] | None = None
    obstacles: dict[str, tuple[Point, ...]] = field(default_factory=dict)
    transitions: tuple[tuple[str, str], ...] = ()
    file: str | None = None


def read_ltlmop_regions(path_or_text: str | os.PathLike, *, filename: str | None = None
                        ) -> LtlmopMap:
    """Read an LTLMoP ``.regions`` file (or its text).

    Parameters
    ----------
    path_or_text
        A path, or the text itself (a string with a line break is text).
    filename
        The name errors report (defaults to the path).

    Raises
    ------
    SpecError
        The file cannot be read, or is not a region file (no ``Regions`` section, JSON that does
        not parse, a region without the fields its type needs).
    WorkspaceError
        The regions a robot may be in are not a workspace (holes, overlaps, not connected),
        located at the line of the region concerned.

    Examples
    --------
    >>> text = '''Regions: # Stored as JSON string
    ... [{"name": "a", "type": "rect", "position": [0, 0], "size": [10, 10], "color": [0, 0, 0]},
    ...  {"name": "b", "type": "rect", "position": [10, 0], "size": [10, 10], "color": [0, 0, 0]}]
    ... '''
    >>> m = read_ltlmop_regions(text)
    >>> m.workspace.names, m.workspace.region("b").polygon
    (('a', 'b'), ((10.0, 0.0), (20.0, 0.0), (20.0, -10.0), (10.0, -10.0)))
    """
    text, filename = _source(path_or_text, filename)
    sections, lines = _sections(text, filename)
    if "Regions" not in sections:
        raise SpecError("no Regions section", file=filename, line=1, column=1,
                        expected="an LTLMoP region file with a 'Regions:' section")
    obstacles = {name for name in sections.get("Obstacles", []) if name}
    raw = _regions(sections["Regions"], lines["Regions"], text, filename)
    regions: list[Region] = []
    boundary = None
    obstacle_polygons: dict[str, tuple[Point, ...]] = {}
    where: dict[str, int] = {}
    for name, polygon, holes, is_obstacle, line in raw:
        where[name] = line
        if name == BOUNDARY:
            boundary = polygon
            continue
        if is_obstacle or name in obstacles:
            obstacle_polygons[name] = polygon
            continue
        if holes:
            raise WorkspaceError(f"region {name!r} has {len(holes)} hole(s)", file=filename,
                                 line=line, column=1,
                                 expected="regions without holes (mrsynth's regions are simple "
                                          "polygons): split it into regions around the hole")
        try:
            regions.append(Region(name, polygon))
        except WorkspaceError as err:
            raise err.located(file=filename, line=line, column=1) from None
    unknown = obstacles - set(where)
    if unknown:
        raise SpecError(f"obstacle {sorted(unknown)[0]!r} is not a region of the file",
                        file=filename, line=lines["Obstacles"][0], column=1,
                        expected="names of regions in the Regions section")
    if not regions:
        raise WorkspaceError("the map has no region a robot may be in", file=filename,
                             line=lines["Regions"][0], column=1,
                             expected="a region that is neither 'boundary' nor an obstacle")
    workspace = _workspace(regions, boundary, where, lines["Regions"][0], filename)
    kept = set(workspace.names)
    transitions = sorted({tuple(sorted(pair)) for pair in _transitions(sections)
                          if set(pair) <= kept and pair[0] != pair[1]})
    log.debug("%s: %d regions, %d obstacles, boundary %s", filename or "<input>",
              len(regions), len(obstacle_polygons), "yes" if boundary else "no")
    return LtlmopMap(workspace, boundary, obstacle_polygons, tuple(transitions), filename)


def _source(path_or_text, filename):
    if isinstance(path_or_text, os.PathLike) or (
            isinstance(path_or_text, str) and path_or_text and "\n" not in path_or_text):
        path = Path(path_or_text)
        try:
            return path.read_text(encoding="utf-8"), filename or str(path)
        except (OSError, UnicodeDecodeError) as err:
            raise SpecError(f"cannot read {path}: {err}", file=filename or str(path)) from None
    if not isinstance(path_or_text, str):
        raise TypeError(f"expected a path or the text of a file, not {type(path_or_text).__name__}")
    return path_or_text, filename


def _sections(text: str, filename):
    """``fileMethods.readFromFile``: header -> data lines, and header -> their line numbers."""
    sections: dict[str, list[str]] = {}
    lines: dict[str, list[int]] = {}
    key = None
    for number, raw in enumerate(text.splitlines(), start=1):
        if raw.startswith("#") or not raw.strip():
            continue
        match = _HEADER.match(raw)
        if match:
            key = match["key"]
            sections[key], lines[key] = [], [number]
            continue
        if key is None:
            raise SpecError("data before the first section header", file=filename, line=number,
                            column=1, expected="a header such as 'Regions:'")
        sections[key].append(raw.strip())
        lines[key].append(number)
    return sections, lines


def _regions(data: list[str], numbers: list[int], text: str, filename):
    """The regions as ``(name, polygon, holes, is_obstacle, line)`` in file order."""
    body = "\n".join(data)
    try:
        records = json.loads(body)
    except json.JSONDecodeError as err:
        if data and data[0].lstrip().startswith("["):
            line = numbers[min(err.lineno, len(numbers) - 1)]
            raise SpecError(f"the Regions section is not valid JSON: {err.msg}", file=filename,
                            line=line, column=err.colno) from None
        # LTLMoP's first format: one tab-separated line per region
        return [_old_region(row, number, filename) for row, number in zip(data, numbers[1:])]
    if not isinstance(records, list):
        raise SpecError("the Regions section is not a JSON list", file=filename,
                        line=numbers[0], column=1, expected="[{...}, {...}]")
    out = []
    for k, record in enumerate(records):
        out.append(_json_region(record, k, text, numbers, filename))
    return out


def _line_of_name(name: str, text: str, numbers: list[int]) -> int:
    match = re.search(r'"name"\s*:\s*' + re.escape(json.dumps(name)), text)
    if match is None:
        return numbers[0]
    return text.count("\n", 0, match.start()) + 1


def _json_region(record, k: int, text: str, numbers: list[int], filename):
    if not isinstance(record, dict) or not isinstance(record.get("name"), str):
        raise SpecError(f"region {k + 1} of the Regions section has no name", file=filename,
                        line=numbers[0], column=1, expected='{"name": ..., "type": ...}')
    name = record["name"]
    line = _line_of_name(name, text, numbers)

    def need(key):
        if key not in record:
            raise SpecError(f"region {name!r} has no {key!r}", file=filename, line=line,
                            column=1, expected=f"a {key!r} field")
        return record[key]

    kind = str(record.get("type", "poly")).lower()
    position = _pair(need("position"), name, "position", filename, line)
    if kind == "rect":
        width, height = _pair(need("size"), name, "size", filename, line)
        relative = [(0.0, 0.0), (width, 0.0), (width, height), (0.0, height)]
        holes: list = []
    else:
        relative = [_pair(p, name, "a point", filename, line) for p in _list(need("points"),
                                                                              name, filename, line)]
        holes = [[_pair(p, name, "a hole point", filename, line) for p in _list(h, name, filename,
                                                                                line)]
                 for h in _list(record.get("holeList", []), name, filename, line)]
    polygon = _absolute(relative, position)
    return (name, polygon, [_absolute(h, position) for h in holes],
            bool(record.get("isObstacle", False)), line)


def _old_region(row: str, line: int, filename):
    fields = row.split("\t")
    try:
        name, kind = fields[0], fields[1].lower()
        x, y, width, height = (float(v) for v in fields[2:6])
        coords = [float(v) for v in fields[9:]]
    except (IndexError, ValueError):
        raise SpecError("cannot read this region line", file=filename, line=line, column=1,
                        expected="name, type, x, y, width, height, red, green, blue, then "
                                 "vertices, separated by tabs") from None
    if kind == "rect":
        relative = [(0.0, 0.0), (width, 0.0), (width, height), (0.0, height)]
    else:
        if len(coords) % 2:
            raise SpecError(f"region {name!r} has an odd number of vertex coordinates",
                            file=filename, line=line, column=1, expected="pairs x, y")
        relative = list(zip(coords[0::2], coords[1::2]))
    return (name, _absolute(relative, (x, y)), [], False, line)


def _pair(value, name, what, filename, line) -> tuple[float, float]:
    try:
        x, y = value
        point = (float(x), float(y))
    except (TypeError, ValueError):
        raise SpecError(f"{what} of region {name!r} is not a pair of numbers", file=filename,
                        line=line, column=1, expected="[x, y]") from None
    if not all(math.isfinite(c) for c in point):
        raise SpecError(f"{what} of region {name!r} is not finite", file=filename, line=line,
                        column=1, expected="finite numbers")
    return point


def _list(value, name, filename, line) -> list:
    if not isinstance(value, list):
        raise SpecError(f"region {name!r}: expected a list", file=filename, line=line,
                        column=1, expected="[[x, y], ...]")
    return value


def _absolute(points, position) -> tuple[Point, ...]:
    """LTLMoP's relative, y-down points -> mrsynth's absolute, y-up points.

    A vertex equal to the one before it is dropped: LTLMoP skips the zero-length side it makes
    (``Region.getFaces``).
    """
    px, py = position
    out: list[Point] = []
    for x, y in points:
        p = (px + x, 0.0 - (py + y))
        if not out or p != out[-1]:
            out.append(p)
    if len(out) > 1 and out[0] == out[-1]:
        out.pop()
    return tuple(out)


def _transitions(sections) -> list[tuple[str, str]]:
    out = []
    for row in sections.get("Transitions", []):
        fields = row.split("\t")
        if len(fields) >= 2:
            out.append((fields[0], fields[1]))
    return out


def _workspace(regions: list[Region], boundary, where: dict[str, int], header: int, filename
               ) -> Workspace:
    try:
        workspace = Workspace(tuple(regions))
    except WorkspaceError as err:
        named = re.findall(r"'([^']+)'", err.message)
        line = where.get(named[-1], header) if named else header
        raise WorkspaceError(err.message, file=filename, line=line, column=1,
                             expected=err.expected) from None
    parts = workspace.components()
    if len(parts) > 1 and boundary is not None:
        covered = sum(r.area for r in regions)
        total = abs(geometry.signed_area(boundary))
        if total > 0 and covered < total * (1 - 1e-6):
            # LTLMoP's robot would cross the uncovered rest: read without it, the map is not
            # the one LTLMoP means, so it is refused rather than drawn apart
            apart = parts[1][0]
            raise WorkspaceError(
                f"the workspace is not connected: {apart!r} cannot be reached from "
                f"{parts[0][0]!r} (the regions cover {100 * covered / total:.0f}% of the "
                "boundary; LTLMoP moves a robot through the rest, its 'others' region, which "
                "mrsynth does not create: draw that space as regions)",
                file=filename, line=header, column=1,
                expected="regions that share edges, or the uncovered space drawn as regions")
    return workspace
