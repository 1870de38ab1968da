"""Polygonal workspaces and their region adjacency graphs."""

from .regions import Region, Workspace, check_polygon, find_overlap, grid_workspace

__all__ = ["Region", "Workspace", "check_polygon", "find_overlap", "grid_workspace"]
