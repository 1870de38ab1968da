"""The controllable predecessor by counterexample-guided cube learning, over any incremental solver.

This lifts the learning algorithm of Bloem, Koenighofer and Seidl ("SAT-based synthesis methods
for safety specs", VMCAI 2014) from safety games to every ``cpre`` of the GR(1) fixpoint.
``within & cpre(T)`` is computed by removing from ``within`` every state that some environment
move drives out of ``T``:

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
(:mod:`~mrsynth.solvers.cegar_answers`).  The options ``reply_form``, ``answer_frames``,
``expand_moves`` (quantifier expansion over the moves: a reply checked against every move of the
state), ``dont_care`` (cubes generalised against the care set) and ``cube_terms`` (the cores
choose among whole source variables, "v = 3", and relations between them, "v = w", rather than
among bits; ``refine_bits`` then drops the kept variables' bits) are further generalisations
of learned cubes; measured on the paper's examples and the patrol family they gave more cubes or
more calls, so they are off by default (``experiments/results/sat_methods.md``).

Back ends provide the literal-level hooks (:class:`CegarBackend` is abstract): pysat on a
Tseitin-encoded circuit, z3 on its own terms.
"""

from __future__ import annotations

import abc
import itertools
import logging
from typing import Any, Iterator, Sequence

from ..errors import SolverError
from ..logic import ast
from .base import Backend, InSet, State
from .reply_templates import REPLY_FORMS, ReplyTemplates

log = logging.getLogger(__name__)

ENV, SYS, SETS = "env", "sys", "sets"
#: the ``dont_care`` choices of :class:`CegarBackend`
DONT_CARES = ("care", "all")
#: the ``cube_terms`` choices of :class:`CegarBackend`: what a learned cube is made of
CUBE_TERMS = ("bits", "variables", "relations")


class CegarBackend(Backend):
    """The CEGAR ``cpre`` and the explicit queries, over abstract literal-level hooks.

    Parameters
    ----------
    bitgame
        The game.
    minimize
        Drop literals from each learned cube while it stays losing (more solver calls per cube,
        fewer cubes).
    """

    options = {"minimize": "drop literals from learned cubes one by one (default: True)",
               "reply_form": "how a reply found is described when it is generalised: relative "
                             "(integer outputs as copies of an input or of their current value "
                             "where the reply allows, default) or constant",
               "answer_cubes": "strategy extraction answers all moves of a state at once by "
                               "reply templates (default: True)",
               "answer_form": "the reply form of those templates (default: booleans)",
               "answer_frames": "generalise an answered pair with the move described by frame "
                                "literals (an input that keeps its value: b' <-> b) rather than "
                                "by its values (default: True)",
               "expand_moves": "when a reply answers a pair, ask whether it answers every move "
                               "of the state, and if so block a cube of states rather than of "
                               "pairs (default: False)",
               "dont_care": "what learned cubes need to hold on: care (only the states of the "
                            "care set a call's candidates lie in, default) or all (every state)",
               "cube_terms": "what the cores of learned cubes choose among: bits (one literal per "
                             "state bit, default), variables (one per source variable: v = its "
                             "value, all its bits at once; answered moves likewise per input "
                             "variable) or relations (variables, and per pair of integer "
                             "variables of one domain v = w or v != w as the state has it)",
               "refine_bits": "with cube_terms variables or relations: after the variable-level "
                              "shrinking of a losing cube, drop the kept variables' bits one by "
                              "one too (default: False)"}

    def __init__(self, bitgame, *, minimize: bool = True, reply_form: str = "constant",
                 answer_cubes: bool = True, answer_form: str = "booleans",
                 answer_frames: bool = False, expand_moves: bool = False,
                 dont_care: str = "all", cube_terms: str = "bits",
                 refine_bits: bool = False) -> None:
        super().__init__(bitgame)
        for form in (reply_form, answer_form):
            if form not in REPLY_FORMS:
                raise SolverError(f"unknown reply form {form!r} (choose from "
                                  f"{', '.join(REPLY_FORMS)})")
        if dont_care not in DONT_CARES:
            raise SolverError(f"unknown don't-care set {dont_care!r} (choose from "
                              f"{', '.join(DONT_CARES)})")
        if cube_terms not in CUBE_TERMS:
            raise SolverError(f"unknown cube terms {cube_terms!r} (choose from "
                              f"{', '.join(CUBE_TERMS)})")
        self.cube_terms = cube_terms
        self.refine_bits = refine_bits
        self._atom_lits: dict[tuple, tuple[Any, Any]] = {}
        self.minimize = minimize
        self.reply_form = reply_form
        self.answer_frames = answer_frames
        self.answer_form = answer_form
        self.expand_moves = expand_moves
        self.dont_care = dont_care
        self._care: Any = None
        self._move_groups: list[tuple[Any, list[str]]] | None = None
        self.answer_cubes = answer_cubes
        self._templates: dict[str, ReplyTemplates] = {}
        self.names = bitgame.state_bits
        self.inputs = bitgame.input_bits
        self.outputs = bitgame.output_bits
        self.counts = {"cpre_calls": 0, "sat_calls": 0, "losing_cubes": 0, "answered_cubes": 0,
                       "literals_dropped": 0}
        self._frames: dict[str, ast.Formula] = {}
        self._frame_bits = frozenset(
            b for lay in bitgame.layouts
            if lay.encoding == "binary" and not lay.variable.is_bool for b in lay.bits)
        self._losing_pool: dict[ast.Formula, list] = {}
        self._compiled: dict[int, tuple[ast.Formula, Any]] = {}
        self._partners: dict[str, ast.Formula] | None = None
        self.rho_e = ast.conj(*self.game.env_safety)
        self.rho_s = ast.conj(*self.game.sys_safety)
        self._var_groups, self._move_vars, self._relations = self._variable_atoms(bitgame)

    # ------------------------------------------------------------------ hooks
    @abc.abstractmethod
    def _bit(self, name: str, primed: bool) -> Any:
        """The positive literal of a state bit."""

    @abc.abstractmethod
    def _negate(self, lit: Any) -> Any: ...

    @abc.abstractmethod
    def _indicator(self, role: str, node: Any, primed: bool = False) -> Any:
        """A literal of solver ``role`` equivalent to a set (read now or, ``primed``, next), a formula,
        or the conjunction of a tuple of those."""

    @abc.abstractmethod
    def _add_clause(self, role: str, lits: Sequence[Any]) -> None: ...

    @abc.abstractmethod
    def _fresh(self, role: str) -> Any:
        """A new literal, to activate clauses that are retired later."""

    @abc.abstractmethod
    def _solve_raw(self, role: str, assumptions: Sequence[Any]) -> bool: ...

    @abc.abstractmethod
    def _values(self, role: str, keys: Sequence[tuple[str, bool]]) -> tuple[int, ...]:
        """The model's values of bits ``(name, primed)`` after a satisfiable call."""

    @abc.abstractmethod
    def _model_holds(self, role: str, lits: Sequence[Any]) -> list[bool]:
        """Whether each literal is true in the model of the last (satisfiable) call."""

    @abc.abstractmethod
    def _core(self, role: str, assumptions: Sequence[Any]) -> set[int]:
        """Positions in ``assumptions`` of the unsatisfiable core of the last call."""

    @abc.abstractmethod
    def _remove_cubes(self, base: Any, cubes: list[list[Any]]) -> Any:
        """The set ``base`` minus every cube (a cube: current-bit values ``(bit, value)`` and,
        with ``cube_terms="relations"``, formulas over the current state)."""

    # ------------------------------------------------------------------ small helpers
    @abc.abstractmethod
    def compile(self, f: ast.Formula) -> Any:
        """The back end's term of a bit-level formula whose leaves may be :class:`InSet`."""

    def _compile_once(self, f: ast.Formula) -> Any:
        """:meth:`compile`, once per formula object: formulas built once and asked for often
        (rho_e, rho_s, frames, the strategy's targets) are translated once.  Keyed by identity,
        holding the formula so that its id is not reused."""
        hit = self._compiled.get(id(f))
        if hit is None or hit[0] is not f:
            hit = self._compiled[id(f)] = (f, self.compile(f))
        return hit[1]

    def _solve(self, role: str, assumptions: Sequence[Any]) -> bool:
        self.counts["sat_calls"] += 1
        return self._solve_raw(role, assumptions)

    def _lits(self, keys: Sequence[tuple[str, bool]], values: Sequence[int]) -> list[Any]:
        return [self._bit(n, p) if v else self._negate(self._bit(n, p))
                for (n, p), v in zip(keys, values)]

    def _keys(self, names: Sequence[str], primed: bool) -> list[tuple[str, bool]]:
        return [(n, primed) for n in names]

    # ------------------------------------------------------------------ algebra
    def is_empty(self, a) -> bool:
        return not self._solve(SETS, [self._indicator(SETS, a)])

    def subset(self, a, b) -> bool:
        return not self._solve(SETS, [self._indicator(SETS, a),
                                      self._negate(self._indicator(SETS, b))])

    def cpre(self, target: ast.Formula, within: Any | None = None):
        self.counts["cpre_calls"] += 1
        base = self.true() if within is None else within
        act = self._fresh(ENV)
        goal = self._indicator(SYS, (self.rho_s, target))
        dc = self._dont_care(base)
        cubes = self._sweep(self._indicator(ENV, base), goal, None, act, act, act, dc=dc)
        self._add_clause(ENV, [self._negate(act)])
        return self._remove_cubes(base, cubes) if cubes else base

    def nu(self, stable, guard, start, *, family=None):
        """``nu X. start & cpre(stable | guard & X')`` in one solver session.

        Replies into ``stable`` stay valid while X shrinks, and, within one ``family`` (whose
        stable targets only grow from call to call), from call to call: the pairs ``(s, x')``
        they answer are learned once, under the family's activation literal, and never proposed
        again.  Replies that rely on ``X'`` are learned per Kleene step only; states found
        losing stay removed for the rest of the session.
        """
        self.counts["nu_calls"] = self.counts.get("nu_calls", 0) + 1
        # one don't-care region for a whole family (its stable answers outlive this call): the
        # care set; a start outside it gets a family of its own, with none
        dc = self._dont_care(self._care_set(), inside=start)
        keep = self._family_literal(family if dc or self.dont_care == "all" else None)
        session = self._fresh(ENV)
        w = self._indicator(ENV, start)
        stable_goal = self._indicator(SYS, (self.rho_s, stable))
        x = start
        witnesses: list = []
        recycle = self._losing_pool.get(guard, [])
        while True:
            self.counts["cpre_calls"] += 1
            step = self._fresh(ENV)
            goal = self._indicator(SYS, (self.rho_s, ast.disj(stable, ast.conj(guard, InSet(x)))))
            cubes = []
            for witness in recycle:
                cube, cube_sys, cube_env, move = witness
                if not self._solve(SYS, cube_sys + move + dc[:1] + [goal]):
                    cubes.append(cube)
                    witnesses.append(witness)
                    self.counts["recycled_cubes"] = self.counts.get("recycled_cubes", 0) + 1
                    self._add_clause(ENV, [self._negate(session)] + [self._negate(l) for l in cube_env])
            recycle = []
            cubes += self._sweep(w, goal, stable_goal, step, keep, session,
                                 extra=[session, keep], witnesses=witnesses, dc=dc)
            self._add_clause(ENV, [self._negate(step)])
            if not cubes:
                break
            x = self._remove_cubes(x, cubes)
        self._add_clause(ENV, [self._negate(session)])
        self._losing_pool[guard] = witnesses
        return x

    def _family_literal(self, family):
        """The activation literal of a family of nu calls (a new family retires the old one)."""
        current = getattr(self, "_family", None)
        if current is not None and current[0] == family and family is not None:
            return current[1]
        if current is not None:
            self._add_clause(ENV, [self._negate(current[1])])
        lit = self._fresh(ENV)
        self._family = (family, lit)
        self._losing_pool = {}
        return lit

    def _care_set(self) -> Any:
        """The care set of the fixpoint (:func:`~mrsynth.solvers.fixpoint.care_formula`)."""
        if self._care is None:
            from .fixpoint import care_formula

            self._care = self.from_formula(care_formula(self.game))
        return self._care

    def _dont_care(self, region: Any, *, inside: Any = None) -> list[Any]:
        """``[SYS literal, ENV literal]`` of the states learned cubes must hold on (``region``;
        with ``inside``, only when ``inside`` is a subset of it), or ``[]`` for every state."""
        if self.dont_care == "all" or (inside is not None and not self.subset(inside, region)):
            return []
        return [self._indicator(SYS, region), self._indicator(ENV, region)]

    def _sweep(self, w, goal, stable_goal, act_answer, act_stable, act_losing, *, extra=(),
               witnesses: list | None = None, dc: Sequence[Any] = ()):
        """Remove the losing states of the candidate set; return their cubes.

        Candidates are states satisfying ``w`` and every clause active under ``act_answer``,
        ``act_stable``, ``act_losing`` (all assumed); a pair answered into the stable target
        (``stable_goal``) is blocked under ``act_stable``, one answered otherwise under
        ``act_answer``, a losing cube under ``act_losing``.  Each losing cube with the move that
        beats it on every one of its states is appended to ``witnesses``.

        ``dc`` (:meth:`_dont_care`) is the region every candidate lies in: a learned cube needs
        to hold only on its states, so literals that only exclude states outside it go.
        """
        e = self._indicator(ENV, self.rho_e)
        dc_sys, dc_env = (list(dc[:1]), list(dc[1:])) if dc else ([], [])
        s_keys = self._keys(self.names, False)
        x_keys = self._keys(self.inputs, True)
        y_keys = self._keys(self.outputs, True)
        assume = [w, e] + list(dict.fromkeys([act_answer, act_stable, act_losing, *extra]))
        cubes: list[list[tuple[str, int]]] = []
        while self._solve(ENV, assume):
            s = self._values(ENV, s_keys)
            x = self._values(ENV, x_keys)
            s_lits = self._lits(s_keys, s)
            x_lits = self._move_lits(SYS, self.inputs, x, s[: self.n_inputs])
            x_env = self._move_lits(ENV, self.inputs, x, s[: self.n_inputs])
            x_const = self._lits(x_keys, x)
            if self._solve(SYS, s_lits + x_const + [goal]):
                y_lits = self._reply_lits(s, x, self._values(SYS, y_keys))
                a_sys, a_env, _ = self._state_atoms(s, s_lits)  # (after the model is read)
                if self.answer_frames:
                    x_ans, x_blk = x_lits, x_env
                else:
                    x_ans, x_blk = self._move_atoms(x, x_const)
                pair = a_sys + x_ans
                probe = act = None
                if stable_goal is not None:
                    probe = pair + y_lits + dc_sys + [self._negate(stable_goal)]
                    act = act_stable if not self._solve(SYS, probe) else None
                if act is None:
                    probe = pair + y_lits + dc_sys + [self._negate(goal)]
                    if self._solve(SYS, probe):
                        raise SolverError("internal: a reply both satisfies and falsifies the target")
                    act = act_answer
                n_s = len(a_sys)
                core = self._core(SYS, probe)  # (before the solver is asked anything else)
                if self.expand_moves:  # the same reply for every move of the state?
                    met = stable_goal if act is act_stable and act is not act_answer else goal
                    every = a_sys + [self._indicator(SYS, self.rho_e)] + y_lits + dc_sys + [
                        self._negate(met)]
                    if not self._solve(SYS, every):
                        core = self._core(SYS, every)
                        keep = [a_env[k] for k in sorted(core) if k < n_s]
                        self._add_clause(ENV, [self._negate(act)] + [self._negate(l) for l in keep])
                        self.counts["answered_states"] = self.counts.get("answered_states", 0) + 1
                        continue
                keep = [a_env[k] if k < n_s else x_blk[k - n_s]
                        for k in sorted(core) if k < len(pair)]
                self._add_clause(ENV, [self._negate(act)] + [self._negate(l) for l in keep])
                self.counts["answered_cubes"] += 1
                continue
            a_sys, a_env, entries = self._state_atoms(s, s_lits)
            if self._solve(SYS, a_sys + x_lits + [goal]):
                raise SolverError("internal: a move answered as constants is unanswered as a frame")
            if dc_sys:
                assumptions = a_sys + x_lits + dc_sys + [goal]
                if self._solve(SYS, assumptions):
                    raise SolverError("internal: a candidate outside its don't-care region")
            else:
                assumptions = a_sys + x_lits + [goal]
            n_a = len(a_sys)
            core = self._core(SYS, assumptions)
            chosen = {k for k in core if k < n_a}
            if self._solve(ENV, [a_env[k] for k in sorted(chosen)] + x_env + dc_env
                           + [self._negate(e)]):
                probe = a_env + x_env + dc_env + [self._negate(e)]
                if self._solve(ENV, probe):
                    raise SolverError("internal: the proposed move violates rho_e")
                chosen |= {k for k in self._core(ENV, probe) if k < n_a}
            if self.minimize:
                # every relation joins (whether the solver's core blamed it or not: z3's did
                # not), so that the constants it stands for can go
                chosen |= set(range(self._n_relations()))
                chosen = self._shrink(self._shrink_order(chosen), a_sys, x_lits, x_env, goal, e,
                                      dc_sys, dc_env, s_env=a_env)
            if self.refine_bits and self.cube_terms != "bits":
                c_sys, c_env, c_entries = self._refine_bits(
                    chosen, s, s_lits, a_sys, a_env, entries, x_lits, x_env, goal, e, dc_sys,
                    dc_env)
            else:
                c_sys = [a_sys[k] for k in sorted(chosen)]
                c_env = [a_env[k] for k in sorted(chosen)]
                c_entries = [entries[k] for k in sorted(chosen)]
            cube = [entry for group in c_entries for entry in group]
            cubes.append(cube)
            if witnesses is not None:
                witnesses.append((cube, c_sys, c_env, x_lits))
            self.counts["losing_cubes"] += 1
            self._add_clause(ENV, [self._negate(act_losing)] + [self._negate(l) for l in c_env])
        return cubes

    # ------------------------------------------------------------------ cube terms
    def _variable_atoms(self, bitgame):
        """Positions of each source variable's bits among the state bits, of each input
        variable's among the input bits, and the pairs of integer variables that ``relations``
        compares: ``(bits of v, bits of w, v = w, v != w)``."""
        pos = {n: k for k, n in enumerate(self.names)}
        in_pos = {n: k for k, n in enumerate(self.inputs)}
        groups = [(lay, [pos[b] for b in lay.bits]) for lay in bitgame.layouts if lay.bits]
        moves = [[in_pos[b] for b in lay.bits] for lay in bitgame.layouts
                 if lay.bits and lay.bits[0] in in_pos]
        relations = []
        ints = [(lay, where) for lay, where in groups if not lay.variable.is_bool]
        for (la, wa), (lb, wb) in itertools.combinations(ints, 2):
            da, db = la.variable.domain, lb.variable.domain
            if (da.lo, da.hi) != (db.lo, db.hi) or len(wa) != len(wb) or la.encoding != lb.encoding:
                continue
            eq = ast.conj(*(ast.Iff(ast.Var(p), ast.Var(q)) for p, q in zip(la.bits, lb.bits)))
            relations.append((wa, wb, eq, ast.neg(eq)))
        return groups, moves, relations

    def _group_lits(self, key: tuple, lits: Sequence[Any]) -> tuple[Any, Any]:
        """The (system, environment) literals of the conjunction ``lits`` (cached by ``key``)."""
        if len(lits) == 1:
            return lits[0], lits[0]
        hit = self._atom_lits.get(key)
        if hit is None:
            hit = self._atom_lits[key] = (self._indicator(SYS, tuple(lits)),
                                          self._indicator(ENV, tuple(lits)))
        return hit

    def _state_atoms(self, s: Sequence[int], s_lits: list[Any]
                     ) -> tuple[list[Any], list[Any], list[list[Any]]]:
        """What the cores of a state's cubes choose among (``cube_terms``): per atom its system
        and environment literals and its cube entries (``(bit, value)`` or a formula).

        With ``bits`` the atoms are the state's bit literals; with ``variables`` one per source
        variable ("v has its value in ``s``", all its bits); with ``relations`` also, per pair of
        integer variables of one domain, ``v = w`` or ``v != w`` as in ``s``.  The relations come
        first: assumed before the constants, they are what the solver's propagation blames
        (a constant assumed after ``v = w`` and ``w = 3`` is already implied), while
        :meth:`_shrink` tries to drop the constants first (:meth:`_shrink_order`).
        """
        if self.cube_terms == "bits":
            return s_lits, s_lits, [[(n, v)] for n, v in zip(self.names, s)]
        a_sys, a_env, entries = [], [], []
        if self.cube_terms == "relations":
            for wa, wb, eq, neq in self._relations:
                f = eq if all(s[p] == s[q] for p, q in zip(wa, wb)) else neq
                a_sys.append(self._indicator(SYS, f))
                a_env.append(self._indicator(ENV, f))
                entries.append([f])
        for k, (_, where) in enumerate(self._var_groups):
            values = tuple(s[p] for p in where)
            lit_sys, lit_env = self._group_lits(("s", k, values), [s_lits[p] for p in where])
            a_sys.append(lit_sys)
            a_env.append(lit_env)
            entries.append([(self.names[p], s[p]) for p in where])
        return a_sys, a_env, entries

    def _n_relations(self) -> int:
        """How many atoms of :meth:`_state_atoms` are relations (they come first)."""
        return len(self._relations) if self.cube_terms == "relations" else 0

    def _shrink_order(self, chosen) -> list[int]:
        """The atoms of a cube in the order :meth:`_shrink` tries to drop them: constants
        before relations."""
        n_rel = self._n_relations()
        return sorted(chosen, key=lambda k: (k < n_rel, k))

    def _refine_bits(self, chosen, s, s_lits, a_sys, a_env, entries, x_lits, x_env, goal, e,
                     dc_sys, dc_env):
        """``refine_bits``: the bits of the variables a variable-level shrink kept, dropped one
        by one in turn (the relations kept stay candidates too, tried last).  Returns the cube's
        system and environment literals and entries."""
        n_rel = self._n_relations()
        rel = [k for k in sorted(chosen) if k < n_rel]
        bits = [p for k in sorted(chosen) if k >= n_rel for p in self._var_groups[k - n_rel][1]]
        l_sys = [a_sys[k] for k in rel] + [s_lits[p] for p in bits]
        l_env = [a_env[k] for k in rel] + [s_lits[p] for p in bits]
        ents = [entries[k] for k in rel] + [[(self.names[p], s[p])] for p in bits]
        order = list(range(len(rel), len(l_sys))) + list(range(len(rel)))
        keep = sorted(self._shrink(order, l_sys, x_lits, x_env, goal, e, dc_sys, dc_env,
                                   s_env=l_env))
        return [l_sys[k] for k in keep], [l_env[k] for k in keep], [ents[k] for k in keep]

    def _move_atoms(self, x: Sequence[int], x_lits: list[Any]) -> tuple[list[Any], list[Any]]:
        """The (system, environment) literals an answered move's core chooses among: its bits,
        or with ``cube_terms`` other than ``bits`` one per input variable."""
        if self.cube_terms == "bits":
            return x_lits, x_lits
        out_sys, out_env = [], []
        for k, where in enumerate(self._move_vars):
            values = tuple(x[p] for p in where)
            lit_sys, lit_env = self._group_lits(("x", k, values), [x_lits[p] for p in where])
            out_sys.append(lit_sys)
            out_env.append(lit_env)
        return out_sys, out_env

    def _reply_lits(self, state, x_next, values: Sequence[int]) -> list[Any]:
        """Literals describing a reply found by the system solver at ``(state, x_next)``, each
        output bit as a function of the pair it answers (:mod:`~mrsynth.solvers.reply_templates`).

        An output that rho_s ties to an input or state bit (``y' <-> x'``, ``y' <-> !y`` ...) is
        described by that tie, true of every reply, rather than by its value: the cube of pairs
        the reply answers is then free in the tied bit (without this, a system copying k input
        bits would need 2^k answered cubes, one per value of the copied bits).  With
        ``reply_form="relative"`` an integer output equal to an input's next value or to its own
        current value is described as that copy.  Every other output is described by its value.
        Each output gets exactly one literal that defines it from ``(s, x')``, so the
        description holds for some reply at every pair.
        """
        forms, _ = self._reply_templates().describe(state, x_next, values)
        return [self._template_lit(f) for f in forms]

    def _template_lit(self, f: ast.Formula) -> Any:
        if isinstance(f, ast.Var):
            return self._bit(f.name, True)
        if isinstance(f, ast.Not) and isinstance(f.arg, ast.Var):
            return self._negate(self._bit(f.arg.name, True))
        return self._indicator(SYS, f)

    def _reply_templates(self, form: str | None = None) -> ReplyTemplates:
        """The reply descriptions of a :data:`~mrsynth.solvers.reply_templates.REPLY_FORMS`
        form (default: ``reply_form``)."""
        form = form or self.reply_form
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
        rho = self._indicator(SYS, self.rho_s)
        for name in self.outputs:
            ties = (ast.Iff(ast.Var(name, True), b)
                    for other, primed in sorted(candidates.get(name, ()))
                    for b in (ast.Var(other, primed), ast.neg(ast.Var(other, primed))))
            tie = next((t for t in ties
                        if not self._solve(SYS, [rho, self._negate(self._indicator(SYS, t))])), None)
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
                out.append(self._indicator(role, self._frame(name)))
            else:
                bit = self._bit(name, True)
                out.append(bit if v else self._negate(bit))
        return out

    def _frame(self, name: str) -> ast.Formula:
        f = self._frames.get(name)
        if f is None:
            f = self._frames[name] = ast.Iff(ast.Var(name, True), ast.Var(name, False))
        return f

    def _shrink(self, chosen: list[int], s_lits, x_sys, x_env, goal, e, dc_sys=(), dc_env=(),
                *, s_env=None) -> set[int]:
        """Drop literals from a losing cube while the move stays allowed and unanswered on it.

        Each literal is tried once; when dropping it is confirmed by two unsatisfiable calls,
        the literals outside both of their cores go too (the two calls stay unsatisfiable under
        the smaller cube, so no further call is needed for them).  Literals are tried in the
        order of ``chosen`` and assumed in the order of their positions.  ``s_lits`` are the cube's
        literals in the system solver, ``s_env`` (default: the same) in the environment solver.
        """
        s_env = s_lits if s_env is None else s_env
        keep = list(chosen)
        for k in chosen:
            if k not in keep:
                continue
            trial = sorted(t for t in keep if t != k)  # (assumed in index order)
            sys_query = [s_lits[t] for t in trial] + x_sys + list(dc_sys) + [goal]
            if self._solve(SYS, sys_query):
                continue
            env_query = [s_env[t] for t in trial] + x_env + list(dc_env) + [self._negate(e)]
            if self._solve(ENV, env_query):
                continue
            needed = ({trial[p] for p in self._core(SYS, sys_query) if p < len(trial)}
                      | {trial[p] for p in self._core(ENV, env_query) if p < len(trial)})
            self.counts["literals_dropped"] += len(keep) - len(needed)
            keep = [t for t in trial if t in needed]
        return set(keep)

    # ------------------------------------------------------------------ initial conditions
    def uncovered_initial_input(self, good):
        theta_e = self._indicator(SETS, self.from_formula(self.game.theta_e))
        g = self._indicator(SETS, good)
        act = self._fresh(SETS)
        x_keys = self._keys(self.inputs, False)
        y_keys = self._keys(self.outputs, False)
        try:
            while self._solve(SETS, [theta_e, act]):
                x = self._values(SETS, x_keys)
                x_lits = self._lits(x_keys, x)
                if not self._solve(SETS, x_lits + [g]):
                    return x
                y = self._values(SETS, y_keys)
                probe = x_lits + self._lits(y_keys, y) + [self._negate(g)]
                if self._solve(SETS, probe):
                    raise SolverError("internal: an initial output both is and is not good")
                core = self._core(SETS, probe)
                self._add_clause(SETS, [self._negate(act)] +
                                 [self._negate(x_lits[k]) for k in sorted(core) if k < len(x_lits)])
            return None
        finally:
            self._add_clause(SETS, [self._negate(act)])

    def initial_inputs(self) -> Iterator[tuple[int, ...]]:
        yield from self._enumerate(SETS, [self._indicator(SETS, self.from_formula(self.game.theta_e))],
                                   self._keys(self.inputs, False))

    # ------------------------------------------------------------------ explicit queries
    def _enumerate(self, role: str, assumptions: list, keys) -> Iterator[tuple[int, ...]]:
        """Every assignment of ``keys`` satisfiable with ``assumptions``, in solver order."""
        act = self._fresh(role)
        try:
            while self._solve(role, assumptions + [act]):
                v = self._values(role, keys)
                yield v
                self._add_clause(role, [self._negate(act)] +
                                 [self._negate(l) for l in self._lits(keys, v)])
        finally:
            self._add_clause(role, [self._negate(act)])

    def states(self, a, *, inputs=None) -> Iterator[State]:
        assumptions = [self._indicator(SETS, a)]
        if inputs is not None:
            assumptions += self._lits(self._keys(self.inputs, False), inputs)
        # Collected eagerly: callers may issue other queries on the same solver meanwhile.
        found = sorted(self._enumerate(SETS, assumptions, self._keys(self.names, False)))
        yield from found

    def pick(self, a, *, inputs=None):
        assumptions = [self._indicator(SETS, a)]
        if inputs is not None:
            assumptions += self._lits(self._keys(self.inputs, False), inputs)
        if not self._solve(SETS, assumptions):
            return None
        return self._values(SETS, self._keys(self.names, False))

    def contains(self, a, state) -> bool:
        return self._solve(SETS, [self._indicator(SETS, a)] +
                           self._lits(self._keys(self.names, False), state))

    def env_moves(self, state):
        """The moves of ``state``, enumerated per group of input bits that rho_e relates (when
        rho_e holds for some move, the moves are the product of the groups' assignments: a
        robot's sensors and its completion are listed apart, not in every combination)."""
        assumptions = [self._indicator(ENV, self.rho_e)] + self._lits(self._keys(self.names, False), state)
        if not self._solve(ENV, assumptions):  # (conjuncts over no input can be false)
            return iter(())
        parts = []
        for group in self._input_groups():
            if group[0] is None:  # bits rho_e does not mention: every value
                parts.append((group[1], list(itertools.product((0, 1), repeat=len(group[1])))))
                continue
            found = list(self._enumerate(ENV, assumptions, self._keys(group[1], True)))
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
        assumptions = ([self._indicator(SYS, self.rho_s)]
                       + self._lits(self._keys(self.names, False), state)
                       + self._lits(self._keys(self.inputs, True), x_next))
        return iter(sorted(self._enumerate(SYS, assumptions, self._keys(self.outputs, True))))

    def sys_reply(self, state, x_next, target):
        """A reply satisfying ``target``, preferring outputs at 0 (a canonical choice keeps
        strategies small: equal situations get equal replies)."""
        base = ([self._indicator(SYS, (self.rho_s, target))]
                + self._lits(self._keys(self.names, False), state)
                + self._lits(self._keys(self.inputs, True), x_next))
        return self._preferred_reply(base)

    def _preferred_reply(self, base: list[Any]) -> tuple[int, ...] | None:
        """The system solver's reply under ``base``, outputs at 0 where it can; ``None`` when
        there is none, and then the solver's last call was on ``base`` (its core is at hand)."""
        prefs = [self._negate(self._bit(n, True)) for n in self.outputs]
        checked = False
        while prefs:
            assumptions = base + prefs
            if self._solve(SYS, assumptions):
                break
            core = self._core(SYS, assumptions)
            blamed = {k - len(base) for k in core if k >= len(base)}
            if not checked:
                if not self._solve(SYS, base):
                    return None
                checked = True
            prefs = [p for k, p in enumerate(prefs) if k not in blamed] if blamed else []
        else:
            if not self._solve(SYS, base):
                return None
        return self._values(SYS, self._keys(self.outputs, True))

    def answer_moves(self, state, options):
        """Every move of ``state`` answered by reply templates, a few solver calls per state
        (:mod:`~mrsynth.solvers.cegar_answers`; with ``answer_cubes`` off: per move)."""
        if not self.answer_cubes:
            return super().answer_moves(state, options)
        from .cegar_answers import answer_moves

        return answer_moves(self, state, options)

    def answer_moves_refined(self, state, options):
        """Per move, the option's narrowing in one solver session, and then its least reply.

        Every formula tried is one assumption (its indicator).  The model of the last
        satisfiable call stays a witness while assumptions are only added after satisfiable
        calls, so a formula it meets is taken without a call.  The reply is the least in the
        game's bit order (each output bit at 0 where some reply left allows it), as the bdd and
        explicit back ends choose: the strategy does not depend on the solver's history.
        """
        s_lits = self._lits(self._keys(self.names, False), state)
        x_keys = self._keys(self.inputs, True)
        zeros = [self._negate(self._bit(n, True)) for n in self.outputs]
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
                        flat.append(self._indicator(SYS, extra))
                    row.append(where[id(extra)])
                positions.append(row)
            positions += [[len(flat) + b] for b in range(len(zeros))]
            compiled.append((self._indicator(SYS, (self.rho_s, target)), positions, flat + zeros))
        out: list = []
        for x_next in self.env_moves(state):
            head = s_lits + self._lits(x_keys, x_next)
            for k, (goal, positions, lits) in enumerate(compiled):
                base = [goal] + head
                if not self._solve(SYS, base):
                    continue
                met = self._model_holds(SYS, lits)  # the last model: a witness of ``base``
                for row in positions:
                    for at in row:
                        if met[at]:
                            base.append(lits[at])
                            break
                        if self._solve(SYS, base + [lits[at]]):
                            base.append(lits[at])
                            met = self._model_holds(SYS, lits)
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
        bad = self._indicator(SYS, (self.rho_s, ast.neg(target)))
        e = self._indicator(ENV, self.rho_e)
        s_lits = self._lits(self._keys(self.names, False), state)
        x_keys = self._keys(self.inputs, True)
        y_keys = self._keys(self.outputs, True)
        act = self._fresh(ENV)
        try:
            while self._solve(ENV, s_lits + [e, act]):
                x = self._values(ENV, x_keys)
                x_lits = self._lits(x_keys, x)
                if not self._solve(SYS, s_lits + x_lits + [bad]):
                    return x
                probe = (s_lits + x_lits + self._reply_lits(state, x, self._values(SYS, y_keys))
                         + [self._negate(bad)])
                if self._solve(SYS, probe):
                    raise SolverError("internal: a reply both is and is not a bad one")
                core = self._core(SYS, probe)
                blocked = [x_lits[k - len(s_lits)] for k in core
                           if len(s_lits) <= k < len(s_lits) + len(x_lits)]
                self._add_clause(ENV, [self._negate(act)] + [self._negate(l) for l in blocked])
            return None
        finally:
            self._add_clause(ENV, [self._negate(act)])

    def stats(self):
        return dict(self.counts)
