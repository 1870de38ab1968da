"""``mrsynth compare``: every spec x motion encoding x region encoding x solver, one table.

Exit status: 0 when every answer agrees and every controller checks out, 3 when solvers (or
region encodings) disagree on a game, 4 when the verifier rejects a controller, 2 on bad input,
130 when interrupted (the rows finished so far stay in the ``--results`` file).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..comparison import backends
from ..comparison.backends import BACKENDS, DEFAULT_BACKENDS
from ..comparison.cluster import connect, default_workers, describe, quiet_dask
from ..comparison.rows import FORMATS, disagreements, render, verification_failures
from ..comparison.runner import Limits
from ..comparison.specs import Spec, plan
from ..comparison.sweep import Job, run_sweep
from ..encodings import FAIRNESS, MOTIONS
from ..errors import MrsynthError
from ..game.bits import ENCODINGS
from ..spec.loading import LoadOptions

EXIT_OK, EXIT_DISAGREEMENT, EXIT_UNVERIFIED, EXIT_INTERRUPTED = 0, 3, 4, 130

DESCRIPTION = """\
Solve every SPEC under every motion encoding, region encoding and solver, each run in a
process of its own under a time and memory limit, verify every strategy and counterstrategy,
and print one table. A disagreement between solvers on the same game is printed on stderr and
makes the exit status 3; a controller that fails verification makes it 4. The runs are Dask
tasks on an embedded cluster of --workers processes (default: the cores; 0 runs them one at a
time here, no cluster) or on a running cluster (--scheduler); with --results every row is
appended to a CSV file as it arrives, and --resume skips the rows already there.

SPEC is a task file (.yaml), a slugs file (.structuredslugs, .slugsin; the motion encoding does
not apply: its encoding column says -) or a task family, patrol:K:RxC[:sensors]."""

EPILOG = """\
examples:
  mrsynth compare examples/example2.yaml
  mrsynth compare examples/example1.yaml --solvers pysat z3 --timeout 120 --format csv -o ex1.csv
  mrsynth compare patrol:2:3x3 --encodings interleaved --region-encodings binary
  mrsynth compare examples/*.yaml --workers 2 --results runs.csv   (then --resume after a stop)
  mrsynth compare examples/*.yaml --scheduler tcp://127.0.0.1:8786"""


def add_parser(sub) -> None:
    """Add the ``compare`` subcommand to the subparsers object ``sub``."""
    p = sub.add_parser("compare", help="compare encodings and back ends on the same specs",
                       description=DESCRIPTION, epilog=EPILOG,
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("specs", nargs="+", metavar="SPEC", help="task file, slugs file or family")
    p.add_argument("--encodings", nargs="+", choices=MOTIONS, default=list(MOTIONS),
                   metavar="MOTION", help=f"motion encodings (default: all of {', '.join(MOTIONS)})")
    p.add_argument("--region-encodings", nargs="+", choices=ENCODINGS, default=list(ENCODINGS),
                   metavar="ENC", help=f"region encodings (default: {' and '.join(ENCODINGS)})")
    p.add_argument("--solvers", nargs="+", choices=list(BACKENDS), default=list(DEFAULT_BACKENDS),
                   metavar="SOLVER",
                   help=f"solvers (default: {', '.join(DEFAULT_BACKENDS)}; also "
                        f"{', '.join(n for n in BACKENDS if n not in DEFAULT_BACKENDS)})")
    p.add_argument("--timeout", type=float, default=60.0, metavar="S",
                   help="seconds per run to build the game, solve it and build the controller "
                        "(default 60); the run's process is killed after that")
    p.add_argument("--verify-timeout", type=float, default=None, metavar="S",
                   help="seconds to verify each controller (default: the --timeout)")
    p.add_argument("--memory-mb", type=int, default=4096, metavar="M",
                   help="address-space limit of each run's process in MiB (default 4096; 0: none)")
    p.add_argument("--no-verify", action="store_true", help="skip the independent checks")
    p.add_argument("--bounded", action="store_true",
                   help="add a column with the smallest controller found by bounded synthesis, "
                        "with each of pysat, z3, explicit's own encoding (peers and z3-qe, "
                        "whose option concerns the fixpoint only, get none); the bounded "
                        "search has its own --timeout")
    p.add_argument("--allow-simultaneous-completion", action="store_true",
                   help="interleaved: drop the assumption that at most one robot completes a "
                        "motion per step")
    p.add_argument("--fairness", choices=FAIRNESS, default="per-robot",
                   help="interleaved: the form of the completion-fairness assumption")
    p.add_argument("--robotics-semantics", action="store_true",
                   help="every state satisfying both initial conditions must be winning")
    p.add_argument("--format", choices=FORMATS, default="markdown", help="output format")
    p.add_argument("-o", "--output", metavar="FILE", help="write the table to FILE")
    p.add_argument("--results", metavar="FILE",
                   help="append every row to the CSV file FILE as it arrives (for --resume)")
    add_sweep_arguments(p)
    p.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    p.set_defaults(run=run)


def add_sweep_arguments(p: argparse.ArgumentParser) -> None:
    """Add ``--workers``, ``--scheduler`` and ``--resume`` (shared with the experiment scripts)."""
    n = default_workers()
    p.add_argument("--workers", type=int, default=n, metavar="N",
                   help=f"worker processes of an embedded Dask cluster on 127.0.0.1 (default "
                        f"{n}, the cores; 0: one run at a time, no cluster); more than one at "
                        f"a time skews the timings")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="run on the running Dask cluster whose scheduler is at ADDRESS "
                        "(e.g. tcp://127.0.0.1:8786) instead")
    p.add_argument("--resume", action="store_true",
                   help="keep the rows already in the results file and run only the others")


def run(args: argparse.Namespace) -> int:
    """Carry out ``mrsynth compare``; returns the exit status."""
    for name in args.solvers:
        reason = backends.unavailable_reason(name)
        if reason:
            raise MrsynthError(f"solver {name} cannot run here: {reason}")
    specs = [Spec.parse(s) for s in args.specs]
    for spec in specs:
        spec.check()
    load = LoadOptions(at_most_one_completion=not args.allow_simultaneous_completion,
                       fairness=args.fairness, robotics_semantics=args.robotics_semantics)
    limits = Limits(timeout=args.timeout, verify_timeout=args.verify_timeout,
                    memory_mb=args.memory_mb, verify=not args.no_verify, bounded=args.bounded)
    runs = plan(specs, motions=args.encodings, region_encodings=args.region_encodings,
                backends=args.solvers, load_options=load)
    if args.resume and not args.results:
        raise MrsynthError("--resume needs --results FILE, the file to resume from")
    quiet_dask()
    try:
        with connect(workers=args.workers, scheduler=args.scheduler) as client:
            if client is not None:
                print(describe(client), file=sys.stderr)
            rows = run_sweep([Job(r) for r in runs], limits, client=client,
                             results=args.results, resume=args.resume,
                             progress=not args.no_progress, desc="compare")
    except KeyboardInterrupt:
        kept = (f"the rows finished so far are in {args.results} (--resume goes on from there)"
                if args.results else "no --results file, so the finished rows are lost")
        print(f"mrsynth compare: interrupted; {kept}", file=sys.stderr)
        return EXIT_INTERRUPTED
    kwargs = {"bounded": args.bounded} if args.format == "markdown" else {}
    text = render(rows, args.format, **kwargs)
    if args.output:
        Path(args.output).write_text(text)
        print(f"{len(rows)} rows written to {args.output}")
    else:
        sys.stdout.write(text)
    status = EXIT_OK
    for row in verification_failures(rows):
        print(f"VERIFICATION FAILED: {row.spec} ({row.encoding}, {row.region_encoding} regions) "
              f"{row.backend}: {row.message}", file=sys.stderr)
        status = EXIT_UNVERIFIED
    for d in disagreements(rows):
        print(str(d), file=sys.stderr)
        status = EXIT_DISAGREEMENT
    return status
