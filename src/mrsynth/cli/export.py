"""``mrsynth export``: write any specification as a slugs file.

A task file is encoded first (``--encoding``, ``--region-encoding`` as for ``synth``); a slugs
file is rewritten.  ``--to structuredslugs`` writes the finite-domain game, ``--to slugsin`` the
bit-level game slugs solves.
"""

from __future__ import annotations

import argparse
import logging
import sys
from pathlib import Path

from ..errors import SpecError
from ..interop.slugsin_writer import write_slugsin
from ..interop.structuredslugs_writer import write_structuredslugs
from ..spec.loading import load_bitgame
from .options import add_spec_options, check_outputs, load_options

log = logging.getLogger(__name__)

FORMATS = ("structuredslugs", "slugsin")


def add_parser(sub) -> None:
    """Add the ``export`` subcommand to the ``mrsynth`` command line."""
    p = sub.add_parser(
        "export", help="write a specification as a slugs file",
        description="Write SPEC (a task file, encoded first, or a slugs file) in one of slugs' "
                    "input formats: structuredslugs (finite-domain variables) or slugsin "
                    "(the bits slugs solves). Exit 0, or 2 on bad input.")
    add_spec_options(p)
    p.add_argument("--format", "--to", dest="to", choices=FORMATS, default="structuredslugs",
                   help="output format (default structuredslugs)")
    p.add_argument("-o", "--output", metavar="FILE", help="write to FILE instead of stdout")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Run ``mrsynth export``."""
    check_outputs(args)
    bitgame = load_bitgame(args.spec, load_options(args))
    try:
        text = (write_slugsin(bitgame) if args.to == "slugsin"
                else write_structuredslugs(bitgame.source))
    except SpecError as err:
        raise err.located(file=str(args.spec))
    if args.output:
        Path(args.output).write_text(text, encoding="utf-8")
        log.info("wrote %s", args.output)
    else:
        sys.stdout.write(text)
    return 0
