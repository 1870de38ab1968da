"""Polygonal workspaces and their region adjacency graphs."""

from .regions import Region, Workspace, grid_workspace

__all__ = ["Region", "Workspace", "grid_workspace"]
