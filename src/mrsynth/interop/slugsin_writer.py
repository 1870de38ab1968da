"""Writer of slugs' plain input format, ``.slugsin``, from a bit-level game.

The variables are the bits of a :class:`~mrsynth.game.bits.BitGame` (slugs' own names
``x@0.lo.hi``, ``x@1``, ... for binary integers; ``x@=label`` for one-hot ones), one formula a
line in prefix notation over ``! & | ^ 0 1``: ``a -> b`` is written ``| ! a b``, ``a <-> b`` is
``! ^ a b``, and ``AtMostOne`` / ``ExactlyOne`` become a sequential counter (``any_i`` = one of the
first ``i`` holds, and no ``a_i`` meets ``any_{i-1}``), linear in the number of arguments.
A subformula that occurs more than once in a line is written once, into a memory buffer
``$ N ...``, and referred to with ``? i`` (structurally equal subformulas are found by hashing).
"""

from __future__ import annotations

from ..errors import SpecError
from ..logic import ast
from ..game.bits import BitGame
from ..game.game import Game
from .sections import HEADERS, formula_sections, header_comments
from .slugsin import OPERATOR_TOKENS


def _check_name(name: str) -> None:
    if (len(name.split()) != 1 or name != name.strip() or name in OPERATOR_TOKENS or "'" in name
            or name[0] in "#["):
        raise SpecError(f"bit name {name!r} cannot be written in slugsin",
                        expected="one word without \"'\", not an operator (! & | ^ $ ? 0 1) "
                                 "and not starting with # or [")


def _counter(args: tuple, exactly: bool) -> ast.Formula:
    """``AtMostOne(args)`` / ``ExactlyOne(args)`` as a sequential counter sharing ``any_i``."""
    if not args:
        return ast.Const(not exactly)
    if len(args) == 1:
        return args[0] if exactly else ast.Const(True)
    seen = args[0]
    exclusions = []
    for a in args[1:]:
        exclusions.append(ast.Not(ast.And((a, seen))))
        seen = ast.Or((a, seen))
    return ast.And(tuple(exclusions) + ((seen,) if exactly else ()))


def _lower(f: ast.Formula, memo: dict[int, ast.Formula]) -> ast.Formula:
    """Expand cardinality constraints; refuse finite-domain atoms."""
    done = memo.get(id(f))
    if done is not None:
        return done
    if isinstance(f, (ast.Const, ast.Var)):
        out = f
    elif isinstance(f, ast.Not):
        out = ast.Not(_lower(f.arg, memo))
    elif isinstance(f, (ast.And, ast.Or)):
        out = type(f)(tuple(_lower(a, memo) for a in f.args))
    elif isinstance(f, (ast.AtMostOne, ast.ExactlyOne)):
        out = _counter(tuple(_lower(a, memo) for a in f.args), isinstance(f, ast.ExactlyOne))
    elif isinstance(f, (ast.Implies, ast.Iff, ast.Xor)):
        out = type(f)(_lower(f.left, memo), _lower(f.right, memo))
    else:
        raise SpecError(f"not a bit-level formula: {f!r}",
                        expected="Boolean operators over bits (bit-blast the game first)")
    memo[id(f)] = out
    return out


def _children(node) -> tuple:
    if isinstance(node, ast.Not):
        return (node.arg,)
    if isinstance(node, (ast.And, ast.Or)):
        return node.args
    if isinstance(node, (ast.Implies, ast.Iff, ast.Xor)):
        return (node.left, node.right)
    return ()


def _label(node) -> tuple:
    if isinstance(node, ast.Var):
        return ("var", node.name, node.primed)
    if isinstance(node, ast.Const):
        return ("const", node.value)
    return (type(node).__name__,)


def _intern(root) -> tuple[int, list, list[tuple[int, ...]]]:
    """Hash-cons ``root``: canonical index of the root, representative nodes, children indices.

    Indices are given in post-order, so children come before their parents.
    """
    index_of_obj: dict[int, int] = {}
    index_of_key: dict[tuple, int] = {}
    nodes: list = []
    kids: list[tuple[int, ...]] = []
    stack = [(root, False)]
    while stack:
        node, expanded = stack.pop()
        if id(node) in index_of_obj:
            continue
        children = _children(node)
        if not expanded:
            stack.append((node, True))
            stack.extend((c, False) for c in reversed(children) if id(c) not in index_of_obj)
            continue
        child_ids = tuple(index_of_obj[id(c)] for c in children)
        key = (_label(node), child_ids)
        idx = index_of_key.get(key)
        if idx is None:
            idx = index_of_key[key] = len(nodes)
            nodes.append(node)
            kids.append(child_ids)
        index_of_obj[id(node)] = idx
    return index_of_obj[id(root)], nodes, kids


def _cheap(node) -> bool:
    if isinstance(node, (ast.Var, ast.Const)):
        return True
    return isinstance(node, ast.Not) and isinstance(node.arg, (ast.Var, ast.Const))


def to_slugsin(f: ast.Formula) -> str:
    """One bit-level formula in slugsin's prefix notation, sharing repeated subformulas.

    Examples
    --------
    >>> a, b = ast.Var("a"), ast.Var("b", primed=True)
    >>> to_slugsin(ast.Implies(a, b))
    "| ! a b'"
    >>> to_slugsin(ast.And((ast.Or((a, b)), ast.Not(ast.Or((a, b))))))
    "$ 2 | a b' & ? 0 ! ? 0"
    """
    root, nodes, kids = _intern(_lower(f, {}))
    refs = [0] * len(nodes)
    refs[root] += 1
    for child_ids in kids:
        for c in child_ids:
            refs[c] += 1
    shared = [i for i in range(len(nodes)) if refs[i] >= 2 and not _cheap(nodes[i])]
    slot = {i: k for k, i in enumerate(shared)}

    def emit(top: int, tokens: list[str]) -> None:
        stack = [(top, True)]
        while stack:
            i, defining = stack.pop()
            if not defining and i in slot:
                tokens.append(f"? {slot[i]}")
                continue
            node, children = nodes[i], kids[i]
            if isinstance(node, ast.Const):
                tokens.append("1" if node.value else "0")
                continue
            if isinstance(node, ast.Var):
                tokens.append(node.name + ("'" if node.primed else ""))
                continue
            if isinstance(node, (ast.And, ast.Or)):
                if not children:
                    tokens.append("1" if isinstance(node, ast.And) else "0")
                    continue
                tokens.extend(["&" if isinstance(node, ast.And) else "|"] * (len(children) - 1))
            elif isinstance(node, ast.Not):
                tokens.append("!")
            elif isinstance(node, ast.Xor):
                tokens.append("^")
            elif isinstance(node, ast.Implies):
                tokens.extend(("|", "!"))
            elif isinstance(node, ast.Iff):
                tokens.extend(("!", "^"))
            stack.extend((c, False) for c in reversed(children))

    tokens: list[str] = []
    if shared:
        tokens.extend(("$", str(len(shared) + 1)))
        for i in shared:
            emit(i, tokens)
    emit(root, tokens)
    return " ".join(tokens)


def write_slugsin(bitgame: BitGame | Game) -> str:
    """The ``.slugsin`` text of a bit-level game.

    Parameters
    ----------
    bitgame
        A :class:`~mrsynth.game.bits.BitGame` (its Boolean :attr:`~BitGame.game` is written), or a
        :class:`~mrsynth.game.game.Game` whose variables are all Boolean.

    Returns
    -------
    str
        The file's text, readable by slugs and by :func:`~mrsynth.interop.read_slugsin`, which
        gives back the same bits and, formula by formula, equivalent formulas.

    Raises
    ------
    SpecError
        A non-Boolean variable or formula, or a bit name slugs cannot read.
    """
    layouts = ()
    if isinstance(bitgame, BitGame):
        game, layouts = bitgame.game, bitgame.layouts
    elif isinstance(bitgame, Game):
        game = bitgame
        if not all(v.is_bool for v in game.variables):
            raise SpecError("write_slugsin needs a bit-level game",
                            expected="a BitGame (bit_blast the game) or a Boolean Game")
    else:
        raise TypeError(f"write_slugsin takes a BitGame, not {type(bitgame).__name__}")
    game.validate()
    out = header_comments(game, format_name="slugsin")
    for lay in layouts:
        dom = lay.variable.domain
        if dom is not None:
            out.append(f"# {lay.variable.name} ({lay.variable.owner}, {dom.lo}...{dom.hi}, "
                       f"{lay.encoding}): " + " ".join(lay.bits))
    out.append("")
    for part, group in (("inputs", game.inputs), ("outputs", game.outputs)):
        out.append(HEADERS[part])
        for var in group:
            _check_name(var.name)
            out.append(var.name)
        out.append("")
    out.extend(formula_sections(game, to_slugsin))
    return "\n".join(out)
