"""Workspaces: adjacency by shared boundary segments, validation, and the geometric helpers."""

from __future__ import annotations

import dataclasses
import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mrsynth.errors import SpecError, WorkspaceError
from mrsynth.workspace import Region, Workspace, grid_workspace


def square(name, x, y, size=1.0):
    return Region(name, ((x, y), (x + size, y), (x + size, y + size), (x, y + size)))


def edges(ws):
    return sorted(tuple(sorted(e)) for e in ws.adjacency().edges())


# A hand-made set around an L-shaped region:
#
#   y=2  +---+---+
#        | L | B |        B sits in the notch of L and shares two segments with it.
#   y=1  +   +---+---+    D shares L's right wall below B.  B and D meet only at the
#        | L     | D |    corner (2, 1); C and L only at the corner (2, 0): neither pair
#   y=0  +-------+---+    is adjacent.
#                | C |
#   y=-1         +---+
#      x=0   1   2   3
L_SHAPE = Region("L", ((0, 0), (2, 0), (2, 1), (1, 1), (1, 2), (0, 2)))
B = square("B", 1, 1)
D = square("D", 2, 0)
C = square("C", 2, -1)


def test_grid_2x2_adjacency_is_the_papers_example_1():
    ws = grid_workspace(2, 2)
    assert ws.names == ("r1", "r2", "r3", "r4")
    assert edges(ws) == [("r1", "r2"), ("r1", "r3"), ("r2", "r4"), ("r3", "r4")]
    assert not ws.adjacent("r1", "r4") and not ws.adjacent("r2", "r3")


def test_grid_2x3_adjacency_and_layout():
    ws = grid_workspace(2, 3)
    assert edges(ws) == [("r1", "r2"), ("r1", "r4"), ("r2", "r3"), ("r2", "r5"), ("r3", "r6"),
                         ("r4", "r5"), ("r5", "r6")]
    assert ws.neighbours("r5") == ("r2", "r4", "r6")
    # r1 is the top-left cell, the y axis points up
    assert ws.region_at((0.5, 1.5)) == "r1"
    assert ws.region_at((2.5, 0.5)) == "r6"
    assert ws.bounds() == (0.0, 0.0, 3.0, 2.0)
    assert list(ws.adjacency().nodes) == list(ws.names)


def test_l_shape_corner_contact_is_not_adjacency():
    ws = Workspace((L_SHAPE, B, D, C))
    assert edges(ws) == [("B", "L"), ("C", "D"), ("D", "L")]
    assert not ws.adjacent("C", "L")
    assert not ws.adjacent("B", "D")
    graph = ws.adjacency()
    assert graph.edges["L", "B"]["length"] == pytest.approx(2.0)
    assert graph.edges["L", "D"]["length"] == pytest.approx(1.0)


def test_shared_edge():
    ws = Workspace((L_SHAPE, B, D, C))
    p, q = ws.shared_edge("D", "L")
    assert sorted([p, q]) == [(2.0, 0.0), (2.0, 1.0)]
    p, q = ws.shared_edge("L", "B")  # two unit segments; one of them
    assert math.dist(p, q) == pytest.approx(1.0)
    with pytest.raises(WorkspaceError, match="not adjacent"):
        ws.shared_edge("C", "L")


def test_t_junction_shares_part_of_an_edge():
    big = Region("big", ((0, 0), (2, 0), (2, 1), (0, 1)))
    ws = Workspace((big, square("left", 0, 1), square("right", 1, 1)))
    assert edges(ws) == [("big", "left"), ("big", "right"), ("left", "right")]
    assert sorted(ws.shared_edge("big", "right")) == [(1.0, 1.0), (2.0, 1.0)]


def test_vertex_in_the_middle_of_an_edge_is_merged_into_one_shared_edge():
    # the bottom region's top edge has a vertex at (1, 1); it still shares one segment of
    # length 2 with the top region
    bottom = Region("bottom", ((0, 0), (2, 0), (2, 1), (1, 1), (0, 1)))
    top = Region("top", ((0, 1), (2, 1), (2, 2), (0, 2)))
    ws = Workspace((bottom, top))
    assert sorted(ws.shared_edge("bottom", "top")) == [(0.0, 1.0), (2.0, 1.0)]


def test_non_axis_aligned_triangles():
    ws = Workspace((Region("a", ((0, 0), (1, 0), (1, 1))), Region("b", ((0, 0), (1, 1), (0, 1)))))
    assert edges(ws) == [("a", "b")]
    assert math.dist(*ws.shared_edge("a", "b")) == pytest.approx(math.sqrt(2))


def test_rounding_noise_does_not_break_adjacency():
    left = Region("left", ((0, 0), (0.3, 0), (0.3, 1), (0, 1)))
    right = Region("right", ((0.1 + 0.2, 0), (0.6, 0), (0.6, 1), (0.1 + 0.2, 1)))
    assert edges(Workspace((left, right))) == [("left", "right")]


@pytest.mark.parametrize("other", [
    square("b", 0.5, 0.5),                                   # partial overlap
    square("b", 0.25, 0.25, 0.5),                            # inside
    square("b", 0, 0),                                       # identical
    Region("b", ((0.5, -1), (0.6, -1), (0.6, 2), (0.5, 2))),  # a strip through it
])
def test_overlapping_regions_are_rejected(other):
    with pytest.raises(WorkspaceError, match="regions 'a' and 'b' overlap"):
        Workspace((square("a", 0, 0), other))


def test_a_square_in_the_arm_of_the_l_overlaps_but_in_the_notch_does_not():
    with pytest.raises(WorkspaceError, match="overlap"):
        Workspace((L_SHAPE, square("X", 0.2, 1.2, 0.5)))
    Workspace((L_SHAPE, B))  # touching along two edges only


def test_disconnected_workspace_is_a_workspace_of_parts():
    apart = Workspace((square("a", 0, 0), square("b", 5, 5)))
    assert apart.components() == (("a",), ("b",))
    corner = Workspace((square("a", 0, 0), square("b", 1, 1), square("c", 1, 0)))
    assert corner.components() == (("a", "b", "c"),)
    assert Workspace((square("a", 0, 0), square("b", 1, 1))).components() == (("a",), ("b",))
    assert apart.reachable("b") == ("b",) and corner.reachable("a") == ("a", "b", "c")


@pytest.mark.parametrize("polygon, message", [
    (((0, 0), (1, 0)), "at least 3 vertices, got 2"),
    (((0, 0), (1, 0), (2, 0)), "folds back|zero area"),
    (((0, 0), (1, 1), (1, 0), (0, 1)), "edges 1 and 3 of the boundary intersect"),
    (((0, 0), (1, 0), (1, 0), (1, 1)), "vertex 2 repeats vertex 3"),
    (((0, 0), (2, 0), (2, 2), (1, 0), (0, 2)), "intersect"),
])
def test_invalid_polygons_are_rejected(polygon, message):
    with pytest.raises(WorkspaceError, match=message):
        Workspace((Region("bad", polygon),))


def test_region_values_are_checked():
    with pytest.raises(WorkspaceError, match="vertex 2 of region 'a' is not a point"):
        Region("a", ((0, 0), "x", (1, 1)))
    with pytest.raises(WorkspaceError, match="invalid region name"):
        Region("1st", ((0, 0), (1, 0), (1, 1)))
    with pytest.raises(WorkspaceError, match="defined twice"):
        Workspace((square("a", 0, 0), square("a", 1, 0)))
    with pytest.raises(WorkspaceError, match="no regions"):
        Workspace(())
    # WorkspaceError is a SpecError, so the command line reports it like any input error
    assert issubclass(WorkspaceError, SpecError)


def test_closing_vertex_is_dropped():
    r = Region("a", [[0, 0], [1, 0], [1, 1], [0, 0]])
    assert r.polygon == ((0.0, 0.0), (1.0, 0.0), (1.0, 1.0))
    assert r.area == pytest.approx(0.5)


@pytest.mark.parametrize("rows, cols, size", [(0, 2, 1.0), (2, -1, 1.0), (2, 2, 0.0),
                                              (2.5, 2, 1.0), (True, 2, 1.0)])
def test_grid_arguments_are_checked(rows, cols, size):
    with pytest.raises(WorkspaceError):
        grid_workspace(rows, cols, size=size)


def test_region_at_centroid_and_interior_point():
    ws = Workspace((L_SHAPE, B, D, C))
    assert ws.region_at((0.5, 1.5)) == "L"
    assert ws.region_at((1.5, 1.5)) == "B"
    assert ws.region_at((10, 10)) is None
    assert ws.region_at((1.0, 1.5)) == "L"  # on the L-B boundary: the first in order
    assert ws.centroid("B") == pytest.approx((1.5, 1.5))
    cx, cy = ws.centroid("L")
    assert (cx, cy) == pytest.approx((5 / 6, 5 / 6))
    assert ws.region_at(ws.interior_point("L")) == "L"
    # a U shape whose centroid lies in its gap: interior_point still lands inside
    u = Region("U", ((0, 0), (3, 0), (3, 3), (2, 3), (2, 1), (1, 1), (1, 3), (0, 3)))
    ws_u = Workspace((u,))
    assert not _strictly_inside(ws_u, ws_u.centroid("U"))
    assert _strictly_inside(ws_u, ws_u.interior_point("U"))


def _strictly_inside(ws, point):
    from mrsynth.workspace import geometry

    poly = ws.region("U").polygon
    return geometry.contains_point(poly, point, 1e-9) and all(
        geometry.point_segment_distance(point, s) > 1e-6 for s in geometry.edges(poly))


def test_workspace_is_frozen_and_adjacency_is_a_fresh_graph():
    ws = grid_workspace(1, 2)
    with pytest.raises(dataclasses.FrozenInstanceError):
        ws.regions = ()
    g = ws.adjacency()
    g.remove_edge("r1", "r2")
    assert ws.adjacent("r1", "r2") and ws.adjacency().has_edge("r1", "r2")
    assert grid_workspace(1, 2) == ws


@settings(max_examples=40, deadline=None)
@given(rows=st.integers(1, 3), cols=st.integers(1, 3),
       angle=st.floats(0, 2 * math.pi), scale=st.floats(0.01, 100.0),
       dx=st.floats(-1e3, 1e3), dy=st.floats(-1e3, 1e3))
def test_adjacency_is_invariant_under_rotation_scaling_and_translation(rows, cols, angle, scale,
                                                                       dx, dy):
    grid = grid_workspace(rows, cols)
    c, s = math.cos(angle), math.sin(angle)

    def move(p):
        x, y = p
        return (scale * (c * x - s * y) + dx, scale * (s * x + c * y) + dy)

    moved = Workspace(tuple(Region(r.name, tuple(move(p) for p in r.polygon))
                            for r in grid.regions))
    assert edges(moved) == edges(grid)
    for r in grid.regions:
        assert moved.region_at(move(grid.centroid(r.name))) == r.name
