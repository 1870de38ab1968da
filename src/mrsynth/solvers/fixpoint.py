"""The GR(1) fixpoints, written once over :class:`~mrsynth.solvers.base.Backend`.

System (Piterman, Pnueli, Sa'ar 2006; Bloem et al. 2012), with transition-based goals::

    Z = nu Z. /\\_j mu Y. \\/_i nu X. cpre( (J^s_j & Z') | Y' | (!J^e_i & X') )

Environment (the complement, for counterstrategies)::

    !Z = mu Zb. \\/_j nu Yb. /\\_i mu Xb. epre( (!J^s_j | Zb') & Yb' & (J^e_i | Xb') )

Every iteration runs inside an invariant of the game, its *care set*: the conjunction of the
conjuncts of rho_e and rho_s that read only the next step (range and exactly-one constraints,
topology, collision avoidance), read in the current step.  Every successor considered by a
``cpre`` satisfies it, so the fixpoints inside it are the fixpoints of the whole game restricted
to it; a state outside it (only an initial state can be) is winning exactly when it is in
``cpre(Z')``, and the extension :attr:`Fixpoint.z` adds those states.  Symbolic back ends gain the
most: their sets never have to describe the states that no play visits.

The Z iteration updates Z after each goal (``Z := Z & Y_j``), which keeps every iterate above the
greatest fixpoint and so reaches the same result; the nu X iterations start from the value the
same ``(j, k, i)`` had in the previous Z iteration (slugs' fixed-point recycling), which is sound
because every ``X_{j,k,i}`` only shrinks as Z shrinks.  Without strategy memory (realizability
only) the mu Y iteration takes in each env goal's ``nu X`` at once (``y_update="each-goal"``, a
chaotic iteration to the same least fixpoint), so that the next env goal's ``nu X`` already
targets it.  Env goals whose guards (what must hold now for the goal to fail) are pairwise
disjoint, such as the per-region fairness goals of one robot, are decided in one ``nu X`` per
group (:mod:`~mrsynth.solvers.goal_groups`), with the same sets as one per goal; on the
environment's side in one ``mu Xb`` per group, with the same iterates.

References
----------
N. Piterman, A. Pnueli, Y. Sa'ar. Synthesis of Reactive(1) Designs. VMCAI 2006.
R. Bloem, B. Jobstmann, N. Piterman, A. Pnueli, Y. Sa'ar. Synthesis of Reactive(1) designs.
JCSS 78(3):911-938, 2012.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field
from collections.abc import Sequence
from typing import Any, Callable

from ..logic import ast
from .base import Backend, InSet
from .goal_groups import GoalGroup, env_goal_groups, group_mu, group_nu
from .progress import Monitor, unlimited

log = logging.getLogger(__name__)


@dataclass
class GoalRanks:
    """The mu-iteration of one system goal ``j`` at the fixpoint Z.

    ``y[k]`` is ``Y^{k+1}`` (``Y^0`` is empty), ``x[k][i]`` the ``nu X`` of env goal ``i`` at that rank.
    """

    y: list[Any] = field(default_factory=list)
    x: list[list[Any]] = field(default_factory=list)


@dataclass
class Fixpoint:
    """The system's winning region with the ranks strategy extraction needs.

    ``z`` is the whole winning region, ``z_care`` its part inside the care set (where the ranks
    live), ``care`` the care set.  ``complete`` is false when the iteration was ended early
    because an initial state was lost (``z`` is then an over-approximation, the ranks incomplete).
    """

    z: Any
    goals: list[GoalRanks]
    iterations: dict[str, int]
    z_care: Any = None
    care: Any = None
    complete: bool = True


def _unprime(f: ast.Formula) -> ast.Formula:
    return ast.map_atoms(f, lambda a: type(a)(a.name, False))


def care_formula(game) -> ast.Formula:
    """The invariant every successor satisfies: next-step-only conjuncts of rho_e and rho_s."""
    parts = []

    def collect(f):
        if isinstance(f, ast.And):
            for a in f.args:
                collect(a)
            return
        vs = ast.variables(f)
        if vs and all(primed for _, primed in vs):
            parts.append(_unprime(f))

    for f in game.env_safety + game.sys_safety:
        collect(f)
    return ast.conj(*parts)


#: How the mu Y iteration takes in the nu X of each environment goal (``y_update``).
Y_UPDATES = ("rounds", "each-goal")


def winning_region(backend: Backend, *, recycle: bool = True,
                   lost: Callable[[Any], bool] | None = None,
                   monitor: Monitor | None = None, keep_ranks: bool = True,
                   y_update: str | None = None,
                   env_order: Sequence[int] | None = None,
                   group_goals: bool = True) -> Fixpoint:
    """Compute the system's winning region Z of ``backend``'s game.

    Parameters
    ----------
    backend
        The set representation of the game.
    recycle
        Start every ``nu X`` from its value in the previous Z iteration.
    lost
        Early detection of unrealizability: a test of an over-approximation of Z (a set that
        contains the final Z).  After every Z iteration that shrinks Z, when ``lost`` is true of
        the current Z (with its one-step extension outside the care set) the iteration stops: Z
        only shrinks, so the answer cannot change.  The result then has ``complete=False``; its
        ``z`` still contains the winning region (enough for a counterstrategy), but its ranks are
        not those of the fixpoint (no strategy can be read off them).
    monitor
        Told each (Z iteration, goal, rank, env goal) before its ``nu X``; it may stop the
        computation (:class:`~mrsynth.errors.SynthesisTimeout`).
    keep_ranks
        Keep every rank's ``Y`` and ``X`` sets (what strategy extraction reads).  ``False``:
        realizability only, without strategy memory; the result's ``goals`` are then empty and
        only the sets recycling needs are held.
    y_update
        ``"rounds"``: ``Y := Y | X_1 | ... | X_m`` once all the env goals' ``nu X`` of a rank are
        computed from the same Y (the textbook iteration, slugs' and the paper's).
        ``"each-goal"``: every ``X_i`` joins Y at once, so the next env goal's ``nu X`` already
        targets it (a chaotic iteration of the same monotone operator from below: every iterate
        stays below the least fixpoint, and it stops once ``m`` consecutive env goals add
        nothing, so the fixpoint is the same).  Each step that grows Y is then a rank of its own,
        with one env goal (the others' ``X`` empty), which strategy extraction reads as it reads
        any rank; recycling is keyed by the step.  On the per-region patrols (one env goal per
        robot and region) it needs about a third of the ``nu X`` computations
        (``experiments/results/heuristics.md``), but its finer ranks give strategies several
        times larger (Example 1 interleaved, progress replies, smallest: 1,139 states against
        at most 204).  ``None`` (default): ``"each-goal"`` when ``keep_ranks`` is false
        (realizability only), else ``"rounds"``.
    env_order
        The order of the env goals in each rank (a permutation of their indices; the game's
        order by default).
    group_goals
        Decide env goals with pairwise disjoint guards together, in one inner fixpoint per group
        (:mod:`~mrsynth.solvers.goal_groups`); the ranks (every ``X`` set) are the same as
        without it, only computed with fewer ``nu X``.
    """
    if y_update is None:
        y_update = "rounds" if keep_ranks else "each-goal"
    if y_update not in Y_UPDATES:
        raise ValueError(f"unknown y_update {y_update!r} (choose from {', '.join(Y_UPDATES)})")
    if y_update == "each-goal":
        return _winning_region_each_goal(backend, recycle=recycle, lost=lost, monitor=monitor,
                                         keep_ranks=keep_ranks, env_order=env_order,
                                         group_goals=group_goals)
    monitor = monitor or unlimited()
    game = backend.game
    sys_goals = game.sys_goals
    counts = {"z": 0, "y": 0, "x": 0}
    memo: dict[tuple[int, int, int], Any] = {}
    care = backend.from_formula(care_formula(game))
    groups = _groups(backend, care, env_order, group_goals)
    run = object()      # families of nu calls (see Backend.nu) never span two computations
    z = care
    while True:
        counts["z"] += 1
        changed = False
        goals: list[GoalRanks] = []
        for j, js in enumerate(sys_goals):
            goal_ranks = GoalRanks()
            y = backend.false()
            k = 0
            while True:
                counts["y"] += 1
                y_next = backend.false()
                xs = []
                stable = ast.disj(ast.conj(js, InSet(z)), InSet(y))  # the same for every env goal
                for g, group in enumerate(groups):
                    i = group.members[0]
                    x = memo.get((j, k, g)) if recycle else None
                    if x is None:
                        x = z
                    counts["x"] += 1
                    monitor.check("fixpoint", z=counts["z"], goal=j, rank=k, env_goal=i)
                    x, parts = group_nu(backend, group, stable, x, family=(run, counts["z"], j))
                    xs.extend(zip(group.members, parts))
                    memo[(j, k, g)] = x
                    y_next = backend.disj(y_next, x)
                if backend.equal(y_next, y):
                    break
                y = y_next
                if keep_ranks:
                    goal_ranks.y.append(y)
                    goal_ranks.x.append([x for _, x in sorted(xs, key=lambda p: p[0])])
                k += 1
                if backend.equal(y, z):  # Y cannot grow past Z: the next rank would repeat it
                    break
            if keep_ranks:
                goals.append(goal_ranks)
            if not backend.subset(z, y):
                z = backend.conj(z, y)
                changed = True
        done = _z_iteration_done(backend, z, care, goals, counts, changed, lost)
        if done is not None:
            return done


def _groups(backend: Backend, care, env_order, group_goals: bool) -> list[GoalGroup]:
    """The env goals in the groups the inner fixpoints are computed by, in ``env_order``."""
    if group_goals:
        return env_goal_groups(backend, care, env_order)
    order = range(len(backend.game.env_goals)) if env_order is None else env_order
    return [GoalGroup((i,)) for i in order]


def _z_iteration_done(backend: Backend, z, care, goals: list[GoalRanks], counts: dict,
                      changed: bool, lost) -> Fixpoint | None:
    """The fixpoint when the Z iteration that just ended settles it, else ``None``: Z did not
    change (the winning region, the states outside the care set added), or ``lost`` says an
    initial state is already lost (early unrealizability; ``complete=False``)."""
    log.debug("Z iteration %d done (changed=%s)", counts["z"], changed)
    if changed and lost is None:
        return None
    outside = backend.cpre(InSet(z), within=backend.neg(care))
    whole = backend.disj(z, outside)
    if not changed:
        return Fixpoint(z=whole, goals=goals, iterations=counts, z_care=z, care=care)
    if lost(whole):
        log.info("unrealizable after Z iteration %d: an initial state is lost", counts["z"])
        return Fixpoint(z=whole, goals=goals, iterations=counts, z_care=z, care=care,
                        complete=False)
    return None


def _winning_region_each_goal(backend: Backend, *, recycle: bool, lost, monitor,
                              keep_ranks: bool, env_order, group_goals: bool) -> Fixpoint:
    """:func:`winning_region` with ``y_update="each-goal"`` (see there); a group of env goals
    with disjoint guards (:mod:`~mrsynth.solvers.goal_groups`) is one step."""
    monitor = monitor or unlimited()
    game = backend.game
    sys_goals = game.sys_goals
    env_goals = game.env_goals
    bounded = getattr(backend, "nu_bound", False)
    counts = {"z": 0, "y": 0, "x": 0}
    memo: dict[tuple[int, int], Any] = {}
    care = backend.from_formula(care_formula(game))
    groups = _groups(backend, care, env_order, group_goals)
    m = len(groups)
    run = object()      # families of nu calls (see Backend.nu) never span two computations
    z = care
    while True:
        counts["z"] += 1
        changed = False
        goals: list[GoalRanks] = []
        for j, js in enumerate(sys_goals):
            goal_ranks = GoalRanks()
            y = backend.false()
            step = 0            # steps of this goal's Y iteration (the recycling key)
            idle = 0            # consecutive steps that added nothing
            while idle < m:
                counts["y"] += 1
                group = groups[step % m]     # the game has at least one env goal (true)
                i = group.members[0]
                stable = ast.disj(ast.conj(js, InSet(z)), InSet(y))
                x = memo.get((j, step)) if recycle else None
                if x is None:
                    x = z
                counts["x"] += 1
                monitor.check("fixpoint", z=counts["z"], goal=j, rank=len(goal_ranks.y),
                              env_goal=i)
                # an X inside Y adds nothing: its nu may stop as soon as an iterate is inside Y
                # (an over-approximation of X, which recycling may start from); the steps that
                # grow Y run to the fixpoint
                x, parts = group_nu(backend, group, stable, x, family=(run, counts["z"], j),
                                    bound=y if bounded else None)
                memo[(j, step)] = x
                step += 1
                if backend.subset(x, y):
                    idle += 1
                    continue
                idle = 0
                y = backend.disj(y, x)
                if keep_ranks:
                    mine = dict(zip(group.members, parts))
                    goal_ranks.y.append(y)
                    goal_ranks.x.append([mine.get(e, backend.false())
                                         for e in range(len(env_goals))])
                if backend.equal(y, z):  # Y cannot grow past Z
                    break
            if keep_ranks:
                goals.append(goal_ranks)
            if not backend.subset(z, y):
                z = backend.conj(z, y)
                changed = True
        done = _z_iteration_done(backend, z, care, goals, counts, changed, lost)
        if done is not None:
            return done


@dataclass
class EnvLayer:
    """One layer of the environment's attractor: ``below`` is the union of earlier layers."""

    below: Any
    yb: list[Any]                     # per system goal j: nu Yb
    xb: list[list[list[Any]]]         # per j, per env goal i: the mu Xb iterates


@dataclass
class EnvFixpoint:
    """The environment's winning region (the complement of Z) in layers.

    ``zb`` is the whole region, ``zb_care`` its part inside the care set (where the layers live).
    """

    zb: Any
    layers: list[EnvLayer]
    iterations: dict[str, int]
    zb_care: Any = None


def _env_mu(backend: Backend, je: ast.Formula, escape: ast.Formula, yb: Any, care: Any,
            step: Callable[[], None]) -> list[Any]:
    """The distinct iterates of one env goal's ``mu Xb. care & epre(escape & Yb' & (J^e | Xb'))``
    (the last the fixpoint; none when the first is empty)."""
    xb = backend.false()
    iterates = []
    while True:
        step()
        xb_next = backend.conj(care, backend.epre(ast.conj(escape, InSet(yb),
                                                           ast.disj(je, InSet(xb)))))
        if backend.equal(xb_next, xb):
            return iterates
        xb = xb_next
        iterates.append(xb)


def env_winning_region(backend: Backend, *, monitor: Monitor | None = None,
                       group_goals: bool = True) -> EnvFixpoint:
    """Compute the environment's winning region with the memory a counterstrategy needs.

    ``monitor`` is told each iteration and may stop the computation, as in
    :func:`winning_region`.  ``group_goals``: env goals of pairwise disjoint guards take one
    ``mu Xb`` per group (:func:`~mrsynth.solvers.goal_groups.group_mu`), with the same iterates
    as one per goal; ``False`` takes them one by one.
    """
    monitor = monitor or unlimited()
    game = backend.game
    sys_goals = game.sys_goals
    env_goals = game.env_goals
    counts = {"z": 0, "y": 0, "x": 0}
    care = backend.from_formula(care_formula(game))
    groups = _groups(backend, care, None, group_goals)
    zb = backend.false()
    layers: list[EnvLayer] = []
    while True:
        counts["z"] += 1
        zb_next = zb
        layer = EnvLayer(below=zb, yb=[], xb=[])
        for js in sys_goals:
            escape = ast.disj(ast.neg(js), InSet(zb))
            yb = care
            while True:
                counts["y"] += 1
                yb_next = yb
                xb_all: list[list[Any]] = [[] for _ in env_goals]
                reach = None                  # care & epre(escape & Yb'): joint groups' part
                for group in groups:
                    def step(first=group.members[0]) -> None:
                        counts["x"] += 1
                        monitor.check("env_fixpoint", z=counts["z"], goal=len(layer.yb),
                                      env_goal=first)
                    if group.joint:
                        stable = ast.conj(escape, InSet(yb))
                        if reach is None:
                            step()
                            reach = backend.conj(care, backend.epre(stable))
                        found = group_mu(backend, group, stable, care, reach, step)
                    else:
                        found = [_env_mu(backend, env_goals[group.members[0]], escape, yb, care,
                                         step)]
                    for i, iterates in zip(group.members, found):
                        xb_all[i] = iterates
                        yb_next = backend.conj(yb_next, iterates[-1] if iterates
                                               else backend.false())
                if backend.equal(yb_next, yb):
                    break
                yb = yb_next
            layer.yb.append(yb)
            layer.xb.append(xb_all)
            zb_next = backend.disj(zb_next, yb)
        if backend.equal(zb_next, zb):
            outside = backend.conj(backend.neg(care), backend.epre(InSet(zb)))
            return EnvFixpoint(zb=backend.disj(zb, outside), layers=layers, iterations=counts,
                               zb_care=zb)
        layers.append(layer)
        zb = zb_next
