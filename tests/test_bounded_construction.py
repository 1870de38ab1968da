"""Building the game is bounded: a size estimate refuses absurd tasks at once, and --timeout
interrupts the construction (exit 2 or 124, one line on stderr)."""

from __future__ import annotations

import itertools
import os
import random
import subprocess
import sys
import time

import pytest

from mrsynth.errors import GameSizeError, SynthesisTimeout
from mrsynth.game.bits import VarLayout, bit_blast, int_variable
from mrsynth.game.game import Game
from mrsynth.logic import ast
from mrsynth.solvers.progress import Monitor
from mrsynth.spec.loading import load_bitgame
from mrsynth.task import size
from mrsynth.task.taskfile import parse_task
from mrsynth.workspace.regions import Region, box_pairs

#: seconds allowed beyond --timeout: the interpreter's start and imports on a loaded machine
SLACK = 45.0


def _task(cols: int, robots: int = 1) -> str:
    bots = "\n".join(f"  - {{name: bot{k}, start: r{k + 1}}}" for k in range(robots))
    return f"""name: wide
workspace:
  grid: {{rows: 1, cols: {cols}}}
robots:
{bots}
sys_liveness:
  - bot0.in(r2)
"""


def _run_cli(path, timeout: float, env_extra: dict | None = None):
    env = dict(os.environ)
    env.pop(size.LIMIT_VARIABLE, None)
    env.update(env_extra or {})
    start = time.monotonic()
    proc = subprocess.run([sys.executable, "-m", "mrsynth.cli", "synth", str(path), "--timeout",
                           str(timeout), "--solver", "bdd"], capture_output=True, text=True,
                          env=env, timeout=timeout + SLACK + 60)
    return proc, time.monotonic() - start


def test_absurd_grid_is_refused_at_once(tmp_path):
    path = tmp_path / "huge.yaml"
    path.write_text(_task(100_000_000_000))
    proc, seconds = _run_cli(path, 10)
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    line = lines[0]
    assert line.startswith(f"{path}:3:")                      # located at the grid
    assert "size limit 1,000,000" in line and size.LIMIT_VARIABLE in line
    assert "100,000,000,000 x 1 x 37" in line
    assert proc.stdout == ""
    assert seconds < 10 + SLACK


@pytest.mark.slow
def test_wide_grid_ends_within_its_timeout(tmp_path):
    path = tmp_path / "wide.yaml"
    path.write_text(_task(2000))
    proc, seconds = _run_cli(path, 10)
    assert proc.returncode in (2, 124), (proc.returncode, proc.stderr)
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    assert lines[0].startswith("mrsynth: timeout: out of time") or proc.returncode == 2
    assert seconds < 10 + SLACK


def test_timeout_interrupts_bit_blasting(tmp_path):
    path = tmp_path / "wide.yaml"
    path.write_text(_task(300))
    seen = []
    ticks = iter(itertools.count())

    def clock():                       # one "second" per check: the deadline falls mid-way
        return float(next(ticks))

    monitor = Monitor(timeout=40, clock=clock, on_progress=seen.append)
    with pytest.raises(SynthesisTimeout) as info:
        load_bitgame(path, check=lambda **i: monitor.check("load", **i))
    assert "building the game: formulas" in str(info.value)
    assert any(p.info.get("step") == "bit-blasting" for p in seen)


def test_size_estimate_and_limit():
    assert size.bits(1) == 1 and size.bits(2) == 1 and size.bits(9) == 4
    assert size.estimate(9, 3) == 9 * 3 * 4
    assert size.limit({}) == size.DEFAULT_LIMIT
    assert size.limit({size.LIMIT_VARIABLE: "0"}) is None
    assert size.limit({size.LIMIT_VARIABLE: "5_000"}) == 5000
    with pytest.raises(GameSizeError):
        size.limit({size.LIMIT_VARIABLE: "lots"})
    size.check(10, 2, what="w", max_size=None)
    size.check(10, 2, what="w", max_size=size.estimate(10, 2))
    with pytest.raises(GameSizeError, match="over the size limit 79"):
        size.check(10, 2, what="w", max_size=79)


def test_parse_task_refuses_before_building():
    # three robots count: 1 x 1000 regions x 3 robots x 10 bits = 30,000
    text = _task(1000, robots=3)
    with pytest.raises(GameSizeError) as info:
        parse_task(text, "t.yaml", max_size=29_999)
    assert (info.value.file, info.value.line) == ("t.yaml", 3)
    assert "1,000 x 3 x 10 = 30,000" in str(info.value)
    assert len(parse_task(_task(20, robots=3), max_size=20 * 3 * 5).workspace.regions) == 20
    assert len(parse_task(text, max_size=0).workspace.regions) == 1000   # 0: no limit


def _naive_pairs(regions, eps):
    from mrsynth.workspace.geometry import bbox

    boxes = [bbox(r.polygon) for r in regions]
    out = []
    for i, j in itertools.combinations(range(len(boxes)), 2):
        a, b = boxes[i], boxes[j]
        if eps >= 0:
            apart = (a[0] > b[2] + eps or b[0] > a[2] + eps or a[1] > b[3] + eps
                     or b[1] > a[3] + eps)
        else:
            apart = not (a[0] < b[2] + eps and b[0] < a[2] + eps and a[1] < b[3] + eps
                         and b[1] < a[3] + eps)
        if not apart:
            out.append((i, j))
    return out


@pytest.mark.parametrize("seed", range(6))
def test_box_pairs_sweep_is_the_naive_search(seed):
    rng = random.Random(seed)
    regions = []
    for k in range(40):
        x, y = rng.choice(range(8)), rng.choice(range(8))
        w, h = rng.choice((1, 2, 3)), rng.choice((1, 2))
        if seed % 2:
            w, h = h, w * 3                     # tall workspaces sweep along y
        regions.append(Region(f"r{k}", ((x, y), (x + w, y), (x + w, y + h), (x, y + h))))
    for eps in (1e-9, -1e-9, 0.5, -0.5):
        assert box_pairs(regions, eps) == _naive_pairs(regions, eps)


def test_value_comparison_is_the_table_row():
    # x = c and x != c without listing x's domain: the same formula as the table gives
    x = int_variable("x", "sys", 2, 7)
    game = Game(inputs=(), outputs=(x,))
    for value, op, var_left, primed in itertools.product(range(0, 10), ("=", "!="),
                                                         (True, False), (True, False)):
        term, const = ast.IntVar("x", primed), ast.IntConst(value)
        f = ast.Compare(op, term, const) if var_left else ast.Compare(op, const, term)
        got = bit_blast(Game(inputs=(), outputs=(x,), sys_safety=(f,))).game.sys_safety[-1]
        lay = VarLayout(x, ("x@0.2.7", "x@1", "x@2"), "binary")
        table = {v: lay.value_condition(v, primed) for v in x.domain.values()}
        rows = [ast.conj(*((c, ast.TRUE) if var_left else (ast.TRUE, c)))
                for v, c in table.items() if v == value]
        eq = ast.disj(*rows)
        assert got == (eq if op == "=" else ast.neg(eq)), (value, op, var_left, primed)
    assert bit_blast(game).layouts[0].bits == ("x@0.2.7", "x@1", "x@2")
