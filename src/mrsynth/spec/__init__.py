"""The specification file: from a path to a bit-level game, and how a strategy was made from it.

``loading.py`` reads a task file (through a motion encoding) or a game file (by its suffix, the
readers of ``formats.py``) into a :class:`~mrsynth.game.bits.BitGame` under
:class:`~mrsynth.spec.loading.LoadOptions`; ``provenance.py`` records those options and the
file's SHA-256 in a strategy file and reads them back, so that ``verify``, ``simulate`` and
``show`` rebuild the same game.
"""
