"""Peer: solve a bit-level game with omega, TuLiP's symbolic GR(1) solver on BDDs (``dd``).

The game is handed to omega bit for bit (each bit of the :class:`~mrsynth.game.bits.BitGame`
becomes a Boolean variable of an :class:`omega.symbolic.temporal.Automaton`, renamed to a plain
identifier), so both tools solve exactly the same game.  Formulas are built into BDDs directly
(no round trip through omega's parser).  omega then computes the winning region with
:func:`omega.games.gr1.solve_streett_game` and decides realizability with
:func:`omega.games.gr1.is_realizable`, under these settings:

* ``moore = False``: the system picks ``y'`` knowing ``x'`` (slugs' Mealy turn order);
* ``plus_one = False``: the controllable step is ``rho_e -> (rho_s & target')``, so a state
  where the environment has no move is won by the system, and one where the system has no
  reply is lost, as in SEMANTICS.md section 1;
* ``qinit = '\\A \\E'`` for the forall-exists initial semantics; for the robotics semantics
  ``'\\A \\A'`` with ``EnvInit = theta_e & theta_s`` and ``SysInit = true``.

Transition-based liveness
-------------------------
omega's goals are state predicates, mrsynth's may read the next step (SEMANTICS.md section 1).
A goal ``J(x, y, x', y')`` that mentions primed bits is turned into a state-based goal ``[]<>m``
over a fresh Boolean memory bit ``m`` that records, in the step after, whether the goal's
transition happened: ``m' <-> J(x, y, x', y')``.

* A system goal's bit is a system variable, and ``m' <-> J`` is a conjunct of the system's
  action.  The system picks ``y'`` and ``m'`` together after seeing ``x'``, so it can always
  satisfy the conjunct, and it constrains nothing else.
* An environment goal that does not mention ``y'`` gets an environment bit, with ``m' <-> J`` a
  conjunct of the environment's action (the environment picks ``x'`` and ``m'`` together).
* An environment goal that mentions ``y'`` cannot be recorded by an environment bit, which is
  chosen before ``y'``.  It gets a system bit instead, constrained in the system's action.
  The system has exactly one allowed value for it in every step (a function of the transition,
  always available), so the system cannot influence it; it can neither fake the environment's
  progress nor be blocked by it.

Why the games have the same winner: along any play of the extended game, ``m`` at step
``t + 1`` equals ``J`` on the transition ``t -> t + 1`` (whoever owns ``m``, violating the
conjunct is a safety violation of its owner, treated exactly as any other).  So ``[]<>m`` and
``[]<>J`` hold on the same plays, and the extended game is the product of the original one with a
deterministic monitor whose state is ``m``; a product with a deterministic monitor has the same
winner from corresponding states.  The initial value of ``m`` is left free: it affects only the
first state of a play, and acceptance does not depend on a finite prefix, so every initial value
wins or loses alike (needed because ``is_realizable`` quantifies over the initial ``m``, for all
environment bits and for some system bits).  The test suite checks the equivalence by comparing
omega's answers with mrsynth's on hand-solved and random games.

References
----------
I. Filippidis, S. Dathathri, S. C. Livingston, N. Ozay, R. M. Murray. Control design for hybrid
systems with TuLiP: the Temporal Logic Planning toolbox. IEEE CCA 2016 (omega, ``dd``).
R. Bloem, B. Jobstmann, N. Piterman, A. Pnueli, Y. Sa'ar. Synthesis of Reactive(1) designs.
JCSS 78(3), 2012.
"""

from __future__ import annotations

import contextlib
import io
import logging
import time
from dataclasses import dataclass, field
from typing import Any

from ..errors import MrsynthError, SolverError
from ..game.bits import BitGame
from ..game.game import InitSemantics
from ..logic import ast
from ..solvers.synthesis import SynthesisResult

log = logging.getLogger(__name__)

#: how transition-based goals are made state-based: ``auto`` (as the module doc says) or
#: ``system`` (a system bit for every transition goal, also the environment's)
MEMORY_MODES = ("auto", "system")


def unavailable_reason() -> str | None:
    """Why omega cannot run here, or ``None`` when it can."""
    try:
        import omega.games.gr1  # noqa: F401
        import omega.symbolic.temporal  # noqa: F401
    except ImportError as exc:
        return f"omega is not installed ({exc}); pip install 'mrsynth[peers]'"
    return None


@dataclass
class OmegaGame:
    """A bit-level game as omega's automaton, and how its variables map back.

    Attributes
    ----------
    automaton
        The :class:`omega.symbolic.temporal.Automaton`, ready for ``solve_streett_game``.
    names
        mrsynth bit name -> omega identifier.
    env_memory, sys_memory
        The memory bits added for transition-based goals (omega identifiers).
    """

    automaton: Any
    names: dict[str, str]
    env_memory: list[str] = field(default_factory=list)
    sys_memory: list[str] = field(default_factory=list)


class _Compiler:
    """mrsynth formulas -> BDDs of an omega automaton (memoised by node identity)."""

    def __init__(self, aut, names: dict[str, str]) -> None:
        self.aut = aut
        self.bdd = aut.bdd
        self.names = names
        self.memo: dict[int, Any] = {}
        self.keep: list[Any] = []  # keeps memoised nodes alive, so that ids stay unique

    def __call__(self, f: ast.Formula):
        key = id(f)
        if key in self.memo:
            return self.memo[key]
        u = self._build(f)
        self.memo[key] = u
        self.keep.append(f)
        return u

    def _build(self, f):
        b = self.bdd
        if isinstance(f, ast.Const):
            return b.true if f.value else b.false
        if isinstance(f, ast.Var):
            name = self.names[f.name]
            return b.var(name + "'" if f.primed else name)
        if isinstance(f, ast.Not):
            return ~self(f.arg)
        if isinstance(f, ast.And):
            u = b.true
            for a in f.args:
                u &= self(a)
            return u
        if isinstance(f, ast.Or):
            u = b.false
            for a in f.args:
                u |= self(a)
            return u
        if isinstance(f, ast.Implies):
            return self(f.left).implies(self(f.right))
        if isinstance(f, ast.Iff):
            return self(f.left).equiv(self(f.right))
        if isinstance(f, ast.Xor):
            return ~self(f.left).equiv(self(f.right))
        if isinstance(f, (ast.AtMostOne, ast.ExactlyOne)):
            none, one = b.true, b.false
            for a in f.args:
                u = self(a)
                one = (one & ~u) | (none & u)
                none = none & ~u
            return one if isinstance(f, ast.ExactlyOne) else (none | one)
        raise SolverError(f"omega peer: cannot translate {ast.to_text(f)} (not a bit-level "
                          f"formula)")


def _mentions(f: ast.Formula, names: set[str], primed: bool) -> bool:
    return any(n in names and p == primed for n, p in ast.variables(f))


def to_omega(bitgame: BitGame, *, memory: str = "auto") -> OmegaGame:
    """Translate ``bitgame`` to an omega automaton (see the module doc for the construction).

    Parameters
    ----------
    bitgame
        The bit-level game.
    memory
        ``"auto"``: environment goals that do not read ``y'`` get environment memory bits;
        ``"system"``: every transition goal gets a system memory bit.

    Raises
    ------
    SolverError
        When omega is not installed or a formula is not bit-level.
    """
    reason = unavailable_reason()
    if reason:
        raise SolverError(reason)
    if memory not in MEMORY_MODES:
        raise MrsynthError(f"unknown memory mode {memory!r} (choose from "
                           f"{', '.join(MEMORY_MODES)})")
    from omega.symbolic import temporal as trl

    game = bitgame.game
    names = {b: f"x{k}" for k, b in enumerate(bitgame.input_bits)}
    names.update({b: f"y{k}" for k, b in enumerate(bitgame.output_bits)})
    outputs = set(bitgame.output_bits)
    primed_any = set(bitgame.state_bits)

    env_goals, sys_goals = list(game.env_liveness), list(game.sys_liveness)
    env_mem: list[tuple[str, ast.Formula]] = []
    sys_mem: list[tuple[str, ast.Formula]] = []
    env_state_goals: list[ast.Formula | str] = []
    sys_state_goals: list[ast.Formula | str] = []
    for i, g in enumerate(env_goals):
        if not _mentions(g, primed_any, True):
            env_state_goals.append(g)
        elif memory == "auto" and not _mentions(g, outputs, True):
            env_mem.append((f"me{i}", g))
            env_state_goals.append(f"me{i}")
        else:
            sys_mem.append((f"mx{i}", g))
            env_state_goals.append(f"mx{i}")
    for j, g in enumerate(sys_goals):
        if not _mentions(g, primed_any, True):
            sys_state_goals.append(g)
        else:
            sys_mem.append((f"ms{j}", g))
            sys_state_goals.append(f"ms{j}")

    aut = trl.Automaton()
    env_vars = [names[b] for b in bitgame.input_bits] + [m for m, _ in env_mem]
    sys_vars = [names[b] for b in bitgame.output_bits] + [m for m, _ in sys_mem]
    aut.declare_variables(**{v: "bool" for v in env_vars + sys_vars})
    aut.varlist = {"env": env_vars, "sys": sys_vars}
    aut.prime_varlists()
    tr = _Compiler(aut, names)
    b = aut.bdd

    def memory_constraints(pairs):
        u = b.true
        for m, g in pairs:
            u &= b.var(m + "'").equiv(tr(g))
        return u

    theta_e, theta_s = tr(game.theta_e), tr(game.theta_s)
    if game.init_semantics is InitSemantics.ROBOTICS:
        aut.init["env"], aut.init["sys"] = theta_e & theta_s, b.true
        aut.qinit = r"\A \A"
    else:
        aut.init["env"], aut.init["sys"] = theta_e, theta_s
        aut.qinit = r"\A \E"
    aut.action["env"] = tr(game.rho_e) & memory_constraints(env_mem)
    aut.action["sys"] = tr(game.rho_s) & memory_constraints(sys_mem)

    def state_goal(g):
        return b.var(g) if isinstance(g, str) else tr(g)

    # omega's Streett form: /\_i <>[] hold_i  \/  /\_j []<> goal_j, hold_i = !J^e_i
    aut.win["<>[]"] = [~state_goal(g) for g in env_state_goals] or [b.false]
    aut.win["[]<>"] = [state_goal(g) for g in sys_state_goals] or [b.true]
    aut.moore = False
    aut.plus_one = False
    return OmegaGame(aut, names, [m for m, _ in env_mem], [m for m, _ in sys_mem])


def solve(bitgame: BitGame, *, strategy: bool = False, memory: str = "auto") -> SynthesisResult:
    """Decide realizability of ``bitgame`` with omega.

    ``strategy`` is accepted for a uniform interface; omega's transducer is not built (its BDD
    form is not an explicit strategy the verifier could check), so the result has none.  The
    time covers the translation, omega's fixpoint and the initial-condition check.

    Raises
    ------
    SolverError
        When omega is not installed.
    """
    from omega.games import gr1

    start = time.perf_counter()
    og = to_omega(bitgame, memory=memory)
    translated = time.perf_counter()
    aut = og.automaton
    z, _, _ = gr1.solve_streett_game(aut)
    with contextlib.redirect_stdout(io.StringIO()):  # is_realizable prints when it fails
        realizable = bool(gr1.is_realizable(z, aut))
    end = time.perf_counter()
    stats = {"translate_seconds": translated - start, "solve_seconds": end - translated,
             "bdd_nodes": len(aut.bdd), "memory_bits": len(og.env_memory) + len(og.sys_memory)}
    log.debug("omega: %s in %.3f s", realizable, end - start)
    return SynthesisResult(realizable=realizable, solver="omega", seconds=end - start,
                           stats=stats)
