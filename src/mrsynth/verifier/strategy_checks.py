"""Checks of a system strategy: it covers the initial states, answers every environment move
allowed by ``rho_e`` with exactly one successor, and meets a system goal on every cycle that
meets all the environment's goals (checks 1, 3 and 4 of :mod:`mrsynth.verifier`)."""

from __future__ import annotations

from collections import defaultdict
from typing import Any

from ..controller.strategy import Strategy
from ..game.bits import BitGame
from ..logic import ast
from .checker import Checker
from .report import DEFAULT_MAX_PER_CHECK, Report
from .three_valued import allowed_assignments


def verify_strategy(bitgame: BitGame, strategy: Strategy, *,
                    max_per_check: int = DEFAULT_MAX_PER_CHECK,
                    monitor: Any = None) -> Report:
    """Check that a system strategy wins the game from its initial nodes.

    Parameters
    ----------
    bitgame
        The bit-level game; its ``game`` has Boolean variables only.
    strategy
        A strategy of kind ``"strategy"`` over ``bitgame.state_bits``.
    max_per_check
        How many problems of one kind to list before summing up the rest.
    monitor
        The deadline, asked between nodes: an object with ``check(stage, **info)`` that raises
        once out of time (a :class:`mrsynth.solvers.progress.Monitor`); ``None`` for none.

    Returns
    -------
    Report
        ``ok`` and the problems found; a wrong strategy never raises.

    Raises
    ------
    StrategyError
        If the strategy is a counterstrategy or does not fit the game (other variables, another
        number of inputs).
    """
    return StrategyChecker(bitgame, strategy, max_per_check, monitor).run()


class StrategyChecker(Checker):
    """The checks of a strategy of the system."""

    kind = "strategy"

    # ------------------------------------------------------------------ (1) initial states
    def _check_initial_coverage(self, good: list[int], *, robotics: bool) -> None:
        if robotics:
            self._initial_robotics(good)
        else:
            self._initial_forall_exists(good)

    def _initial_forall_exists(self, good: list[int]) -> None:
        free = [(b, False) for b in self.inputs]
        covered = {self.states[nid][: self.n_in] for nid in good}
        missing = 0
        for x in allowed_assignments(self.game.theta_e, {}, free, exclude=covered):
            if self.problems.full("initial"):
                self.problems.stop("initial")
                break
            missing += 1
            self.problems.add("initial", "no initial node for the initial input "
                              f"{self._values({k[0]: v for k, v in x.items()}, ('env',))} "
                              "(env_init holds; need a node satisfying env_init & sys_init)")
        self.checked["initial_inputs"] = len(covered) + missing

    def _initial_robotics(self, good: list[int]) -> None:
        formula = ast.conj(self.game.theta_e, self.game.theta_s)
        free = [(b, False) for b in self.bits]
        covered = {self.states[nid] for nid in good}
        missing = 0
        for s in allowed_assignments(formula, {}, free, exclude=covered):
            if self.problems.full("initial"):
                self.problems.stop("initial")
                break
            missing += 1
            state = [s[(b, False)] for b in self.bits]
            self.problems.add("initial", f"no initial node for the initial state "
                              f"{self._state_text(state)} (it satisfies env_init & sys_init; "
                              "robotics initial semantics)")
        self.checked["initial_states"] = len(covered) + missing

    # ------------------------------------------------------------------ (3) env moves
    def _check_moves(self) -> None:
        rho_e = self.game.rho_e
        free = [(b, True) for b in self.inputs]
        moves = 0
        for count, s in enumerate(self.states, 1):
            self._tick("moves", count)
            by_move: dict[tuple[bool, ...], list[int]] = defaultdict(list)
            for t in self.succ[s]:
                by_move[self.states[t][: self.n_in]].append(t)
            for move, targets in by_move.items():
                if len(targets) > 1:
                    self.problems.add("env-move", f"{self._node(s)} has {len(targets)} successors "
                                      f"{targets} for the environment move "
                                      f"{self._move_text(move, 'env')} (expected one)")
            moves += sum(1 for t in (ts[0] for ts in by_move.values()) if self.rho_e_ok[(s, t)])
            gaps = self._gaps(rho_e, self.now[s], free, by_move.keys())
            for move in self._named_gaps("env-move", gaps, s, "environment moves"):
                moves += 1
                self.problems.add("env-move", f"{self._node(s)} has no successor for the "
                                  f"environment move {self._move_text(move, 'env')} "
                                  "allowed by env_safety")
        self.checked["env_moves"] = moves

    # ------------------------------------------------------------------ (4) liveness
    def _check_liveness(self) -> None:
        sys_goals = self.game.sys_goals
        live, je, js = self._live_goal_values(self.rho_e_ok)
        masks = self._edge_masks(je, live)
        every = (1 << len(je)) - 1
        components = 0
        for j, goal, nodes, internal in self._cycles_avoiding(sys_goals, js, live):
            components += 1
            met = 0
            for e in internal:
                met |= masks[e]
                if met == every:
                    break
            if met == every:
                meeting = self._meeting(internal, je)
                self.problems.add("liveness", f"a cycle avoids {self._goal('system', j, goal)} "
                                  "while the environment meets all its goals: nodes "
                                  f"{self._ids(nodes)}; {self._witness(internal, meeting)}")
        self.checked["cyclic_components"] = components

