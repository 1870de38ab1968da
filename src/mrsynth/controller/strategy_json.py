"""Explicit strategies in slugs' JSON form.

slugs writes an explicit strategy (``--explicitStrategy --jsonOutput``; the code is
``computeAndPrintExplicitStateStrategy`` in ``src/extensionExtractExplicitStrategy.hpp``) as::

    {"version": 0, "slugs": "0.0.1",
     "variables": ["x", "y", ...],
     "nodes": {"0": {"rank": 0, "state": [0, 1, ...], "trans": [1, 2]}, ...}}

``variables`` are the current-state bits in the order of the file's declarations; a node is a
pair (state, goal) and ``rank`` is that goal: the index of the system liveness guarantee
``J^s_rank`` the strategy pursues next (not a distance to the goal: slugs moves on to the next
guarantee, skipping every one the transition already satisfies).  slugs numbers the initial
nodes first; each is a winning state satisfying both initial conditions, with rank 0.
``trans`` lists the successors: one per environment move allowed by ``rho_e``.

mrsynth writes the same object, with ``"slugs"`` naming the tool that wrote it, ``rank`` the
node's :attr:`~mrsynth.controller.strategy.StrategyNode.goal`, and its additions under ``"mrsynth"``:
``{"kind": "strategy" | "counterstrategy", "initial": [ids], "n_inputs": k, "meta": {...}}``.
Readers of slugs' format ignore that key; files without it (slugs' own) are read with the help
of the bit-level game they were computed for.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

from .. import __version__
from ..errors import StrategyError
from ..game.bits import BitGame
from ..logic import ast
from .strategy import Strategy, StrategyNode

FORMAT_VERSION = 0


def write_strategy_json(strategy: Strategy) -> str:
    """The JSON text of a strategy or counterstrategy, in slugs' explicit form plus ``"mrsynth"``.

    Raises
    ------
    StrategyError
        The strategy's ``meta`` cannot be written as JSON, or a node is inconsistent.
    """
    width = len(strategy.variables)
    node_lines = []
    for node_id in sorted(strategy.nodes):
        node = strategy.nodes[node_id]
        if len(node.state) != width:
            raise StrategyError(f"node {node_id} has {len(node.state)} state bits, not {width}")
        body = {"rank": int(node.goal), "state": [int(bool(b)) for b in node.state],
                "trans": [int(t) for t in node.successors]}
        node_lines.append(f"  {json.dumps(str(node_id))}: {json.dumps(body)}")
    extra = {"kind": strategy.kind, "initial": [int(i) for i in strategy.initial],
             "n_inputs": int(strategy.n_inputs), "meta": strategy.meta}
    try:
        extra_text = json.dumps(extra, sort_keys=True)
    except (TypeError, ValueError) as err:
        raise StrategyError(f"the strategy's meta cannot be written as JSON: {err}") from err
    return (
        f'{{"version": {FORMAT_VERSION},\n "slugs": {json.dumps(f"mrsynth {__version__}")},\n\n'
        f' "variables": {json.dumps(list(strategy.variables))},\n\n'
        ' "nodes": {\n' + ",\n".join(node_lines) + "\n },\n\n"
        f' "mrsynth": {extra_text}}}\n'
    )


def load_json(path_or_text: str | os.PathLike) -> tuple[Any, str]:
    """The parsed JSON of a strategy file (a path, or the text itself) and where it came from.

    Raises
    ------
    StrategyError
        The file cannot be read or is not JSON.
    """
    if isinstance(path_or_text, os.PathLike) or (
            isinstance(path_or_text, str) and "\n" not in path_or_text
            and path_or_text.lstrip()[:1] not in ("{", "[")):
        path = Path(path_or_text)
        try:
            text = path.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as err:
            raise StrategyError(f"cannot read {path}: {err}") from err
        where = str(path)
    else:
        text, where = path_or_text, "<input>"
    try:
        return json.loads(text), where
    except json.JSONDecodeError as err:
        raise StrategyError(f"{where}:{err.lineno}:{err.colno}: not JSON: {err.msg}") from None


def _int(value, what: str, where: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise StrategyError(f"{where}: {what} must be an integer, not {value!r}")
    return value


def read_strategy_json(path_or_text: str | os.PathLike, bitgame: BitGame | None = None) -> Strategy:
    """Read a strategy in slugs' explicit JSON form (slugs' own files or mrsynth's).

    Parameters
    ----------
    path_or_text
        A path, or the JSON text (a string that starts with ``{`` or holds a line break).
    bitgame
        The bit-level game the strategy is for.  Required for slugs' own files (no ``"mrsynth"``
        key): their initial nodes are the rank-0 nodes whose state satisfies both initial
        conditions (as slugs creates them), and their inputs are the game's input bits.  When
        given, the state bits are put in the game's order (inputs first).

    Returns
    -------
    Strategy

    Raises
    ------
    StrategyError
        Malformed JSON or structure, a slugs file without ``bitgame``, or variables that are not
        the game's bits.
    """
    data, where = load_json(path_or_text)
    if not isinstance(data, dict) or not isinstance(data.get("nodes"), dict) \
            or not isinstance(data.get("variables"), list):
        raise StrategyError(f"{where}: not an explicit strategy (expected an object with "
                            "variables and nodes)")
    if data.get("version", FORMAT_VERSION) != FORMAT_VERSION:
        raise StrategyError(f"{where}: unknown format version {data.get('version')!r}")
    variables = data["variables"]
    if not all(isinstance(v, str) for v in variables) or len(set(variables)) != len(variables):
        raise StrategyError(f"{where}: variables must be distinct names")
    nodes: dict[int, StrategyNode] = {}
    for key, body in data["nodes"].items():
        try:
            node_id = int(key)
        except ValueError:
            raise StrategyError(f"{where}: node id {key!r} is not an integer") from None
        if not isinstance(body, dict) or not {"rank", "state", "trans"} <= set(body):
            raise StrategyError(f"{where}: node {key} needs rank, state and trans")
        state = body["state"]
        if not isinstance(state, list) or len(state) != len(variables) \
                or any(b not in (0, 1) or isinstance(b, bool) for b in state):
            raise StrategyError(f"{where}: node {key}: state must be {len(variables)} values 0/1")
        if not isinstance(body["trans"], list):
            raise StrategyError(f"{where}: node {key}: trans must be a list of node ids")
        nodes[node_id] = StrategyNode(
            node_id, tuple(state), _int(body["rank"], f"the rank of node {key}", where),
            tuple(_int(t, f"a successor of node {key}", where) for t in body["trans"]))
    for node in nodes.values():
        missing = [t for t in node.successors if t not in nodes]
        if missing:
            raise StrategyError(f"{where}: node {node.id} has unknown successors {missing}")

    extra = data.get("mrsynth")
    if extra is None and bitgame is None:
        raise StrategyError(f"{where}: a strategy written by slugs needs the bit-level game to "
                            "find its initial nodes and inputs (pass bitgame=...)")
    if bitgame is not None:
        order = bitgame.state_bits
        if set(order) != set(variables):
            missing, extra_names = set(order) - set(variables), set(variables) - set(order)
            raise StrategyError(f"{where}: the strategy's variables are not the game's bits: "
                                f"missing {sorted(missing)}, extra {sorted(extra_names)}")
        if tuple(variables) != order:
            position = {v: k for k, v in enumerate(variables)}
            perm = [position[v] for v in order]
            nodes = {i: StrategyNode(n.id, tuple(n.state[k] for k in perm), n.goal, n.successors)
                     for i, n in nodes.items()}
            variables = list(order)

    if extra is None:
        game = bitgame.game
        init = ast.conj(game.theta_e, game.theta_s)
        initial = tuple(
            n.id for n in sorted(nodes.values(), key=lambda n: n.id)
            if n.goal == 0 and ast.evaluate(init, {(v, False): bool(b)
                                                   for v, b in zip(variables, n.state)}))
        return Strategy(kind="strategy", variables=tuple(variables),
                        n_inputs=len(bitgame.input_bits), nodes=nodes, initial=initial,
                        meta={"source": "slugs", "slugs": data.get("slugs")})

    if not isinstance(extra, dict):
        raise StrategyError(f"{where}: the mrsynth entry must be an object")
    kind = extra.get("kind")
    if kind not in ("strategy", "counterstrategy"):
        raise StrategyError(f"{where}: kind must be strategy or counterstrategy, not {kind!r}")
    n_inputs = _int(extra.get("n_inputs"), "n_inputs", where)
    if not 0 <= n_inputs <= len(variables):
        raise StrategyError(f"{where}: n_inputs {n_inputs} out of range")
    if bitgame is not None and n_inputs != len(bitgame.input_bits):
        raise StrategyError(
            f"{where}: {n_inputs} input bits, the game has {len(bitgame.input_bits)}")
    initial_ids = extra.get("initial", [])
    if not isinstance(initial_ids, list):
        raise StrategyError(f"{where}: initial must be a list of node ids")
    initial = tuple(_int(i, "an initial node", where) for i in initial_ids)
    unknown = [i for i in initial if i not in nodes]
    if unknown:
        raise StrategyError(f"{where}: unknown initial nodes {unknown}")
    meta = extra.get("meta", {})
    return Strategy(kind=kind, variables=tuple(variables), n_inputs=n_inputs, nodes=nodes,
                    initial=initial, meta=dict(meta) if isinstance(meta, dict) else {"meta": meta})
