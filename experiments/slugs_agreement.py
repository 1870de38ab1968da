"""Random structuredslugs specifications decided by slugs and by mrsynth, answers compared.

Each specification is drawn from a seeded generator (:func:`random_spec`): Boolean and integer
inputs and outputs (integer ranges that are not powers of two, lower bounds above zero), every
section of slugs' format, formulas with every Boolean operator, primes, comparisons and sums.
slugs decides it as a slugs user would: its own translator
(``tools/StructuredSlugsParser/compiler.py``) writes the slugsin file, the ``slugs`` binary decides
it.  mrsynth reads the ``.structuredslugs`` file itself and decides it with each back end asked.

Needs ``SLUGS`` (the binary; the translator is found from it, ``../tools/...``, or from
``SLUGS_COMPILER``).  Writes ``experiments/results/slugs_agreement.md``: a row per disagreement
(none expected; a back end that refuses the game with a typed limit error, such as the
explicit one's memory budget, is listed but is no disagreement) and the counts; every disagreeing file is kept under ``--keep``.

Usage::

    SLUGS=/path/to/slugs python experiments/slugs_agreement.py --count 300 --seed 1
"""

from __future__ import annotations

import argparse
import os
import random
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import mrsynth

RESULTS = Path(__file__).resolve().parent / "results"
REALIZABLE = "RESULT: Specification is realizable."
UNREALIZABLE = "RESULT: Specification is unrealizable."


# ----------------------------------------------------------------------------- generator


def _declare(rng: random.Random, prefix: str) -> tuple[list[str], dict[str, tuple[int, int]]]:
    booleans = [f"{prefix}{k}" for k in range(rng.randint(1, 3))]
    integers: dict[str, tuple[int, int]] = {}
    for k in range(rng.choice((0, 0, 1, 1, 2))):
        low = rng.choice((0, 0, 0, 1, 2))
        integers[f"{prefix}n{k}"] = (low, low + rng.randint(1, 4))
    return booleans, integers


class _Vocabulary:
    def __init__(self, rng, inputs, outputs):
        self.rng = rng
        self.bools = {"env": inputs[0], "sys": outputs[0]}
        self.ints = {"env": inputs[1], "sys": outputs[1]}

    def atom(self, sides: tuple[str, ...], primed: tuple[str, ...]) -> str:
        rng = self.rng
        side = rng.choice(sides)
        prime = "'" if side in primed and rng.random() < 0.6 else ""
        ints = self.ints[side]
        if ints and rng.random() < 0.4:
            name = rng.choice(sorted(ints))
            low, high = ints[name]
            left = f"{name}{prime}"
            roll = rng.random()
            if roll < 0.15:
                left = f"{left} + {rng.randint(0, 2)}"
            elif roll < 0.3:
                other_side = rng.choice(sides)
                others = sorted(self.ints[other_side])
                if others:
                    other = rng.choice(others)
                    oprime = "'" if other_side in primed and rng.random() < 0.5 else ""
                    op = rng.choice(("=", "!=", "<", "<=", ">", ">="))
                    return f"{left} {op} {other}{oprime}"
            op = rng.choice(("=", "=", "!=", "<", "<=", ">", ">="))
            return f"{left} {op} {rng.randint(max(0, low - 1), high + 1)}"
        return f"{rng.choice(self.bools[side])}{prime}"

    def formula(self, sides, primed, depth: int) -> str:
        rng = self.rng
        if depth <= 0 or rng.random() < 0.3:
            return self.atom(sides, primed)
        roll = rng.random()
        if roll < 0.2:
            return f"!({self.formula(sides, primed, depth - 1)})"
        op = rng.choice(("&", "|", "->", "<->", "&", "|"))
        return f"({self.formula(sides, primed, depth - 1)} {op} {self.formula(sides, primed, depth - 1)})"


def random_spec(rng: random.Random) -> str:
    """One random structuredslugs specification (text)."""
    inputs = _declare(rng, "i")
    outputs = _declare(rng, "o")
    v = _Vocabulary(rng, inputs, outputs)
    sections = {
        "ENV_INIT": [v.formula(("env",), (), 2) for _ in range(rng.choice((0, 0, 1)))],
        "SYS_INIT": [v.formula(("env", "sys"), (), 2) for _ in range(rng.choice((0, 1, 1)))],
        "ENV_TRANS": [v.formula(("env", "sys"), ("env",), 2) for _ in range(rng.choice((0, 1, 2)))],
        "SYS_TRANS": [v.formula(("env", "sys"), ("env", "sys"), 3)
                      for _ in range(rng.choice((0, 1, 2, 3)))],
        "ENV_LIVENESS": [v.formula(("env", "sys"), ("env",) if rng.random() < 0.3 else (), 2)
                         for _ in range(rng.choice((0, 1, 1, 2)))],
        "SYS_LIVENESS": [v.formula(("env", "sys"), ("env", "sys") if rng.random() < 0.3 else (), 2)
                         for _ in range(rng.choice((0, 1, 1, 2)))],
    }
    lines = ["[INPUT]"]
    lines += inputs[0] + [f"{n}: {lo}...{hi}" for n, (lo, hi) in inputs[1].items()]
    lines += ["", "[OUTPUT]"]
    lines += outputs[0] + [f"{n}: {lo}...{hi}" for n, (lo, hi) in outputs[1].items()]
    for name, formulas in sections.items():
        if formulas:
            lines += ["", f"[{name}]", *formulas]
    return "\n".join(lines) + "\n"


# ----------------------------------------------------------------------------- deciders


def _compiler(slugs: str) -> str:
    explicit = os.environ.get("SLUGS_COMPILER")
    if explicit:
        return explicit
    root = Path(slugs).resolve().parent.parent
    return str(root / "tools" / "StructuredSlugsParser" / "compiler.py")


def slugs_answer(path: Path, slugs: str, timeout: float, robotics: bool = False) -> bool | str:
    """slugs' answer for a structuredslugs file: True, False, or a string saying what failed.

    The translator's slugsin file is left beside ``path`` (same stem, ``.slugsin``)."""
    try:
        compiled = subprocess.run([sys.executable, _compiler(slugs), str(path)],
                                  capture_output=True, text=True, timeout=timeout, check=False)
    except subprocess.TimeoutExpired:
        return "translator: timeout"
    if compiled.returncode != 0 or not compiled.stdout.strip():
        return "translator: " + (compiled.stderr.strip().splitlines() or ["no output"])[-1]
    slugsin = path.with_suffix(".slugsin")
    slugsin.write_text(compiled.stdout)
    try:
        flags = ["--sysInitRoboticsSemantics"] if robotics else []
        run = subprocess.run([slugs, *flags, str(slugsin)], capture_output=True, text=True,
                             timeout=timeout, check=False)
    except subprocess.TimeoutExpired:
        return "timeout"
    out = {line.strip() for line in (run.stdout + "\n" + run.stderr).splitlines()}
    if REALIZABLE in out:
        return True
    if UNREALIZABLE in out:
        return False
    return f"slugs exit {run.returncode}"


def mrsynth_answer(path: Path, solver: str, robotics: bool = False) -> bool | str:
    try:
        return mrsynth.synthesize(str(path), solver, strategy=False,
                                  robotics_semantics=robotics or None).realizable
    except mrsynth.MrsynthError as exc:
        return f"{type(exc).__name__}: {exc}"


# ----------------------------------------------------------------------------- main


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--count", type=int, default=200)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--solvers", default="bdd,explicit")
    parser.add_argument("--timeout", type=float, default=20.0)
    parser.add_argument("--robotics", type=float, default=0.3,
                        help="fraction decided with robotics initial semantics (default 0.3)")
    parser.add_argument("--keep", type=Path, default=RESULTS / "slugs_agreement")
    parser.add_argument("--out", type=Path, default=RESULTS / "slugs_agreement.md")
    args = parser.parse_args(argv)
    slugs = os.environ.get("SLUGS") or shutil.which("slugs")
    if not slugs:
        parser.error("set SLUGS to the slugs binary")
    solvers = args.solvers.split(",")
    rng = random.Random(args.seed)
    counts = {"agree": 0, "DISAGREE": 0, "a back end refused": 0, "realizable": 0,
              "unrealizable": 0, "robotics semantics": 0, "slugs failed": 0}
    problems: list[tuple[int, str, str]] = []
    started = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="mrsynth-agreement-") as tmp:
        for k in range(args.count):
            text = random_spec(rng)
            path = Path(tmp) / f"spec{k:04d}.structuredslugs"
            path.write_text(text)
            robotics = rng.random() < args.robotics
            counts["robotics semantics"] += robotics
            expected = slugs_answer(path, slugs, args.timeout, robotics)
            if not isinstance(expected, bool):
                counts["slugs failed"] += 1
                problems.append((k, f"slugs: {expected}", ""))
                continue
            counts["realizable" if expected else "unrealizable"] += 1
            answers = {s: mrsynth_answer(path, s, robotics) for s in solvers}
            # the translator's slugsin file, read by mrsynth's slugsin reader
            answers["bdd on slugsin"] = mrsynth_answer(path.with_suffix(".slugsin"), "bdd", robotics)
            decided = [a for a in answers.values() if isinstance(a, bool)]
            if decided and all(a == expected for a in decided):
                counts["agree"] += 1
                if len(decided) == len(answers):
                    continue
                # a back end that refused (a typed limit error): listed, not a disagreement
                counts["a back end refused"] += 1
                problems.append((k, f"slugs {expected}", "refused: " + ", ".join(
                    f"{s} {a}" for s, a in answers.items() if not isinstance(a, bool))))
                continue
            counts["DISAGREE"] += 1
            args.keep.mkdir(parents=True, exist_ok=True)
            kept = args.keep / path.name
            kept.write_text(text)
            problems.append((k, f"slugs {expected}" + (" (robotics)" if robotics else ""), ", ".join(f"{s} {a}" for s, a in answers.items())))
    seconds = time.perf_counter() - started
    lines = [f"# mrsynth against slugs on random structuredslugs specifications", "",
             f"`python experiments/slugs_agreement.py --count {args.count} --seed {args.seed} "
             f"--solvers {args.solvers} --robotics {args.robotics}`: {args.count} specifications, {seconds:.0f} s in all.", "",
             "| count | what |", "|---:|---|"]
    lines += [f"| {v} | {k} |" for k, v in counts.items()]
    lines += ["", "| spec | slugs | mrsynth |", "|---:|---|---|"]
    lines += [f"| {k} | {a} | {b} |" for k, a, b in problems] or ["| - | none | - |"]
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 1 if counts["DISAGREE"] else 0


if __name__ == "__main__":
    sys.exit(main())
