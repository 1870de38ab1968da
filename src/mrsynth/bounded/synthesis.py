"""The driver of bounded synthesis: the smallest k for which a k-state controller wins.

See the package docstring (:mod:`mrsynth.bounded`) for the encodings and why they are exact.
"""

from __future__ import annotations

import logging
import time
from typing import Any

from ..errors import GameTooLargeError, SolverError
from ..game.bits import BitGame
from ..game.game import InitSemantics
from ..solvers.extract import extract_counterstrategy, extract_strategy
from ..solvers.fixpoint import env_winning_region, winning_region
from ..solvers.registry import get_backend
from ..solvers.synthesis import SynthesisResult, is_realizable
from .graph import initial_groups, winning_graph
from .machine import Machine, fixpoint_machine_size, to_strategy
from .qbf_encoding import QbfEncoding, solve_depqbf
from .sat_encoding import dangerous_components, rank_schedule, ranks_needed
from .sat_search import SatSearch
from .search import ExhaustiveSearch
from .smt_encoding import SmtEncoding, solve_smt
from .timeout import Timeout

log = logging.getLogger(__name__)

ENCODINGS: tuple[str, ...] = ("pysat", "z3", "explicit", "qbf")
"""The encodings :func:`bounded_synthesize` offers."""

CHOICES: tuple[str, ...] = ("auto",) + ENCODINGS
"""What its ``solver`` argument takes: an encoding, or ``auto``, which takes the explicit-state
SAT encoding (``pysat``) and, when the winning part of the game is too large to list, the
input-symbolic SMT encoding (``z3``)."""


def _check_arguments(solver, max_states, timeout) -> None:
    if solver not in CHOICES:
        raise SolverError(f"unknown bounded synthesis encoding {solver!r} "
                          f"(choose from {', '.join(CHOICES)})")
    if max_states is not None and (isinstance(max_states, bool) or not isinstance(max_states, int)
                                   or max_states < 1):
        raise SolverError(f"max_states must be a positive integer or None, not {max_states!r}")
    if timeout is not None and (isinstance(timeout, bool) or not isinstance(timeout, (int, float))
                                or not timeout > 0):      # "not > 0" also refuses NaN
        raise SolverError(f"timeout must be a positive number of seconds or None, not {timeout!r}")


def _fixpoint_backend(bitgame: BitGame, solver: str, fixpoint_solver: str | None, prune: bool):
    if fixpoint_solver is None:
        # the explicit encodings list the winning part of the game with the BDD back end's
        # queries; the z3 encoding prunes with the z3 back end's winning region, or needs only
        # the answer
        fixpoint_solver = "z3" if solver == "z3" and prune else "bdd"
        return fixpoint_solver, get_backend(fixpoint_solver)(bitgame)
    if solver == "z3" and prune and fixpoint_solver != "z3":
        raise SolverError("pruning the z3 encoding needs the winning region from the z3 back end")
    return fixpoint_solver, get_backend(fixpoint_solver)(bitgame)


def bounded_synthesize(bitgame: BitGame, *, solver: str = "auto", max_states: int | None = None,
                       timeout: float | None = None, fixpoint_solver: str | None = None,
                       minimize_strategy: bool = True, lazy: bool = True,
                       sat_solver: str = "cadical195", prune: bool = False) -> SynthesisResult:
    """Find a controller with the fewest memory states by bounded synthesis.

    For ``k = 1, 2, ...`` the question "is there a controller with ``k`` memory states" is put
    to a solver (Schewe, Finkbeiner 2007; BoSy's encodings, Faymonville et al. 2017); the first
    ``k`` answered yes is the smallest.  The GR(1) winning region is computed first: an
    unrealizable game is reported at once, and a realizable one gives the fixpoint strategy,
    whose number of goal counters bounds ``k`` from above.

    Parameters
    ----------
    bitgame
        The bit-level game.
    solver
        ``"auto"`` (default): ``"pysat"``, or ``"z3"`` when the winning part of the game is too
        large to list (``stats["auto"]`` says which and why);
        ``"pysat"``: the explicit-state SAT encoding (:mod:`~mrsynth.bounded.sat_encoding`);
        ``"z3"``: the input-symbolic SMT encoding (:mod:`~mrsynth.bounded.smt_encoding`);
        ``"explicit"``: exhaustive search over machines (:mod:`~mrsynth.bounded.search`), the
        reference for tiny games;
        ``"qbf"``: the QBF encoding with the controller's states explicit and the inputs
        symbolic (:mod:`~mrsynth.bounded.qbf_encoding`, DepQBF through pyqbf), which minimises
        the controller's states (its strategy's nodes) rather than its memory.
    max_states
        The largest ``k`` to try (default: up to the fixpoint strategy's memory, where a
        controller is sure to exist); for ``"qbf"`` the largest number of controller states.
    timeout
        Seconds for the whole call (the winning region is computed regardless; the solver calls
        after it are interrupted).
    fixpoint_solver
        The back end computing the winning region (default: ``explicit``, falling back to
        ``pysat`` for games too large, for the pysat and explicit encodings; for the z3
        encoding ``pysat``, or ``z3`` with ``prune``).
    minimize_strategy
        For the pysat and explicit encodings: once ``k`` is found, also minimise the number of
        reachable ``(state, memory)`` nodes among the ``k``-state controllers.
    lazy
        pysat encoding: add the ranking constraints on demand (see
        :mod:`~mrsynth.bounded.sat_encoding`).
    sat_solver
        The python-sat solver (default CaDiCaL 1.9.5; any with conflict budgets).
    prune
        z3 encoding: restrict the quantified constraints to the winning region, as a z3 term
        from the z3 back end.  Off by default: on the paper's examples the pruned query is far
        slower (Example 1 one robot at a time: no answer in 20 minutes, against 0.2 s unpruned),
        and a winning controller stays in the winning region anyway.

    Returns
    -------
    SynthesisResult
        ``solver`` is ``"bounded-<encoding>"``.  Realizable with a controller: ``strategy`` is
        its explicit run graph, ``strategy.meta['memory_states']`` is ``k`` and ``stats`` holds
        ``memory_states`` (``k``), ``strategy_states`` (reachable nodes),
        ``strategy_states_minimal``, ``k_tried`` (one entry per ``k`` asked: satisfiable or not,
        seconds), ``sat_calls``, the fixpoint strategy's ``fixpoint_memory_states`` and
        ``fixpoint_strategy_states``, and the encoding's sizes.  Unrealizable:
        ``realizable=False`` and the fixpoint's ``counterstrategy``.  Realizable but no
        controller found: ``strategy=None`` and either ``stats['bounded_exhausted']`` (no
        controller has at most ``max_states`` memory states; ``stats['memory_lower_bound']`` is
        ``max_states + 1``) or ``stats['timed_out']`` (every ``k`` below
        ``stats['memory_lower_bound']`` was refuted before the deadline).  ``memory_states`` is
        0 only when there is nothing to control (no initial state to cover).

    Raises
    ------
    SolverError
        For an unknown encoding or solver, bad arguments, or z3 answering ``unknown``.
    GameTooLargeError
        When the pysat or explicit encoding would list too many states or transitions.

    References
    ----------
    S. Schewe, B. Finkbeiner. Bounded synthesis. ATVA 2007.
    P. Faymonville, B. Finkbeiner, M. N. Rabe, L. Tentrup. Encodings of bounded synthesis.
    TACAS 2017.
    """
    _check_arguments(solver, max_states, timeout)
    if solver == "auto":
        started = time.perf_counter()
        kwargs = dict(max_states=max_states, timeout=timeout, fixpoint_solver=fixpoint_solver,
                      minimize_strategy=minimize_strategy, lazy=lazy, sat_solver=sat_solver,
                      prune=prune)
        try:
            result = bounded_synthesize(bitgame, solver="pysat", **kwargs)
            reason = "the winning part of the game is small enough to list: SAT encoding"
        except GameTooLargeError as err:
            log.info("bounded auto: %s; taking the z3 encoding", err)
            if timeout is not None:
                kwargs["timeout"] = max(timeout - (time.perf_counter() - started), 1e-3)
            result = bounded_synthesize(bitgame, solver="z3", **kwargs)
            reason = f"z3 encoding: the SAT encoding refused the game ({err})"
        result.stats["auto"] = {"solver": result.solver, "reason": reason}
        return result
    start = time.perf_counter()
    deadline = None if timeout is None else start + timeout
    name = f"bounded-{solver}"
    stats: dict[str, Any] = {"encoding": solver, "k_tried": [], "sat_calls": 0}
    fp_name, backend = _fixpoint_backend(bitgame, solver, fixpoint_solver, prune)
    fp = winning_region(backend)
    stats["fixpoint_solver"] = fp_name
    stats["fixpoint_seconds"] = round(time.perf_counter() - start, 6)

    def result(realizable: bool, **kw) -> SynthesisResult:
        return SynthesisResult(realizable=realizable, solver=name,
                               seconds=time.perf_counter() - start, stats=stats, **kw)

    if not is_realizable(backend, fp):
        counter = extract_counterstrategy(backend, fp, env_winning_region(backend))
        counter.meta.setdefault("solver", name)
        return result(False, counterstrategy=counter)
    reference = extract_strategy(backend, fp)
    upper = fixpoint_machine_size(reference)
    stats["fixpoint_memory_states"] = upper
    stats["fixpoint_strategy_states"] = len(reference)
    limit = upper if max_states is None else min(upper, max_states)
    meta = {"solver": name}

    if solver in ("z3", "qbf") and initial_groups(backend, fp.z) == []:
        return _vacuous(bitgame, result, stats, meta)
    if solver == "qbf":
        return _run_qbf(bitgame, backend, len(reference), max_states, deadline, stats, result,
                        meta)
    if solver == "z3":
        return _run_z3(bitgame, backend, fp, prune, limit, upper, max_states, deadline, stats,
                       result, meta)
    try:
        graph = winning_graph(backend, fp.z, deadline=deadline)
    except Timeout:
        stats.update(timed_out=True, memory_lower_bound=1)
        return result(True)
    stats.update(graph_states=len(graph.states), graph_moves=graph.n_moves,
                 graph_transitions=graph.n_transitions)
    if not graph.groups:
        return _vacuous(bitgame, result, stats, meta)
    if solver == "pysat":
        found, minimal = _run_pysat(graph, limit, minimize_strategy, lazy, sat_solver, deadline,
                                    stats)
    else:
        found, minimal = _run_exhaustive(graph, limit, minimize_strategy, deadline, stats)
    if found is None:
        if stats.get("timed_out"):
            return result(True)
        return _exhausted(result, stats, limit, upper, max_states)
    strategy = to_strategy(bitgame, graph, found, meta=meta)
    stats.update(memory_states=found.memory_states, strategy_states=len(strategy),
                 strategy_states_minimal=bool(minimize_strategy and minimal))
    return result(True, strategy=strategy)


def _run_pysat(graph, limit, minimize, lazy, sat_solver, deadline, stats
               ) -> tuple[Machine | None, bool]:
    """The smallest k, then (optionally) the fewest nodes, on the SAT encoding."""
    dangerous = dangerous_components(graph)

    def attempt(k, values, entry):
        search = SatSearch(graph, k, lazy=lazy, sat_solver=sat_solver, dangerous=dangerous,
                           rank_values=values)
        entry.setdefault("attempts", []).append(search.stats)
        search.stats["rank_values"] = values if values is not None else "binary"
        return search

    for k in range(1, limit + 1):
        t0 = time.perf_counter()
        entry: dict[str, Any] = {"k": k, "satisfiable": None}
        stats["k_tried"].append(entry)
        schedule = rank_schedule(ranks_needed(dangerous, k))
        found = search = None
        try:
            for n, values in enumerate(schedule):
                search = attempt(k, values, entry)
                found = search.find([], deadline)
                if found is not None or search.enc.complete:
                    break
                search.close()
        except Timeout:
            stats.update(timed_out=True, memory_lower_bound=k)
            return None, False
        finally:
            entry["seconds"] = round(time.perf_counter() - t0, 6)
            stats["sat_calls"] = sum(a["sat_calls"] for e in stats["k_tried"]
                                     for a in e.get("attempts", []))
        entry["satisfiable"] = found is not None
        if found is None:
            search.close()
            continue
        minimal = False
        if minimize:
            t0 = time.perf_counter()
            for values in schedule[n:]:
                if values != schedule[n]:
                    search.close()
                    search = attempt(k, values, entry)
                found, done = search.smallest(found, deadline)
                if not done or search.enc.complete:
                    minimal = done
                    break
            stats["minimize_seconds"] = round(time.perf_counter() - t0, 6)
            stats["sat_calls"] = sum(a["sat_calls"] for e in stats["k_tried"]
                                     for a in e.get("attempts", []))
        search.close()
        return found, minimal
    return None, False


def _run_exhaustive(graph, limit, minimize, deadline, stats) -> tuple[Machine | None, bool]:
    """The smallest k, then (optionally) the fewest nodes, by exhaustive search."""
    for k in range(1, limit + 1):
        t0 = time.perf_counter()
        search = ExhaustiveSearch(graph, k)
        try:
            found, _ = search.run(deadline=deadline)
        except Timeout:
            stats["k_tried"].append({"k": k, "satisfiable": None,
                                     "seconds": round(time.perf_counter() - t0, 6)})
            stats.update(timed_out=True, memory_lower_bound=k)
            return None, False
        finally:
            stats["sat_calls"] += search.stats["search_steps"]
        stats["k_tried"].append({"k": k, "satisfiable": found is not None,
                                 "seconds": round(time.perf_counter() - t0, 6)})
        if found is None:
            continue
        if not minimize:
            return found, False
        mini = ExhaustiveSearch(graph, k)
        try:
            found, minimal = mini.run(minimize_nodes=True, deadline=deadline)
        except (Timeout, GameTooLargeError):
            minimal = False
        finally:
            stats["sat_calls"] += mini.stats["search_steps"]
        return found, minimal
    return None, False


def _run_z3(bitgame, backend, fp, prune, limit, upper, max_states, deadline, stats, result,
            meta) -> SynthesisResult:

    stats["pruned_by_winning_region"] = prune
    prune = {"z": fp.z, "ctx": backend.ctx, "cur": backend.cur} if prune else {}
    for k in range(1, limit + 1):
        t0 = time.perf_counter()
        encoding = SmtEncoding(bitgame, k, **prune)
        try:
            model = solve_smt(encoding, deadline, stats)
        except Timeout:
            stats["k_tried"].append({"k": k, "satisfiable": None,
                                     "seconds": round(time.perf_counter() - t0, 6)})
            stats["sat_calls"] = stats.get("smt_calls", 0)
            return _timed_out(result, stats, k)
        stats["k_tried"].append({"k": k, "satisfiable": model is not None,
                                 "seconds": round(time.perf_counter() - t0, 6)})
        if model is not None:
            stats["sat_calls"] = stats.get("smt_calls", 0)
            strategy = encoding.strategy(model, backend)
            strategy.meta.update(meta)
            stats.update(memory_states=k, strategy_states=len(strategy),
                         strategy_states_minimal=False)
            return result(True, strategy=strategy)
    stats["sat_calls"] = stats.get("smt_calls", 0)
    return _exhausted(result, stats, limit, upper, max_states)


def _run_qbf(bitgame, backend, upper, max_states, deadline, stats, result, meta
             ) -> SynthesisResult:
    """The fewest controller states on the QBF encoding: doubling from a lower bound until a
    controller is found, then bisection below the states it uses."""
    game = backend.game
    if game.init_semantics is InitSemantics.ROBOTICS:
        init = backend.conj(backend.from_formula(game.theta_e), backend.from_formula(game.theta_s))
        lower = sum(1 for _ in backend.states(init))
    else:
        lower = sum(1 for _ in backend.initial_inputs())
    lower = max(1, lower)              # every initial state (input) needs a state of its own
    limit = upper if max_states is None else min(upper, max_states)
    stats.update(controller_states_lower_bound=lower, qbf_calls=0)
    best = None

    def attempt(n: int):
        t0 = time.perf_counter()
        entry: dict[str, Any] = {"k": None, "controller_states": n, "satisfiable": None}
        stats["k_tried"].append(entry)
        try:
            encoding = QbfEncoding(bitgame, n)
            formula = encoding.qbf()
            entry.update(variables=formula.n_vars, clauses=len(formula.clauses))
            value = solve_depqbf(formula, deadline, stats)
        finally:
            entry["seconds"] = round(time.perf_counter() - t0, 6)
            stats["sat_calls"] = stats["qbf_calls"]
        entry["satisfiable"] = value is not None
        if value is None:
            return None
        strategy = encoding.strategy(value, backend)
        strategy.meta.update(meta)
        return strategy

    n = lower
    try:
        while n <= limit:
            best = attempt(n)
            if best is not None:
                break
            lower = n + 1
            n = min(2 * n, limit) if n < limit else n + 1
        if best is None:
            if max_states is None or limit >= upper:
                raise SolverError("internal: no controller with as many states as the fixpoint "
                                  "strategy has")
            stats.update(bounded_exhausted=True, controller_states_lower_bound=limit + 1,
                         memory_lower_bound=1)
            return result(True)
        high = len(best)
        while lower < high:
            mid = (lower + high - 1) // 2
            found = attempt(mid)
            if found is None:
                lower = mid + 1
            else:
                best, high = found, len(found)
    except Timeout:
        stats.update(timed_out=True, controller_states_lower_bound=lower)
        if best is None:
            stats["memory_lower_bound"] = 1
            return result(True)
    if stats.pop("timed_out", False):
        stats["minimize_timed_out"] = True     # a controller, its size not proved minimal
    stats.update(memory_states=best.meta["memory_states"], strategy_states=len(best),
                 strategy_states_minimal=not stats.get("minimize_timed_out", False),
                 memory_states_minimal=False)
    return result(True, strategy=best)


def _vacuous(bitgame, result, stats, meta) -> SynthesisResult:
    """No initial state to cover: the empty controller, with no memory at all."""
    strategy = to_strategy(bitgame, None, Machine(0, ()), meta=meta)
    stats.update(memory_states=0, strategy_states=0, strategy_states_minimal=True)
    return result(True, strategy=strategy)


def _timed_out(result, stats, k) -> SynthesisResult:
    stats.update(timed_out=True, memory_lower_bound=k)
    return result(True)


def _exhausted(result, stats, limit, upper, max_states) -> SynthesisResult:
    if max_states is None or limit >= upper:
        raise SolverError("internal: no controller with as many memory states as the fixpoint "
                          "strategy uses")
    stats.update(bounded_exhausted=True, memory_lower_bound=max_states + 1)
    return result(True)
