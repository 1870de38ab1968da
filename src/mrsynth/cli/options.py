"""What the subcommands share: exit statuses, the spec options and how they become load options.

Every subcommand that reads a specification takes :func:`add_spec_options`; ``None`` defaults
mean "not given", so that a strategy file's recorded options can fill them in
(:mod:`mrsynth.spec.provenance`).
"""

from __future__ import annotations

import argparse
import os
from typing import Any

from ..synthesis import controllers
from ..encodings import FAIRNESS, MOTIONS
from ..errors import MrsynthError
from ..game.bits import ENCODINGS
from ..solvers.extract import GOAL_ORDERS, REPLY_RULES
from ..spec.provenance import merge

EXIT_REALIZABLE, EXIT_UNREALIZABLE, EXIT_ERROR = 10, 20, 2
EXIT_TIMEOUT = 124  # as timeout(1)


def add_reply_option(p: argparse.ArgumentParser, what: str = "of the strategy") -> None:
    """``--reply``, the reply rule of :func:`mrsynth.solvers.extract.extract_strategy`."""
    p.add_argument("--reply", choices=REPLY_RULES, default=None,
                   help=f"reply rule {what}: the first reply of the preferred class (canonical: "
                        "robots not needed for the goal pursued keep still) or one that also "
                        "advances the other goals (progress: robots move together and rest once "
                        "their goal holds), or the one that meets the pursued goal soonest by "
                        "the time model, the other robots heading for their next goals (time). "
                        "Default: time for task files on the explicit, bdd and auto back ends, "
                        "canonical otherwise (pysat/z3 score replies several times slower)")
    p.add_argument("--goal-order", choices=GOAL_ORDERS, default=None,
                   help=f"order the goals are pursued in {what}: round-robin or any (the "
                        "nearest goal not yet met in the current round; a round ends when every "
                        "goal has held). Default: any with time replies, else round-robin")


def add_spec_options(p: argparse.ArgumentParser) -> None:
    """SPEC and the options that turn it into a game (:class:`~mrsynth.spec.loading.LoadOptions`)."""
    p.add_argument("spec", metavar="SPEC",
                   help="task file (.yaml), slugs file (.structuredslugs, .slugsin) or gr1c "
                        "file (.spc)")
    # defaults None: "not given", so that a strategy file's recorded options can fill them in
    p.add_argument("--encoding", choices=MOTIONS, default=None,
                   help="motion model of a task file: activation and completion as separate "
                        "events (interleaved, default) or instantaneous motion of one robot per "
                        "step (one-at-a-time)")
    p.add_argument("--region-encoding", choices=ENCODINGS, default=None,
                   help="region (and integer) variables as ceil(log2 n) bits with a range "
                        "constraint (binary, default) or one bit per value (onehot)")
    p.add_argument("--allow-simultaneous-completion", action="store_true", default=None,
                   help="interleaved: drop the assumption that at most one robot completes a "
                        "motion per step")
    p.add_argument("--fairness", choices=FAIRNESS, default=None,
                   help="interleaved: one completion-fairness goal per robot (default) or the "
                        "paper's one per robot and region")
    p.add_argument("--robotics-semantics", action="store_true", default=None,
                   help="every state satisfying both initial conditions must be winning "
                        "(slugs' --sysInitRoboticsSemantics); default: for every initial input "
                        "some initial output wins")


def given_options(args: argparse.Namespace) -> dict[str, Any]:
    """The load options given on the command line, by :class:`~mrsynth.spec.loading.LoadOptions`
    field; ``None`` for each not given."""
    return {"motion": args.encoding, "region_encoding": args.region_encoding,
            "at_most_one_completion": False if args.allow_simultaneous_completion else None,
            "fairness": args.fairness, "robotics_semantics": args.robotics_semantics}


def load_options(args: argparse.Namespace):
    """The :class:`~mrsynth.spec.loading.LoadOptions` of parsed spec options (defaults where none)."""
    return merge(given_options(args), None)


def load_with_strategy(args: argparse.Namespace, strategy_file: str):
    """The game of ``args.spec`` with the options ``strategy_file`` records, and its strategy."""
    return controllers.load_with_strategy(args.spec, strategy_file, **given_options(args))


#: option -> the attribute of the parsed arguments that names a file it writes
OUTPUT_FILES = {"-o": "output", "--png": "png", "--gif": "gif", "--trace": "trace",
                "--dot": "dot"}


def check_outputs(args: argparse.Namespace) -> None:
    """Refuse, before any work, an output file whose folder does not exist (by the option).

    Raises
    ------
    MrsynthError
        ``-o out/s.json: no folder out`` and the like.
    """
    for option, attr in OUTPUT_FILES.items():
        path = getattr(args, attr, None)
        if not path:
            continue
        folder = os.path.dirname(os.path.abspath(path))
        if not os.path.isdir(folder):
            raise MrsynthError(f"{option} {path}: there is no folder {os.path.dirname(path)}")
        if os.path.isdir(path):
            raise MrsynthError(f"{option} {path}: is a folder, not a file")


