"""Start-up: the command line loads only what the command it runs needs."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from mrsynth.cli import app, options

DATA = Path(__file__).parent / "data" / "slugs"


def _modules_after(*argv: str) -> set[str]:
    """The modules loaded by ``mrsynth ARGV`` in a fresh interpreter."""
    code = ("import json, sys\n"
            "from mrsynth.cli import main\n"
            "try:\n"
            f"    main({list(argv)!r})\n"
            "except SystemExit:\n"
            "    pass\n"
            "sys.stderr.write('MODULES' + json.dumps(sorted(sys.modules)))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env=dict(os.environ), check=False)
    return set(json.loads(out.stderr.rsplit("MODULES", 1)[1]))


def test_help_imports_no_subcommand():
    loaded = _modules_after("--help")
    assert not {"mrsynth.cli." + name.replace("-", "_") for name in app.COMMANDS} & loaded
    assert not {"mrsynth.api", "numpy", "networkx", "dd", "lark", "yaml"} & loaded


def test_synth_of_a_small_slugs_file_loads_neither_dd_nor_the_other_commands():
    loaded = _modules_after("synth", str(DATA / "copy.slugsin"))
    assert "mrsynth.cli.synth" in loaded
    # pysat stays: synth's warnings (an unsatisfiable env_init, ...) are SAT questions
    assert not {"dd", "dd.cudd", "z3", "matplotlib", "pymunk", "dask"} & loaded
    assert not {"mrsynth.cli." + name.replace("-", "_") for name in app.COMMANDS if name != "synth"} & loaded


#: packages and modules ``mrsynth synth`` (fixpoint synthesis, not --bounded) never needs
NOT_FOR_SYNTH = ("mrsynth.api", "mrsynth.comparison", "mrsynth.bounded", "mrsynth.sim",
                 "mrsynth.pictures", "mrsynth.play", "mrsynth.explanation.report",
                 "mrsynth.explanation.repair", "mrsynth.explanation.story",
                 "mrsynth.controller.python_code", "matplotlib", "PIL", "dask", "z3", "pymunk")


def _under(loaded: set[str], names) -> set[str]:
    return {m for m in loaded for n in names if m == n or m.startswith(n + ".")}


def test_synth_imports_only_what_synthesis_needs():
    """``synth`` reads the file, solves, checks and warns: the rest of the API stays unloaded
    (:mod:`mrsynth.synthesis` holds what it needs, :mod:`mrsynth.api` the rest)."""
    loaded = _modules_after("synth", str(DATA / "copy.slugsin"))
    assert {"mrsynth.synthesis.result", "mrsynth.verifier", "mrsynth.explanation.checks"} <= loaded
    assert _under(loaded, NOT_FOR_SYNTH) == set()


def test_bounded_synthesis_is_looked_up_when_asked_for():
    loaded = _modules_after("synth", str(DATA / "copy.slugsin"), "--bounded")
    assert "mrsynth.bounded" in loaded and "mrsynth.api" not in loaded


@pytest.mark.parametrize("name", list(app.COMMANDS))
def test_each_command_has_the_summary_of_its_module(name, capsys):
    """The line ``mrsynth --help`` lists is the one the module's own parser carries."""
    parser = app.build_parser([name])
    sub = next(a for a in parser._actions if a.dest == "command")
    listed = {c.dest: c.help for c in sub._choices_actions}
    assert listed[name] == app.COMMANDS[name]


def test_command_named():
    assert app.command_named(["-v", "synth", "x.yaml"]) == "synth"
    assert app.command_named(["--help"]) is None
    assert app.command_named(["nonsense"]) is None
    assert app.EXIT_ERROR == options.EXIT_ERROR


def test_an_unrealizable_answer_loads_no_sat_solver():
    """pysat is for synth's warnings on realizable answers: an unrealizable one never loads it."""
    loaded = _modules_after("synth", "--realizability", str(DATA / "add_exact.structuredslugs"))
    assert "mrsynth.cli.synth" in loaded
    assert not _under(loaded, ("pysat",))
