"""The ``mrsynth`` command line.

``mrsynth synth SPEC`` prints ``REALIZABLE`` or ``UNREALIZABLE`` as its first line and exits 10 or
20 (the SYNTCOMP convention); bad input prints one message ``file:line:column: ...`` on stderr and
exits 2.  Every subcommand explains itself with ``--help``.
"""

from __future__ import annotations

import argparse
import importlib
import logging
import sys
from typing import Sequence

from .. import __version__
from ..errors import MrsynthError, SpecError

log = logging.getLogger(__name__)

#: exit status of bad input (as :data:`mrsynth.cli.options.EXIT_ERROR`, which this module does
#: not import: ``options`` loads the API)
EXIT_ERROR = 2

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


#: the subcommands, in the order of ``--help``, with the one line ``mrsynth --help`` gives each:
#: the module ``mrsynth.cli.<name>`` (``-`` as ``_``) adds its parser (and sets ``run``), and is imported only when
#: its command runs, so that ``mrsynth --help`` and each command load only what they use
COMMANDS = {
    "synth": "decide realizability; build a strategy or counterstrategy",
    "verify": "check a strategy or counterstrategy against a specification",
    "export": "write a specification as a slugs file",
    "compare": "compare encodings and back ends on the same specs",
    "simulate": "replay a strategy or counterstrategy in a pymunk physics world",
    "show": "draw a task's workspace or a controller (PNG, SVG, PDF, DOT)",
    "explain": "name the lines that make a specification unrealizable, or warn",
    "export-controller": "write a strategy as a controller to run without mrsynth",
    "play": "play a controller step by step, or lose to the counterstrategy, in the browser",
}


def build_parser(commands: Sequence[str] | None = None) -> argparse.ArgumentParser:
    """The ``mrsynth`` argument parser.

    Parameters
    ----------
    commands
        The subcommands whose modules are imported to add their full parsers (all of them when
        None); the others are listed with their line of :data:`COMMANDS` only.
    """
    parser = argparse.ArgumentParser(
        prog="mrsynth", description=DESCRIPTION, epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--version", action="version", version=f"mrsynth {__version__}")
    parser.add_argument("-v", "--verbose", action="count", default=0,
                        help="log progress (-v) or details (-vv) on stderr")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    full = set(COMMANDS if commands is None else commands)
    for name, summary in COMMANDS.items():
        if name in full:
            module_of(name).add_parser(sub)
        else:
            sub.add_parser(name, help=summary)
    return parser


def module_of(name: str):
    """The module of the subcommand ``name`` (``mrsynth.cli.<name>``, ``-`` read as ``_``),
    imported now."""
    return importlib.import_module(f"{__package__}.{name.replace('-', '_')}")


def command_named(argv: Sequence[str]) -> str | None:
    """The subcommand ``argv`` runs: its first word that is not an option (the options before
    the subcommand take no value), when it names one."""
    for word in argv:
        if not word.startswith("-"):
            return word if word in COMMANDS else None
    return None


#: The options that name a file a subcommand writes (named when a write fails).
OUTPUT_OPTIONS = ("output", "png", "svg", "pdf", "gif", "trace", "dot", "results")


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status."""
    words = sys.argv[1:] if argv is None else list(argv)
    name = command_named(words)
    parser = build_parser([] if name is None else [name])
    args = parser.parse_args(words)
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

