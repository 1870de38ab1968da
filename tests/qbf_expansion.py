"""A QBF solver for formulas with few universal variables, by universal expansion into SAT.

The reference the QBF encodings of bounded synthesis are checked against: it shares nothing with
a QBF solver, and on tiny games (a handful of input bits) it is exact and fast.  Only prefixes
``exists A forall X exists B`` (any block may be missing) are handled.
"""

from __future__ import annotations

import itertools

from pysat.solvers import Solver


def expand_and_solve(formula, max_universal: int = 12):
    """The outermost block's assignment of a true ``formula`` (a value function), or None."""
    prefix = list(formula.prefix)
    outer: list[int] = prefix.pop(0)[1] if prefix and prefix[0][0] == "e" else []
    universal: list[int] = prefix.pop(0)[1] if prefix and prefix[0][0] == "a" else []
    inner: list[int] = prefix.pop(0)[1] if prefix and prefix[0][0] == "e" else []
    assert not prefix, "only exists-forall-exists prefixes"
    assert len(universal) <= max_universal, "too many universal variables to expand"
    top = max([abs(l) for cl in formula.clauses for l in cl] + outer + universal + inner + [0])
    inner_set, uni = set(inner), {v: k for k, v in enumerate(universal)}
    solver = Solver(name="cadical195")
    try:
        for copy, values in enumerate(itertools.product((False, True), repeat=len(universal))):
            base = top * (copy + 1)
            for cl in formula.clauses:
                out, sat = [], False
                for lit in cl:
                    v = abs(lit)
                    if v in uni:
                        if values[uni[v]] == (lit > 0):
                            sat = True
                            break
                        continue
                    out.append((v + base if v in inner_set else v) * (1 if lit > 0 else -1))
                if sat:
                    continue
                if not out:
                    return None
                solver.add_clause(out)
        if not solver.solve():
            return None
        model = set(l for l in solver.get_model() if l > 0)
    finally:
        solver.delete()
    return lambda v: v in model
