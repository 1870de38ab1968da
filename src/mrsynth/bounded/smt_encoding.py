"""The input-symbolic SMT encoding of "a controller with k memory states wins" (z3).

Nothing is enumerated: the controller and its annotation are uninterpreted functions over the
state and input bits (Boolean arguments), constrained by one universally quantified formula per
memory state ``m < k``, as in BoSy's SMT encoding (Faymonville et al., TACAS 2017)::

    out_m,b(s, x')  -> Bool        output bit b of the reply in memory m
    next_m(s, x')   -> BV          the next memory state (absent when k = 1)
    reach(m, s)     -> Bool        lambda^B: (m, s) is reachable
    rank_j(m, s)    -> BV(w)       lambda^#: the rank for system goal j
    wait_j,i(m, s)  -> Bool        the environment goals (m, s) waits for, for goal j

    forall s, x'.  reach(m, s) & Z(s) & rho_e(s, x')  ->
        let y' = out_m(s, x'), m' = next_m(s, x'), s' = (x', y'):
        m' < k & rho_s(s, x', y') & Z(s') & reach(m', s') &
        /\\_j ( J^s_j(s, s') | rank_j(m', s') < rank_j(m, s)
               | rank_j(m', s') = rank_j(m, s) & wait_j(m', s') = wait_j(m, s)
                 & /\\_i (wait_j,i(m, s) -> !J^e_i(s, s')) )
    forall s.  \\/_i wait_j,i(m, s)

and the initial condition (``FORALL_EXISTS``: functions ``iout_b(x)``, ``imem(x)``;
``ROBOTICS``: ``imem(s)``)::

    forall x.  theta_e(x) -> theta_s(x, iout(x)) & Z(x, iout(x)) & reach(imem(x), x, iout(x))

``Z`` is the winning region as a z3 term when pruning is asked for (from the z3 back end: the
pruning of the explicit encoding, symbolically); otherwise it is ``true``, which is still exact:
a winning controller never leaves ``Z``.  Pruning is off by default: the winning region is a big
term (the cubes its fixpoint learned) that z3 has to instantiate with every successor, and on
the paper's examples it makes the query far slower.

Ranks are bit-vectors of ``n_bits + ceil(log2 k)`` bits, enough for one value per node of any
run graph, so the encoding is complete.  The query goes to z3's solver for the logic ``UFBV``
(model-based quantifier instantiation); the quantified variables are Booleans, so the problem is
finite and the answer is exact unless z3 gives up (``unknown``), which is reported.  The models
z3 finds are simple functions and tend to give small run graphs; the number of nodes is not
minimised.
"""

from __future__ import annotations

import logging
import time
from typing import TYPE_CHECKING, Any, Callable

from ..controller.strategy import NodeNumbering, Strategy
from ..errors import SolverError
from ..game.bits import BitGame
from ..game.game import InitSemantics
from ..solvers.base import Backend
from ..solvers.z3_terms import to_z3
from .timeout import Timeout

if TYPE_CHECKING:
    import z3

log = logging.getLogger(__name__)


def _app(f, args):
    return f(*args) if args else f


class SmtEncoding:
    """The quantified formula for ``k`` memory states and its decoding.

    Parameters
    ----------
    bitgame
        The game.
    k
        The number of memory states.
    z, ctx, cur
        The winning region as a z3 term over the constants ``cur`` (state bit name -> z3 Bool)
        in context ``ctx`` (from the z3 back end); when ``z`` is None a fresh context is used and
        nothing is pruned.
    """

    def __init__(self, bitgame: BitGame, k: int, *, z: Any = None, ctx: z3.Context | None = None,
                 cur: dict[str, Any] | None = None) -> None:
        import z3

        self.bitgame, self.game, self.k = bitgame, bitgame.game, k
        if z is None:
            ctx = z3.Context()
            cur = {n: z3.Bool(n, ctx) for n in bitgame.state_bits}
            z = z3.BoolVal(True, ctx)
        self.ctx, self.z = ctx, z
        self.inputs, self.outputs = bitgame.input_bits, bitgame.output_bits
        self.names = bitgame.state_bits
        self.cur = [cur[n] for n in self.names]
        self.xn = [z3.Bool(n + "'", ctx) for n in self.inputs]
        self.mem_width = max(1, (k - 1).bit_length())
        self.rank_width = len(self.names) + self.mem_width
        B = z3.BoolSort(ctx)
        M = z3.BitVecSort(self.mem_width, ctx)
        R = z3.BitVecSort(self.rank_width, ctx)
        n_s, n_x, n_y = len(self.names), len(self.inputs), len(self.outputs)
        fn = lambda name, dom, rng: z3.Function(name, *dom, rng) if dom else z3.Const(name, rng)
        self.out = [[fn(f"out{m}_{b}", [B] * (n_s + n_x), B) for b in range(n_y)]
                    for m in range(k)]
        self.next = [fn(f"next{m}", [B] * (n_s + n_x), M) for m in range(k)] if k > 1 else None
        self.reach = fn("reach", [M] + [B] * n_s, B)
        n_sys, n_env = len(self.game.sys_goals), len(self.game.env_goals)
        self.rank = [fn(f"rank{j}", [M] + [B] * n_s, R) for j in range(n_sys)]
        self.wait = [[fn(f"wait{j}_{i}", [M] + [B] * n_s, B) for i in range(n_env)]
                     for j in range(n_sys)]
        if self.game.init_semantics is InitSemantics.ROBOTICS:
            self.iout = None
            self.imem = fn("imem", [B] * n_s, M)
        else:
            self.iout = [fn(f"iout{b}", [B] * n_x, B) for b in range(n_y)]
            self.imem = fn("imem", [B] * n_x, M)

    # ------------------------------------------------------------------ terms
    def _mval(self, m: int):
        import z3

        return z3.BitVecVal(m, self.mem_width, self.ctx)

    def _in_range(self, mterm):
        import z3

        if self.k == 1 << self.mem_width:
            return z3.BoolVal(True, self.ctx)
        return z3.ULT(mterm, self._mval(self.k))

    def _z_at(self, state: list) -> Any:
        import z3

        return z3.substitute(self.z, *zip(self.cur, state))

    def _step_env(self, y_terms: list) -> Callable[[str, bool], Any]:
        now = dict(zip(self.names, self.cur))
        nxt = dict(zip(self.inputs, self.xn))
        nxt.update(zip(self.outputs, y_terms))
        return lambda name, primed: (nxt if primed else now)[name]

    def _forall(self, variables, body):
        import z3

        return z3.ForAll(variables, body) if variables else body

    def constraints(self) -> list[Any]:
        """The formulas whose conjunction is satisfiable iff a ``k``-state controller wins."""
        import z3

        game, ctx, k = self.game, self.ctx, self.k
        out = []
        state_now = dict(zip(self.names, self.cur))
        now_env = lambda name, primed: state_now[name]
        rho_e = to_z3(game.rho_e, self._step_env([]), ctx)     # rho_e never reads y'
        for m in range(k):
            mv = self._mval(m)
            args = self.cur + self.xn
            y = [_app(f, args) for f in self.out[m]]
            m2 = _app(self.next[m], args) if self.next else self._mval(0)
            s2 = self.xn + y
            env = self._step_env(y)
            here = _app(self.reach, [mv] + self.cur)
            there = _app(self.reach, [m2] + s2)
            body = [self._in_range(m2), to_z3(game.rho_s, env, ctx), self._z_at(s2), there]
            for j, js in enumerate(game.sys_goals):
                r_now = _app(self.rank[j], [mv] + self.cur)
                r_next = _app(self.rank[j], [m2] + s2)
                w_now = [_app(f, [mv] + self.cur) for f in self.wait[j]]
                w_next = [_app(f, [m2] + s2) for f in self.wait[j]]
                stay = z3.And([r_next == r_now]
                              + [a == b for a, b in zip(w_next, w_now)]
                              + [z3.Implies(w, z3.Not(to_z3(je, env, ctx)))
                                 for w, je in zip(w_now, game.env_goals)])
                body.append(z3.Or(to_z3(js, env, ctx), z3.ULT(r_next, r_now), stay))
                out.append(self._forall(self.cur, z3.Or(w_now)))
            guard = z3.And(here, self.z, rho_e)
            out.append(self._forall(args, z3.Implies(guard, z3.And(body))))
        x_now = [state_now[n] for n in self.inputs]
        if self.iout is None:
            init = z3.And(to_z3(game.theta_e, now_env, ctx), to_z3(game.theta_s, now_env, ctx))
            m0 = _app(self.imem, self.cur)
            out.append(self._forall(self.cur, z3.Implies(
                init, z3.And(self._in_range(m0), _app(self.reach, [m0] + self.cur)))))
        else:
            y0 = [_app(f, x_now) for f in self.iout]
            s0 = x_now + y0
            m0 = _app(self.imem, x_now)
            values = dict(zip(self.names, s0))
            te = to_z3(game.theta_e, now_env, ctx)
            ts = to_z3(game.theta_s, lambda name, primed: values[name], ctx)
            out.append(self._forall(x_now, z3.Implies(
                te, z3.And(ts, self._z_at(s0), self._in_range(m0),
                           _app(self.reach, [m0] + s0)))))
        return out

    # ------------------------------------------------------------------ models
    def _bools(self, values) -> list:
        import z3

        return [z3.BoolVal(bool(v), self.ctx) for v in values]

    def _eval_bits(self, model, fs, args) -> tuple[int, ...]:
        import z3

        return tuple(1 if z3.is_true(model.eval(_app(f, args), model_completion=True)) else 0
                     for f in fs)

    def _eval_mem(self, model, f, args) -> int:
        if f is None:
            return 0
        return model.eval(_app(f, args), model_completion=True).as_long()

    def strategy(self, model, backend: Backend, *, max_nodes: int = 200_000) -> Strategy:
        """The explicit strategy of the machine in ``model``: its run graph from the initial
        states, with the environment's moves enumerated by ``backend``."""
        game = self.game
        numbering: NodeNumbering[tuple[tuple[int, ...], int]] = NodeNumbering("strategy",
                                                                             max_nodes)
        succ: dict[int, list[int]] = {}

        def node(state, m) -> int:
            return numbering.id((tuple(state), m))

        if self.iout is None:
            init = backend.conj(backend.from_formula(game.theta_e),
                                backend.from_formula(game.theta_s))
            initial = [node(s, self._eval_mem(model, self.imem, self._bools(s)))
                       for s in backend.states(init)]
        else:
            initial = []
            for x in backend.initial_inputs():
                xs = self._bools(x)
                y = self._eval_bits(model, self.iout, xs)
                initial.append(node(tuple(x) + y, self._eval_mem(model, self.imem, xs)))
        for (state, m), me in numbering.unexpanded():
            out = []
            for x in backend.env_moves(state):
                args = self._bools(tuple(state) + tuple(x))
                y = self._eval_bits(model, self.out[m], args)
                m2 = self._eval_mem(model, self.next[m] if self.next else None, args)
                out.append(node(tuple(x) + y, m2))
            succ[me] = out
        nodes = numbering.nodes(succ, memory=lambda key: key[1])
        return Strategy("strategy", self.bitgame.state_bits, len(self.inputs), nodes,
                        tuple(dict.fromkeys(initial)), {"memory_states": self.k})


def solve_smt(encoding: SmtEncoding, deadline: float | None, stats: dict) -> Any | None:
    """A model of ``encoding``, or None when unsatisfiable.

    Raises
    ------
    Timeout
        When the deadline passes.
    SolverError
        When z3 answers ``unknown`` for another reason.
    """
    import z3

    # z3's UFBV logic (quantified uninterpreted functions over bit-vectors) is ten times faster
    # than the default solver on Example 2
    solver = z3.SolverFor("UFBV", ctx=encoding.ctx)
    if deadline is not None:
        remaining = deadline - time.perf_counter()
        if remaining <= 0:
            raise Timeout
        solver.set("timeout", max(1, int(remaining * 1000)))
    solver.add(*encoding.constraints())
    stats["smt_calls"] = stats.get("smt_calls", 0) + 1
    answer = solver.check()
    if answer == z3.sat:
        return solver.model()
    if answer == z3.unsat:
        return None
    reason = solver.reason_unknown()
    if deadline is not None and time.perf_counter() >= deadline - 0.05 or "timeout" in reason \
            or "canceled" in reason:
        raise Timeout
    raise SolverError(f"z3 answered unknown on the bounded synthesis query: {reason}")
