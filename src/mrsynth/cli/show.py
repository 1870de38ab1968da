"""``mrsynth show``: the workspace of a task, or a controller, as a picture or as DOT."""

from __future__ import annotations

import argparse
import logging
from pathlib import Path

from ..errors import MrsynthError, SpecError
from ..pictures.controller import controller_dot, controller_figure
from ..pictures.files import FORMATS, picture_format, write_figure
from ..pictures.regions_map import map_figure
from ..pictures.workspace import workspace_figure
from ..spec.loading import is_task_file
from ..synthesis.controllers import explicit
from ..task.taskfile import load_task
from ..workspace.ltlmop_regions import read_ltlmop_regions
from .options import add_spec_options, check_outputs, load_options, load_with_strategy

log = logging.getLogger(__name__)

EPILOG = """\
examples:
  mrsynth show examples/example1.yaml --png ex1-workspace.png
  mrsynth show floorplan.regions --png floorplan.png      (an LTLMoP map)
  mrsynth synth examples/example2.yaml -o ex2.json
  mrsynth show examples/example2.yaml ex2.json --png ex2-controller.png --dot ex2.dot"""


def add_parser(sub) -> None:
    """Add the ``show`` subcommand to the subparsers object ``sub``."""
    p = sub.add_parser(
        "show", help="draw a task's workspace or a controller (PNG, SVG, PDF, DOT)",
        description="Without STRATEGY: draw SPEC's workspace (regions with their names, "
                    "adjacency, the robots' starts, the regions the goals name) or the LTLMoP "
                    "map SPEC.regions, to check a task file before synthesis. With STRATEGY: "
                    "draw the controller as a graph (nodes labelled with the robots' regions "
                    "and activations, edges with the sensed inputs, the goal counter as "
                    "colour) or write it as Graphviz DOT. The options a strategy file records "
                    "are used unless given. Exit 0, or 2 on bad input.",
        epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_spec_options(p)
    p.add_argument("strategy", metavar="STRATEGY", nargs="?",
                   help="strategy or counterstrategy JSON (from mrsynth synth -o, or slugs), or a "
                        "symbolic controller file (drawn as its expansion)")
    p.add_argument("--png", "-o", "--output", dest="png", metavar="FILE",
                   help="write the picture; its suffix gives the format: "
                        + ", ".join(FORMATS) + " (matplotlib)")
    p.add_argument("--dot", metavar="FILE.dot", help="write the controller as Graphviz DOT")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Write the requested files; return the exit status (0)."""
    if not args.png and not args.dot:
        raise MrsynthError("show needs a file to write: --png FILE (" + ", ".join(FORMATS)
                           + ") draws SPEC's workspace, or with STRATEGY its controller; --dot "
                           "FILE.dot writes the controller for Graphviz (mrsynth show --help)")
    if args.png:
        picture_format(args.png, "--png")   # refuse the name before any work
    check_outputs(args)
    if args.strategy is None:
        if args.dot:
            raise MrsynthError("--dot writes a controller: give a STRATEGY file")
        if Path(args.spec).suffix.lower() == ".regions":
            load_options(args)
            ltlmop_map = read_ltlmop_regions(args.spec)
            title = f"{Path(args.spec).name}: {len(ltlmop_map.workspace.regions)} regions"
            write_figure(map_figure(ltlmop_map, title=title), args.png, dpi=110, option="--png")
            print(f"map written to {args.png}")
            return 0
        if not is_task_file(args.spec):
            raise SpecError("only a task file or a map has a workspace to draw",
                            file=str(args.spec), expected="a .yaml task file, an LTLMoP "
                            ".regions map, or a STRATEGY to draw")
        load_options(args)  # reject bad option values as the other commands do
        write_figure(workspace_figure(load_task(args.spec)), args.png, dpi=110, option="--png")
        print(f"workspace written to {args.png}")
        return 0
    bitgame, strategy = load_with_strategy(args, args.strategy)
    strategy = explicit(strategy, bitgame)  # a symbolic file: expanded
    title = f"{Path(args.spec).name}: {strategy.kind}, {len(strategy)} nodes"
    if args.png:
        write_figure(controller_figure(strategy, bitgame, title=title), args.png, dpi=100,
                     option="--png")
        print(f"{strategy.kind} picture written to {args.png}")
    if args.dot:
        Path(args.dot).write_text(controller_dot(strategy, bitgame, name=Path(args.spec).stem),
                                  encoding="utf-8")
        print(f"{strategy.kind} DOT written to {args.dot}")
    return 0
