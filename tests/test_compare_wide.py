"""The crowded-corridor family (mrsynth.comparison.wide) and its experiment script."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest

from mrsynth.comparison.wide import crowd, starts, write_crowd
from mrsynth.errors import SpecError
from mrsynth.game.bits import bit_blast
from mrsynth.spec.loading import LoadOptions, load_bitgame
from mrsynth.solvers.synthesis import synthesize
from mrsynth.verifier import verify

EXPERIMENTS = Path(__file__).resolve().parent.parent / "experiments"


@pytest.mark.parametrize("fair, realizable", [(True, True), (False, False)])
def test_small_crowd_same_answer_on_every_back_end(fair, realizable):
    """Two people in a ring of four cells: the robot wins exactly when the people leave the cell
    ahead of it free infinitely often; every back end says so, every controller verifies."""
    bitgame = bit_blast(crowd(2, 4, fair=fair), "binary")
    for solver in ("explicit", "pysat", "z3", "bdd"):
        result = synthesize(bitgame, solver, strategy=solver != "z3",
                            counterstrategy=solver != "z3")
        assert result.realizable is realizable, solver
        controller = result.strategy if realizable else result.counterstrategy
        if solver != "z3":
            assert verify(bitgame, controller).ok, solver


def test_written_game_reads_back_the_same(tmp_path):
    path = write_crowd(2, 4, tmp_path, fair=False)
    assert path.name == "crowd-2p-4-unfair.structuredslugs"
    assert "p1' != p2'" in path.read_text()
    again = load_bitgame(path, LoadOptions(region_encoding="binary"))
    direct = bit_blast(crowd(2, 4, fair=False), "binary")
    assert again.state_bits == direct.state_bits
    assert synthesize(again, "explicit", strategy=False).realizable is False
    before = path.stat().st_mtime_ns
    write_crowd(2, 4, tmp_path, fair=False)
    assert path.stat().st_mtime_ns == before  # unchanged text is not rewritten


def test_people_start_apart_and_away_from_the_robot():
    for people, cells in ((1, 3), (3, 8), (7, 8), (6, 16)):
        where = starts(people, cells)
        assert len(set(where)) == people and 0 not in where
    with pytest.raises(SpecError):
        crowd(8, 8)
    with pytest.raises(SpecError):
        crowd(1, 2)


def _script(name: str):
    if str(EXPERIMENTS) not in sys.path:
        sys.path.insert(0, str(EXPERIMENTS))
    spec = importlib.util.spec_from_file_location(f"experiment_{name}", EXPERIMENTS / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


def test_wide_inputs_smallest(tmp_path):
    mod = _script("wide_inputs")
    code = mod.main(["--cells", "4", "--max-people", "1", "--solvers", "pysat", "bdd",
                     "--repeats", "2", "--timeout", "60", "--out", str(tmp_path),
                     "--no-progress", "--workers", "0"])
    assert code == 0
    text = (tmp_path / "wide_inputs.md").read_text()
    assert "| crowd-1p-4 | 4 | 1 | 4 | REALIZABLE |" in text
    assert "pysat/bdd" in text
    assert (tmp_path / "wide_inputs" / "crowd-1p-4.structuredslugs").exists()
    # the table comes back from the CSV alone
    (tmp_path / "wide_inputs.md").write_text(text.replace("REALIZABLE", "?"))
    assert mod.main(["--rerender", "--out", str(tmp_path)]) == 0
    again = (tmp_path / "wide_inputs.md").read_text()
    assert "| crowd-1p-4 | 4 | 1 | 4 | REALIZABLE |" in again and "Re-rendered from" in again
