"""``mrsynth export-controller``: a strategy as a controller to deploy (Python or JSON)."""

from __future__ import annotations

import argparse
import json
import logging
import re
import sys
from pathlib import Path

from ..synthesis.controllers import load_with_strategy
from ..controller.named_json import controller_json
from ..controller.python_code import python_module
from ..errors import StrategyError

log = logging.getLogger(__name__)

FORMATS = ("python", "json")

EPILOG = """\
examples:
  mrsynth synth examples/example2.yaml -o ex2.json
  mrsynth export-controller ex2.json -o ex2_controller.py
  mrsynth export-controller ex2.json --format json -o ex2_controller.json"""


def add_parser(sub) -> None:
    """Add the ``export-controller`` subcommand to the subparsers object ``sub``."""
    p = sub.add_parser(
        "export-controller", help="write a strategy as a controller to run without mrsynth",
        description="Write STRATEGY (a strategy file from mrsynth synth -o, or slugs' JSON "
                    "with --spec) as a controller over the task's names: a self-contained "
                    "Python module with a class Controller (reset(), step(inputs) -> outputs; "
                    "it imports nothing), or slugs' JSON form with each node's inputs and "
                    "outputs by name. Exit 0, or 2 on bad input.",
        epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("strategy", metavar="STRATEGY", help="strategy JSON (from mrsynth synth -o)")
    p.add_argument("--spec", metavar="SPEC",
                   help="the specification the strategy is for (default: the one the strategy "
                        "file names)")
    p.add_argument("--format", choices=FORMATS, default="python",
                   help="python (default): a module with class Controller; json: slugs' "
                        "explicit JSON with names")
    p.add_argument("-o", "--output", metavar="FILE", help="write to FILE instead of stdout")
    p.set_defaults(run=run)


def recorded_spec(strategy_file: str) -> str | None:
    """The specification a strategy file names (``"mrsynth"``/``"meta"``/``"spec"``), if any."""
    try:
        data = json.loads(Path(strategy_file).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError):
        return None  # read_strategy_json says what is wrong with it
    spec = data.get("mrsynth", {}).get("meta", {}).get("spec") if isinstance(data, dict) else None
    return spec if isinstance(spec, str) else None


def run(args: argparse.Namespace) -> int:
    """Run ``mrsynth export-controller``."""
    spec = args.spec or recorded_spec(args.strategy)
    if spec is None:
        raise StrategyError(f"{args.strategy} does not name its specification: give --spec SPEC")
    bitgame, strategy = load_with_strategy(spec, args.strategy)
    if args.format == "python":
        stem = Path(args.output).stem if args.output else "controller"
        module = stem if re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", stem) else "controller"
        text = python_module(strategy, bitgame, module=module, source=Path(args.strategy).name)
    else:
        text = controller_json(strategy, bitgame)
    if args.output:
        Path(args.output).write_text(text, encoding="utf-8")
        log.info("wrote %s", args.output)
    else:
        sys.stdout.write(text)
    return 0
