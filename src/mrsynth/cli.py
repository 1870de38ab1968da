"""The ``mrsynth`` command line.

``mrsynth synth SPEC`` prints ``REALIZABLE`` or ``UNREALIZABLE`` as its first line and exits 10 or
20 (the SYNTCOMP convention); bad input prints one message ``file:line:column: ...`` on stderr and
exits 2.  Every subcommand explains itself with ``--help``.
"""

from __future__ import annotations

import argparse
import json
import logging
import sys
from pathlib import Path
from typing import Any, Callable, Sequence

from . import __version__
from .errors import MrsynthError, SpecError

log = logging.getLogger(__name__)

EXIT_REALIZABLE, EXIT_UNREALIZABLE, EXIT_ERROR = 10, 20, 2
EXIT_TIMEOUT = 124  # as timeout(1)

DESCRIPTION = """\
Synthesize correct-by-construction controllers for robot teams from GR(1) tasks
(Raman & Kress-Gazit, ICRA 2014), or prove that none exists.

SPEC is a task file (.yaml: workspace, robots, GR(1) formulas over robot propositions)
or a slugs file (.structuredslugs, .slugsin)."""

EPILOG = """\
exit status: 10 realizable, 20 unrealizable (SYNTCOMP), 2 bad input, 0/1 for verify,
  124 out of time (synth --timeout)
examples:
  mrsynth synth examples/example2.yaml --encoding one-at-a-time
  mrsynth synth examples/example1.yaml --solver z3 -o ex1.json
  mrsynth verify examples/example1.yaml ex1.json
  mrsynth show examples/example2.yaml ex2.json --png ex2-controller.png"""


def _add_reply_option(p: argparse.ArgumentParser, what: str = "of the strategy") -> None:
    """``--reply``, the reply rule of :func:`mrsynth.solvers.extract.extract_strategy`."""
    from .solvers.extract import REPLY_RULES

    p.add_argument("--reply", choices=REPLY_RULES, default=None,
                   help=f"reply rule {what}: the first reply of the preferred class (canonical: "
                        "robots not needed for the goal pursued keep still) or one that also "
                        "advances the other goals (progress: robots move together and rest once "
                        "their goal holds). Default: progress for interleaved motion on the "
                        "explicit, bdd and auto back ends, canonical otherwise (pysat/z3 extract "
                        "progress several times slower)")


def _add_spec_options(p: argparse.ArgumentParser) -> None:
    from .encodings import FAIRNESS, MOTIONS
    from .game.bits import ENCODINGS

    p.add_argument("spec", metavar="SPEC", help="task file (.yaml) or slugs file")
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
    """The load options given on the command line, by :class:`~mrsynth.loading.LoadOptions`
    field; ``None`` for each not given."""
    return {"motion": args.encoding, "region_encoding": args.region_encoding,
            "at_most_one_completion": False if args.allow_simultaneous_completion else None,
            "fairness": args.fairness, "robotics_semantics": args.robotics_semantics}


def load_options(args: argparse.Namespace):
    """The :class:`~mrsynth.loading.LoadOptions` of parsed spec options (defaults where none)."""
    from .provenance import merge

    return merge(given_options(args), None)


def load_with_strategy(args: argparse.Namespace, strategy_file: str):
    """The game of ``args.spec`` with the options ``strategy_file`` records, and its strategy."""
    from .api import load_with_strategy as load

    return load(args.spec, strategy_file, **given_options(args))


def game_summary(bitgame) -> dict[str, Any]:
    """Variable and bit counts of a game, for reports."""
    from .api import game_summary as summary

    return summary(bitgame)


# ---------------------------------------------------------------------------- synth


def _add_synth(sub) -> None:
    from .solvers import DEFAULT_SOLVER, SOLVER_CHOICES

    p = sub.add_parser(
        "synth", help="decide realizability; build a strategy or counterstrategy",
        description="Decide whether SPEC is realizable and build a controller (a strategy) or, "
                    "when it is not, the environment's counterstrategy. The first line of output "
                    "is REALIZABLE or UNREALIZABLE; exit status 10 or 20.",
        epilog="""\
bounded synthesis (--bounded):
  The answer comes from the GR(1) fixpoint, which is always computed in full. --max-states
  bounds the search for the smallest controller that follows it; --timeout (counted from the
  start, the fixpoint included) interrupts that search. When the search ends without a
  controller (none has at most K memory states, or the time ran out), mrsynth says so, prints
  REALIZABLE with no controller, writes nothing to -o, and exits 10 all the same.
--timeout without --bounded:
  bounds the whole run (building the game, solving, checking). When it expires, one line on
  stderr says how far the solve got, nothing is written, and the exit status is 124. The
  solve notices the deadline between two inner iterations; building the game and the check
  are not interrupted, the deadline is noticed when they end.
  On a terminal a status line shows the progress of a solve that takes over a second.""",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    _add_spec_options(p)
    p.add_argument("--solver", choices=SOLVER_CHOICES, default=DEFAULT_SOLVER,
                   help="back end: auto (default: mrsynth picks one for the game and says which "
                        "and why in --json and -v), bdd (BDDs on CUDD), explicit (reference, "
                        "enumerates states), pysat (SAT), z3 (SMT); with --bounded: the "
                        "encoding, auto (pysat, or z3 when the game is too large to list), "
                        "pysat, z3 or explicit")
    p.add_argument("--cpre-method", choices=("cegar", "qe"), default=None,
                   help="z3 only, not with --bounded: cube learning on z3 solvers (cegar, "
                        "default) or z3's quantifier elimination (qe)")
    p.add_argument("--bounded", action="store_true",
                   help="find the smallest controller by bounded synthesis")
    p.add_argument("--max-states", type=int, default=None, metavar="K",
                   help="with --bounded: largest controller size to try")
    p.add_argument("--timeout", type=float, default=None, metavar="SECONDS",
                   help="stop after this many seconds (exit 124); with --bounded: stop only the "
                        "search for the smallest controller (the answer is computed regardless; "
                        "see below)")
    _add_reply_option(p)
    p.add_argument("--minimize", choices=("keep-progress", "smallest"), default="keep-progress",
                   help="how to minimise the strategy: never less progress toward any goal per "
                        "step than the extracted one (keep-progress, default) or as small as the "
                        "checks allow (smallest; its robots may take longer)")
    p.add_argument("--no-minimize", action="store_true",
                   help="keep the strategy as extracted (default: minimised, see "
                        "mrsynth.minimize)")
    p.add_argument("--json", action="store_true",
                   help="print exactly one JSON object (realizable, encoding, solver, "
                        "solver_reason, seconds, game, strategy_states, "
                        "strategy_states_unminimized, stats, verified)")
    p.add_argument("-o", "--output", metavar="FILE",
                   help="write the strategy or counterstrategy as slugs-style JSON")
    p.add_argument("--no-verify", action="store_true",
                   help="skip the independent check of the strategy or counterstrategy")
    p.set_defaults(run=_run_synth)


def _synth_options(args: argparse.Namespace) -> dict[str, Any]:
    """Check the option combinations of ``synth``; the back end's keyword options."""
    if not args.bounded:
        if args.max_states is not None:
            raise MrsynthError("--max-states applies to --bounded only")
    # --max-states is checked by bounded_synthesize; NaN passes a "<= 0" test, hence "not > 0"
    if args.timeout is not None and not args.timeout > 0:
        raise MrsynthError(f"--timeout must be a positive number of seconds, not {args.timeout}")
    options: dict[str, Any] = {}
    if args.cpre_method:
        if args.bounded:
            raise MrsynthError("--cpre-method does not apply to --bounded")
        if args.solver != "z3":
            raise MrsynthError("--cpre-method applies to --solver z3 only")
        options["cpre_method"] = args.cpre_method
    return options


def _timed_out_message(timeout: float, lower_bound: int | None) -> str:
    text = f"bounded synthesis ran out of time (--timeout {timeout:g} s): no controller found"
    if lower_bound is not None and lower_bound > 1:
        text += f"; none has fewer than {lower_bound} memory states"
    return text


def _run_synth(args: argparse.Namespace) -> int:
    from .api import synthesize
    from .errors import SynthesisTimeout
    from .statusline import StatusLine

    options = _synth_options(args)
    load = load_options(args)
    with StatusLine(sys.stderr, enabled=not args.json) as status:
        try:
            result = synthesize(args.spec, args.solver, check=not args.no_verify,
                                bounded=args.bounded, max_states=args.max_states,
                                timeout=args.timeout, on_progress=status, solver_options=options,
                                reply=args.reply,
                                minimize=False if args.no_minimize else args.minimize,
                                **given_options(args))
        except SynthesisTimeout as err:
            status.close()
            print(f"mrsynth: timeout: {err}", file=sys.stderr)
            return EXIT_TIMEOUT
    bitgame, controller, verified = result.game, result.controller, result.verified
    if controller is not None:
        controller.meta.update({"spec": str(args.spec), "encoding": load.motion,
                                "region_encoding": load.region_encoding})
        if verified is False:
            log.error("verification failed: %s", "; ".join(result.report.problems[:5]))
    if args.output and controller is not None:
        from .interop.strategy_json import write_strategy_json

        Path(args.output).write_text(write_strategy_json(controller))
    answer = "REALIZABLE" if result.realizable else "UNREALIZABLE"
    record = {
        "realizable": result.realizable,
        "answer": answer,
        "spec": str(args.spec),
        "encoding": load.motion,
        "region_encoding": load.region_encoding,
        "solver": result.solver,
        "seconds": round(result.seconds, 6),
        "solver_reason": (result.stats.get("auto") or {}).get("reason"),
        "timings": {k: round(v, 6) for k, v in result.timings.items()},
        "game": game_summary(bitgame),
        "stats": result.stats,
        "verified": verified,
    }
    if controller is not None:
        record["strategy_states"] = len(controller)
        record["strategy_states_unminimized"] = result.stats.get("strategy_states_unminimized",
                                                                 len(controller))
        record["strategy_kind"] = controller.kind
    if args.bounded:
        record["memory_states"] = result.stats.get("memory_states")
    if args.json:
        print(json.dumps(record, sort_keys=True, default=str))
    else:
        print(answer)
        g = record["game"]
        print(f"spec: {args.spec} ({load.motion}, {load.region_encoding} regions)")
        print(f"game: {g['variables']} variables, {g['bits']} state bits "
              f"({g['input_bits']} input, {g['output_bits']} output)")
        chosen = result.stats.get("auto")
        print(f"solver: {result.solver}, {result.seconds:.3f} s"
              + (f" (auto: {chosen['reason']})" if chosen else ""))
        if controller is not None:
            check = {True: "verified", False: "VERIFICATION FAILED", None: "not verified"}[verified]
            before = record["strategy_states_unminimized"]
            size = f"{len(controller)} states" + (f" ({before} before minimisation)"
                                                  if before != len(controller) else "")
            print(f"{controller.kind}: {size}, {check}")
        if args.bounded and result.realizable:
            if result.stats.get("memory_states") is not None and controller is not None:
                print(f"smallest controller: {result.stats['memory_states']} memory states "
                      f"(bounded synthesis)")
            elif result.stats.get("bounded_exhausted"):
                print(f"no controller with at most {args.max_states} memory states")
            elif result.stats.get("timed_out"):
                print(_timed_out_message(args.timeout, result.stats.get("memory_lower_bound")))
            if args.output:
                print(f"written to {args.output}" if controller is not None
                      else f"no controller: nothing written to {args.output}")
    if verified is False:
        return EXIT_ERROR
    return EXIT_REALIZABLE if result.realizable else EXIT_UNREALIZABLE


# ---------------------------------------------------------------------------- verify


def _add_verify(sub) -> None:
    p = sub.add_parser(
        "verify", help="check a strategy or counterstrategy against a specification",
        description="Check STRATEGY (slugs-style JSON, from mrsynth or slugs) against SPEC with "
                    "the independent verifier. Exit 0 when it holds, 1 when it does not.")
    _add_spec_options(p)
    p.add_argument("strategy", metavar="STRATEGY", help="strategy JSON file")
    p.add_argument("--json", action="store_true", help="print the report as one JSON object")
    p.set_defaults(run=_run_verify)


def _run_verify(args: argparse.Namespace) -> int:
    from .api import verify
    from .verify import format_report

    bitgame, strategy = load_with_strategy(args, args.strategy)
    report = verify(bitgame, strategy)
    if args.json:
        print(json.dumps({"ok": report.ok, "kind": strategy.kind, "states": len(strategy),
                          "problems": list(report.problems), "checked": report.checked},
                         sort_keys=True, default=str))
    else:
        print("VERIFIED" if report.ok else "NOT VERIFIED")
        print(format_report(report))
    return 0 if report.ok else 1


# ---------------------------------------------------------------------------- main

#: subcommands: each adds its parser (and sets ``run``) on the subparsers object
COMMANDS: list[str] = [
    "mrsynth.cli:_add_synth",
    "mrsynth.cli:_add_verify",
    "mrsynth.interop.cli:add_parser",
    "mrsynth.compare.cli:add_parser",
    "mrsynth.sim.cli:add_parser",
    "mrsynth.pictures.cli:add_parser",
    "mrsynth.explain.cli:add_parser",
    "mrsynth.play.cli:add_parser",
]


def _load(ref: str) -> Callable | None:
    import importlib

    module, name = ref.split(":")
    try:
        return getattr(importlib.import_module(module), name)
    except (ImportError, AttributeError) as exc:
        log.debug("subcommand %s unavailable: %s", ref, exc)
        return None


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="mrsynth", description=DESCRIPTION, epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--version", action="version", version=f"mrsynth {__version__}")
    parser.add_argument("-v", "--verbose", action="count", default=0,
                        help="log progress (-v) or details (-vv) on stderr")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for ref in COMMANDS:
        add = _load(ref)
        if add is not None:
            add(sub)
    return parser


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
        name = getattr(err, "filename", None) or ""
        print(f"mrsynth: {name}: {err.strerror or err}", file=sys.stderr)
        return EXIT_ERROR


if __name__ == "__main__":
    sys.exit(main())
