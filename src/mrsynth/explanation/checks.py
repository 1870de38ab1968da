"""Warnings for realizable specifications that are wrong all the same.

* An unsatisfiable assumption: the environment's initial condition, its safety (no move in any
  state) or one of its liveness goals together with its safety.  Any guarantee is then
  realizable, vacuously.  The lines are a minimal SAT core (:mod:`mrsynth.explanation.sat`).
* Assumptions the system can force the environment to break (the specification is not
  well-separated, Maoz & Ringert 2016): the game whose only system goal is ``false`` is
  realizable, so a controller may win by making the environment violate its assumptions rather
  than by meeting its goals.  The lines are a minimal set of assumptions the system can still
  force a violation of (deletion or delta debugging, :func:`mrsynth.explanation.core.minimise`).
* Vacuous goals: a system goal that every step allowed by the safety lines meets, or a goal
  ``a -> b`` that the system can meet by keeping ``a`` false (the game with the goal replaced by
  ``!a`` is realizable).

References
----------
S. Maoz, J. O. Ringert. On well-separation of GR(1) specifications. FSE 2016.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any, Sequence

from ..game.bits import BitGame
from ..logic import ast
from ..solvers.registry import DEFAULT_SOLVER
from .candidates import Candidate, candidates, restrict
from .core import MonotoneOracle, decide, minimise
from .sat import LineConflict


@dataclass
class SpecWarning:
    """One warning: a short kind, the sentence, and the lines it is about."""

    kind: str
    message: str
    lines: list[Candidate] = field(default_factory=list)

    def to_json(self) -> dict[str, Any]:
        return {"kind": self.kind, "message": self.message,
                "lines": [c.to_json() for c in self.lines]}


def _unsatisfiable(bitgame: BitGame, soft: Sequence[Candidate], hard_parts: Sequence[str]
                   ) -> list[Candidate] | None:
    """A minimal set of ``soft`` lines unsatisfiable with every formula of ``hard_parts`` that
    belongs to no candidate in ``soft``; ``None`` when they are satisfiable together."""
    game = bitgame.game
    owned = {slot for c in soft for slot in c.slots}
    solver = LineConflict(bitgame)
    try:
        for part in hard_parts:
            for k, f in enumerate(getattr(game, part)):
                if (part, k) not in owned:
                    solver.hard(f)
        selectors = {solver.soft([getattr(game, p)[k] for p, k in c.slots]): c for c in soft}
        found = solver.minimal_core(list(selectors), [])
    finally:
        solver.close()
    return None if found is None else [selectors[s] for s in found]


def assumption_warnings(bitgame: BitGame, env: Sequence[Candidate]) -> list[SpecWarning]:
    """Unsatisfiable environment initial condition, safety, or liveness (with the safety)."""
    out = []
    init = [c for c in env if c.part == "env_init"]
    safety = [c for c in env if c.part == "env_safety"]
    lines = _unsatisfiable(bitgame, init, ["env_init"])
    if lines is not None:
        out.append(SpecWarning(
            "unsatisfiable-assumption", "the environment's initial condition is unsatisfiable, "
            "so every guarantee is realizable, vacuously", lines))
    lines = _unsatisfiable(bitgame, safety, ["env_safety"])
    if lines is not None:
        out.append(SpecWarning(
            "unsatisfiable-assumption", "the environment's safety allows it no move in any "
            "state, so every guarantee is realizable, vacuously", lines))
        return out
    for goal in (c for c in env if c.part == "env_liveness"):
        lines = _unsatisfiable(bitgame, safety + [goal], ["env_safety"])
        if lines is not None and goal in lines:
            out.append(SpecWarning(
                "unsatisfiable-assumption", f"the environment can never meet its liveness "
                f"assumption {goal.formula or goal.group}, so every guarantee is realizable, "
                "vacuously", lines))
    return out


def separation_warning(bitgame: BitGame, env: Sequence[Candidate], *, solver: str,
                       options: dict[str, Any] | None = None) -> SpecWarning | None:
    """A warning when the system can force the environment to violate its assumptions."""
    def forces(keep: frozenset[int]) -> bool:
        dropped = [c for k, c in enumerate(env) if k not in keep]
        return decide(restrict(bitgame, dropped, sys_liveness=(ast.FALSE,)), solver, options)

    oracle = MonotoneOracle(forces)
    if not oracle(frozenset(range(len(env)))):
        return None
    lines = [env[k] for k in sorted(minimise(range(len(env)), oracle))]
    return SpecWarning(
        "not-well-separated", "the system can force the environment to break its assumptions, "
        "so a controller may win by doing so instead of meeting its goals", lines)


def vacuity_warnings(bitgame: BitGame, sys: Sequence[Candidate], *, solver: str,
                     options: dict[str, Any] | None = None) -> list[SpecWarning]:
    """System goals met by every allowed step, or met by keeping their premise false."""
    out = []
    game = bitgame.game
    for goal in (c for c in sys if c.part == "sys_liveness"):
        (_, index), = goal.slots
        formula = game.sys_liveness[index]
        sat = LineConflict(bitgame)
        try:
            for f in game.env_safety + game.sys_safety:
                sat.hard(f)
            met_always = sat.minimal_core([sat.soft([ast.neg(formula)])], []) is not None
        finally:
            sat.close()
        if met_always:
            out.append(SpecWarning("vacuous-goal", f"the goal {goal.formula} is met by every "
                                   "step the safety lines allow", [goal]))
            continue
        if isinstance(formula, ast.Implies):
            goals = list(game.sys_liveness)
            goals[index] = ast.neg(formula.left)
            if decide(restrict(bitgame, (), sys_liveness=tuple(goals)), solver, options):
                out.append(SpecWarning(
                    "vacuous-goal", f"the system can meet the goal {goal.formula} by keeping its "
                    "premise false: the goal need never see its conclusion", [goal]))
    return out


def warnings(bitgame: BitGame, *, solver: str = DEFAULT_SOLVER,
             options: dict[str, Any] | None = None) -> list[SpecWarning]:
    """Every warning for ``bitgame`` (meant for a realizable one)."""
    env = candidates(bitgame, "env")
    out = assumption_warnings(bitgame, env)
    if out:  # every goal is vacuous then; the assumptions are what to fix
        return out
    sep = separation_warning(bitgame, env, solver=solver, options=options)
    if sep is not None:
        out.append(sep)
    return out + vacuity_warnings(bitgame, candidates(bitgame, "sys"), solver=solver,
                                  options=options)


#: ``synth`` names the assumptions the system can force broken when there are at most this many
#: (deletion: one realizability check each); with more it only says that it can.
SYNTH_SEPARATION_LINES = 8


def synth_warnings(bitgame: BitGame, *, solver: str = DEFAULT_SOLVER,
                   options: dict[str, Any] | None = None) -> tuple[list[SpecWarning], float]:
    """The warnings ``mrsynth synth`` gives with a REALIZABLE answer, and the seconds they took.

    Only the two that make the answer hollow: an unsatisfiable assumption (SAT checks, no
    fixpoint) and assumptions the system can force the environment to break (one fixpoint of the
    game whose only goal is ``false``, and, with at most :data:`SYNTH_SEPARATION_LINES`
    assumptions, one per assumption to name them).
    """
    start = time.perf_counter()
    env = candidates(bitgame, "env")
    out = assumption_warnings(bitgame, env)
    if not out:
        if decide(restrict(bitgame, (), sys_liveness=(ast.FALSE,)), solver, options):
            if len(env) <= SYNTH_SEPARATION_LINES:
                sep = separation_warning(bitgame, env, solver=solver, options=options)
                if sep is not None:
                    out.append(sep)
            else:
                out.append(SpecWarning(
                    "not-well-separated", "the system can force the environment to break its "
                    "assumptions, so a controller may win by doing so instead of meeting its "
                    "goals (mrsynth explain names the lines)"))
    return out, time.perf_counter() - start
