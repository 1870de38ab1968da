"""A symbolic counterstrategy from the bdd back end's environment fixpoint, no enumeration.

The environment's winning region (:func:`~mrsynth.solvers.fixpoint.env_winning_region`) comes in
layers ``m`` (``below_m`` the union of the earlier ones), each with, per system goal ``j``, the set
``Yb_{m,j}`` and, per environment goal ``i``, the iterates ``Xb_{m,j,i}^l`` of its ``mu Xb``.  The
move of memory ``(j, i)`` in a state of layer ``m`` (``L_m = (\\/_j Yb_{m,j}) & !below_m``) whose
first iterate is ``l`` is one that forces, whatever the system replies within ``rho_s``,

    ``(!J^s_j | below_m') & Yb_{m,j}' & (J^e_i | Xb_{m,j,i}^{l-1}')``

(:func:`~mrsynth.solvers.extract.extract_counterstrategy`'s target, taken for all the states of
one iterate at once), the least such input in the game's bit order.  This is slugs'
``extensionCounterstrategy`` (its symbolic form: the same layers, memory ``(j, i)``); the layer is
not memory, the state tells it.  Initial states outside the care set move into its part of the
region.  The memory update (:mod:`mrsynth.controller.symbolic_counterstrategy`): a transition into
a lower layer starts again at ``(j', 0)`` with ``j'`` the least goal whose ``Yb`` holds the state
in its layer; meeting ``J^e_i`` moves ``i`` on.

The initial states follow the explicit extraction: under the default semantics every output
``theta_s`` allows for the least initial input that no winning output covers, under the
robotics semantics the least losing state satisfying both initial conditions.
"""

from __future__ import annotations

import logging
from typing import Any

from ..controller.symbolic import current_name, next_name
from ..controller.symbolic_counterstrategy import SymbolicCounterstrategy
from ..errors import SolverError
from ..game.game import InitSemantics
from .fixpoint import EnvFixpoint, Fixpoint
from .progress import Monitor, unlimited
from .symbolic_extract import EXPLICIT_BUDGET, least

log = logging.getLogger(__name__)


def extract_symbolic_counterstrategy(backend, fp: Fixpoint, efp: EnvFixpoint, *,
                                     monitor: Monitor | None = None) -> SymbolicCounterstrategy:
    """The symbolic counterstrategy of an unrealizable game solved by the bdd back end.

    Parameters
    ----------
    backend
        A :class:`~mrsynth.solvers.bdd_backend.BddBackend` after both fixpoints.
    fp, efp
        The system's fixpoint (for the initial input) and the environment's.
    monitor
        Asked between the BDD operations of every memory value; its deadline stops the
        construction (:class:`~mrsynth.errors.SynthesisTimeout`).

    Raises
    ------
    SolverError
        Another back end, or a realizable game.
    """
    if getattr(backend, "name", None) != "bdd":
        raise SolverError(f"symbolic counterstrategies come from the bdd back end, not "
                          f"{getattr(backend, 'name', backend)!r} (use --solver bdd, or "
                          f"--controller explicit)")
    monitor = monitor or unlimited()
    b = backend.bdd
    bitgame, game = backend.bitgame, backend.game
    n, n_in = len(bitgame.state_bits), len(bitgame.input_bits)
    cur = [current_name(k) for k in range(n)]
    nxt = [next_name(k) for k in range(n)]
    xp, yp = nxt[:n_in], nxt[n_in:]
    prime = dict(zip(cur, nxt))
    rho_e, rho_s = backend.rho_e, backend.rho_s
    not_rho_s = ~rho_s

    def primed(u: Any) -> Any:
        return b.let(prime, u)

    def forcing(target: Any) -> Any:
        """The (state, input') pairs allowed by rho_e after which every reply meets target."""
        return rho_e & b.forall(yp, not_rho_s | target)

    sys_goals = [backend.from_formula(g) for g in game.sys_goals]
    env_goals = [backend.from_formula(g) for g in game.env_goals]
    m, ne = len(sys_goals), len(env_goals)
    zb_care = efp.zb_care
    outside = efp.zb & ~zb_care
    layer_sets = []                       # L_m
    for layer in efp.layers:
        union = b.false
        for yb in layer.yb:
            union |= yb
        layer_sets.append(union & ~layer.below)
    fresh = outside
    for lm, layer in zip(layer_sets, efp.layers):
        fresh |= lm & primed(layer.below)
    starts = [b.false] * m
    for lm, layer in zip(layer_sets, efp.layers):
        taken = b.false
        for j, yb in enumerate(layer.yb):
            starts[j] |= lm & yb & ~taken
            taken |= yb
    starts[0] |= outside
    moves = []
    for j in range(m):
        for i in range(ne):
            monitor.check("symbolic counterstrategy", goal=j, env_goal=i)
            move = b.false
            covered = b.false             # states answered so far
            for lm, layer in zip(layer_sets, efp.layers):
                yb = layer.yb[j]
                escape = ~sys_goals[j] | primed(layer.below)
                lower = b.false
                for x in layer.xb[j][i]:
                    here = lm & yb & x & ~lower & ~covered
                    if here != b.false:
                        target = escape & primed(yb) & (env_goals[i] | primed(lower))
                        choice = here & forcing(target)
                        move |= choice
                        covered |= b.exist(xp, choice)
                    lower = x
            if j == 0 and i == 0 and outside != b.false:
                move |= outside & forcing(primed(zb_care))
            moves.append(least(b, move, xp, lambda: monitor.check(
                "symbolic counterstrategy", goal=j, env_goal=i, step="least moves")))
    relations = [u & rho_s for u in moves]
    theta_e = backend.from_formula(game.theta_e)
    theta_s = backend.from_formula(game.theta_s)
    if game.init_semantics is InitSemantics.ROBOTICS:
        init = least(b, theta_e & theta_s & efp.zb, cur)
        if init == b.false:
            raise SolverError("no losing initial state: the specification is realizable")
        initial_input = b.exist(cur[n_in:], init) if n > n_in else init
    else:
        x0 = backend.uncovered_initial_input(theta_s & fp.z)
        if x0 is None:
            raise SolverError("every initial input is covered: the specification is realizable")
        initial_input = b.cube({v: bool(x) for v, x in zip(cur[:n_in], x0)})
        init = initial_input & theta_s
    log.debug("symbolic counterstrategy: %d x %d memories, %d layers", m, ne, len(efp.layers))
    return SymbolicCounterstrategy(
        variables=tuple(bitgame.state_bits), n_inputs=n_in, bdd=b, n_sys_goals=m,
        n_env_goals=ne, moves=moves, relations=relations, env_goals=env_goals, fresh=fresh,
        starts=starts, init=init, initial_input=initial_input,
        meta={"solver": "bdd", "construction": "environment layers, least move"},
        bitgame=bitgame)


def choose_counterstrategy(counter: SymbolicCounterstrategy, stats: dict | None = None,
                           budget: int = EXPLICIT_BUDGET) -> tuple[str, str]:
    """``("explicit" | "symbolic", reason)`` for a counterstrategy, by the budget strategies
    use (:func:`~mrsynth.solvers.symbolic_extract.choose_controller`): its reachable (state,
    memory) pairs and moves counted on the BDDs."""
    counted = counter.count()
    if stats is not None:
        stats["reachable_nodes"] = counted["nodes"]
        stats["reachable_moves"] = counted["moves"]
    size = f"{counted['nodes']} reachable states x memory, {counted['moves']} moves"
    if counted["moves"] <= budget:
        return "explicit", f"{size}: within the explicit budget of {budget} moves"
    return "symbolic", f"{size}: past the explicit budget of {budget} moves"
