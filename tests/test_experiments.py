"""Smoke runs of every experiment script on its smallest instance (outputs under tmp_path)."""

from __future__ import annotations

import csv
import importlib.util
import sys
from pathlib import Path

import pytest

EXPERIMENTS = Path(__file__).resolve().parent.parent / "experiments"


def _csv(path: Path) -> list[dict[str, str]]:
    with path.open() as fh:
        return list(csv.DictReader(fh))


def _script(name: str):
    """Import ``experiments/NAME.py`` as a module (its folder on sys.path, as when run)."""
    if str(EXPERIMENTS) not in sys.path:
        sys.path.insert(0, str(EXPERIMENTS))
    spec = importlib.util.spec_from_file_location(f"experiment_{name}", EXPERIMENTS / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up while it is executed
    spec.loader.exec_module(module)
    return module


def test_readme_indexes_every_script():
    readme = (EXPERIMENTS / "README.md").read_text()
    for path in EXPERIMENTS.glob("*.py"):
        if not path.name.startswith("_"):
            assert path.name in readme, path.name


def test_realizability_table_smallest(tmp_path, capsys):
    mod = _script("realizability_table")
    code = mod.main(["--examples", "example2", "--solvers", "explicit", "--encodings",
                     "one-at-a-time", "--region-encodings", "binary", "--timeout", "60",
                     "--out", str(tmp_path), "--no-progress", "--workers", "0"])
    assert code == 0
    text = (tmp_path / "realizability.md").read_text()
    assert "| examples/example2.yaml | one-at-a-time | binary | explicit | UNREALIZABLE |" in text
    assert "Example 2 is unrealizable one robot at a time" in text
    assert "Machine:" in text and "CPUs" in text
    (row,) = _csv(tmp_path / "realizability.csv")
    assert row["status"] == "unrealizable" and row["verified"] == "True"


def test_realizability_summary_from_rows():
    from mrsynth.comparison.rows import Row

    mod = _script("realizability_table")
    rows = [Row("examples/example1.yaml", "interleaved", "binary", b, status="realizable",
                strategy_states=n, strategy_kind="strategy", verified=True)
            for b, n in (("pysat", 408), ("z3", 612))]
    text = " ".join(mod.summarize(rows))
    assert "Example 1 is realizable with interleaved motion" in text
    assert "408 to 612 states" in text and "204" in text and "2.0 to 3.0 times" in text


def test_scaling_smallest(tmp_path):
    mod = _script("scaling")
    code = mod.main(["--max-robots", "2", "--max-grid", "2x2", "--solvers", "explicit",
                     "--region-encodings", "binary", "--timeout", "60", "--out", str(tmp_path),
                     "--no-progress", "--workers", "0"])
    assert code == 0
    text = (tmp_path / "scaling.md").read_text()
    assert "| 2 | 2x2 | no | binary | explicit | 4 | 8 | 2 |" in text
    assert "interleaved takes" in text and "times the bits" in text
    assert (tmp_path / "scaling.png").read_bytes()[:4] == b"\x89PNG"
    assert len(_csv(tmp_path / "scaling.csv")) == 2


def test_scaling_skips_after_timeout(tmp_path, monkeypatch):
    from mrsynth.comparison.rows import Row

    mod = _script("scaling")
    calls = []

    def fake_run_one(run, limits):
        calls.append(run.spec.label)
        return Row(run.spec.label, run.motion, run.region_encoding, run.backend,
                   status="timeout")

    monkeypatch.setattr("mrsynth.comparison.sweep.run_one", fake_run_one)
    mod.main(["--max-robots", "2", "--max-grid", "3x3", "--solvers", "pysat", "--encodings",
              "interleaved", "--region-encodings", "binary", "--out", str(tmp_path),
              "--no-progress", "--workers", "0"])
    assert calls == ["patrol-2r-2x2"]
    statuses = [r["status"] for r in _csv(tmp_path / "scaling.csv")]
    assert statuses == ["timeout", "skipped", "skipped"]


def test_peers_smallest(tmp_path, capsys):
    mod = _script("peers")
    code = mod.main(["--instances", "example2", "--solvers", "explicit", "omega", "slugs",
                     "--encodings", "one-at-a-time", "--region-encodings", "binary",
                     "--timeout", "60", "--out", str(tmp_path), "--no-progress", "--workers", "0"])
    assert code == 0
    out = capsys.readouterr().out
    from mrsynth.comparison.slugs_peer import slugs_binary

    if slugs_binary() is None:
        assert "slugs: not found on PATH, skipped" in out
    text = (tmp_path / "peers.md").read_text()
    assert "| examples/example2.yaml | one-at-a-time | binary |" in text
    if importlib.util.find_spec("omega") is not None:
        assert "explicit vs omega: explicit takes" in text
    else:
        assert "omega: omega is not installed" in out


def test_peers_disagreement_is_loud(tmp_path, monkeypatch, capsys):
    from mrsynth.comparison.rows import Row

    mod = _script("peers")

    def fake_run_one(run, limits):
        status = "realizable" if run.backend == "explicit" else "unrealizable"
        return Row(run.spec.label, run.motion, run.region_encoding, run.backend, status=status,
                   seconds=0.1, state_bits=7)

    monkeypatch.setattr("mrsynth.comparison.sweep.run_one", fake_run_one)
    monkeypatch.setattr(mod.compare_backends, "unavailable_reason", lambda name: None)
    code = mod.main(["--instances", "example2", "--solvers", "explicit", "omega",
                     "--encodings", "one-at-a-time", "--region-encodings", "binary",
                     "--out", str(tmp_path), "--no-progress", "--workers", "0"])
    assert code == 3
    assert "DISAGREEMENT" in capsys.readouterr().err


@pytest.mark.parametrize("name", ["realizability_table", "scaling", "peers"])
def test_scripts_have_main_and_help(name, capsys):
    mod = _script(name)
    with pytest.raises(SystemExit) as exc:
        mod.main(["--help"])
    assert exc.value.code == 0
    assert "usage:" in capsys.readouterr().out


def test_scaling_rerender_from_csv(tmp_path):
    mod = _script("scaling")
    assert mod.main(["--max-robots", "2", "--max-grid", "2x2", "--solvers", "explicit",
                     "--region-encodings", "binary", "--encodings", "one-at-a-time",
                     "--out", str(tmp_path), "--no-progress", "--workers", "0"]) == 0
    before = (tmp_path / "scaling.md").read_text()
    assert mod.main(["--rerender", "--out", str(tmp_path)]) == 0
    after = (tmp_path / "scaling.md").read_text()
    assert "re-rendered from scaling.csv" in after
    assert before.split("## Cost")[0] in after and after.count("## Every run") == 1
    assert mod.main(["--rerender", "--out", str(tmp_path)]) == 0
    assert (tmp_path / "scaling.md").read_text().count("re-rendered") == 1


@pytest.mark.slow
def test_controller_sizes_smallest(tmp_path):
    mod = _script("controller_sizes")
    assert mod.main(["--solvers", "explicit", "--replies", "canonical", "--modes", "smallest",
                     "--out", str(tmp_path)]) == 0
    rows = _csv(tmp_path / "controller_sizes.csv")
    assert {r["minimize"] for r in rows} == {"none", "smallest"}
    assert all(r["verified"] == "True" for r in rows)
    assert int(rows[1]["nodes"]) <= int(rows[0]["nodes"])
