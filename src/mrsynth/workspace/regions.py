"""Regions as polygons, the workspace, and the grid shorthand.

Two regions are adjacent when they share a boundary segment of positive length
(SEMANTICS.md section 2).  (Skeleton: the adjacency computation and validation are filled in
by the workspace module's implementation.)
"""

from __future__ import annotations

from dataclasses import dataclass

import networkx as nx

Point = tuple[float, float]


@dataclass(frozen=True)
class Region:
    name: str
    polygon: tuple[Point, ...]


@dataclass(frozen=True)
class Workspace:
    """Named polygonal regions, in a fixed order (the order of the region enumeration)."""

    regions: tuple[Region, ...]

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(r.name for r in self.regions)

    def region(self, name: str) -> Region:
        for r in self.regions:
            if r.name == name:
                return r
        raise KeyError(name)

    def adjacency(self) -> nx.Graph:
        """The region adjacency graph (nodes in region order)."""
        raise NotImplementedError


def grid_workspace(rows: int, cols: int, *, size: float = 1.0) -> Workspace:
    """Unit cells ``r1..rN`` named row by row from the top-left corner."""
    raise NotImplementedError
