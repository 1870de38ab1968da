"""``mrsynth play``: explore a controller, or lose to the environment, in the browser."""

from __future__ import annotations

import argparse
import logging
import sys
import webbrowser
from functools import partial

from ..synthesis.result import synthesize
from ..errors import MrsynthError
from ..explanation.report import explain
from ..play.server import PlayServer
from ..play.session import Session
from ..solvers import DEFAULT_SOLVER, SOLVER_CHOICES
from .options import add_reply_option, add_spec_options, given_options, load_with_strategy

log = logging.getLogger(__name__)

EPILOG = """\
realizable task:   you play the environment (sensors, and with interleaved motion each robot's
                   completion); the controller answers at once
unrealizable task: you play the robots against the environment's counterstrategy; moves that
                   break a safety line are marked with the line, and the page names the
                   guarantee that cannot be met, beside explain's core
the page talks to the server through a JSON API (GET /api/state, POST /api/step, POST /api/undo)
examples:
  mrsynth play examples/example2.yaml
  mrsynth play examples/example2.yaml --encoding one-at-a-time --port 8765 --no-browser"""


def add_parser(sub) -> None:
    """Add the ``play`` subcommand to the subparsers object ``sub``."""
    p = sub.add_parser(
        "play", help="play a controller step by step, or lose to the counterstrategy, in the "
                     "browser",
        description="Serve a local web page on which SPEC's controller is played step by step: "
                    "the workspace with the robots, the moves at this step, the step list, and "
                    "the controller as a graph around the current node.",
        epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_spec_options(p)
    p.add_argument("strategy", metavar="STRATEGY", nargs="?", default=None,
                   help="strategy or counterstrategy JSON (from mrsynth synth -o, or slugs); "
                        "default: synthesize one")
    p.add_argument("--solver", choices=SOLVER_CHOICES, default=DEFAULT_SOLVER,
                   help="back end used when synthesizing and explaining (default: auto)")
    add_reply_option(p, "when synthesizing")
    p.add_argument("--host", default="127.0.0.1",
                   help="address to listen on (default 127.0.0.1: this machine only)")
    p.add_argument("--port", type=int, default=0, metavar="N",
                   help="port to listen on (default 0: any free port; the URL is printed)")
    p.add_argument("--no-browser", action="store_true",
                   help="do not open the page in a web browser")
    p.add_argument("--no-explain", action="store_true",
                   help="unrealizable task: do not compute explain's core for the page")
    p.add_argument("--seed", type=int, default=0, metavar="K",
                   help="seed of the simulated run that times the saved event file (default 0)")
    p.set_defaults(run=run)


def load_controller(args: argparse.Namespace):
    """The game and the explicit controller to play: from ``args.strategy`` or synthesized."""
    if args.strategy:
        return load_with_strategy(args, args.strategy)
    result = synthesize(args.spec, args.solver, reply=args.reply, goal_order=args.goal_order,
                        controller="explicit",
                        **given_options(args))
    if result.controller is None:
        raise MrsynthError("synthesis gave neither a strategy nor a counterstrategy")
    if result.verified is False:
        raise MrsynthError("the synthesized controller fails the verifier: "
                           + "; ".join(result.report.problems[:3]))
    print(f"{result.answer} ({result.solver}, {result.seconds:.2f} s): "
          f"{result.controller.kind} of {len(result.controller)} nodes")
    return result.game, result.controller


def run(args: argparse.Namespace) -> int:
    """Serve the play until interrupted; return the exit status (0)."""
    if not 0 <= args.port <= 65535:
        raise MrsynthError(f"--port must be 0..65535, not {args.port}")
    bitgame, controller = load_controller(args)
    session = Session(bitgame, controller, spec=str(args.spec))
    explaining = None
    if session.counter and not args.no_explain:
        explaining = partial(explain, bitgame, solver=args.solver, simulate=False)
    try:
        server = PlayServer(session, host=args.host, port=args.port, explain=explaining,
                            seed=args.seed)
    except OSError as err:
        raise MrsynthError(f"cannot listen on {args.host}:{args.port}: "
                           f"{err.strerror or err}") from None
    print(f"mrsynth play: serving {args.spec} on {server.url} (Ctrl-C to stop)", flush=True)
    if not args.no_browser:
        webbrowser.open(server.url)
    try:
        server.serve_forever()
    except KeyboardInterrupt:
        print("stopped", file=sys.stderr)
    finally:
        server.close()
    return 0
