"""Strategy extraction on the CEGAR back ends: every move of a state answered by reply templates.

A strategy answers every environment move ``x'`` of a state ``s`` with a reply of the first
option (target) that has one.  Asking the system solver once per move and option (and a few
more times for the preferred reply) costs tens of calls per state.  Instead, per option:

1. the first move still unanswered gets the preferred reply
   (:meth:`~mrsynth.solvers.cegar.queries.ExplicitQueries.sys_reply`'s choice), or, when it has
   none, the cube of moves that have none either (the core) is set aside for this option;
2. the reply is described by its template (:mod:`~mrsynth.solvers.reply_templates`), and one
   query asks for a move of ``s`` allowed by rho_e, still unanswered, on which the template
   fails the option (the universal over the moves, checked at once); each such move is set aside
   for this template, until none is left: the template answers every remaining move.

So a state whose moves share one answer (a robot carrying what it senses, the others keeping
still) costs a handful of calls however many moves it has.  Moves set aside are blocked by
clauses under activation literals of this state, retired when it is done.

The back end is passed in and asked only through its public literal-level interface
(:class:`~mrsynth.solvers.cegar.literals.LiteralBackend`: ``indicator``, ``solve``, ``core``,
``values``, ``add_clause`` ...), so this module imports nothing of it but the solver roles.
"""

from __future__ import annotations

from typing import Any, Sequence

from ...errors import SolverError
from ...logic import ast
from .roles import SYS

Move = tuple[int, ...]


def answer_moves(backend, state: Sequence[int], options: Sequence[ast.Formula]
                 ) -> list[tuple[Move, Move | None, int | None]]:
    """The answer of every move of ``state``: ``(x', y', k)`` in :meth:`env_moves` order.

    See the module docstring; ``backend`` is a
    :class:`~mrsynth.solvers.cegar.backend.CegarBackend`.
    """
    b = backend
    s_lits = b.literals(b.bit_keys(b.names, False), state)
    x_keys = b.bit_keys(b.inputs, True)
    n_s, n_x = len(s_lits), len(x_keys)
    templates = b.reply_templates(b.answer_form)
    moves = [tuple(x) for x in b.env_moves(state)]
    answer: dict[Move, tuple[Move, int]] = {}
    if not moves:
        return []
    e_sys = b.indicator(SYS, b.rho_e)
    decided = b.fresh(SYS)  # blocks the moves answered so far
    retire = [decided]

    def block(act: Any, lits: Sequence[Any]) -> None:
        b.add_clause(SYS, [b.negate(act)] + [b.negate(l) for l in lits])

    try:
        for k, target in enumerate(options):
            if len(answer) == len(moves):
                break
            goal = b.indicator(SYS, (b.rho_s, target))
            refused = b.fresh(SYS)  # moves with no reply to this option
            retire.append(refused)
            refused_moves: set[Move] = set()
            while True:
                x = next((m for m in moves if m not in answer and m not in refused_moves), None)
                if x is None:
                    break
                x_lits = b.literals(x_keys, x)
                base = s_lits + x_lits + [goal]
                y = b.preferred_reply(base)
                if y is None:
                    core = b.core(SYS, base)
                    cube = [x_lits[p - n_s] for p in sorted(core) if n_s <= p < n_s + n_x]
                    block(refused, cube)
                    refused_moves.update(m for m in moves if m not in answer and all(
                        m[p - n_s] == x[p - n_s] for p in core if n_s <= p < n_s + n_x))
                    b.counts["answer_refusals"] = b.counts.get("answer_refusals", 0) + 1
                    continue
                forms, spec = templates.describe(state, x, y)
                t_lits = [b.template_literal(f) for f in forms]
                failed = b.fresh(SYS)  # moves this template does not answer
                retire.append(failed)
                failed_moves: set[Move] = set()
                query = s_lits + [e_sys, decided, refused, failed] + t_lits + [b.negate(goal)]
                while b.solve(SYS, query):
                    bad = b.values(SYS, x_keys)
                    if bad == x or bad not in set(moves):
                        raise SolverError("internal: a template fails where it was found, or "
                                          "on a move rho_e does not allow")
                    failed_moves.add(bad)
                    block(failed, b.literals(x_keys, bad))
                for m in moves:
                    if m in answer or m in refused_moves or m in failed_moves:
                        continue
                    answer[m] = (y if m == x else templates.instantiate(spec, state, m), k)
                    block(decided, b.literals(x_keys, m))
                b.counts["answer_templates"] = b.counts.get("answer_templates", 0) + 1
    finally:
        for act in retire:
            b.add_clause(SYS, [b.negate(act)])
    return [(m, *answer[m]) if m in answer else (m, None, None) for m in moves]
