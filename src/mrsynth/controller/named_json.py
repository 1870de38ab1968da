"""A strategy in slugs' explicit JSON form, with the task's names beside the bits.

:func:`controller_json` writes what :func:`mrsynth.controller.strategy_json.write_strategy_json`
writes (so slugs' tools, ``mrsynth verify`` and ``mrsynth simulate`` read it as before) and adds

* at the top, ``"inputs"`` and ``"outputs"``: name -> the values it takes, in the task's names
  (:mod:`mrsynth.controller.machine`);
* in each node, ``"inputs"`` and ``"outputs"``: the node's values by those names.

A program that runs the controller reads only these and the nodes' ``"trans"``: from the node
it is in, the successor whose ``"inputs"`` are the next step's inputs; the first step starts in
an initial node (``"mrsynth"``'s ``"initial"``) with the first inputs.
"""

from __future__ import annotations

import json

from ..game.bits import BitGame
from .strategy_json import write_strategy_json
from .strategy import Strategy
from .machine import named_machine


def controller_json(strategy: Strategy, bitgame: BitGame) -> str:
    """The JSON text of ``strategy`` with names (see the module's docstring).

    Raises
    ------
    StrategyError
        See :func:`mrsynth.controller.machine.named_machine` and
        :func:`~mrsynth.controller.strategy_json.write_strategy_json`.
    """
    machine = named_machine(strategy, bitgame)
    data = json.loads(write_strategy_json(strategy))
    in_names, out_names = list(machine.inputs), list(machine.outputs)
    node_lines = []
    for key, body in data["nodes"].items():
        nid = int(key)
        body["inputs"] = dict(zip(in_names, machine.node_inputs[nid]))
        body["outputs"] = dict(zip(out_names, machine.node_outputs[nid]))
        node_lines.append(f"  {json.dumps(key)}: {json.dumps(body)}")
    head = {k: v for k, v in data.items() if k not in ("nodes", "mrsynth")}
    head["inputs"] = {n: list(v) for n, v in machine.inputs.items()}
    head["outputs"] = {n: list(v) for n, v in machine.outputs.items()}
    top = [f" {json.dumps(k)}: {json.dumps(v)}" for k, v in head.items()]
    return ("{\n" + ",\n".join(top) + ",\n\n \"nodes\": {\n" + ",\n".join(node_lines)
            + "\n },\n\n \"mrsynth\": " + json.dumps(data["mrsynth"], sort_keys=True) + "}\n")
