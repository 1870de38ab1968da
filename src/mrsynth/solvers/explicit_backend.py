"""The explicit reference back end: every reachable state and transition, listed.

Written to be obviously correct rather than fast; it is the oracle the SAT and SMT back ends are
tested against.  It enumerates the states reachable from the initial states under every move of
either player (the game restricted to them has the same winner from every one of them), lists
every environment move ``(s, x')`` allowed by rho_e and every system reply ``(s, x', y')`` allowed
by rho_s, and represents a set of states as a numpy Boolean mask over the reachable states.
``cpre`` is then two reductions: a move is answered when one of its replies satisfies the target,
a state is controllable when every one of its moves is answered.

Enumeration extends partial assignments one bit at a time, vectorised with numpy, and drops a
partial assignment as soon as a conjunct whose bits are all assigned is false.
"""

from __future__ import annotations

import functools
import logging
import os
from typing import TYPE_CHECKING, Any, Iterator

from ..errors import GameTooLargeError
from ..game.bits import BitGame
from ..logic import ast
from .base import Backend, InSet, State

if TYPE_CHECKING:
    import numpy as np

log = logging.getLogger(__name__)

Key = tuple[str, bool]

#: memory per listed transition: its source, move and destination indices, the source and
#: destination states gathered by ``cpre``, and cached guard masks
_BYTES_PER_TRANSITION = 96


def default_memory_budget() -> int:
    """A quarter of the machine's physical memory (4 GiB where it cannot be read)."""
    try:
        return os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE") // 4
    except (ValueError, OSError, AttributeError):  # pragma: no cover - not POSIX
        return 4 * 2**30


def evaluate_array(f: ast.Formula, leaf, size: int) -> np.ndarray:
    """Evaluate ``f`` elementwise; ``leaf(node)`` gives the array of a :class:`Var` or :class:`InSet`."""
    import numpy as np

    memo: dict[int, np.ndarray] = {}

    def ev(g) -> np.ndarray:
        key = id(g)
        if key in memo:
            return memo[key]
        if isinstance(g, ast.Const):
            r = np.full(size, g.value, dtype=bool)
        elif isinstance(g, (ast.Var, InSet)):
            r = leaf(g)
        elif isinstance(g, ast.Not):
            r = ~ev(g.arg)
        elif isinstance(g, ast.And):
            r = np.ones(size, dtype=bool)
            for a in g.args:
                r = r & ev(a)
        elif isinstance(g, ast.Or):
            r = np.zeros(size, dtype=bool)
            for a in g.args:
                r = r | ev(a)
        elif isinstance(g, ast.Implies):
            r = ~ev(g.left) | ev(g.right)
        elif isinstance(g, ast.Iff):
            r = ev(g.left) == ev(g.right)
        elif isinstance(g, ast.Xor):
            r = ev(g.left) != ev(g.right)
        elif isinstance(g, (ast.AtMostOne, ast.ExactlyOne)):
            count = np.zeros(size, dtype=np.int32)
            for a in g.args:
                count += ev(a)
            r = count <= 1 if isinstance(g, ast.AtMostOne) else count == 1
        else:
            raise TypeError(f"not a bit-level formula: {g!r}")
        memo[key] = r
        return r

    return ev(f)


class ExplicitBackend(Backend):
    """Sets as Boolean masks over the explicitly enumerated reachable states.

    Parameters
    ----------
    bitgame
        The game.
    max_states, max_transitions
        Size limits; a larger game is refused with :class:`~mrsynth.errors.GameTooLargeError`.
    memory_budget
        Bytes the enumeration may use (default: :func:`default_memory_budget`); the memory of
        each step is estimated before the step is taken, and a game that would need more is
        refused with :class:`~mrsynth.errors.GameTooLargeError` instead of exhausting the machine.
    max_listing_work
        Refuse (:class:`~mrsynth.errors.GameTooLargeError`) a game whose listing evaluates more
        than this many formula nodes on partial assignments (rows times conjunct size, summed;
        ``None``: no limit).  The count depends on the game only, so ``auto`` uses it to stop
        listing games that would be slow to list, deterministically.
    """

    name = "explicit"
    description = "explicit-state reference solver (numpy masks over reachable states)"

    def __init__(self, bitgame: BitGame, *, max_states: int = 400_000,
                 max_transitions: int = 8_000_000, memory_budget: int | None = None,
                 max_listing_work: int | None = None) -> None:
        import numpy as np

        super().__init__(bitgame)
        self.max_listing_work = max_listing_work
        self.listing_work = 0
        self.max_states = max_states
        self.max_transitions = max_transitions
        self.memory_budget = default_memory_budget() if memory_budget is None else memory_budget
        self.names = bitgame.state_bits
        self.bit_index = {n: k for k, n in enumerate(self.names)}
        self._guard_cache: dict[ast.Formula, np.ndarray] = {}
        # by identity, each entry pinning its formula: has-an-InSet flags, and guards asked more
        # than once on a few transitions (strategy extraction asks the same goals again and again)
        self._has_inset_by_id: dict[int, tuple[ast.Formula, bool]] = {}
        self._guard_by_id: dict[int, tuple[ast.Formula, np.ndarray | None]] = {}
        self._stable: tuple[ast.Formula, np.ndarray] | None = None
        self._explore()

    # ------------------------------------------------------------------ enumeration
    def _extend(self, table: dict[Key, np.ndarray], rows: int, free: list[Key],
                conjuncts: list[ast.Formula]) -> tuple[dict[Key, np.ndarray], np.ndarray]:
        """All extensions of ``rows`` partial assignments by the ``free`` bits satisfying ``conjuncts``.

        Returns the extended table and, for each result row, the index of the row it extends.
        """
        import numpy as np

        position = {key: t for t, key in enumerate(free)}
        schedule: dict[int, list[ast.Formula]] = {}
        for c in conjuncts:
            ready = max((position[v] for v in ast.variables(c) if v in position), default=-1)
            schedule.setdefault(ready, []).append(c)
        # evaluating a conjunct keeps one array per node of it (and 4-byte counters)
        nodes = {level: max(4 * sum(1 for _ in ast.walk(c)) for c in cs)
                 for level, cs in schedule.items()}
        work = {level: sum(sum(1 for _ in ast.walk(c)) for c in cs)
                for level, cs in schedule.items()}
        origin = np.arange(rows, dtype=np.int64)
        table = dict(table)

        def prune(level: int) -> None:
            nonlocal origin, table
            ready = schedule.get(level, ())
            if not ready:
                return
            n = len(origin)
            self.listing_work += n * work[level]
            if self.max_listing_work is not None and self.listing_work > self.max_listing_work:
                raise GameTooLargeError(
                    f"listing the game would evaluate more than {self.max_listing_work:,} formula "
                    "nodes; use the bdd back end")
            keep = functools.reduce(np.logical_and, (
                evaluate_array(c, lambda v: table[(v.name, v.primed)], n) for c in ready))
            if not keep.all():
                origin = origin[keep]
                table = {k: a[keep] for k, a in table.items()}

        prune(-1)
        for t, key in enumerate(free):
            n = len(origin)
            if 2 * n > 4 * self.max_transitions:
                raise GameTooLargeError(
                    f"the explicit solver would enumerate more than {4 * self.max_transitions} "
                    "partial assignments; use the bdd back end")
            # the doubled table beside the old one, with the origins and pruning temporaries
            self._check_memory(2 * n * (3 * (len(table) + 1) + 8 + nodes.get(t, 0)))
            origin = np.repeat(origin, 2)
            table = {k: np.repeat(a, 2) for k, a in table.items()}
            table[key] = np.tile(np.array([False, True]), n)
            prune(t)
        return table, origin

    def _pack(self, table: dict[Key, np.ndarray], keys: list[Key], offset: int, n: int) -> np.ndarray:
        import numpy as np

        out = np.zeros(n, dtype=np.int64)
        for k, key in enumerate(keys):
            out |= table[key].astype(np.int64) << (offset + k)
        return out

    def _state_table(self, states: np.ndarray, primed: bool) -> dict[Key, np.ndarray]:
        return {(name, primed): ((states >> k) & 1).astype(bool) for k, name in enumerate(self.names)}

    def _explore(self) -> None:
        import numpy as np

        g = self.game
        inputs = [(n, False) for n in self.bitgame.input_bits]
        outputs = [(n, False) for n in self.bitgame.output_bits]
        if self.n_inputs > 24 or self.n_outputs > 24:
            raise GameTooLargeError("the explicit solver handles at most 24 input and 24 output bits")
        xt, x_origin = self._extend({}, 1, inputs, ast.split_conjuncts(g.env_init))
        n_x = len(x_origin)
        self._init_inputs = self._pack(xt, inputs, 0, n_x) if inputs else np.zeros(n_x, np.int64)
        st, origin = self._extend(xt, n_x, outputs, ast.split_conjuncts(g.sys_init))
        n_s = len(origin)
        init = self._pack(st, inputs, 0, n_s) | self._pack(st, outputs, self.n_inputs, n_s)
        init = np.unique(init)
        states: list[int] = []
        self.index: dict[int, int] = {}
        for s in init.tolist():
            self.index[s] = len(states)
            states.append(s)
        self._init_states = np.array([self.index[s] for s in init.tolist()], dtype=np.int64)
        pair_src, pair_x, triple_pair, triple_dst = [], [], [], []
        n_pairs = n_triples = 0
        rho_e, rho_s = ast.split_conjuncts(g.env_safety), ast.split_conjuncts(g.sys_safety)
        x_free = [(n, True) for n in self.bitgame.input_bits]
        y_free = [(n, True) for n in self.bitgame.output_bits]
        frontier = np.array(states, dtype=np.int64)
        first = 0
        while len(frontier):
            table = self._state_table(frontier, False)
            pt, p_origin = self._extend(table, len(frontier), x_free, rho_e)
            n_p = len(p_origin)
            xs = self._pack(pt, x_free, 0, n_p)
            tt, t_origin = self._extend(pt, n_p, y_free, rho_s)
            n_t = len(t_origin)
            dst = xs[t_origin] | self._pack(tt, y_free, self.n_inputs, n_t)
            pair_src.append(p_origin + first)
            pair_x.append(xs)
            triple_pair.append(t_origin + n_pairs)
            n_pairs += n_p
            n_triples += n_t
            self._check_memory(n_triples * _BYTES_PER_TRANSITION)
            if n_triples > self.max_transitions:
                raise GameTooLargeError(
                    f"the game has more than {self.max_transitions} transitions, over the explicit "
                    "solver's limit; use the bdd back end")
            new = []
            dst_idx = np.empty(n_t, dtype=np.int64)
            index = self.index
            for k, s in enumerate(dst.tolist()):
                idx = index.get(s)
                if idx is None:
                    idx = index[s] = len(states)
                    states.append(s)
                    new.append(s)
                dst_idx[k] = idx
            triple_dst.append(dst_idx)
            if len(states) > self.max_states:
                raise GameTooLargeError(
                    f"the game has more than {self.max_states} reachable states, over the explicit "
                    "solver's limit; use the bdd back end")
            first += len(frontier)
            frontier = np.array(new, dtype=np.int64)
        self.S = np.array(states, dtype=np.int64)
        self.n = len(states)
        cat = lambda parts: np.concatenate(parts) if parts else np.zeros(0, np.int64)
        self.pair_src, self.pair_x = cat(pair_src), cat(pair_x)
        self.triple_pair, self.triple_dst = cat(triple_pair), cat(triple_dst)
        self.triple_src = self.pair_src[self.triple_pair]
        # Both lists are grouped (triples by move, moves by state): cpre reduces over the groups.
        self._moves_with_replies, self._reply_starts = _groups(self.triple_pair)
        self._states_with_moves, self._move_starts = _groups(self.pair_src)
        log.info("explicit game: %d states, %d moves, %d transitions", self.n,
                 len(self.pair_src), len(self.triple_pair))

    def _check_memory(self, need: int) -> None:
        if need > self.memory_budget:
            raise GameTooLargeError(
                f"the explicit solver would need about {need / 2**30:.1f} GiB, over its memory "
                f"budget of {self.memory_budget / 2**30:.1f} GiB; use the bdd back end")

    # ------------------------------------------------------------------ helpers
    def _bits(self, states: np.ndarray, name: str) -> np.ndarray:
        return ((states >> self.bit_index[name]) & 1).astype(bool)

    def _to_int(self, state) -> int:
        return sum(int(b) << k for k, b in enumerate(state))

    def _tuple(self, value: int, lo: int, width: int) -> tuple[int, ...]:
        return tuple((value >> (lo + k)) & 1 for k in range(width))

    def _eval_transitions(self, target: ast.Formula, idx: np.ndarray | None) -> np.ndarray:
        """Evaluate a target on the transitions ``idx`` (all when None)."""
        import numpy as np

        src = self.triple_src if idx is None else self.triple_src[idx]
        dst = self.triple_dst if idx is None else self.triple_dst[idx]
        size = len(src)

        def leaf(v):
            if isinstance(v, InSet):
                return v.set[dst] if v.primed else v.set[src]
            return self._bits(self.S[dst] if v.primed else self.S[src], v.name)

        def has_inset(node) -> bool:
            seen = self._has_inset_by_id.get(id(node))
            if seen is None:
                seen = self._has_inset_by_id[id(node)] = (node, _has_inset(node))
            return seen[1]

        def ev(node) -> np.ndarray:
            if isinstance(node, (ast.And, ast.Or, ast.Not)) and has_inset(node):
                if isinstance(node, ast.Not):
                    return ~ev(node.arg)
                op = np.logical_and if isinstance(node, ast.And) else np.logical_or
                return functools.reduce(op, (ev(a) for a in node.args))
            if isinstance(node, InSet):
                return leaf(node)
            if idx is None or len(self.triple_pair) < 4 * size:
                full = self._guard(node)
                return full if idx is None else full[idx]
            asked = self._guard_by_id.get(id(node))
            if asked is None:  # first time: evaluate on these transitions only
                self._guard_by_id[id(node)] = (node, None)
                return evaluate_array(node, leaf, size)
            if asked[1] is None:
                if node not in self._guard_cache and (len(self._guard_cache) + 1) * len(
                        self.triple_pair) > _GUARD_CACHE_BYTES:
                    return evaluate_array(node, leaf, size)
                asked = self._guard_by_id[id(node)] = (node, self._guard(node))  # shared by equals
            return asked[1][idx]

        return ev(target)

    def _guard(self, f: ast.Formula) -> np.ndarray:
        cached = self._guard_cache.get(f)
        if cached is None:
            src, dst = self.S[self.triple_src], self.S[self.triple_dst]
            cached = evaluate_array(
                f, lambda v: self._bits(dst if v.primed else src, v.name), len(src))
            self._guard_cache[f] = cached
        return cached

    # ------------------------------------------------------------------ algebra
    def true(self):
        import numpy as np

        return np.ones(self.n, dtype=bool)

    def false(self):
        import numpy as np

        return np.zeros(self.n, dtype=bool)

    def from_formula(self, formula):
        return evaluate_array(formula, lambda v: self._bits(self.S, v.name), self.n)

    def conj(self, a, b):
        return a & b

    def disj(self, a, b):
        return a | b

    def neg(self, a):
        return ~a

    def is_empty(self, a) -> bool:
        return not a.any()

    def equal(self, a, b) -> bool:
        import numpy as np

        return bool(np.array_equal(a, b))

    def subset(self, a, b) -> bool:
        return not (a & ~b).any()

    def cpre(self, target, within=None):
        return self._controllable(self._eval_transitions(target, None), within)

    def _controllable(self, val: np.ndarray, within) -> np.ndarray:
        """The states all of whose moves have a reply with ``val`` (``within``, if given)."""
        import numpy as np

        answered = np.zeros(len(self.pair_src), dtype=bool)
        if len(val):
            answered[self._moves_with_replies] = np.logical_or.reduceat(val, self._reply_starts)
        out = np.ones(self.n, dtype=bool)
        if len(answered):
            out[self._states_with_moves] = np.logical_and.reduceat(answered, self._move_starts)
        return out if within is None else out & within

    nu_bound = True

    def nu(self, stable, guard, start, *, family=None, bound=None):
        """Kleene iteration as in :meth:`Backend.nu`, with ``stable`` and ``guard`` evaluated on
        the transitions once per call rather than once per step (and ``stable`` once for the
        calls of one rank, which share it).  With ``bound``: stop as soon as an iterate is
        inside ``bound`` and return it (a superset of the fixpoint, inside ``bound``)."""
        if self._stable is None or self._stable[0] is not stable:
            self._stable = (stable, self._eval_transitions(stable, None))
        fixed = self._stable[1]
        waiting = self._eval_transitions(guard, None) & ~fixed
        x = start
        while True:
            x_next = self._controllable(fixed | (waiting & x[self.triple_dst]), x)
            if self.equal(x_next, x) or (bound is not None and self.subset(x_next, bound)):
                return x_next
            x = x_next

    # ------------------------------------------------------------------ initial conditions
    def initial_inputs(self) -> Iterator[tuple[int, ...]]:
        for x in self._init_inputs.tolist():
            yield self._tuple(x, 0, self.n_inputs)

    def uncovered_initial_input(self, good):
        mask = (1 << self.n_inputs) - 1
        covered = {int(s) & mask for s in self.S[self._init_states[good[self._init_states]]]}
        for x in self._init_inputs.tolist():
            if x not in covered:
                return self._tuple(x, 0, self.n_inputs)
        return None

    # ------------------------------------------------------------------ explicit queries
    def states(self, a, *, inputs=None) -> Iterator[State]:
        import numpy as np

        width = self.n_inputs + self.n_outputs
        mask = (1 << self.n_inputs) - 1
        want = None if inputs is None else self._to_int(inputs)
        for k in np.flatnonzero(a).tolist():
            s = int(self.S[k])
            if want is None or (s & mask) == want:
                yield self._tuple(s, 0, width)

    def contains(self, a, state) -> bool:
        k = self.index.get(self._to_int(state))
        return k is not None and bool(a[k])

    def _pairs(self, state) -> range:
        import numpy as np

        k = self.index[self._to_int(state)]
        lo = int(np.searchsorted(self.pair_src, k, "left"))
        hi = int(np.searchsorted(self.pair_src, k, "right"))
        return range(lo, hi)

    def _pair(self, state, x_next) -> int | None:
        x = self._to_int(x_next)
        for p in self._pairs(state):
            if int(self.pair_x[p]) == x:
                return p
        return None

    def _triples(self, p: int) -> np.ndarray:
        import numpy as np

        lo = int(np.searchsorted(self.triple_pair, p, "left"))
        hi = int(np.searchsorted(self.triple_pair, p, "right"))
        return np.arange(lo, hi)

    def env_moves(self, state):
        for p in self._pairs(state):
            yield self._tuple(int(self.pair_x[p]), 0, self.n_inputs)

    def sys_replies(self, state, x_next):
        p = self._pair(state, x_next)
        if p is None:
            return
        for t in self._triples(p).tolist():
            yield self._tuple(int(self.S[self.triple_dst[t]]), self.n_inputs, self.n_outputs)

    def sys_reply(self, state, x_next, target):
        import numpy as np

        p = self._pair(state, x_next)
        if p is None:
            return None
        idx = self._triples(p)
        if not len(idx):
            return None
        ok = np.flatnonzero(self._eval_transitions(target, idx))
        if not len(ok):
            return None
        return self._tuple(int(self.S[self.triple_dst[idx[ok[0]]]]), self.n_inputs, self.n_outputs)

    def answer_moves_refined(self, state, options):
        """Every move of ``state`` answered at once on its transitions, each option's replies
        narrowed group by group (one evaluation per option and formula tried)."""
        import numpy as np

        pairs = self._pairs(state)
        n = len(pairs)
        if not n:
            return []
        lo = int(np.searchsorted(self.triple_pair, pairs.start, "left"))
        hi = int(np.searchsorted(self.triple_pair, pairs.stop - 1, "right"))
        idx = np.arange(lo, hi)
        pid = self.triple_pair[idx] - pairs.start  # the move of each transition, 0..n-1
        evaluated: dict[int, tuple[ast.Formula, np.ndarray]] = {}

        def here(f: ast.Formula) -> np.ndarray:
            hit = evaluated.get(id(f))
            if hit is None:
                hit = evaluated[id(f)] = (f, self._eval_transitions(f, idx))
            return hit[1]

        def answered(mask: np.ndarray) -> np.ndarray:
            return np.bincount(pid[mask], minlength=n) > 0

        remaining = np.ones(n, dtype=bool)
        reply = np.full(n, -1)
        option = np.full(n, -1)
        for k, (target, groups) in enumerate(options):
            if not remaining.any():
                break
            b = here(target) & remaining[pid]
            if not b.any():
                continue
            moves = answered(b)
            remaining &= ~moves
            for group in groups:
                undecided, chosen = moves.copy(), np.zeros(len(idx), dtype=bool)
                for extra in group:
                    if not undecided.any():
                        break
                    c = b & here(extra) & undecided[pid]
                    if c.any():
                        chosen |= c
                        undecided &= ~answered(c)
                b = chosen | (b & undecided[pid])
            first = np.flatnonzero(b)
            movers, at = np.unique(pid[first], return_index=True)
            reply[movers] = idx[first[at]]
            option[movers] = k
        out = []
        for m, p in enumerate(pairs):
            x = self._tuple(int(self.pair_x[p]), 0, self.n_inputs)
            if option[m] < 0:
                out.append((x, None, None))
            else:
                y = self._tuple(int(self.S[self.triple_dst[reply[m]]]), self.n_inputs,
                                self.n_outputs)
                out.append((x, y, int(option[m])))
        return out

    def env_choice(self, state, target):
        for p in self._pairs(state):
            idx = self._triples(p)
            if not len(idx) or self._eval_transitions(target, idx).all():
                return self._tuple(int(self.pair_x[p]), 0, self.n_inputs)
        return None

    def stats(self) -> dict[str, Any]:
        return {"states": self.n, "moves": int(len(self.pair_src)),
                "transitions": int(len(self.triple_pair))}


def _groups(keys: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """For a sorted key array: the distinct keys and the index where each one's run starts."""
    import numpy as np

    if not len(keys):
        return keys, keys
    starts = np.flatnonzero(np.r_[True, keys[1:] != keys[:-1]])
    return keys[starts], starts


#: the most bytes of whole-game guard arrays kept for transition evaluation
_GUARD_CACHE_BYTES = 1 << 28


def _has_inset(node) -> bool:
    return any(isinstance(n, InSet) for n in ast.walk(node))
