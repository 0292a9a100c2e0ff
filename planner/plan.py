"""The planner's two entry points: ``search`` (the event generator) and ``plan`` (the result).

``search(grid, start, goal, algorithm, **options)`` checks the whole query
first, so that a bad start, goal, option or value raises at the call, and
only then returns the generator of events (:mod:`planner.events`).

``plan(...)`` runs a query to the end and returns a :class:`PlanResult`: the
paths, the per-node search record, P and w, and the six measures. It runs on
one of two engines that give identical results (docs/ARCHITECTURE.md "Search
semantics"):

- ``"reference"``: consumes :func:`search`, the readable generator;
- ``"kernel"``: the compiled numba kernel of ``planner.fast``, for the
  best-first algorithms and Theta*, with built-in heuristics and no
  ``should_stop``;
- ``"auto"`` (default): the kernel where it exists and the options allow it,
  else the reference.

References
----------
Processes 2024, 12(5), 855, §3.5 and Tables 1–6. DOI: 10.3390/pr12050855
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Iterable, Iterator, Mapping
from itertools import chain
from typing import Any

import numpy as np
import numpy.typing as npt

from planner.algorithms import setup_for
from planner.cancel import CancelFlag, check_cancel
from planner.clearance import path_safety
from planner.errors import InvalidParameter
from planner.events import Event, PlanFinished, SearchFinished, SearchStarted, SearchStatus
from planner.grid import GridMap, Point
from planner.log import LOGGED_EVENTS, EventLog
from planner.measures import compute_metrics
from planner.query import Query, check_query
from planner.record import SearchRecord
from planner.result import PlanResult
from planner.smoothing import smoothing_mode

ENGINES = ("auto", "reference", "kernel")
"""The values of ``plan(..., engine=)``."""


def warm_up() -> float:
    """Compile (or load from numba's cache) every kernel once per process; returns its seconds.

    ``plan`` calls it before its clock starts, so no ``time_s`` includes
    compilation; benchmarks call it first to report compile time apart. The
    kernel module (and numba) load here, on first use, so ``import planner``
    stays light.
    """
    from planner import fast

    return fast.warm_up()


# -- the generator --------------------------------------------------------------------------------
def search(
    grid: GridMap, start: object, goal: object, algorithm: str = "ia-star", **options: Any
) -> Iterator[Event]:
    """The search as a generator of events, for stepping and debugging.

    Parameters
    ----------
    grid : GridMap
        The map.
    start, goal : Cell
        S and G as ``(x, y)`` cells (row 0 at the bottom).
    algorithm : str, optional
        A name of ``planner.ALGORITHMS`` (default ``"ia-star"``).
    **options
        The algorithm's options (docs/ARCHITECTURE.md's table; ``ALGORITHMS[name].params``),
        plus ``should_stop``, a callable checked before each expansion.

    Returns
    -------
    Iterator[Event]
        ``SearchStarted``, the node events, ``SearchFinished``, the smoothing
        events where the algorithm smooths and found a path, and
        ``PlanFinished`` last (the order of :mod:`planner.events`).

    Raises
    ------
    UnknownAlgorithm
        ``algorithm`` is not registered (the message lists the names).
    UnknownOption
        An option the algorithm does not take.
    InvalidParameter
        An option out of range: e.g. ``D ≤ res/√2`` or ``k ≤ 0`` with smoothing on,
        a non-callable ``should_stop``, a ``grid`` that is not a ``GridMap``.
    InvalidCell
        ``start`` or ``goal`` is not a pair of integers.
    StartOutOfBounds, GoalOutOfBounds
        ``start`` or ``goal`` is off the map.
    StartBlocked, GoalBlocked
        ``start`` or ``goal`` is an obstacle or inflated cell.

    Examples
    --------
    >>> grid = GridMap([[False, False, False], [False, True, False], [False, False, False]])
    >>> events = list(search(grid, (0, 0), (2, 2), "astar", corner_cutting=False))
    >>> type(events[0]).__name__, type(events[-1]).__name__
    ('SearchStarted', 'PlanFinished')
    >>> events[-1].path
    ((0.5, 0.5), (0.5, 1.5), (0.5, 2.5), (1.5, 2.5), (2.5, 2.5))
    """
    query = check_query(grid, start, goal, algorithm, **options)
    return query_events(query)


def query_events(query: Query) -> Iterator[Event]:
    """The event generator of a checked query."""
    return query.spec.events_fn(
        query.grid, query.start, query.goal, **dict(query.options), should_stop=query.should_stop
    )


# -- the result -----------------------------------------------------------------------------------
def _kernel_blocker(query: Query, record: bool = True, log: bool = False) -> str:
    """Why the kernel cannot run this query ("" if it can)."""
    if query.spec.kernel is None:
        return f"{query.algorithm} has no compiled kernel"
    if query.should_stop is not None:
        return "should_stop needs the generator"
    if callable(query.options.get("heuristic")):
        return "a callable heuristic needs the generator"
    if query.options.get("route", "paper") != "paper" and (record or log):
        return "route repair's record and log (its re-expansions) are built by the generator"
    return ""


def _as_points(path: tuple[Point, ...]) -> npt.NDArray[np.float64]:
    return np.array(path, dtype=np.float64).reshape(-1, 2)


def plan(
    grid: GridMap,
    start: object,
    goal: object,
    algorithm: str = "ia-star",
    *,
    engine: str = "auto",
    record: bool = True,
    log: bool = False,
    cancel: CancelFlag | None = None,
    **options: Any,
) -> PlanResult:
    """Plan a path and return the result with its measures.

    Parameters
    ----------
    grid : GridMap
        The map.
    start, goal : Cell
        S and G as ``(x, y)`` cells.
    algorithm : str, optional
        A name of ``planner.ALGORITHMS`` (default ``"ia-star"``).
    engine : {"auto", "reference", "kernel"}, optional
        ``"reference"`` runs the event generator; ``"kernel"`` the compiled
        kernel (raises if the query needs the generator); ``"auto"`` the kernel
        whenever it is available and the options allow it.
    record : bool, optional
        Build the sparse :class:`SearchRecord` of the touched cells (default;
        O(touched), never O(H·W)). With False the record is
        ``SearchRecord.empty(grid.shape)``; paths, P, w and metrics are
        unaffected.
    log : bool, optional
        Also keep the ordered :class:`~planner.log.EventLog` of the search in
        ``result.log`` (O(events)), so ``planner.replay.Replay`` can step
        through the plan without searching again.
    cancel : CancelFlag or None, optional
        A :class:`planner.cancel.CancelFlag` another thread may set to stop the
        plan: checked between its stages, between events on the reference
        engine, and inside the taut smoothing's compiled loops. Unlike
        ``should_stop`` it keeps the kernel engine available.
    **options
        The algorithm's options, as for :func:`search`.

    Returns
    -------
    PlanResult
        ``metrics.time_s`` is the wall time (``time.perf_counter``) of the
        search plus smoothing, the obstacle rate and weight included. On the
        reference engine that includes making the events (they are the
        search) but not folding them into the record. Validation is never
        timed, nor is the compilation of the kernel on its first use in a
        process (done before the clock starts).

    Raises
    ------
    InvalidParameter
        ``engine`` is not one of ``ENGINES``, or is ``"kernel"`` for a query
        the kernel cannot run, or ``cancel`` is not a ``CancelFlag``; and
        everything :func:`search` raises.
    PlanCancelled
        ``cancel`` was set before the plan finished (:mod:`planner.cancel`).

    Examples
    --------
    >>> grid = GridMap([[False] * 5] * 5)
    >>> result = plan(grid, (0, 0), (4, 4), "astar", engine="reference")
    >>> result.success, result.raw_path[-1], round(result.metrics.length_m, 6)
    (True, (4, 4), 5.656854)
    """
    if engine not in ENGINES:
        raise InvalidParameter(
            f"engine={engine!r} is not one of {', '.join(ENGINES)}. Pass engine='auto' "
            "(the kernel where possible), 'reference' or 'kernel'."
        )
    if cancel is not None and not isinstance(cancel, CancelFlag):
        raise InvalidParameter(
            f"cancel must be a planner.cancel.CancelFlag or None; got {cancel!r}. "
            "Pass CancelFlag() and call its set() to stop the plan."
        )
    query = check_query(grid, start, goal, algorithm, **options)
    check_cancel(cancel)
    if engine != "reference":
        blocker = _kernel_blocker(query, record, log)
        if not blocker:
            return _with_safety(query.grid, _plan_kernel(query, record, log, cancel))
        if engine == "kernel":
            raise InvalidParameter(
                f"engine='kernel' cannot run this query: {blocker}. "
                "Use engine='reference' or engine='auto'."
            )
    return _with_safety(query.grid, _plan_reference(query, record, log, cancel))


def _with_safety(grid: GridMap, result: PlanResult) -> PlanResult:
    """``result`` with its final path's clearance and safety (:mod:`planner.clearance`), untimed."""
    clearance, safe = path_safety(grid, result.path, result.options)
    return dataclasses.replace(result, min_clearance_m=clearance, path_is_safe=safe)


def _plan_reference(query: Query, record: bool, log: bool, cancel: CancelFlag | None) -> PlanResult:
    return result_from_events(
        query.algorithm,
        query.grid,
        query_events(query),
        query.options,
        record=record,
        log=log,
        query=query,
        cancel=cancel,
    )


def result_from_events(
    algorithm: str,
    grid: GridMap,
    events: Iterable[Event],
    options: Mapping[str, Any],
    *,
    record: bool = True,
    log: bool = False,
    engine: str = "reference",
    query: Query | None = None,
    cancel: CancelFlag | None = None,
) -> PlanResult:
    """Fold a whole event stream into its :class:`PlanResult` (docs/EVENTS.md "What is derived").

    ``metrics.time_s`` is the time spent consuming ``events``: the planning time
    when they are a live search, the reading time when they were made already
    (a trace file's). With ``log`` the log keeps the events after ``SearchFinished`` as
    its ``tail``: the smoothing the stream itself did.
    A set ``cancel`` raises :class:`~planner.cancel.PlanCancelled`
    at the next event.
    """
    started: SearchStarted | None = None
    finished: SearchFinished | None = None
    final: PlanFinished | None = None
    kept: list[Event] = []
    keep = kept.append if (record or log) else None
    tail: list[Event] = []  # what follows SearchFinished, for the log
    stop = cancel.array if cancel is not None else None
    begin = time.perf_counter()
    for event in events:
        if stop is not None and stop[0]:
            check_cancel(cancel)
        if finished is not None and log:
            tail.append(event)
        if keep is not None and isinstance(event, LOGGED_EVENTS):
            keep(event)
        if isinstance(event, SearchStarted):
            started = event
        elif isinstance(event, SearchFinished):
            finished = event
        elif isinstance(event, PlanFinished):
            final = event
    elapsed = time.perf_counter() - begin
    if started is None or finished is None or final is None:
        raise RuntimeError(
            f"{algorithm}'s events lack SearchStarted, SearchFinished or PlanFinished"
        )
    search_record = (
        SearchRecord.from_events(grid.shape, kept) if record else SearchRecord.empty(grid.shape)
    )
    path = _as_points(final.path)
    return PlanResult(
        algorithm=algorithm,
        status=final.status,
        raw_path=finished.raw_path,
        path=path,
        record=search_record,
        obstacle_rate=started.obstacle_rate,
        weight=started.weight,
        metrics=compute_metrics(elapsed, finished.expanded, finished.generated, path),
        options=dict(options),
        engine=engine,
        log=EventLog.from_events(chain(kept, (finished,), tail)) if log else None,
        query=query,
    )


def _plan_kernel(query: Query, record: bool, log: bool, cancel: CancelFlag | None) -> PlanResult:
    from planner import fast

    grid, start, goal, options = query.grid, query.start, query.goal, query.options
    warm_up()
    mode = smoothing_mode(options.get("smoothing"))
    if mode == "taut":
        from planner import taut_kernel  # numba, imported with the kernels (as planner.fast)

        taut_kernel.warm_up()
    begin = time.perf_counter()
    if query.spec.kernel == "best-first":
        setup = setup_for(query.algorithm, grid, start, goal, options)
        outcome = fast.kernel_best_first(
            grid,
            start,
            goal,
            heuristic=str(setup.heuristic),
            weight=setup.weight,
            corner_cutting=setup.corner_cutting,
            max_expansions=query.max_expansions,
            want_record=record,
            want_log=log,
            cancel=cancel,
        )
        rate, weight = setup.obstacle_rate, setup.reported_weight
        check_cancel(cancel)
        if options.get("route", "paper") == "repair" and outcome.status is SearchStatus.FOUND:
            from planner.route_repair_kernel import kernel_repair  # with the kernels

            repaired, more_expanded, more_generated = kernel_repair(
                grid, setup, outcome.raw_path, start, goal
            )
            outcome = dataclasses.replace(
                outcome,
                raw_path=repaired,
                expanded=outcome.expanded + more_expanded,
                generated=outcome.generated + more_generated,
                centres=_as_points(tuple(grid.cell_center(c) for c in repaired)),
            )
    else:
        outcome = fast.kernel_theta_star(
            grid,
            start,
            goal,
            heuristic=options["heuristic"],
            max_expansions=query.max_expansions,
            want_record=record,
            want_log=log,
            clearance=options["clearance"],
            cancel=cancel,
        )
        rate, weight = None, 1.0
    check_cancel(cancel)
    status = outcome.status
    raw_path = outcome.raw_path
    if not outcome.raw_path:
        points = _as_points(())
    elif mode == "paper":
        points = _as_points(fast.kernel_smooth(grid, raw_path, options["k"], options["D"]))
    elif mode == "taut":
        points = _as_points(
            taut_kernel.kernel_taut(grid, raw_path, options["k"], options["D"], cancel)
        )
    else:
        # Bit for bit grid.cell_center of each cell, without a Python loop over long paths.
        points = outcome.centres
    elapsed = time.perf_counter() - begin
    return PlanResult(
        algorithm=query.algorithm,
        status=status,
        raw_path=raw_path,
        path=points,
        record=outcome.record if outcome.record is not None else SearchRecord.empty(grid.shape),
        obstacle_rate=rate,
        weight=weight,
        metrics=compute_metrics(elapsed, outcome.expanded, outcome.generated, points),
        options=dict(options),
        engine="kernel",
        log=outcome.log,
        query=query,
    )
