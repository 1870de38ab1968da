"""Bounded synthesis: the controller with the fewest memory states, found with SAT, SMT and QBF.

For ``k = 1, 2, ...`` ask whether a controller with ``k`` memory states wins the GR(1) game, and
stop at the first yes (Schewe and Finkbeiner 2007).  The question is a satisfiability problem
over the controller and an *annotation* of its run graph that certifies it wins, in the two
encodings of BoSy (Faymonville, Finkbeiner, Rabe, Tentrup 2017): explicit over the game's states
(SAT, python-sat) and input-symbolic with uninterpreted functions (SMT, z3).

>>> from mrsynth.bounded import bounded_synthesize           # doctest: +SKIP
>>> result = bounded_synthesize(bitgame, solver="pysat")      # doctest: +SKIP
>>> result.stats["memory_states"], result.stats["strategy_states"]   # doctest: +SKIP

The controller
--------------
A controller with ``k`` memory states is a Mealy machine that reads the environment's move before
it answers (slugs' turn order): a transition function ``delta(m, s, x') = (m', y')`` on memory
states ``m < k`` and game states ``s = (x, y)``, and an initial choice, per initial obligation, of
a state and a memory state (``FORALL_EXISTS``: for every ``x0`` with theta_e, an ``y0`` with
theta_s and ``m0``; ``ROBOTICS``: ``m0`` for every state with theta_e and theta_s).  Choosing
``m0`` with the initial state is the Mealy reading of the first step, in which the machine leaves
its initial state on reading ``x0``; it is also how :class:`~mrsynth.controller.strategy.Strategy` starts
(initial nodes are ``(state, memory)`` pairs).  ``k`` counts memory states; the explicit strategy
of a controller has one node per reachable ``(state, memory)`` pair, reported separately as
``strategy_states``.  The fixpoint strategy of :mod:`mrsynth.solvers.extract` is such a machine
whose memory is the goal counter, so ``k`` is at most the number of goal counters it uses.

The annotation
--------------
The run graph of a controller has the nodes ``(m, s)`` reachable from its initial choices and an
edge for every environment move allowed by rho_e; goals are read on its edges.  Safety is built
in (the controller only picks replies allowed by rho_s, into the winning region ``Z``).  The
controller wins iff no cycle of the run graph visits every environment goal and misses some
system goal; since ``(/\\_i GF J^e_i) -> (/\\_j GF J^s_j)`` is the conjunction over ``j`` of
``(/\\_i GF J^e_i) -> GF J^s_j``, this is, for every system goal ``j`` separately: *no cycle
avoiding J^s_j visits every J^e_i*.

For each ``j`` the annotation gives every reachable node a rank ``r_j(n)`` (a bounded natural
number) and a nonempty set ``w_j(n)`` of environment goals it *waits for*, such that on every
edge ``n -> n'`` that does not satisfy ``J^s_j``, either

* ``r_j(n') < r_j(n)`` (progress), or
* ``r_j(n') = r_j(n)``, ``w_j(n') = w_j(n)`` and the edge satisfies no goal in ``w_j(n)``
  (waiting).

Edges satisfying ``J^s_j`` are unconstrained (they reset the measure).  This is the GR(1)
fixpoint's own certificate made explicit: ``r_j`` is the rank of the mu-iteration ``Y`` and
``w_j`` the index ``i`` of the ``nu X`` the state is in.  No counter per ``(j, i)`` pair and no
degeneralisation of the assumptions (a round-robin counter over the ``J^e_i``) are needed.

*Sound.*  Take a cycle that misses ``J^s_j``.  Ranks never increase along it and it returns to its
start, so all its edges are waiting edges: ``w_j`` is one nonempty set ``W`` all along the cycle,
and no edge of the cycle satisfies a goal of ``W``.  The cycle misses some ``J^e_i``.

*Complete.*  Let a controller win.  Remove the edges satisfying ``J^s_j`` from its run graph and
take the strongly connected components.  The internal edges of a component ``C`` lie on one
closed walk, which misses ``J^s_j``; as the controller wins, that walk, and so ``C``, misses some
environment goal ``i_C``.  Number the components in reverse topological order and let ``r_j``
be the number of ``n``'s component and ``w_j(n) = {i_C}``: edges between components decrease the
rank, edges inside ``C`` wait for ``i_C``.  The ranks take at most as many values as the run
graph has nodes, ``k * |Z|``, so ranks of ``ceil(log2(k |Z|))`` bits never exclude a
controller, and the encoding is exact: unsatisfiable for ``k`` means no ``k``-state controller.

Both encodings also keep BoSy's reachability annotation (``reach(m, s)``): the constraints are
required only on reachable nodes, which matters, since a small controller usually wins only from
the states it actually visits.

The encodings
-------------
``pysat`` (:mod:`~mrsynth.bounded.sat_encoding`)
    Explicit over the winning part of the game reachable from the initial states
    (:mod:`~mrsynth.bounded.graph`): one Boolean per choice of reply and next memory per
    ``(m, s, x')``, pysat's cardinality encodings.  Refinements that keep it exact: rankings only
    inside the strongly connected components (of the game graph without ``J^s_j``) that meet
    every environment goal, the only place a bad cycle can be, with as many rank values as ``k``
    times the largest of them; rankings added lazily, on the edges of the bad cycles of candidate
    controllers; and ranks tried first in the order encoding with 8 values (which CDCL solvers
    propagate far better than binary comparators: Example 1 one robot at a time is solved in
    minutes instead of not in a quarter of an hour), and only when that is unsatisfiable in the
    complete binary encoding.  A controller found with few rank values is as good as any (it is
    checked on its run graph); only "unsatisfiable" needs the complete ranks.  After the
    smallest ``k`` the number of reachable nodes is minimised too (an incremental totalizer over
    the ``reach`` variables), and proved minimal with the complete ranks.
``z3`` (:mod:`~mrsynth.bounded.smt_encoding`)
    Input-symbolic: the controller's output and memory functions, ``reach``, ranks and waiting
    sets are uninterpreted functions over the state and input bits, constrained by one
    quantified formula per memory state; the winning region prunes it as a z3 term.
``qbf`` (:mod:`~mrsynth.bounded.qbf_encoding`)
    FFRT's QBF encoding: the controller's states explicit, each labelled (outermost block) with
    the game state it stands for, its rank and waiting sets; the environment's move universal;
    the reply and successor existential inside it (DepQBF through pyqbf, the ``qbf`` extra).
    Nothing of the game is listed.  The bound is on the controller's states (its strategy's
    nodes), as in FFRT, so it minimises nodes over all controllers, not memory.
``explicit`` (:mod:`~mrsynth.bounded.search`)
    Exhaustive search over the machines, lazily along the run graph, for tiny games: the
    reference the encodings are tested against.

Unrealizable games are reported at once from the fixpoint (with the fixpoint's
counterstrategy); no ``k`` is tried.

References
----------
S. Schewe, B. Finkbeiner. Bounded synthesis. ATVA 2007, LNCS 4762, 474-488.
P. Faymonville, B. Finkbeiner, M. N. Rabe, L. Tentrup. Encodings of bounded synthesis.
TACAS 2017, LNCS 10205, 354-370.
N. Piterman, A. Pnueli, Y. Sa'ar. Synthesis of Reactive(1) Designs. VMCAI 2006.
R. Bloem, B. Jobstmann, N. Piterman, A. Pnueli, Y. Sa'ar. Synthesis of Reactive(1) designs.
JCSS 78(3):911-938, 2012.
"""

from .machine import Machine, bad_component, run_graph, to_strategy
from .synthesis import ENCODINGS, bounded_synthesize

__all__ = ["ENCODINGS", "Machine", "bad_component", "bounded_synthesize", "run_graph",
           "to_strategy"]
