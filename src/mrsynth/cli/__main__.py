"""``python -m mrsynth.cli``: the ``mrsynth`` command."""

import sys

from .app import main

sys.exit(main())
