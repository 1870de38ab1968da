"""The same games solved side by side by mrsynth's back ends and by peer tools, in one run.

Peers:

``omega``
    TuLiP's symbolic GR(1) solver (BDDs on ``dd``; ``pip install 'mrsynth[peers]'``), given the
    very bit-level game mrsynth solves (:mod:`mrsynth.comparison.omega_peer`), with Mealy turn
    order (``moore = False``), the controllable step ``rho_e -> (rho_s & target')``
    (``plus_one = False``) and slugs' forall-exists initial condition (``qinit = '\\A \\E'``).
``slugs``
    The ``slugs`` binary, when one is on PATH (or named by ``$MRSYNTH_SLUGS`` or ``$SLUGS``), given the
    game as ``.slugsin`` (:func:`mrsynth.interop.write_slugsin`) with ``--onlyRealizability``.

Transition-based liveness for omega.  mrsynth's goals may read the next step, omega's are state
predicates.  A goal ``J(x, y, x', y')`` with primed bits becomes ``[]<>m`` over a fresh Boolean
``m`` that records, in the step after, whether the goal's transition happened:
``m' <-> J(x, y, x', y')``.  A system goal's ``m`` is a system variable constrained in the
system's action.  An environment goal that does not read ``y'`` gets an environment variable
constrained in the environment's action (the environment picks ``x'`` and ``m'`` together).
An environment goal that reads ``y'`` (the interleaved encoding's fairness
``[]<>(c_i' = a_i | a_i' != a_i)`` does) cannot be recorded by the environment, which moves
first; it gets a system variable constrained in the system's action.  That is sound because the
system cannot influence it: the constraint leaves exactly one value for ``m'`` in every step, a
function of the transition, always available, so the system can neither fake the assumption's
progress (keeping ``m`` false to win vacuously) nor be blocked by it.  In every play, ``m`` at
step t+1 equals ``J`` on the transition t -> t+1, so ``[]<>m`` and ``[]<>J`` hold on the same
plays; the extended game is the product of the original one with a deterministic monitor, which
keeps the winner, and the free initial value of ``m`` changes only the first state of a play,
which acceptance ignores.  tests/test_compare_omega.py checks the equivalence by comparing
omega's answers with mrsynth's on the hand-solved games and on random games with transition
goals.

Fairness of the timing: every solver decides realizability only (mrsynth builds no strategy here,
omega no transducer); each run is a process of its own under a time limit, one at a time with
``--workers 0`` (with more workers, runs share the cores and the ratios are noisier); the
seconds are each solver's own time (for omega: translation to BDDs, fixpoint and initial check;
for slugs: its whole process).  Ratios are mrsynth's time over the peer's, per instance.

Instances: the named ones below, or any ``patrol-<K>r-<R>x<C>`` (K robots on an R x C grid);
solvers: any of :data:`mrsynth.comparison.backends.BACKENDS` (mrsynth's back ends from the registry
:data:`mrsynth.solvers.SOLVERS`, their variants, the peers).  The runs are a sweep
(:mod:`mrsynth.comparison.sweep`): on a local Dask cluster (``--workers``), a running one
(``--scheduler``) or one at a time (``--workers 0``, the fair way to time); every row is appended
to ``peers.csv`` as it arrives, and ``--resume`` carries on an interrupted sweep.

Outputs: ``experiments/results/peers.md`` (table, ratios and sentences computed from them) and
``peers.csv`` (``peers_per-region.*`` with ``--fairness per-region``).  Exit status 3 when any
two solvers disagree on a game.

Run ``python experiments/peers.py``; quick: ``python experiments/peers.py --instances example2
--solvers pysat omega``.
"""

from __future__ import annotations

import argparse
import re
import statistics
import sys
from collections import defaultdict
from typing import Sequence

import _common

from mrsynth.comparison import Limits, Spec, disagreements, to_markdown
from mrsynth.comparison import backends as compare_backends
from mrsynth.comparison.families import patrol
from mrsynth.comparison.rows import OUT_OF_MEMORY, TIMEOUT, TOO_LARGE, Row
from mrsynth.comparison.specs import Run
from mrsynth.comparison.sweep import Job, give_up_after
from mrsynth.encodings import FAIRNESS
from mrsynth.spec.loading import LoadOptions
from mrsynth.solvers import SOLVERS

PEERS = ("omega", "slugs")
#: named instances: the paper's examples and patrol games of growing size
INSTANCES = {
    "example1": ("examples", "example1"),
    "example2": ("examples", "example2"),
    "patrol-2r-2x2": ("patrol", (2, 2, 2)),
    "patrol-2r-2x3": ("patrol", (2, 2, 3)),
    "patrol-2r-3x3": ("patrol", (2, 3, 3)),
    "patrol-3r-3x3": ("patrol", (3, 3, 3)),
    "patrol-2r-4x4": ("patrol", (2, 4, 4)),
    "patrol-3r-4x4": ("patrol", (3, 4, 4)),
}
BLOCKING = (TIMEOUT, TOO_LARGE, OUT_OF_MEMORY)
_PATROL = re.compile(r"^patrol-(\d+)r-(\d+)x(\d+)$")


def _instance(name: str) -> tuple[str, object]:
    """A named instance, or ``patrol-<K>r-<R>x<C>`` for any K, R, C."""
    if name in INSTANCES:
        return INSTANCES[name]
    m = _PATROL.match(name)
    if not m:
        raise argparse.ArgumentTypeError(
            f"unknown instance {name!r} (choose from {', '.join(INSTANCES)}, or "
            f"patrol-<K>r-<R>x<C> such as patrol-4r-6x6)")
    return ("patrol", tuple(int(g) for g in m.groups()))


def _instance_name(text: str) -> str:
    _instance(text)
    return text


def _spec(name: str) -> Spec:
    kind, arg = _instance(name)
    if kind == "examples":
        return Spec(label=f"examples/{arg}.yaml", path=str(_common.EXAMPLES / f"{arg}.yaml"))
    return Spec.from_task(patrol(*arg))


def _chain(name: str) -> str:
    """Instances of one chain grow in size: a solver that failed on one skips the later ones."""
    kind, arg = _instance(name)
    return f"patrol-{arg[0]}r" if kind == "patrol" else name


def ratio_table(rows: Sequence[Row], mine: Sequence[str], peers: Sequence[str]) -> str:
    games: dict[tuple, dict[str, Row]] = defaultdict(dict)
    for r in rows:
        games[r.game_key][r.backend] = r
    head = (["spec", "encoding", "regions", "state bits", "answer"]
            + [f"{b} s" for b in list(mine) + list(peers)]
            + [f"{b}/{p}" for p in peers for b in mine])
    lines = ["| " + " | ".join(head) + " |", "|" + "|".join("---" for _ in head) + "|"]
    for key, by in games.items():
        answers = {r.realizable for r in by.values() if r.realizable is not None}
        answer = ("REALIZABLE" if answers == {True} else "UNREALIZABLE" if answers == {False}
                  else "DISAGREE" if answers else "-")
        bits = next((r.state_bits for r in by.values() if r.state_bits), "-")
        cells = list(key) + [str(bits), answer]
        for b in list(mine) + list(peers):
            r = by.get(b)
            cells.append("-" if r is None else _common.fmt_seconds(r.seconds)
                         if r.realizable is not None else r.status)
        for p in peers:
            for b in mine:
                cells.append(_common.fmt_ratio(_ratio(by.get(b), by.get(p))))
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def _ratio(a: Row | None, b: Row | None) -> float | None:
    if a is None or b is None or a.realizable is None or b.realizable is None:
        return None
    if not b.seconds:
        return None
    return a.seconds / b.seconds


def summarize(rows: Sequence[Row], mine: Sequence[str], peers: Sequence[str]) -> list[str]:
    """Headline ratios, computed from the rows."""
    games: dict[tuple, dict[str, Row]] = defaultdict(dict)
    for r in rows:
        games[r.game_key][r.backend] = r
    out = []
    for p in peers:
        finished = [g for g in games.values() if g.get(p) and g[p].realizable is not None]
        total = sum(1 for g in games.values() if p in g)
        if total:
            worst = max((g[p].seconds for g in finished), default=None)
            out.append(f"{p} decided {len(finished)} of {total} games"
                       + (f", the slowest in {_common.fmt_seconds(worst)} s" if finished else "")
                       + ".")
        for b in mine:
            ratios = [_ratio(g.get(b), g.get(p)) for g in games.values()]
            ratios = [x for x in ratios if x is not None]
            lost = sum(1 for g in games.values() if g.get(p) and g[p].realizable is not None
                       and g.get(b) and g[b].realizable is None)
            if ratios:
                lo, hi = min(ratios), max(ratios)
                text = (f"{b} vs {p}: {b} takes {statistics.median(ratios):.3g} times {p}'s time "
                        f"(median over {len(ratios)} games both decided; from {lo:.3g} to "
                        f"{hi:.3g}, geometric mean {statistics.geometric_mean(ratios):.3g})")
            else:
                text = f"{b} vs {p}: no game decided by both"
            if lost:
                text += f"; {lost} more game{'s' if lost > 1 else ''} {p} decided and {b} did not"
            out.append(text + ".")
    fails = disagreements(rows)
    if fails:
        out.extend(str(d) for d in fails)
    else:
        decided = sum(1 for g in games.values() if any(r.realizable is not None
                                                       for r in g.values()))
        out.append(f"Every solver that decided a game agrees with every other on it "
                   f"({decided} games, both region encodings agreeing too).")
    return out


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--instances", nargs="+", type=_instance_name, metavar="NAME",
                   default=[n for n in INSTANCES if n != "patrol-3r-4x4"],
                   help=f"games to solve, in order (default: all of {', '.join(INSTANCES)} but "
                        f"patrol-3r-4x4; also any patrol-<K>r-<R>x<C>)")
    p.add_argument("--solvers", nargs="+", default=list(SOLVERS) + list(PEERS), metavar="SOLVER",
                   choices=list(compare_backends.BACKENDS),
                   help=f"mrsynth back ends and peers (default: {' '.join(SOLVERS + PEERS)}; "
                        f"any of {', '.join(compare_backends.BACKENDS)})")
    p.add_argument("--fairness", choices=FAIRNESS, default="per-robot",
                   help="interleaved: the form of the completion-fairness assumption (default "
                        "per-robot; another form writes peers_FORM.*)")
    _common.add_run_options(p, timeout=60.0)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    solvers, skipped = _common.available_solvers(args.solvers)
    mine = [s for s in solvers if not compare_backends.get(s).is_peer]
    peers = [s for s in solvers if compare_backends.get(s).is_peer]
    limits = Limits(timeout=args.timeout, memory_mb=args.memory_mb, verify=False, strategy=False)
    load = LoadOptions(fairness=args.fairness)
    cells = [(n, m, reg, b) for n in args.instances for m in args.encodings
             for reg in args.region_encodings for b in solvers]
    jobs: list[Job] = []
    last: dict[tuple, tuple[int, str]] = {}  # a chain -> its latest job and instance
    specs = {n: _spec(n) for n in args.instances}
    for name, motion, regions, backend in cells:
        line = (_chain(name), motion, regions, backend)
        before = last.get(line)
        jobs.append(Job(Run(specs[name], motion, regions, backend, load),
                        after=before[0] if before else None,
                        skip_if=give_up_after(BLOCKING, before[1]) if before else None))
        last[line] = (len(jobs) - 1, name)
    out = _common.out_dir(args.out)
    stem = "peers" + (f"_{args.fairness}" if args.fairness != "per-robot" else "")
    rows = _common.sweep(args, jobs, limits, out / f"{stem}.csv", "peers")
    command = _common.command_line("peers.py", argv)
    sentences = summarize(rows, mine, peers)
    versions = _peer_versions(peers)
    text = _common.header(
        "mrsynth against peer GR(1) tools", command,
        [f"Solvers: {', '.join(solvers)}{versions}.  " + " ".join(skipped), "",
         f"Realizability only (no strategy, no transducer); {args.fairness} completion "
         f"fairness; each run in a process of its own, {_common.sweep_words(args)}, time limit "
         f"{args.timeout:g} s, memory limit {args.memory_mb} MiB; "
         f"after a time-out a solver skips the larger patrol games of the same number of "
         f"robots, motion and region encoding.  Ratios: mrsynth's time over the peer's.", ""])
    text += ratio_table(rows, mine, peers) + "\n" + "\n".join(f"- {s}" for s in sentences)
    text += "\n\n## Every run\n\n" + to_markdown(rows)
    (out / f"{stem}.md").write_text(text)
    print("\n".join(sentences))
    print(f"written: {out / (stem + '.md')}, {out / (stem + '.csv')}")
    status = 0
    for d in disagreements(rows):
        print(str(d), file=sys.stderr)
        status = 3
    return status


def _peer_versions(peers: Sequence[str]) -> str:
    parts = []
    if "omega" in peers:
        from importlib.metadata import PackageNotFoundError, version

        try:
            parts.append(f"omega {version('omega')}, dd {version('dd')}")
        except PackageNotFoundError:
            pass
    return f" ({'; '.join(parts)})" if parts else ""


if __name__ == "__main__":
    sys.exit(main())
