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
are read too (see :mod:`mrsynth.controller.strategy_json`).

The views import this type, never the other way: the networkx form
(:mod:`mrsynth.controller.graph`), the pictures (:mod:`mrsynth.pictures.controller`).
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Hashable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Generic, Literal, TypeVar

from ..errors import SolverError

if TYPE_CHECKING:
    from ..game.bits import BitGame

Kind = Literal["strategy", "counterstrategy"]
K = TypeVar("K", bound=Hashable)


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


class NodeNumbering(Generic[K]):
    """Node ids for building an explicit strategy breadth first from its initial nodes.

    A key is a node's state followed by its memory, for instance ``(state, goal)``.
    :meth:`id` numbers a key the first time it is seen (0, 1, 2, ...) and queues it;
    :meth:`unexpanded` yields each queued key once, in that order, while the walk adds more;
    :meth:`nodes` builds the :class:`StrategyNode` s once every key is expanded.

    Parameters
    ----------
    kind
        What is built, for the error message.
    max_nodes
        The most nodes allowed.

    Examples
    --------
    >>> numbering = NodeNumbering("strategy", max_nodes=10)
    >>> numbering.id(((0, 1), 0)), numbering.id(((1, 1), 0)), numbering.id(((0, 1), 0))
    (0, 1, 0)
    >>> [nid for _, nid in numbering.unexpanded()]
    [0, 1]
    >>> numbering.nodes({0: [1, 1], 1: [0]}, memory=lambda key: key[1])[0]
    StrategyNode(id=0, state=(0, 1), goal=0, successors=(1,))
    """

    def __init__(self, kind: Kind, max_nodes: int) -> None:
        self.kind = kind
        self.max_nodes = max_nodes
        self.ids: dict[K, int] = {}
        self._queue: deque[K] = deque()

    def id(self, key: K) -> int:
        """The id of the node ``key``, numbered and queued if it is new.

        Raises
        ------
        SolverError
            When a new node would make more than ``max_nodes``.
        """
        nid = self.ids.get(key)
        if nid is None:
            if len(self.ids) >= self.max_nodes:
                raise SolverError(f"{self.kind} exceeds {self.max_nodes} nodes")
            nid = self.ids[key] = len(self.ids)
            self._queue.append(key)
        return nid

    def unexpanded(self) -> Iterator[tuple[K, int]]:
        """Every key with its id, in the order they were numbered, including those added while
        iterating."""
        while self._queue:
            key = self._queue.popleft()
            yield key, self.ids[key]

    def nodes(self, successors: Mapping[int, Sequence[int]], memory: Callable[[K], int]
              ) -> dict[int, StrategyNode]:
        """The nodes by id: the state ``key[0]``, the goal ``memory(key)`` and the successors
        without repeats (first occurrence kept)."""
        return {nid: StrategyNode(nid, key[0], memory(key), tuple(dict.fromkeys(successors[nid])))
                for key, nid in self.ids.items()}
