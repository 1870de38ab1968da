"""experiments/frontier.py writes the patrol family's task files: the same games as
:func:`mrsynth.comparison.families.patrol`."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest

from mrsynth.comparison.specs import Spec
from mrsynth.spec.loading import LoadOptions, load_bitgame

FOLDER = Path(__file__).resolve().parents[1] / "experiments"


def _frontier():
    if str(FOLDER) not in sys.path:
        sys.path.insert(0, str(FOLDER))
    spec = importlib.util.spec_from_file_location("experiment_frontier", FOLDER / "frontier.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


@pytest.mark.parametrize("k, rows, cols", [(2, 2, 3), (3, 3, 3), (4, 3, 3)])
def test_patrol_files_are_the_family(tmp_path, k, rows, cols):
    path = tmp_path / "patrol.yaml"
    path.write_text(_frontier().patrol_yaml(k, rows, cols))
    options = LoadOptions(fairness="per-region")
    ours = load_bitgame(path, options).game
    theirs = Spec.parse(f"patrol:{k}:{rows}x{cols}").bitgame("interleaved", "binary",
                                                             options).game
    assert [v.name for v in ours.variables] == [v.name for v in theirs.variables]
    for part in ("env_init", "sys_init", "env_safety", "sys_safety", "env_liveness",
                 "sys_liveness"):
        assert getattr(ours, part) == getattr(theirs, part), part
