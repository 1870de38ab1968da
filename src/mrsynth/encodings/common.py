"""What both motion encodings share: region variables, region tests, the user's formulas."""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import Callable, Literal

from ..errors import SpecError, TemporalFormError
from ..logic import ast
from ..game.bits import int_variable
from ..game.game import Game, Variable
from ..logic.formula import REGION_PROPOSITIONS
from ..task.task import SECTIONS, Task
from ..workspace.timing import TravelTimes
from . import names

Owner = Literal["env", "sys"]
#: Maps a robot proposition to the game formula it stands for and the owner of its variable.
Resolver = Callable[[ast.Prop], tuple[ast.Formula, Owner]]
#: robot -> region proposition (``"in"``, ``"heading"``) -> the region variable it tests and the
#: variable's owner: what a motion encoding makes of ``robot.in(r)`` and ``robot.heading(r)``.
RegionPropositions = Mapping[str, Mapping[str, tuple[str, Owner]]]


def region_variable(name: str, owner: Owner, task: Task) -> Variable:
    """An enumeration over the task's regions, ``Domain(0, |R| - 1, labels=region names)``."""
    regions = task.workspace.names
    return int_variable(name, owner, 0, len(regions) - 1, labels=regions)


def is_region(variable: str, region: int, *, primed: bool = False,
              pos: ast.Position | None = None) -> ast.Compare:
    """``variable = region`` (``variable'`` when ``primed``)."""
    return ast.Compare("=", ast.IntVar(variable, primed, pos=pos), ast.IntConst(region))


def same(a: str, b: str, *, primed_a: bool, primed_b: bool) -> ast.Compare:
    """``a = b`` between two region variables."""
    return ast.Compare("=", ast.IntVar(a, primed_a), ast.IntVar(b, primed_b))


def differ(a: str, b: str, *, primed_a: bool, primed_b: bool) -> ast.Compare:
    """``a != b`` between two region variables."""
    return ast.Compare("!=", ast.IntVar(a, primed_a), ast.IntVar(b, primed_b))


def moves_within_neighbourhood(now: str, target: str, task: Task, *, now_primed: bool,
                               target_primed: bool) -> list[ast.Formula]:
    """For every region r: ``now = r -> target in {r} + neighbours(r)``."""
    ws = task.workspace
    out: list[ast.Formula] = []
    for k, region in enumerate(ws.names):
        allowed = [k] + [ws.index(n) for n in ws.neighbours(region)]
        out.append(ast.Implies(
            is_region(now, k, primed=now_primed),
            ast.disj(*(is_region(target, m, primed=target_primed) for m in allowed))))
    return out


def boolean_variables(task: Task) -> tuple[tuple[Variable, ...], tuple[Variable, ...]]:
    """The sensors (environment) and actions (system) of every robot, as Booleans."""
    sensors = tuple(Variable(names.proposition(r.name, s), "env")
                    for r in task.robots for s in r.sensors)
    actions = tuple(Variable(names.proposition(r.name, a), "sys")
                    for r in task.robots for a in r.actions)
    return sensors, actions


def game_variables(task: Task, *, env_regions: Iterable[str], sys_regions: Iterable[str]
                   ) -> tuple[tuple[Variable, ...], tuple[Variable, ...]]:
    """The game's inputs and outputs: each owner's region variables, then the robots' sensors
    (inputs) and actions (outputs)."""
    sensors, actions = boolean_variables(task)
    inputs = tuple(region_variable(v, "env", task) for v in env_regions) + sensors
    outputs = tuple(region_variable(v, "sys", task) for v in sys_regions) + actions
    return inputs, outputs


def at_start(task: Task, variables: Mapping[str, str]) -> list[ast.Formula]:
    """``v_i = start_i`` for every robot i, ``v_i`` its variable in ``variables`` (robot -> name)."""
    ws = task.workspace
    return [is_region(variables[r.name], ws.index(r.start)) for r in task.robots]


def boolean_resolver(task: Task) -> Resolver:
    """The resolver of sensor and action propositions (region propositions raise)."""

    def resolve(prop: ast.Prop) -> tuple[ast.Formula, Owner]:
        robot = task.robot(prop.robot)
        owner: Owner = "env" if prop.name in robot.sensors else "sys"
        return ast.Var(names.proposition(prop.robot, prop.name), prop.primed, pos=prop.pos), owner

    return resolve


def proposition_resolver(task: Task, regions: RegionPropositions) -> Resolver:
    """The resolver of every robot proposition: ``robot.in(r)`` and ``robot.heading(r)`` test
    the region variable ``regions`` names (``variable = r``), sensors and actions are Booleans."""
    ws = task.workspace
    booleans = boolean_resolver(task)

    def resolve(prop: ast.Prop) -> tuple[ast.Formula, Owner]:
        if prop.name in REGION_PROPOSITIONS:
            variable, owner = regions[prop.robot][prop.name]
            return is_region(variable, ws.index(prop.arg), primed=prop.primed, pos=prop.pos), owner
        return booleans(prop)

    return resolve


_FORBIDDEN = {
    "env_init": (lambda owner, primed: owner == "sys" or primed, "current sensors only"),
    "sys_init": (lambda owner, primed: primed, "no next operator in an initial condition"),
    "env_safety": (lambda owner, primed: owner == "sys" and primed,
                   "nothing the system sets in the next step: the environment moves first"),
}


def user_sections(task: Task, resolve: Resolver, motion: str) -> dict[str, tuple[ast.Formula, ...]]:
    """The task's six sections with every robot proposition replaced by game variables.

    Raises
    ------
    TemporalFormError
        A proposition that this motion makes a system variable is used where GR(1) forbids
        one (``robot1.in(r1)'`` in env_safety under one-at-a-time motion).
    """
    out: dict[str, tuple[ast.Formula, ...]] = {}
    for section in SECTIONS:
        rule = _FORBIDDEN.get(section)

        def replace(atom, section=section, rule=rule):
            if not isinstance(atom, ast.Prop):
                return atom
            formula, owner = resolve(atom)
            if rule is not None and rule[0](owner, atom.primed):
                line, column = atom.pos or (None, None)
                raise TemporalFormError(
                    f"{ast.to_text(atom)} is not allowed in {section} with {motion} motion",
                    line=line, column=column, expected=rule[1])
            return formula

        out[section] = tuple(ast.map_atoms(f, replace) for f in getattr(task, section))
    return out


def task_words(task: Task, regions: RegionPropositions) -> dict[str, str]:
    """Game variable -> the task's name of it (``robot1.in``, ``robot1.heading``,
    ``robot1.glass``), read by :class:`mrsynth.game.words.Words`.  A variable that both region
    propositions test (one robot at a time) is named ``robot.in``."""
    words: dict[str, str] = {}
    for robot in task.robots:
        for role in ("in", "heading"):
            variable = regions.get(robot.name, {}).get(role)
            if variable is not None:
                words.setdefault(variable[0], f"{robot.name}.{role}")
        for p in robot.sensors + robot.actions:
            words[names.proposition(robot.name, p)] = f"{robot.name}.{p}"
    return words


def task_lines(task: Task, section: str) -> tuple[tuple[int | None, str], ...]:
    """The task file's ``(line, text)`` of each formula of ``section`` (the text as written);
    for a task made in Python, ``(None, formula)``."""
    formulas = getattr(task, section)
    given = task.meta.get("lines", {}).get(section, ())
    if len(given) == len(formulas):
        return tuple((line, text) for line, text in given)
    return tuple((None, ast.to_text(f)) for f in formulas)


def finish(task: Task, motion: str, options, inputs, outputs, generated,
           regions: RegionPropositions) -> Game:
    """Append the user's sections (their robot propositions resolved with ``regions``, see
    :func:`proposition_resolver`) to the ``generated`` ones, build the game and validate it.

    The game's meta holds, besides the names, the robots' ``travel_times``
    (:class:`~mrsynth.workspace.timing.TravelTimes`, read by time-aware extraction).

    Raises
    ------
    SpecError
        When the task's formulas do not fit the game (see :func:`user_sections`).
    """
    user = user_sections(task, proposition_resolver(task, regions), motion)
    meta = {"region_variables": {robot: {name: variable for name, (variable, _) in tested.items()}
                                 for robot, tested in regions.items()}}
    parts = {s: tuple(generated.get(s, ())) + user[s] for s in SECTIONS}
    meta["words"] = task_words(task, regions)
    meta["travel_times"] = TravelTimes(task.workspace, {r.name: r.speed for r in task.robots})
    meta["lines"] = {s: (None,) * len(tuple(generated.get(s, ()))) + task_lines(task, s)
                     for s in SECTIONS}
    game = Game(inputs=tuple(inputs), outputs=tuple(outputs), name=task.name,
                meta={"motion": motion, "robots": task.robot_names,
                      "regions": task.workspace.names, "options": options, "task": task,
                      "adjacency": tuple(task.workspace.adjacency().edges()), **meta},
                **parts)
    try:
        return game.validate()
    except SpecError as err:
        raise err.located(file=task.source)
