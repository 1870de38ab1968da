"""slugs' integer bits back into integer variables, so that a ``.slugsin`` game can be written
as ``.structuredslugs``.

slugs' compiler turns ``x: lo...hi`` into the bits ``x@0.lo.hi``, ``x@1``, ... ``x@(k-1)``
(least significant first) and refuses ``@`` in a name it is given, so a ``.slugsin`` file with
such bits cannot declare them as they are.  :func:`regroup` declares each complete group as the
integer ``x: lo...lo+2^k-1`` (every bit pattern a value, so no range constraint is added and the
game is the same one: the range constraint, where the file has it, stays one of its formulas)
and writes every bit ``x@i`` as the values of ``x`` whose offset from ``lo`` has bit ``i`` set.

Examples
--------
>>> from mrsynth.game.game import Game, Variable
>>> from mrsynth.logic import ast
>>> g = Game((Variable("x@0.1.3", "env"), Variable("x@1", "env")), (),
...          env_init=(ast.Var("x@1"),))
>>> h = regroup(g)
>>> h.inputs[0].name, h.inputs[0].domain.lo, h.inputs[0].domain.hi
('x', 1, 4)
>>> ast.to_text(h.env_init[0])
'(x = 3) | (x = 4)'
"""

from __future__ import annotations

import re
from dataclasses import replace

from ..game.game import Domain, Game, Variable
from ..logic import ast

_FIRST = re.compile(r"(?P<base>.+)@0\.(?P<lo>-?\d+)\.(?P<hi>-?\d+)\Z")
_NEXT = re.compile(r"(?P<base>.+)@(?P<k>[1-9]\d*)\Z")


def regroup(game: Game) -> Game | None:
    """``game`` with each complete group of slugs integer bits as one integer variable, or
    ``None`` when a name with ``@`` is not part of such a group (the caller reports it)."""
    owners = {v.name: v.owner for v in game.variables}
    groups: dict[str, tuple[int, list[str]]] = {}
    for v in game.variables:
        m = _FIRST.match(v.name)
        if m and v.is_bool:
            groups[m["base"]] = (int(m["lo"]), [v.name])
    for base, (lo, bits) in groups.items():
        k = 1
        while f"{base}@{k}" in owners:
            bits.append(f"{base}@{k}")
            k += 1
        if any(owners[b] != owners[bits[0]] for b in bits):
            return None
    grouped = {b: (base, i) for base, (_, bits) in groups.items() for i, b in enumerate(bits)}
    if any("@" in v.name and v.name not in grouped for v in game.variables):
        return None
    if any(base in owners for base in groups):
        return None

    def variables(side: tuple[Variable, ...]) -> tuple[Variable, ...]:
        out, seen = [], set()
        for v in side:
            if v.name not in grouped:
                out.append(v)
                continue
            base = grouped[v.name][0]
            if base not in seen:
                seen.add(base)
                lo, bits = groups[base]
                out.append(Variable(base, v.owner, Domain(lo, lo + (1 << len(bits)) - 1)))
        return tuple(out)

    def bit(atom):
        if not isinstance(atom, ast.Var) or atom.name not in grouped:
            return atom
        base, i = grouped[atom.name]
        lo, bits = groups[base]
        values = [lo + off for off in range(1 << len(bits)) if (off >> i) & 1]
        return ast.disj(*(ast.Compare("=", ast.IntVar(base, atom.primed, pos=atom.pos),
                                      ast.IntConst(v)) for v in values))

    parts = {p: tuple(ast.map_atoms(f, bit) for f in getattr(game, p))
             for p in ("env_init", "sys_init", "env_safety", "sys_safety", "env_liveness",
                       "sys_liveness")}
    return replace(game, inputs=variables(game.inputs), outputs=variables(game.outputs), **parts)
