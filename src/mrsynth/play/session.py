"""The state of one interactive play of an explicit controller, in the task's names.

A :class:`Session` holds a strategy or a counterstrategy (:class:`~mrsynth.controller.strategy.Strategy`)
and the play so far, a path through its nodes from an initial node.  The user plays the side
the controller leaves open:

* a **strategy** (the task is realizable): the user plays the *environment*.  At each step the
  moves are the assignments of the inputs (each sensor, and with interleaved motion each
  robot's completion, ``robot.in`` becoming the region it heads to); the strategy has exactly one
  successor for each move the environment's assumptions allow, which gives the controller's
  answer at once.
* a **counterstrategy** (unrealizable): the user plays the *system* against the environment's
  winning move, which the node fixes.  The moves are the robots' next regions (their heading
  with interleaved motion, their location one at a time: the region they are in and its
  neighbours) and actions; every move the system's safety allows is a successor, and a move that
  breaks a safety line is offered all the same, marked with the lines it breaks.

A move is a mapping from the task's names of the player's variables (``robot1.glass``,
``robot2.in``, ``robot1.heading``, ``robot1.camera``) to their next values (region names and
Booleans); names left out keep their value.  Every change of the play (step, undo, restart)
gets a new :attr:`Session.state_id`, and a move must name the state it was chosen in, so that a
move chosen in a state that is gone is refused (:class:`~mrsynth.errors.StaleStateError`).

The session is not thread-safe: the server holds a lock around it.
"""

from __future__ import annotations

import itertools
import logging
from collections import deque
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from ..controller.strategy import Strategy, StrategyNode
from ..encodings import names
from ..errors import IllegalMoveError, PlayError, StaleStateError
from ..explanation.candidates import Candidate, candidates
from ..game.bits import BitGame
from ..logic import ast
from ..pictures.workspace import goal_places
from ..sim.render import style
from ..task.task import Task

log = logging.getLogger(__name__)

#: Moves listed at one step at most: beyond this product of the variables' options only the
#: legal moves are listed (a move given by its values is still checked and explained).
MAX_MOVES = 256
#: Nodes of a controller over which the goal ranks, the fewest steps to a goal and the goals out
#: of reach are computed (larger ones show none: every step of the graph is evaluated once, some
#: 2 ms per node).
MAX_RANKED_NODES = 5_000

Value = str | bool | int


@dataclass(frozen=True)
class Move:
    """One move of the player at one step.

    Attributes
    ----------
    values
        The player's next values by the task's names.
    label
        The move in words (what changes).
    node
        The node it leads to, ``None`` when the move is illegal.
    broken
        The lines it breaks (``Candidate.to_json`` with a ``label``).
    """

    values: dict[str, Value]
    label: str
    node: int | None
    broken: tuple[dict[str, Any], ...] = ()

    @property
    def legal(self) -> bool:
        return self.node is not None

    def to_json(self) -> dict[str, Any]:
        return {"values": dict(self.values), "label": self.label, "legal": self.legal,
                "node": self.node, "broken": [dict(b) for b in self.broken]}


@dataclass(frozen=True)
class Step:
    """One step of the play: the player's move, the controller's answer, the node reached.

    With a counterstrategy the answer (the environment's move) comes first in the step: the
    environment moves, then the system replies.
    """

    node: int
    values: dict[str, Value]
    label: str
    answer: str

    def to_json(self) -> dict[str, Any]:
        return {"node": self.node, "values": dict(self.values), "label": self.label,
                "answer": self.answer}


class Vocabulary:
    """The task's names of a bit-level game's variables, and states read in them.

    Region variables are named by the robot proposition that tests them (``robot1.in``,
    ``robot1.heading``; one robot at a time both test ``loc_robot1``, named ``robot1.in``),
    sensors and actions ``robot.name``; a game made from a slugs file keeps its variable names.
    """

    def __init__(self, bitgame: BitGame) -> None:
        meta = bitgame.source.meta
        task = meta.get("task")
        self.task: Task | None = task if isinstance(task, Task) else None
        self.bitgame = bitgame
        self.name: dict[str, str] = {}
        #: region variable -> (robot, "in" or "heading")
        self.region_of: dict[str, tuple[str, str]] = {}
        #: robot -> "in"/"heading" -> variable
        self.robot_vars: dict[str, dict[str, str]] = {}
        if self.task is not None:

            for robot, roles in meta.get("region_variables", {}).items():
                self.robot_vars[robot] = dict(roles)
                for role in ("in", "heading"):
                    var = roles.get(role)
                    if var is not None and var not in self.region_of:
                        self.region_of[var] = (robot, role)
                        self.name[var] = f"{robot}.{role}"
            for r in self.task.robots:
                for p in r.sensors + r.actions:
                    self.name[names.proposition(r.name, p)] = f"{r.name}.{p}"
        for v in bitgame.source.variables:
            self.name.setdefault(v.name, v.name)
        self.var = {n: v for v, n in self.name.items()}
        self.inputs = tuple(v.name for v in bitgame.source.inputs)
        self.outputs = tuple(v.name for v in bitgame.source.outputs)

    def values(self, state: Sequence[int]) -> dict[str, Value]:
        """The finite-domain values of a bit state, by variable."""
        return self.bitgame.decode_state(state)

    def named(self, values: Mapping[str, Value]) -> dict[str, Value]:
        """Values by variable -> values by the task's names."""
        return {self.name[v]: x for v, x in values.items()}

    def robots(self, values: Mapping[str, Value]) -> list[dict[str, Any]]:
        """Per robot: the region it is in, the one it heads to, whether it is moving."""
        out = []
        for robot, roles in self.robot_vars.items():
            here = values.get(roles["in"])
            to = values.get(roles.get("heading", roles["in"]))
            out.append({"name": robot, "in": here, "heading": to, "moving": here != to})
        return out

    def change_words(self, before: Mapping[str, Value], after: Mapping[str, Value],
                     variables: Sequence[str], *, sensed_next: Mapping[str, Value] | None = None
                     ) -> list[str]:
        """The changes of ``variables`` from ``before`` to ``after`` in words."""
        words = []
        for var in variables:
            old, new = before.get(var), after.get(var)
            if old == new:
                continue
            if var in self.region_of:
                robot, role = self.region_of[var]
                if role == "in" and var in self.inputs:
                    words.append(f"{robot} arrives in {new}")
                elif role == "in":
                    words.append(f"{robot} moves to {new}")
                else:
                    here = (sensed_next or after).get(self.robot_vars[robot]["in"])
                    words.append(f"{robot} stays in {new}" if new == here
                                 else f"{robot} heads to {new}")
            elif isinstance(new, bool):
                words.append(f"{self.name[var]} {'on' if new else 'off'}")
            else:
                words.append(f"{self.name[var]} = {new}")
        return words

    def state_words(self, values: Mapping[str, Value], *, every: bool = False) -> str:
        """A node's state in short words: ``robot1 r1→r2 · robot2 r6 · robot1.glass`` (the
        Booleans that hold; with ``every`` each as ``on`` or ``off``)."""
        parts = []
        for robot in self.robot_vars:
            r = next(x for x in self.robots(values) if x["name"] == robot)
            parts.append(f"{robot} {r['in']}" + (f"→{r['heading']}" if r["moving"] else ""))
        for var, x in values.items():
            if var in self.region_of:
                continue
            if isinstance(x, bool):
                if every:
                    parts.append(f"{self.name[var]} {'on' if x else 'off'}")
                elif x:
                    parts.append(self.name[var])
            else:
                parts.append(f"{self.name[var]}={x}")
        return " · ".join(parts)


def _bit_env(bits: Sequence[str], state: Sequence[int], nxt: Sequence[int]) -> dict:
    env = {(b, False): bool(v) for b, v in zip(bits, state)}
    env.update({(b, True): bool(v) for b, v in zip(bits, nxt)})
    return env


def _short(line: Mapping[str, Any]) -> str:
    """A line in few words: ``robot2.in(r4) (line 32)``, or a group's name."""
    if line.get("section") == "motion":
        return f"{line['name']} (motion)"
    return line["formula"] + (f" (line {line['line']})" if line.get("line") else "")


def _line_json(c: Candidate, file: str | None) -> dict[str, Any]:
    out = c.to_json()
    out["label"] = c.label(file)
    out["short"] = _short(out)
    return out


@dataclass
class _Context:
    """What the moves at one node are judged against."""

    node: StrategyNode
    values: dict[str, Value]
    by_state: dict[tuple[int, ...], int]
    by_inputs: dict[tuple[int, ...], int]
    x_next: tuple[int, ...] | None = None  # counterstrategy: the environment's next inputs
    opponent: dict[str, Value] | None = None
    opponent_label: str = ""
    sensed_next: dict[str, Value] | None = None


@dataclass
class _NodeMoves:
    moves: list[Move]
    truncated: bool
    opponent: dict[str, Value] | None = None  # counterstrategy: the environment's next inputs
    opponent_label: str = ""


class Session:
    """One play of ``controller`` on ``bitgame``.

    Parameters
    ----------
    bitgame
        The game the controller is for.
    controller
        A strategy (the user plays the environment) or a counterstrategy (the user plays the
        system).
    spec
        The specification file, for naming lines (``file:line``).

    Raises
    ------
    PlayError
        When the controller has no initial node or does not fit the game.
    """

    def __init__(self, bitgame: BitGame, controller: Strategy, *, spec: str | None = None
                 ) -> None:
        if not controller.initial:
            raise PlayError(f"the {controller.kind} has no initial node: nothing to play")
        if tuple(controller.variables) != tuple(bitgame.state_bits):
            raise PlayError(f"the {controller.kind}'s variables are not the game's state bits "
                            "(another encoding or region encoding?)")
        self.bitgame = bitgame
        self.controller = controller
        self.spec = spec
        self.words = Vocabulary(bitgame)
        self.counter = controller.kind == "counterstrategy"
        self.player = "system" if self.counter else "environment"
        self.mine = self.words.outputs if self.counter else self.words.inputs
        self._bits = bitgame.state_bits
        self._n_in = len(bitgame.input_bits)
        self._lines = [c for c in candidates(bitgame, "sys" if self.counter else "env")
                       if c.part.endswith("_safety")]
        self._line_formulas = [[getattr(bitgame.game, p)[k] for p, k in c.slots]
                               for c in self._lines]
        self._goal_lines = self._goal_candidates()
        self._moves: dict[int, _NodeMoves] = {}
        self._ranks: dict[int, dict[int, int]] = {}
        self._distance: dict[int, dict[int, int]] = {}
        self._edges: dict[int, list[tuple[int, tuple[bool, ...], tuple[bool, ...]]]] | None = None
        self._unmet_from: dict[int, tuple[int, ...]] = {}
        self.explanation: Any = None
        self.explanation_error: str | None = None
        self.state_id = 1
        self.path: list[int] = [controller.initial[0]]
        self.steps: list[Step] = []

    # ------------------------------------------------------------------ names and goals
    def _goal_candidates(self) -> list[dict[str, Any]]:
        """Per system goal of the game: its line (``Candidate.to_json`` with a label)."""
        src = self.bitgame.source
        lines = [c for c in candidates(self.bitgame, "sys") if c.part == "sys_liveness"]
        if len(lines) == len(src.sys_liveness) and lines:
            out = [_line_json(c, self.spec) for c in lines]
        else:
            out = [{"section": "sys_liveness", "line": None, "formula": ast.to_text(g),
                    "label": f"sys_liveness: {ast.to_text(g)}"}
                   for g in src.sys_liveness or (ast.TRUE,)]
        for k, g in enumerate(out, start=1):
            g["goal"] = k
            g["short"] = _short(g)
        return out

    @property
    def goals(self) -> list[dict[str, Any]]:
        """The system's goals (liveness guarantees), each with its line."""
        return list(self._goal_lines)

    @property
    def node(self) -> StrategyNode:
        """The current node."""
        return self.controller.nodes[self.path[-1]]

    def goals_met(self, state: Sequence[int], nxt: Sequence[int]) -> list[bool]:
        """Which system goals the transition ``state -> nxt`` meets."""
        env = _bit_env(self._bits, state, nxt)
        return [bool(ast.evaluate(g, env)) for g in self.bitgame.game.sys_goals]

    def env_goals_met(self, state: Sequence[int], nxt: Sequence[int]) -> list[bool]:
        """Which environment goals (assumed liveness) the transition ``state -> nxt`` meets."""
        env = _bit_env(self._bits, state, nxt)
        return [bool(ast.evaluate(g, env)) for g in self.bitgame.game.env_goals]

    # ------------------------------------------------------------------ moves
    def _options(self, var: str, values: Mapping[str, Value],
                 sensed_next: Mapping[str, Value] | None) -> list[Value]:
        """The values the player may try for ``var`` at this step, its current value first."""
        variable = self.bitgame.source.variable(var)
        now = values[var]
        if variable.is_bool:
            return [now, not now]
        task = self.words.task
        if var in self.words.region_of and task is not None:
            robot, role = self.words.region_of[var]
            ws = task.workspace
            if not self.counter:  # interleaved completion: stay, or arrive where it heads
                heading = values[self.words.robot_vars[robot]["heading"]]
                return list(dict.fromkeys([now, heading]))
            base = (sensed_next or values)[self.words.robot_vars[robot]["in"]]
            return list(dict.fromkeys([now, base, *ws.neighbours(base)]))
        dom = variable.domain
        return [now] + [dom.label(v) for v in dom.values() if dom.label(v) != now]

    def _state_of(self, values: Mapping[str, Value]) -> tuple[int, ...]:
        encoded = {}
        for var, x in values.items():
            dom = self.bitgame.source.variable(var).domain
            encoded[var] = x if dom is None or not isinstance(x, str) else dom.index_of(x)
        bits = self.bitgame.encode_values(encoded)
        return tuple(int(bits[b]) for b in self._bits)

    def _broken(self, state: Sequence[int], nxt: Sequence[int]) -> tuple[dict[str, Any], ...]:
        env = _bit_env(self._bits, state, nxt)
        return tuple(_line_json(c, self.spec) for c, fs in zip(self._lines, self._line_formulas)
                     if not all(ast.evaluate(f, env) for f in fs))

    def _node_moves(self, nid: int) -> _NodeMoves:
        cached = self._moves.get(nid)
        if cached is None:
            cached = self._moves[nid] = self._compute_moves(self._context(nid))
        return cached

    def _opponent_inputs(self, node: StrategyNode) -> tuple[int, ...] | None:
        """Counterstrategy: the environment's next inputs at ``node`` (``None``: unknown)."""
        if node.successors:
            return tuple(self.controller.nodes[node.successors[0]].state[: self._n_in])
        dead = self.controller.meta.get("dead_end_moves", {})
        move = dead.get(node.id, dead.get(str(node.id)))
        return tuple(move) if move is not None else None

    def _context(self, nid: int) -> _Context:
        node = self.controller.nodes[nid]
        nodes = self.controller.nodes
        ctx = _Context(node, self.words.values(node.state),
                       by_state={tuple(nodes[s].state): s for s in node.successors},
                       by_inputs={tuple(nodes[s].state[: self._n_in]): s
                                  for s in node.successors})
        if self.counter:
            ctx.x_next = self._opponent_inputs(node)
            if ctx.x_next is not None:
                full = self.words.values(tuple(ctx.x_next) + tuple(node.state[self._n_in:]))
                ctx.opponent = {v: full[v] for v in self.words.inputs}
                ctx.sensed_next = {**ctx.values, **ctx.opponent}
                ctx.opponent_label = ", ".join(self.words.change_words(
                    ctx.values, ctx.opponent, self.words.inputs)) or "nothing changes"
        return ctx

    def _compute_moves(self, ctx: _Context) -> _NodeMoves:
        options = [self._options(v, ctx.values, ctx.sensed_next) for v in self.mine]
        count = 1
        for o in options:
            count *= len(o)
        truncated = count > MAX_MOVES
        if truncated:  # list the legal moves only
            combos = [tuple(self.words.values(self.controller.nodes[s].state)[v]
                            for v in self.mine) for s in ctx.node.successors]
        else:
            combos = list(itertools.product(*options))
        moves = [self._evaluate(ctx, dict(zip(self.mine, combo)))
                 for combo in dict.fromkeys(combos)]
        moves.sort(key=lambda m: not m.legal)
        return _NodeMoves(moves, truncated, ctx.opponent, ctx.opponent_label)

    def _evaluate(self, ctx: _Context, chosen: Mapping[str, Value]) -> Move:
        """The move ``chosen`` (by variable) at ``ctx``'s node: its successor and the lines it
        breaks."""
        after = {**ctx.values, **chosen}
        nxt: tuple[int, ...] | None
        if self.counter:  # the environment has moved: the system's reply completes the step
            nxt = None if ctx.x_next is None else \
                tuple(ctx.x_next) + self._state_of(after)[self._n_in:]
            target = None if nxt is None else ctx.by_state.get(nxt)
        else:  # the system's reply comes from the strategy: the inputs pick the successor
            nxt = self._state_of(after)
            target = ctx.by_inputs.get(nxt[: self._n_in])
        broken = self._broken(ctx.node.state, nxt) if nxt is not None else ()
        label = ", ".join(self.words.change_words(ctx.values, after, self.mine,
                                                  sensed_next=ctx.sensed_next)) \
            or "nothing changes"
        if target is not None and broken:  # not for a verified controller; the controller wins
            log.warning("node %d: move %s leads to node %d but breaks %s", ctx.node.id, label,
                        target, [b["label"] for b in broken])
        return Move(self.words.named(chosen), label, target, broken)

    def moves(self) -> list[Move]:
        """The moves at the current step, the legal ones first."""
        return list(self._node_moves(self.path[-1]).moves)

    def parse_move(self, move: Any) -> dict[str, Value]:
        """A move given by the task's names (partial: the rest keeps its value), by variable.

        Raises
        ------
        PlayError
            Not a mapping, an unknown name, a name of the other side, a value outside the
            variable's domain.
        """
        if not isinstance(move, Mapping):
            raise PlayError("a move is an object of the player's names and their next values, "
                            "such as {\"robot1.glass\": true}")
        values = self.words.values(self.node.state)
        chosen = {v: values[v] for v in self.mine}
        for name, x in move.items():
            var = self.words.var.get(name) if isinstance(name, str) else None
            if var is None:
                raise PlayError(f"unknown name {name!r}: the {self.player}'s names are "
                                + ", ".join(self.words.name[v] for v in self.mine))
            if var not in self.mine:
                raise PlayError(f"{name} is the {'environment' if self.counter else 'system'}'s,"
                                f" not the {self.player}'s to set")
            variable = self.bitgame.source.variable(var)
            if variable.is_bool:
                if not isinstance(x, bool):
                    raise PlayError(f"{name} is true or false, not {x!r}")
            else:
                dom = variable.domain
                allowed = [dom.label(v) for v in dom.values()]
                if not any(type(x) is type(a) and x == a for a in allowed):  # 1.0, True: no
                    raise PlayError(f"{name} is one of {', '.join(map(str, allowed))}, "
                                    f"not {x!r}")
            chosen[var] = x
        return chosen

    def check(self, move: Any) -> Move:
        """The move ``move`` (by the task's names) at the current step, legal or not.

        Raises
        ------
        PlayError
            When it is malformed (see :meth:`parse_move`).
        """
        chosen = self.parse_move(move)
        named = self.words.named(chosen)
        for m in self.moves():
            if m.values == named:
                return m
        return self._evaluate(self._context(self.node.id), chosen)

    # ------------------------------------------------------------------ changes
    def _expect(self, state_id: Any) -> None:
        if isinstance(state_id, bool) or not isinstance(state_id, int):
            raise PlayError("the request must name the state it was made in (\"state\": the "
                            "state_id of GET /api/state)")
        if state_id != self.state_id:
            raise StaleStateError(f"state {state_id} is gone: the play is at state "
                                  f"{self.state_id} (reload it)")

    def step(self, move: Any, state_id: Any) -> Step:
        """Play ``move`` (by the task's names) in state ``state_id``; the controller answers.

        Raises
        ------
        StaleStateError
            ``state_id`` is not the current state.
        IllegalMoveError
            The move breaks a line (named in ``broken``), or the controller has no such step.
        PlayError
            A malformed move.
        """
        self._expect(state_id)
        m = self.check(move)
        if not m.legal:
            if m.broken:
                why = "breaks " + "; ".join(b["short"] for b in m.broken)
            elif self.counter and not self.node.successors:
                why = "finds no move: the system's safety allows none here"
            else:
                why = f"is not a step of the {self.controller.kind}"
            raise IllegalMoveError(f"the move {m.label} {why}", m.broken)
        before = self.words.values(self.node.state)
        after = self.words.values(self.controller.nodes[m.node].state)
        other = self.words.inputs if self.counter else self.words.outputs
        answer = ", ".join(self.words.change_words(before, after, other, sensed_next=after))
        step = Step(m.node, dict(m.values), m.label, answer)
        self.steps.append(step)
        self.path.append(m.node)
        self.state_id += 1
        return step

    def undo(self, state_id: Any) -> None:
        """Take back the last step.

        Raises
        ------
        StaleStateError, PlayError
            A stale or missing ``state_id``, or nothing to undo.
        """
        self._expect(state_id)
        if not self.steps:
            raise PlayError("nothing to undo: the play is at its start")
        self.steps.pop()
        self.path.pop()
        self.state_id += 1

    def restart(self, state_id: Any, start: Any = None) -> None:
        """Start again from the initial node ``start`` (default: the first).

        Raises
        ------
        StaleStateError, PlayError
            A stale ``state_id`` or a node that is not initial.
        """
        self._expect(state_id)
        start = self.controller.initial[0] if start is None else start
        if isinstance(start, bool) or start not in self.controller.initial:
            raise PlayError(f"node {start!r} is not an initial node: "
                            + ", ".join(map(str, self.controller.initial)))
        self.path = [start]
        self.steps = []
        self.state_id += 1

    # ------------------------------------------------------------------ goals and verdicts
    def edge_table(self) -> dict[int, list[tuple[int, tuple[bool, ...], tuple[bool, ...]]]]:
        """Per node: each successor with the system goals and the environment goals the step
        to it meets (computed once)."""
        if self._edges is None:
            nodes = self.controller.nodes
            table = {}
            for n, node in nodes.items():
                row = []
                for t in node.successors:
                    env = _bit_env(self._bits, node.state, nodes[t].state)
                    row.append((t, tuple(bool(ast.evaluate(g, env))
                                         for g in self.bitgame.game.sys_goals),
                                tuple(bool(ast.evaluate(g, env))
                                      for g in self.bitgame.game.env_goals)))
                table[n] = row
            self._edges = table
        return self._edges

    def rank_table(self, j: int) -> dict[int, int] | None:
        """Per node: the rank of goal ``j`` over the strategy graph (``None``: too big).

        The rank is the stage of the least fixpoint ``Y`` of the GR(1) game (Piterman, Pnueli,
        Sa'ar, VMCAI 2006) computed over the strategy's own moves: ``Y_k`` holds the nodes from
        which every successor meets the goal, or lies in ``Y_{k-1}``, or (for one environment
        goal ``i``) stays among such nodes while ``i`` is not met.  Rank 1: the goal is met on
        the next step or the environment must break its assumptions to avoid it.
        """
        if j in self._ranks:
            return self._ranks[j]
        if len(self.controller) > MAX_RANKED_NODES:
            return None
        edges = self.edge_table()
        preds: dict[int, list[tuple[int, int]]] = {n: [] for n in edges}
        for n, row in edges.items():
            for k, (t, _, _) in enumerate(row):
                preds[t].append((n, k))
        n_env = len(self.bitgame.game.env_goals)
        rank: dict[int, int] = {}
        k = 0
        while True:
            k += 1
            new: set[int] = set()
            for i in range(n_env):
                new |= self._stay_set(edges, preds, rank, j, i)
            new -= set(rank)
            if not new:
                break
            for n in new:
                rank[n] = k
        self._ranks[j] = rank
        return rank

    @staticmethod
    def _stay_set(edges, preds, below: Mapping[int, int], j: int, i: int) -> set[int]:
        """The greatest set X of nodes not ``below`` from which every step meets goal ``j``,
        enters ``below``, or stays in X without meeting environment goal ``i`` (a worklist:
        each edge is looked at once per removal of its target)."""
        def fine(step, inside) -> bool:
            t, met, env = step
            return met[j] or t in below or (not env[i] and t in inside)

        x = {n for n in edges if n not in below}
        queue = deque(n for n in x if not all(fine(e, x) for e in edges[n]))
        gone = set(queue)
        x -= gone
        while queue:
            t = queue.popleft()
            for n, k in preds[t]:
                if n in x and not fine(edges[n][k], x):
                    x.discard(n)
                    queue.append(n)
        return x

    def _fewest_steps(self, start: int, j: int) -> int | None:
        """The fewest steps from ``start`` to a step meeting goal ``j``, if any (a breadth
        first search backwards from the steps that meet it, once per goal)."""
        if len(self.controller) > MAX_RANKED_NODES:
            return None
        if j not in self._distance:
            edges = self.edge_table()
            preds: dict[int, list[int]] = {n: [] for n in edges}
            dist: dict[int, int] = {}
            for n, row in edges.items():
                for t, met, _ in row:
                    preds[t].append(n)
                    if met[j]:
                        dist[n] = 1
            queue = deque(dist)
            while queue:
                t = queue.popleft()
                for n in preds[t]:
                    if n not in dist:
                        dist[n] = dist[t] + 1
                        queue.append(n)
            self._distance[j] = dist
        return self._distance[j].get(start)

    def unmet_from(self, nid: int) -> tuple[int, ...]:
        """The system goals no step reachable from node ``nid`` meets (empty for a controller
        over :data:`MAX_RANKED_NODES`)."""
        if len(self.controller) > MAX_RANKED_NODES:
            return ()
        if nid not in self._unmet_from:
            edges = self.edge_table()
            met = [False] * len(self._goal_lines)
            seen = {nid}
            queue = deque([nid])
            while queue:
                for t, goals, _ in edges[queue.popleft()]:
                    met = [a or b for a, b in zip(met, goals)]
                    if t not in seen:
                        seen.add(t)
                        queue.append(t)
            self._unmet_from[nid] = tuple(g for g, m in enumerate(met) if not m)
        return self._unmet_from[nid]

    def goals_holding(self) -> list[int]:
        """The system goals that hold now: in the current state, or for a goal that speaks of
        the next step (a primed variable) on the last step."""
        node = self.node
        prev = self.controller.nodes[self.path[-2]] if len(self.path) > 1 else None
        out = []
        for g, formula in enumerate(self.bitgame.game.sys_goals):
            primed = any(a.primed for a in ast.atoms(formula))
            if primed and prev is None:
                continue
            env = _bit_env(self._bits, prev.state, node.state) if primed else \
                _bit_env(self._bits, node.state, node.state)
            if ast.evaluate(formula, env):
                out.append(g)
        return out

    def pursued(self) -> dict[str, Any] | None:
        """Strategy: the goal the current node pursues, its rank and the fewest steps to it."""
        if self.counter:
            return None
        node = self.node
        j = node.goal if 0 <= node.goal < len(self._goal_lines) else 0
        table = self.rank_table(j)
        return {"index": j, "goal": self._goal_lines[j],
                "rank": None if table is None else table.get(node.id),
                "fewest_steps": self._fewest_steps(node.id, j)}

    def verdict(self) -> dict[str, Any] | None:
        """Counterstrategy: whether the environment has won, how, and the guarantee lost."""
        if not self.counter:
            return None
        node = self.node
        lost = [self._goal_lines[g] for g in self.unmet_from(node.id)]
        loop = self.path.index(node.id) if self.path.index(node.id) < len(self.path) - 1 \
            else None
        out: dict[str, Any] = {"stuck": False, "kind": None, "lost": lost, "loop_to": loop,
                               "message": "", "broken": []}
        if not node.successors:
            broken = {b["label"]: b for m in self.moves() for b in m.broken}
            out.update(stuck=True, kind="deadlock", broken=list(broken.values()),
                       message="Deadlock: after the environment's move every move of the robots "
                               "breaks a safety line (listed with each move); the system's "
                               "safety cannot be kept.")
        elif loop is not None and lost:
            names = "; ".join(g["short"] for g in lost)
            out.update(stuck=True, kind="livelock",
                       message=f"The environment wins: the play is back at step {loop}, and from "
                               f"here no play of the robots ever meets {names}: that guarantee "
                               "cannot be met.")
        elif loop is not None:
            states = [self.controller.nodes[n] for n in self.path[loop:]]
            met = [any(self.goals_met(a.state, b.state)[g] for a, b in zip(states, states[1:]))
                   for g in range(len(self._goal_lines))]
            unmet = [self._goal_lines[g]["short"] for g, m in enumerate(met) if not m]
            out["message"] = (f"The play is back at step {loop}; on this loop "
                              + ("no goal is missed" if not unmet else
                                 "the robots never meet " + "; ".join(unmet))
                              + ". Try other moves.")
        elif lost:
            names = "; ".join(g["short"] for g in lost)
            out["message"] = f"Whatever the robots do from here, the environment keeps {names} " \
                             "from ever holding."
        return out

    # ------------------------------------------------------------------ views
    def node_json(self, nid: int) -> dict[str, Any]:
        """A node and its successors, labelled in the task's names (for the graph view).

        Raises
        ------
        PlayError
            When there is no such node.
        """
        if isinstance(nid, bool) or nid not in self.controller.nodes:
            raise PlayError(f"no node {nid!r}")
        node = self.controller.nodes[nid]
        values = self.words.values(node.state)
        other = self.words.outputs if self.counter else self.words.inputs
        succ = []
        for s in node.successors:
            after = self.words.values(self.controller.nodes[s].state)
            edge = self.words.change_words(values, after, self.mine if self.counter else other,
                                           sensed_next=after)
            succ.append({"id": s, "edge": ", ".join(edge) or "nothing changes",
                         "label": self.words.state_words(after)})
        return {"id": nid, "label": self.words.state_words(values), "goal": node.goal,
                "initial": nid in self.controller.initial, "successors": succ}

    def history_json(self) -> list[dict[str, Any]]:
        start = self.words.values(self.controller.nodes[self.path[0]].state)
        rows = [{"step": 0, "node": self.path[0], "values": {}, "label": "start",
                 "answer": self.words.state_words(start, every=True)}]
        rows += [{"step": k, **s.to_json()} for k, s in enumerate(self.steps, start=1)]
        return rows

    def explanation_json(self) -> dict[str, Any] | None:
        e = self.explanation
        if e is None:
            return None
        file = self.spec

        def lines(indices):
            return [_line_json(e.candidates[k], file) for k in indices]

        d = e.diagnosis
        # each suggestion as the line to paste, after the section it goes to
        suggestions = [f"{s.section}: {s.formula}" for s in e.suggestions]
        return {"kind": e.kind, "core": [_line_json(c, file) for c in e.core],
                "conflict": lines(d.conflict) if d else [], "goals": lines(d.goals) if d else [],
                "stuck_state": e.stuck, "environment_move": e.env_move,
                "story": list(e.story), "suggestions": suggestions}

    def state_json(self) -> dict[str, Any]:
        """Everything the page shows about the current step."""
        node = self.node
        values = self.words.values(node.state)
        listed = self._node_moves(node.id)
        goals_met = [self._goal_lines[g]["short"] for g in self.goals_holding()]
        return {
            "state_id": self.state_id,
            "kind": self.controller.kind,
            "player": self.player,
            "step": len(self.steps),
            "node": node.id,
            "values": self.words.named(values),
            "robots": self.words.robots(values),
            "moves": [m.to_json() for m in listed.moves],
            "truncated": listed.truncated,
            "opponent_move": listed.opponent_label if self.counter else None,
            "opponent_values": (self.words.named(listed.opponent)
                                if listed.opponent is not None else None),
            "history": self.history_json(),
            "pursued": self.pursued(),
            "goals_met": goals_met,
            "verdict": self.verdict(),
            "explanation": self.explanation_json(),
            "explanation_error": self.explanation_error,
            "graph": self.node_json(node.id),
            "starts": [{"node": n, "label": self.words.state_words(
                self.words.values(self.controller.nodes[n].state))}
                for n in self.controller.initial],
            "can_undo": bool(self.steps),
        }

    def task_json(self) -> dict[str, Any]:
        """What does not change during the play: the workspace, the robots, the goals, the
        player's names."""
        task = self.words.task
        out: dict[str, Any] = {
            "name": self.bitgame.source.name, "spec": self.spec,
            "motion": self.bitgame.source.meta.get("motion"),
            "kind": self.controller.kind, "player": self.player,
            "nodes": len(self.controller), "goals": self.goals,
            "names": [self.words.name[v] for v in self.mine],
            "workspace": None, "robots": [],
        }
        if task is not None:

            ws = task.workspace
            out["workspace"] = {
                "regions": [{"name": r.name, "polygon": [list(map(float, p)) for p in r.polygon],
                             "point": list(map(float, ws.interior_point(r.name)))}
                            for r in ws.regions],
                "adjacency": sorted([a, b] for a, b in ws.adjacency().edges()),
                "bounds": list(map(float, ws.bounds())),
                "goals": [{"goal": k, "robot": robot, "region": region}
                          for k, robot, region in goal_places(task)],
            }
            out["robots"] = [{"name": r.name, "colour": style(i)[0], "marker": style(i)[1],
                              "start": r.start, "sensors": list(r.sensors),
                              "actions": list(r.actions)} for i, r in enumerate(task.robots)]
        return out


def play_steps(session: Session) -> list[StrategyNode]:
    """The nodes of the play so far, the start first."""
    return [session.controller.nodes[n] for n in session.path]
