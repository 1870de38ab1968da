"""Games whose sets are simple as formulas but large as BDDs: a robot in a crowded ring corridor.

``crowd(people, cells)``: a circular corridor of ``cells`` cells (cell ``k`` next to ``k + 1``
and, around the ring, ``cells - 1`` next to ``0``), shared by one robot (the system) and
``people`` people (the environment), each an integer variable ``0...cells-1``:

* the robot drives one way round the ring: each step it stays or moves to the next cell, never
  into a cell a person is in (after the people's move, which it sees); it must visit the two
  stations, cell 0 and cell ``cells // 2``, infinitely often;
* a person stays or steps to either neighbouring cell; two people are never in one cell and
  never swap cells (they cannot pass each other in the corridor); nobody steps into the robot's
  cell; and, with ``fair`` (the default), infinitely often the cell ahead of the robot is free
  after the people's move.

With ``fair`` the robot wins (wait until the cell ahead is free, then move on); without it the
people may stand in front of the robot for ever and the game is unrealizable.  Neighbours and
the cell ahead are written with slugs' ``+`` on integers (``p' = p + 1``); the game can be
written as ``.structuredslugs`` with :func:`write_crowd` and read back unchanged.

Why BDDs struggle: the assumption that no two people share a cell is an all-different
constraint over ``people`` integer variables, and its BDD is exponential in the number of
people for every variable order (a prefix of the order must remember which cells the people read
so far occupy).  It is part of the environment's safety, of the care set the fixpoints run in
(:func:`mrsynth.solvers.fixpoint.care_formula`: it reads only the next step), and so of every
set they compute.  As clauses it is ``people * (people - 1) / 2`` disequalities.

Examples
--------
>>> g = crowd(2, 4)
>>> [v.name for v in g.inputs], [v.name for v in g.outputs]
(['p1', 'p2'], ['robot'])
>>> g.name
'crowd-2p-4'
"""

from __future__ import annotations

from pathlib import Path

from ..errors import SpecError
from ..game.game import Domain, Game, Variable
from ..interop.structuredslugs_writer import write_structuredslugs
from ..logic import ast

ROBOT = "robot"


def _var(name: str, primed: bool = False) -> ast.IntVar:
    return ast.IntVar(name, primed)


def _eq(a: ast.Term, b: ast.Term) -> ast.Formula:
    return ast.Compare("=", a, b)


def _ne(a: ast.Term, b: ast.Term) -> ast.Formula:
    return ast.Compare("!=", a, b)


def _num(k: int) -> ast.IntConst:
    return ast.IntConst(k)


def _after(a: ast.Term, b: ast.Term, cells: int) -> ast.Formula:
    """``b`` is the cell after ``a`` round the ring: ``b = a + 1``, or ``a`` is the last cell and
    ``b`` the first."""
    return ast.disj(_eq(b, ast.Add(a, _num(1))),
                    ast.conj(_eq(a, _num(cells - 1)), _eq(b, _num(0))))


def starts(people: int, cells: int) -> list[int]:
    """The people's start cells: spread round the ring from its far end, never cell 0 (the
    robot's)."""
    if people < 1 or people >= cells:
        raise SpecError(f"{people} people do not fit in a ring of {cells} cells beside the robot",
                        expected="1 <= people < cells")
    return [cells - 1 - (j * (cells - 1)) // people for j in range(people)]


def crowd(people: int, cells: int, *, fair: bool = True) -> Game:
    """The crowded-corridor game of ``people`` people and one robot in a ring of ``cells`` cells.

    Raises
    ------
    SpecError
        Unless ``1 <= people < cells`` and ``cells >= 3``.
    """
    if cells < 3:
        raise SpecError(f"a ring of {cells} cells is too short", expected="at least 3 cells")
    where = starts(people, cells)
    ring = Domain(0, cells - 1)
    names = [f"p{j + 1}" for j in range(people)]
    env_safety: list[ast.Formula] = []
    for p in names:
        now, nxt = _var(p), _var(p, True)
        env_safety.append(ast.disj(_eq(nxt, now), _after(now, nxt, cells), _after(nxt, now, cells)))
        env_safety.append(_ne(nxt, _var(ROBOT)))
    for i, a in enumerate(names):
        for b in names[i + 1:]:
            env_safety.append(_ne(_var(a, True), _var(b, True)))
            env_safety.append(ast.neg(ast.conj(_eq(_var(a, True), _var(b)),
                                               _eq(_var(b, True), _var(a)))))
    robot, robot_next = _var(ROBOT), _var(ROBOT, True)
    sys_safety = [ast.disj(_eq(robot_next, robot), _after(robot, robot_next, cells))]
    sys_safety += [_ne(robot_next, _var(p, True)) for p in names]
    ahead_free = ast.conj(*[ast.neg(_after(robot, _var(p, True), cells)) for p in names])
    return Game(
        inputs=tuple(Variable(p, "env", ring) for p in names),
        outputs=(Variable(ROBOT, "sys", ring),),
        env_init=tuple(_eq(_var(p), _num(k)) for p, k in zip(names, where)),
        sys_init=(_eq(robot, _num(0)),),
        env_safety=tuple(env_safety),
        sys_safety=tuple(sys_safety),
        env_liveness=(ahead_free,) if fair else (),
        sys_liveness=(_eq(robot, _num(0)), _eq(robot, _num(cells // 2))),
        name=f"crowd-{people}p-{cells}" + ("" if fair else "-unfair"),
    )


def write_crowd(people: int, cells: int, folder: str | Path, *, fair: bool = True) -> Path:
    """Write :func:`crowd` as ``folder/NAME.structuredslugs`` (folder created); return the path.

    The file is rewritten only when its text changes, so that its modification time and content
    hash stay put across runs.
    """

    game = crowd(people, cells, fair=fair)
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{game.name}.structuredslugs"
    text = write_structuredslugs(game)
    if not path.exists() or path.read_text() != text:
        path.write_text(text)
    return path
