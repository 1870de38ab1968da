"""A strategy or counterstrategy as a :class:`networkx.DiGraph`, and back.

:func:`to_networkx` makes one graph node per strategy node, with attributes

``state``
    the state bits (in the graph's ``variables`` order, inputs first);
``bits``
    the same bits by bit name (``c_robot1@0.0.5``: the names of the slugs exports);
``goal``
    the memory value (the system goal pursued next, slugs' ``rank``);
``initial``
    whether it is an initial node;
``inputs``, ``outputs``
    the values by the task's names (``robot1.in``, ``robot1.heading``, ``robot1.glass``; see
    :mod:`mrsynth.game.words`) with region names as values, when the bit-level game is known
    (a game from a slugs file keeps its variable names), else the bits by bit name;

and one edge per successor, with ``move`` (the environment's inputs of the step, by name, as
``inputs``) and ``order`` (the successor's position, so the round trip is exact).  The graph's
own attributes are ``kind``, ``variables``, ``n_inputs``, ``initial`` and ``meta``.

:func:`from_networkx` reads such a graph back; a graph built by hand may leave out ``state`` when
the game is given and every node has ``inputs`` and ``outputs`` by variable name.

Examples
--------
>>> from mrsynth.controller.strategy import Strategy, StrategyNode
>>> s = Strategy("strategy", ("x", "y"), 1, {0: StrategyNode(0, (0, 1), 0, (0,))}, (0,))
>>> g = to_networkx(s)
>>> g.nodes[0]["inputs"], g.nodes[0]["outputs"], g.edges[0, 0]["move"], g.nodes[0]["bits"]
({'x': 0}, {'y': 1}, {'x': 0}, {'x': 0, 'y': 1})
>>> from_networkx(g) == s
True
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from ..errors import StrategyError, UnknownNameError
from ..game.bits import BitGame
from ..game.words import Words
from .strategy import Strategy, StrategyNode

if TYPE_CHECKING:
    import networkx as nx


def _values(strategy: Strategy, state: tuple[int, ...], bitgame: BitGame | None
            ) -> tuple[dict[str, Any], dict[str, Any]]:
    if bitgame is None:
        bits = dict(zip(strategy.variables, state))
        return ({v: bits[v] for v in strategy.inputs}, {v: bits[v] for v in strategy.outputs})
    order = {b: k for k, b in enumerate(strategy.variables)}
    ordered = tuple(state[order[b]] for b in bitgame.state_bits)
    values = bitgame.decode_state(ordered)
    words = Words(bitgame)
    inputs = words.values({v.name: values[v.name] for v in bitgame.source.inputs})
    outputs = words.values({v.name: values[v.name] for v in bitgame.source.outputs})
    return inputs, outputs


def to_networkx(strategy: Strategy, bitgame: BitGame | None = None) -> nx.DiGraph:
    """The graph of ``strategy`` (see the module's docstring for its attributes).

    Parameters
    ----------
    strategy
        A strategy or counterstrategy.
    bitgame
        The game it is for; gives ``inputs`` and ``outputs`` as finite-domain values.  Default:
        ``strategy.bitgame`` when set, else the bits.

    Raises
    ------
    StrategyError
        The strategy's variables are not the game's bits.
    """
    import networkx as nx

    bitgame = bitgame if bitgame is not None else strategy.bitgame
    if bitgame is not None and set(bitgame.state_bits) != set(strategy.variables):
        raise StrategyError("the strategy's variables are not the game's bits")
    graph = nx.DiGraph(kind=strategy.kind, variables=tuple(strategy.variables),
                       n_inputs=strategy.n_inputs, initial=tuple(strategy.initial),
                       meta=dict(strategy.meta))
    initial = set(strategy.initial)
    for nid in sorted(strategy.nodes):
        node = strategy.nodes[nid]
        inputs, outputs = _values(strategy, node.state, bitgame)
        graph.add_node(nid, state=tuple(node.state), bits=dict(zip(strategy.variables, node.state)),
                       goal=node.goal, initial=nid in initial, inputs=inputs, outputs=outputs)
    for nid in sorted(strategy.nodes):
        for k, t in enumerate(strategy.nodes[nid].successors):
            graph.add_edge(nid, t, move=dict(graph.nodes[t]["inputs"]), order=k)
    return graph


def _state_of(attrs: dict, variables: tuple[str, ...], bitgame: BitGame | None, key) -> tuple:
    if "state" not in attrs and isinstance(attrs.get("bits"), dict):
        if set(attrs["bits"]) != set(variables):
            raise StrategyError(f"node {key!r}: bits must name the {len(variables)} state bits")
        attrs = {**attrs, "state": tuple(attrs["bits"][b] for b in variables)}
    if "state" in attrs:
        state = tuple(int(b) for b in attrs["state"])
        if len(state) != len(variables) or any(b not in (0, 1) for b in state):
            raise StrategyError(f"node {key!r}: state must be {len(variables)} values 0/1")
        return state
    if bitgame is None or "inputs" not in attrs or "outputs" not in attrs:
        raise StrategyError(f"node {key!r} has no state: give the game and the node's inputs "
                            "and outputs by variable name")
    values: dict[str, Any] = {}
    words = Words(bitgame)
    for word, value in {**attrs["inputs"], **attrs["outputs"]}.items():
        name = words.variable(word)
        try:
            dom = bitgame.source.variable(name).domain
        except (KeyError, UnknownNameError):
            raise StrategyError(f"node {key!r}: unknown variable {word!r}") from None
        values[name] = dom.index_of(value) if (dom is not None and isinstance(value, str)) \
            else value
    missing = {v.name for v in bitgame.source.variables} - set(values)
    if missing:
        raise StrategyError(f"node {key!r}: no value for "
                            f"{sorted(words.name(m) for m in missing)}")
    bits = bitgame.encode_values(values)
    return tuple(int(bits[b]) for b in variables)


def from_networkx(graph: nx.DiGraph, bitgame: BitGame | None = None) -> Strategy:
    """The strategy of a graph made by :func:`to_networkx` (or built alike by hand).

    Parameters
    ----------
    graph
        Nodes with ``state`` or ``bits`` (or ``inputs`` and ``outputs`` by the task's names or
        the game's variable names, with ``bitgame``) and
        ``goal``; edges to the successors, ordered by their ``order`` attribute where present.
    bitgame
        The game; supplies ``variables`` and ``n_inputs`` when the graph lacks them.

    Raises
    ------
    StrategyError
        Node ids that are not integers, or nodes without a state.
    """
    import networkx as nx

    if not isinstance(graph, nx.DiGraph):
        raise StrategyError(f"expected a networkx.DiGraph, not {type(graph).__name__}")
    attrs = graph.graph
    if "variables" in attrs:
        variables = tuple(attrs["variables"])
        n_inputs = int(attrs.get("n_inputs", len(bitgame.input_bits) if bitgame else 0))
    elif bitgame is not None:
        variables, n_inputs = bitgame.state_bits, len(bitgame.input_bits)
    else:
        raise StrategyError("the graph names no variables: give the game (bitgame=...)")
    if not all(isinstance(n, int) and not isinstance(n, bool) for n in graph.nodes):
        raise StrategyError("strategy graph nodes must be integer ids")
    nodes: dict[int, StrategyNode] = {}
    for nid, data in graph.nodes(data=True):
        out = sorted(graph.out_edges(nid, data=True),
                     key=lambda e: (e[2].get("order", len(graph)), e[1]))
        nodes[nid] = StrategyNode(nid, _state_of(data, variables, bitgame, nid),
                                  int(data.get("goal", 0)), tuple(t for _, t, _ in out))
    if "initial" in attrs:
        initial = tuple(attrs["initial"])
    else:
        initial = tuple(n for n, d in sorted(graph.nodes(data=True)) if d.get("initial"))
    kind = attrs.get("kind", "strategy")
    if kind not in ("strategy", "counterstrategy"):
        raise StrategyError(f"kind must be strategy or counterstrategy, not {kind!r}")
    return Strategy(kind, variables, n_inputs, nodes, initial, dict(attrs.get("meta", {})),
                    bitgame=bitgame)
