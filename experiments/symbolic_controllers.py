"""Time to a verified controller, symbolic and explicit, against slugs, on the classic GR(1)
benchmarks.

The arbiter (N clients) and lift (N floors) families of Piterman, Pnueli and Sa'ar (VMCAI 2006),
as tulip-control/gr1c's ``examples/PitPnuSaa2006/gen_arbspec.py`` and ``gen_liftspec.py``
generate them (written here as structuredslugs, formula for formula: :func:`arbiter`,
:func:`lift`).  Per instance, each in a process of its own under a time limit, medians of
``--repeats`` runs, side by side in one run:

* mrsynth, symbolic: load the spec, the bdd fixpoint, the symbolic controller
  (:mod:`mrsynth.controller.symbolic`), its check by the symbolic verifier
  (:mod:`mrsynth.verifier.symbolic`); the time from reading the file to the verified controller,
  inside the process (the interpreter's start-up is not counted), with the phases apart;
* mrsynth, explicit: the same symbolic controller expanded relationally into the explicit
  machine (:meth:`~mrsynth.controller.symbolic.SymbolicController.expand`) and checked by the
  explicit verifier (:func:`mrsynth.verifier.verify`); only up to ``--max-moves`` moves of the
  reachable game (counted on the BDDs first);
* slugs (``$SLUGS`` or ``--slugs``) on mrsynth's slugsin export of the same file:
  ``--symbolicStrategy`` (a BDD file) and ``--explicitStrategy --jsonOutput`` (to /dev/null),
  wall time of the slugs process.

Writes ``experiments/results/symbolic_controllers.md``.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import RESULTS, ROOT, command_line, fmt_ratio, fmt_seconds, header  # noqa: E402

DEFAULT_SLUGS = "/work/wt-formats-build/slugs-src/src/slugs"


def arbiter(n: int) -> str:
    """gr1c's ``gen_arbspec.py n`` as structuredslugs."""
    r = [f"r{i}" for i in range(1, n + 1)]
    g = [f"g{i}" for i in range(1, n + 1)]
    lines = ["[INPUT]", *r, "", "[OUTPUT]", *g, "", "[ENV_INIT]",
             " & ".join(f"!{x}" for x in r), "", "[ENV_TRANS]"]
    for a, b in zip(r, g):
        lines.append(f"((({a} & !{b}) | (!{a} & {b})) -> (({a}' & {a}) | (!{a}' & !{a})))")
    lines += ["", "[ENV_LIVENESS]"]
    lines += [f"!({a} & {b})" for a, b in zip(r, g)]
    lines += ["", "[SYS_INIT]", " & ".join(f"!{x}" for x in g), "", "[SYS_TRANS]"]
    for i in range(n):
        for j in range(i + 1, n):
            lines.append(f"(!{g[i]}' | !{g[j]}')")
    for a, b in zip(r, g):
        lines.append(f"((({a} & {b}) | (!{a} & !{b})) -> (({b} & {b}') | (!{b} & !{b}')))")
    lines += ["", "[SYS_LIVENESS]"]
    lines += [f"(({a} & {b}) | (!{a} & !{b}))" for a, b in zip(r, g)]
    return "\n".join(lines) + "\n"


def lift(n: int) -> str:
    """gr1c's ``gen_liftspec.py n`` as structuredslugs."""
    b = [f"b{i}" for i in range(1, n + 1)]
    f = [f"f{i}" for i in range(1, n + 1)]
    any_b = " | ".join(b)
    lines = ["[INPUT]", *b, "", "[OUTPUT]", *f, "", "[ENV_INIT]",
             " & ".join(f"!{x}" for x in b), "", "[ENV_TRANS]"]
    lines += [f"((({x} & {y}) -> !{x}') & (({x} & !{y}) -> {x}'))" for x, y in zip(b, f)]
    lines += ["", "[ENV_LIVENESS]", "", "[SYS_INIT]",
              " & ".join([f[0]] + [f"!{x}" for x in f[1:]]), "", "[SYS_TRANS]"]
    ups = " | ".join(f"({f[i]} & {f[i + 1]}')" for i in range(n - 1))
    lines.append(f"(({ups}) -> ({any_b}))")
    pairs = " & ".join(f"!({f[i]} & {f[j]})" for i in range(n) for j in range(i + 1, n))
    lines.append(f"({pairs})")
    for i in range(n):
        near = [f[k] + "'" for k in (i - 1, i, i + 1) if 0 <= k < n]
        lines.append(f"({f[i]} -> ({' | '.join(near)}))")
    lines += ["", "[SYS_LIVENESS]", f"({f[0]} | {any_b})"]
    lines += [f"({x} -> {y})" for x, y in zip(b, f)]
    return "\n".join(lines) + "\n"


FAMILIES = {"arbiter": (arbiter, range(4, 13)), "lift": (lift, range(2, 11))}


# ---------------------------------------------------------------------- one measurement (child)
def measure(spec: str, mode: str, repeats: int, max_moves: int) -> dict:
    """Run in the child: ``mode`` is ``symbolic`` or ``explicit``; medians of ``repeats``."""
    from mrsynth import api
    from mrsynth.verifier import verify

    runs = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        result = api.synthesize(spec, "bdd", controller="symbolic", check=mode == "symbolic")
        t = dict(result.timings)
        row = {"load": t.get("load", 0.0), "fixpoint": t.get("fixpoint"),
               "extraction": t.get("extraction"), "verification": t.get("verification")}
        c = result.controller
        row["bdd_nodes"] = c.bdd_nodes
        if mode == "symbolic":
            row["verified"] = result.verified
            row["total"] = time.perf_counter() - t0
        else:
            counted = c.count()
            row.update(nodes=counted["nodes"], moves=counted["moves"])
            if counted["moves"] > max_moves:
                return {"skipped": True, **row}
            t1 = time.perf_counter()
            machine = c.expand(max_nodes=10 ** 7)
            row["expansion"] = time.perf_counter() - t1
            t2 = time.perf_counter()
            report = verify(result.game, machine)
            row["verification"] = time.perf_counter() - t2
            row["verified"] = report.ok
            row["total"] = time.perf_counter() - t0
        runs.append(row)
    out = {}
    for key in runs[0]:
        values = [r[key] for r in runs]
        out[key] = statistics.median(values) if isinstance(values[0], float) else values[-1]
    return out


def _child(spec: str, mode: str, repeats: int, max_moves: int, timeout: float) -> dict:
    cmd = [sys.executable, __file__, "--child", spec, mode, str(repeats), str(max_moves)]
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src"))
    try:
        done = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=env)
    except subprocess.TimeoutExpired:
        return {"timeout": True}
    if done.returncode != 0:
        return {"error": done.stderr.strip().splitlines()[-1:] or ["?"]}
    return json.loads(done.stdout.strip().splitlines()[-1])


def _slugs(slugs: str, slugsin: Path, option: str, repeats: int, timeout: float) -> float | None:
    times = []
    with tempfile.TemporaryDirectory() as folder:
        for _ in range(repeats):
            if option == "--symbolicStrategy":
                cmd = [slugs, option, str(slugsin), os.path.join(folder, "s.bdd")]
            else:
                cmd = [slugs, option, "--jsonOutput", str(slugsin)]
            t0 = time.perf_counter()
            try:
                subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                               timeout=timeout, check=True)
            except subprocess.TimeoutExpired:
                return None
            times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--families", nargs="+", default=list(FAMILIES), choices=list(FAMILIES))
    p.add_argument("--sizes", nargs="+", type=int, default=None,
                   help="only these sizes (default: arbiter 4-12, lift 2-10)")
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--timeout", type=float, default=60.0, help="seconds per child process")
    p.add_argument("--max-moves", type=int, default=100_000,
                   help="expand to an explicit machine only up to this many moves")
    p.add_argument("--slugs", default=os.environ.get("SLUGS", DEFAULT_SLUGS))
    p.add_argument("--out", default=str(RESULTS / "symbolic_controllers.md"))
    p.add_argument("--rerender", action="store_true",
                   help="rewrite the table from the rows file (.json beside --out); run nothing")
    p.add_argument("--child", nargs=4, help=argparse.SUPPRESS)
    args = p.parse_args(argv)
    rows_file = Path(args.out).with_suffix(".json")
    if args.rerender:
        saved = json.loads(rows_file.read_text(encoding="utf-8"))
        Path(args.out).write_text(render(saved["rows"], saved["command"], args), encoding="utf-8")
        print(f"written to {args.out}")
        return 0
    if args.child:
        spec, mode, repeats, max_moves = args.child
        print(json.dumps(measure(spec, mode, int(repeats), int(max_moves)), default=str))
        return 0
    have_slugs = Path(args.slugs).exists()
    rows = []
    slugs_explicit_out: set[str] = set()   # families whose smaller member ran out of time
    with tempfile.TemporaryDirectory(prefix="mrsynth-gr1c-") as folder:
        for family in args.families:
            make, sizes = FAMILIES[family]
            for n in sizes:
                if args.sizes and n not in args.sizes:
                    continue
                spec = Path(folder) / f"{family}{n}.structuredslugs"
                spec.write_text(make(n))
                slugsin = Path(folder) / f"{family}{n}.slugsin"
                subprocess.run([sys.executable, "-m", "mrsynth.cli", "export", str(spec),
                                "--format", "slugsin", "-o", str(slugsin)], check=True,
                               env=dict(os.environ, PYTHONPATH=str(ROOT / "src")))
                row = {"spec": f"{family}{n}",
                       "symbolic": _child(str(spec), "symbolic", args.repeats, args.max_moves,
                                          args.timeout),
                       "explicit": _child(str(spec), "explicit", args.repeats, args.max_moves,
                                          args.timeout)}
                if have_slugs:
                    row["slugs_symbolic"] = _slugs(args.slugs, slugsin, "--symbolicStrategy",
                                                   args.repeats, args.timeout)
                    row["slugs_explicit"] = None if family in slugs_explicit_out else _slugs(
                        args.slugs, slugsin, "--explicitStrategy", args.repeats, args.timeout)
                    if row["slugs_explicit"] is None:
                        slugs_explicit_out.add(family)
                rows.append(row)
                print(json.dumps(row, default=str), flush=True)
    command = command_line("symbolic_controllers.py", argv)
    text = render(rows, command, args)
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    rows_file.write_text(json.dumps({"command": command, "rows": rows}, indent=1, default=str),
                         encoding="utf-8")
    Path(args.out).write_text(text, encoding="utf-8")
    print(f"written to {args.out}")
    return 0


def _cell(m: dict, key: str = "total") -> str:
    if m.get("timeout"):
        return "> limit"
    if m.get("error"):
        return "error"
    if m.get("skipped"):
        return f"not run ({m['moves']:,} moves)"
    return fmt_seconds(m.get(key))


def render(rows: list[dict], command: str, args) -> str:
    lines = [header("Symbolic and explicit controllers against slugs (arbiter, lift)", command,
                    [f"medians of {args.repeats} runs, each measurement in a process of its own "
                     f"under a {args.timeout:g} s limit; mrsynth's times are from reading the "
                     "spec file to the verified controller inside the process (interpreter "
                     "start-up not counted), slugs' the wall time of its process (its start-up "
                     "included); the machine has 2 cores shared with other work that ran at the "
                     "same time; '> limit' for slugs' explicit strategy on a larger member of a "
                     "family means a smaller one already ran out of time (not run)"]), ""]
    lines += ["| spec | reachable states x memory | moves | mrsynth symbolic, verified (s) | "
              "of which fixpoint / extraction / verification | slugs --symbolicStrategy (s) | "
              "ratio | mrsynth explicit, verified (s) | of which expansion / verification | "
              "slugs --explicitStrategy (s) | ratio |",
              "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        s, e = r["symbolic"], r["explicit"]
        ss, se = r.get("slugs_symbolic"), r.get("slugs_explicit")
        phases = " / ".join(fmt_seconds(s.get(k)) for k in ("fixpoint", "extraction",
                                                             "verification")) \
            if "total" in s else ""
        ephases = " / ".join(fmt_seconds(e.get(k)) for k in ("expansion", "verification")) \
            if "total" in e else ""
        rs = s["total"] / ss if ("total" in s and ss) else None
        re_ = e["total"] / se if ("total" in e and se) else None
        nodes = e.get("nodes")
        moves = e.get("moves")
        lines.append(f"| {r['spec']} | {nodes if nodes is not None else ''} | "
                     f"{moves if moves is not None else ''} | {_cell(s)} | {phases} | "
                     f"{fmt_seconds(ss) if ss else '> limit'} | {fmt_ratio(rs)} | {_cell(e)} | "
                     f"{ephases} | {fmt_seconds(se) if se else '> limit'} | {fmt_ratio(re_)} |")
    lines += ["", *summary(rows), ""]
    return "\n".join(lines)


def summary(rows: list[dict]) -> list[str]:
    """The targets, as measured: a verified symbolic controller of arbiter12 and lift10 in 2 s,
    verification never longer than the solve, within 3x of slugs."""
    out = []
    done = [r for r in rows if "total" in r["symbolic"]]
    for name in ("arbiter12", "lift10"):
        for r in done:
            if r["spec"] == name:
                t = r["symbolic"]["total"]
                out.append(f"- {name}: a verified symbolic controller in {fmt_seconds(t)} s "
                           f"(target 2 s: {'met' if t <= 2 else 'missed'}).")
    slower = [r["spec"] for r in done
              if r["symbolic"]["verification"] > r["symbolic"]["fixpoint"]
              + r["symbolic"]["extraction"]]
    out.append(f"- Symbolic verification longer than the solve (fixpoint and extraction): "
               f"{', '.join(slower) if slower else 'on no instance'}.")
    ratios = [(r["symbolic"]["total"] / r["slugs_symbolic"], r["spec"]) for r in done
              if r.get("slugs_symbolic")]
    if ratios:
        worst = max(ratios)
        out.append(f"- Symbolic, mrsynth / slugs: at most {fmt_ratio(worst[0])} ({worst[1]}); "
                   f"{sum(1 for q, _ in ratios if q <= 3)} of {len(ratios)} instances within 3x "
                   f"(slugs' --symbolicStrategy ran out of time on "
                   f"{sum(1 for r in done if not r.get('slugs_symbolic'))}).")
    explicit = [(r["explicit"]["total"] / r["slugs_explicit"], r["spec"]) for r in rows
                if "total" in r["explicit"] and r.get("slugs_explicit")]
    if explicit:
        worst = max(explicit)
        out.append(f"- Explicit, mrsynth / slugs: at most {fmt_ratio(worst[0])} ({worst[1]}); "
                   f"{sum(1 for q, _ in explicit if q <= 3)} of {len(explicit)} within 3x.")
    return out


if __name__ == "__main__":
    sys.exit(main())
