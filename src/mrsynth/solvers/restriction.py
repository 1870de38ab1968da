"""A conjunction restricted to one state after another, part by part.

The explicit extraction of a strategy restricts the system's relation ``rho_s`` to every state it
expands (``rho_s|state``: the replies allowed there).  Restricting the monolithic BDD costs a walk
of all of it per state (21,016 nodes on 4 robots on 3x3: about a quarter of the extraction).
Restriction distributes over conjunction, and each conjunct of ``rho_s`` reads few of the current
bits (a robot's region and motion, a pair of robots for collisions), so the restricted conjunct
takes few values over all the states: :class:`PartRestriction` restricts each cluster of
conjuncts once per value of the bits it reads (cached) and conjoins the few restricted clusters.
The result is the same BDD as restricting the conjunction (canonicity).
"""

from __future__ import annotations

import operator
from typing import Any, Callable, Sequence

#: restricted values kept per cluster before its cache is emptied (a cluster reading many bits)
CACHE_ENTRIES = 4096


class PartRestriction:
    """``/\\ parts`` restricted to a state, cluster by cluster.

    Parameters
    ----------
    bdd
        The BDD manager (``dd.cudd.BDD`` or ``dd.autoref.BDD``).
    parts
        The conjuncts.
    positions
        The current-state variable names, each with its position in a state tuple.
    """

    def __init__(self, bdd: Any, parts: Sequence[Any], positions: dict[str, int]) -> None:
        self.bdd = bdd
        by_support: dict[frozenset[str], Any] = {}
        for p in parts:
            reads = frozenset(v for v in p.support if v in positions)
            by_support[reads] = by_support[reads] & p if reads in by_support else p
        # a part whose bits are a subset of a wider cluster's joins that cluster (widest first)
        clusters: list[tuple[frozenset[str], Any]] = []
        for reads in sorted(by_support, key=lambda s: (-len(s), sorted(s))):
            for k, (wide, u) in enumerate(clusters):
                if reads <= wide:
                    clusters[k] = (wide, u & by_support[reads])
                    break
            else:
                clusters.append((reads, by_support[reads]))
        self.static = bdd.true
        self._clusters: list[tuple[Callable[[tuple], Any], list[str], Any, dict]] = []
        for reads, u in clusters:
            if not reads:
                self.static &= u
                continue
            names = sorted(reads, key=positions.__getitem__)
            idx = [positions[n] for n in names]
            key = operator.itemgetter(*idx) if len(idx) > 1 else \
                (lambda state, k=idx[0]: (state[k],))
            self._clusters.append((key, names, u, {}))

    def __len__(self) -> int:
        return len(self._clusters)

    def at(self, state: tuple[int, ...]) -> Any:
        """The conjunction restricted to ``state`` (a tuple of 0/1 by position)."""
        bdd = self.bdd
        out, false = self.static, bdd.false
        for key, names, u, cache in self._clusters:
            values = key(state)
            r = cache.get(values)
            if r is None:
                if len(cache) >= CACHE_ENTRIES:
                    cache.clear()
                r = cache[values] = bdd.let(
                    {n: bool(v) for n, v in zip(names, values)}, u)
            out &= r
            if out == false:
                break
        return out
