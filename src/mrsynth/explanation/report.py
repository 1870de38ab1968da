"""An explanation of one game: realizability, then the core, its kind and story, or warnings.

With the paper's Example 2, one robot at a time::

    game = load_bitgame("examples/example2.yaml", LoadOptions(motion="one-at-a-time"))
    e = explain(game)
    e.realizable, e.kind   # (False, 'livelock')
    [c.group or c.formula for c in e.core]
    # ['one robot at a time', "robot1.glass' -> robot1.heading(r2)'",
    #  "!robot1.glass' -> robot1.heading(r1)'", 'robot2.in(r4)']
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field
from typing import Any

from ..errors import GameTooLargeError, SolverError
from ..game.bits import BitGame
from ..solvers.auto import resolve
from ..solvers.registry import DEFAULT_SOLVER
from ..solvers.synthesis import synthesize
from ..verifier import verify
from .candidates import Candidate, candidates, restrict
from .checks import SpecWarning, warnings
from .core import decide, unrealizable_core
from .kinds import Diagnosis, diagnose
from .story import inputs_text, physics_story, play_lines, state_text

log = logging.getLogger(__name__)

#: Size limits under which counterstrategies come from the explicit back end (see
#: :func:`counterstrategy`).
EXPLICIT_LIMITS = {"max_states": 50_000, "max_transitions": 1_000_000}


def counterstrategy(bitgame: BitGame, solver: str, options: dict[str, Any] | None = None):
    """The environment's counterstrategy of an unrealizable game, and the back end it came from.

    The explicit back end extracts it when the game is small enough for it
    (:data:`EXPLICIT_LIMITS`): on the robot games extraction is where the symbolic back ends
    are slowest (minutes for pysat on a two-robot patrol whose fixpoint takes a second).  Larger
    games go to ``solver``.
    """
    if solver != "explicit":
        try:
            return synthesize(bitgame, "explicit", strategy=False,
                              options=EXPLICIT_LIMITS).counterstrategy, "explicit"
        except GameTooLargeError as err:
            log.info("counterstrategy from %s: %s", solver, err)
    return synthesize(bitgame, solver, strategy=False, options=options).counterstrategy, solver


@dataclass
class Explanation:
    """What ``mrsynth explain`` says about a game.

    Attributes
    ----------
    realizable
        The answer for the whole game.
    candidates
        The system's lines and generated groups (unrealizable games).
    core
        The unrealizable core: a subset of ``candidates``, each of which is needed.
    diagnosis
        Deadlock or livelock, with the conflicting lines and the stuck state.
    story
        The counterstrategy of the core game told step by step, and (task files) one sentence
        from acting the whole game's counterstrategy out in the simulator.
    warnings
        For realizable games: what is wrong all the same.
    stats
        Oracle calls, reused answers, seconds.
    """

    realizable: bool
    solver: str
    candidates: tuple[Candidate, ...] = ()
    core: list[Candidate] = field(default_factory=list)
    diagnosis: Diagnosis | None = None
    stuck: str | None = None
    env_move: str | None = None
    story: list[str] = field(default_factory=list)
    warnings: list[SpecWarning] = field(default_factory=list)
    verified: bool | None = None
    stats: dict[str, Any] = field(default_factory=dict)

    @property
    def kind(self) -> str | None:
        return self.diagnosis.kind if self.diagnosis is not None else None

    def _lines(self, indices) -> list[dict[str, Any]]:
        return [self.candidates[k].to_json() for k in indices]

    def to_json(self) -> dict[str, Any]:
        """The JSON object of ``mrsynth explain --json``."""
        d = self.diagnosis
        return {
            "realizable": self.realizable,
            "kind": self.kind,
            "core": [c.to_json() for c in self.core],
            "conflict": self._lines(d.conflict) if d else [],
            "goals": self._lines(d.goals) if d else [],
            "stuck_state": self.stuck,
            "environment_move": self.env_move,
            "story": list(self.story),
            "warnings": [w.to_json() for w in self.warnings],
            "solver": self.solver,
            "verified": self.verified,
            "stats": dict(self.stats),
        }


def explain(bitgame: BitGame, *, solver: str = DEFAULT_SOLVER,
            options: dict[str, Any] | None = None, simulate: bool = True,
            seed: int = 0) -> Explanation:
    """Explain ``bitgame``: its unrealizable core, kind and story, or its warnings.

    Parameters
    ----------
    bitgame
        The game (from :func:`mrsynth.spec.loading.load_bitgame`, so that lines can be named).
    solver, options
        The back end of every realizability question, and its options.
    simulate
        Also act the counterstrategy out in the simulator (task files only) for the story.
    seed
        The seed of that run.

    Raises
    ------
    SolverError
        When the back end cannot solve the game, or a counterstrategy fails the verifier.
    """

    start = time.perf_counter()
    solver, _ = resolve(bitgame, solver)
    if decide(bitgame, solver, options):
        found = warnings(bitgame, solver=solver, options=options)
        return Explanation(True, solver, warnings=found,
                           stats={"seconds": round(time.perf_counter() - start, 6)})
    cands = candidates(bitgame, "sys")
    result = unrealizable_core(bitgame, cands, solver=solver, options=options)
    core_game = restrict(bitgame, [c for k, c in enumerate(cands) if k not in result.core])
    counter, counter_solver = counterstrategy(core_game, solver, options)
    if counter is None:
        raise SolverError("the core game gave no counterstrategy")
    report = verify(core_game, counter)
    if not report.ok:
        raise SolverError("the core's counterstrategy fails the verifier: "
                          + "; ".join(report.problems[:3]))
    diagnosis = diagnose(core_game, cands, result.core, counter)
    story = play_lines(core_game, counter)
    if simulate:
        whole, _ = counterstrategy(bitgame, solver, options)
        sentence = None
        if whole is not None and verify(bitgame, whole).ok:
            sentence = physics_story(bitgame, whole, seed=seed)
        elif whole is not None:
            log.warning("the counterstrategy of the whole game fails the verifier: no story")
        if sentence:
            story.append(f"in the simulator: {sentence}")
    stuck = state_text(core_game, diagnosis.state) if diagnosis.state is not None else None
    move = inputs_text(core_game, diagnosis.move) if diagnosis.move is not None else None
    stats = {"candidates": len(cands), "oracle_calls": result.calls,
             "reused_answers": result.reused, "oracle_seconds": round(result.seconds, 6),
             "counterstrategy_states": len(counter), "counterstrategy_solver": counter_solver,
             "seconds": round(time.perf_counter() - start, 6)}
    return Explanation(False, solver, cands, [cands[k] for k in result.core], diagnosis,
                       stuck, move, story, verified=True, stats=stats)


def text_lines(e: Explanation, file: str | None = None) -> list[str]:
    """The text ``mrsynth explain`` prints."""
    if e.realizable:
        lines = ["REALIZABLE"]
        if not e.warnings:
            lines.append("no warnings")
        for w in e.warnings:
            lines.append(f"warning: {w.message}:")
            lines += [f"  {c.label(file)}" for c in w.lines]
        return lines
    d = e.diagnosis
    n = len(e.core)
    lines = ["UNREALIZABLE",
             f"unrealizable core: {n} of {len(e.candidates)} guarantees; the task is realizable "
             "without any one of them:"]
    lines += [f"  {c.label(file)}" for c in e.core]
    if d is not None and d.kind == "livelock":
        goals = ", ".join(e.candidates[k].formula for k in d.goals)
        lines.append(f"livelock: the environment can keep the goal{'s' * (len(d.goals) > 1)} "
                     f"{goals} from ever being met; the lines that keep "
                     f"{'them' if len(d.goals) > 1 else 'it'} away:")
        lines += [f"  {e.candidates[k].label(file)}" for k in d.conflict]
        if e.stuck:
            lines.append(f"a state the play keeps returning to: {e.stuck}")
    elif d is not None:
        where = "no start" if d.initial else "no move"
        lines.append(f"deadlock: the environment can drive the system into a state where its "
                     f"{'initial condition' if d.initial else 'safety'} allows {where}; the "
                     "lines that conflict there:")
        lines += [f"  {e.candidates[k].label(file)}" for k in d.conflict]
        if e.stuck:
            lines.append(f"stuck in: {e.stuck}")
        if e.env_move:
            lines.append(f"after the environment's move to: {e.env_move}")
    if e.story:
        lines.append("the environment's winning play (on the core):")
        lines += [f"  {s}" for s in e.story]
    return lines
