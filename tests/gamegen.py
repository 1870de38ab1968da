"""Hypothesis strategies for random small GR(1) games.

Games have one to three Boolean inputs and outputs, optionally a small integer variable on
either side (range 0..2, so that its binary encoding needs a range constraint), primed variables
in safety and liveness, and empty or non-empty assumption and guarantee lists.
"""

from __future__ import annotations

from hypothesis import strategies as st

from mrsynth.logic import ast
from mrsynth.game.bits import int_variable
from mrsynth.game.game import Game, InitSemantics, Variable


def _atoms(bools: list[tuple[str, bool]], ints: list[tuple[str, bool, int, int]]):
    options = [st.sampled_from([ast.Var(n, p) for n, p in bools])] if bools else []
    if ints:
        term = st.sampled_from([ast.IntVar(n, p) for n, p, _, _ in ints])
        const = st.integers(0, 2).map(ast.IntConst)
        options.append(st.builds(lambda op, a, b: ast.Compare(op, a, b),
                                 st.sampled_from(["=", "!=", "<", "<="]), term, st.one_of(term, const)))
    options.append(st.sampled_from([ast.TRUE, ast.FALSE]))
    return st.one_of(*options)


def formulas(bools, ints, *, max_leaves: int = 6):
    """Random formulas over the given ``(name, primed)`` atoms."""
    leaf = _atoms(bools, ints)

    def extend(children):
        return st.one_of(
            children.map(ast.neg),
            st.lists(children, min_size=2, max_size=3).map(lambda a: ast.And(tuple(a))),
            st.lists(children, min_size=2, max_size=3).map(lambda a: ast.Or(tuple(a))),
            st.tuples(children, children).map(lambda p: ast.Implies(*p)),
            st.tuples(children, children).map(lambda p: ast.Iff(*p)),
            st.tuples(children, children).map(lambda p: ast.Xor(*p)),
        )

    return st.recursive(leaf, extend, max_leaves=max_leaves)


@st.composite
def games(draw, *, max_bools: int = 2, integers: bool = True, semantics: bool = True) -> Game:
    """A random GR(1) game in finite-domain form (validates against :meth:`Game.validate`)."""
    n_in = draw(st.integers(1, max_bools))
    n_out = draw(st.integers(1, max_bools))
    inputs = [Variable(f"x{k}", "env") for k in range(n_in)]
    outputs = [Variable(f"y{k}", "sys") for k in range(n_out)]
    if integers and draw(st.booleans()):
        inputs.append(int_variable("e", "env", 0, 2))
    if integers and draw(st.booleans()):
        outputs.append(int_variable("s", "sys", 0, 2))

    def atoms(vs, primed):
        b = [(v.name, primed) for v in vs if v.is_bool]
        i = [(v.name, primed, v.domain.lo, v.domain.hi) for v in vs if not v.is_bool]
        return b, i

    def over(*groups):
        b, i = [], []
        for vs, primed in groups:
            gb, gi = atoms(vs, primed)
            b += gb
            i += gi
        return formulas(b, i)

    def section(strategy, max_size):
        return tuple(draw(st.lists(strategy, max_size=max_size)))

    env_init = section(over((inputs, False)), 1)
    sys_init = section(over((inputs, False), (outputs, False)), 1)
    env_safety = section(over((inputs, False), (outputs, False), (inputs, True)), 2)
    sys_safety = section(over((inputs, False), (outputs, False), (inputs, True), (outputs, True)), 2)
    live = over((inputs, False), (outputs, False), (inputs, True), (outputs, True))
    env_liveness = section(live, 2)
    sys_liveness = section(live, 2)
    init = draw(st.sampled_from(list(InitSemantics))) if semantics else InitSemantics.FORALL_EXISTS
    return Game(tuple(inputs), tuple(outputs), env_init=env_init, sys_init=sys_init,
                env_safety=env_safety, sys_safety=sys_safety, env_liveness=env_liveness,
                sys_liveness=sys_liveness, init_semantics=init, name="random").validate()


@st.composite
def guarded_games(draw, *, max_bools: int = 2) -> Game:
    """A random game (:func:`games`) with env goals of disjoint guards added: a variable ``g``
    (0..3, of the environment or the system) and goals ``g = k -> psi_k`` for two or more ``k``,
    ``psi_k`` random over every variable, current and next; sometimes also ``x0 -> psi`` and
    ``!x0 -> psi'`` (a pair guarded by a Boolean input)."""
    base = draw(games(max_bools=max_bools, semantics=True))
    owner = draw(st.sampled_from(["env", "sys"]))
    g = int_variable("g", owner, 0, 3)
    inputs = base.inputs + ((g,) if owner == "env" else ())
    outputs = base.outputs + ((g,) if owner == "sys" else ())
    bools = [(v.name, p) for v in inputs + outputs if v.is_bool for p in (False, True)]
    ints = [(v.name, p, v.domain.lo, v.domain.hi) for v in inputs + outputs if not v.is_bool
            for p in (False, True)]
    psi = formulas(bools, ints, max_leaves=4)
    values = draw(st.lists(st.integers(0, 3), min_size=2, max_size=4, unique=True))
    goals = [ast.Implies(ast.Compare("=", ast.IntVar("g", False), ast.IntConst(k)), draw(psi))
             for k in values]
    if draw(st.booleans()):
        x0 = ast.Var(inputs[0].name, False)
        goals += [ast.Implies(x0, draw(psi)), ast.Or((x0, draw(psi)))]
    goals = list(base.env_liveness) + goals
    order = draw(st.permutations(range(len(goals))))
    return Game(inputs, outputs, env_init=base.env_init, sys_init=base.sys_init,
                env_safety=base.env_safety, sys_safety=base.sys_safety,
                env_liveness=tuple(goals[k] for k in order), sys_liveness=base.sys_liveness,
                init_semantics=base.init_semantics, name="random-guarded").validate()
