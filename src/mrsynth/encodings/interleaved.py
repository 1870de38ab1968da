"""Interleaved motion (Raman & Kress-Gazit, ICRA 2014; SEMANTICS.md section 2b).

Each robot's motion is split into an *activation*, the system variable ``a_i`` (the region the
robot's motion controller drives it to; ``a_i = c_i`` means stay), and a *completion*, the
environment variable ``c_i`` (the region the robot is sensed in).  The parts the encoding adds
before the user's formulas:

=================  ============  =========================================================
part               section       formula
=================  ============  =========================================================
start              env_init      ``c_i = start_i``
start              sys_init      ``a_i = start_i`` (so ``a_i = c_i``: every robot stays)
completion         env_safety    ``c_i' = c_i | c_i' = a_i``
interleaving       env_safety    ``atmostone(c_1' != c_1, ..., c_n' != c_n)`` (optional)
topology           sys_safety    ``c_i' = r -> a_i' in {r} + neighbours(r)`` for every r
collisions         sys_safety    ``a_i' != a_j'`` and ``a_i' != c_j'`` for i != j (proximity)
fairness           env_liveness  ``c_i' = a_i | a_i' != a_i`` per robot, or
                                 ``a_i = r -> c_i' = r`` per robot and region
=================  ============  =========================================================

Topology is stated over the sensed *next* region ``c_i'``: the paper's printed formula uses the
current region, which lets a robot jump diagonally.  In the user's formulas
``robot.in(r)`` is ``c_robot = r`` and ``robot.heading(r)`` is ``a_robot = r``.

References
----------
V. Raman, H. Kress-Gazit. Synthesis for Multi-Robot Controllers with Interleaved Motion.
ICRA 2014.
"""

from __future__ import annotations

from ..logic import ast
from ..game.game import Game
from ..task.task import Task
from . import common, names
from .options import EncodingOptions

MOTION = "interleaved"


def encode_interleaved(task: Task, options: EncodingOptions) -> Game:
    """The finite-domain GR(1) game of ``task`` under interleaved motion.

    Each robot has a completion variable ``c_i`` (an input) and an activation variable ``a_i``
    (an output); the parts of the table above come first in each section, the task's own
    formulas after them, with ``robot.in(r)`` read as ``c_i = r`` and ``robot.heading(r)`` as
    ``a_i = r``.  ``options`` chooses the interleaving assumption and the fairness goals.

    Raises
    ------
    SpecError
        When the task's formulas do not fit the game (see :func:`common.user_sections`), for
        instance ``robot.heading(r)`` (a system variable here) in env_init.
    """
    robots = task.robot_names
    sensed = {r: names.sensed(r) for r in robots}
    active = {r: names.activation(r) for r in robots}
    inputs, outputs = common.game_variables(task, env_regions=sensed.values(),
                                            sys_regions=active.values())
    env_init = common.at_start(task, sensed)
    sys_init = common.at_start(task, active)

    completion = [ast.disj(common.same(sensed[r], sensed[r], primed_a=True, primed_b=False),
                           common.same(sensed[r], active[r], primed_a=True, primed_b=False))
                  for r in robots]
    env_safety = list(completion)
    if options.at_most_one_completion and len(robots) > 1:
        env_safety.append(ast.AtMostOne(tuple(
            common.differ(sensed[r], sensed[r], primed_a=True, primed_b=False) for r in robots)))

    sys_safety: list[ast.Formula] = []
    for r in robots:
        sys_safety += common.moves_within_neighbourhood(sensed[r], active[r], task,
                                                        now_primed=True, target_primed=True)
    if task.proximity:
        for i, ri in enumerate(robots):
            for rj in robots[i + 1:]:
                sys_safety.append(common.differ(active[ri], active[rj], primed_a=True,
                                                primed_b=True))
        for ri in robots:
            for rj in robots:
                if ri != rj:
                    sys_safety.append(common.differ(active[ri], sensed[rj], primed_a=True,
                                                    primed_b=True))

    if options.fairness == "per-robot":
        env_liveness = [ast.disj(common.same(sensed[r], active[r], primed_a=True, primed_b=False),
                                 common.differ(active[r], active[r], primed_a=True, primed_b=False))
                        for r in robots]
    else:
        env_liveness = [ast.Implies(common.is_region(active[r], k),
                                    common.is_region(sensed[r], k, primed=True))
                        for r in robots for k in range(len(task.workspace.names))]

    generated = {"env_init": env_init, "sys_init": sys_init, "env_safety": env_safety,
                 "sys_safety": sys_safety, "env_liveness": env_liveness}
    regions = {r: {"in": (sensed[r], "env"), "heading": (active[r], "sys")} for r in robots}
    return common.finish(task, MOTION, options, inputs, outputs, generated, regions)
