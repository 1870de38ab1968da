"""``mrsynth explain``: why a specification has no controller, or what is wrong with one."""

from __future__ import annotations

import argparse
import json

from ..explanation.report import explain, text_lines
from ..solvers import DEFAULT_SOLVER, SOLVER_CHOICES
from ..spec.loading import load_bitgame
from .options import EXIT_REALIZABLE, EXIT_UNREALIZABLE, add_spec_options, load_options

EPILOG = """\
exit status: 20 unrealizable (with a core), 10 realizable (with or without warnings), 2 bad input
examples:
  mrsynth explain examples/example2.yaml --encoding one-at-a-time
  mrsynth explain examples/example1.yaml --json"""


def add_parser(sub) -> None:
    """Add the ``explain`` subcommand to the subparsers object ``sub``."""
    p = sub.add_parser(
        "explain", help="name the lines that make a specification unrealizable, or warn",
        description="For an unrealizable SPEC: a minimal set of the system's guarantees (lines "
                    "of the file, and the motion model's generated constraints as named groups) "
                    "that the environment still defeats, whether it wins by deadlock or "
                    "livelock, and its winning play in words. For a realizable SPEC: warnings "
                    "about unsatisfiable assumptions, assumptions the system can force the "
                    "environment to break, and vacuous goals.",
        epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_spec_options(p)
    p.add_argument("--solver", choices=SOLVER_CHOICES, default=DEFAULT_SOLVER,
                   help=f"back end of every realizability check (default {DEFAULT_SOLVER})")
    p.add_argument("--json", action="store_true",
                   help="print one JSON object (realizable, kind, core, story, warnings, ...)")
    p.add_argument("--no-simulate", action="store_true",
                   help="do not act the counterstrategy out in the simulator for the story")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Explain ``args.spec``; print text or JSON; return 20 or 10."""
    bitgame = load_bitgame(args.spec, load_options(args))
    result = explain(bitgame, solver=args.solver, simulate=not args.no_simulate)
    if args.json:
        record = result.to_json()
        record.update({"spec": str(args.spec), "encoding": args.encoding})
        print(json.dumps(record, sort_keys=True, default=str))
    else:
        print("\n".join(text_lines(result, str(args.spec))))
    return EXIT_REALIZABLE if result.realizable else EXIT_UNREALIZABLE
