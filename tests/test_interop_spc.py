"""gr1c's ``.spc`` files: gr1c's grammar and initial-condition rules, its answers and slugs'.

The files under ``tests/data/spc`` come from gr1c's repository (README there).  Three sources of
expected answers, none of them mrsynth: gr1c's own test script (``tests/test-gr1c.sh`` states
which of its specifications are realizable, and that ``trivial_partwin.spc`` is unrealizable with
``-n ALL_INIT``), and slugs on the same files exported with ``mrsynth export --format slugsin``
(recorded below; :func:`test_slugs_gives_the_recorded_answers` re-runs slugs when ``$SLUGS``
names its binary).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from mrsynth.api import synthesize
from mrsynth.cli import main
from mrsynth.errors import (FormulaSyntaxError, SpecError, TemporalFormError, UnknownNameError,
                            UnsupportedError)
from mrsynth.game.bits import bit_blast
from mrsynth.game.game import Domain, InitSemantics, Variable
from mrsynth.spec.formats import read_game_file
from mrsynth.interop.spc import read_spc
from mrsynth.logic.ast import And, Compare, Const, Iff, Implies, IntConst, IntVar, Not, Or, Var

DATA = Path(__file__).parent / "data" / "spc"
EXAMPLES = Path(__file__).parent.parent / "examples" / "gr1c"
SPC_FILES = sorted(DATA.glob("*.spc"))

#: What gr1c's tests/test-gr1c.sh says: (default ALL_ENV_EXIST_SYS_INIT, -n ALL_INIT or None).
GR1C_ANSWERS = {
    "gridworld_env": (True, None), "arbiter4": (True, None), "trivial_2var": (True, None),
    "free_counter": (True, None), "empty": (True, None), "trivial_mustblock": (True, None),
    "trivial_un": (False, None), "trivial_partwin": (None, False),
}

#: slugs 0.9 (VerifiableRobotics/slugs master) on ``mrsynth export --format slugsin FILE``:
#: (``--fixedPointRecycling``, with ``--sysInitRoboticsSemantics`` as well).
SLUGS_ANSWERS = {
    "adv": (True, True), "arbiter4": (True, True), "count_onestep": (True, True),
    "counter": (True, True), "empty": (True, True), "free_counter": (True, True),
    "gridworld_env": (True, True), "liftcon3": (True, True), "precedence": (False, False),
    "trivial": (True, True), "trivial_2var": (True, True), "trivial_mustblock": (True, True),
    "trivial_partwin": (True, False), "trivial_un": (False, False),
}

#: slugs on the generated arbiter and lift specifications (all realizable, examples/gr1c/README.md).
EXAMPLE_ANSWERS = {f"arbiter{n}": True for n in range(4, 13)} | {
    f"liftcon{n}": True for n in range(2, 11)}
#: Those whose strategy the fast tests build and verify (arbiter strategies grow quickly).
SMALL_EXAMPLES = {"arbiter4", "liftcon2", "liftcon3", "liftcon4"}
#: Those whose realizability only the slow tests decide.
LARGE_EXAMPLES = {f"arbiter{n}" for n in range(9, 13)} | {f"liftcon{n}" for n in range(7, 11)}


def answer(game, *, strategy=True):
    result = synthesize(bit_blast(game), strategy=strategy)
    if strategy:
        assert result.verified is True
    return result.realizable


def parse(text: str, **kwargs):
    return read_spc(text, **kwargs)


# ----------------------------------------------------------------------------- structure


def test_declarations_and_sections():
    g = parse("ENV: x r.1 [0,3];\nSYS: y [0,0] z;\nENVINIT: !x;\nSYSINIT: y = 0;\n"
              "ENVTRANS: [](x -> !x') & [](r.1' < 3);\nSYSTRANS: [](z' <-> x');\n"
              "ENVGOAL: []<>x;\nSYSGOAL: []<>z & []<>(r.1 >= 2);\n")
    assert g.inputs == (Variable("x", "env"), Variable("r.1", "env", Domain(0, 3)))
    assert g.outputs == (Variable("y", "sys", Domain(0, 0)), Variable("z", "sys"))
    assert g.env_init == (Not(Var("x")),)
    assert g.sys_init == (Compare("=", IntVar("y"), IntConst(0)),)
    assert g.env_safety == (Implies(Var("x"), Not(Var("x", True))),
                            Compare("<", IntVar("r.1", True), IntConst(3)))
    assert g.sys_safety == (Iff(Var("z", True), Var("x", True)),)
    assert g.env_liveness == (Var("x"),)
    assert g.sys_liveness == (Var("z"), Compare(">=", IntVar("r.1"), IntConst(2)))
    assert g.init_semantics is InitSemantics.FORALL_EXISTS


def test_sections_accumulate_and_empty_ones_mean_true():
    g = parse("SYS: a;\nSYS: b;\nSYSTRANS: [](a');\nSYSTRANS:;\nSYSTRANS: [](b');\n"
              "SYSGOAL:;\nENVGOAL:;\n# a comment\n")
    assert [v.name for v in g.outputs] == ["a", "b"]
    assert g.sys_safety == (Var("a", True), Var("b", True))
    assert g.sys_liveness == () and g.env_liveness == () and g.env_init == ()


@pytest.mark.parametrize("text, expected", [
    # & and | share one level and associate to the left
    ("a | b & c", And((Or((Var("a"), Var("b"))), Var("c")))),
    ("a & b | c", Or((And((Var("a"), Var("b"))), Var("c")))),
    ("!a & b", And((Not(Var("a")), Var("b")))),
    ("!a -> b", Implies(Not(Var("a")), Var("b"))),
    ("a -> b -> c", Implies(Implies(Var("a"), Var("b")), Var("c"))),
    ("a <-> b -> c", Iff(Var("a"), Implies(Var("b"), Var("c")))),
    ("a -> b <-> c", Iff(Implies(Var("a"), Var("b")), Var("c"))),
    ("a & b -> c | a", Implies(And((Var("a"), Var("b"))), Or((Var("c"), Var("a"))))),
    ("!(a | b) & True", And((Not(Or((Var("a"), Var("b")))), Const(True)))),
    ("False | a", Or((Const(False), Var("a")))),
])
def test_gr1c_precedence(text, expected):
    g = parse(f"SYS: a b c;\nSYSINIT: {text};\n")
    assert g.sys_init == (expected,)


def test_a_conjunct_runs_to_the_next_and_always():
    g = parse("SYS: a b c;\nSYSTRANS: [] a -> b' & [] c' | a\n & [](b);\n")
    assert g.sys_safety == (Implies(Var("a"), Var("b", True)), Or((Var("c", True), Var("a"))),
                            Var("b"))


def test_precedence_decides_an_answer():
    """precedence.spc is unrealizable as gr1c reads it (C's precedence would make it realizable)."""
    game = read_game_file(DATA / "precedence.spc")
    assert answer(game, strategy=False) is False
    c_reading = parse("ENV: a;\nSYS: b c;\nENVGOAL: []<>a;\nSYSTRANS: [](a' | (b' & c'));\n"
                      "SYSGOAL: []<>!c;\n")
    assert answer(c_reading) is True


@pytest.mark.parametrize("path", SPC_FILES, ids=lambda p: p.stem)
def test_gr1c_files_read(path):
    game = read_game_file(path)
    assert game.meta["format"] == "spc" and game.name == path.stem
    assert game.variables


# ----------------------------------------------------------------------------- answers


@pytest.mark.parametrize("name", sorted(SLUGS_ANSWERS))
def test_answers_agree_with_slugs(name):
    default, robotics = SLUGS_ANSWERS[name]
    game = read_spc(DATA / f"{name}.spc")
    assert answer(game) is default
    assert answer(game.with_semantics(InitSemantics.ROBOTICS), strategy=False) is robotics
    all_init = read_spc(DATA / f"{name}.spc", init="ALL_INIT")
    assert all_init.init_semantics is InitSemantics.ROBOTICS
    assert answer(all_init, strategy=False) is robotics


@pytest.mark.parametrize("name", sorted(GR1C_ANSWERS))
def test_answers_agree_with_gr1c_tests(name):
    default, all_init = GR1C_ANSWERS[name]
    if default is not None:
        assert answer(read_spc(DATA / f"{name}.spc")) is default
    if all_init is not None:
        assert answer(read_spc(DATA / f"{name}.spc", init="ALL_INIT")) is all_init


def test_one_side_init():
    with_env = "ENV: x;\nSYS: y;\nENVINIT: x & !y;\nSYSTRANS: [](y' <-> !y);\nSYSGOAL: []<>y;\n"
    g = parse(with_env, init="ONE_SIDE_INIT")
    assert g.init_semantics is InitSemantics.ROBOTICS and g.env_init == ()
    assert g.sys_init == (And((Var("x"), Not(Var("y")))),)
    assert answer(g) is True
    with pytest.raises(UnsupportedError, match="ONE_SIDE_INIT with a nonempty SYSINIT") as err:
        parse("ENV: x;\nSYS: y;\nSYSINIT: y;\n", init="ONE_SIDE_INIT")
    assert (err.value.line, err.value.column) == (3, 1)
    with pytest.raises(SpecError, match="only one of ENVINIT and SYSINIT"):
        parse("ENV: x;\nSYS: y;\nENVINIT: x;\nSYSINIT: y;\n", init="ONE_SIDE_INIT")
    with pytest.raises(SpecError, match="unknown gr1c interpretation"):
        parse("SYS: y;\n", init="SOME_INIT")


@pytest.mark.parametrize("name", sorted(SMALL_EXAMPLES), ids=str)
def test_generated_examples_answer_as_slugs(name):
    game = read_spc(EXAMPLES / f"{name}.spc")
    assert answer(game) is EXAMPLE_ANSWERS[name]


@pytest.mark.parametrize("name", [pytest.param(n, marks=pytest.mark.slow) if n in LARGE_EXAMPLES
                                  else n for n in sorted(EXAMPLE_ANSWERS)])
def test_generated_examples_realizability(name):
    assert answer(read_spc(EXAMPLES / f"{name}.spc"), strategy=False) is EXAMPLE_ANSWERS[name]


def _slugs() -> str | None:
    named = os.environ.get("SLUGS")
    return shutil.which(named) if named else None


@pytest.mark.skipif(_slugs() is None, reason="slugs not available: set SLUGS to its binary "
                    "(and SLUGS_COMPILER to its structuredslugs translator for that route too)")
@pytest.mark.parametrize("name", sorted(SLUGS_ANSWERS))
def test_slugs_gives_the_recorded_answers(name, tmp_path):
    slugsin = tmp_path / f"{name}.slugsin"
    assert main(["export", str(DATA / f"{name}.spc"), "--format", "slugsin",
                 "-o", str(slugsin)]) == 0
    verdicts = []
    for extra in ([], ["--sysInitRoboticsSemantics"]):
        proc = subprocess.run([_slugs(), "--fixedPointRecycling", *extra, str(slugsin)],
                              capture_output=True, text=True, timeout=120, check=False)
        if "Specification is realizable" in proc.stderr:
            verdicts.append(True)
        elif "Specification is unrealizable" in proc.stderr:
            verdicts.append(False)
        else:
            pytest.fail(f"slugs gave no verdict: {proc.stderr[-500:]}")
    assert tuple(verdicts) == SLUGS_ANSWERS[name]
    compiler = os.environ.get("SLUGS_COMPILER")
    if compiler:  # the finite-domain route too: mrsynth's structuredslugs, slugs' translator
        structured = tmp_path / f"{name}.structuredslugs"
        assert main(["export", str(DATA / f"{name}.spc"), "-o", str(structured)]) == 0
        compiled = subprocess.run([sys.executable, compiler, str(structured)],
                                  capture_output=True, text=True, timeout=120, check=True)
        translated = tmp_path / f"{name}.translated.slugsin"
        translated.write_text(compiled.stdout)
        proc = subprocess.run([_slugs(), "--fixedPointRecycling", str(translated)],
                              capture_output=True, text=True, timeout=120, check=False)
        assert ("Specification is realizable" in proc.stderr) is SLUGS_ANSWERS[name][0]
        assert "RESULT: Specification is" in proc.stderr


# ----------------------------------------------------------------------------- bad input


@pytest.mark.parametrize("name, error, line, column", [
    ("duplicate_crossvars", SpecError, 2, 8),
    ("duplicate_envvars", SpecError, 1, 8),
    ("invalidvarnames", FormulaSyntaxError, 1, 9),
    ("trivial_dupeinit", SpecError, 5, 1),
    ("trivial_novars", SpecError, 1, 1),
    ("trivial_trans", FormulaSyntaxError, 5, 10),
    ("trivial_trans3", TemporalFormError, 5, 13),
    ("trivialnb_lowerbound", SpecError, 1, 9),
    ("reach_2var", UnsupportedError, 12, 9),
])
def test_gr1c_flawed_specs_are_rejected_where_gr1c_rejects_them(name, error, line, column):
    path = DATA / "flawed" / f"{name}.spc"
    with pytest.raises(error) as err:
        read_game_file(path)
    assert (err.value.file, err.value.line, err.value.column) == (str(path), line, column)


@pytest.mark.parametrize("text, error, line, column, words", [
    ("ENV: x;\nSYS: y;\nSYSINIT: x & ;\n", FormulaSyntaxError, 3, 14, "unexpected ';'"),
    ("ENV: x;\nSYS: y;\nSYSINIT: x $ y;\n", FormulaSyntaxError, 3, 12, "unexpected character"),
    ("ENV: x;\nSYS: y;\nSYSINIT: y", FormulaSyntaxError, 3, 11, "end of the file"),
    ("ENV: x;\nSYS: y;\nSYSGOAL: []<>z;\n", UnknownNameError, 3, 14, "unknown variable 'z'"),
    ("ENV: x;\nSYS: y;\nSYSGOAL: []<> y';\n", TemporalFormError, 3, 15, "y' is not allowed"),
    ("ENV: x;\nSYS: y;\nENVINIT: x';\n", TemporalFormError, 3, 10, "ENVINIT"),
    ("ENV: x [0,2];\nSYS: y;\nSYSTRANS: [](x -> y);\n", SpecError, 3, 14,
     "integer variable 'x' used as a Boolean in SYSTRANS"),
    ("ENV: x;\nSYS: y;\nSYSTRANS: [](x = 1);\n", SpecError, 3, 14, "Boolean variable 'x'"),
    ("ENV: x;\nSYS: y;\nENVTRANS: [](y');\n", TemporalFormError, 3, 14, "ENVTRANS"),
    ("ENV: x;\nSYS: y;\nSYSINIT: x & y;\n", TemporalFormError, 3, 10, "not a SYS variable"),
    ("ENV: x;\nSYS: y;\nENVINIT: y;\n", TemporalFormError, 3, 10, "not an ENV variable"),
    ("ENV: x;\nSYS: y;\nSYSINIT: []y;\n", UnsupportedError, 3, 10, "temporal operator []"),
    ("ENV: x;\nSYS: y;\nSYSTRANS: [](x)\n& []<>y;\n", FormulaSyntaxError, 4, 1,
     "unexpected '& []<>'"),
    ("ENV: x;\nSYS: y;\nSYSGOAL: <>y;\n", UnsupportedError, 3, 10, "reachability"),
    ("SYS: y;\nSYSINIT: y;\nSYSINIT: !y;\n", SpecError, 3, 1, "SYSINIT appears twice"),
])
def test_errors_are_located(text, error, line, column, words):
    with pytest.raises(error, match=None) as err:
        read_spc(text, filename="f.spc")
    assert words in err.value.message
    assert (err.value.file, err.value.line, err.value.column) == ("f.spc", line, column)


def test_all_init_takes_any_variable_in_either_initial_condition():
    g = read_spc("ENV: x;\nSYS: y;\nENVINIT: x | y;\nSYSINIT: x -> y;\n", init="ALL_INIT")
    assert g.env_init == () and len(g.sys_init) == 2


# ----------------------------------------------------------------------------- command line


def test_cli_synth_explain_export(tmp_path, capsys):
    assert main(["synth", str(DATA / "trivial_partwin.spc")]) == 10
    assert main(["synth", "--robotics-semantics", str(DATA / "trivial_partwin.spc")]) == 20
    capsys.readouterr()
    assert main(["explain", str(DATA / "trivial_un.spc")]) == 20
    out = capsys.readouterr().out
    assert f"{DATA / 'trivial_un.spc'}:9 sys_safety: x' -> !y'" in out
    target = tmp_path / "free_counter.structuredslugs"
    assert main(["export", str(DATA / "free_counter.spc"), "-o", str(target)]) == 0
    back = read_game_file(target)
    assert back.outputs == read_spc(DATA / "free_counter.spc").outputs
    assert answer(back) is True


def test_cli_reports_a_bad_file_in_one_line(tmp_path, capsys):
    bad = tmp_path / "bad.spc"
    bad.write_text("ENV: x;\nSYS: y;\nSYSTRANS: [](x -> z');\n")
    assert main(["synth", str(bad)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"{bad}:3:19: unknown variable 'z'") and "\n" not in err
