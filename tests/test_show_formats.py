"""mrsynth show: the format its file name asks for, a clear refusal of other names, a helpful
message without an output, any workspace (connected or not) with its unreachable parts marked,
and the controller legend counting goals from G1."""

from __future__ import annotations

from pathlib import Path

import pytest

import mrsynth
from mrsynth.cli import main
from mrsynth.errors import MrsynthError
from mrsynth.pictures.controller import controller_dot, goal_label
from mrsynth.pictures.files import picture_format
from mrsynth.pictures.workspace import unreachable, workspace_figure
from mrsynth.task.taskfile import load_task, parse_task

ROOT = Path(__file__).resolve().parents[1]
EX1 = str(ROOT / "examples" / "example1.yaml")
EX2 = str(ROOT / "examples" / "example2.yaml")
MAGIC = {".png": b"\x89PNG\r\n\x1a\n", ".svg": b"<?xml", ".pdf": b"%PDF-"}

APART = """\
name: apart
workspace:
  regions:
    a: [[0, 0], [1, 0], [1, 1], [0, 1]]
    b: [[1, 0], [2, 0], [2, 1], [1, 1]]
    c: [[3, 0], [4, 0], [4, 1], [3, 1]]
robots:
  - {name: robot1, start: a}
  - {name: robot2, start: c}
sys_liveness:
  - robot1.in(c)
  - robot2.in(c)
"""


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


@pytest.mark.parametrize("suffix", [".png", ".svg", ".pdf"])
def test_show_writes_the_format_of_the_suffix(capsys, tmp_path, suffix):
    target = tmp_path / f"ws{suffix}"
    code, out, _ = run(capsys, "show", EX1, "--png", str(target))
    assert code == 0 and f"written to {target}" in out
    assert target.read_bytes().startswith(MAGIC[suffix])
    strategy = tmp_path / "s.json"
    assert run(capsys, "synth", EX2, "--solver", "explicit", "-o", str(strategy))[0] == 10
    picture = tmp_path / f"controller{suffix.upper()}"
    assert run(capsys, "show", EX2, str(strategy), "-o", str(picture))[0] == 0
    assert picture.read_bytes().startswith(MAGIC[suffix])


@pytest.mark.parametrize("name", ["ws.jpg", "ws", "ws.png.gif"])
def test_show_refuses_other_names_before_any_work(capsys, tmp_path, name):
    code, out, err = run(capsys, "show", EX1, "--png", str(tmp_path / name))
    assert code == 2 and out == "" and not (tmp_path / name).exists()
    assert "the supported suffixes are .png, .svg, .pdf" in err and f"--png {tmp_path / name}" \
        in err
    with pytest.raises(MrsynthError, match=r"\.jpg"):
        picture_format("x.jpg")


def test_show_without_an_output_says_what_to_give(capsys):
    code, out, err = run(capsys, "show", EX1)
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and "show needs a file to write: --png FILE" in err
    assert "--dot FILE.dot" in err and "mrsynth show --help" in err


def test_a_disconnected_workspace_is_drawn_with_its_unreachable_parts(capsys, tmp_path):
    task = parse_task(APART, "apart.yaml")
    assert task.workspace.components() == (("a", "b"), ("c",))
    assert unreachable(task) == {"robot1": ("c",), "robot2": ("a", "b")}
    fig = workspace_figure(task)
    texts = [t.get_text() for t in fig.texts] + [t.get_text() for ax in fig.axes
                                                 for t in ax.texts]
    assert "robot1 cannot reach c (the workspace is not connected)" in texts
    assert "robot2 cannot reach a, b (the workspace is not connected)" in texts
    assert "G1 unreachable" in texts and "G2" in texts
    legend = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert "no robot can reach" not in legend   # every region is someone's
    spec = tmp_path / "apart.yaml"
    spec.write_text(APART.replace("  - {name: robot2, start: c}\n", "").replace(
        "  - robot2.in(c)\n", ""))
    code, out, _ = run(capsys, "show", str(spec), "--png", str(tmp_path / "apart.png"))
    assert code == 0 and (tmp_path / "apart.png").read_bytes().startswith(MAGIC[".png"])
    fig = workspace_figure(load_task(spec))
    assert "no robot can reach" in [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    # and synthesis says the goal cannot be met, rather than refusing the workspace
    assert not mrsynth.synthesize(spec, "explicit").realizable


def test_controller_goals_are_counted_from_one(tmp_path):
    result = mrsynth.synthesize(mrsynth.loads(
        "workspace: {grid: {rows: 1, cols: 3}}\nrobots: [{name: robot1, start: r1}]\n"
        "sys_liveness: [robot1.in(r1), robot1.in(r3)]\n"), "explicit")
    goals = sorted({n.goal for n in result.controller.nodes.values()})
    dot = controller_dot(result.controller, result.game)
    assert goals[0] == 0 and "(goal G1)" in dot and "(goal G0)" not in dot
    assert f"(goal G{goals[-1] + 1})" in dot
    assert goal_label(0) == "goal G1" and goal_label(2, "counterstrategy") == "memory 2"
