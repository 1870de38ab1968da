"""A static BDD variable order from the structure of a game.

The order places each bit beside its primed copy, the bits of one finite-domain variable
together, and variables that constrain each other close to each other: a robot's sensed region,
activation, sensors and actions end up side by side because its topology and sensor lines relate
them, and two robots whose collision constraints relate them end up near each other.

The variables are placed greedily: first the one declared first among those of the largest
interaction weight, then repeatedly the unplaced variable most strongly tied to the recently placed
ones, where a conjunct over ``m`` variables ties each pair of them with weight ``1 / (m - 1)`` and
ties to the last placed variables count more (weight halved per position back).  This is the
"interaction graph" heuristic of BDD-based synthesis tools (Firman, Maoz, Ringert, Acta
Informatica 57, 2020, Sec. 4; slugs and Spectra order variables of one module together).

References
----------
E. Firman, S. Maoz, J. O. Ringert. Performance heuristics for GR(1) synthesis and related
algorithms. Acta Informatica 57:37-79, 2020.
"""

from __future__ import annotations

from collections import defaultdict

from ..game.bits import BitGame
from ..logic import ast


def interaction_weights(bitgame: BitGame) -> dict[tuple[str, str], float]:
    """Pairwise interaction weights of the finite-domain variables of ``bitgame``."""
    owner = {b: lay.variable.name for lay in bitgame.layouts for b in lay.bits}
    game = bitgame.game
    parts = ast.split_conjuncts(game.env_init + game.sys_init + game.env_safety + game.sys_safety)
    parts += list(game.env_liveness + game.sys_liveness)
    weights: dict[tuple[str, str], float] = defaultdict(float)
    for f in parts:
        names = sorted({owner[n] for n, _ in ast.variables(f) if n in owner})
        if len(names) < 2:
            continue
        w = 1.0 / (len(names) - 1)
        for i, a in enumerate(names):
            for b in names[i + 1:]:
                weights[(a, b)] += w
                weights[(b, a)] += w
    return weights


def variable_order(bitgame: BitGame, *, window: int = 6) -> list[str]:
    """The finite-domain variables of ``bitgame`` in interaction order (see the module docstring)."""
    names = [lay.variable.name for lay in bitgame.layouts if lay.bits]
    if len(names) <= 2:
        return names
    weights = interaction_weights(bitgame)
    total = {v: sum(weights.get((v, u), 0.0) for u in names) for v in names}
    rank = {v: k for k, v in enumerate(names)}
    first = max(names, key=lambda v: (total[v], -rank[v]))
    placed = [first]
    rest = [v for v in names if v != first]
    while rest:
        recent = placed[::-1][:window]

        def tie(v: str) -> float:
            return sum(weights.get((v, u), 0.0) * 0.5 ** back for back, u in enumerate(recent))

        best = max(rest, key=lambda v: (tie(v), total[v], -rank[v]))
        placed.append(best)
        rest.remove(best)
    return placed


def bit_order(bitgame: BitGame, *, structural: bool = True) -> list[str]:
    """The state bits of ``bitgame`` in BDD order (each bit is followed by its primed copy).

    With ``structural=False`` the declaration order of the game is kept (inputs first).
    """
    if not structural:
        return list(bitgame.state_bits)
    by_name = {lay.variable.name: lay for lay in bitgame.layouts}
    # most significant bit first: comparisons and range constraints decide on high bits first
    return [b for v in variable_order(bitgame) for b in reversed(by_name[v].bits)]
