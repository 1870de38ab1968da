"""Reader of gr1c's specification format, ``.spc``.

Follows gr1c's grammar and checks (``src/gr1c_parse.y``, ``src/gr1c_scan.l`` and
``check_gr1c_form`` in ``src/util.c`` of tulip-control/gr1c; ``doc/spc_format.md``):

* ``ENV:`` and ``SYS:`` declare variables, ``x`` (a Boolean) or ``x [0,n]`` (an integer in
  ``0..n``; gr1c requires the lower bound 0).  A section may appear several times (declarations
  and the conjuncts of ``...TRANS`` and ``...GOAL`` accumulate); ``ENVINIT`` and ``SYSINIT`` at
  most once.  An omitted or empty section means ``True``.
* ``ENVTRANS: [] f & [] g;`` lists safety conjuncts, ``SYSGOAL: []<> f & []<> g;`` goals.  In
  gr1c's precedence ``& | !`` share one level and associate to the left (``a | b & c`` is
  ``(a | b) & c``, ``!a & b`` is ``(!a) & b``), below them ``->`` and then ``<->``, both to the
  left as well (``a -> b -> c`` is ``(a -> b) -> c``).  A conjunct ``[] f`` runs to the next
  ``& []`` or ``;``, so ``[] a -> b & [] c`` is ``[](a -> b)`` and ``[](c)``.  See ``spc.lark``.
* Comparisons are ``x op n`` with ``op`` one of ``= != < <= > >=``; as in gr1c, a value outside
  ``0..n`` is never taken (gr1c blocks the unused bit patterns; mrsynth's integers have exactly
  the declared values).
* Goals and initial conditions are state formulas: a primed variable there is an error.

Initial conditions follow gr1c's ``-n`` flag (``init=``).  gr1c's default,
``ALL_ENV_EXIST_SYS_INIT``, is slugs' default, :attr:`InitSemantics.FORALL_EXISTS`: for every
initial input satisfying ``ENVINIT`` some output satisfying ``SYSINIT`` wins; gr1c then requires
``ENVINIT`` to mention only ``ENV`` variables and ``SYSINIT`` only ``SYS`` ones, and so does
this reader.  ``ALL_INIT`` (every state satisfying both must be winning) is
:attr:`InitSemantics.ROBOTICS`, slugs' ``--sysInitRoboticsSemantics``.  ``ONE_SIDE_INIT`` with
a nonempty ``ENVINIT`` (or neither) is the same as ``ALL_INIT``; with a nonempty ``SYSINIT`` it
asks for *some* winning initial state, which no mrsynth semantics expresses
(:class:`UnsupportedError`).  gr1c's reachability games (``rg``, a goal ``<> f``) are not read.
"""

from __future__ import annotations

import functools
import os
from pathlib import Path

from lark import Lark, Token, Transformer, v_args
from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedInput, UnexpectedToken

from ..errors import FormulaSyntaxError, SpecError, TemporalFormError, UnsupportedError
from ..game.game import Domain, Game, InitSemantics, Variable
from ..logic import ast
from .sections import grammar, load_source
from .slugsin import flatten

#: gr1c's ``-n`` interpretations of the initial conditions.
INIT_FLAGS = ("ALL_ENV_EXIST_SYS_INIT", "ALL_INIT", "ONE_SIDE_INIT")

#: Section -> the part of a :class:`Game` it fills.
PARTS = {
    "env_init": "env_init", "sys_init": "sys_init", "env_trans": "env_safety",
    "sys_trans": "sys_safety", "env_goal": "env_liveness", "sys_goal": "sys_liveness",
}

#: Section -> its header, for messages.
HEADERS = {
    "env_vars": "ENV", "sys_vars": "SYS", "env_init": "ENVINIT", "sys_init": "SYSINIT",
    "env_trans": "ENVTRANS", "sys_trans": "SYSTRANS", "env_goal": "ENVGOAL", "sys_goal": "SYSGOAL",
}

#: Part of a :class:`Game` -> gr1c's section header.
_PART_HEADERS = {part: HEADERS[kind] for kind, part in PARTS.items()}

# terminal -> how an error message names it, in the order messages list them
_READABLE = {
    "NAME": "a variable", "NUMBER": "a number", "TRUE": "'True'", "FALSE": "'False'",
    "NOT": "'!'", "LPAR": "'('", "RPAR": "')'", "PRIME": "\"'\"", "AND": "'&'", "OR": "'|'",
    "IMPLIES": "'->'", "IFF": "'<->'", "COMPARATOR": "a comparison", "ALWAYS": "'[]'",
    "ALWAYS_EVENTUALLY": "'[]<>'", "AND_ALWAYS": "'& []'",
    "AND_ALWAYS_EVENTUALLY": "'& []<>'", "LBRACK": "'['", "RBRACK": "']'", "COMMA": "','",
    "SEMI": "';'", "ENV_HEAD": "a section such as SYS:", "$END": "the end of the file",
}
_HEADS = {"ENV_HEAD", "SYS_HEAD", "ENVINIT_HEAD", "SYSINIT_HEAD", "ENVTRANS_HEAD",
          "SYSTRANS_HEAD", "ENVGOAL_HEAD", "SYSGOAL_HEAD"}


def _pos(token: Token) -> tuple[int, int]:
    return (token.line, token.column)


def _section(kind: str):
    """The transformer method of one kind of section: ``(kind, header token, items)``, where an
    item is a declaration ``(name, bounds)`` or a formula ``(formula, line)``."""
    def method(self, head, *children):
        body = children[:-1]  # the last child is the ';'
        if kind.endswith("_vars"):
            return (kind, head, list(body))
        if body and isinstance(body[0], list):  # [] / []<> conjuncts
            return (kind, head, body[0])
        return (kind, head, [(f, head.line) for f in body])
    method.__name__ = kind
    return method


@v_args(inline=True)
class _ToAst(Transformer):
    """Parse tree -> :mod:`mrsynth.logic.ast` formulas and the list of sections (stateless)."""

    # ---------------------------------------------------------------- formulas
    def iff_op(self, a, _op, b):
        return ast.Iff(a, b)

    def implies_op(self, a, _op, b):
        return ast.Implies(a, b)

    def and_op(self, a, _op, b):
        return flatten(ast.And, a, b)

    def or_op(self, a, _op, b):
        return flatten(ast.Or, a, b)

    def not_op(self, _op, a):
        return ast.Not(a)

    def true_const(self, _tok):
        return ast.Const(True)

    def false_const(self, _tok):
        return ast.Const(False)

    def parens(self, _open, inner, _close):
        return inner

    def variable(self, name, prime=None):
        return (name, prime is not None)

    def bool_var(self, variable):
        name, primed = variable
        return ast.Var(name.value, primed, pos=_pos(name))

    def comparison(self, variable, op, number):
        name, primed = variable
        return ast.Compare(op.value, ast.IntVar(name.value, primed, pos=_pos(name)),
                           ast.IntConst(int(number.value)))

    def misplaced_temporal(self, op, _inner):
        raise UnsupportedError(
            f"the temporal operator {op.value} is not allowed here", line=op.line,
            column=op.column, expected="[] only at the start of each ENVTRANS/SYSTRANS conjunct, "
            "[]<> at the start of each ENVGOAL/SYSGOAL conjunct")

    # ---------------------------------------------------------------- sections
    def safety(self, *children):
        # '[]', f1, '& []', f2, ...: each conjunct with the line of its operator
        return [(f, op.line) for op, f in zip(children[0::2], children[1::2])]

    liveness = safety

    def boolean(self, name):
        return (name, None)

    def integer(self, name, _lb, lo, _comma, hi, _rb):
        return (name, (lo, hi))

    def start(self, *sections):
        return list(sections)

    env_vars, sys_vars = _section("env_vars"), _section("sys_vars")
    env_init, sys_init = _section("env_init"), _section("sys_init")
    env_trans, sys_trans = _section("env_trans"), _section("sys_trans")
    env_goal, sys_goal = _section("env_goal"), _section("sys_goal")


@functools.lru_cache(maxsize=None)
def _parser() -> Lark:
    return Lark(grammar("spc.lark"), parser="lalr", lexer="contextual", transformer=_ToAst())


def _syntax_error(err: UnexpectedInput, text: str, filename: str | None) -> SpecError:
    if isinstance(err, UnexpectedCharacters):
        return FormulaSyntaxError(f"unexpected character {text[err.pos_in_stream]!r}",
                                  file=filename, line=err.line, column=err.column,
                                  expected=_expected(err.allowed))
    tok = err.token
    at_end = tok.type == "$END" or isinstance(err, UnexpectedEOF)
    expected = set(err.expected or ())
    if at_end:
        lines = text.rstrip().splitlines() or [""]
        line, column = len(lines), len(lines[-1]) + 1
        return FormulaSyntaxError("unexpected end of the file", file=filename, line=line,
                                  column=column, expected=_expected(expected))
    if tok.type == "EVENTUALLY":
        return UnsupportedError(
            "the reachability goal <> f (gr1c's rg) is not a GR(1) goal", file=filename,
            line=tok.line, column=tok.column, expected="[]<> f")
    return FormulaSyntaxError(f"unexpected {tok.value!r}", file=filename, line=tok.line,
                              column=tok.column, expected=_expected(expected))


def _expected(names) -> str | None:
    names = set(names or ())
    if "NAME" in names:  # a formula may start here; [] and []<> only start a conjunct
        names -= {"ALWAYS", "ALWAYS_EVENTUALLY"}
    if names & _HEADS:
        names = (names - _HEADS) | {"ENV_HEAD"}
    shown = [_READABLE[n] for n in _READABLE if n in names]
    return ", ".join(shown) or None


def _check_state_formula(f: ast.Formula, header: str) -> None:
    for atom in ast.atoms(f):
        if atom.primed:
            line, column = atom.pos or (None, None)
            raise TemporalFormError(f"{atom.name}' is not allowed in {header}", line=line,
                                    column=column, expected="a formula over current values "
                                    "(gr1c primes variables only in ENVTRANS and SYSTRANS)")


def read_spc(path_or_text: str | os.PathLike, *, filename: str | None = None,
             init: str = "ALL_ENV_EXIST_SYS_INIT") -> Game:
    """Read a gr1c ``.spc`` file (or its text) into a :class:`~mrsynth.game.game.Game`.

    Parameters
    ----------
    path_or_text
        A path, or the text itself (a string with a line break is text).
    filename
        The name errors report (defaults to the path).
    init
        gr1c's interpretation of the initial conditions (its ``-n`` flag), one of
        :data:`INIT_FLAGS`; gr1c's default ``ALL_ENV_EXIST_SYS_INIT`` is slugs' default.

    Returns
    -------
    Game
        Booleans, and integers ``x [0,n]`` as ``Variable(x, owner, Domain(0, n))``.

    Raises
    ------
    FormulaSyntaxError, UnknownNameError, TemporalFormError, UnsupportedError, SpecError
        Located at the file, line and column of the problem.

    Examples
    --------
    >>> g = read_spc("ENV: x;\\nSYS: y [0,2];\\n"
    ...              "SYSTRANS: [](x' -> y' = 2);\\nSYSGOAL: []<>y = 0;\\n")
    >>> ast.to_text(g.sys_safety[0]), ast.to_text(g.sys_liveness[0])
    ("x' -> (y' = 2)", 'y = 0')
    """
    if init not in INIT_FLAGS:
        raise SpecError(f"unknown gr1c interpretation of initial conditions {init!r}",
                        expected="one of " + ", ".join(INIT_FLAGS))
    text, filename = load_source(path_or_text, filename)
    try:
        sections = _parser().parse(text)
    except UnexpectedInput as err:
        raise _syntax_error(err, text, filename) from None
    except SpecError as err:
        raise err.located(file=filename)
    try:
        return _build(sections, filename, init)
    except SpecError as err:
        raise err.located(file=filename)


def _build(sections, filename: str | None, init: str) -> Game:
    inputs: list[Variable] = []
    outputs: list[Variable] = []
    declared: dict[str, Token] = {}
    parts: dict[str, list[ast.Formula]] = {part: [] for part in PARTS.values()}
    lines: dict[str, list[tuple[int, str]]] = {part: [] for part in PARTS.values()}
    init_heads: dict[str, Token] = {}
    for kind, head, items in sections:
        if kind in ("env_vars", "sys_vars"):
            owner, target = ("env", inputs) if kind == "env_vars" else ("sys", outputs)
            for name, bounds in items:
                if name.value in declared:
                    first = declared[name.value]
                    raise SpecError(f"variable {name.value!r} is declared twice (first on line "
                                    f"{first.line})", line=name.line, column=name.column,
                                    expected="a name not declared before (ENV and SYS share "
                                             "one name space)")
                declared[name.value] = name
                target.append(Variable(name.value, owner, _domain(name, bounds)))
            continue
        header = HEADERS[kind]
        if kind in ("env_init", "sys_init"):
            if kind in init_heads:
                raise SpecError(f"{header} appears twice (first on line "
                                f"{init_heads[kind].line})", line=head.line,
                                column=head.column, expected="one " + header + " section")
            init_heads[kind] = head
        for f, line in items:
            if kind in ("env_init", "sys_init", "env_goal", "sys_goal"):
                _check_state_formula(f, header)
            parts[PARTS[kind]].append(f)
            lines[PARTS[kind]].append((line, ast.to_text(f)))
    if not declared:
        raise SpecError("no variables declared", line=1, column=1,
                        expected="an ENV: or SYS: section with at least one variable")
    semantics = _initial_conditions(parts, lines, inputs, outputs, init, init_heads)
    name = Path(filename).stem if filename else "game"
    game = Game(inputs=tuple(inputs), outputs=tuple(outputs),
                **{part: tuple(fs) for part, fs in parts.items()},
                init_semantics=semantics, name=name or "game",
                meta={"format": "spc", "file": filename, "gr1c_init": init, "lines": lines})
    try:
        game.validate()
    except SpecError as err:
        # the game's part names, in gr1c's words
        for part, header in _PART_HEADERS.items():
            err.message = err.message.replace(f" in {part}", f" in {header}")
        raise
    return game


def _domain(name: Token, bounds) -> Domain | None:
    if bounds is None:
        return None
    lo, hi = bounds
    if int(lo.value) != 0:
        raise SpecError(f"the lower bound of {name.value!r} is {lo.value}", line=lo.line,
                        column=lo.column, expected="0: gr1c's integers range over [0,n]")
    return Domain(0, int(hi.value))


def _initial_conditions(parts, lines, inputs, outputs, init: str, heads) -> InitSemantics:
    """Apply gr1c's interpretation ``init`` to the initial parts; return mrsynth's semantics."""
    names = {"env_init": {v.name for v in inputs}, "sys_init": {v.name for v in outputs}}
    if init == "ALL_ENV_EXIST_SYS_INIT":
        for part, owner in (("env_init", "ENV"), ("sys_init", "SYS")):
            for f in parts[part]:
                for atom in ast.atoms(f):
                    if atom.name not in names[part] and atom.name in (names["env_init"]
                                                                      | names["sys_init"]):
                        line, column = atom.pos or (None, None)
                        article = "an" if owner == "ENV" else "a"
                        raise TemporalFormError(
                            f"{atom.name} is not {article} {owner} variable: gr1c's default "
                            f"interpretation of initial conditions, ALL_ENV_EXIST_SYS_INIT, "
                            f"allows only {owner} variables in {HEADERS[part]}", line=line,
                            column=column, expected=f"{owner} variables only (read_spc's "
                            "init='ALL_INIT' takes any variable in either)")
        return InitSemantics.FORALL_EXISTS
    if init == "ONE_SIDE_INIT":
        if "env_init" in heads and "sys_init" in heads and parts["env_init"] \
                and parts["sys_init"]:
            head = heads["sys_init"]
            raise SpecError("ONE_SIDE_INIT allows only one of ENVINIT and SYSINIT to be "
                            "nonempty", line=head.line, column=head.column)
        if parts["sys_init"]:
            head = heads["sys_init"]
            raise UnsupportedError(
                "ONE_SIDE_INIT with a nonempty SYSINIT (the system picks some initial state) "
                "is not supported by mrsynth", line=head.line, column=head.column,
                expected="ALL_ENV_EXIST_SYS_INIT or ALL_INIT")
    # ALL_INIT, and ONE_SIDE_INIT with ENVINIT only: every state satisfying both initial
    # conditions must be winning.  Only their conjunction matters, so an ENVINIT that mentions
    # SYS variables is read as part of theta_s (mrsynth's theta_e reads inputs only).
    env_names = names["env_init"]
    if any(atom.name not in env_names for f in parts["env_init"] for atom in ast.atoms(f)):
        for where in (parts, lines):
            where["sys_init"] = where["env_init"] + where["sys_init"]
            where["env_init"] = []
    return InitSemantics.ROBOTICS
