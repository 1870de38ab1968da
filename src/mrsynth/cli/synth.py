"""``mrsynth synth``: decide realizability and build a strategy or counterstrategy.

The first line printed is ``REALIZABLE`` or ``UNREALIZABLE`` and the exit status 10 or 20 (the
SYNTCOMP convention); ``--json`` prints one object instead.  The answer is printed (and flushed)
the moment the fixpoint decides it, before the controller is built; ``--realizability`` stops
there.
"""

from __future__ import annotations

import argparse
import json
import logging
import sys
from pathlib import Path
from typing import Any

from ..synthesis.games import game_summary
from ..synthesis.result import synthesize
from ..controller.strategy_json import write_strategy_json
from ..controller.symbolic_counterstrategy import SYMBOLIC, write_symbolic_any
from ..errors import MrsynthError, SynthesisTimeout
from ..explanation.checks import synth_warnings
from ..solvers import DEFAULT_SOLVER, SOLVER_CHOICES
from ..solvers.symbolic_extract import EXPLICIT_BUILT_BUDGET
from .options import (EXIT_ERROR, EXIT_REALIZABLE, EXIT_TIMEOUT, EXIT_UNREALIZABLE,
                      add_reply_option, add_spec_options, check_outputs, given_options,
                      load_options)
from .statusline import StatusLine

log = logging.getLogger(__name__)


def add_parser(sub) -> None:
    """Add the ``synth`` subcommand to the subparsers object ``sub``."""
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
  solve notices the deadline between two inner iterations, building the game between two
  formulas, the check between nodes (or, for a symbolic controller, between images).
size limit:
  a task's game is estimated (regions x robots x bits) before it is built; over the limit
  (1,000,000, or the environment variable MRSYNTH_MAX_GAME_SIZE, 0 for none) the task is
  refused at once (exit 2).
  On a terminal a status line shows the progress of a solve that takes over a second.""",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    add_spec_options(p)
    p.add_argument("--solver", choices=SOLVER_CHOICES, default=DEFAULT_SOLVER,
                   help="back end: auto (default: mrsynth picks one for the game and says which "
                        "and why in --json and -v), bdd (BDDs on CUDD), explicit (reference, "
                        "enumerates states), pysat (SAT), z3 (SMT); with --bounded: the "
                        "encoding, auto (pysat, or z3 when the game is too large to list), "
                        "pysat, z3, explicit or qbf (fewest controller states)")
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
    add_reply_option(p)
    p.add_argument("--minimize", choices=("keep-progress", "smallest"), default="keep-progress",
                   help="how to minimise the strategy: never less progress toward any goal per "
                        "step than the extracted one (keep-progress, default) or as small as the "
                        "checks allow (smallest; its robots may take longer)")
    p.add_argument("--no-minimize", action="store_true",
                   help="keep the strategy as extracted (default: minimised, see "
                        "mrsynth.controller.minimize)")
    p.add_argument("--realizability", action="store_true",
                   help="decide realizability only, build no controller (slugs' default; "
                        "strategy=False in mrsynth.synthesize); any back end")
    p.add_argument("--controller", choices=("auto", "explicit", "symbolic"), default="auto",
                   help="the form of the strategy or counterstrategy: auto (default: the "
                        "explicit machine while the machine reachable from the initial states "
                        f"has at most {EXPLICIT_BUILT_BUDGET:,} moves, counted as the explicit "
                        "extraction builds it, else symbolic; "
                        "--json and -v say which and why), explicit (a Mealy machine), symbolic "
                        "(BDDs, as slugs' --symbolicStrategy; bdd back end only). -o writes a "
                        "symbolic controller as a JSON header with DDDMP roots, read back by "
                        "verify, simulate and show")
    p.add_argument("--json", action="store_true",
                   help="print exactly one JSON object (realizable, encoding, solver, "
                        "solver_reason, seconds, game, strategy_states, "
                        "strategy_states_unminimized, controller, controller_reason, timings "
                        "(fixpoint, extraction, minimisation, verification), stats, verified)")
    p.add_argument("-o", "--output", metavar="FILE",
                   help="write the strategy or counterstrategy as slugs-style JSON")
    p.add_argument("--no-verify", action="store_true",
                   help="skip the independent check of the strategy or counterstrategy")
    p.set_defaults(run=run)


def synth_options(args: argparse.Namespace) -> dict[str, Any]:
    """Check the option combinations of ``synth``; the back end's keyword options."""
    check_outputs(args)
    if not args.bounded:
        if args.max_states is not None:
            raise MrsynthError("--max-states applies to --bounded only")
    # --max-states is checked by bounded_synthesize; NaN passes a "<= 0" test, hence "not > 0"
    if args.timeout is not None and not args.timeout > 0:
        raise MrsynthError(f"--timeout must be a positive number of seconds, not {args.timeout}")
    if args.realizability and (args.output or args.bounded):
        raise MrsynthError("--realizability builds no controller: not with "
                           + ("-o" if args.output else "--bounded"))
    if args.bounded and args.controller == "symbolic":
        raise MrsynthError("--bounded builds explicit controllers, not --controller symbolic")
    options: dict[str, Any] = {}
    if args.cpre_method:
        if args.bounded:
            raise MrsynthError("--cpre-method does not apply to --bounded")
        if args.solver != "z3":
            raise MrsynthError("--cpre-method applies to --solver z3 only")
        options["cpre_method"] = args.cpre_method
    return options


def timed_out_message(timeout: float, lower_bound: int | None) -> str:
    text = f"bounded synthesis ran out of time (--timeout {timeout:g} s): no controller found"
    if lower_bound is not None and lower_bound > 1:
        text += f"; none has fewer than {lower_bound} memory states"
    return text


def run(args: argparse.Namespace) -> int:
    """Run ``mrsynth synth``: print the answer and a summary (or JSON); return the exit status."""
    options = synth_options(args)
    load = load_options(args)
    with StatusLine(sys.stderr, enabled=not args.json) as status:

        def answer_now(realizable: bool) -> None:
            """The first line, the moment the fixpoint decides."""
            if args.json:
                return
            status.close()
            print("REALIZABLE" if realizable else "UNREALIZABLE", flush=True)

        try:
            result = synthesize(args.spec, args.solver, check=not args.no_verify,
                                bounded=args.bounded, max_states=args.max_states,
                                timeout=args.timeout, on_progress=status, solver_options=options,
                                reply=args.reply, goal_order=args.goal_order,
                                minimize=False if args.no_minimize else args.minimize,
                                strategy=not args.realizability,
                                controller="explicit" if args.bounded else args.controller,
                                on_answer=answer_now, **given_options(args))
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
    symbolic = isinstance(controller, SYMBOLIC)
    if args.output and controller is not None:
        if symbolic:
            write_symbolic_any(controller, args.output)
        else:
            Path(args.output).write_text(write_strategy_json(controller))
    if result.stats.get("controller"):
        log.info("controller: %s (%s)", result.stats["controller"],
                 result.stats.get("controller_reason"))
    answer = "REALIZABLE" if result.realizable else "UNREALIZABLE"
    record = {
        "realizable": result.realizable,
        "answer": answer,
        "spec": str(args.spec),
        "encoding": bitgame.source.meta.get("motion"),   # None for a slugs file
        "region_encoding": load.region_encoding,
        "solver": result.solver,
        "seconds": round(result.seconds, 6),
        "solver_reason": (result.stats.get("auto") or {}).get("reason"),
        "timings": {k: round(v, 6) for k, v in result.timings.items()},
        "game": game_summary(bitgame),
        "stats": result.stats,
        "verified": verified,
    }
    record["controller"] = result.stats.get("controller")
    record["controller_reason"] = result.stats.get("controller_reason")
    if symbolic:
        record["strategy_kind"] = controller.kind
        record["symbolic_bdd_nodes"] = controller.bdd_nodes
        record["reachable_states"] = result.stats.get("reachable_nodes")
    elif controller is not None:
        record["strategy_states"] = len(controller)
        record["strategy_states_unminimized"] = result.stats.get("strategy_states_unminimized",
                                                                 len(controller))
        record["strategy_kind"] = controller.kind
    if args.bounded:
        record["memory_states"] = result.stats.get("memory_states")
    # the warnings ask answers only, of games beside the one solved: auto's answer-only back end
    found, seconds = synth_warnings(bitgame, solver=DEFAULT_SOLVER) if result.realizable \
        else ([], 0.0)
    record["warnings"] = [w.to_json() for w in found]
    record["timings"]["warnings"] = round(seconds, 6)
    for w in found:
        print(f"warning: {w.message}" + "".join(f"\n  {c.label(str(args.spec))}" for c in w.lines),
              file=sys.stderr)
    if args.json:
        print(json.dumps(record, sort_keys=True, default=str))
    else:
        g = record["game"]
        motion = bitgame.source.meta.get("motion")
        if motion is None:   # a slugs file: a game already, of no motion model mrsynth knows
            print(f"spec: {args.spec} (a game: motion -, {load.region_encoding} integers)")
        else:
            print(f"spec: {args.spec} ({motion}, {load.region_encoding} regions)")
        print(f"game: {g['variables']} variables, {g['bits']} state bits "
              f"({g['input_bits']} input, {g['output_bits']} output)")
        chosen = result.stats.get("auto")
        print(f"solver: {result.solver}, {result.seconds:.3f} s"
              + (f" (auto: {chosen['reason']})" if chosen else ""))
        check = {True: "verified", False: "VERIFICATION FAILED", None: "not verified"}[verified]
        if symbolic:
            memory = (f"{controller.n_goals} goals" if controller.kind == "strategy" else
                      f"{controller.n_sys_goals} x {controller.n_env_goals} memories")
            print(f"{controller.kind}: symbolic, {controller.bdd_nodes} BDD nodes, {memory}, "
                  f"{check} ({result.stats.get('controller_reason')})")
        elif controller is not None:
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
                print(timed_out_message(args.timeout, result.stats.get("memory_lower_bound")))
            if args.output:
                print(f"written to {args.output}" if controller is not None
                      else f"no controller: nothing written to {args.output}")
    if verified is False:
        return EXIT_ERROR
    return EXIT_REALIZABLE if result.realizable else EXIT_UNREALIZABLE
