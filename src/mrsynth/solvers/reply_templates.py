"""Replies described relative to the state: the reply templates of the CEGAR back ends.

A reply ``y'`` that the system solver finds for a pair ``(s, x')`` is generalised (by the
unsatisfiable core of "this reply fails here") to a cube of pairs it answers.  How the reply is
*described* decides how large that cube can be: described by constants ("robot 2 activates r5"),
it answers only the pairs where r5 is the right place for robot 2 to be heading; described
relative to the pair ("robot 2 keeps its activation", ``a_2' = a_2``, or "robot 2 stays where it
is sensed", ``a_2' = c_2'``), it answers wherever that rule does, whatever robot 2's place.

A template gives every output bit exactly one defining literal over ``(s, x')`` and the bit
itself, so at every pair it names one reply:

* ``y' <-> b`` for a bit ``b`` that rho_s ties the output to (every reply satisfies it);
* for the bits of a binary-encoded integer output ``v``: ``v'[k] <-> w[k]`` for every bit ``k``,
  with ``w`` the current value of ``v`` itself (keep) or the next value of an input variable of
  the same domain (copy), when the reply's value equals it (form ``relative``); likewise
  a Boolean output copies its own current value or the Boolean input whose name it shares the
  longest suffix with (``carrying_glass`` copies ``glass``: "carry what is sensed");
* otherwise the bit's value, ``y'`` or ``!y'``.

The fixpoint describes replies in the ``constant`` form (ties, else values: relative forms gave
more cubes, ``experiments/results/sat_methods.md``); strategy extraction
(:mod:`~mrsynth.solvers.cegar.answers`) in ``booleans`` by default, checking one template
against every move of a state at once.

The candidates of an output are tried in a fixed order: the input variable of the same domain
whose name shares the longest suffix with the output's (``c_robot2`` for ``a_robot2``: "stay
where sensed"), then the other such inputs, then the output's own current value ("keep").
"""

from __future__ import annotations

from typing import Sequence

from ..game.bits import BitGame
from ..logic import ast

#: how replies are described: ``constant`` (values; ties only), ``booleans`` (Boolean outputs
#: also as copies) or ``relative`` (integer outputs too)
REPLY_FORMS = ("constant", "booleans", "relative")

Key = tuple[str, bool]


def _common_suffix(a: str, b: str) -> int:
    n = 0
    while n < min(len(a), len(b)) and a[-1 - n] == b[-1 - n]:
        n += 1
    return n


def _likeness(a: str, b: str) -> int:
    """How alike two variable names are: the lengths of their common prefix and suffix."""
    prefix = 0
    while prefix < min(len(a), len(b)) and a[prefix] == b[prefix]:
        prefix += 1
    return prefix + _common_suffix(a, b)


class ReplyTemplates:
    """The reply descriptions of one game.

    Parameters
    ----------
    bitgame
        The game.
    partners
        Per output bit, the tie ``y' <-> b`` rho_s implies (see
        :class:`~mrsynth.solvers.cegar.queries.ExplicitQueries`, which finds them once).
    relative
        Describe outputs relative to the pair where the reply allows.
    integers
        With ``relative``: integer outputs too (else only Boolean ones).
    """

    def __init__(self, bitgame: BitGame, partners: dict[str, ast.Formula], *,
                 relative: bool = True, integers: bool = True) -> None:
        self.outputs = tuple(bitgame.output_bits)
        self.inputs = tuple(bitgame.input_bits)
        state = tuple(bitgame.state_bits)
        self._pos = {name: k for k, name in enumerate(state)}
        self._in_pos = {name: k for k, name in enumerate(self.inputs)}
        self._out_pos = {name: k for k, name in enumerate(self.outputs)}
        self._fixed: list[tuple[ast.Formula, ast.Formula, Key | None, bool] | None] = []
        for name in self.outputs:
            tie = partners.get(name)
            if tie is None:
                self._fixed.append(None)
            else:
                b = tie.right
                neg = isinstance(b, ast.Not)
                v = b.arg if neg else b
                self._fixed.append((tie, tie, (v.name, v.primed), neg))
        self._lit = {(name, v): ast.Var(name, True) if v else ast.Not(ast.Var(name, True))
                     for name in self.outputs for v in (0, 1)}
        # integer outputs: (output bit positions, [(candidate bits, primed, copy formulas)])
        self._groups: list[tuple[list[int], list[tuple[list[str], bool, list[ast.Formula]]]]] = []
        if relative:
            self._build_groups(bitgame, integers)

    def _build_groups(self, bitgame: BitGame, integers: bool) -> None:
        def integer(lay):
            return (integers and lay.encoding == "binary" and not lay.variable.is_bool
                    and lay.bits)

        def boolean(lay):
            return lay.variable.is_bool

        layouts = [lay for lay in bitgame.layouts if integer(lay) or boolean(lay)]
        ins = [lay for lay in layouts if all(b in self._in_pos for b in lay.bits)]
        for lay in layouts:
            if not all(b in self._out_pos for b in lay.bits):
                continue
            if any(self._fixed[self._out_pos[b]] is not None for b in lay.bits):
                continue
            name = lay.variable.name
            if integer(lay):
                same = [w for w in ins if integer(w) and w.variable.domain == lay.variable.domain
                        and len(w.bits) == len(lay.bits)]
            else:  # a Boolean output copies the Boolean inputs named most like it, if any
                score = {w.variable.name: _likeness(name, w.variable.name)
                         for w in ins if boolean(w)}
                best = max(score.values(), default=0)
                same = [w for w in ins if boolean(w) and best > 1
                        and score[w.variable.name] == best]
            same.sort(key=lambda w: (-_likeness(name, w.variable.name), w.variable.name))
            cands = [(list(w.bits), True) for w in same] + [(list(lay.bits), False)]
            entries = []
            for bits, primed in cands:
                copies = [ast.Iff(ast.Var(y, True), ast.Var(b, primed))
                          for y, b in zip(lay.bits, bits)]
                entries.append((bits, primed, copies))
            self._groups.append(([self._out_pos[b] for b in lay.bits], entries))

    def describe(self, state: Sequence[int], x_next: Sequence[int], y_next: Sequence[int]
                 ) -> tuple[list[ast.Formula], tuple]:
        """The defining formula of every output bit of the reply ``y_next`` at ``(state, x_next)``
        and the template (to :meth:`instantiate` at other pairs)."""
        forms: list[ast.Formula | None] = [None] * len(self.outputs)
        spec: list[tuple] = [()] * len(self.outputs)
        for k, fixed in enumerate(self._fixed):
            if fixed is not None:
                forms[k] = fixed[0]
                spec[k] = ("bit", fixed[2], fixed[3])
        for positions, entries in self._groups:
            want = [y_next[p] for p in positions]
            for bits, primed, copies in entries:
                have = [self._read(b, primed, state, x_next) for b in bits]
                if have == want:
                    for p, b, f in zip(positions, bits, copies):
                        forms[p] = f
                        spec[p] = ("bit", (b, primed), False)
                    break
        for k, name in enumerate(self.outputs):
            if forms[k] is None:
                forms[k] = self._lit[(name, y_next[k])]
                spec[k] = ("const", y_next[k])
        return forms, tuple(spec)

    def instantiate(self, spec: tuple, state: Sequence[int], x_next: Sequence[int]
                    ) -> tuple[int, ...]:
        """The reply a template names at the pair ``(state, x_next)``."""
        out = []
        for entry in spec:
            if entry[0] == "const":
                out.append(entry[1])
            else:
                (b, primed), neg = entry[1], entry[2]
                out.append(self._read(b, primed, state, x_next) ^ int(neg))
        return tuple(out)

    def _read(self, bit: str, primed: bool, state: Sequence[int], x_next: Sequence[int]) -> int:
        return x_next[self._in_pos[bit]] if primed else state[self._pos[bit]]
