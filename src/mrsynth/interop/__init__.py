"""slugs' game formats in and out: ``.structuredslugs`` and ``.slugsin``; gr1c's ``.spc`` in
(:mod:`mrsynth.interop.spc`, docs/formats.md).

Readers give the project's finite-domain :class:`~mrsynth.game.game.Game` with slugs' default
forall-exists initial semantics; writers produce files slugs reads.  Conventions follow slugs
(repository VerifiableRobotics/slugs): an integer ``x: a...b`` is stored as the bits of
``value - a``, least significant first, named ``x@0.a.b``, ``x@1``, ...; when ``b - a + 1`` is not a
power of two its owner gets a range constraint (on the value in its initial condition and on the
next value in its safety) -- this is :func:`mrsynth.game.bits.bit_blast`.

Choices, where slugs leaves room:

* ``+`` is exact integer addition, never wrapping around: slugs' translator adds with a
  ripple-carry adder that keeps the final carry, and compares bit vectors of different widths
  by padding with zeros (``recurseCalculationSubformula`` / ``computeCalculationSubformula`` in
  ``tools/StructuredSlugsParser/compiler.py``).  So ``y' = x' + 1`` with ``x, y: 0...3`` forbids
  ``x' = 3``.
* ``rank`` in a JSON strategy is the index of the system goal being pursued (slugs'
  ``current.second``), which is :attr:`mrsynth.controller.strategy.StrategyNode.goal`.
* Binary operators of structuredslugs associate to the left and ``^`` ranks below ``|``, as in
  slugs' grammar; the writer parenthesizes every nested operator.

slugs' explicit JSON strategies are a form of the controller
(:mod:`mrsynth.controller.strategy_json`); which reader a file gets by its suffix is
:mod:`mrsynth.spec.formats`.
"""

from .slugsin import read_slugsin
from .slugsin_writer import to_slugsin, write_slugsin
from .spc import read_spc
from .structuredslugs import read_structuredslugs
from .structuredslugs_writer import to_structuredslugs, write_structuredslugs

__all__ = [
    "read_slugsin",
    "read_spc",
    "read_structuredslugs",
    "to_slugsin",
    "to_structuredslugs",
    "write_slugsin",
    "write_structuredslugs",
]
