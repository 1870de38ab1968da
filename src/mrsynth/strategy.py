"""Explicit strategies (Mealy machines) and counterstrategies.

A :class:`Strategy` is a graph of nodes, each a full state of the bit-level game (inputs and
outputs, in :attr:`Strategy.variables` order) with a memory value (``goal``: for a strategy the
system goal pursued next, as slugs' ``rank``; for a counterstrategy a memory label of the
environment's strategy).  The successors of a node are the nodes the play can move to in one step.

A strategy for the system: from a node, every environment move allowed by rho_e leads to exactly
one successor whose inputs are that move.  A counterstrategy for the environment: from a node the
environment picks one move, and every system reply allowed by rho_s is a successor.

The on-disk form is slugs' explicit JSON strategy
``{"version": 0, "slugs": ..., "variables": [...], "nodes": {"<id>": {"rank": r, "state": [...],
"trans": [...]}}}``, with mrsynth's additions (kind, initial nodes, number of input bits) under
the key ``"mrsynth"``; readers of slugs' format ignore it, and slugs' own files, which lack it,
are read too (see :mod:`mrsynth.interop.strategy_json`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Literal

if TYPE_CHECKING:
    import networkx as nx

    from .spec.bits import BitGame

Kind = Literal["strategy", "counterstrategy"]


@dataclass(frozen=True)
class StrategyNode:
    id: int
    state: tuple[int, ...]
    goal: int
    successors: tuple[int, ...]


@dataclass
class Strategy:
    """An explicit strategy or counterstrategy over a bit-level game's state bits.

    Attributes
    ----------
    kind
        ``"strategy"`` (the system's) or ``"counterstrategy"`` (the environment's).
    variables
        The state bit names, inputs first.
    n_inputs
        How many of ``variables`` are inputs (environment bits).
    nodes
        Node id -> node.
    initial
        Ids of the initial nodes.
    meta
        Free-form facts (encoding, solver, ...), written to JSON as they are.
    bitgame
        The game the strategy is for, when known (not written to JSON, not compared): lets
        :meth:`to_networkx` and the pictures speak of regions instead of bits.
    """

    kind: Kind
    variables: tuple[str, ...]
    n_inputs: int
    nodes: dict[int, StrategyNode]
    initial: tuple[int, ...]
    meta: dict = field(default_factory=dict)
    bitgame: "BitGame | None" = field(default=None, repr=False, compare=False)

    @property
    def inputs(self) -> tuple[str, ...]:
        return self.variables[: self.n_inputs]

    @property
    def outputs(self) -> tuple[str, ...]:
        return self.variables[self.n_inputs:]

    def __len__(self) -> int:
        return len(self.nodes)

    def input_part(self, node: StrategyNode) -> tuple[int, ...]:
        return node.state[: self.n_inputs]

    def output_part(self, node: StrategyNode) -> tuple[int, ...]:
        return node.state[self.n_inputs:]

    def to_networkx(self, bitgame: "BitGame | None" = None) -> "nx.DiGraph":
        """This controller as a :class:`networkx.DiGraph`
        (:func:`mrsynth.controller_graph.to_networkx`)."""
        from .controller_graph import to_networkx

        return to_networkx(self, bitgame)

    @classmethod
    def from_networkx(cls, graph: "nx.DiGraph", bitgame: "BitGame | None" = None) -> "Strategy":
        """The controller of a graph (:func:`mrsynth.controller_graph.from_networkx`)."""
        from .controller_graph import from_networkx

        return from_networkx(graph, bitgame)

    def _repr_png_(self) -> bytes:
        """The controller graph as PNG bytes, for Jupyter."""
        from .pictures.controller import controller_png

        return controller_png(self)
