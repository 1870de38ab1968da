"""The explicit queries of a CEGAR back end: states, moves, replies, strategy extraction.

What the fixpoint's callers ask of a back end besides set algebra
(:class:`~mrsynth.solvers.base.Backend`): the initial inputs, the states of a set, the
environment's moves of a state (listed per group of input bits that rho_e relates), the system's
replies to a move (the least one: outputs at 0 where a reply allows), the answers to all moves of
a state during strategy extraction (by reply templates, :mod:`~mrsynth.solvers.cegar.answers`,
or move by move) and the environment's choice for a counterstrategy.  All are solver calls under
assumptions on the literal-level interface of
:class:`~mrsynth.solvers.cegar.literals.LiteralBackend`; the reply descriptions
(:mod:`~mrsynth.solvers.reply_templates`) the fixpoint and the extraction share are built here.
"""

from __future__ import annotations

import itertools
import logging
from typing import Any, Iterator, Sequence

from ...errors import SolverError
from ...logic import ast
from ..base import State
from ..reply_templates import REPLY_FORMS, ReplyTemplates
from . import answers
from .literals import LiteralBackend
from .roles import ENV, SETS, SYS

log = logging.getLogger(__name__)

#: how a reply found by the system solver is described when it is generalised (the fixpoint's
#: answered cubes, the counterstrategy's blocked moves): by its values and the ties of rho_s
#: (:data:`~mrsynth.solvers.reply_templates.REPLY_FORMS`; the relative forms gave more cubes)
FIXPOINT_REPLY_FORM = "constant"


class ExplicitQueries(LiteralBackend):
    """The explicit queries over the literal-level interface (still abstract: no solvers).

    Parameters
    ----------
    bitgame
        The game.
    answer_cubes
        Strategy extraction answers all moves of a state at once by reply templates
        (:func:`~mrsynth.solvers.cegar.answers.answer_moves`); else one move at a time.
    answer_form
        The :data:`~mrsynth.solvers.reply_templates.REPLY_FORMS` form of those templates.
    """

    def __init__(self, bitgame, *, answer_cubes: bool = True,
                 answer_form: str = "booleans") -> None:
        super().__init__(bitgame)
        if answer_form not in REPLY_FORMS:
            raise SolverError(f"unknown reply form {answer_form!r} (choose from "
                              f"{', '.join(REPLY_FORMS)})")
        self.answer_form = answer_form
        self.answer_cubes = answer_cubes
        self._move_groups: list[tuple[Any, list[str]]] | None = None
        self._templates: dict[str, ReplyTemplates] = {}
        self._partners: dict[str, ast.Formula] | None = None

    # ------------------------------------------------------------------ reply descriptions
    def reply_literals(self, state, x_next, values: Sequence[int]) -> list[Any]:
        """Literals describing a reply found by the system solver at ``(state, x_next)``, each
        output bit as a function of the pair it answers (:mod:`~mrsynth.solvers.reply_templates`).

        An output that rho_s ties to an input or state bit (``y' <-> x'``, ``y' <-> !y`` ...) is
        described by that tie, true of every reply, rather than by its value: the cube of pairs
        the reply answers is then free in the tied bit (without this, a system copying k input
        bits would need 2^k answered cubes, one per value of the copied bits).  Every other
        output is described by its value (:data:`FIXPOINT_REPLY_FORM`).  Each output gets exactly
        one literal that defines it from ``(s, x')``, so the description holds for some reply at
        every pair.
        """
        forms, _ = self.reply_templates(FIXPOINT_REPLY_FORM).describe(state, x_next, values)
        return [self.template_literal(f) for f in forms]

    def template_literal(self, f: ast.Formula) -> Any:
        """The system solver's literal of one defining formula of a reply template."""
        if isinstance(f, ast.Var):
            return self.bit_literal(f.name, True)
        if isinstance(f, ast.Not) and isinstance(f.arg, ast.Var):
            return self.negate(self.bit_literal(f.arg.name, True))
        return self.indicator(SYS, f)

    def reply_templates(self, form: str) -> ReplyTemplates:
        """The reply descriptions of a :data:`~mrsynth.solvers.reply_templates.REPLY_FORMS`
        form, built once per form."""
        if form not in self._templates:
            self._templates[form] = ReplyTemplates(
                self.bitgame, self._output_partners(), relative=form != "constant",
                integers=form == "relative")
        return self._templates[form]

    def _output_partners(self) -> dict[str, ast.Formula]:
        """Per output bit, a formula ``y' <-> b`` (or ``y' <-> !b``) that rho_s implies, with ``b``
        a next input bit or a current state bit that a conjunct of rho_s relates to ``y'`` alone
        (the conjuncts of two variables are the candidates; the system solver decides, once).

        Only two-variable conjuncts are looked at: trying every bit near every output cost three
        times the solving time on one-hot games (2 robots on 4x4, one at a time: 1.6 s -> 5.1 s).
        """
        if self._partners is not None:
            return self._partners
        self._partners = {}
        outputs = set(self.outputs)
        candidates: dict[str, set[tuple[str, bool]]] = {}
        stack = [self.rho_s]
        while stack:
            f = stack.pop()
            if isinstance(f, ast.And):
                stack.extend(f.args)
                continue
            keys = ast.variables(f)
            if len(keys) != 2:
                continue
            for (name, primed), other in (tuple(keys), tuple(keys)[::-1]):
                if primed and name in outputs and not (other[1] and other[0] in outputs):
                    candidates.setdefault(name, set()).add(other)
        if not candidates:
            return self._partners
        rho = self.indicator(SYS, self.rho_s)
        for name in self.outputs:
            ties = (ast.Iff(ast.Var(name, True), b)
                    for other, primed in sorted(candidates.get(name, ()))
                    for b in (ast.Var(other, primed), ast.neg(ast.Var(other, primed))))
            tie = next((t for t in ties
                        if not self.solve(SYS, [rho, self.negate(self.indicator(SYS, t))])), None)
            if tie is not None:
                self._partners[name] = tie
        if self._partners:
            log.debug("outputs tied by rho_s: %s", sorted(self._partners))
        return self._partners


    # ------------------------------------------------------------------ initial conditions
    def uncovered_initial_input(self, good):
        theta_e = self.indicator(SETS, self.from_formula(self.game.theta_e))
        g = self.indicator(SETS, good)
        act = self.fresh(SETS)
        x_keys = self.bit_keys(self.inputs, False)
        y_keys = self.bit_keys(self.outputs, False)
        try:
            while self.solve(SETS, [theta_e, act]):
                x = self.values(SETS, x_keys)
                x_lits = self.literals(x_keys, x)
                if not self.solve(SETS, x_lits + [g]):
                    return x
                y = self.values(SETS, y_keys)
                probe = x_lits + self.literals(y_keys, y) + [self.negate(g)]
                if self.solve(SETS, probe):
                    raise SolverError("internal: an initial output both is and is not good")
                core = self.core(SETS, probe)
                self.add_clause(SETS, [self.negate(act)] +
                                 [self.negate(x_lits[k]) for k in sorted(core) if k < len(x_lits)])
            return None
        finally:
            self.add_clause(SETS, [self.negate(act)])

    def initial_inputs(self) -> Iterator[tuple[int, ...]]:
        theta_e = self.indicator(SETS, self.from_formula(self.game.theta_e))
        yield from self._enumerate(SETS, [theta_e],
                                   self.bit_keys(self.inputs, False))

    # ------------------------------------------------------------------ explicit queries
    def _enumerate(self, role: str, assumptions: list, keys) -> Iterator[tuple[int, ...]]:
        """Every assignment of ``keys`` satisfiable with ``assumptions``, in solver order."""
        act = self.fresh(role)
        try:
            while self.solve(role, assumptions + [act]):
                v = self.values(role, keys)
                yield v
                self.add_clause(role, [self.negate(act)] +
                                 [self.negate(l) for l in self.literals(keys, v)])
        finally:
            self.add_clause(role, [self.negate(act)])

    def states(self, a, *, inputs=None) -> Iterator[State]:
        assumptions = [self.indicator(SETS, a)]
        if inputs is not None:
            assumptions += self.literals(self.bit_keys(self.inputs, False), inputs)
        # Collected eagerly: callers may issue other queries on the same solver meanwhile.
        found = sorted(self._enumerate(SETS, assumptions, self.bit_keys(self.names, False)))
        yield from found

    def pick(self, a, *, inputs=None):
        assumptions = [self.indicator(SETS, a)]
        if inputs is not None:
            assumptions += self.literals(self.bit_keys(self.inputs, False), inputs)
        if not self.solve(SETS, assumptions):
            return None
        return self.values(SETS, self.bit_keys(self.names, False))

    def contains(self, a, state) -> bool:
        return self.solve(SETS, [self.indicator(SETS, a)] +
                           self.literals(self.bit_keys(self.names, False), state))

    def env_moves(self, state):
        """The moves of ``state``, enumerated per group of input bits that rho_e relates (when
        rho_e holds for some move, the moves are the product of the groups' assignments: a
        robot's sensors and its completion are listed apart, not in every combination)."""
        assumptions = ([self.indicator(ENV, self.rho_e)]
                       + self.literals(self.bit_keys(self.names, False), state))
        if not self.solve(ENV, assumptions):  # (conjuncts over no input can be false)
            return iter(())
        parts = []
        for group in self._input_groups():
            if group[0] is None:  # bits rho_e does not mention: every value
                parts.append((group[1], list(itertools.product((0, 1), repeat=len(group[1])))))
                continue
            found = list(self._enumerate(ENV, assumptions, self.bit_keys(group[1], True)))
            if not found:
                return iter(())
            parts.append((group[1], found))
        pos = {n: k for k, n in enumerate(self.inputs)}
        moves = []
        for combo in itertools.product(*(values for _, values in parts)):
            x = [0] * len(self.inputs)
            for (names, _), values in zip(parts, combo):
                for n, v in zip(names, values):
                    x[pos[n]] = v
            moves.append(tuple(x))
        return iter(sorted(moves))

    def _input_groups(self) -> list[tuple[Any, list[str]]]:
        """The next input bits in groups that no conjunct of rho_e relates to each other:
        ``(True, bits)`` per group some conjunct mentions, ``(None, bits)`` for the rest."""
        if self._move_groups is not None:
            return self._move_groups
        inputs = set(self.inputs)
        parent = {n: n for n in self.inputs}

        def find(n):
            while parent[n] != n:
                parent[n] = parent[parent[n]]
                n = parent[n]
            return n

        mentioned = set()
        for f in ast.split_conjuncts(self.game.env_safety):
            bits = sorted(name for name, primed in ast.variables(f) if primed and name in inputs)
            mentioned.update(bits)
            for other in bits[1:]:
                parent[find(other)] = find(bits[0])
        groups: dict[str, list[str]] = {}
        for n in self.inputs:
            if n in mentioned:
                groups.setdefault(find(n), []).append(n)
        self._move_groups = [(True, g) for g in groups.values()]
        free = [n for n in self.inputs if n not in mentioned]
        if free:
            self._move_groups.append((None, free))
        return self._move_groups

    def sys_replies(self, state, x_next):
        assumptions = ([self.indicator(SYS, self.rho_s)]
                       + self.literals(self.bit_keys(self.names, False), state)
                       + self.literals(self.bit_keys(self.inputs, True), x_next))
        return iter(sorted(self._enumerate(SYS, assumptions, self.bit_keys(self.outputs, True))))

    def sys_reply(self, state, x_next, target):
        """A reply satisfying ``target``, preferring outputs at 0 (a canonical choice keeps
        strategies small: equal situations get equal replies)."""
        base = ([self.indicator(SYS, (self.rho_s, target))]
                + self.literals(self.bit_keys(self.names, False), state)
                + self.literals(self.bit_keys(self.inputs, True), x_next))
        return self.preferred_reply(base)

    def preferred_reply(self, base: list[Any]) -> tuple[int, ...] | None:
        """The system solver's reply under ``base``, outputs at 0 where it can; ``None`` when
        there is none, and then the solver's last call was on ``base`` (its core is at hand)."""
        prefs = [self.negate(self.bit_literal(n, True)) for n in self.outputs]
        checked = False
        while prefs:
            assumptions = base + prefs
            if self.solve(SYS, assumptions):
                break
            core = self.core(SYS, assumptions)
            blamed = {k - len(base) for k in core if k >= len(base)}
            if not checked:
                if not self.solve(SYS, base):
                    return None
                checked = True
            prefs = [p for k, p in enumerate(prefs) if k not in blamed] if blamed else []
        else:
            if not self.solve(SYS, base):
                return None
        return self.values(SYS, self.bit_keys(self.outputs, True))

    def answer_moves(self, state, options):
        """Every move of ``state`` answered by reply templates, a few solver calls per state
        (:func:`~mrsynth.solvers.cegar.answers.answer_moves`; with ``answer_cubes`` off: per
        move)."""
        if not self.answer_cubes:
            return super().answer_moves(state, options)
        return answers.answer_moves(self, state, options)

    def answer_moves_refined(self, state, options):
        """Per move, the option's narrowing in one solver session, and then its least reply.

        Every formula tried is one assumption (its indicator).  The model of the last
        satisfiable call stays a witness while assumptions are only added after satisfiable
        calls, so a formula it meets is taken without a call.  The reply is the least in the
        game's bit order (each output bit at 0 where some reply left allows it), as the bdd and
        explicit back ends choose: the strategy does not depend on the solver's history.
        """
        s_lits = self.literals(self.bit_keys(self.names, False), state)
        x_keys = self.bit_keys(self.inputs, True)
        zeros = [self.negate(self.bit_literal(n, True)) for n in self.outputs]
        compiled = []
        for target, groups in options:
            flat: list = []   # the indicator of every formula tried, once each
            where: dict[int, int] = {}
            positions = []
            for group in groups:
                row = []
                for extra in group:
                    if id(extra) not in where:
                        where[id(extra)] = len(flat)
                        flat.append(self.indicator(SYS, extra))
                    row.append(where[id(extra)])
                positions.append(row)
            positions += [[len(flat) + b] for b in range(len(zeros))]
            compiled.append((self.indicator(SYS, (self.rho_s, target)), positions, flat + zeros))
        out: list = []
        for x_next in self.env_moves(state):
            head = s_lits + self.literals(x_keys, x_next)
            for k, (goal, positions, lits) in enumerate(compiled):
                base = [goal] + head
                if not self.solve(SYS, base):
                    continue
                met = self.model_holds(SYS, lits)  # the last model: a witness of ``base``
                for row in positions:
                    for at in row:
                        if met[at]:
                            base.append(lits[at])
                            break
                        if self.solve(SYS, base + [lits[at]]):
                            base.append(lits[at])
                            met = self.model_holds(SYS, lits)
                            break
                n_out = len(zeros)
                y_next = tuple(0 if v else 1 for v in met[len(met) - n_out:])
                out.append((tuple(x_next), y_next, k))
                break
            else:
                out.append((tuple(x_next), None, None))
        return out

    def env_choice(self, state, target):
        """A move of the environment after which every reply satisfies ``target``.

        Found without listing the moves: the environment solver proposes a move allowed by
        rho_e, the system solver looks for a reply outside ``target``; when there is one, every
        move that the same reply beats the target with (the core) is excluded, and so on.
        """
        bad = self.indicator(SYS, (self.rho_s, ast.neg(target)))
        e = self.indicator(ENV, self.rho_e)
        s_lits = self.literals(self.bit_keys(self.names, False), state)
        x_keys = self.bit_keys(self.inputs, True)
        y_keys = self.bit_keys(self.outputs, True)
        act = self.fresh(ENV)
        try:
            while self.solve(ENV, s_lits + [e, act]):
                x = self.values(ENV, x_keys)
                x_lits = self.literals(x_keys, x)
                if not self.solve(SYS, s_lits + x_lits + [bad]):
                    return x
                probe = (s_lits + x_lits + self.reply_literals(state, x, self.values(SYS, y_keys))
                         + [self.negate(bad)])
                if self.solve(SYS, probe):
                    raise SolverError("internal: a reply both is and is not a bad one")
                core = self.core(SYS, probe)
                blocked = [x_lits[k - len(s_lits)] for k in core
                           if len(s_lits) <= k < len(s_lits) + len(x_lits)]
                self.add_clause(ENV, [self.negate(act)] + [self.negate(l) for l in blocked])
            return None
        finally:
            self.add_clause(ENV, [self.negate(act)])

