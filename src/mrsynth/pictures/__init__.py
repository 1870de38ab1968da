"""Pictures of what a person wants to see before and after synthesis.

* :mod:`~mrsynth.pictures.workspace`: a task's workspace (regions with names, adjacency, the
  robots' starts, the goals marked), to check a task file by eye;
* :mod:`~mrsynth.pictures.controller`: a strategy or counterstrategy as a graph (nodes labelled
  with the robots' regions and activations, edges with the sensed inputs, the goal counter as
  colour), drawn with networkx and matplotlib, or written as Graphviz DOT;
* :mod:`~mrsynth.cli.show`: ``mrsynth show``.

Figures use matplotlib's object interface on the Agg canvas (no pyplot, no display, no system
binary).
"""
