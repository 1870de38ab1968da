"""No CUDD manager is left to Python's cyclic collector by synthesis on bdd.

A BDD held in a reference cycle (a recursive closure over BDD nodes, an object holding its back
end) is freed by the collector, which may clear the manager before its nodes: dd then reports
"Still N nodes referenced upon shutdown" from ``BDD.__dealloc__`` at an arbitrary later moment.
Every controller form and its expansion are made here and the garbage inspected.
"""

from __future__ import annotations

import gc

import pytest

import hand_solved
from mrsynth.game.bits import bit_blast
from mrsynth.solvers import synthesize

dd_cudd = pytest.importorskip("dd.cudd")

GAMES = [hand_solved.two_goals_need_memory, hand_solved.chase_environment_integer,
         hand_solved.wrong_assumption]


def _managers_in_cycles(make) -> int:
    """How many managers the collector finds in cycles after ``make()`` ran and was dropped."""
    enabled = gc.isenabled()
    gc.collect()
    gc.disable()
    try:
        make()
        gc.set_debug(gc.DEBUG_SAVEALL)
        gc.collect()
        found = sum(isinstance(o, dd_cudd.BDD) for o in gc.garbage)
    finally:
        gc.set_debug(0)
        gc.garbage.clear()
        if enabled:
            gc.enable()
    return found


@pytest.mark.parametrize("controller", ["explicit", "symbolic"])
@pytest.mark.parametrize("game", GAMES, ids=lambda f: f.__name__)
def test_no_manager_left_in_a_cycle(game, controller):
    def make():
        result = synthesize(bit_blast(game(), "binary"), "bdd", controller=controller)
        if result.symbolic is not None and result.realizable:
            result.symbolic.expand()

    assert _managers_in_cycles(make) == 0
