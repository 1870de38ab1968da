"""The interface every back end implements: sets of states and the controllable predecessor.

The GR(1) fixpoint (:mod:`mrsynth.solvers.fixpoint`) is written once against :class:`Backend`.
A back end chooses how to represent a set of states of the bit-level game (a numpy mask over the
reachable states, CNF/circuits for SAT, z3 terms for SMT) and implements

* the Boolean algebra of sets: :meth:`~Backend.true`, :meth:`~Backend.false`,
  :meth:`~Backend.from_formula`, :meth:`~Backend.conj`, :meth:`~Backend.disj`,
  :meth:`~Backend.neg`, :meth:`~Backend.is_empty`, :meth:`~Backend.equal`;
* the controllable predecessor ``cpre(T)(s) = forall x'. rho_e(s, x') -> exists y'.
  rho_s(s, x', y') & T(s, x', y')`` (:meth:`~Backend.cpre`), where the target ``T`` is a formula
  over the transition's bits in which :class:`InSet` leaves stand for sets of states, read in the
  next step (``primed=True``) or the current one;
* the explicit queries strategy extraction needs (membership, moves, replies).

A state is a tuple of 0/1 over ``bitgame.state_bits`` (inputs first); an input (output)
assignment is a tuple over ``bitgame.input_bits`` (``output_bits``).
"""

from __future__ import annotations

import abc
from dataclasses import dataclass
from typing import Any, ClassVar, Iterator, Sequence

from ..logic import ast
from ..game.bits import BitGame

State = tuple[int, ...]
#: an option of :meth:`Backend.answer_moves_refined`: a target and its groups of preferences
RefinedOption = tuple[ast.Formula, Sequence[Sequence[ast.Formula]]]


@dataclass(frozen=True, eq=False)
class InSet:
    """A target leaf: "the state (next state when ``primed``) is in ``set``".

    Compared by identity, so the set object itself is never hashed.
    """

    set: Any
    primed: bool = True


def goal_target(*pairs: tuple[ast.Formula, Any]) -> ast.Formula:
    """``\\/_k (guard_k & set_k')``, the shape of every target of the GR(1) fixpoint."""
    return ast.disj(*(ast.conj(guard, InSet(s)) for guard, s in pairs))


class Backend(abc.ABC):
    """A representation of sets of states of one bit-level game.

    Subclasses declare ``name`` (the registry key) and ``description``; the constructor takes
    the :class:`~mrsynth.game.bits.BitGame` and keyword-only options.
    """

    name: ClassVar[str]
    description: ClassVar[str] = ""
    options: ClassVar[dict[str, str]] = {}

    def __init__(self, bitgame: BitGame) -> None:
        self.bitgame = bitgame
        self.game = bitgame.game
        self.n_inputs = len(bitgame.input_bits)
        self.n_outputs = len(bitgame.output_bits)

    # ------------------------------------------------------------------ algebra of sets
    @abc.abstractmethod
    def true(self) -> Any: ...

    @abc.abstractmethod
    def false(self) -> Any: ...

    @abc.abstractmethod
    def from_formula(self, formula: ast.Formula) -> Any:
        """The set of states satisfying a formula over current (unprimed) bits."""

    @abc.abstractmethod
    def conj(self, a: Any, b: Any) -> Any: ...

    @abc.abstractmethod
    def disj(self, a: Any, b: Any) -> Any: ...

    @abc.abstractmethod
    def neg(self, a: Any) -> Any: ...

    @abc.abstractmethod
    def is_empty(self, a: Any) -> bool: ...

    def subset(self, a: Any, b: Any) -> bool:
        """``a`` is contained in ``b``."""
        return self.is_empty(self.conj(a, self.neg(b)))

    def equal(self, a: Any, b: Any) -> bool:
        return self.subset(a, b) and self.subset(b, a)

    @abc.abstractmethod
    def cpre(self, target: ast.Formula, within: Any | None = None) -> Any:
        """``within & cpre(target)`` (``within`` defaults to every state)."""

    #: whether :meth:`nu` takes ``bound=`` (stop once the iterate is inside ``bound``); the
    #: fixpoint passes it only to back ends that say so
    nu_bound: bool = False

    def nu(self, stable: ast.Formula, guard: ast.Formula, start: Any, *, family: Any = None) -> Any:
        """``nu X. start & cpre(stable | guard & X')``, the inner fixpoint of GR(1).

        ``family`` names a sequence of calls whose ``stable`` targets only grow; back ends may
        reuse what they learned about ``stable`` within a family.  This default is Kleene
        iteration with :meth:`cpre`.
        """
        x = start
        while True:
            x_next = self.cpre(ast.disj(stable, ast.conj(guard, InSet(x))), within=x)
            if self.equal(x_next, x):
                return x
            x = x_next

    def epre(self, target: ast.Formula) -> Any:
        """The environment's predecessor ``exists x'. rho_e & forall y'. rho_s -> target``."""
        return self.neg(self.cpre(ast.neg(target)))

    # ------------------------------------------------------------------ initial conditions
    @abc.abstractmethod
    def uncovered_initial_input(self, good: Any) -> tuple[int, ...] | None:
        """An input ``x`` with theta_e(x) such that no ``y`` has ``(x, y)`` in ``good``; else None."""

    @abc.abstractmethod
    def initial_inputs(self) -> Iterator[tuple[int, ...]]:
        """Every input assignment satisfying theta_e."""

    # ------------------------------------------------------------------ explicit queries
    @abc.abstractmethod
    def states(self, a: Any, *, inputs: tuple[int, ...] | None = None) -> Iterator[State]:
        """The states of ``a`` (with the given inputs, if any), in a deterministic order."""

    def pick(self, a: Any, *, inputs: tuple[int, ...] | None = None) -> State | None:
        return next(iter(self.states(a, inputs=inputs)), None)

    @abc.abstractmethod
    def contains(self, a: Any, state: State) -> bool: ...

    @abc.abstractmethod
    def env_moves(self, state: State) -> Iterator[tuple[int, ...]]:
        """Every ``x'`` with rho_e(state, x'), in a deterministic order."""

    @abc.abstractmethod
    def sys_replies(self, state: State, x_next: tuple[int, ...]) -> Iterator[tuple[int, ...]]:
        """Every ``y'`` with rho_s(state, x_next, y')."""

    @abc.abstractmethod
    def sys_reply(self, state: State, x_next: tuple[int, ...],
                  target: ast.Formula) -> tuple[int, ...] | None:
        """Some ``y'`` with rho_s & target on the transition, or None."""

    def answer_moves(self, state: State, options: Sequence[ast.Formula]
                     ) -> list[tuple[tuple[int, ...], tuple[int, ...] | None, int | None]]:
        """The system's answer to every environment move of ``state``, by preference.

        For every ``x'`` of :meth:`env_moves` (in its order): ``(x', y', k)`` with ``k`` the first
        of ``options`` that some reply satisfies and ``y'`` :meth:`sys_reply`'s reply for it, or
        ``(x', None, None)`` when no option has one.  Back ends may answer all moves at once.
        """
        out: list[tuple[tuple[int, ...], tuple[int, ...] | None, int | None]] = []
        for x_next in self.env_moves(state):
            for k, target in enumerate(options):
                y_next = self.sys_reply(state, x_next, target)
                if y_next is not None:
                    out.append((tuple(x_next), tuple(y_next), k))
                    break
            else:
                out.append((tuple(x_next), None, None))
        return out

    def answer_moves_refined(self, state: State, options: Sequence[RefinedOption]
                             ) -> list[tuple[tuple[int, ...], tuple[int, ...] | None, int | None]]:
        """:meth:`answer_moves` with each option's replies narrowed by preferences.

        ``options`` are ``(target, groups)``; for every move the first option whose target has a
        reply is taken, as in :meth:`answer_moves`, and its replies are then narrowed group by
        group: of a group (a sequence of formulas, most preferred first), the first formula that
        some reply still left satisfies is conjoined, and a group none of whose formulas can be
        met is skipped.  The reply given is :meth:`sys_reply`'s for the narrowed target, so the
        option chosen never depends on the groups, only the reply within it.  This default asks
        :meth:`sys_reply` once per move and formula tried; back ends answer all moves at once.
        """
        out: list[tuple[tuple[int, ...], tuple[int, ...] | None, int | None]] = []
        for x_next in self.env_moves(state):
            for k, (target, groups) in enumerate(options):
                y_next = self.sys_reply(state, x_next, target)
                if y_next is None:
                    continue
                narrowed = target
                for group in groups:
                    for extra in group:
                        stronger = self._narrowed(narrowed, extra)
                        y = self.sys_reply(state, x_next, stronger)
                        if y is not None:
                            y_next, narrowed = y, stronger
                            break
                out.append((tuple(x_next), tuple(y_next), k))
                break
            else:
                out.append((tuple(x_next), None, None))
        return out

    def _narrowed(self, target: ast.Formula, extra: ast.Formula) -> ast.Formula:
        """``target & extra``, one formula object per pair (back ends cache by the object)."""
        cache = self.__dict__.setdefault("_narrowed_targets", {})
        key = (id(target), id(extra))
        hit = cache.get(key)
        if hit is None or hit[0] is not target or hit[1] is not extra:
            hit = cache[key] = (target, extra, ast.conj(target, extra))
        return hit[2]

    @abc.abstractmethod
    def env_choice(self, state: State, target: ast.Formula) -> tuple[int, ...] | None:
        """Some ``x'`` with rho_e such that every rho_s-reply satisfies ``target``, or None."""

    # ------------------------------------------------------------------ reporting
    def stats(self) -> dict[str, Any]:
        """Work figures (solver calls, cubes learned, ...)."""
        return {}
