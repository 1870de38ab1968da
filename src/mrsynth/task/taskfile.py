"""Task files: YAML documents describing a workspace, robots and GR(1) formulas.

A task file is a mapping with these keys (``workspace`` and ``robots`` are required)::

    name: example2                     # optional; the file's stem by default
    description: free text             # optional, kept in Task.meta
    workspace:                         # either polygons ...
      regions:
        r1: [[0, 1], [1, 1], [1, 2], [0, 2]]
        r2: [[1, 1], [2, 1], [2, 2], [1, 2]]
    #  ... or a grid of unit squares r1..rN, row by row from the top-left:
    #  grid: {rows: 2, cols: 3}        # optional size: 1.0
    #  ... or an LTLMoP map, relative to the task file (mrsynth.workspace.ltlmop_regions):
    #  regions_file: floorplan.regions
    robots:
      - name: robot1
        start: r1
        sensors: [glass]               # environment Booleans
        actions: [carrying_glass]      # system Booleans
        speed: 0.5                     # optional, length units per second (time model)
    proximity: true                    # default: no two robots ever in one region
    env_init: []                       # six sections, each a list of formulas
    env_safety: []
    env_liveness: []                   # a liveness line is one goal, []<> already
    sys_init: []
    sys_safety: ["robot1.glass' -> robot1.carrying_glass'"]
    sys_liveness: [robot1.in(r2)]

The formula syntax is described in :mod:`mrsynth.logic.formula`; a safety line may be written
``[](...)``/``G(...)`` and a liveness line ``[]<> f``/``GF f``, which say what the section means
already.  A workspace need not be connected (a robot stays in the part it starts in).  The file is read through
yaml's composed nodes, so that every error -- from a YAML syntax error to an unknown sensor in
the middle of a formula -- names the file, line and column it is about.  A formula that starts
with ``!`` must be quoted, because YAML reads a leading ``!`` as a tag.
"""

from __future__ import annotations

import logging
import os
from pathlib import Path

import yaml
import yaml.constructor

from ..encodings import names as variable_names
from ..errors import SpecError, UnknownNameError, WorkspaceError
from ..workspace import Region, Workspace, check_polygon, find_overlap, grid_workspace
from ..workspace.ltlmop_regions import read_ltlmop_regions
from ..workspace.regions import RELATIVE_TOLERANCE
from ..workspace.timing import check_speed
from ..logic import ast
from ..logic.formula import Locator, parse_formula
from .size import check as size_check, limit as size_limit
from .task import SECTIONS, Robot, Task, check_name

log = logging.getLogger(__name__)

__all__ = ["load_task", "parse_task", "parse_formula"]

_TOP_KEYS = ("name", "description", "workspace", "robots", "proximity") + SECTIONS
_ROBOT_KEYS = ("name", "start", "sensors", "actions", "speed")
_STR = "tag:yaml.org,2002:str"
_INT = "tag:yaml.org,2002:int"
_FLOAT = "tag:yaml.org,2002:float"
_BOOL = "tag:yaml.org,2002:bool"
_NULL = "tag:yaml.org,2002:null"
_KINDS = {_STR: "a string", _INT: "an integer", _FLOAT: "a number", _BOOL: "true or false",
          _NULL: "nothing"}


def load_task(path: str | os.PathLike, *, max_size: int | None = None) -> Task:
    """Read the task file at ``path``.

    ``max_size`` bounds the game the task may become (:mod:`mrsynth.task.size`): ``None`` for
    the limit of :func:`mrsynth.task.size.limit`, ``0`` for none.  A grid over it is refused
    before its regions are made.

    Raises
    ------
    SpecError
        The file cannot be read, or it is not a valid task file (a subclass of
        :class:`~mrsynth.errors.SpecError` says which kind of problem; every one carries the
        file, line and column).
    """
    filename = os.fspath(path)
    try:
        text = Path(filename).read_text(encoding="utf-8")
    except UnicodeDecodeError as err:
        raise SpecError(f"the task file is not UTF-8 text ({err.reason})", file=filename) from None
    except OSError as err:
        raise SpecError(f"cannot read the task file: {err.strerror or err}",
                        file=filename) from None
    return parse_task(text, filename, max_size=max_size)


def parse_task(text: str, filename: str = "<task>", *, max_size: int | None = None) -> Task:
    """Read a task from the text of a task file; ``filename`` is used in errors only.

    ``max_size`` as for :func:`load_task`.

    Raises
    ------
    SpecError
        As :func:`load_task`.
    """
    limit = size_limit() if max_size is None else (max_size or None)
    return _Reader(text, filename, limit).task()


class _Reader:
    """One reading of one task file: the text, its composed YAML nodes and the errors they give."""

    def __init__(self, text: str, filename: str, max_size: int | None = None) -> None:
        self.text = text
        self.filename = filename
        self.max_size = max_size
        self.constructor = yaml.constructor.SafeConstructor()

    # ------------------------------------------------------------------ errors
    def where(self, index: int) -> tuple[int, int]:
        """1-based line and column of a 0-based character index into the file."""
        line = self.text.count("\n", 0, index) + 1
        column = index - (self.text.rfind("\n", 0, index) + 1) + 1
        return (line, column)

    def error(self, cls: type[SpecError], message: str, node: yaml.Node | None,
              expected: str | None = None) -> SpecError:
        line = column = None
        if node is not None:
            line, column = self.where(node.start_mark.index)
        return cls(message, file=self.filename, line=line, column=column, expected=expected)

    def relocate(self, err: SpecError, node: yaml.Node) -> SpecError:
        line, column = self.where(node.start_mark.index)
        return err.located(file=self.filename, line=line, column=column)

    # ------------------------------------------------------------------ typed nodes
    def compose(self) -> yaml.Node | None:
        try:
            return yaml.compose(self.text, Loader=yaml.SafeLoader)
        except yaml.MarkedYAMLError as err:
            mark = err.problem_mark or err.context_mark
            problem = err.problem or err.context or "not a YAML document"
            if err.problem and err.context:
                problem += f" ({err.context})"
            hint = None
            if "tag" in problem or "tag" in (err.context or ""):
                hint = "a quoted string: a formula that starts with '!' must be quoted in YAML"
            line, column = (mark.line + 1, mark.column + 1) if mark else (None, None)
            raise SpecError(f"invalid YAML: {problem}", file=self.filename, line=line,
                            column=column, expected=hint) from None
        except yaml.YAMLError as err:  # reader errors: a character YAML does not accept
            position = getattr(err, "position", None)
            line, column = self.where(position) if position is not None else (None, None)
            raise SpecError(f"invalid YAML: {err}", file=self.filename, line=line,
                            column=column) from None

    def kind(self, node: yaml.Node) -> str:
        if isinstance(node, yaml.MappingNode):
            return "a mapping"
        if isinstance(node, yaml.SequenceNode):
            return "a list"
        return _KINDS.get(node.tag, f"a value tagged {node.tag}")

    def check_tag(self, node: yaml.Node) -> None:
        if not node.tag.startswith("tag:yaml.org,2002:"):
            raise self.error(SpecError, f"unexpected YAML tag {node.tag}", node,
                             "a quoted string: a formula that starts with '!' must be quoted in "
                             "YAML")

    def mapping(self, node: yaml.Node, what: str, allowed: tuple[str, ...],
                required: tuple[str, ...] = ()) -> dict[str, tuple[yaml.Node, yaml.Node]]:
        """The entries of a mapping node, checked: string keys, no repeats, only ``allowed``."""
        if not isinstance(node, yaml.MappingNode):
            self.check_tag(node)
            raise self.error(SpecError, f"{what} must be a mapping, not {self.kind(node)}", node,
                             "keys " + ", ".join(allowed))
        out: dict[str, tuple[yaml.Node, yaml.Node]] = {}
        for key, value in node.value:
            if not isinstance(key, yaml.ScalarNode) or key.tag != _STR:
                raise self.error(SpecError, f"a key of {what} must be a name, not "
                                 f"{self.kind(key)}", key, "one of " + ", ".join(allowed))
            if key.value in out:
                raise self.error(SpecError, f"key {key.value!r} appears twice in {what}", key)
            if key.value not in allowed:
                raise self.error(SpecError, f"unknown key {key.value!r} in {what}", key,
                                 "one of " + ", ".join(allowed))
            out[key.value] = (key, value)
        for key in required:
            if key not in out:
                raise self.error(SpecError, f"missing key {key!r} in {what}", node,
                                 "keys " + ", ".join(required))
        return out

    def free_mapping(self, node: yaml.Node, what: str) -> list[tuple[yaml.Node, yaml.Node]]:
        """The entries of a mapping with arbitrary name keys (no repeats)."""
        if not isinstance(node, yaml.MappingNode):
            self.check_tag(node)
            raise self.error(SpecError, f"{what} must be a mapping, not {self.kind(node)}", node)
        seen: set[str] = set()
        for key, _ in node.value:
            if not isinstance(key, yaml.ScalarNode) or key.tag != _STR:
                raise self.error(SpecError, f"a key of {what} must be a name, not "
                                 f"{self.kind(key)}", key)
            if key.value in seen:
                raise self.error(SpecError, f"{key.value!r} appears twice in {what}", key)
            seen.add(key.value)
        return list(node.value)

    def sequence(self, node: yaml.Node, what: str, *, allow_null: bool = True
                 ) -> list[yaml.Node]:
        if allow_null and isinstance(node, yaml.ScalarNode) and node.tag == _NULL:
            return []
        if not isinstance(node, yaml.SequenceNode):
            self.check_tag(node)
            raise self.error(SpecError, f"{what} must be a list, not {self.kind(node)}", node,
                             "a list such as [a, b] or lines starting with '- '")
        return list(node.value)

    def scalar(self, node: yaml.Node, tags: tuple[str, ...], what: str, expected: str):
        if not isinstance(node, yaml.ScalarNode) or node.tag not in tags:
            self.check_tag(node)
            raise self.error(SpecError, f"{what} must be {expected}, not {self.kind(node)}",
                             node, expected)
        return self.constructor.construct_object(node, deep=True)

    def string(self, node: yaml.Node, what: str) -> str:
        return self.scalar(node, (_STR,), what, "a string")

    def name(self, node: yaml.Node, what: str) -> str:
        value = self.scalar(node, (_STR,), f"the {what} name", "a name")
        try:
            return check_name(value, what)
        except SpecError as err:
            raise self.relocate(err, node) from None

    # ------------------------------------------------------------------ the document
    def task(self) -> Task:
        root = self.compose()
        if root is None:
            raise SpecError("the task file is empty", file=self.filename, line=1, column=1,
                            expected="a mapping with keys workspace, robots and formula sections")
        top = self.mapping(root, "the task file", _TOP_KEYS, ("workspace", "robots"))
        name = Path(self.filename).stem if not self.filename.startswith("<") else "task"
        meta: dict = {}
        if "name" in top:
            name = self.string(top["name"][1], "the task name")
        if "description" in top:
            meta["description"] = self.string(top["description"][1], "the description")
        proximity = True
        if "proximity" in top:
            proximity = self.scalar(top["proximity"][1], (_BOOL,), "proximity", "true or false")
        robots_node = top["robots"][1]
        count = len(robots_node.value) if isinstance(robots_node, yaml.SequenceNode) else 1
        workspace = self.workspace(top["workspace"][1], count)
        robots = self.robots(top["robots"][1], workspace, proximity)
        sections = {s: self.section(top[s][1], s) if s in top else () for s in SECTIONS}
        lines = {s: tuple((item.start_mark.line + 1, str(item.value).strip())
                          for item in self.sequence(top[s][1], s)) for s in SECTIONS if s in top}
        if lines:   # the file's line and text of every formula, for messages in the task's words
            meta["lines"] = lines
        task = Task(workspace=workspace, robots=robots, proximity=proximity, name=name,
                    source=self.filename, meta=meta, **sections)
        log.debug("read task %s from %s: %d robots, %d regions", name, self.filename,
                  len(robots), len(workspace.regions))
        return task

    def workspace(self, node: yaml.Node, robots: int = 1) -> Workspace:
        entries = self.mapping(node, "workspace", ("regions", "grid", "regions_file"))
        if len(entries) != 1:
            message = ("give one of regions, grid and regions_file in workspace" if entries
                       else "missing key 'regions', 'grid' or 'regions_file' in workspace")
            raise self.error(SpecError, message, node,
                             "regions: {r1: [[x, y], ...], ...}, grid: {rows: R, cols: C} or "
                             "regions_file: map.regions")
        if "regions_file" in entries:
            return self.regions_file(entries["regions_file"][1])
        if "grid" in entries:
            key, grid = entries["grid"]
            spec = self.mapping(grid, "grid", ("rows", "cols", "size"), ("rows", "cols"))
            rows = self.scalar(spec["rows"][1], (_INT,), "grid rows", "an integer")
            cols = self.scalar(spec["cols"][1], (_INT,), "grid cols", "an integer")
            for what, value in (("rows", rows), ("cols", cols)):
                if value < 1:
                    raise self.error(WorkspaceError, f"grid {what} must be at least 1, got "
                                     f"{value}", spec[what][1], "an integer >= 1")
            size = 1.0
            if "size" in spec:
                size = self.scalar(spec["size"][1], (_INT, _FLOAT), "grid size", "a number")
                if not size > 0:
                    raise self.error(WorkspaceError, f"grid size must be positive, got {size}",
                                     spec["size"][1], "a number > 0")
            try:
                size_check(rows * cols, robots, what=f"a {rows} x {cols} grid",
                           max_size=self.max_size)
            except SpecError as err:
                raise self.relocate(err, grid) from None
            try:
                return grid_workspace(rows, cols, size=size)
            except WorkspaceError as err:
                raise self.relocate(err, grid) from None
        key, regions_node = entries["regions"]
        regions: list[Region] = []
        nodes: dict[str, tuple[yaml.Node, yaml.Node]] = {}
        for name_node, poly_node in self.free_mapping(regions_node, "regions"):
            region_name = self.string(name_node, "a region name")
            points = []
            for k, point in enumerate(self.sequence(poly_node, f"the polygon of {region_name}",
                                                    allow_null=False)):
                coords = self.sequence(point, f"vertex {k + 1} of {region_name}",
                                       allow_null=False)
                if len(coords) != 2:
                    raise self.error(WorkspaceError, f"vertex {k + 1} of region {region_name!r} "
                                     f"has {len(coords)} coordinates", point, "[x, y]")
                points.append(tuple(self.scalar(c, (_INT, _FLOAT), "a coordinate", "a number")
                                    for c in coords))
            try:
                regions.append(Region(region_name, tuple(points)))
            except WorkspaceError as err:
                raise self.relocate(err, name_node) from None
            nodes[region_name] = (name_node, poly_node)
        if not regions:
            raise self.error(WorkspaceError, "the workspace has no regions", regions_node,
                             "at least one region")
        xs = [p[0] for r in regions for p in r.polygon]
        ys = [p[1] for r in regions for p in r.polygon]
        eps = RELATIVE_TOLERANCE * max(max(xs) - min(xs), max(ys) - min(ys), 1.0)
        for region in regions:
            try:
                check_polygon(region, eps)
            except WorkspaceError as err:
                raise self.relocate(err, nodes[region.name][1]) from None
        pair = find_overlap(regions, eps)
        if pair is not None:
            raise self.error(WorkspaceError, f"regions {pair[0]!r} and {pair[1]!r} overlap",
                             nodes[pair[1]][0], "regions that meet only along their boundaries")
        try:
            return Workspace(tuple(regions))
        except WorkspaceError as err:
            raise self.relocate(err, key) from None

    def regions_file(self, node: yaml.Node) -> Workspace:
        """The workspace of an LTLMoP ``.regions`` file named relative to the task file."""
        name = self.string(node, "the regions file")
        path = Path(name)
        if not path.is_absolute() and self.filename != "<task>":
            path = Path(self.filename).parent / path
        if not path.is_file():
            raise self.error(SpecError, f"no regions file {str(path)!r}", node,
                             "an LTLMoP .regions file, relative to the task file")
        # errors inside the map name the map's file, line and column
        return read_ltlmop_regions(path).workspace

    def robots(self, node: yaml.Node, workspace: Workspace, proximity: bool
               ) -> tuple[Robot, ...]:
        items = self.sequence(node, "robots", allow_null=False)
        if not items:
            raise self.error(SpecError, "the task has no robots", node, "at least one robot")
        robots: list[Robot] = []
        starts: dict[str, str] = {}
        owners: dict[str, str] = {}
        for item in items:
            entries = self.mapping(item, "a robot", _ROBOT_KEYS, ("name", "start"))
            name_node = entries["name"][1]
            name = self.name(name_node, "robot")
            if any(r.name == name for r in robots):
                raise self.error(SpecError, f"robot {name!r} is defined twice", name_node,
                                 "distinct robot names")
            start_node = entries["start"][1]
            start = self.string(start_node, "the start region")
            if start not in workspace.names:
                raise self.error(UnknownNameError, f"unknown start region {start!r} of {name}",
                                 start_node, "one of " + ", ".join(workspace.names))
            if proximity and start in starts:
                raise self.error(
                    SpecError, f"{starts[start]} and {name} both start in {start}, but the "
                    "proximity rule keeps robots in different regions", start_node,
                    "different start regions, or proximity: false")
            starts[start] = name
            props: dict[str, list[str]] = {"sensors": [], "actions": []}
            seen: dict[str, str] = {}
            for kind in ("sensors", "actions"):
                if kind not in entries:
                    continue
                for n in self.sequence(entries[kind][1], f"the {kind} of {name}"):
                    prop = self.name(n, kind[:-1])
                    if prop in seen:
                        raise self.error(SpecError, f"robot {name} has two sensors or actions "
                                         f"named {prop!r}", n, "distinct sensor and action names")
                    seen[prop] = kind
                    props[kind].append(prop)
            for var in variable_names.robot_variables(name, props["sensors"], props["actions"]):
                if var in owners:
                    raise self.error(SpecError, f"robot {name} needs the game variable {var!r}, "
                                     f"which {owners[var]} already uses", name_node,
                                     "robot, sensor and action names whose variables differ")
                owners[var] = f"robot {name}"
            speed = None
            if "speed" in entries:
                speed_node = entries["speed"][1]
                speed = self.scalar(speed_node, (_INT, _FLOAT), f"the speed of {name}",
                                    "a positive number")
                try:
                    speed = check_speed(speed)
                except ValueError as err:
                    raise self.error(SpecError, f"robot {name}: {err}", speed_node,
                                     "a positive number of length units per second") from None
            robots.append(Robot(name, start, tuple(props["sensors"]), tuple(props["actions"]),
                                speed))
        return tuple(robots)

    # ------------------------------------------------------------------ formulas
    def section(self, node: yaml.Node, section: str) -> tuple[ast.Formula, ...]:
        return tuple(self.formula(item, section)
                     for item in self.sequence(node, section))

    def formula(self, node: yaml.Node, section: str) -> ast.Formula:
        if not isinstance(node, yaml.ScalarNode):
            raise self.error(SpecError, f"a line of {section} must be a formula, not "
                             f"{self.kind(node)}", node,
                             "a formula such as robot1.in(r1); quote formulas with ': '")
        self.check_tag(node)
        if node.tag == _NULL:
            raise self.error(SpecError, f"empty formula in {section}", node,
                             "a formula such as robot1.in(r1)")
        return parse_formula(node.value, file=self.filename, locate=self.locator(node),
                             section=section)

    def locator(self, node: yaml.ScalarNode) -> Locator:
        """Map indices into a scalar's value to the file's line and column.

        Every non-blank character of the value is matched, in order, to the next equal
        character of the scalar's source text (after the opening quote or the block header);
        this undoes quoting, escapes and line folding well enough to point at the right token.
        Blank characters are placed after the last matched character before them.
        """
        value = node.value
        start = node.start_mark.index
        source = self.text[start:node.end_mark.index]
        k = 0
        if node.style in ("'", '"'):
            k = 1
        elif node.style in ("|", ">"):
            newline = source.find("\n")
            k = newline + 1 if newline >= 0 else len(source)
        first = k
        positions: list[int | None] = []
        for ch in value:
            j = -1 if ch.isspace() else source.find(ch, k)
            if j < 0:
                positions.append(None)
            else:
                positions.append(j)
                k = j + 1

        def locate(index: int) -> tuple[int, int]:
            back = min(index, len(positions) - 1)
            while back >= 0 and positions[back] is None:
                back -= 1
            if back < 0:
                offset = first + index
            else:
                offset = positions[back] + (index - back)
            return self.where(start + offset)

        return locate
