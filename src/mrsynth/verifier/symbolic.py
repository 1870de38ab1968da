"""Independent check of a symbolic controller (:mod:`mrsynth.controller.symbolic`).

The checker builds its own BDDs, in its own manager, from the game's formulas (its own
translation of the bit-level syntax tree, below), copies the controller's roots into that manager,
and model-checks the controller's relation.  It shares no code with :mod:`mrsynth.solvers` and
never sees the solver's sets: only the controller (its relations, goals and initial states) and
the game.

The semantics are those of :mod:`mrsynth.verifier` (SEMANTICS.md section 1).  With ``R_j`` the
relation of goal ``j`` and ``G_j`` the game's system goal ``J^s_j`` (over current and next bits),
the controller's plays are those of the product of the states and the goal counter ``j``: a
transition of ``R_j`` with ``rho_e`` moves the memory to ``j + 1`` when it satisfies ``G_j``, else
keeps ``j``.  ``Reach_j`` is the least fixpoint of these images from the initial states (memory
0).  What is checked:

1. Initial states: every one satisfies ``theta_e & theta_s``; ``FORALL_EXISTS``: every input
   satisfying theta_e has one; ``ROBOTICS``: every state satisfying both conditions is one.
2. Totality: ``Reach_j & rho_e & !(exists y'. R_j)`` is empty: every environment move allowed by
   rho_e from a reached state has a reply.
3. Safety: ``Reach_j & rho_e & R_j & !rho_s`` is empty.
4. The memory update: the controller's goal BDD agrees with the game's ``J^s_j`` on every
   transition it takes.
5. Liveness, a GR(1) model check as a fixpoint on the controller's own relation: with
   ``T_j = Reach_j & rho_e & R_j & !G_j`` (the transitions that keep goal ``j`` pursued), the fair
   states ``nu Z. /\\_i mu Y. exists s'. T_j & Z' & (J^e_i | Y')`` (Emerson and Lei 1986) must be
   empty: no play meets every environment goal infinitely often while the counter stays at
   ``j``.  Then every play meeting the assumptions moves the counter infinitely often, so it
   meets every system goal infinitely often.

References
----------
E. A. Emerson, C.-L. Lei. Efficient model checking in fragments of the propositional mu-calculus.
LICS 1986.
"""

from __future__ import annotations

import logging
from typing import Any

from ..controller.symbolic import SymbolicController, current_name, next_name
from ..errors import StrategyError
from ..game.bits import BitGame
from ..game.game import InitSemantics
from ..logic import ast
from .report import DEFAULT_MAX_PER_CHECK, Problems, Report

log = logging.getLogger(__name__)


class Formulas:
    """The game's formulas as BDDs of the checker's own manager."""

    def __init__(self, bdd: Any, bitgame: BitGame) -> None:
        self.bdd = bdd
        self.index = {name: k for k, name in enumerate(bitgame.state_bits)}

    def bdd_of(self, f: ast.Formula) -> Any:
        b = self.bdd
        if isinstance(f, ast.Const):
            return b.true if f.value else b.false
        if isinstance(f, ast.Var):
            k = self.index[f.name]
            return b.var(next_name(k) if f.primed else current_name(k))
        args = [self.bdd_of(a) for a in ast.children(f)]
        if isinstance(f, ast.Not):
            return ~args[0]
        if isinstance(f, ast.And):
            out = b.true
            for a in args:
                out &= a
            return out
        if isinstance(f, ast.Or):
            out = b.false
            for a in args:
                out |= a
            return out
        if isinstance(f, ast.Implies):
            return ~args[0] | args[1]
        if isinstance(f, ast.Iff):
            return b.apply("<=>", args[0], args[1])
        if isinstance(f, ast.Xor):
            return b.apply("xor", args[0], args[1])
        if isinstance(f, (ast.AtMostOne, ast.ExactlyOne)):
            none, one = b.true, b.false
            for a in args:
                one = (one & ~a) | (none & a)
                none &= ~a
            return one if isinstance(f, ast.ExactlyOne) else none | one
        raise StrategyError(f"not a bit-level formula: {f!r}")

    def conj(self, fs) -> Any:
        out = self.bdd.true
        for f in fs:
            out &= self.bdd_of(f)
        return out


def describe(bdd: Any, u: Any, bitgame: BitGame, names: list[str]) -> str:
    """One assignment of ``u`` as ``bit=value`` pairs."""
    others = [v for v in u.support if v not in set(names)]
    a = bdd.pick(bdd.exist(others, u) if others else u, care_vars=names)
    if a is None:
        return "?"
    bits = bitgame.state_bits
    parts = []
    for name in names:
        primed = name.endswith("'")
        k = int(name[1:-1] if primed else name[1:])
        parts.append(f"{bits[k]}{'`' if primed else ''}={int(a[name])}")
    return ", ".join(parts)


def verify_symbolic(bitgame: BitGame, controller: SymbolicController, *,
                    max_per_check: int = DEFAULT_MAX_PER_CHECK, monitor: Any = None) -> Report:
    """Check a symbolic strategy against ``bitgame`` (see the module docstring).

    ``monitor`` is the deadline, asked at every image and every inner iteration: an object with
    ``check(stage, **info)`` that raises once out of time (a
    :class:`mrsynth.solvers.progress.Monitor`); ``None`` for none.

    Raises
    ------
    StrategyError
        The controller is over other state bits than the game, or not a strategy.
    """
    from dd import cudd

    def tick(step: str, **info: Any) -> None:
        if monitor is not None:
            monitor.check("verify", step=step, **info)

    tick("initial states")
    if controller.kind != "strategy":
        raise StrategyError(f"the symbolic checker checks strategies, not {controller.kind!r}")
    if tuple(controller.variables) != tuple(bitgame.state_bits) or \
            controller.n_inputs != len(bitgame.input_bits):
        raise StrategyError("the symbolic controller is over other state bits than the game")
    game = bitgame.game
    n, n_in = len(bitgame.state_bits), len(bitgame.input_bits)
    cur = [current_name(k) for k in range(n)]
    nxt = [next_name(k) for k in range(n)]
    b = cudd.BDD()
    b.configure(reordering=False)
    theirs = controller.bdd
    known = set(cur) | set(nxt)
    order = [v for v in sorted(theirs.vars, key=theirs.level_of_var) if v in known]
    b.declare(*(order + [v for v in cur + nxt if v not in set(order)]))
    relations = [theirs.copy(r, b) for r in controller.relations]
    their_goals = [theirs.copy(g, b) for g in controller.goals]
    init = theirs.copy(controller.init, b)
    if len(relations) != len(game.sys_goals):
        raise StrategyError(f"the controller has {len(relations)} goals, the game "
                            f"{len(game.sys_goals)}")
    forms = Formulas(b, bitgame)
    theta_e, theta_s = forms.conj(game.env_init), forms.conj(game.sys_init)
    rho_e, rho_s = forms.conj(game.env_safety), forms.conj(game.sys_safety)
    env_goals = [forms.bdd_of(g) for g in game.env_goals]
    sys_goals = [forms.bdd_of(g) for g in game.sys_goals]
    problems = Problems(max_per_check)
    outputs, xp, yp = cur[n_in:], nxt[:n_in], nxt[n_in:]
    back = dict(zip(nxt, cur))
    forward = dict(zip(cur, nxt))
    m = len(relations)

    # (1) initial states
    bad = init & ~(theta_e & theta_s)
    if bad != b.false:
        problems.add("initial", "an initial state violates theta_e & theta_s: "
                                + describe(b, bad, bitgame, cur))
    if game.init_semantics is InitSemantics.ROBOTICS:
        missing = theta_e & theta_s & ~init
        if missing != b.false:
            problems.add("initial", "no initial state for " + describe(b, missing, bitgame, cur)
                         + " (robotics initial semantics)")
    else:
        proj = (lambda u: b.exist(outputs, u)) if outputs else (lambda u: u)
        missing = proj(theta_e) & ~proj(init)
        if missing != b.false:
            problems.add("initial", "no initial state for the initial input "
                         + describe(b, missing, bitgame, cur[:n_in]))

    # reachable (state, memory) pairs, by images on the relations (moves allowed by rho_e only)
    steps = [r & rho_e for r in relations]
    and_exists = cudd.and_exists
    advance = [s & g for s, g in zip(steps, sys_goals)]
    keep_on = [s & ~g for s, g in zip(steps, sys_goals)]
    reach = [b.false] * m
    frontier = [b.false] * m
    frontier[0] = init
    depth = 0
    while any(f != b.false for f in frontier):
        depth += 1
        tick("reachable states", rank=depth)
        new = [b.false] * m
        for j, f in enumerate(frontier):
            if f == b.false:
                continue
            reach[j] |= f
            new[(j + 1) % m] |= b.let(back, and_exists(f, advance[j], cur))
            new[j] |= b.let(back, and_exists(f, keep_on[j], cur))
        frontier = [u & ~r for u, r in zip(new, reach)]

    for j in range(m):
        here = reach[j]
        if here == b.false:
            continue
        tick("safety", goal=j)
        taken = here & steps[j]
        # (2) totality
        unanswered = here & rho_e & ~b.exist(yp, relations[j])
        if unanswered != b.false:
            problems.add("moves", f"goal {j}: no reply to an environment move: "
                         + describe(b, unanswered, bitgame, cur + xp))
        # (3) safety
        unsafe = taken & ~rho_s
        if unsafe != b.false:
            problems.add("safety", f"goal {j}: a move violates rho_s: "
                         + describe(b, unsafe, bitgame, cur + nxt))
        # (4) the memory update
        differs = taken & b.apply("xor", their_goals[j], sys_goals[j])
        if differs != b.false:
            problems.add("memory", f"goal {j}: the controller's goal differs from the game's "
                         "J^s on a move: " + describe(b, differs, bitgame, cur + nxt))
        # (5) liveness: no fair cycle that keeps goal j pursued
        # (the images distribute over unions: each mu Y grows by the image of its last
        # frontier only)
        keep = taken & ~sys_goals[j]
        z = here
        z_round = 0
        while z != b.false:
            z_round += 1
            z_next = z
            keep_z = keep & b.let(forward, z)
            for i, je in enumerate(env_goals):
                tick("liveness", goal=j, z=z_round, env_goal=i)
                y = frontier = and_exists(keep_z, je, nxt)
                while frontier != b.false:
                    tick("liveness", goal=j, z=z_round, env_goal=i)
                    frontier = and_exists(keep_z, b.let(forward, frontier), nxt) & ~y
                    y |= frontier
                z_next &= y
            if z_next == z:
                break
            z = z_next
        if z != b.false:
            problems.add("liveness", f"goal {j} is never reached on a play that meets every "
                         "environment goal, from " + describe(b, z, bitgame, cur))
    states = sum(int(b.count(r, nvars=n)) for r in reach if r != b.false)
    checked = {"reachable_nodes": states, "goals": m,
               "relation_nodes": sum(r.dag_size for r in relations)}
    result = problems.result()
    return Report(ok=not result, problems=result, checked=checked, kind="strategy")
