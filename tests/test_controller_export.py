"""``mrsynth export-controller``: the generated Python controller runs as the strategy does.

The generated module is imported and driven on random environment plays (seeded) side by side
with the :class:`~mrsynth.controller.strategy.Strategy` it came from: each step's outputs must be the
strategy's, and each step must satisfy the game's formulas as the independent verifier evaluates
them (``mrsynth.verifier``'s enumeration of the moves ``rho_e`` allows, and
:func:`mrsynth.logic.ast.evaluate` of ``theta`` and ``rho_s`` on the controller's own outputs
encoded back into bits), with no solver code involved.
"""

from __future__ import annotations

import ast as python_ast
import importlib.util
import json
import random
import sys
from pathlib import Path

import pytest

from mrsynth.api import synthesize
from mrsynth.cli import main
from mrsynth.controller.machine import task_names
from mrsynth.controller.named_json import controller_json
from mrsynth.controller.python_code import python_module
from mrsynth.errors import StrategyError
from mrsynth.game.game import InitSemantics
from mrsynth.controller.strategy_json import read_strategy_json
from mrsynth.logic import ast
from mrsynth.verifier import allowed_assignments

ROOT = Path(__file__).parent.parent
EX1 = ROOT / "examples" / "example1.yaml"
EX2 = ROOT / "examples" / "example2.yaml"

CASES = {
    "example2_interleaved": (EX2, "interleaved"),
    "example1_one_at_a_time": (EX1, "one-at-a-time"),
    "example1_interleaved": (EX1, "interleaved"),
}
SLOW = {"example1_interleaved"}


@pytest.fixture(scope="module")
def solved():
    cache = {}

    def get(case):
        if case not in cache:
            path, motion = CASES[case]
            result = synthesize(str(path), motion=motion)
            assert result.realizable and result.verified
            cache[case] = result
        return cache[case]
    return get


def load_module(source: str, directory: Path, name: str):
    path = directory / f"{name}.py"
    path.write_text(source, encoding="utf-8")
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


class Play:
    """The game's side of a play: the bits, the environment's allowed moves, the checks."""

    def __init__(self, bitgame):
        self.bitgame = bitgame
        self.game = bitgame.game
        self.rename = task_names(bitgame)
        self.inputs = [(b, False) for b in bitgame.input_bits]

    def named(self, bits: dict[str, bool], owner: str) -> dict:
        """Bits of one side -> their values by the task's names."""
        full = [int(bits.get(b, False)) for b in self.bitgame.state_bits]
        values = self.bitgame.decode_state(full)
        variables = self.bitgame.source.inputs if owner == "env" else self.bitgame.source.outputs
        return {self.rename[v.name]: values[v.name] for v in variables}

    def bits(self, named: dict, owner: str) -> dict[str, bool]:
        """Values by the task's names -> the bits of one side."""
        back = {name: var for var, name in self.rename.items()}
        values = {}
        for name, value in named.items():
            dom = self.bitgame.source.variable(back[name]).domain
            values[back[name]] = dom.index_of(value) if dom and dom.labels else value
        return self.bitgame.encode_values(values)

    def initial_moves(self) -> list[dict[str, bool]]:
        return [{b: d[(b, False)] for b, _ in self.inputs}
                for d in allowed_assignments(self.game.theta_e, {}, self.inputs)]

    def moves(self, state: dict[str, bool]) -> list[dict[str, bool]]:
        fixed = {(b, False): v for b, v in state.items()}
        primed = [(b, True) for b, _ in self.inputs]
        return [{b: d[(b, True)] for b, _ in self.inputs}
                for d in allowed_assignments(self.game.rho_e, fixed, primed)]

    def theta_holds(self, state: dict[str, bool]) -> bool:
        env = {(b, False): v for b, v in state.items()}
        return bool(ast.evaluate(ast.conj(self.game.theta_e, self.game.theta_s), env))

    def rho_s_holds(self, state: dict[str, bool], nxt: dict[str, bool]) -> bool:
        env = {(b, False): v for b, v in state.items()} | {(b, True): v for b, v in nxt.items()}
        return bool(ast.evaluate(self.game.rho_s, env))


def strategy_outputs(play: Play, strategy, nid: int) -> dict:
    node = strategy.nodes[nid]
    bits = dict(zip(strategy.variables, (bool(b) for b in node.state)))
    return play.named({b: bits[b] for b in play.bitgame.output_bits}, "sys")


def strategy_step(strategy, nid: int | None, inputs: dict[str, bool]) -> int:
    """The strategy's successor (or initial node) with these input bits."""
    order = {b: k for k, b in enumerate(strategy.variables)}
    candidates = strategy.initial if nid is None else strategy.nodes[nid].successors
    for succ in candidates:
        state = strategy.nodes[succ].state
        if all(bool(state[order[b]]) == v for b, v in inputs.items()):
            return succ
    raise AssertionError(f"the strategy has no step on {inputs}")


def drive(module, result, *, seed: int, steps: int) -> int:
    """One random play of the generated controller beside the strategy; the steps checked."""
    rng = random.Random(seed)
    play = Play(result.game)
    strategy = result.controller
    controller = module.Controller()
    move = rng.choice(play.initial_moves())
    nid, state, checked = None, None, 0
    for _ in range(steps):
        named_in = play.named(move, "env")
        outputs = controller.step(named_in)
        nid = strategy_step(strategy, nid, move)
        assert outputs == strategy_outputs(play, strategy, nid)
        assert controller.node == nid
        nxt = move | play.bits(outputs, "sys")
        if state is None:
            assert play.theta_holds(nxt)
        else:
            assert play.rho_s_holds(state, nxt), (state, nxt)
        state = nxt
        checked += 1
        moves = play.moves(state)
        if not moves:  # the environment is stuck: the play is over, the system won
            break
        move = rng.choice(moves)
    return checked


@pytest.mark.parametrize("case", [pytest.param(c, marks=pytest.mark.slow) if c in SLOW else c
                                  for c in CASES])
def test_generated_controller_runs_as_the_strategy(case, solved, tmp_path):
    result = solved(case)
    source = python_module(result.controller, result.game, module=f"ctrl_{case}")
    tree = python_ast.parse(source)
    assert not [n for n in python_ast.walk(tree)
                if isinstance(n, (python_ast.Import, python_ast.ImportFrom))]
    module = load_module(source, tmp_path, f"ctrl_{case}")
    assert "mrsynth" not in sys.modules.get(f"ctrl_{case}", module).__dict__
    for seed in range(5):
        assert drive(module, result, seed=seed, steps=60) > 0


def test_names_are_the_tasks(solved, tmp_path):
    result = solved("example2_interleaved")
    module = load_module(python_module(result.controller, result.game), tmp_path, "c2")
    assert list(module.INPUTS) == ["robot1.in", "robot2.in", "robot1.glass"]
    assert list(module.OUTPUTS) == ["robot1.heading", "robot2.heading"]
    assert module.INPUTS["robot1.in"] == ("r1", "r2", "r3", "r4", "r5", "r6")
    assert module.INPUTS["robot1.glass"] == (False, True)
    one = solved("example1_one_at_a_time")
    module = load_module(python_module(one.controller, one.game), tmp_path, "c1")
    assert list(module.INPUTS) == ["robot1.glass", "robot1.metal", "robot2.glass", "robot2.metal"]
    assert list(module.OUTPUTS)[:2] == ["robot1.in", "robot2.in"]
    assert "robot1.carrying_glass" in module.OUTPUTS


def test_bad_inputs_raise_clear_errors(solved, tmp_path):
    result = solved("example2_interleaved")
    module = load_module(python_module(result.controller, result.game), tmp_path, "c3")
    controller = module.Controller()
    start = {"robot1.in": "r1", "robot2.in": "r6", "robot1.glass": False}
    with pytest.raises(module.ControllerError, match="unknown input 'robot3.in'"):
        controller.step(start | {"robot3.in": "r1"})
    with pytest.raises(module.ControllerError, match="missing input 'robot1.glass'"):
        controller.step({"robot1.in": "r1", "robot2.in": "r6"})
    with pytest.raises(module.ControllerError, match="robot1.in = 'r9' is not one of"):
        controller.step(start | {"robot1.in": "r9"})
    with pytest.raises(module.ControllerError, match="robot1.glass = 1 is not one of"):
        controller.step(start | {"robot1.glass": 1})
    # robot 2 starts in r6 (env_init): elsewhere there is no initial state
    with pytest.raises(module.NoTransition, match="no initial state"):
        controller.step(start | {"robot2.in": "r1"})
    assert controller.node is None
    out = controller.step(start)
    node = controller.node
    # a robot that jumps to a region it is not heading for breaks rho_e
    jump = {"robot1.in": "r3", "robot2.in": "r6", "robot1.glass": False}
    assert out["robot1.heading"] != "r3"
    with pytest.raises(module.NoTransition, match=f"no transition from node {node}"):
        controller.step(jump)
    assert controller.node == node          # an error leaves the controller where it was
    controller.reset()
    assert controller.node is None and controller.step(start) == out


def test_reset_with_the_robots_outputs(solved, tmp_path):
    result = solved("example2_interleaved")
    module = load_module(python_module(result.controller, result.game), tmp_path, "c4")
    controller = module.Controller()
    start = {"robot1.in": "r1", "robot2.in": "r6", "robot1.glass": True}
    first = controller.step(start)
    controller.reset(outputs=first)
    assert controller.step(start) == first
    controller.reset(outputs={"robot1.heading": "r5", "robot2.heading": "r5"})
    with pytest.raises(module.NoTransition, match="and outputs"):
        controller.step(start)


def test_a_counterstrategy_is_no_controller(tmp_path):
    result = synthesize(str(EX2), motion="one-at-a-time")
    assert not result.realizable
    with pytest.raises(StrategyError, match="counterstrategy"):
        python_module(result.controller, result.game)


def test_json_form_is_slugs_form_with_names(solved):
    result = solved("example2_interleaved")
    text = controller_json(result.controller, result.game)
    data = json.loads(text)
    assert data["inputs"]["robot1.glass"] == [False, True]
    assert list(data["outputs"]) == ["robot1.heading", "robot2.heading"]
    again = read_strategy_json(text, result.game)
    assert again.nodes == result.controller.nodes and again.initial == result.controller.initial
    play = Play(result.game)
    for key, body in data["nodes"].items():
        assert body["outputs"] == strategy_outputs(play, result.controller, int(key))
        bits = dict(zip(data["variables"], (bool(b) for b in body["state"])))
        assert body["inputs"] == play.named({b: bits[b] for b in result.game.input_bits}, "env")


def test_cli(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    strategy = tmp_path / "ex2.json"
    assert main(["synth", str(EX2), "-o", str(strategy)]) == 10
    out = tmp_path / "ex2_controller.py"
    # the strategy file names its specification: no --spec needed
    assert main(["export-controller", str(strategy), "-o", str(out)]) == 0
    module = load_module(out.read_text(), tmp_path, "ex2_controller_cli")
    assert "from ex2_controller import Controller" in module.__doc__
    assert module.Controller().step({"robot1.in": "r1", "robot2.in": "r6",
                                     "robot1.glass": True}) == {"robot1.heading": "r1",
                                                                "robot2.heading": "r6"}
    capsys.readouterr()
    assert main(["export-controller", str(strategy), "--spec", str(EX2), "--format", "json"]) == 0
    assert json.loads(capsys.readouterr().out)["outputs"]["robot2.heading"][0] == "r1"
    # slugs' own strategy files name no specification
    bare = tmp_path / "bare.json"
    data = json.loads(strategy.read_text())
    data["mrsynth"]["meta"].pop("spec")
    bare.write_text(json.dumps(data))
    assert main(["export-controller", str(bare)]) == 2
    assert "give --spec SPEC" in capsys.readouterr().err


@pytest.mark.parametrize("robotics", [False, True])
def test_a_game_file_keeps_its_variable_names(robotics, tmp_path):
    """A gr1c game (no task): the names are the game's variables, integers stay integers."""
    result = synthesize(str(DATA_SPC / "free_counter.spc"), robotics_semantics=robotics)
    assert result.realizable and result.verified
    assert (result.game.game.init_semantics is InitSemantics.ROBOTICS) is robotics
    module = load_module(python_module(result.controller, result.game), tmp_path,
                         f"c5_{robotics}")
    assert module.INPUTS == {} and module.OUTPUTS == {"z": (False, True), "y": (0, 1, 2, 3, 4)}
    for seed in range(3):
        assert drive(module, result, seed=seed, steps=20) > 0


DATA_SPC = Path(__file__).parent / "data" / "spc"


def test_readme_loop_runs(tmp_path, monkeypatch):
    """The README's loop, on the controller export-controller writes for Example 2."""
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    block = readme.split("<!-- controller-example -->\n```python\n", 1)[1].split("```", 1)[0]
    monkeypatch.chdir(tmp_path)
    assert main(["synth", str(EX2), "-o", "ex2.json"]) == 10
    assert main(["export-controller", "ex2.json", "-o", "ex2_controller.py"]) == 0
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.delitem(sys.modules, "ex2_controller", raising=False)
    state = random.getstate()
    try:
        for seed in range(3):  # the block draws from the random module: a few seeds
            random.seed(seed)
            exec(compile(block, "README.md", "exec"), {})
    finally:
        random.setstate(state)
        monkeypatch.delitem(sys.modules, "ex2_controller", raising=False)
