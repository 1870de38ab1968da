"""The synthesis front end: games from files, ``synthesize`` and its result, controller files and
their check; :mod:`mrsynth.api` re-exports them beside ``explain``, ``simulate`` and ``compare``."""
