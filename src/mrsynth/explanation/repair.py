"""Repairs of an unrealizable specification: the line to add, or the guarantee to give up.

Environment side (assumption repair).  Candidate assumptions come from two sources:

* *templates* the motion model suggests, over the task's own propositions: a sensor keeps its
  value (or stays on, or stays off) while a robot is on its way to a region (interleaved
  motion, where the environment may change a sensor while a motion is under way) or while a
  robot is in a region (one robot at a time); a motion completes before a sensor changes; a
  sensor is eventually on, eventually off, or eventually keeps its value (liveness); a sensor
  never changes.  Games that are no task (slugs files) get the same sensor templates over
  their inputs;
* the *counterstrategy* (Alur, Moarref, Topcu 2013; Li, Dworkin, Seshia 2011): the moves the
  environment's winning play relies on, each forbidden in the state it is made from (the
  whole state, or the environment's part of it).

Each candidate is written in the file's names (``robot1.door``, ``robot1.heading(r3)``;
never the bits), parsed back with the task file's formula parser (so it parses when pasted),
and added to the task, which is encoded again exactly as the file would be.  A candidate is
kept when the fixpoint says the task is realizable with it and the system cannot win by
forcing the environment to break its assumptions (the game whose only goal is ``false`` stays
unrealizable, Maoz & Ringert 2016): an assumption that the environment can always keep.

*Weakest first*: a candidate is measured by the environment transitions it excludes, the
number of pairs (state, environment move) allowed by the game's environment safety, within
the care set of the game (:func:`mrsynth.solvers.fixpoint.care_formula`), that the new line
forbids; for a liveness line, the pairs where its formula is false (the transitions the
environment may no longer take forever).  The count is exact, on BDDs (``dd.cudd``).
Candidates are checked in that order, until :data:`MAX_SUGGESTIONS` are kept.  A safety
candidate that every move of the environment's counterstrategy obeys needs no fixpoint: the
same counterstrategy still wins with it assumed, so it cannot repair the task.

System side: each line of the unrealizable core whose removal from the whole task makes it
realizable (``drop``), and, for the motion group "one robot at a time", the interleaved motion
model when the task is realizable under it.

References
----------
R. Alur, S. Moarref, U. Topcu. Counter-strategy guided refinement of GR(1) temporal logic
specifications. FMCAD 2013.
W. Li, L. Dworkin, S. A. Seshia. Mining assumptions for synthesis. MEMOCODE 2011.
S. Maoz, J. O. Ringert, R. Shalom. Symbolic repairs for GR(1) specifications. ICSE 2019.
S. Maoz, J. O. Ringert. On well-separation of GR(1) specifications. FSE 2016.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, replace
from typing import Any, Iterable, Sequence

from ..controller.strategy import Strategy
from ..encodings import encode
from ..errors import MrsynthError
from ..game.bits import BitGame, bit_blast
from ..interop.structuredslugs_writer import to_structuredslugs
from ..logic import ast
from ..logic.formula import parse_formula
from ..solvers.auto import build
from ..solvers.fixpoint import care_formula
from ..task.task import Task
from .candidates import Candidate, restrict
from .core import decide

log = logging.getLogger(__name__)

#: The most assumption suggestions kept, and the most system-side options.
MAX_SUGGESTIONS = 5
MAX_SYSTEM_OPTIONS = 3
#: The most candidate assumptions checked with the fixpoint.
MAX_CHECKS = 60
#: Counterstrategy nodes whose moves become candidates (breadth first from the start).
MINED_NODES = 12
#: Regions per robot up to which the "motion completes first" template is written out.
COMPLETION_TEMPLATE_REGIONS = 8

ENV_SECTIONS = ("env_safety", "env_liveness")
#: The sections of a slugs file the assumption sections are.
SLUGS_SECTIONS = {"env_safety": "[ENV_TRANS]", "env_liveness": "[ENV_LIVENESS]"}


@dataclass
class Suggestion:
    """One repair.

    Attributes
    ----------
    section
        The file's section the line goes to (``env_safety``, ``env_liveness``), the section of
        the line to drop, or ``motion`` for a motion-model option.
    formula
        The line as it is written in the file (or the command-line option).
    action
        ``add`` (an assumption), ``drop`` (a guarantee) or ``option``.
    why
        What the line says, in words.
    origin
        ``template``, ``counterstrategy`` or ``core``.
    excluded
        ``add``: the environment transitions it excludes (the measure of strength, see the
        module); ``None`` otherwise.
    line
        ``drop``: the line of the file.
    file_section
        For a slugs file, the file's section (``[ENV_TRANS]``, ``[ENV_LIVENESS]``).
    """

    section: str
    formula: str
    action: str = "add"
    why: str = ""
    origin: str = "template"
    excluded: float | None = None
    line: int | None = None
    file_section: str | None = None

    def to_json(self) -> dict[str, Any]:
        out = {"section": self.section, "formula": self.formula, "action": self.action,
               "why": self.why, "origin": self.origin}
        if self.excluded is not None:
            out["excluded_transitions"] = self.excluded
        if self.line is not None:
            out["line"] = self.line
        if self.file_section is not None:
            out["file_section"] = self.file_section
        return out

    def text(self, file: str | None = None) -> str:
        """One line: ``env_safety: - "formula"  (why; excludes n transitions)``."""
        if self.action == "add":
            note = f"{self.why}; excludes {_number(self.excluded)} environment transitions" \
                if self.excluded is not None else self.why
            if self.file_section is not None:
                return f"{self.file_section} {self.formula}    # {note}"
            return f"{self.section}: - {yaml_item(self.formula)}    # {note}"
        if self.action == "drop":
            where = ":".join(str(p) for p in (file, self.line) if p is not None)
            return f"or drop {where + ' ' if where else ''}{self.section}: {self.formula}"
        return f"or {self.formula} ({self.why})"


def yaml_item(formula: str) -> str:
    """``formula`` as a YAML list item's value, quoted (a formula may start with ``!``)."""
    return '"' + formula.replace("\\", "\\\\").replace('"', '\\"') + '"'


def _number(x: float | None) -> str:
    if x is None:
        return "?"
    return str(int(x)) if float(x).is_integer() else f"{x:.2f}"


# ----------------------------------------------------------------------------- adding a line


def _task(bitgame: BitGame) -> Task | None:
    task = bitgame.source.meta.get("task")
    return task if isinstance(task, Task) else None


def with_line(bitgame: BitGame, section: str, formula: ast.Formula) -> BitGame:
    """``bitgame``'s specification with ``formula`` appended to ``section``, built again as the
    file would be (a task: encoded with the same motion and options)."""
    src = bitgame.source
    task = _task(bitgame)
    if task is not None:
        new = replace(task, **{section: tuple(getattr(task, section)) + (formula,)})
        game = encode(new, src.meta.get("motion", "interleaved"), src.meta.get("options"))
        game = replace(game, init_semantics=src.init_semantics)
    else:
        game = replace(src, **{section: tuple(getattr(src, section)) + (formula,)}).validate()
    out = bit_blast(game, bitgame.encoding)
    out.meta.update(bitgame.meta)
    return out


def with_motion(bitgame: BitGame, motion: str) -> BitGame | None:
    """A task's game under another motion model (``None`` for a game that is no task)."""
    task = _task(bitgame)
    if task is None:
        return None
    game = encode(task, motion, bitgame.source.meta.get("options"))
    game = replace(game, init_semantics=bitgame.source.init_semantics)
    return bit_blast(game, bitgame.encoding)


# ----------------------------------------------------------------------------- names


def _region_props(bitgame: BitGame) -> dict[str, tuple[str, str]]:
    """Region variable -> (robot, ``in`` or ``heading``), as the task's propositions read it."""
    out: dict[str, tuple[str, str]] = {}
    for robot, roles in bitgame.source.meta.get("region_variables", {}).items():
        for role in ("in", "heading"):
            if role in roles:
                out.setdefault(roles[role], (robot, role))
    return out


def _boolean_props(bitgame: BitGame) -> dict[str, tuple[str, str]]:
    task = _task(bitgame)
    out: dict[str, tuple[str, str]] = {}
    if task is not None:
        for r in task.robots:
            for p in (*r.sensors, *r.actions):
                out[f"{r.name}_{p}"] = (r.name, p)
    return out


def _literal(bitgame: BitGame, name: str, value: Any, primed: bool) -> ast.Formula | None:
    """``variable = value`` in the file's names (``None`` when it cannot be said there)."""
    regions, booleans = _region_props(bitgame), _boolean_props(bitgame)
    if _task(bitgame) is not None:
        if name in regions:
            robot, role = regions[name]
            return ast.Prop(robot, role, str(value), primed)
        if name in booleans:
            robot, prop = booleans[name]
            atom = ast.Prop(robot, prop, None, primed)
            return atom if value else ast.neg(atom)
        return None
    var = next(v for v in bitgame.source.variables if v.name == name)
    if var.is_bool:
        return ast.Var(name, primed) if value else ast.neg(ast.Var(name, primed))
    if value is None:
        return None
    index = var.domain.index_of(value) if isinstance(value, str) else value
    return ast.Compare("=", ast.IntVar(name, primed), ast.IntConst(int(index)))


def _cube(bitgame: BitGame, values: dict[str, Any], names: Iterable[str], primed: bool
          ) -> ast.Formula | None:
    lits = []
    for n in names:
        lit = _literal(bitgame, n, values.get(n), primed)
        if lit is None:
            return None
        lits.append(lit)
    return ast.conj(*lits)


# ----------------------------------------------------------------------------- candidates


@dataclass(frozen=True)
class _Candidate:
    section: str
    formula: ast.Formula
    why: str
    origin: str


def _sensors(bitgame: BitGame) -> list[ast.Formula]:
    """The environment's Boolean propositions (a task's sensors, a game's Boolean inputs)."""
    task = _task(bitgame)
    if task is not None:
        return [ast.Prop(r.name, s) for r in task.robots for s in r.sensors]
    return [ast.Var(v.name) for v in bitgame.source.inputs if v.is_bool]


def _primed(f: ast.Formula) -> ast.Formula:
    return ast.prime(f)


def _text(f: ast.Formula) -> str:
    return ast.to_text(f)


def template_candidates(bitgame: BitGame) -> list[_Candidate]:
    """The templates the motion model suggests, over the file's propositions."""
    out: list[_Candidate] = []
    task = _task(bitgame)
    motion = bitgame.source.meta.get("motion")
    sensors = _sensors(bitgame)
    for s in sensors:
        name = _text(s)
        keep = ast.iff(_primed(s), s)
        if task is not None:
            for robot in task.robots:
                regions = list(task.workspace.names)
                if motion == "interleaved":
                    ways = []
                    for g in regions:
                        away = ast.conj(ast.Prop(robot.name, "heading", g),
                                        ast.neg(ast.Prop(robot.name, "in", g)))
                        ways.append(away)
                        where = f"while {robot.name} is on its way to {g}"
                        out.append(_Candidate("env_safety", ast.implies(away, keep),
                                              f"{name} keeps its value {where}", "template"))
                        out.append(_Candidate("env_safety", ast.implies(ast.conj(away, s),
                                                                        _primed(s)),
                                              f"{name} stays on {where}", "template"))
                        out.append(_Candidate("env_safety", ast.implies(
                            ast.conj(away, ast.neg(s)), ast.neg(_primed(s))),
                            f"{name} stays off {where}", "template"))
                    if len(regions) <= COMPLETION_TEMPLATE_REGIONS:
                        out.append(_Candidate(
                            "env_safety", ast.implies(ast.disj(*ways), keep),
                            f"{robot.name}'s motion completes before {name} changes",
                            "template"))
                else:
                    for g in regions:
                        here = ast.Prop(robot.name, "in", g)
                        where = f"while {robot.name} is in {g}"
                        out.append(_Candidate("env_safety", ast.implies(here, keep),
                                              f"{name} keeps its value {where}", "template"))
                        out.append(_Candidate("env_safety", ast.implies(ast.conj(here, s),
                                                                        _primed(s)),
                                              f"{name} stays on {where}", "template"))
                        out.append(_Candidate("env_safety", ast.implies(
                            ast.conj(here, ast.neg(s)), ast.neg(_primed(s))),
                            f"{name} stays off {where}", "template"))
        out.append(_Candidate("env_liveness", s, f"{name} is on infinitely often", "template"))
        out.append(_Candidate("env_liveness", ast.neg(s), f"{name} is off infinitely often",
                              "template"))
        out.append(_Candidate("env_liveness", keep,
                              f"infinitely often {name} keeps its value for a step", "template"))
        out.append(_Candidate("env_safety", keep, f"{name} never changes", "template"))
        out.append(_Candidate("env_safety", ast.neg(_primed(s)), f"{name} is always off",
                              "template"))
        out.append(_Candidate("env_safety", _primed(s), f"{name} is always on", "template"))
    return out


def mined_candidates(bitgame: BitGame, counter: Strategy | None) -> list[_Candidate]:
    """The environment's moves in the counterstrategy, each forbidden where it is made."""
    if counter is None or not counter.initial:
        return []
    inputs = [v.name for v in bitgame.source.inputs]
    every = [v.name for v in bitgame.source.variables]
    out: list[_Candidate] = []
    seen: set[tuple[int, ...]] = set()
    order = list(counter.initial)
    visited = set(order)
    k = 0
    dead = counter.meta.get("dead_end_moves", {})
    while k < len(order) and k < MINED_NODES:
        node = counter.nodes[order[k]]
        k += 1
        now = bitgame.decode_state(node.state)
        moves = []
        if node.successors:
            nxt = counter.nodes[node.successors[0]]
            moves.append(tuple(nxt.state[:len(bitgame.input_bits)]))
            for s in node.successors:
                if s not in visited:
                    visited.add(s)
                    order.append(s)
        move = dead.get(node.id, dead.get(str(node.id)))
        if move is not None:
            moves.append(tuple(move))
        for x in moves:
            key = tuple(node.state) + (2,) + x
            if key in seen:
                continue
            seen.add(key)
            then = bitgame.decode_state(tuple(x) + (0,) * len(bitgame.output_bits))
            changed = [n for n in inputs if then.get(n) != now.get(n)]
            if not changed:
                continue
            step = _cube(bitgame, then, changed, True)
            for names, what in ((inputs, "the environment's part of the state"),
                                (every, "the state")):
                here = _cube(bitgame, now, names, False)
                if here is None or step is None:
                    continue
                out.append(_Candidate("env_safety", ast.implies(here, ast.neg(step)),
                                      f"the environment never makes the move its winning play "
                                      f"relies on from {what}", "counterstrategy"))
    return out


# ----------------------------------------------------------------------------- measuring


class _Measure:
    """Environment transitions a new line excludes, counted on BDDs (see the module)."""

    def __init__(self, bitgame: BitGame) -> None:
        self.backend = build(bitgame, "bdd")[0]
        game = bitgame.game
        care = self.backend.from_formula(care_formula(game))
        self.base = care & self.backend.from_formula(ast.conj(*game.env_safety))
        bits = len(bitgame.state_bits)
        self.nvars = 2 * bits
        self.scale = 2 ** len(bitgame.output_bits)
        self.total = self._count(self.base)

    def _count(self, u) -> float:
        n = self.backend.bdd.count(u, nvars=self.nvars) / self.scale
        return int(n) if float(n).is_integer() else n

    def excluded(self, formula: ast.Formula) -> float:
        return self._count(self.base & ~self.backend.from_formula(formula))


def _bit_formula(game: BitGame, section: str) -> ast.Formula:
    return getattr(game.game, section)[-1]


# ----------------------------------------------------------------------------- suggestions


def _moves(bitgame: BitGame, counter: Strategy | None
           ) -> list[tuple[tuple[int, ...], tuple[int, ...]]] | None:
    """Every (state, environment move) of ``counter``, a counterstrategy of a game with the same
    constraints as ``bitgame`` and some of its goals (so it defeats ``bitgame`` too)."""
    if not isinstance(counter, Strategy) or tuple(counter.variables) != tuple(bitgame.state_bits):
        return None     # none, or one walked just in time: not every move is known
    n_in = len(bitgame.input_bits)
    dead = counter.meta.get("dead_end_moves", {})
    out = []
    for node in counter.nodes.values():
        if node.successors:
            for s in node.successors:
                out.append((tuple(node.state), tuple(counter.nodes[s].state[:n_in])))
        move = dead.get(node.id, dead.get(str(node.id)))
        if move is not None:
            out.append((tuple(node.state), tuple(move)))
    return out


def _allows(bitgame: BitGame, formula: ast.Formula, moves) -> bool:
    """Every move of ``moves`` satisfies the environment safety formula ``formula``: the
    counterstrategy they come from still wins with the formula assumed (safety only)."""
    bits, inputs = bitgame.state_bits, bitgame.input_bits
    for state, x in moves:
        env = {(b, False): bool(v) for b, v in zip(bits, state)}
        env.update({(b, True): bool(v) for b, v in zip(inputs, x)})
        if not ast.evaluate(formula, env):
            return False
    return True


def _realizable(game: BitGame, solver: str, options) -> bool:
    return decide(game, solver, options)


def _forces_violation(game: BitGame, solver: str, options) -> bool:
    return decide(restrict(game, (), sys_liveness=(ast.FALSE,)), solver, options)


def assumption_suggestions(bitgame: BitGame, counter: Strategy | None, *, solver: str,
                           options: dict[str, Any] | None = None,
                           max_checks: int = MAX_CHECKS) -> tuple[list[Suggestion], dict]:
    """Checked environment assumptions, weakest first, and what finding them cost."""
    start = time.perf_counter()
    task = _task(bitgame)
    raw = template_candidates(bitgame) + mined_candidates(bitgame, counter)
    built: list[tuple[_Candidate, str, BitGame]] = []
    texts: set[tuple[str, str]] = set()
    for c in raw:
        text = _text(c.formula) if task is not None else to_structuredslugs(c.formula)
        if (c.section, text) in texts:
            continue
        texts.add((c.section, text))
        try:
            formula = parse_formula(text) if task is not None else c.formula
            game = with_line(bitgame, c.section, formula)
        except MrsynthError as err:
            log.debug("candidate %s dropped: %s", text, err)
            continue
        built.append((c, text, game))
    try:
        measure = _Measure(bitgame)
        scored = [(measure.excluded(_bit_formula(g, c.section)), k, c, text, g)
                  for k, (c, text, g) in enumerate(built)]
    except ImportError:  # no dd.cudd: the shortest lines first
        scored = [(None, k, c, text, g) for k, (c, text, g) in enumerate(built)]
    scored = [s for s in scored if s[0] is None or s[0] > 0 or s[2].section == "env_liveness"]
    scored.sort(key=lambda s: (s[0] if s[0] is not None else len(s[3]), s[1]))
    forced_before = _forces_violation(bitgame, solver, options)
    moves = _moves(bitgame, counter)
    out: list[Suggestion] = []
    checks = skipped = 0
    for excluded, _, c, text, game in scored:
        if len(out) >= MAX_SUGGESTIONS or checks >= max_checks:
            break
        if c.section == "env_safety" and moves is not None and \
                _allows(bitgame, _bit_formula(game, c.section), moves):
            skipped += 1  # the counterstrategy obeys it, so it still wins
            continue
        checks += 1
        if not _realizable(game, solver, options):
            continue
        if not forced_before and _forces_violation(game, solver, options):
            log.debug("candidate %s dropped: the system can force it to be broken", text)
            continue
        header = None if task is not None else SLUGS_SECTIONS[c.section]
        out.append(Suggestion(c.section, text, "add", c.why, c.origin, excluded,
                              file_section=header))
    stats = {"candidates": len(scored), "checked": checks, "skipped": skipped,
             "seconds": round(time.perf_counter() - start, 6)}
    return out, stats


def system_suggestions(bitgame: BitGame, cands: Sequence[Candidate], core: Sequence[int], *,
                       solver: str, options: dict[str, Any] | None = None) -> list[Suggestion]:
    """Lines of the core the whole task is realizable without, and the motion model option."""
    out: list[Suggestion] = []
    for k in core:
        c = cands[k]
        if len(out) >= MAX_SYSTEM_OPTIONS:
            break
        if c.is_group:
            if c.group == "one robot at a time":
                other = with_motion(bitgame, "interleaved")
                if other is not None and _realizable(other, solver, options):
                    out.append(Suggestion("motion", "--encoding interleaved", "option",
                                          "realizable with interleaved motion", "core"))
            continue
        if _realizable(restrict(bitgame, [c]), solver, options):
            out.append(Suggestion(c.part, c.formula, "drop", "realizable without it", "core",
                                  line=c.line))
    return out


def suggestions(bitgame: BitGame, cands: Sequence[Candidate], core: Sequence[int],
                counter: Strategy | None, *, solver: str,
                options: dict[str, Any] | None = None) -> tuple[list[Suggestion], dict]:
    """Every suggestion, best first: assumptions (weakest first), then system-side options."""
    env, stats = assumption_suggestions(bitgame, counter, solver=solver, options=options)
    return env + system_suggestions(bitgame, cands, core, solver=solver, options=options), stats
