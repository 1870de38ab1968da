"""LTLMoP's ``.regions`` maps read as workspaces, named by task files and drawn by ``show``.

The maps under ``tests/data/ltlmop`` are LTLMoP's own examples (README there).  LTLMoP's map
editor writes the adjacency it computed into each file's ``Transitions`` section; mrsynth computes
adjacency from the polygons alone, and the two must agree.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from mrsynth.api import synthesize
from mrsynth.cli import main
from mrsynth.errors import SpecError, WorkspaceError
from mrsynth.task.taskfile import load_task, parse_task
from mrsynth.workspace.ltlmop_regions import read_ltlmop_regions

DATA = Path(__file__).parent / "data" / "ltlmop"
EXAMPLE = Path(__file__).parent.parent / "examples" / "ltlmop" / "firefighting.yaml"


def edges(workspace):
    return sorted(tuple(sorted(e)) for e in workspace.adjacency().edges())


def test_floorplan_json_map():
    m = read_ltlmop_regions(DATA / "floorplan.regions")
    assert m.workspace.names == ("kitchen", "porch", "deck", "bedroom", "dining", "living")
    assert sorted(m.obstacles) == ["wall1", "wall2"] and m.boundary is not None
    # mrsynth's adjacency is LTLMoP's, between the rooms
    assert edges(m.workspace) == list(m.transitions)
    assert edges(m.workspace) == [
        ("bedroom", "deck"), ("bedroom", "living"), ("deck", "kitchen"), ("dining", "kitchen"),
        ("dining", "living"), ("kitchen", "porch"), ("living", "porch")]
    # y points up: LTLMoP's top-left corner of the porch, (58, 80), is (58, -80)
    assert (58.0, -80.0) in m.workspace.region("porch").polygon
    # the kitchen's polygon: position (295, 328) plus its first relative point (4, 0)
    assert m.workspace.region("kitchen").polygon[0] == (299.0, -328.0)


def test_first_editor_tab_separated_map():
    m = read_ltlmop_regions(DATA / "unsynth.regions")
    assert m.workspace.names == ("porch", "deck", "bedroom", "dining", "living", "kitchen")
    assert m.obstacles == {} and m.boundary is not None
    assert edges(m.workspace) == list(m.transitions)
    assert len(m.transitions) == 7


def test_rect_regions_and_the_others_region_lltmop_adds():
    """meals.regions's rooms do not touch: LTLMoP's robot moves through 'others'."""
    with pytest.raises(WorkspaceError, match="not connected.*'others' region") as err:
        read_ltlmop_regions(DATA / "meals.regions")
    assert err.value.file == str(DATA / "meals.regions") and err.value.line == 12


HEAD = "Regions: # Stored as JSON string\n"


def rect(name, x, y, w=10, h=10, **extra):
    import json

    return json.dumps({"name": name, "type": "rect", "position": [x, y], "size": [w, h],
                       "color": [0, 0, 0], **extra})


def test_boundary_and_obstacles_are_no_regions():
    text = (HEAD + "[" + ", ".join([rect("boundary", 0, 0, 30, 10), rect("a", 0, 0),
                                    rect("b", 10, 0), rect("pillar", 20, 0, isObstacle=True),
                                    rect("c", 10, 10)]) + "]\n"
            + "Obstacles: # names\nc\n")
    m = read_ltlmop_regions(text)
    assert m.workspace.names == ("a", "b")
    assert sorted(m.obstacles) == ["c", "pillar"]
    assert m.boundary == ((0.0, 0.0), (30.0, 0.0), (30.0, -10.0), (0.0, -10.0))


def test_repeated_vertices_are_dropped_as_ltlmop_does():
    text = HEAD + '[{"name": "a", "type": "poly", "position": [0, 0], "points": ' \
        '[[0, 0], [10, 0], [10, 0], [10, 10], [0, 10], [0, 0]], "holeList": [], ' \
        '"color": [0, 0, 0]}]\n'
    assert read_ltlmop_regions(text).workspace.region("a").polygon == (
        (0.0, 0.0), (10.0, 0.0), (10.0, -10.0), (0.0, -10.0))


@pytest.mark.parametrize("text, error, line, words", [
    ("Background: # x\nNone\n", SpecError, 1, "no Regions section"),
    ("None\nRegions:\n[]\n", SpecError, 1, "data before the first section header"),
    (HEAD + "[{\"name\": \"a\",\n \"type\": rect}]\n", SpecError, 3, "not valid JSON"),
    (HEAD + '[{"name": "a", "type": "poly", "color": [0, 0, 0],\n "position": [0, 0]}]\n',
     SpecError, 2, "has no 'points'"),
    (HEAD + '[{"name": "a", "type": "poly", "position": [0, 0], "color": [0, 0, 0], "points": '
     '[[0, 0], [9, 0], [9, 9]], "holeList": [[[1, 1], [2, 1], [2, 2]]]}]\n', WorkspaceError, 2,
     "hole"),
    (HEAD + "[" + rect("boundary", 0, 0) + "]\n", WorkspaceError, 1,
     "no region a robot may be in"),
    (HEAD + "[" + rect("a", 0, 0) + "]\nObstacles:\nwall\n", SpecError, 3,
     "obstacle 'wall' is not a region"),
    (HEAD + "[" + rect("a b", 0, 0) + "]\n", WorkspaceError, 2, "invalid region name"),
    ("Regions: # old format\nporch\tpoly\t58\t80\t241\t503\t255\t255\t0\t0\t0\t241\n",
     SpecError, 2, "odd number"),
])
def test_bad_maps_are_located(text, error, line, words):
    with pytest.raises(error) as err:
        read_ltlmop_regions(text, filename="map.regions")
    assert words in err.value.message
    assert (err.value.file, err.value.line) == ("map.regions", line)


# ----------------------------------------------------------------------------- task files


def test_a_task_names_a_map_relative_to_itself():
    task = load_task(EXAMPLE)
    assert task.workspace.names == ("kitchen", "porch", "deck", "bedroom", "dining", "living")
    result = synthesize(EXAMPLE)
    assert result.realizable is True and result.verified is True


def test_a_missing_map_is_located_in_the_task(tmp_path):
    task = tmp_path / "t.yaml"
    task.write_text("workspace:\n  regions_file: nowhere.regions\n"
                    "robots:\n  - {name: r, start: a}\n")
    with pytest.raises(SpecError, match="no regions file") as err:
        load_task(task)
    assert (err.value.file, err.value.line, err.value.column) == (str(task), 2, 17)


def test_a_map_apart_without_a_boundary_is_read_in_parts(tmp_path):
    """Without a boundary there is no 'others' space to cross: the map is read as it is drawn,
    in two parts, as a task file's disconnected workspace is."""
    (tmp_path / "m.regions").write_text(HEAD + "[" + rect("a", 0, 0) + ",\n"
                                        + rect("b", 50, 50) + "]\n")
    task = tmp_path / "t.yaml"
    task.write_text("workspace: {regions_file: m.regions}\nrobots:\n  - {name: r, start: a}\n")
    assert load_task(task).workspace.components() == (("a",), ("b",))


def test_a_bad_map_is_located_in_the_map(tmp_path):
    """Rooms that only the uncovered rest of the boundary joins ('others') are refused, located."""
    (tmp_path / "m.regions").write_text(HEAD + "[" + rect("boundary", 0, 0, 100, 100) + ",\n"
                                        + rect("a", 0, 0) + ",\n" + rect("b", 50, 50) + "]\n")
    task = tmp_path / "t.yaml"
    task.write_text("workspace: {regions_file: m.regions}\nrobots:\n  - {name: r, start: a}\n")
    with pytest.raises(WorkspaceError, match="not connected.*'others' region") as err:
        load_task(task)
    assert err.value.file == str(tmp_path / "m.regions")


def test_regions_file_is_one_of_the_workspace_forms():
    with pytest.raises(SpecError, match="give one of regions, grid and regions_file"):
        parse_task("workspace: {grid: {rows: 1, cols: 2}, regions_file: m.regions}\n"
                   "robots:\n  - {name: r, start: r1}\n")


# ----------------------------------------------------------------------------- show


def test_show_draws_a_map(tmp_path, capsys):
    out = tmp_path / "map.png"
    assert main(["show", str(DATA / "floorplan.regions"), "--png", str(out)]) == 0
    assert out.read_bytes().startswith(b"\x89PNG")
    assert main(["show", str(DATA / "meals.regions"), "--png", str(tmp_path / "x.png")]) == 2
    assert f"{DATA / 'meals.regions'}:12:1: the workspace is not connected" in \
        capsys.readouterr().err
