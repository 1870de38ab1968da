"""Environment goals with disjoint guards, decided in one inner fixpoint.

In the GR(1) fixpoint every environment goal ``J^e_i`` costs an inner ``nu X`` of its own,

    X_i = nu X. cpre( T | !J^e_i & X' )        (T = J^s_j & Z' | Y', the same for every i),

the states from which the system forces ``T`` or keeps the play violating ``J^e_i`` for ever.
Many goals are only violated in part of the state space: a goal ``(a = r) -> (c' = r)`` ("a
motion activated to ``r`` completes", the per-region fairness of interleaved motion, one goal
per robot and region) can only fail on a step whose current state has ``a = r``.  Call
``P_i``, a formula over the current state implied by ``!J^e_i``, the goal's *guard*.  When the
guards of a group of goals are pairwise disjoint (inside the care set, see
:func:`~mrsynth.solvers.fixpoint.care_formula`), the union of their inner fixpoints is one
fixpoint:

    C  = cpre(T)
    X* = nu X. cpre( T | \\/_i !J^e_i & (C' | (X & P_i)') )
    X_i = C | (X* & P_i)                        for every i of the group.

Why: a state of ``X_i`` outside ``C`` must take a ``!J^e_i`` step for some move, so it lies in
``P_i``, and from a state of ``P_i`` no other goal of the group can be violated (their guards
exclude it); so the waiting steps of ``X*`` from ``P_i`` are exactly those of ``X_i``, which
stay in ``P_i`` or enter ``C``.  Both inclusions are fixpoint inductions (the module's tests
check the identity set by set against the separate fixpoints on random games).  A group of
``n`` goals then costs one ``cpre`` and one inner fixpoint instead of ``n`` inner fixpoints,
and the ranks (every ``X_i``) are the same, so strategies do not change.  On the per-region
patrols the goals of one robot form a group, as do the goals of one region (collision avoidance
keeps two robots from heading to the same region): the fewest groups are found by colouring
the graph of overlapping guards (networkx's DSATUR).

The guards are read off the goal formulas (:func:`guard`): the conjuncts of ``!J^e_i``, pushed
through negations, implications and disjunctions, that read only the current state.  Their
disjointness is decided on the back end's own sets, so it holds for every back end alike.

References
----------
R. Bloem, B. Jobstmann, N. Piterman, A. Pnueli, Y. Sa'ar. Synthesis of Reactive(1) designs.
JCSS 78(3):911-938, 2012 (the fixpoint).
E. Firman, S. Maoz, J. O. Ringert. Performance heuristics for GR(1) synthesis and related
algorithms. Acta Informatica 57:37-79, 2020 (heuristics of the inner fixpoint).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from typing import Any, Callable, Sequence

from ..logic import ast
from .base import Backend, InSet

log = logging.getLogger(__name__)


def _current_only(f: ast.Formula) -> bool:
    names = ast.variables(f)
    return bool(names) and not any(primed for _, primed in names)


def _implied(f: ast.Formula, positive: bool) -> list[ast.Formula]:
    """Formulas over the current state implied by ``f`` (``positive``) or by ``!f``."""
    if _current_only(f):
        return [f if positive else ast.neg(f)]
    if isinstance(f, ast.Not):
        return _implied(f.arg, not positive)
    if isinstance(f, ast.And) and positive or isinstance(f, ast.Or) and not positive:
        return [g for a in f.args for g in _implied(a, positive)]
    if isinstance(f, ast.Implies) and not positive:
        return _implied(f.left, True) + _implied(f.right, False)
    return []


def guard(goal: ast.Formula) -> ast.Formula | None:
    """A formula over the current state implied by ``!goal`` (``None``: nothing found).

    The conjuncts of ``!goal`` that read only unprimed bits: from ``A -> B``, ``A``'s and
    ``!B``'s; from ``A | B``, ``!A``'s and ``!B``'s; from ``!A``, ``A``'s.
    """
    parts = _implied(goal, False)
    return ast.conj(*parts) if parts else None


@dataclass
class GoalGroup:
    """Environment goals (indices into ``game.env_goals``) whose guards are pairwise disjoint.

    ``guards`` are the guard formulas and ``sets`` the back end's sets of them (inside the care
    set), in the order of ``members``; a group of one has neither (it is decided as before).
    """

    members: tuple[int, ...]
    guards: tuple[ast.Formula, ...] = ()
    sets: tuple[Any, ...] = ()

    @property
    def joint(self) -> bool:
        """Whether the group is decided in one inner fixpoint (two or more goals)."""
        return len(self.members) > 1


def env_goal_groups(backend: Backend, care: Any, order: Sequence[int] | None = None
                    ) -> list[GoalGroup]:
    """The environment goals of ``backend``'s game in groups of pairwise disjoint guards.

    Goals without a guard, or whose guard is empty inside ``care``, stay alone.  The groups come
    in the order of their first member in ``order`` (the game's order by default), the members
    of a group in that order too.  Deterministic: the same game gives the same groups.
    """
    goals = backend.game.env_goals
    order = list(range(len(goals))) if order is None else list(order)
    sets: dict[int, Any] = {}
    formulas: dict[int, ast.Formula] = {}
    for i in order:
        g = guard(goals[i])
        if g is None:
            continue
        s = backend.conj(backend.from_formula(g), care)
        if not backend.is_empty(s):
            sets[i], formulas[i] = s, g
    colour: dict[int, int] = {}
    if len(sets) > 1:
        import networkx as nx

        graph = nx.Graph()
        graph.add_nodes_from(sets)
        guarded = list(sets)
        for a, i in enumerate(guarded):
            for k in guarded[a + 1:]:
                if not backend.is_empty(backend.conj(sets[i], sets[k])):
                    graph.add_edge(i, k)
        colour = nx.coloring.greedy_color(graph, strategy="DSATUR")
    by_colour: dict[int, list[int]] = {}
    groups: list[list[int]] = []
    for i in order:
        if i not in colour:
            groups.append([i])
            continue
        if colour[i] not in by_colour:
            by_colour[colour[i]] = []
            groups.append(by_colour[colour[i]])
        by_colour[colour[i]].append(i)
    out = [GoalGroup(tuple(g), tuple(formulas[i] for i in g), tuple(sets[i] for i in g))
           if len(g) > 1 else GoalGroup(tuple(g)) for g in groups]
    joint = [g for g in out if g.joint]
    if joint:
        log.info("env goals: %d in %d groups of disjoint guards (%s), %d alone",
                 sum(len(g.members) for g in joint), len(joint),
                 ", ".join(str(len(g.members)) for g in joint), len(out) - len(joint))
    return out


def group_nu(backend: Backend, group: GoalGroup, stable: ast.Formula, start: Any, *,
             family: Any = None, bound: Any = None) -> tuple[Any, list[Any]]:
    """``(X*, [X_i for i in group.members])``: the inner fixpoint of ``group`` (see the module
    docstring); for a group of one, the goal's own ``nu X`` and ``[X]``.

    ``start`` must contain every ``X_i`` (as the separate fixpoints' start does).  ``family`` is
    the family of :meth:`~mrsynth.solvers.base.Backend.nu` calls of one goal alone; a joint group
    has a family of its own within it (its stable target differs).  ``bound`` is passed on to
    back ends whose ``nu`` takes it (the iteration may then stop at an iterate inside ``bound``,
    and the ``X_i`` are over-approximations inside ``bound`` as well).
    """
    goals = backend.game.env_goals
    extra = {} if bound is None else {"bound": bound}
    if not group.joint:
        x = backend.nu(stable, ast.neg(goals[group.members[0]]), start, family=family, **extra)
        return x, [x]
    fails = [ast.neg(goals[i]) for i in group.members]
    c = backend.cpre(stable, within=start)
    joint_stable = ast.disj(stable, ast.conj(ast.disj(*fails), InSet(c)))
    # X' & P_i' with the guard's formula: every iterate lies inside the care set already
    joint_guard = ast.disj(*(ast.conj(f, ast.prime(p)) for f, p in zip(fails, group.guards)))
    x = backend.nu(joint_stable, joint_guard, start, family=(family, group.members), **extra)
    return x, [backend.disj(c, backend.conj(x, p)) for p in group.sets]


def group_mu(backend: Backend, group: GoalGroup, stable: ast.Formula, care: Any, reach: Any,
             step: Callable[[], None]) -> list[list[Any]]:
    """The environment's ``mu Xb`` of every goal of a joint ``group``, iterate by iterate.

    The dual of :func:`group_nu`, for the counterstrategy's fixpoint
    (:func:`~mrsynth.solvers.fixpoint.env_winning_region`): with ``S = stable`` (the target all
    env goals share, ``escape & Yb'``) each goal's iterates are

        Xb_i^0 = false,   Xb_i^(m+1) = care & epre( S & (J^e_i | Xb_i^m') ).

    Outside its guard ``P_i`` a goal holds on every step, so there ``Xb_i^m`` is
    ``Q = care & epre(S)`` (``reach``) from ``m = 1`` on, and inside the guards, which are
    disjoint, one ``epre`` serves the whole group:

        W^(m+1) = care & \\/_i P_i & epre( S & \\/_i P_i & (J^e_i | Xb_i^m') ),
        Xb_i^m  = (Q & !P_i) | (W^m & P_i)                   (m >= 1),

    since in a state of ``P_i`` only the ``i``-th disjunct can hold.  Returns, per member in
    the order of ``group.members``, the list of its distinct iterates ``Xb_i^1, Xb_i^2, ...``
    (its last the fixpoint; empty when ``Xb_i^1`` is empty), exactly the lists one ``mu`` per
    goal gives.  ``step()`` is called before every ``epre`` (the caller's monitor and count).
    """
    goals = backend.game.env_goals
    members = group.members
    false = backend.false()
    outside = [backend.conj(reach, backend.neg(p)) for p in group.sets]
    union = false
    for p in group.sets:
        union = backend.disj(union, p)
    within = backend.conj(care, union)
    iterates: list[list[Any]] = [[] for _ in members]
    current = [false for _ in members]
    w = None                                             # W^m; None while m = 0
    while True:
        step()
        parts = []
        for k, i in enumerate(members):
            p = group.guards[k]
            if w is None:
                parts.append(ast.conj(p, goals[i]))
            else:
                nxt = ast.disj(ast.conj(InSet(reach), ast.neg(ast.prime(p))),
                               ast.conj(InSet(w), ast.prime(p)))
                parts.append(ast.conj(p, ast.disj(goals[i], nxt)))
        w_next = backend.conj(within, backend.epre(ast.conj(stable, ast.disj(*parts))))
        if w is not None and backend.equal(w_next, w):
            return iterates
        w = w_next
        for k, p in enumerate(group.sets):
            x = backend.disj(outside[k], backend.conj(w, p))
            if not backend.equal(x, current[k]):
                current[k] = x
                iterates[k].append(x)
