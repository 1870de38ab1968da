"""The ``mrsynth`` command line: :func:`main` and one module per subcommand.

``app.py`` builds the parser from the subcommand modules (each has ``add_parser(sub)`` and a
``run(args)``), ``options.py`` holds what they share (the spec options, exit statuses),
``statusline.py`` the progress line of a long solve.
"""

from .app import main

__all__ = ["main"]
