"""Another BDD engine: OxiDD (PyPI ``oxidd``, multi-threaded) against CUDD on the same fixpoint.

A prototype, not a back end: the game's relations, care set and goals are built by the ``bdd``
back end (CUDD), copied node by node into an OxiDD manager (``oxidd.bcdd``, complement edges as
in CUDD, the same variable order), and the same GR(1) fixpoint (the default "each-goal" mu Y
iteration of :mod:`mrsynth.solvers.fixpoint`, monolithic relations, ``cpre`` as
``forall x'. rho_e -> exists y'. rho_s & target'`` by relational products) runs on each engine:
CUDD through ``dd.cudd`` (the back end's manager, and a fresh copy whose computed table starts
at 4M entries instead of dd's 262,144), OxiDD with 1 and 2 threads.  The winning regions are compared (their
numbers of states must agree) and the seconds of the fixpoint are reported, the medians of
``--runs`` runs per engine, the engines interleaved in each round, every run on fresh managers
(so that no engine answers from the caches of an earlier run).

Usage: ``python experiments/oxidd_engine.py [--runs 3] [--match TEXT]``; writes
``experiments/results/oxidd_engine.md``.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _common import RESULTS, command_line, header  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent

#: (label, spec, fairness)
GAMES = (
    ("example1", str(ROOT / "examples" / "example1.yaml"), "per-robot"),
    ("patrol-2r-3x3 per-region", "patrol:2:3x3", "per-region"),
    ("patrol-3r-3x3 per-robot", "patrol:3:3x3", "per-robot"),
    ("patrol-3r-3x3 per-region", "patrol:3:3x3", "per-region"),
)


class Cudd:
    """The operations the fixpoint needs, on dd.cudd."""

    def __init__(self, backend, prime: dict[str, str], xp: list[str], yp: list[str]) -> None:
        from dd import cudd

        self.b = backend.bdd
        self.true, self.false = self.b.true, self.b.false
        self.prime_map, self.xp, self.yp = prime, xp, yp
        self.and_exists = cudd.and_exists

    def prime(self, u):
        return self.b.let(self.prime_map, u)

    def exists_and(self, u, v, qvars):
        return self.and_exists(u, v, qvars)

    def count(self, u, n: int) -> int:
        return int(self.b.count(u, nvars=n))


class CuddCopy(Cudd):
    """dd.cudd again, in a fresh manager whose computed table starts at ``cache`` entries."""

    def __init__(self, backend, prime, xp, yp, cache: int) -> None:
        from dd import cudd

        self.b = cudd.BDD(initial_cache_size=cache)
        self.b.configure(reordering=False)
        src = backend.bdd
        self.b.declare(*sorted(src.vars, key=src.level_of_var))
        self.src = src
        self.true, self.false = self.b.true, self.b.false
        self.prime_map, self.xp, self.yp = prime, xp, yp
        self.and_exists = cudd.and_exists

    def copy(self, u):
        return self.src.copy(u, self.b)


class Oxidd:
    """The same operations on an OxiDD manager with complement edges (``oxidd.bcdd``)."""

    def __init__(self, cudd_bdd, names: list[str], prime: dict[str, str], xp: list[str],
                 yp: list[str], threads: int) -> None:
        from oxidd.bcdd import BCDDManager

        self.src = cudd_bdd
        self.m = BCDDManager(1 << 24, 1 << 22, threads)
        ordered = sorted(names, key=cudd_bdd.level_of_var)
        self.m.add_named_vars(ordered)
        self.vars = {name: self.m.var(name) for name in ordered}
        self.true, self.false = self.m.true(), self.m.false()
        self.xp, self.yp = xp, yp
        pairs = [(self.m.name_to_var(a), self.vars[b]) for a, b in prime.items()]
        self.subst = self.true.make_substitution(pairs)
        self.cube_xp = self._cube(xp)
        self.cube_yp = self._cube(yp)
        self.cubes = {tuple(xp): self.cube_xp, tuple(yp): self.cube_yp}
        self.memo: dict = {}

    def _cube(self, names):
        out = self.true
        for name in names:
            out = out & self.vars[name]
        return out

    def copy(self, u):
        """The CUDD function ``u`` in this manager (Shannon expansion, memoised)."""
        b = self.src
        if u == b.true:
            return self.true
        if u == b.false:
            return self.false
        hit = self.memo.get(u)
        if hit is not None:
            return hit
        var = u.var
        low = self.copy(b.let({var: False}, u))
        high = self.copy(b.let({var: True}, u))
        out = self.vars[var].ite(high, low)
        self.memo[u] = out
        return out

    def prime(self, u):
        return u.substitute(self.subst)

    def exists_and(self, u, v, qvars):
        from oxidd.util import BooleanOperator

        return u.apply_exists(BooleanOperator.AND, v, self.cubes[tuple(qvars)])

    def count(self, u, n: int) -> int:
        return int(u.sat_count(len(self.vars))) >> (len(self.vars) - n)


def fixpoint(e, rho_e, rho_s, care, sys_goals, env_goals):
    """The winning region inside the care set: each-goal mu Y, no recycling, monolithic
    relations; returns it and the number of ``cpre`` calls."""
    calls = 0

    def exists_reply(t):
        return e.exists_and(rho_s, t, e.yp)

    def forall_move(r):
        return ~e.exists_and(rho_e, ~r, e.xp)

    def nu(stable, guard, start):
        nonlocal calls
        waiting = guard & ~stable
        fixed = exists_reply(stable)
        x = start
        while True:
            calls += 1
            x_next = forall_move(fixed | exists_reply(waiting & e.prime(x))) & x
            if x_next == x:
                return x
            x = x_next

    z = care
    m = len(env_goals)
    while True:
        changed = False
        for js in sys_goals:
            y = e.false
            idle = step = 0
            while idle < m:
                i = step % m
                step += 1
                stable = (js & e.prime(z)) | e.prime(y)
                x = nu(stable, ~env_goals[i], z)
                if (x & ~y) == e.false:
                    idle += 1
                    continue
                idle = 0
                y = y | x
                if y == z:
                    break
            if (z & ~y) != e.false:
                z = z & y
                changed = True
        if not changed:
            return z, calls


def _engines(bitgame):
    """Fresh managers: the bdd back end's CUDD and two OxiDD copies (1 and 2 threads), each with
    its relations, care set and goals; and the seconds the copies took."""
    from mrsynth.solvers.fixpoint import care_formula
    from mrsynth.solvers.registry import get_backend

    backend = get_backend("bdd")(bitgame)
    game = bitgame.game
    n = len(bitgame.state_bits)
    cur = [f"v{k}" for k in range(n)]
    nxt = [f"v{k}'" for k in range(n)]
    prime = dict(zip(cur, nxt))
    n_in = len(bitgame.input_bits)
    xp, yp = nxt[:n_in], nxt[n_in:]
    parts = {"rho_e": backend.rho_e, "rho_s": backend.rho_s,
             "care": backend.from_formula(care_formula(game)),
             "sys": [backend.from_formula(g) for g in game.sys_goals],
             "env": [backend.from_formula(g) for g in game.env_goals]}
    engines = {"cudd": (Cudd(backend, prime, xp, yp), parts)}
    big = CuddCopy(backend, prime, xp, yp, 1 << 22)
    engines["cudd-4M"] = (big, {k: ([big.copy(u) for u in v] if isinstance(v, list)
                                    else big.copy(v)) for k, v in parts.items()})
    copy_seconds = 0.0
    for threads in (1, 2):
        o = Oxidd(backend.bdd, cur + nxt, prime, xp, yp, threads)
        t0 = time.perf_counter()
        copied = {k: ([o.copy(u) for u in v] if isinstance(v, list) else o.copy(v))
                  for k, v in parts.items()}
        copy_seconds = time.perf_counter() - t0
        engines[f"oxidd-{threads}"] = (o, copied)
    return engines, copy_seconds


def run_game(spec: str, fairness: str, runs: int) -> dict:
    """Each run on fresh managers (no engine keeps its caches from an earlier run)."""
    from heuristics import _bitgame

    bitgame = _bitgame(spec, "interleaved", fairness)
    n = len(bitgame.state_bits)
    seconds: dict[str, list[float]] = {}
    states: dict[str, int] = {}
    calls: dict[str, int] = {}
    for _ in range(runs):
        engines, copy_seconds = _engines(bitgame)
        for name, (e, p) in engines.items():
            t0 = time.perf_counter()
            z, k = fixpoint(e, p["rho_e"], p["rho_s"], p["care"], p["sys"], p["env"])
            seconds.setdefault(name, []).append(time.perf_counter() - t0)
            states[name] = e.count(z, n)
            calls[name] = k
        del engines
    return {"seconds": {k: statistics.median(v) for k, v in seconds.items()},
            "states": states, "calls": calls, "copy_seconds": copy_seconds}


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--match", default="")
    parser.add_argument("--out", type=Path, default=RESULTS)
    args = parser.parse_args(argv)
    lines = [header("OxiDD against CUDD on the same fixpoint",
                    command_line("oxidd_engine.py", argv)),
             f"Seconds of the winning-region fixpoint (median of {args.runs} runs per engine, "
             "engines interleaved), the relations copied from CUDD beforehand; `states` is the "
             "size of the winning region inside the care set (the same for every engine, else "
             "the row says `DIFFER`).", "",
             "| game | states | cpre | cudd | cudd, 4M cache | oxidd 1 thread | oxidd 2 threads "
             "| oxidd-1 / cudd |",
             "|---|---|---|---|---|---|---|---|"]
    for label, spec, fairness in GAMES:
        if args.match not in label:
            continue
        r = run_game(spec, fairness, args.runs)
        s = r["seconds"]
        same = len(set(r["states"].values())) == 1
        lines.append(f"| {label} | {r['states']['cudd'] if same else 'DIFFER'} | "
                     f"{r['calls']['cudd']} | {s['cudd']:.2f} | {s['cudd-4M']:.2f} | "
                     f"{s['oxidd-1']:.2f} | "
                     f"{s['oxidd-2']:.2f} | {s['oxidd-1'] / s['cudd']:.2f} |")
        print(lines[-1], file=sys.stderr, flush=True)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "oxidd_engine.md").write_text("\n".join(lines) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
