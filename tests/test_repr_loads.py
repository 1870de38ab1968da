"""One-line repr and HTML tables of tasks, games and results; mrsynth.load from a path, text or a
dict, and mrsynth.loads."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

import mrsynth
from mrsynth.errors import MrsynthError, SpecError
from mrsynth.task.taskfile import load_task

ROOT = Path(__file__).resolve().parents[1]
EX2 = ROOT / "examples" / "example2.yaml"


@pytest.fixture(scope="module")
def result():
    return mrsynth.synthesize(EX2, "explicit")


def test_reprs_are_one_short_line(result):
    task = load_task(EX2)
    texts = {
        "task": repr(task),
        "bitgame": repr(result.game),
        "game": repr(result.game.source),
        "bits": repr(result.game.game),
        "result": repr(result),
    }
    for what, text in texts.items():
        assert "\n" not in text and len(text) < 200, (what, text)
    assert texts["task"] == ("Task('example2': 2 robots (robot1, robot2), 6 regions; "
                             "sys_safety 2, sys_liveness 1)")
    assert texts["bitgame"] == ("BitGame('example2', interleaved, binary regions: 2 robots, "
                                "6 regions, 5 variables, 13 state bits (7 env, 6 sys), goals "
                                "2 env, 1 sys)")
    assert texts["game"].startswith("Game('example2', interleaved: 2 robots, 6 regions; 5 ")
    assert texts["result"].startswith("Result(REALIZABLE, 'example2', solver explicit, "
                                      "strategy of 14 nodes, verified, ")


def test_html_tables(result):
    task = load_task(EX2)
    for obj, caption in ((task, "Task &#x27;example2&#x27;"), (result.game, "BitGame"),
                         (result.game.source, "Game"), (result, "Result: REALIZABLE")):
        html = obj._repr_html_()
        assert html.startswith("<table><caption>") and html.endswith("</table>")
        assert caption in html and "<tr>" in html
    assert "robot1.glass&#x27; -&gt; robot1.heading(r2)&#x27;" in task._repr_html_()
    assert "14 nodes" in result._repr_html_()


def test_load_from_a_path_text_or_dict_gives_the_same_game():
    text = EX2.read_text()
    by_path = mrsynth.load(EX2)
    for game in (mrsynth.loads(text), mrsynth.load(text), mrsynth.load(yaml.safe_load(text)),
                 mrsynth.loads(text, motion="interleaved")):
        assert game.game == by_path.game and game.source == by_path.source
    other = mrsynth.loads(text, motion="one-at-a-time")
    assert other.source.meta["motion"] == "one-at-a-time"
    assert mrsynth.synthesize(mrsynth.loads(text), "explicit").realizable


def test_loads_errors_have_line_and_column():
    with pytest.raises(SpecError) as info:
        mrsynth.loads("workspace: {grid: {rows: 1, cols: 2}}\n"
                      "robots: [{name: robot1, start: r1}]\n"
                      "sys_liveness:\n  - robot1.in(r9)\n")
    assert (info.value.file, info.value.line, info.value.column) == ("<text>", 4, 5)
    with pytest.raises(SpecError, match="unknown start region") as info:
        mrsynth.load({"workspace": {"grid": {"rows": 1, "cols": 2}},
                      "robots": [{"name": "robot1", "start": "r7"}]})
    assert info.value.file == "<dict>" and info.value.line is not None


def test_load_refuses_what_is_neither_path_text_nor_dict():
    with pytest.raises(MrsynthError, match="load takes a path"):
        mrsynth.load(42)
    with pytest.raises(MrsynthError, match="loads takes"):
        mrsynth.loads(EX2)


def test_loads_is_a_public_name():
    assert "loads" in mrsynth.__all__ and mrsynth.loads.__module__ == "mrsynth.synthesis.games"
