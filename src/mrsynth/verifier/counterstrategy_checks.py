"""Checks of an environment counterstrategy: it has an initial input the system cannot answer
(or, with robotics semantics, one initial node), every node fixes one environment move and keeps
every system reply allowed by ``rho_s`` as a successor, a node without successors is a dead end
for the system, and every cycle meets every environment goal and misses some system goal
(checks 1, 3 and 4 of :mod:`mrsynth.verifier`)."""

from __future__ import annotations

from typing import Any

from ..controller.strategy import Strategy
from ..game.bits import BitGame
from ..logic import ast
from .checker import Checker
from .report import DEFAULT_MAX_PER_CHECK, Report
from .three_valued import allowed_assignments


def verify_counterstrategy(bitgame: BitGame, strategy: Strategy, *,
                           max_per_check: int = DEFAULT_MAX_PER_CHECK,
                           monitor: Any = None) -> Report:
    """Check that an environment counterstrategy wins the game against every system.

    Parameters
    ----------
    bitgame
        The bit-level game.
    strategy
        A strategy of kind ``"counterstrategy"`` over ``bitgame.state_bits``.  Its ``meta`` may
        hold ``"initial_inputs"`` (a list of 0/1: the environment's initial input when no
        output satisfies ``theta_s`` for it) and ``"dead_end_moves"`` (``{node_id: [0/1 ...]}``:
        the environment's move at a node where the system then has no reply).
    max_per_check
        How many problems of one kind to list before summing up the rest.
    monitor
        The deadline, asked between nodes: an object with ``check(stage, **info)`` that raises
        once out of time (a :class:`mrsynth.solvers.progress.Monitor`); ``None`` for none.

    Returns
    -------
    Report

    Raises
    ------
    StrategyError
        If the strategy is a system strategy or does not fit the game.
    """
    return CounterstrategyChecker(bitgame, strategy, max_per_check, monitor).run()


class CounterstrategyChecker(Checker):
    """The checks of a counterstrategy of the environment."""

    kind = "counterstrategy"

    # ------------------------------------------------------------------ (1) initial states
    def _check_initial_coverage(self, good: list[int], *, robotics: bool) -> None:
        if not robotics:
            self._initial_forall_exists(good)
        elif not good:
            self.problems.add("initial", "no initial node satisfies env_init & sys_init "
                              "(robotics initial semantics)")

    def _initial_forall_exists(self, good: list[int]) -> None:
        candidates: dict[tuple[bool, ...], None] = {}
        given = self.strategy.meta.get("initial_inputs")
        if given is not None:
            x = self._bits_or_problem(given, self.n_in, "meta['initial_inputs']")
            if x is not None:
                candidates[x] = None
        for nid in good:
            candidates[self.states[nid][: self.n_in]] = None
        free = [(b, False) for b in self.outputs]
        notes: list[str] = []
        for x in candidates:
            fixed = {(b, False): v for b, v in zip(self.inputs, x)}
            shown = self._values(dict(zip(self.inputs, x)), ("env",))
            if not ast.evaluate(self.game.theta_e, fixed):
                notes.append(f"input {shown} violates env_init")
                continue
            covered = {self.states[nid][self.n_in:] for nid in good
                       if self.states[nid][: self.n_in] == x}
            gap = next(allowed_assignments(self.game.theta_s, fixed, free, exclude=covered), None)
            if gap is None:
                self.checked["initial_inputs"] = 1
                return
            y = [gap[k] for k in free]
            notes.append(f"input {shown} lacks an initial node for the output "
                         f"{self._move_text(y, 'sys')}")
        self.checked["initial_inputs"] = len(candidates)
        detail = "; ".join(notes) if notes else "no initial node and no meta['initial_inputs']"
        self.problems.add("initial", "no initial input x with env_init(x) has an initial node for "
                          f"every output y with sys_init(x, y): {detail}")

    # ------------------------------------------------------------------ (3) replies
    def _dead_end_move(self, s: int) -> tuple[bool, ...] | None:
        moves = self.strategy.meta.get("dead_end_moves") or {}
        value = moves.get(s, moves.get(str(s)))
        if value is None:
            return None
        return self._bits_or_problem(value, self.n_in, f"meta['dead_end_moves'][{s}]")

    def _check_moves(self) -> None:
        rho_e, rho_s = self.game.rho_e, self.game.rho_s
        free_out = [(b, True) for b in self.outputs]
        free_in = [(b, True) for b in self.inputs]
        replies = dead_ends = 0
        for count, s in enumerate(self.states, 1):
            self._tick("moves", count)
            moves = {self.states[t][: self.n_in] for t in self.succ[s]}
            if len(moves) > 1:
                shown = ", ".join(self._move_text(m, "env") for m in sorted(moves))
                self.problems.add("reply", f"the successors {self.succ[s]} of {self._node(s)} "
                                  f"disagree on the environment's move: {shown}")
                continue
            if moves:
                (move,) = moves
                fixed = {**self.now[s], **{(b, True): v for b, v in zip(self.inputs, move)}}
                covered = {self.states[t][self.n_in:] for t in self.succ[s]}
                replies += sum(1 for t in self.succ[s] if self.rho_s_ok[(s, t)])
                gaps = self._gaps(rho_s, fixed, free_out, covered)
                for reply in self._named_gaps("reply", gaps, s, "system replies"):
                    replies += 1
                    self.problems.add("reply", f"{self._node(s)}: after the environment move "
                                      f"{self._move_text(move, 'env')} the system reply "
                                      f"{self._move_text(reply, 'sys')} allowed by sys_safety has "
                                      "no successor")
                continue
            # No successors: the environment must have a move that leaves the system no reply.
            dead_ends += 1
            move = self._dead_end_move(s)
            if move is None:
                if next(self._gaps(rho_e, self.now[s], free_in, ()), None) is None:
                    self.problems.add("dead-end", f"the environment has no move allowed by "
                                      f"env_safety at {self._node(s)} (it loses there)")
                else:
                    self.problems.add("dead-end", f"{self._node(s)} has no successors and "
                                      "meta['dead_end_moves'] gives no environment move for it")
                continue
            fixed = {**self.now[s], **{(b, True): v for b, v in zip(self.inputs, move)}}
            if not self._holds(rho_e, fixed):
                self.problems.add("dead-end", f"the dead-end move {self._move_text(move, 'env')} "
                                  f"at {self._node(s)} violates env_safety")
            reply = next(self._gaps(rho_s, fixed, free_out, ()), None)
            if reply is not None:
                self.problems.add("dead-end", f"{self._node(s)} has no successors, but after the "
                                  f"dead-end move {self._move_text(move, 'env')} the system may "
                                  f"reply {self._move_text(reply, 'sys')}")
        self.checked["sys_replies"] = replies
        self.checked["dead_ends"] = dead_ends

    # ------------------------------------------------------------------ (4) liveness
    def _check_liveness(self) -> None:
        env_goals = self.game.env_goals
        live, je, js = self._live_goal_values(self.rho_s_ok)
        components = 0
        for i, goal, nodes, internal in self._cycles_avoiding(env_goals, je, live):
            components += 1
            self.problems.add("liveness", "a cycle avoids "
                              f"{self._goal('environment', i, goal)}: nodes "
                              f"{self._ids(nodes)}; {self._witness(internal, [])}")
        for nodes, internal in self._cyclic_components(live):
            components += 1
            meeting = self._meeting(internal, js)
            if all(e is not None for e in meeting):
                self.problems.add("liveness", "a cycle meets every system goal: nodes "
                                  f"{self._ids(nodes)}; {self._witness(internal, meeting)}")
        self.checked["cyclic_components"] = components


