"""Solving the SAT encoding: lazy rankings, node minimisation, deadlines (python-sat).

:class:`SatSearch` keeps one incremental solver for one ``k``: it asks for a model of
:class:`~mrsynth.bounded.sat_encoding.MachineEncoding`, decodes the machine, checks its run graph
explicitly (:func:`~mrsynth.bounded.machine.bad_components`) and, while the run graph has a bad
cycle, adds the rankings of that cycle's edges and asks again.  Once a controller is found,
:meth:`SatSearch.smallest` bounds the number of reachable nodes with an incremental totalizer
and tightens the bound until the solver says no.

References
----------
P. Faymonville, B. Finkbeiner, M. N. Rabe, L. Tentrup. Encodings of bounded synthesis.
TACAS 2017.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from ..errors import SolverError
from .graph import WinningGraph
from .machine import Machine, bad_components, run_graph
from .sat_encoding import MachineEncoding
from .timeout import Timeout

if TYPE_CHECKING:
    from pysat.solvers import Solver

log = logging.getLogger(__name__)


#: Conflicts per solver call between two looks at the clock (CaDiCaL cannot be interrupted).
CONFLICT_SLICE = 20_000


def _solve(solver: Solver, assumptions: list[int], deadline: float | None) -> bool:
    """Solve under ``assumptions``; with a deadline, in slices of :data:`CONFLICT_SLICE`."""
    if deadline is None:
        return solver.solve(assumptions=assumptions)
    while True:
        if time.perf_counter() >= deadline:
            raise Timeout
        solver.conf_budget(CONFLICT_SLICE)
        answer = solver.solve_limited(assumptions=assumptions)
        if answer is not None:
            return answer


@dataclass
class SatSearch:
    """Find and shrink a controller with ``k`` memory states on one incremental SAT solver.

    Parameters
    ----------
    graph, k
        The winning graph and the number of memory states.
    lazy
        Add rankings on demand (see the module docstring) rather than all up front.
    sat_solver
        A python-sat solver name (one with conflict budgets, for timeouts).
    dangerous
        :func:`dangerous_components` of the graph, when already computed.
    rank_values
        ``None`` for binary ranks as wide as :func:`ranks_needed` asks (complete); a number for
        ranks in the order encoding with that many values (complete only when it is at least
        what :func:`ranks_needed` asks).
    """

    graph: WinningGraph
    k: int
    lazy: bool = True
    sat_solver: str = "cadical195"
    dangerous: list[dict[int, int]] | None = None
    rank_values: int | None = None
    stats: dict = field(default_factory=lambda: {"sat_calls": 0, "ranking_rounds": 0})

    def __post_init__(self) -> None:
        from pysat.card import ITotalizer
        from pysat.solvers import Solver

        self.enc = MachineEncoding(self.graph, self.k, dangerous=self.dangerous,
                                   rank_values=self.rank_values)
        try:
            self.solver = Solver(name=self.sat_solver)
        except Exception as exc:  # pysat raises its own error types for unknown names
            raise SolverError(f"python-sat cannot create solver {self.sat_solver!r}: {exc}"
                              ) from exc
        self._add(self.enc.base())
        if not self.lazy:
            for j, s in list(self.enc.rankable()):
                self._add(self.enc.ranking(j, s))
        self.totalizer: ITotalizer | None = None

    def close(self) -> None:
        self.solver.delete()
        if self.totalizer is not None:
            self.totalizer.delete()

    def _add(self, clauses: list[list[int]]) -> None:
        for c in clauses:
            self.solver.add_clause(c)
        self.stats["clauses"] = self.stats.get("clauses", 0) + len(clauses)

    def find(self, assumptions: list[int], deadline: float | None) -> Machine | None:
        """A winning machine under ``assumptions``, or ``None`` when there is none."""
        while True:
            self.stats["sat_calls"] += 1
            if not _solve(self.solver, assumptions, deadline):
                return None
            machine = self.enc.decode(self.solver.get_model())
            _, edges = run_graph(self.graph, machine)
            bad = list(bad_components(self.graph, edges))
            if not bad:
                return machine
            if not self.lazy:
                raise SolverError("internal: a model of the full ranking encoding has a bad cycle")
            self.stats["ranking_rounds"] += 1
            added = []
            for j, nodes in bad:
                for m, s in nodes:
                    for a, move in enumerate(self.graph.moves[s]):
                        m2, r = machine.delta[(m, s, a)]
                        if (m2, move.successors[r]) in nodes:
                            added += self.enc.edge_ranking(j, m, s, a, r, m2)
            log.debug("k=%d round %d: %d clauses added, %d edges ranked in all", self.k,
                      self.stats["ranking_rounds"], len(added), len(self.enc.ranked))
            if not added:
                raise SolverError("internal: a bad cycle survived its ranking constraints")
            self._add(added)

    def smallest(self, machine: Machine, deadline: float | None) -> tuple[Machine, bool]:
        """Shrink the run graph of ``machine`` (its number of reachable nodes).

        Returns the smallest machine found and whether this encoding has none smaller (false
        when the deadline passed first).  An incomplete encoding (:attr:`MachineEncoding.complete`)
        proves minimality only among the machines its ranks can certify.
        """
        from pysat.card import ITotalizer

        nodes = len(run_graph(self.graph, machine)[0])
        lits = self.enc.reach_literals()
        if self.totalizer is None:
            self.totalizer = ITotalizer(lits=lits, ubound=nodes, top_id=self.enc.pool.top)
            self.enc.pool.occupy(self.enc.pool.top + 1, self.totalizer.top_id)
            self._add(self.totalizer.cnf.clauses)
        tot = self.totalizer
        best = machine
        try:
            while nodes > 0:
                found = self.find([-tot.rhs[min(nodes, len(tot.rhs)) - 1]], deadline)
                if found is None:
                    return best, True
                best = found
                nodes = len(run_graph(self.graph, found)[0])
            return best, True
        except Timeout:
            return best, False
