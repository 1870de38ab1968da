"""The solvers a comparison can run: mrsynth's back ends, their option variants, and peer tools.

Each entry of :data:`BACKENDS` names what solves the game and how; the peers (``omega``,
``slugs``) live in their own modules and are imported lazily, so a peer that is not installed
only matters when it is asked for.  Every solve function has the signature
``solve(bitgame, *, strategy) -> SynthesisResult``.

Examples
--------
>>> BACKENDS["z3-qe"].options
{'cpre_method': 'qe'}
>>> [name for name, b in BACKENDS.items() if b.peer]
['omega', 'slugs']
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass, field
from typing import Any

from ..errors import MrsynthError, SolverError
from ..solvers import AUTO, SOLVERS, get_backend


@dataclass(frozen=True)
class CompareBackend:
    """One column of a comparison: a solver and the options it runs with.

    Attributes
    ----------
    name
        The name used on the command line and in result rows.
    solver
        The :data:`mrsynth.solvers.SOLVERS` name (for mrsynth's own back ends).
    options
        Keyword options of the mrsynth back end.
    peer
        ``"module:function"`` of a peer tool's solve function; ``None`` for mrsynth's back ends.
    description
        One line for ``--help``.
    """

    name: str
    solver: str | None = None
    options: dict[str, Any] = field(default_factory=dict)
    peer: str | None = None
    description: str = ""

    @property
    def is_peer(self) -> bool:
        return self.peer is not None


def _registry() -> dict[str, CompareBackend]:
    out = {name: CompareBackend(name, solver=name, description=f"mrsynth's {name} back end")
           for name in SOLVERS}
    out["auto"] = CompareBackend("auto", solver="auto",
                                 description="the back end mrsynth picks for the game (--solver auto)")
    out["z3-qe"] = CompareBackend("z3-qe", solver="z3", options={"cpre_method": "qe"},
                                  description="mrsynth's z3 back end, cpre by quantifier "
                                              "elimination")
    out["bdd-partitioned"] = CompareBackend(
        "bdd-partitioned", solver="bdd", options={"relation": "partitioned"},
        description="mrsynth's bdd back end, cpre on clustered conjuncts with early quantification")
    out["bdd-reorder"] = CompareBackend(
        "bdd-reorder", solver="bdd", options={"reorder": True},
        description="mrsynth's bdd back end with CUDD's dynamic reordering (group sifting)")
    out["omega"] = CompareBackend("omega", peer="mrsynth.comparison.omega_peer:solve",
                                  description="TuLiP's omega (BDDs on dd), peer")
    out["slugs"] = CompareBackend("slugs", peer="mrsynth.comparison.slugs_peer:solve",
                                  description="the slugs binary on PATH, peer")
    return out


#: every solver a comparison knows, by name
BACKENDS: dict[str, CompareBackend] = _registry()

#: what ``mrsynth compare`` runs when no ``--solvers`` are given: mrsynth's own back ends
DEFAULT_BACKENDS: tuple[str, ...] = tuple(SOLVERS)

#: the peer tools
PEERS: tuple[str, ...] = tuple(name for name, b in BACKENDS.items() if b.is_peer)


def get(name: str) -> CompareBackend:
    """The entry named ``name``.

    Raises
    ------
    MrsynthError
        For an unknown name.
    """
    try:
        return BACKENDS[name]
    except KeyError:
        raise MrsynthError(f"unknown solver {name!r} (choose from {', '.join(BACKENDS)})"
                           ) from None


def peer_function(backend: CompareBackend):
    """The solve function of a peer (imports its module)."""
    module, function = backend.peer.split(":")
    return getattr(importlib.import_module(module), function)


def unavailable_reason(name: str) -> str | None:
    """Why the solver ``name`` cannot run here (a peer not installed), or ``None`` when it can."""
    backend = get(name)
    if not backend.is_peer:

        if backend.solver == AUTO:
            return None
        try:
            get_backend(backend.solver)
        except SolverError as err:
            return str(err)
        return None
    module = importlib.import_module(backend.peer.split(":")[0])
    return module.unavailable_reason()
