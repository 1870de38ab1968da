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

Back ends provide the literal-level interface (:mod:`~mrsynth.solvers.cegar.literals`;
:class:`CegarBackend` is abstract): pysat on a Tseitin-encoded circuit, z3 on its own terms.
The explicit queries and strategy extraction are :mod:`~mrsynth.solvers.cegar.queries`.

References
----------
.. [1] R. Bloem, R. Koenighofer, M. Seidl, "SAT-based synthesis methods for safety specs",
   VMCAI 2014.
"""

from __future__ import annotations

from typing import Any

from ...errors import SolverError
from ...logic import ast
from ..base import InSet
from .queries import ExplicitQueries
from .roles import ENV, SYS


class CegarBackend(ExplicitQueries):
    """The CEGAR ``cpre`` and ``nu`` over an abstract literal-level interface.

    Parameters
    ----------
    bitgame
        The game.
    minimize
        Drop literals from each learned cube while it stays losing (more solver calls per cube,
        fewer cubes).
    answer_cubes, answer_form
        Of strategy extraction: see :class:`~mrsynth.solvers.cegar.queries.ExplicitQueries`.
    """

    options = {"minimize": "drop literals from learned cubes one by one (default: True)",
               "answer_cubes": "strategy extraction answers all moves of a state at once by "
                               "reply templates (default: True)",
               "answer_form": "the reply form of those templates: booleans (default), relative "
                              "or constant"}

    def __init__(self, bitgame, *, minimize: bool = True, answer_cubes: bool = True,
                 answer_form: str = "booleans") -> None:
        super().__init__(bitgame, answer_cubes=answer_cubes, answer_form=answer_form)
        self.minimize = minimize
        self._frames: dict[str, ast.Formula] = {}
        self._frame_bits = frozenset(
            b for lay in bitgame.layouts
            if lay.encoding == "binary" and not lay.variable.is_bool for b in lay.bits)
        self._losing_pool: dict[ast.Formula, list] = {}
        self._family: tuple[Any, Any] | None = None

    # ------------------------------------------------------------------ cpre and nu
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
                y_lits = self.reply_literals(s, x, self.values(SYS, y_keys))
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


    # ------------------------------------------------------------------ describing moves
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

