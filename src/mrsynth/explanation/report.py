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

from ..controller.symbolic_counterstrategy import LazyCounterstrategy
from ..errors import GameTooLargeError, SolverError
from ..game.bits import BitGame
from ..solvers.auto import build, resolve
from ..solvers.fixpoint import winning_region
from ..solvers.registry import DEFAULT_SOLVER
from ..solvers.symbolic_counter_extract import choose_counterstrategy
from ..solvers.symbolic_extract import EXPLICIT_BUDGET
from ..solvers.synthesis import synthesize
from ..verifier import verify
from ..verifier.symbolic_counterstrategy import verify_symbolic_counterstrategy
from .candidates import Candidate, candidates, restrict
from .checks import SpecWarning, warnings
from .core import decide, unrealizable_core
from .kinds import Diagnosis, diagnose
from .repair import Suggestion, suggestions
from .story import Effort, Play, best_play, inputs_text, physics_story, state_text

log = logging.getLogger(__name__)

#: Size limits under which counterstrategies come from the explicit back end (see
#: :func:`counterstrategy`).
EXPLICIT_LIMITS = {"max_states": 50_000, "max_transitions": 1_000_000}


def counterstrategy(bitgame: BitGame, solver: str, options: dict[str, Any] | None = None, *,
                    budget: int = EXPLICIT_BUDGET):
    """The environment's counterstrategy of an unrealizable game, and the back end it came from.

    First its symbolic form (bdd back end, :mod:`mrsynth.solvers.symbolic_counter_extract`):
    past ``budget`` moves of the explicit machine (counted on the BDDs, the budget of
    ``--controller auto``) it is kept symbolic and walked just in time
    (:class:`~mrsynth.controller.symbolic_counterstrategy.LazyCounterstrategy`).  Within it,
    the explicit back end extracts the explicit machine when the game is small enough for it
    (:data:`EXPLICIT_LIMITS`): on the robot games extraction is where the symbolic back ends
    are slowest (minutes for pysat on a two-robot patrol whose fixpoint takes a second).  Larger
    games go to ``solver``.
    """
    symbolic = synthesize(bitgame, "bdd", options=options if solver == "bdd" else None,
                          controller="symbolic", minimize=False).symbolic
    if symbolic is not None:
        moves = choose_counterstrategy(symbolic, budget=budget)
        if moves[0] == "symbolic":
            log.info("counterstrategy kept symbolic: %s", moves[1])
            return LazyCounterstrategy(symbolic), "bdd"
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
        The environment's winning play told step by step (:func:`~.story.best_play`) on the
        whole game (every constraint of the task and the motion model; of the goals, the
        core's), the system trying its best move at each step, and (task files) one sentence
        from acting the same counterstrategy out in the simulator, when it tells the same
        defeat.
    suggestions
        Repairs, best first (:mod:`~mrsynth.explanation.repair`).
    summary
        The play's end: ``kind`` (deadlock or livelock) and the ``goal`` it keeps away.
    play
        The play itself (its states).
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
    suggestions: list[Suggestion] = field(default_factory=list)
    summary: dict[str, Any] = field(default_factory=dict)
    play: Play | None = None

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
            "suggestions": [x.to_json() for x in self.suggestions],
            "summary": dict(self.summary),
            "solver": self.solver,
            "verified": self.verified,
            "stats": dict(self.stats),
        }


def explain(bitgame: BitGame, *, solver: str = DEFAULT_SOLVER,
            options: dict[str, Any] | None = None, simulate: bool = True,
            seed: int = 0, budget: int = EXPLICIT_BUDGET) -> Explanation:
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
    budget
        The most moves of an explicit counterstrategy; past it the story walks the symbolic
        one (see :func:`counterstrategy`).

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
    core = result.core
    # the story's game: every constraint of the task, and only the core's goals, so that the
    # play is about the goal the diagnosis names
    others = [c for k, c in enumerate(cands) if k not in core and c.is_liveness]
    kept = [k for k, c in enumerate(cands) if k in core or not c.is_liveness]
    story_game = restrict(bitgame, others)
    counter, counter_solver = counterstrategy(story_game, solver, options, budget=budget)
    if counter is None:
        raise SolverError("the story's game gave no counterstrategy")
    lazy = isinstance(counter, LazyCounterstrategy)
    report = verify_symbolic_counterstrategy(story_game, counter.symbolic) if lazy else \
        verify(story_game, counter)
    if not report.ok:
        raise SolverError("the story's counterstrategy fails the verifier: "
                          + "; ".join(report.problems[:3]))
    goal_texts = [cands[k].formula or cands[k].group or "" for k in core
                  if cands[k].is_liveness]
    play = best_play(story_game, counter, _effort(story_game, counter, solver, options),
                     goal_texts)
    diagnosis = diagnose(story_game, cands, kept, counter, at=play.node)
    if diagnosis.kind == "livelock":
        diagnosis.goals = [k for k in core if cands[k].is_liveness]
        diagnosis.conflict = [k for k in core if not cands[k].is_liveness]
    story = list(play.lines)
    summary = {"kind": play.kind,
               "goal": goal_texts[play.goal] if play.kind == "livelock" and goal_texts
               and play.goal is not None and play.goal < len(goal_texts) else None}
    if simulate and lazy:
        log.info("no simulated story: the counterstrategy is symbolic (past %d moves)", budget)
    elif simulate:
        sentence = physics_story(story_game, counter, seed=seed)
        if sentence and _agrees(sentence, summary):
            story.append(f"in the simulator: {sentence}")
        elif sentence:
            log.info("simulated story dropped (it does not show the %s): %s", play.kind,
                     sentence)
    t0 = time.perf_counter()
    found, repair_stats = suggestions(bitgame, cands, core, counter, solver=solver,
                                      options=options)
    stuck = state_text(story_game, diagnosis.state) if diagnosis.state is not None else None
    move = inputs_text(story_game, diagnosis.move) if diagnosis.move is not None else None
    stats = {"candidates": len(cands), "oracle_calls": result.calls,
             "reused_answers": result.reused, "oracle_seconds": round(result.seconds, 6),
             "counterstrategy_states": counter.symbolic.count()["nodes"] if lazy else
             len(counter), "counterstrategy_solver": counter_solver,
             "counterstrategy_form": "symbolic" if lazy else "explicit",
             "repair_candidates": repair_stats["candidates"],
             "repair_checks": repair_stats["checked"],
             "repair_skipped": repair_stats["skipped"],
             "repair_seconds": round(time.perf_counter() - t0, 6),
             "seconds": round(time.perf_counter() - start, 6)}
    return Explanation(False, solver, cands, [cands[k] for k in core], diagnosis,
                       stuck, move, story, verified=True, stats=stats, suggestions=found,
                       summary=summary, play=play)


def _effort(game: BitGame, counter, solver: str, options) -> Effort:
    """Distances to the goals and the goal-free winning region, on the explicit game when it is
    small enough, else on ``solver``'s sets."""
    free = restrict(game, (), sys_liveness=())
    try:
        backend = build(game, "explicit", EXPLICIT_LIMITS)[0]
        safe_backend = build(free, "explicit", EXPLICIT_LIMITS)[0]
    except GameTooLargeError:
        backend = build(game, solver, options)[0]
        safe_backend = build(free, solver, options)[0]
    region = winning_region(safe_backend, keep_ranks=False).z
    start = [counter.nodes[n].state for n in counter.initial]
    return Effort(game, backend, start, (safe_backend, region))


def _agrees(sentence: str, summary: dict) -> bool:
    """The simulator's sentence tells the same defeat as the play (kind, and goal)."""
    stuck = "no move its safety allows" in sentence
    if summary["kind"] == "deadlock":
        return stuck
    return not stuck and "never met" in sentence and (summary["goal"] is None
                                                       or summary["goal"] in sentence)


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
        lines.append("the environment's winning play, the system trying its best:")
        lines += [f"  {s}" for s in e.story]
    adds = [x for x in e.suggestions if x.action == "add"]
    if adds:
        lines.append(f"to assume (each makes the task realizable; weakest first, by the "
                     f"environment transitions it excludes):")
        lines += [f"  {x.text(file)}" for x in adds]
    others = [x for x in e.suggestions if x.action != "add"]
    if others:
        lines.append("or on the system's side:" if adds else "to change (each makes the task "
                     "realizable):")
        lines += [f"  {x.text(file)}" for x in others]
    return lines
