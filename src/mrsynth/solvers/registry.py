"""The registry of back ends: name -> class, imported lazily.

Each entry names the module and class; :func:`get_backend` imports it on first use, so a missing
optional solver library only matters when that back end is asked for.
"""

from __future__ import annotations

import importlib
from typing import Type

from ..errors import SolverError
from .base import Backend

_BACKENDS: dict[str, tuple[str, str]] = {
    "explicit": ("mrsynth.solvers.explicit_backend", "ExplicitBackend"),
    "pysat": ("mrsynth.solvers.pysat_backend", "PysatBackend"),
    "z3": ("mrsynth.solvers.z3_backend", "Z3Backend"),
    "bdd": ("mrsynth.solvers.bdd_backend", "BddBackend"),
}

SOLVERS: tuple[str, ...] = tuple(_BACKENDS)

#: back ends on optional libraries (the extras of pyproject.toml): named on request, left out of
#: ``compare``'s default set and of ``auto``.  interpolation and qbf are measured slower than the
#: four above on every game of experiments/results/qbf_methods.md; oxidd is the bdd back end's
#: algorithms on another BDD engine (experiments/results/oxidd_backend.md)
_METHODS: dict[str, tuple[str, str]] = {
    "interpolation": ("mrsynth.solvers.interpolation_backend", "InterpolationBackend"),
    "qbf": ("mrsynth.solvers.qbf_backend", "QbfBackend"),
    "oxidd": ("mrsynth.solvers.oxidd_backend", "OxiddBackend"),
}
METHODS: tuple[str, ...] = tuple(_METHODS)

#: what a user may name: every back end, or ``auto`` (:mod:`mrsynth.solvers.auto`)
SOLVER_CHOICES: tuple[str, ...] = ("auto",) + SOLVERS + METHODS

#: the back end used when none is named (the command line, the Python API, compare)
DEFAULT_SOLVER = "auto"


def get_backend(name: str) -> Type[Backend]:
    """The back-end class registered under ``name``.

    Raises
    ------
    SolverError
        For an unknown name or a back end whose library does not import.
    """
    try:
        module, cls = _BACKENDS[name] if name in _BACKENDS else _METHODS[name]
    except KeyError:
        raise SolverError(f"unknown solver {name!r} (choose from "
                          f"{', '.join(SOLVERS + METHODS)})") from None
    try:
        return getattr(importlib.import_module(module), cls)
    except ImportError as exc:
        raise SolverError(f"back end {name!r} is not available: {exc}") from exc


def available() -> list[str]:
    """The names of the back ends that import cleanly."""
    out = []
    for name in SOLVERS:
        try:
            get_backend(name)
        except SolverError:
            continue
        out.append(name)
    return out
