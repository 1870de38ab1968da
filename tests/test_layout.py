"""The package's house rules, read from the code with :mod:`ast`.

* no import circle between the package's modules (imports under ``if TYPE_CHECKING`` are for
  annotations only and do not count);
* no module imports a private name (``_x``) of another;
* the root of ``src/mrsynth`` holds only ``__init__.py``, the API module and ``errors.py``;
* internal imports stand at the top of a module: inside a function only the heavy optional
  libraries are imported, where lazy import is the point (start-up time).
"""

from __future__ import annotations

import ast
from pathlib import Path

import networkx as nx
import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "src" / "mrsynth"

#: third-party libraries a module may import inside a function (lazily, where used)
LAZY_LIBRARIES = {"dd", "z3", "pysat", "pymunk", "matplotlib", "dask", "distributed", "networkx",
                  "numpy", "PIL", "omega", "psutil", "tqdm", "lark", "yaml", "cvc5", "pyqbf"}


def module_name(path: Path, package: Path) -> str:
    parts = list(path.relative_to(package.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def modules(package: Path = PACKAGE) -> dict[str, tuple[Path, ast.Module]]:
    return {module_name(p, package): (p, ast.parse(p.read_text(encoding="utf-8"), str(p)))
            for p in sorted(package.rglob("*.py"))}


def is_type_checking(node: ast.If) -> bool:
    test = node.test
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING")


def runtime_imports(tree: ast.Module):
    """``(node, at_top)`` for every import not under ``if TYPE_CHECKING``."""
    skipped: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and is_type_checking(node):
            skipped.update(id(n) for n in ast.walk(node))
    top = {id(n) for n in tree.body}
    for node in ast.walk(tree):
        if isinstance(node, (ast.Import, ast.ImportFrom)) and id(node) not in skipped:
            yield node, id(node) in top


def absolute(module: str, path: Path, node: ast.ImportFrom) -> str:
    if not node.level:
        return node.module or ""
    base = module.split(".") if path.name == "__init__.py" else module.split(".")[:-1]
    if node.level > 1:
        base = base[: len(base) - (node.level - 1)]
    return ".".join(base + ([node.module] if node.module else []))


def import_edges(mods):
    """``(importer, imported, names, at_top)`` for every import of one of the package's modules."""
    for name, (path, tree) in mods.items():
        for node, at_top in runtime_imports(tree):
            if isinstance(node, ast.Import):
                for alias in node.names:
                    if alias.name in mods:
                        yield name, alias.name, (), at_top
                continue
            target = absolute(name, path, node)
            if target not in mods:
                continue
            for alias in node.names:
                sub = f"{target}.{alias.name}"
                yield name, sub if sub in mods else target, (alias.name,), at_top


def test_the_checks_see_the_package():
    mods = modules()
    assert {"mrsynth", "mrsynth.api", "mrsynth.solvers.fixpoint"} <= set(mods)
    edges = list(import_edges(mods))
    assert ("mrsynth.cli.__main__", "mrsynth.cli.app", ("main",), True) in edges


def test_no_import_circle():
    assert circles(modules()) == []


def test_no_private_name_imported_across_modules():
    assert private_imports(modules()) == []


def test_root_holds_only_the_front_door():
    loose = sorted(p.name for p in PACKAGE.glob("*.py"))
    assert loose == ["__init__.py", "api.py", "errors.py"]


def test_imports_inside_functions_are_heavy_libraries_only():
    assert hidden_imports(modules()) == []


def hidden_imports(mods) -> list[str]:
    hidden = []
    for name, (path, tree) in mods.items():
        for node, at_top in runtime_imports(tree):
            if at_top:
                continue
            if isinstance(node, ast.ImportFrom):
                roots = [node.module.split(".")[0]] if node.level == 0 and node.module else []
                internal = node.level > 0 or (node.module or "").startswith("mrsynth")
            else:
                roots = [a.name.split(".")[0] for a in node.names]
                internal = any(r == "mrsynth" for r in roots)
            if internal or not set(roots) <= LAZY_LIBRARIES:
                hidden.append(f"{name}:{node.lineno}: {ast.unparse(node)}")
    return hidden


def private_imports(mods) -> list[str]:
    return [f"{importer} imports {names[0]} from {imported}"
            for importer, imported, names, _ in import_edges(mods)
            if names and names[0].startswith("_") and not names[0].startswith("__")]


def circles(mods) -> list[list[str]]:
    graph = nx.DiGraph((i, t) for i, t, _, _ in import_edges(mods) if i != t)
    return [sorted(c) for c in nx.strongly_connected_components(graph) if len(c) > 1]


def made_up_package(tmp_path: Path, files: dict[str, str]) -> Path:
    pkg = tmp_path / "pkg"
    pkg.mkdir()
    for name, text in {"__init__.py": "", **files}.items():
        (pkg / name).write_text(text)
    return pkg


def test_the_checks_can_fail(tmp_path):
    """On a made-up package: a private name, a circle, a hidden import are each caught."""
    pkg = made_up_package(tmp_path, {
        "a.py": "from . import b\nfrom ._x import y\nfrom .b import _y\n",
        "b.py": "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from . import c\n"
                "_y = 1\n\ndef f():\n    from .a import y\n    import numpy\n",
        "c.py": "from . import b\n",
        "_x.py": "y = 1\n",
    })
    mods = modules(pkg)
    assert private_imports(mods) == ["pkg.a imports _y from pkg.b"]
    assert circles(mods) == [["pkg.a", "pkg.b"]]  # b -> c only under TYPE_CHECKING
    assert hidden_imports(mods) == ["pkg.b:7: from .a import y"]  # numpy may wait
