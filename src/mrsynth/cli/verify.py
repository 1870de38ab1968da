"""``mrsynth verify``: check a strategy or counterstrategy file against a specification."""

from __future__ import annotations

import argparse
import json
import sys

from ..controller.symbolic_counterstrategy import SYMBOLIC
from ..errors import SynthesisTimeout
from ..synthesis.controllers import verify
from ..verifier import format_report
from .options import EXIT_TIMEOUT, add_spec_options, load_with_strategy


def add_parser(sub) -> None:
    """Add the ``verify`` subcommand to the subparsers object ``sub``."""
    p = sub.add_parser(
        "verify", help="check a strategy or counterstrategy against a specification",
        description="Check STRATEGY (slugs-style JSON, from mrsynth or slugs) against SPEC with "
                    "the independent verifier. Exit 0 when it holds, 1 when it does not, "
                    "124 out of time (--timeout).")
    add_spec_options(p)
    p.add_argument("strategy", metavar="STRATEGY",
                   help="strategy JSON file, or a symbolic controller file (strategy or "
                        "counterstrategy)")
    p.add_argument("--json", action="store_true", help="print the report as one JSON object")
    p.add_argument("--timeout", type=float, default=None, metavar="S",
                   help="stop the check after this many seconds (exit 124), counted once the "
                        "files are read")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Run ``mrsynth verify``: 0 when the strategy holds, 1 when it does not."""
    bitgame, strategy = load_with_strategy(args, args.strategy)
    try:
        report = verify(bitgame, strategy, timeout=args.timeout)
    except SynthesisTimeout as err:
        print(f"mrsynth: timeout: {err}", file=sys.stderr)
        return EXIT_TIMEOUT
    if args.json:
        states = report.checked.get("reachable_nodes") if isinstance(strategy, SYMBOLIC) \
            else len(strategy)
        print(json.dumps({"ok": report.ok, "kind": strategy.kind, "states": states,
                          "problems": list(report.problems), "checked": report.checked},
                         sort_keys=True, default=str))
    else:
        print("VERIFIED" if report.ok else "NOT VERIFIED")
        print(format_report(report))
    return 0 if report.ok else 1
