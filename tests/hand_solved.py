"""Tiny GR(1) games whose answers are worked out by hand, shared by the conformance tests.

Each function returns a finite-domain :class:`~mrsynth.game.game.Game`; its docstring argues the
expected answer, and :data:`EXPECTED` lists it (True: realizable).
"""

from __future__ import annotations

from mrsynth.logic import ast
from mrsynth.game.bits import int_variable
from mrsynth.game.game import Game, InitSemantics, Variable

x, y = ast.Var("x"), ast.Var("y")
x1, x2 = ast.Var("x1"), ast.Var("x2")
xp, yp = ast.Var("x", True), ast.Var("y", True)
X = (Variable("x", "env"),)
Y = (Variable("y", "sys"),)


def copy_with_assumption() -> Game:
    """y' <-> x', goal []<>y, assumption []<>x.

    Realizable: y copies x, and the environment promises x infinitely often, so y recurs.
    """
    return Game(X, Y, sys_safety=(ast.Iff(yp, xp),), env_liveness=(x,), sys_liveness=(y,))


def copy_without_assumption() -> Game:
    """y' <-> x', goal []<>y, no assumption.

    Unrealizable: the environment keeps x false forever, so y is false from the second step on.
    """
    return Game(X, Y, sys_safety=(ast.Iff(yp, xp),), sys_liveness=(y,))


def free_goal() -> Game:
    """No constraints, goal []<>y.  Realizable: the system sets y in every step."""
    return Game(X, Y, sys_liveness=(y,))


def system_dead_end() -> Game:
    """rho_s = y' & !y'.  Unrealizable: the system has no move, and a dead end loses (slugs)."""
    return Game(X, Y, sys_safety=(ast.conj(yp, ast.neg(yp)),))


def environment_dead_end() -> Game:
    """rho_e = false, goal []<>false.

    Realizable: in every state the environment has no move allowed by its safety, and a state in
    which the environment is stuck is won by the system, whatever the system's goals.
    """
    return Game(X, Y, env_safety=(ast.FALSE,), sys_liveness=(ast.FALSE,))


def environment_init_unsatisfiable() -> Game:
    """theta_e = x & !x, goal []<>false.  Realizable: the implication holds vacuously."""
    return Game(X, Y, env_init=(ast.conj(x, ast.neg(x)),), sys_liveness=(ast.FALSE,))


def system_init_unsatisfiable() -> Game:
    """theta_s = false.  Unrealizable: no initial output exists for any initial input."""
    return Game(X, Y, sys_init=(ast.FALSE,))


def toggle_transition_goal() -> Game:
    """Goal []<>(y ^ y') (transition-based).  Realizable: the system flips y in every step."""
    return Game(X, Y, sys_liveness=(ast.Xor(y, yp),))


def frozen_transition_goal() -> Game:
    """rho_s = y' <-> y, goal []<>(y ^ y').

    Unrealizable: y can never change, so the transition goal never holds (a state-based reading
    of the goal, []<>y, would be realizable from y = 1: this game tells the two apart).
    """
    return Game(X, Y, sys_safety=(ast.Iff(yp, y),), sys_liveness=(ast.Xor(y, yp),))


def environment_must_break_assumption() -> Game:
    """rho_e = !x', assumption []<>x, goal []<>false.

    Realizable: the environment can never meet its own liveness assumption (x is false after the
    first step), so every play satisfies the implication; the environment loses only by
    violating its assumptions.
    """
    return Game(X, Y, env_safety=(ast.neg(xp),), env_liveness=(x,), sys_liveness=(ast.FALSE,))


def transition_assumption() -> Game:
    """rho_s = y' -> x', assumption []<>(x & !x'), goal []<>(y & !y').

    Realizable: the environment promises infinitely many falling edges of x.  The system keeps
    y = x' (allowed by rho_s); every falling edge of x is then a falling edge of y.  Needs the
    assumption to be read on transitions.
    """
    return Game(X, Y, sys_safety=(ast.implies(yp, xp),),
                env_liveness=(ast.conj(x, ast.neg(xp)),),
                sys_liveness=(ast.conj(y, ast.neg(yp)),))


def two_goals_need_memory() -> Game:
    """Goals []<>y and []<>!y.  Realizable, and only with memory of the goal pursued next."""
    return Game(X, Y, sys_liveness=(y, ast.neg(y)))


def environment_reads_outputs() -> Game:
    """rho_e = y -> !x', rho_s = y' -> x', goal []<>y.

    Unrealizable: y' needs x', and the environment may always answer y = 1 with x' = 0 and
    y = 0 with x' = 0 too (nothing obliges it to raise x): with no assumption, x stays 0.
    """
    return Game(X, Y, env_safety=(ast.implies(y, ast.neg(xp)),),
                sys_safety=(ast.implies(yp, xp),), sys_liveness=(y,))


def two_assumptions_one_useful() -> Game:
    """rho_s = y' -> x1', assumptions []<>x1 and []<>x2, goal []<>y.

    Realizable: y may rise exactly when x1 does, which the first assumption makes recur.
    """
    return Game((Variable("x1", "env"), Variable("x2", "env")), Y,
                sys_safety=(ast.implies(yp, ast.Var("x1", True)),),
                env_liveness=(x1, x2), sys_liveness=(y,))


def wrong_assumption() -> Game:
    """rho_s = y' -> x1', assumption []<>x2 only, goal []<>y.

    Unrealizable: the environment meets []<>x2 while keeping x1 false, so y never rises.
    """
    return Game((Variable("x1", "env"), Variable("x2", "env")), Y,
                sys_safety=(ast.implies(yp, ast.Var("x1", True)),),
                env_liveness=(x2,), sys_liveness=(y,))


def frozen_output_forall_exists() -> Game:
    """rho_s = y' <-> y, goal []<>y, theta_s = true, slugs' default initial semantics.

    Realizable: the system chooses y = 1 initially and keeps it.
    """
    return Game(X, Y, sys_safety=(ast.Iff(yp, y),), sys_liveness=(y,))


def frozen_output_robotics() -> Game:
    """The same game under robotics initial semantics.

    Unrealizable: every state satisfying both initial conditions must be winning, and the
    state with y = 0 is not (y stays 0 for ever).
    """
    return frozen_output_forall_exists().with_semantics(InitSemantics.ROBOTICS)


def counter_with_range() -> Game:
    """System counter n in 0..2 with n' = n + 1 or (n = 2 and n' = 0), goal []<>(n = 2).

    Realizable: the counter runs 0, 1, 2, 0, ...  Its binary encoding has a fourth pattern (3)
    that the range constraint forbids the system to use.
    """
    n, np_ = ast.IntVar("n"), ast.IntVar("n", True)
    step = ast.disj(ast.Compare("=", np_, ast.Add(n, ast.IntConst(1))),
                    ast.conj(ast.Compare("=", n, ast.IntConst(2)),
                             ast.Compare("=", np_, ast.IntConst(0))))
    return Game(X, (int_variable("n", "sys", 0, 2),), sys_init=(ast.Compare("=", n, ast.IntConst(0)),),
                sys_safety=(step,), sys_liveness=(ast.Compare("=", n, ast.IntConst(2)),))


def chase_environment_integer() -> Game:
    """Env e in 0..2 moves by at most 1 per step; the system must keep s' = e' exactly.

    rho_s = (s' = e'), goal []<>(s = 0), assumption []<>(e < 1).  Realizable: s mirrors e, and e
    is 0 infinitely often by assumption.  Without the assumption (see the next game) it is not.
    """
    return _chase(with_assumption=True)


def chase_without_assumption() -> Game:
    """As above without the assumption.  Unrealizable: e may stay at 2 for ever."""
    return _chase(with_assumption=False)


def _chase(*, with_assumption: bool) -> Game:
    e, ep = ast.IntVar("e"), ast.IntVar("e", True)
    s, sp = ast.IntVar("s"), ast.IntVar("s", True)
    near = ast.conj(ast.Compare("<=", ep, ast.Add(e, ast.IntConst(1))),
                    ast.Compare("<=", e, ast.Add(ep, ast.IntConst(1))))
    return Game((int_variable("e", "env", 0, 2),), (int_variable("s", "sys", 0, 2),),
                env_safety=(near,), sys_safety=(ast.Compare("=", sp, ep),),
                env_liveness=(ast.Compare("<", e, ast.IntConst(1)),) if with_assumption else (),
                sys_liveness=(ast.Compare("=", s, ast.IntConst(0)),))


EXPECTED = {
    copy_with_assumption: True,
    copy_without_assumption: False,
    free_goal: True,
    system_dead_end: False,
    environment_dead_end: True,
    environment_init_unsatisfiable: True,
    system_init_unsatisfiable: False,
    toggle_transition_goal: True,
    frozen_transition_goal: False,
    environment_must_break_assumption: True,
    transition_assumption: True,
    two_goals_need_memory: True,
    environment_reads_outputs: False,
    two_assumptions_one_useful: True,
    wrong_assumption: False,
    frozen_output_forall_exists: True,
    frozen_output_robotics: False,
    counter_with_range: True,
    chase_environment_integer: True,
    chase_without_assumption: False,
}
