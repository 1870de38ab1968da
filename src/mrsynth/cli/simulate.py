"""``mrsynth simulate``: replay a strategy (or the environment's counterstrategy) in physics."""

from __future__ import annotations

import argparse
import logging
import os

from ..errors import MrsynthError, SimulationError
from ..game.words import Words
from ..pictures.files import picture_format
from ..sim.abstraction import DiscreteModel
from ..sim.environment import RandomEnvironment, load_events
from ..sim.executor import ExecutorOptions, generators, simulate
from ..sim.render import render_gif, render_png
from ..sim.report import summary_lines, unmeetable_goals
from ..solvers import DEFAULT_SOLVER, SOLVER_CHOICES, synthesize
from ..spec.loading import load_bitgame
from ..synthesis.controllers import explicit
from .options import (add_reply_option, add_spec_options, check_outputs,
                      load_options, load_with_strategy)

log = logging.getLogger(__name__)

EPILOG = """\
environments:
  random            each sensor toggles with probability --toggle-probability every --period s
  counterstrategy   the environment's winning play of an unrealizable specification
  EVENTS.yaml       timed sensor events, e.g.  - {time: 2.0, robot1.glass: true}
examples:
  mrsynth simulate examples/example2.yaml --environment random --seed 1 --steps 300 \\
      --png ex2.png --gif ex2.gif --trace ex2.json
  mrsynth simulate examples/example2.yaml --encoding one-at-a-time --environment counterstrategy"""


def add_parser(sub) -> None:
    """Add the ``simulate`` subcommand to the subparsers object ``sub``."""
    p = sub.add_parser(
        "simulate", help="replay a strategy or counterstrategy in a pymunk physics world",
        description="Run SPEC's strategy as a hybrid controller (Raman & Kress-Gazit, "
                    "Sec. III-E) in a headless physics world of its regions, checking that no "
                    "two robots share a region or touch and that no robot leaves the "
                    "workspace; synthesize first when no --strategy is given. With an "
                    "unrealizable SPEC the environment's counterstrategy is acted out.",
        epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_spec_options(p)
    p.add_argument("--strategy", metavar="FILE",
                   help="strategy or counterstrategy JSON (from mrsynth synth -o, or slugs), or a "
                        "symbolic controller file (expanded)")
    p.add_argument("--solver", choices=SOLVER_CHOICES, default=DEFAULT_SOLVER,
                   help="back end used when synthesizing (default: auto, the one mrsynth picks for the "
                        "game)")
    add_reply_option(p, "when synthesizing")
    p.add_argument("--environment", metavar="ENV", default=None,
                   help="random (default for a strategy), counterstrategy (default for an "
                        "unrealizable spec) or a YAML file of timed sensor events")
    p.add_argument("--steps", type=int, default=200, metavar="N",
                   help="discrete steps to simulate (default 200)")
    p.add_argument("--seed", type=int, default=0, metavar="K",
                   help="seed of the start positions, the random environment and the system's "
                        "replies to a counterstrategy (default 0)")
    p.add_argument("--period", type=float, default=0.5, metavar="S",
                   help="decision period: seconds after which a step happens although no input "
                        "changed; also the random environment's slot (default 0.5)")
    p.add_argument("--toggle-probability", type=float, default=0.2, metavar="P",
                   help="random environment: chance that a sensor toggles per slot (default 0.2)")
    p.add_argument("--max-time", type=float, default=None, metavar="S",
                   help="stop at this simulated time")
    p.add_argument("--trace", metavar="FILE.json", help="write the run as JSON")
    p.add_argument("--png", metavar="FILE.png", help="draw the run (Fig. 3 style)")
    p.add_argument("--panels", type=int, default=None, metavar="K",
                   help="map panels of the PNG (default: 6 for long runs, else 1)")
    p.add_argument("--gif", metavar="FILE.gif", help="animate the run")
    p.add_argument("--frames", type=int, default=60, metavar="N",
                   help="frames of the GIF (default 60)")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Simulate, write the requested files, print a summary; return the exit status (0)."""
    check_options(args)
    check_outputs(args)
    if args.strategy:  # the game as the strategy file records it was made
        bitgame, strategy = load_with_strategy(args, args.strategy)
        strategy = explicit(strategy, bitgame)  # a symbolic file: expanded
    else:
        bitgame, strategy = load_bitgame(args.spec, load_options(args)), None
    model = DiscreteModel(bitgame)
    env_arg = args.environment
    events = None   # an event file is read (and its errors told) before synthesis
    if env_arg not in (None, "random", "counterstrategy"):
        events = load_events(env_arg, model.sensors, Words(bitgame).names)
    if strategy is None:
        strategy = _strategy(args, bitgame)
    run_rng, env_rng = generators(args.seed)
    environment = None
    if strategy.kind == "counterstrategy":
        if env_arg is None:
            print("the specification is unrealizable: acting out the environment's "
                  "counterstrategy (its winning play)")
        elif env_arg != "counterstrategy":
            raise SimulationError("the specification is unrealizable: there is no strategy to "
                                  "run against another environment; use --environment "
                                  "counterstrategy")
    elif env_arg == "counterstrategy":
        raise SimulationError("the specification is realizable: there is no counterstrategy; "
                              "use --environment random or an event file")
    elif env_arg in (None, "random"):
        environment = RandomEnvironment(model.sensors, env_rng,
                                        toggle_probability=args.toggle_probability,
                                        period=args.period)
    else:
        environment = events
    options = ExecutorOptions(decision_period=args.period, max_steps=args.steps,
                              max_time=args.max_time)
    try:
        trace = simulate(bitgame, strategy, environment=environment, rng=run_rng,
                         options=options)
    except SimulationError as err:
        partial = getattr(err, "trace", None)
        if args.trace and partial is not None:
            partial.write(args.trace)
            log.warning("partial trace written to %s", args.trace)
        raise
    trace.meta.update({"seed": args.seed, "spec_file": str(args.spec),
                       "region_encoding": bitgame.encoding})
    if args.trace:
        trace.write(args.trace)
    if args.png or args.gif:
        if args.png:
            render_png(trace, args.png, panels=args.panels)
        if args.gif:
            render_gif(trace, args.gif, frames=args.frames)
    unmeetable = unmeetable_goals(model, strategy) if strategy.kind == "counterstrategy" else ()
    env_text = "counterstrategy" if strategy.kind == "counterstrategy" else trace.environment
    print(f"{trace.spec}: {model.motion} motion, {strategy.kind} of {len(strategy)} nodes, "
          f"environment {env_text}, seed {args.seed}")
    for line in summary_lines(trace, model, unmeetable=unmeetable):
        print(line)
    for what, path in (("trace", args.trace), ("picture", args.png), ("animation", args.gif)):
        if path:
            print(f"{what} written to {path}")
    return 0


def check_options(args: argparse.Namespace) -> None:
    """Refuse option values the run cannot use, by the option's name, before any work.

    Raises
    ------
    MrsynthError
        A negative ``--steps``, ``--frames`` or ``--panels`` below 1, a ``--period`` or
        ``--max-time`` that is not a positive number, a ``--toggle-probability`` outside [0, 1].
    """
    def finite(x: float) -> bool:
        return x == x and x not in (float("inf"), float("-inf"))

    if args.steps < 0:
        raise MrsynthError(f"--steps must be >= 0, not {args.steps}")
    if not (finite(args.period) and args.period > 0):
        raise MrsynthError(f"--period must be a positive number of seconds, not {args.period:g}")
    if not (finite(args.toggle_probability) and 0 <= args.toggle_probability <= 1):
        raise MrsynthError("--toggle-probability must be a number in [0, 1], not "
                           f"{args.toggle_probability:g}")
    if args.max_time is not None and not (finite(args.max_time) and args.max_time > 0):
        raise MrsynthError(f"--max-time must be a positive number of seconds, not "
                           f"{args.max_time:g}")
    if args.frames < 1:
        raise MrsynthError(f"--frames must be at least 1, not {args.frames}")
    if args.panels is not None and args.panels < 1:
        raise MrsynthError(f"--panels must be at least 1, not {args.panels}")
    if args.png:
        picture_format(args.png, "--png")   # matplotlib writes what the suffix names
    if args.gif and not args.gif.lower().endswith(".gif"):
        raise MrsynthError(f"--gif {args.gif}: an animation is written as GIF; name it .gif")
    env = args.environment
    if env not in (None, "random", "counterstrategy") and not os.path.isfile(env):
        raise MrsynthError(f"--environment {env}: no such file (expected random, "
                           "counterstrategy or a YAML file of sensor events)")


def _strategy(args: argparse.Namespace, bitgame):
    """The strategy from synthesis (a counterstrategy if unrealizable)."""
    result = synthesize(bitgame, args.solver, reply=args.reply,
                        goal_order=args.goal_order)
    controller = result.strategy if result.realizable else result.counterstrategy
    if controller is None:
        raise SimulationError("synthesis gave neither a strategy nor a counterstrategy")
    print(f"{'REALIZABLE' if result.realizable else 'UNREALIZABLE'} "
          f"({result.solver}, {result.seconds:.2f} s)")
    return controller
