"""The controllable predecessor by counterexample-guided cube learning, over any incremental solver.

This lifts the learning algorithm of Bloem, Koenighofer and Seidl [1]_ from safety games to every
``cpre`` of the GR(1) fixpoint.  ``within & cpre(T)`` is computed by removing from ``within``
every state that some environment move drives out of ``T``:

1. the *environment solver* (rho_e, the candidate set, clauses learned in this call) proposes a
   state ``s`` in the candidate set and a move ``x'`` allowed by rho_e;
2. the *system solver* (rho_s and the target) looks for a reply ``y'`` under the assumptions
   ``s, x'``;
3. if there is one, the pair is generalised to a cube over ``(s, x')`` on which the same ``y'``
   answers (the unsatisfiable core of "``y'`` fails here"), and that cube of pairs is excluded
   from further proposals in this call;
4. if there is none, ``s`` is losing; it is generalised to a cube of states from the unsatisfiable
   cores of the system solver (no reply to ``x'`` anywhere in the cube) and of the environment
   solver (``x'`` is allowed everywhere in the cube); the cube is removed from the result.

The loop ends when the environment solver finds no candidate.  Neither the state space nor the
environment's moves are enumerated: each step removes a cube.  Solvers are created once per
back end and reused by every call; what a call learns about its target is kept under an
activation literal that is retired at the end of the call, while the definitions of the sets
(the only clauses shared between calls) stay valid for ever.

Strategy extraction answers all moves of a state at once by reply templates
(:mod:`~mrsynth.solvers.cegar.answers`).  Further generalisations of learned cubes were measured
and removed, none faster (``experiments/results/sat_methods.md``, "Removed options").

Back ends provide the literal-level interface (:class:`CegarBackend` is abstract): pysat on a
Tseitin-encoded circuit, z3 on its own terms.  That interface is public: the extraction of
:mod:`~mrsynth.solvers.cegar.answers` asks the same solvers through it.

References
----------
.. [1] R. Bloem, R. Koenighofer, M. Seidl, "SAT-based synthesis methods for safety specs",
   VMCAI 2014.
"""

from __future__ import annotations

import abc
import itertools
import logging
from typing import Any, Iterator, Sequence

from ...errors import SolverError
from ...logic import ast
from ..base import Backend, InSet, State
from ..reply_templates import REPLY_FORMS, ReplyTemplates
from . import answers
from .roles import ENV, SETS, SYS

log = logging.getLogger(__name__)

#: how the fixpoint describes a reply it generalises (:data:`REPLY_FORMS`): by its values
FIXPOINT_REPLY_FORM = "constant"


class CegarBackend(Backend):
    """The CEGAR ``cpre`` and the explicit queries, over an abstract literal-level interface.

    Parameters
    ----------
    bitgame
        The game.
    minimize
        Drop literals from each learned cube while it stays losing (more solver calls per cube,
        fewer cubes).
    answer_cubes
        Strategy extraction answers all moves of a state at once by reply templates
        (:func:`~mrsynth.solvers.cegar.answers.answer_moves`); else one move at a time.
    answer_form
        The :data:`~mrsynth.solvers.reply_templates.REPLY_FORMS` form of those templates.
    """

    options = {"minimize": "drop literals from learned cubes one by one (default: True)",
               "answer_cubes": "strategy extraction answers all moves of a state at once by "
                               "reply templates (default: True)",
               "answer_form": "the reply form of those templates: booleans (default), relative "
                              "or constant"}

    def __init__(self, bitgame, *, minimize: bool = True, answer_cubes: bool = True,
                 answer_form: str = "booleans") -> None:
        super().__init__(bitgame)
        if answer_form not in REPLY_FORMS:
            raise SolverError(f"unknown reply form {answer_form!r} (choose from "
                              f"{', '.join(REPLY_FORMS)})")
        self.minimize = minimize
        self.answer_form = answer_form
        self._move_groups: list[tuple[Any, list[str]]] | None = None
        self.answer_cubes = answer_cubes
        self._templates: dict[str, ReplyTemplates] = {}
        #: the state, input and output bits (:attr:`BitGame.state_bits` ...)
        self.names = bitgame.state_bits
        self.inputs = bitgame.input_bits
        self.outputs = bitgame.output_bits
        #: what the solvers did (:meth:`stats`)
        self.counts = {"cpre_calls": 0, "sat_calls": 0, "losing_cubes": 0, "answered_cubes": 0,
                       "literals_dropped": 0}
        self._frames: dict[str, ast.Formula] = {}
        self._frame_bits = frozenset(
            b for lay in bitgame.layouts
            if lay.encoding == "binary" and not lay.variable.is_bool for b in lay.bits)
        self._losing_pool: dict[ast.Formula, list] = {}
        self._compiled: dict[int, tuple[ast.Formula, Any]] = {}
        self._partners: dict[str, ast.Formula] | None = None
        self._family: tuple[Any, Any] | None = None
        #: the safety assumption and guarantee as single formulas
        self.rho_e = ast.conj(*self.game.env_safety)
        self.rho_s = ast.conj(*self.game.sys_safety)

    # ------------------------------------------------------------------ literal-level interface
    # (the back ends implement these; a solver is named by its role, ENV, SYS or SETS)
    @abc.abstractmethod
    def bit_literal(self, name: str, primed: bool) -> Any:
        """The positive literal of a state bit."""

    @abc.abstractmethod
    def negate(self, lit: Any) -> Any:
        """The negation of a literal (not of a set: that is :meth:`neg`)."""

    @abc.abstractmethod
    def indicator(self, role: str, node: Any, primed: bool = False) -> Any:
        """A literal of solver ``role`` equivalent to a set (read now or, ``primed``, next), a formula,
        or the conjunction of a tuple of those."""

    @abc.abstractmethod
    def add_clause(self, role: str, lits: Sequence[Any]) -> None:
        """Add the clause ``\\/ lits`` to solver ``role``."""

    @abc.abstractmethod
    def fresh(self, role: str) -> Any:
        """A new literal, to activate clauses that are retired later."""

    @abc.abstractmethod
    def solve_raw(self, role: str, assumptions: Sequence[Any]) -> bool:
        """Whether solver ``role`` is satisfiable under ``assumptions`` (not counted: :meth:`solve`)."""

    @abc.abstractmethod
    def values(self, role: str, keys: Sequence[tuple[str, bool]]) -> tuple[int, ...]:
        """The model's values of bits ``(name, primed)`` after a satisfiable call."""

    @abc.abstractmethod
    def model_holds(self, role: str, lits: Sequence[Any]) -> list[bool]:
        """Whether each literal is true in the model of the last (satisfiable) call."""

    @abc.abstractmethod
    def core(self, role: str, assumptions: Sequence[Any]) -> set[int]:
        """Positions in ``assumptions`` of the unsatisfiable core of the last call."""

    @abc.abstractmethod
    def remove_cubes(self, base: Any, cubes: list[list[Any]]) -> Any:
        """The set ``base`` minus every cube (a cube: a list of current-bit values
        ``(bit, value)``)."""

    # ------------------------------------------------------------------ small helpers
    @abc.abstractmethod
    def compile(self, f: ast.Formula) -> Any:
        """The back end's term of a bit-level formula whose leaves may be :class:`InSet`."""

    def compile_once(self, f: ast.Formula) -> Any:
        """:meth:`compile`, once per formula object: formulas built once and asked for often
        (rho_e, rho_s, frames, the strategy's targets) are translated once.  Keyed by identity,
        holding the formula so that its id is not reused."""
        hit = self._compiled.get(id(f))
        if hit is None or hit[0] is not f:
            hit = self._compiled[id(f)] = (f, self.compile(f))
        return hit[1]

    def solve(self, role: str, assumptions: Sequence[Any]) -> bool:
        """:meth:`solve_raw`, counted in ``counts["sat_calls"]``."""
        self.counts["sat_calls"] += 1
        return self.solve_raw(role, assumptions)

    def literals(self, keys: Sequence[tuple[str, bool]], values: Sequence[int]) -> list[Any]:
        """The literals saying that each bit ``(name, primed)`` of ``keys`` has its value."""
        return [self.bit_literal(n, p) if v else self.negate(self.bit_literal(n, p))
                for (n, p), v in zip(keys, values)]

    def bit_keys(self, names: Sequence[str], primed: bool) -> list[tuple[str, bool]]:
        """The keys ``(name, primed)`` of bits ``names``, now or next."""
        return [(n, primed) for n in names]

    # ------------------------------------------------------------------ algebra
    def is_empty(self, a) -> bool:
        return not self.solve(SETS, [self.indicator(SETS, a)])

    def subset(self, a, b) -> bool:
        return not self.solve(SETS, [self.indicator(SETS, a),
                                      self.negate(self.indicator(SETS, b))])

    def cpre(self, target: ast.Formula, within: Any | None = None):
        self.counts["cpre_calls"] += 1
        base = self.true() if within is None else within
        act = self.fresh(ENV)
        goal = self.indicator(SYS, (self.rho_s, target))
        cubes = self._sweep(self.indicator(ENV, base), goal, None, act, act, act)
        self.add_clause(ENV, [self.negate(act)])
        return self.remove_cubes(base, cubes) if cubes else base

    def nu(self, stable, guard, start, *, family=None):
        """``nu X. start & cpre(stable | guard & X')`` in one solver session.

        Replies into ``stable`` stay valid while X shrinks, and, within one ``family`` (whose
        stable targets only grow from call to call), from call to call: the pairs ``(s, x')``
        they answer are learned once, under the family's activation literal, and never proposed
        again.  Replies that rely on ``X'`` are learned per Kleene step only; states found
        losing stay removed for the rest of the session.
        """
        self.counts["nu_calls"] = self.counts.get("nu_calls", 0) + 1
        keep = self._family_literal(family)
        session = self.fresh(ENV)
        w = self.indicator(ENV, start)
        stable_goal = self.indicator(SYS, (self.rho_s, stable))
        x = start
        witnesses: list = []
        recycle = self._losing_pool.get(guard, [])
        while True:
            self.counts["cpre_calls"] += 1
            step = self.fresh(ENV)
            goal = self.indicator(SYS, (self.rho_s, ast.disj(stable, ast.conj(guard, InSet(x)))))
            cubes = []
            for witness in recycle:
                cube, cube_sys, cube_env, move = witness
                if not self.solve(SYS, cube_sys + move + [goal]):
                    cubes.append(cube)
                    witnesses.append(witness)
                    self.counts["recycled_cubes"] = self.counts.get("recycled_cubes", 0) + 1
                    self.add_clause(ENV, [self.negate(session)] + [self.negate(l) for l in cube_env])
            recycle = []
            cubes += self._sweep(w, goal, stable_goal, step, keep, session,
                                 extra=[session, keep], witnesses=witnesses)
            self.add_clause(ENV, [self.negate(step)])
            if not cubes:
                break
            x = self.remove_cubes(x, cubes)
        self.add_clause(ENV, [self.negate(session)])
        self._losing_pool[guard] = witnesses
        return x

    def _family_literal(self, family):
        """The activation literal of a family of nu calls (a new family retires the old one)."""
        current = self._family
        if current is not None and current[0] == family and family is not None:
            return current[1]
        if current is not None:
            self.add_clause(ENV, [self.negate(current[1])])
        lit = self.fresh(ENV)
        self._family = (family, lit)
        self._losing_pool = {}
        return lit

    def _sweep(self, w, goal, stable_goal, act_answer, act_stable, act_losing, *, extra=(),
               witnesses: list | None = None):
        """Remove the losing states of the candidate set; return their cubes.

        Candidates are states satisfying ``w`` and every clause active under ``act_answer``,
        ``act_stable``, ``act_losing`` (all assumed); a pair answered into the stable target
        (``stable_goal``) is blocked under ``act_stable``, one answered otherwise under
        ``act_answer``, a losing cube under ``act_losing``.  Each losing cube with the move that
        beats it on every one of its states is appended to ``witnesses``.

        An answered pair is generalised over the bits of ``s`` and the values of ``x'``; a losing
        state over its bits, with the move described by frame literals (:meth:`_move_lits`).
        """
        e = self.indicator(ENV, self.rho_e)
        s_keys = self.bit_keys(self.names, False)
        x_keys = self.bit_keys(self.inputs, True)
        y_keys = self.bit_keys(self.outputs, True)
        assume = [w, e] + list(dict.fromkeys([act_answer, act_stable, act_losing, *extra]))
        cubes: list[list[tuple[str, int]]] = []
        while self.solve(ENV, assume):
            s = self.values(ENV, s_keys)
            x = self.values(ENV, x_keys)
            s_lits = self.literals(s_keys, s)
            x_lits = self._move_lits(SYS, self.inputs, x, s[: self.n_inputs])
            x_env = self._move_lits(ENV, self.inputs, x, s[: self.n_inputs])
            x_const = self.literals(x_keys, x)
            if self.solve(SYS, s_lits + x_const + [goal]):
                y_lits = self._reply_lits(s, x, self.values(SYS, y_keys))
                pair = s_lits + x_const
                probe = act = None
                if stable_goal is not None:
                    probe = pair + y_lits + [self.negate(stable_goal)]
                    act = act_stable if not self.solve(SYS, probe) else None
                if act is None:
                    probe = pair + y_lits + [self.negate(goal)]
                    if self.solve(SYS, probe):
                        raise SolverError("internal: a reply both satisfies and falsifies the target")
                    act = act_answer
                core = self.core(SYS, probe)  # (before the solver is asked anything else)
                keep = [pair[k] for k in sorted(core) if k < len(pair)]
                self.add_clause(ENV, [self.negate(act)] + [self.negate(l) for l in keep])
                self.counts["answered_cubes"] += 1
                continue
            assumptions = s_lits + x_lits + [goal]
            if self.solve(SYS, assumptions):
                raise SolverError("internal: a move answered as constants is unanswered as a frame")
            n_s = len(s_lits)
            core = self.core(SYS, assumptions)
            chosen = {k for k in core if k < n_s}
            if self.solve(ENV, [s_lits[k] for k in sorted(chosen)] + x_env + [self.negate(e)]):
                probe = s_lits + x_env + [self.negate(e)]
                if self.solve(ENV, probe):
                    raise SolverError("internal: the proposed move violates rho_e")
                chosen |= {k for k in self.core(ENV, probe) if k < n_s}
            if self.minimize:
                chosen = self._shrink(sorted(chosen), s_lits, x_lits, x_env, goal, e)
            c_lits = [s_lits[k] for k in sorted(chosen)]
            cube = [(self.names[k], s[k]) for k in sorted(chosen)]
            cubes.append(cube)
            if witnesses is not None:
                witnesses.append((cube, c_lits, c_lits, x_lits))
            self.counts["losing_cubes"] += 1
            self.add_clause(ENV, [self.negate(act_losing)] + [self.negate(l) for l in c_lits])
        return cubes

    # ------------------------------------------------------------------ describing replies and moves
    def _reply_lits(self, state, x_next, values: Sequence[int]) -> list[Any]:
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

    def _move_lits(self, role: str, names, values, current) -> list[Any]:
        """Literals describing a move relative to the current state.

        A bit that keeps its value is described by the frame literal ``b' <-> b`` rather than by
        its constant, so that a cube learned from the move stays valid whatever the bit's value
        (the cube of "robot 2 stays where it is" covers every place of robot 2); a bit that
        changes is described by its new value.  Only the bits of binary-encoded integers get frame
        literals: on one-hot and plain Boolean bits they made the cores worse (measured: four times
        the cubes on the paper's Example 2 with one-hot regions), on binary region bits better
        (2 robots on a 3x3 grid: 4,000 -> 1,800 losing cubes).
        """
        out = []
        for name, v, now in zip(names, values, current):
            if v == now and name in self._frame_bits:
                out.append(self.indicator(role, self._frame(name)))
            else:
                bit = self.bit_literal(name, True)
                out.append(bit if v else self.negate(bit))
        return out

    def _frame(self, name: str) -> ast.Formula:
        f = self._frames.get(name)
        if f is None:
            f = self._frames[name] = ast.Iff(ast.Var(name, True), ast.Var(name, False))
        return f

    def _shrink(self, chosen: list[int], s_lits, x_sys, x_env, goal, e) -> set[int]:
        """Drop literals from a losing cube while the move stays allowed and unanswered on it.

        Each literal is tried once; when dropping it is confirmed by two unsatisfiable calls,
        the literals outside both of their cores go too (the two calls stay unsatisfiable under
        the smaller cube, so no further call is needed for them).  Literals are tried in the
        order of ``chosen`` and assumed in the order of their positions.
        """
        keep = list(chosen)
        for k in chosen:
            if k not in keep:
                continue
            trial = sorted(t for t in keep if t != k)  # (assumed in index order)
            sys_query = [s_lits[t] for t in trial] + x_sys + [goal]
            if self.solve(SYS, sys_query):
                continue
            env_query = [s_lits[t] for t in trial] + x_env + [self.negate(e)]
            if self.solve(ENV, env_query):
                continue
            needed = ({trial[p] for p in self.core(SYS, sys_query) if p < len(trial)}
                      | {trial[p] for p in self.core(ENV, env_query) if p < len(trial)})
            self.counts["literals_dropped"] += len(keep) - len(needed)
            keep = [t for t in trial if t in needed]
        return set(keep)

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
        yield from self._enumerate(SETS, [self.indicator(SETS, self.from_formula(self.game.theta_e))],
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
        assumptions = [self.indicator(ENV, self.rho_e)] + self.literals(self.bit_keys(self.names, False), state)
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
                probe = (s_lits + x_lits + self._reply_lits(state, x, self.values(SYS, y_keys))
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

    def stats(self):
        return dict(self.counts)
