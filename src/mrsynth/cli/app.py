"""The ``mrsynth`` command line.

``mrsynth synth SPEC`` prints ``REALIZABLE`` or ``UNREALIZABLE`` as its first line and exits 10 or
20 (the SYNTCOMP convention); bad input prints one message ``file:line:column: ...`` on stderr and
exits 2.  Every subcommand explains itself with ``--help``.
"""

from __future__ import annotations

import argparse
import logging
import sys
from typing import Sequence

from .. import __version__
from ..errors import MrsynthError, SpecError
from . import compare, explain, export, export_controller, play, show, simulate, synth, verify
from .options import EXIT_ERROR

log = logging.getLogger(__name__)

DESCRIPTION = """\
Synthesize correct-by-construction controllers for robot teams from GR(1) tasks
(Raman & Kress-Gazit, ICRA 2014), or prove that none exists.

SPEC is a task file (.yaml: workspace, robots, GR(1) formulas over robot propositions)
or a slugs file (.structuredslugs, .slugsin) or a gr1c file (.spc)."""

EPILOG = """\
exit status: 10 realizable, 20 unrealizable (SYNTCOMP), 2 bad input, 0/1 for verify,
  124 out of time (synth --timeout)
examples:
  mrsynth synth examples/example2.yaml --encoding one-at-a-time
  mrsynth synth examples/example1.yaml --solver z3 -o ex1.json
  mrsynth verify examples/example1.yaml ex1.json
  mrsynth show examples/example2.yaml ex2.json --png ex2-controller.png"""


#: the subcommands, in the order of ``--help``: each module adds its parser (and sets ``run``)
COMMANDS = (synth, verify, export, compare, simulate, show, explain, export_controller, play)


def build_parser() -> argparse.ArgumentParser:
    """The ``mrsynth`` argument parser with every subcommand."""
    parser = argparse.ArgumentParser(
        prog="mrsynth", description=DESCRIPTION, epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--version", action="version", version=f"mrsynth {__version__}")
    parser.add_argument("-v", "--verbose", action="count", default=0,
                        help="log progress (-v) or details (-vv) on stderr")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for command in COMMANDS:
        command.add_parser(sub)
    return parser


#: The options that name a file a subcommand writes (named when a write fails).
OUTPUT_OPTIONS = ("output", "png", "svg", "pdf", "gif", "trace", "dot", "results")


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    logging.basicConfig(level=[logging.WARNING, logging.INFO, logging.DEBUG][min(args.verbose, 2)],
                        format="%(levelname)s %(name)s: %(message)s")
    if not getattr(args, "run", None):
        parser.print_help()
        return EXIT_ERROR
    try:
        return args.run(args)
    except SpecError as err:
        print(str(err), file=sys.stderr)
        return EXIT_ERROR
    except MrsynthError as err:
        print(f"mrsynth: error: {err}", file=sys.stderr)
        return EXIT_ERROR
    except OSError as err:
        name = getattr(err, "filename", None)
        if name:
            print(f"mrsynth: {name}: {err.strerror or err}", file=sys.stderr)
        else:   # a write that failed after its file was opened (/dev/full): name the outputs
            outputs = [str(v) for k in OUTPUT_OPTIONS if (v := getattr(args, k, None))]
            where = (outputs[0] if len(outputs) == 1 else "one of " + ", ".join(outputs)
                     if outputs else "an output file")
            print(f"mrsynth: cannot write {where}: {err.strerror or err}", file=sys.stderr)
        return EXIT_ERROR

