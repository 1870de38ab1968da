"""A strategy as a Mealy machine over the task's names: what an exported controller runs.

A :class:`~mrsynth.controller.strategy.Strategy` is a graph of full game states over bits.  A robot needs
less and in other words: on each step it reads its inputs (the environment's variables: where
each robot is, what it senses) and writes its outputs (the system's: where each robot heads,
which actions it takes).  :func:`named_machine` turns a strategy into that machine:

* names are the task's (:func:`task_names`): under interleaved motion the sensed region
  ``c_<robot>`` is the input ``<robot>.in`` and the activation ``a_<robot>`` the output
  ``<robot>.heading``; one robot at a time the location ``loc_<robot>`` (the system's) is the
  output ``<robot>.in``; a sensor or action ``<robot>_<name>`` is ``<robot>.<name>``.  A game
  read from a slugs or gr1c file keeps its variables' names.
* values are region names, Booleans and integers (the game's finite-domain values).
* ``initial`` maps the first step's inputs to the initial nodes with those inputs; ``transitions``
  maps a node and the next inputs to the successor, which for a strategy is unique
  (:mod:`mrsynth.controller.strategy`).

The machine is the strategy's: the same nodes, in the same order, with the same successors.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from ..errors import StrategyError
from ..game.bits import BitGame
from ..game.words import Words
from .strategy import Strategy

Value = Any  # bool | int | str


@dataclass(frozen=True)
class NamedMachine:
    """A controller over the task's names.

    Attributes
    ----------
    name
        The game's (task's) name.
    inputs, outputs
        Name -> the values it takes, in the game's variable order.
    variables
        Name -> the game variable it stands for.
    initial
        The first step's inputs (a tuple in ``inputs`` order) -> the initial nodes with them.
    transitions
        Node -> next inputs -> successor node.
    node_outputs
        Node -> its outputs (a tuple in ``outputs`` order).
    node_inputs
        Node -> its inputs.
    goals
        Node -> the system goal it pursues (slugs' ``rank``).
    """

    name: str
    inputs: dict[str, tuple[Value, ...]]
    outputs: dict[str, tuple[Value, ...]]
    variables: dict[str, str]
    initial: dict[tuple[Value, ...], tuple[int, ...]]
    transitions: dict[int, dict[tuple[Value, ...], int]]
    node_inputs: dict[int, tuple[Value, ...]]
    node_outputs: dict[int, tuple[Value, ...]]
    goals: dict[int, int]


def task_names(bitgame: BitGame) -> dict[str, str]:
    """Game variable -> the name a person who wrote the task uses for it (see the module)."""
    words = Words(bitgame)
    return {v.name: words.name(v.name) for v in bitgame.source.variables}


def _values(variable) -> tuple[Value, ...]:
    dom = variable.domain
    if dom is None:
        return (False, True)
    return tuple(dom.label(v) for v in dom.values())


def named_machine(strategy: Strategy, bitgame: BitGame) -> NamedMachine:
    """The machine of ``strategy`` over ``bitgame``'s task names.

    Raises
    ------
    StrategyError
        ``strategy`` is a counterstrategy (the environment's: nothing a robot can run), its
        variables are not the game's bits, or it is not deterministic (two successors of a
        node on the same inputs).
    """
    if strategy.kind != "strategy":
        raise StrategyError("a counterstrategy is the environment's winning play, not a "
                            "controller: the specification is unrealizable")
    if set(bitgame.state_bits) != set(strategy.variables):
        raise StrategyError("the strategy's variables are not the game's bits")
    rename = task_names(bitgame)
    source = bitgame.source
    inputs = {rename[v.name]: _values(v) for v in source.inputs}
    outputs = {rename[v.name]: _values(v) for v in source.outputs}
    if len(inputs) + len(outputs) != len(rename):
        raise StrategyError("two game variables have the same task name")
    order = {b: k for k, b in enumerate(strategy.variables)}
    node_inputs: dict[int, tuple[Value, ...]] = {}
    node_outputs: dict[int, tuple[Value, ...]] = {}
    for nid, node in strategy.nodes.items():
        values = bitgame.decode_state(tuple(node.state[order[b]] for b in bitgame.state_bits))
        if any(values[v.name] is None for v in source.variables):
            raise StrategyError(f"node {nid} holds a value outside a variable's domain")
        node_inputs[nid] = tuple(values[v.name] for v in source.inputs)
        node_outputs[nid] = tuple(values[v.name] for v in source.outputs)
    transitions: dict[int, dict[tuple[Value, ...], int]] = {}
    for nid in sorted(strategy.nodes):
        table: dict[tuple[Value, ...], int] = {}
        for succ in strategy.nodes[nid].successors:
            key = node_inputs[succ]
            if key in table and table[key] != succ:
                raise StrategyError(f"node {nid} has two successors on the same inputs "
                                    f"({table[key]} and {succ})")
            table[key] = succ
        transitions[nid] = table
    initial: dict[tuple[Value, ...], list[int]] = {}
    for nid in strategy.initial:
        initial.setdefault(node_inputs[nid], []).append(nid)
    return NamedMachine(
        name=str(source.name), inputs=inputs, outputs=outputs,
        variables={rename[v.name]: v.name for v in source.variables},
        initial={k: tuple(v) for k, v in initial.items()}, transitions=transitions,
        node_inputs=node_inputs, node_outputs=node_outputs,
        goals={nid: node.goal for nid, node in strategy.nodes.items()})
