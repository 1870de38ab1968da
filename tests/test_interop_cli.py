"""``mrsynth export``: specifications written as slugs files from the command line."""

from __future__ import annotations

from pathlib import Path

import pytest

from mrsynth.cli import main
from mrsynth.interop import read_slugsin, read_structuredslugs
from mrsynth.spec.formats import read_game_file
from mrsynth.game.bits import bit_blast

DATA = Path(__file__).parent / "data" / "slugs"


@pytest.mark.parametrize("fmt", ["structuredslugs", "slugsin"])
def test_export_writes_a_file_that_reads_back(tmp_path, fmt):
    source = DATA / "integers.structuredslugs"
    out = tmp_path / f"out.{fmt}"
    assert main(["export", str(source), "--to", fmt, "-o", str(out)]) == 0
    game = read_game_file(source)
    back = read_game_file(out)
    if fmt == "structuredslugs":
        assert back.variables == game.variables
    else:
        assert back.variables == bit_blast(game).game.variables


def test_export_prints_to_stdout(capsys):
    assert main(["export", str(DATA / "copy.slugsin"), "--to", "slugsin"]) == 0
    text = capsys.readouterr().out
    assert read_slugsin(text).variables == read_slugsin(DATA / "copy.slugsin").variables


def test_export_of_a_task_file(tmp_path):
    examples = sorted((Path(__file__).parent.parent / "examples").glob("*.yaml"))
    if not examples:
        pytest.skip("no example task files")
    out = tmp_path / "task.structuredslugs"
    assert main(["export", str(examples[0]), "-o", str(out)]) == 0
    assert read_structuredslugs(out).variables


def test_export_reports_bad_input(tmp_path, capsys):
    bad = tmp_path / "bad.structuredslugs"
    bad.write_text("[INPUT]\na\n[ENV_INIT]\na &\n")
    assert main(["export", str(bad)]) == 2
    assert f"{bad}:4:" in capsys.readouterr().err
