"""The GR(1) game: finite-domain variables and the six parts of a specification.

The specification is ``(theta_e & []rho_e & /\\_i []<>J^e_i) -> (theta_s & []rho_s & /\\_j []<>J^s_j)``
(SEMANTICS.md section 1).  Each part is kept as the tuple of its lines (conjoined), so that a
game can be written back in the sectioned formats it came from.

References
----------
N. Piterman, A. Pnueli, Y. Sa'ar. Synthesis of Reactive(1) Designs. VMCAI 2006.
R. Bloem, B. Jobstmann, N. Piterman, A. Pnueli, Y. Sa'ar. Synthesis of Reactive(1) designs.
JCSS 78(3), 2012.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field, replace
from typing import Iterable, Literal

from ..errors import SpecError, TemporalFormError, UnknownNameError
from ..logic import ast
from . import summary

Owner = Literal["env", "sys"]


@dataclass(frozen=True)
class Domain:
    """The integers ``lo..hi``; with ``labels`` an enumeration whose value ``lo + k`` is ``labels[k]``."""

    lo: int
    hi: int
    labels: tuple[str, ...] | None = None

    def __post_init__(self) -> None:
        if self.hi < self.lo:
            raise SpecError(f"empty integer range {self.lo}...{self.hi}")
        if self.labels is not None and len(self.labels) != self.size:
            raise SpecError("an enumeration needs one label per value")

    @property
    def size(self) -> int:
        return self.hi - self.lo + 1

    def values(self) -> range:
        return range(self.lo, self.hi + 1)

    def label(self, value: int) -> str | int:
        return self.labels[value - self.lo] if self.labels else value

    def index_of(self, label: str) -> int:
        """The value of an enumeration label."""
        if not self.labels or label not in self.labels:
            raise UnknownNameError(f"unknown value {label!r}",
                                   expected=f"one of {', '.join(self.labels or ())}")
        return self.lo + self.labels.index(label)


@dataclass(frozen=True)
class Variable:
    """A finite-domain variable owned by the environment (an input) or the system (an output).

    ``domain`` is ``None`` for a Boolean.
    """

    name: str
    owner: Owner
    domain: Domain | None = None

    @property
    def is_bool(self) -> bool:
        return self.domain is None


class InitSemantics(enum.Enum):
    """How the initial conditions are read (SEMANTICS.md section 1).

    ``FORALL_EXISTS``: for every input satisfying theta_e there is an output satisfying theta_s
    from which the system wins (slugs' default).  ``ROBOTICS``: every state satisfying both
    initial conditions must be winning (slugs' ``--sysInitRoboticsSemantics``).
    """

    FORALL_EXISTS = "forall-exists"
    ROBOTICS = "robotics"


@dataclass(frozen=True)
class Game:
    """A GR(1) game over finite-domain variables.

    Empty liveness lists mean ``true``; an empty initial or safety part means ``true``.
    """

    inputs: tuple[Variable, ...]
    outputs: tuple[Variable, ...]
    env_init: tuple[ast.Formula, ...] = ()
    sys_init: tuple[ast.Formula, ...] = ()
    env_safety: tuple[ast.Formula, ...] = ()
    sys_safety: tuple[ast.Formula, ...] = ()
    env_liveness: tuple[ast.Formula, ...] = ()
    sys_liveness: tuple[ast.Formula, ...] = ()
    init_semantics: InitSemantics = InitSemantics.FORALL_EXISTS
    name: str = "game"
    meta: dict = field(default_factory=dict, compare=False, hash=False)

    def __repr__(self) -> str:
        return summary.game_line(self)

    def _repr_html_(self) -> str:
        return summary.html_table(f"Game {self.name!r}", summary.game_facts(self))

    # ------------------------------------------------------------------ lookups
    @property
    def variables(self) -> tuple[Variable, ...]:
        return self.inputs + self.outputs

    def variable(self, name: str) -> Variable:
        for v in self.variables:
            if v.name == name:
                return v
        raise UnknownNameError(f"unknown variable {name!r}")

    @property
    def theta_e(self) -> ast.Formula:
        return ast.conj(*self.env_init)

    @property
    def theta_s(self) -> ast.Formula:
        return ast.conj(*self.sys_init)

    @property
    def rho_e(self) -> ast.Formula:
        return ast.conj(*self.env_safety)

    @property
    def rho_s(self) -> ast.Formula:
        return ast.conj(*self.sys_safety)

    @property
    def env_goals(self) -> tuple[ast.Formula, ...]:
        """The environment's liveness goals, ``(true,)`` when there are none."""
        return self.env_liveness or (ast.TRUE,)

    @property
    def sys_goals(self) -> tuple[ast.Formula, ...]:
        """The system's liveness goals, ``(true,)`` when there are none."""
        return self.sys_liveness or (ast.TRUE,)

    def with_semantics(self, semantics: InitSemantics) -> "Game":

        return replace(self, init_semantics=semantics)

    # ------------------------------------------------------------------ validation
    def validate(self) -> "Game":
        """Check names, types and the GR(1) form of every part; return ``self``.

        Raises
        ------
        SpecError
            Duplicate names or a Boolean/integer mismatch.
        UnknownNameError
            A formula names an undeclared variable.
        TemporalFormError
            A part mentions what GR(1) forbids there: theta_e reads only current inputs,
            theta_s only current variables, rho_e never the next outputs.
        """
        seen: set[str] = set()
        for v in self.variables:
            if v.name in seen:
                raise SpecError(f"variable {v.name!r} is declared twice")
            seen.add(v.name)
        kinds = {v.name: v for v in self.variables}
        inputs = {v.name for v in self.inputs}
        rules = [
            ("env_init", self.env_init, "current inputs only", lambda n, p: n in inputs and not p),
            ("sys_init", self.sys_init, "current variables only", lambda n, p: not p),
            ("env_safety", self.env_safety, "no next outputs", lambda n, p: n in inputs or not p),
            ("sys_safety", self.sys_safety, "", lambda n, p: True),
            ("env_liveness", self.env_liveness, "", lambda n, p: True),
            ("sys_liveness", self.sys_liveness, "", lambda n, p: True),
        ]
        for part, formulas, expected, allowed in rules:
            for f in formulas:
                for atom in ast.atoms(f):
                    line, column = atom.pos or (None, None)
                    if isinstance(atom, ast.Prop):
                        raise UnknownNameError(
                            f"robot proposition {ast.to_text(atom)} in a game", line=line,
                            column=column, expected="game variables")
                    var = kinds.get(atom.name)
                    if var is None:
                        raise UnknownNameError(
                            f"unknown variable {atom.name!r} in {part}", line=line,
                            column=column,
                            expected="one of " + ", ".join(sorted(kinds)) if kinds else None)
                    if isinstance(atom, ast.Var) and not var.is_bool:
                        raise SpecError(f"integer variable {atom.name!r} used as a Boolean in {part}",
                                        line=line, column=column, expected="a comparison such as "
                                        f"{atom.name} = {var.domain.lo}")
                    if isinstance(atom, ast.IntVar) and var.is_bool:
                        raise SpecError(f"Boolean variable {atom.name!r} used as an integer in {part}",
                                        line=line, column=column)
                    if not allowed(atom.name, atom.primed):
                        what = f"{atom.name}'" if atom.primed else atom.name
                        raise TemporalFormError(
                            f"{what} is not allowed in {part}", line=line, column=column,
                            expected=expected)
        return self


def boolean_inputs(names: Iterable[str]) -> tuple[Variable, ...]:
    return tuple(Variable(n, "env") for n in names)


def boolean_outputs(names: Iterable[str]) -> tuple[Variable, ...]:
    return tuple(Variable(n, "sys") for n in names)
