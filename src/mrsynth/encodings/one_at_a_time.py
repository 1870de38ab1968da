"""One robot at a time (Kress-Gazit et al., CASE 2008; SEMANTICS.md section 2a).

Motion is instantaneous: the system variable ``loc_i`` is the region robot i is in, and at most
one robot changes region per step.  The parts the encoding adds before the user's formulas:

=============  ===========  =================================================
part           section      formula
=============  ===========  =================================================
start          sys_init     ``loc_i = start_i``
topology       sys_safety   ``loc_i = r -> loc_i' in {r} + neighbours(r)``
one at a time  sys_safety   ``atmostone(loc_1' != loc_1, ..., loc_n' != loc_n)``
collisions     sys_safety   ``loc_i' != loc_j'`` for i < j (proximity)
=============  ===========  =================================================

In the user's formulas ``robot.in(r)`` and ``robot.heading(r)`` both mean ``loc_robot = r``.
The options ``at_most_one_completion`` and ``fairness`` of interleaved motion do not apply.

References
----------
The one-robot-at-a-time restriction the ICRA 2014 paper relaxes (its reference [11]; "Kress-Gazit
et al., CASE 2008" in SEMANTICS.md section 2a).
"""

from __future__ import annotations

from ..logic import ast
from ..game.game import Game
from ..task.task import Task
from . import common, names
from .options import EncodingOptions

MOTION = "one-at-a-time"


def encode_one_at_a_time(task: Task, options: EncodingOptions) -> Game:
    """The finite-domain GR(1) game of ``task`` with one robot moving at a time.

    Each robot has one location variable ``loc_i``, an output; the parts of the table above
    come first in each section, the task's own formulas after them, with both ``robot.in(r)``
    and ``robot.heading(r)`` read as ``loc_i = r`` (so they may not be primed in env_safety).

    Raises
    ------
    TemporalFormError
        When a region proposition stands where the environment's formulas may not mention a
        system variable: in env_init, or primed in env_safety.
    SpecError
        When the task's formulas do not fit the game otherwise (see
        :func:`common.user_sections`).
    """
    robots = task.robot_names
    loc = {r: names.location(r) for r in robots}
    inputs, outputs = common.game_variables(task, env_regions=(), sys_regions=loc.values())
    sys_init = common.at_start(task, loc)
    sys_safety: list[ast.Formula] = []
    for r in robots:
        sys_safety += common.moves_within_neighbourhood(loc[r], loc[r], task, now_primed=False,
                                                        target_primed=True)
    if len(robots) > 1:
        sys_safety.append(ast.AtMostOne(tuple(
            common.differ(loc[r], loc[r], primed_a=True, primed_b=False) for r in robots)))
    if task.proximity:
        for i, ri in enumerate(robots):
            for rj in robots[i + 1:]:
                sys_safety.append(common.differ(loc[ri], loc[rj], primed_a=True, primed_b=True))

    generated = {"sys_init": sys_init, "sys_safety": sys_safety}
    regions = {r: {"in": (loc[r], "sys"), "heading": (loc[r], "sys")} for r in robots}
    return common.finish(task, MOTION, options, inputs, outputs, generated, regions)
