"""The Python interface: the README's example, controllers through networkx, options recorded in
strategy files, the whole-run timeout and the status line."""

from __future__ import annotations

import doctest
import io
import json
import logging
from pathlib import Path

import networkx as nx
import pytest

import mrsynth
from mrsynth.cli import main
from mrsynth.game.words import Words
from mrsynth.errors import OptionsConflictError, StrategyError, SynthesisTimeout
from mrsynth.solvers.progress import Monitor, Progress
from mrsynth.cli.statusline import StatusLine

ROOT = Path(__file__).resolve().parent.parent
EX1 = str(ROOT / "examples" / "example1.yaml")
EX2 = str(ROOT / "examples" / "example2.yaml")
PATROL = str(ROOT / "examples" / "patrol_3x3.yaml")


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


@pytest.fixture(scope="module")
def ex2():
    """Example 2, interleaved: game and result (explicit back end)."""
    return mrsynth.synthesize(EX2, "explicit")


@pytest.fixture(scope="module")
def ex2_counter():
    return mrsynth.synthesize(EX2, "explicit", motion="one-at-a-time")


def readme_example() -> str:
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    marker = "<!-- python-example -->\n```python\n"
    assert marker in text, "the README lost its Python example"
    return text.split(marker, 1)[1].split("\n```", 1)[0]


def _files(root: Path) -> set[Path]:
    return {p for p in root.rglob("*") if ".git" not in p.parts and "__pycache__" not in p.parts
            and ".pytest_cache" not in p.parts and ".hypothesis" not in p.parts}


def test_readme_example_runs_verbatim_and_leaves_no_file(monkeypatch, capsys):
    monkeypatch.chdir(ROOT)   # as the README says: from the repository's top directory
    before = _files(ROOT)
    exec(compile(readme_example(), "README.md", "exec"), {"__name__": "__readme__"})
    out = capsys.readouterr().out.splitlines()
    assert out[0].startswith("BitGame('example2', one-at-a-time, binary regions: 2 robots, 6 ")
    assert out[1] == "UNREALIZABLE counterstrategy True"
    assert out[2] == "livelock ['one robot at a time', 'line 28', 'line 29', 'line 32']"
    assert out[3].startswith("env_safety: ")
    assert out[4].startswith("REALIZABLE 14 nodes;")
    assert "'robot1.in': 'r1'" in out[5] and "'robot1.heading':" in out[5]
    assert out[-1] == "True"
    assert _files(ROOT) - before == set()


def test_public_names():
    for name in mrsynth.__all__:
        assert hasattr(mrsynth, name), name
    # the functions keep their names once the packages behind them are imported
    import importlib

    from mrsynth.solvers import DEFAULT_SOLVER

    importlib.import_module("mrsynth.verifier")
    importlib.import_module("mrsynth.comparison.runner")
    assert callable(mrsynth.verify) and callable(mrsynth.compare)
    # ... and stay the modules, so that dotted paths reach inside them
    from mrsynth.verifier import format_report  # noqa: F401

    assert mrsynth.comparison.runner.run_all is importlib.import_module(
        "mrsynth.comparison.runner").run_all
    assert mrsynth.DEFAULT_SOLVER == DEFAULT_SOLVER


def test_doctests():
    import mrsynth.controller.graph
    import mrsynth.solvers.progress

    for module in (mrsynth.controller.graph, mrsynth.solvers.progress):
        assert doctest.testmod(module).failed == 0


def test_result_fields(ex2):
    assert ex2.realizable and ex2.answer == "REALIZABLE" and ex2.verified is True
    assert ex2.strategy is ex2.controller and ex2.counterstrategy is None
    assert ex2.size["bits"] == 13 and set(ex2.timings) >= {"load", "solve", "verify", "total"}
    assert ex2.report.ok


# ---------------------------------------------------------------------------- networkx


@pytest.mark.parametrize("which", ["ex2", "ex2_counter"])
def test_networkx_round_trip_and_verifier_takes_both(request, which):
    result = request.getfixturevalue(which)
    graph = mrsynth.to_networkx(result.controller)
    assert isinstance(graph, nx.DiGraph) and graph.number_of_nodes() == len(result.controller)
    some = next(iter(graph.nodes))
    words = Words(result.game)
    # the task's names (robot1.in, robot1.heading, robot1.glass), never the game's variables
    assert set(graph.nodes[some]["inputs"]) == {words.name(v.name)
                                                for v in result.game.source.inputs}
    assert set(graph.nodes[some]["outputs"]) == {words.name(v.name)
                                                 for v in result.game.source.outputs}
    assert set(graph.nodes[some]["bits"]) == set(result.game.state_bits)
    regions = set(result.game.source.meta["regions"])
    for name, value in {**graph.nodes[some]["inputs"], **graph.nodes[some]["outputs"]}.items():
        assert name.split(".")[0] in result.game.source.meta["robots"]
        if name.endswith((".in", ".heading")):
            assert value in regions
    for a, b, d in graph.edges(data=True):
        assert d["move"] == graph.nodes[b]["inputs"]
    back = mrsynth.from_networkx(graph, result.game)
    assert back == result.controller
    assert mrsynth.verify(result.game, graph).ok and mrsynth.verify(result.game, back).ok
    from mrsynth.verifier import verify

    assert verify(result.game, graph).ok


def test_graph_by_variable_names_is_rebuilt(ex2):
    graph = ex2.to_networkx()
    for _, d in graph.nodes(data=True):
        del d["state"]
    assert mrsynth.from_networkx(graph, ex2.game) == ex2.controller   # from the bits by name
    for _, d in graph.nodes(data=True):
        del d["bits"]
    assert mrsynth.from_networkx(graph, ex2.game) == ex2.controller   # from the task's names
    with pytest.raises(StrategyError, match="has no state"):
        mrsynth.from_networkx(graph)


def test_verifier_rejects_a_tampered_graph(ex2):
    graph = ex2.to_networkx()
    for _, d in graph.nodes(data=True):
        del d["state"], d["bits"]
        if d["outputs"]["robot1.heading"] == "r2":  # robot 1 heading for r2 meets glass
            d["outputs"]["robot1.heading"] = "r1"
    report = mrsynth.verify(ex2.game, graph)
    assert not report.ok and report.problems


def test_from_networkx_rejects_other_node_ids(ex2):
    graph = nx.relabel_nodes(ex2.to_networkx(), lambda n: f"n{n}")
    with pytest.raises(StrategyError, match="integer ids"):
        mrsynth.from_networkx(graph)


# ---------------------------------------------------------------------------- options on file


def test_strategy_file_records_options(capsys, tmp_path):
    target = tmp_path / "s.json"
    code, _, _ = run(capsys, "synth", EX2, "--solver", "explicit", "--region-encoding", "onehot",
                     "--fairness", "per-region", "-o", str(target))
    assert code == 10
    meta = json.loads(target.read_text())["mrsynth"]["meta"]
    assert meta["options"] == {"motion": "interleaved", "region_encoding": "onehot",
                               "fairness": "per-region", "at_most_one_completion": True,
                               "init_semantics": "forall-exists"}
    assert meta["spec_sha256"] == mrsynth.spec.loading.file_sha256(EX2)
    code, out, err = run(capsys, "verify", EX2, str(target))
    assert (code, out.splitlines()[0], err) == (0, "VERIFIED", "")
    code, out, _ = run(capsys, "verify", EX2, str(target), "--region-encoding", "onehot")
    assert code == 0  # a flag that agrees with the file is fine
    code, out, _ = run(capsys, "simulate", EX2, "--strategy", str(target), "--steps", "10")
    assert code == 0
    png = tmp_path / "c.png"
    code, out, _ = run(capsys, "show", EX2, str(target), "--png", str(png))
    assert code == 0 and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("flags,words", [
    (["--region-encoding", "binary"], "--region-encoding onehot; --region-encoding binary"),
    (["--encoding", "one-at-a-time"], "--encoding interleaved; --encoding one-at-a-time"),
    (["--allow-simultaneous-completion"], "at most one completion per step; "
                                          "--allow-simultaneous-completion contradicts"),
    (["--robotics-semantics"], "contradicts"),
])
@pytest.mark.parametrize("command", ["verify", "show", "simulate"])
def test_contradicting_flag_is_an_error(capsys, tmp_path, flags, words, command):
    target = tmp_path / "s.json"
    assert run(capsys, "synth", EX2, "--solver", "explicit", "--region-encoding", "onehot",
               "-o", str(target))[0] == 10
    argv = {"verify": ["verify", EX2, str(target)],
            "show": ["show", EX2, str(target), "--png", str(tmp_path / "x.png")],
            "simulate": ["simulate", EX2, "--strategy", str(target)]}[command]
    code, out, err = run(capsys, *argv, *flags)
    assert code == 2 and out == ""
    assert err.startswith(f"mrsynth: error: {target} was made with ") and err.count("\n") == 1
    assert words in err
    assert not (tmp_path / "x.png").exists()


def test_file_without_record_works_as_before(capsys, tmp_path):
    """A strategy made by slugs has no ``mrsynth`` key: the flags say how to build the game."""
    target = tmp_path / "s.json"
    run(capsys, "synth", EX2, "--solver", "explicit", "--region-encoding", "onehot",
        "-o", str(target))
    data = json.loads(target.read_text())
    del data["mrsynth"]
    target.write_text(json.dumps(data))
    code, out, _ = run(capsys, "verify", EX2, str(target), "--region-encoding", "onehot")
    assert code == 0, out
    code, _, err = run(capsys, "verify", EX2, str(target))
    assert code == 2 and "not the game's bits" in err


def test_changed_spec_is_warned_about(capsys, tmp_path, caplog):
    spec = tmp_path / "ex2.yaml"
    spec.write_text(Path(EX2).read_text())
    target = tmp_path / "s.json"
    run(capsys, "synth", str(spec), "--solver", "explicit", "-o", str(target))
    spec.write_text(Path(EX2).read_text() + "\n# edited\n")
    with caplog.at_level(logging.WARNING, logger="mrsynth.spec.provenance"):
        code, _, _ = run(capsys, "verify", str(spec), str(target))
    assert code == 0 and "a file with different contents" in caplog.text


def test_merge_rules():
    from mrsynth.spec.provenance import merge

    recorded = {"region_encoding": "onehot", "motion": "interleaved"}
    assert merge({}, recorded).region_encoding == "onehot"
    assert merge({"fairness": "per-region"}, recorded).fairness == "per-region"
    with pytest.raises(OptionsConflictError):
        merge({"region_encoding": "binary"}, recorded)
    assert merge({}, None) == mrsynth.spec.loading.LoadOptions()


@pytest.mark.slow
def test_done_when_example1_onehot(capsys, tmp_path):
    """`synth examples/example1.yaml --region-encoding onehot -o s.json; verify ... s.json`
    (the default back end; about 30 s)."""
    target = tmp_path / "s.json"
    assert run(capsys, "synth", EX1, "--region-encoding", "onehot", "-o", str(target))[0] == 10
    code, out, _ = run(capsys, "verify", EX1, str(target))
    assert code == 0 and out.startswith("VERIFIED")


# ---------------------------------------------------------------------------- timeout


def test_timeout_on_a_longer_solve(capsys, tmp_path):
    """patrol_3x3 takes seconds with pysat; half a second is not enough."""
    target = tmp_path / "s.json"
    code, out, err = run(capsys, "synth", PATROL, "--solver", "pysat", "--timeout", "0.5",
                         "-o", str(target))
    assert code == 124 and out == "" and not target.exists()
    assert err.count("\n") == 1
    assert err.startswith("mrsynth: timeout: out of time after ")
    assert "(limit 0.5 s) in winning region: Z iteration 1, goal " in err


def test_timeout_in_the_api_says_where():
    ticks = iter(range(10_000))
    monitor_clock = lambda: float(next(ticks))  # noqa: E731 - one second per check
    game = mrsynth.load(EX2)
    with pytest.raises(SynthesisTimeout) as info:
        mrsynth.solvers.synthesize(game, "explicit",
                                   monitor=Monitor(timeout=5, clock=monitor_clock))
    assert info.value.progress.stage == "fixpoint" and info.value.limit == 5
    assert "Z iteration 1" in str(info.value)


def test_progress_reaches_extraction():
    seen = []
    mrsynth.synthesize(EX2, "explicit", on_progress=lambda p: seen.append(p.stage))
    assert {"load", "fixpoint", "strategy", "verify"} <= set(seen)
    seen.clear()
    mrsynth.synthesize(EX2, "explicit", motion="one-at-a-time",
                       on_progress=lambda p: seen.append(p.stage))
    assert {"env_fixpoint", "counterstrategy"} <= set(seen)


def test_bounded_keeps_its_timeout(capsys):
    code, out, _ = run(capsys, "synth", EX2, "--bounded", "--timeout", "1e-9")
    assert code == 10 and "bounded synthesis ran out of time" in out


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_status_line_on_terminals_only():
    tty = _Terminal()
    clock = iter([0.0, 1.0, 2.0, 3.0])
    status = StatusLine(tty, clock=lambda: next(clock))
    status(Progress("fixpoint", 0.5, {"z": 1}))  # before the first second: nothing
    assert tty.getvalue() == ""
    status(Progress("fixpoint", 1.5, {"z": 2, "goal": 0, "rank": 3}))
    assert "winning region: Z iteration 2, goal 0, rank 3" in tty.getvalue()
    status.close()
    assert tty.getvalue().endswith("\r\x1b[K")
    plain = io.StringIO()
    quiet = StatusLine(plain)
    quiet(Progress("fixpoint", 5.0, {"z": 2}))
    assert plain.getvalue() == ""
    disabled = _Terminal()
    StatusLine(disabled, enabled=False)(Progress("fixpoint", 5.0, {"z": 2}))
    assert disabled.getvalue() == ""


# ---------------------------------------------------------------------------- pictures


@pytest.mark.parametrize("example", sorted(p.name for p in (ROOT / "examples").glob("*.yaml")))
def test_show_workspace_of_every_example(capsys, tmp_path, example):
    png = tmp_path / "w.png"
    code, out, _ = run(capsys, "show", str(ROOT / "examples" / example), "--png", str(png))
    assert code == 0 and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_workspace_marks_goals_and_starts():
    from mrsynth.pictures.workspace import goal_places
    from mrsynth.task.taskfile import load_task

    task = load_task(EX1)
    assert goal_places(task) == [(1, "robot1", "r4"), (2, "robot1", "r2"), (3, "robot1", "r4"),
                                 (4, "robot2", "r1")]


def test_controller_dot_and_labels(ex2, tmp_path):
    from mrsynth.pictures.controller import controller_dot

    dot = controller_dot(ex2.controller, ex2.game)
    assert dot.startswith('digraph "controller" {') and dot.rstrip().endswith("}")
    assert dot.count(" -> ") == sum(len(n.successors) for n in ex2.controller.nodes.values())
    assert "robot1 r1>r2 [glass]" in dot and "robot2@r5" in dot and "penwidth=3" in dot


def test_repr_png(ex2, ex2_counter):
    from mrsynth.pictures.controller import controller_png

    for obj in (ex2, ex2_counter):
        assert obj._repr_png_()[:8] == b"\x89PNG\r\n\x1a\n"
    # the controller type knows nothing of its pictures: the view draws it
    assert controller_png(ex2.controller)[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("argv,message", [
    (["show", EX2], "show needs a file to write: --png FILE"),
    (["show", EX2, "--dot", "x.dot"], "--dot writes a controller"),
    (["show", str(ROOT / "tests" / "data" / "slugs" / "add_exact.structuredslugs"), "--png",
      "x.png"], "only a task file"),
])
def test_show_rejects(capsys, argv, message):
    code, out, err = run(capsys, *argv)
    assert code == 2 and message in err and err.count("\n") == 1


# ---------------------------------------------------------------------------- simulate, compare


def test_simulate_from_python(ex2, tmp_path):
    trace = mrsynth.simulate(ex2.game, ex2.controller, steps=8, seed=3)
    again = mrsynth.simulate(ex2.game, ex2.to_networkx(), steps=8, seed=3)
    assert len(trace.steps) == len(again.steps) > 1
    assert [s.time for s in trace.steps] == [s.time for s in again.steps]
    ex2.write(tmp_path / "s.json")
    from_file = mrsynth.simulate(EX2, str(tmp_path / "s.json"), steps=8, seed=3)
    assert len(from_file.steps) == len(trace.steps)


def test_compare_from_python():
    rows = mrsynth.compare([EX2], motions=["one-at-a-time", "interleaved"],
                           solvers=["explicit"], timeout=120)
    assert [(r.encoding, r.status, r.verified) for r in rows] == [
        ("one-at-a-time", "unrealizable", True), ("interleaved", "realizable", True)]
