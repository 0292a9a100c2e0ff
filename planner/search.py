"""The best-first grid search shared by Dijkstra, A* and IA*, as a generator of events.

One loop serves the three algorithms; they differ only in what they pass in:

=============  ==================  =====================  ====================
algorithm      heuristic h         weight w               corner rule
=============  ==================  =====================  ====================
Dijkstra       ``zero``            1                      either (default: cut)
A*             Euclidean (Eq. 5)   1 (or a chosen w)      either (default: cut)
IA*            Euclidean (Eq. 8)   ``1 − ln P`` (Eq. 9)   Fig. 7 (no cutting)
=============  ==================  =====================  ====================

The loop (docs/ARCHITECTURE.md "Search semantics"; the compiled kernel in
``planner/kernel/`` does exactly the same, and its tests compare the two
event for event):

1. Put S in OPEN with ``g = 0`` (§3.5 step 2) and yield ``NodeOpened``.
2. If ``max_expansions`` expansions were made, or ``should_stop()`` says so,
   stop with ``STOPPED``. If OPEN holds no cell, stop with ``NO_PATH``
   (§3.5 step 8).
3. Pop the entry with the smallest key ``(f, −g, seq)``: the lowest ``f``;
   among equal ``f`` the larger ``g`` (the node deeper along its path, which
   tends to reach G sooner); among equal ``f`` and ``g`` the earlier push
   (``seq`` counts every push; docs/ALGORITHM.md §2). An entry whose cell is
   already closed is stale (the cell was improved and pushed again) and is
   skipped.
4. Close the cell and yield ``NodeExpanded`` (§3.5 step 7). If it is G, stop
   with ``FOUND`` and rebuild the path from the parents (§3.5 steps 3 and 9).
5. For each child in the move order 1..8 (§3.5 step 4) that is on the map,
   free, not closed and allowed by the corner rule: ``g' = g + cost``
   (Eq. 7). An unseen child is pushed with ``f = g' + w·h`` (Eq. 8–9, §3.5
   steps 5–6) and yields ``NodeOpened``; a child already in OPEN with
   ``g' < g`` is pushed again and yields ``NodeImproved``. Closed cells are
   never reopened. Go to 2.

``generated`` counts the distinct cells ever opened (S included), ``expanded``
the closed cells. With ``w = 1`` and a consistent heuristic (Euclidean,
octile, Chebyshev or zero: none drops by more than the cost of a move) the
path is optimal although closed cells are never reopened; with ``w > 1`` it is
at most ``w`` times longer than optimal (the weighted-A* bound, which also
holds without reopening). Manhattan can overestimate a diagonal move, so it
gives no such guarantee.

References
----------
Processes 2024, 12(5), 855, §2.2 (A*), §3.2 (Eq. 7–9), §3.3 (Fig. 7),
§3.5 steps 2–9. DOI: 10.3390/pr12050855
"""

from __future__ import annotations

import heapq
from collections.abc import Callable, Iterator
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from planner.events import (
    Event,
    LineOfSightChecked,
    NodeExpanded,
    NodeImproved,
    NodeOpened,
    SearchFinished,
    SearchStarted,
    SearchStatus,
)
from planner.grid import Cell, GridMap
from planner.heuristics import Heuristic, euclidean, resolve_heuristic
from planner.line_of_sight import line_of_sight
from planner.moves import children, free_test
from planner.params import ParamInfo
from planner.smoothing import SegmentChecker

Weight = float | npt.NDArray[np.float64]
"""A heuristic weight: one number, or an ``(H, W)`` array of per-node weights indexed ``[y, x]``."""

MAX_EXPANSIONS_BOUND = 10**12
"""Largest ``max_expansions``: far beyond any search (a map holds at most 2^24 cells by
default), and small enough that every engine counts it in a 64-bit integer."""

MAX_EXPANSIONS_PARAM = ParamInfo(
    "max_expansions",
    None,
    "int",
    minimum=0,
    maximum=MAX_EXPANSIONS_BOUND,
    step=1,
    unit="nodes",
    doc="Stop with status 'stopped' after this many expansions (None: no limit).",
)
"""The declared ``max_expansions`` option that every algorithm takes."""


@dataclass(frozen=True)
class BestFirstSetup:
    """What one best-first algorithm asks of the shared loop (and of the compiled kernel).

    Dijkstra, A* and IA* each turn their options into one of these; both
    engines then run the same search from it, so they cannot read the options
    differently.

    Attributes
    ----------
    heuristic : str or callable
        A name of ``planner.heuristics.HEURISTICS`` (``"zero"`` for Dijkstra),
        or a callable (reference engine only).
    weight : float or ndarray
        ``w`` of ``f = g + w·h``: a number, or an ``(H, W)`` float64 array.
    corner_cutting : bool
        The corner rule (False: Fig. 7).
    obstacle_rate : float or None
        P of Eq. 6 as ``SearchStarted`` reports it.
    reported_weight : float or None
        w as ``SearchStarted`` reports it.
    """

    heuristic: str | Heuristic
    weight: Weight
    corner_cutting: bool
    obstacle_rate: float | None = None
    reported_weight: float | None = None


def best_first_events(
    grid: GridMap,
    start: Cell,
    goal: Cell,
    *,
    algorithm: str,
    heuristic: Heuristic,
    weight: Weight = 1.0,
    corner_cutting: bool = True,
    obstacle_rate: float | None = None,
    reported_weight: float | None = None,
    max_expansions: int | None = None,
    should_stop: Callable[[], bool] | None = None,
    any_angle: bool = False,
    clearance: float = 0.0,
) -> Iterator[Event]:
    """Run the best-first search and yield its events, ``SearchStarted`` to ``SearchFinished``.

    The caller has validated the query (``planner.search`` does): ``start``
    and ``goal`` are free cells of ``grid`` and every option is in range.

    Parameters
    ----------
    grid : GridMap
        The map; ``grid.blocked`` cells and everything off the map are obstacles.
    start, goal : Cell
        S and G.
    algorithm : str
        The registered name, reported in ``SearchStarted``.
    heuristic : callable
        ``h(cell, goal, resolution) -> metres`` (see :mod:`planner.heuristics`).
    weight : float or ndarray, optional
        ``w`` of ``f = g + w·h`` (Eq. 9): one number, or an ``(H, W)`` float64
        array read at each node (the per-node variant of IA*).
    corner_cutting : bool, optional
        True: the paper's traditional rule (only the target must be free);
        False: the child-node rule of Fig. 7.
    obstacle_rate, reported_weight : float or None, optional
        P and w as ``SearchStarted`` reports them (None where they do not apply).
    max_expansions : int or None, optional
        Stop with ``STOPPED`` after this many expansions.
    should_stop : callable or None, optional
        Called before each expansion; the search stops with ``STOPPED`` once it
        returns True.
    any_angle : bool, optional
        Theta* (:mod:`planner.theta_star`): the one marked change below,
        "Theta* modification", lets a child take the expanded cell's parent as
        its parent when that parent sees it. Theta* passes
        ``corner_cutting=False`` and ``weight=1.0`` with it.
    clearance : float, optional
        Theta*'s ``clearance`` (metres): with ``any_angle``, the parent sees the
        child only if their centres' segment also keeps more than this from
        every obstacle centre (:class:`planner.smoothing.SegmentChecker`).

    Yields
    ------
    Event
        ``SearchStarted``; then ``NodeOpened``, ``NodeImproved`` and
        ``NodeExpanded`` as they happen (with ``any_angle``, a
        ``LineOfSightChecked`` before each child's update); then one
        ``SearchFinished``.

    Examples
    --------
    >>> from planner.heuristics import euclidean
    >>> grid = GridMap([[False, False, False]])
    >>> events = list(best_first_events(grid, (0, 0), (2, 0), algorithm="astar",
    ...                                 heuristic=euclidean))
    >>> events[-1].status, events[-1].raw_path
    (<SearchStatus.FOUND: 'found'>, ((0, 0), (1, 0), (2, 0)))
    """
    resolution = grid.resolution
    is_free = free_test(grid)
    blocked = grid.blocked
    checker = SegmentChecker(grid) if clearance > 0 else None
    # A nested list reads faster than the numpy array, cell by cell.
    weights: list[list[float]] | None = None
    scalar_weight = 0.0
    if isinstance(weight, np.ndarray):
        weights = weight.tolist()
    else:
        scalar_weight = float(weight)

    def weight_at(cell: Cell) -> float:
        # IA* change 1 (Eq. 9): w = 1 − ln P weights h, one w per query or one per node.
        return weights[cell[1]][cell[0]] if weights is not None else scalar_weight

    yield SearchStarted(algorithm, start, goal, obstacle_rate, reported_weight)

    g: dict[Cell, float] = {}  # best known cost from S (Eq. 7), for every cell ever opened
    h: dict[Cell, float] = {}  # heuristic to G (Eq. 8), computed once per cell
    parent: dict[Cell, Cell | None] = {}
    closed: set[Cell] = set()
    heap: list[tuple[float, float, int, Cell]] = []
    seq = 0  # counts pushes, so that equal (f, g) pop in insertion order
    open_size = 0  # distinct cells in OPEN (the heap may also hold stale entries)

    # §3.5 step 2: OPEN = {S}, CLOSED = {}.
    h[start] = heuristic(start, goal, resolution)
    g[start] = 0.0
    parent[start] = None
    f_start = 0.0 + weight_at(start) * h[start]
    heapq.heappush(heap, (f_start, -0.0, seq, start))
    seq += 1
    open_size += 1
    yield NodeOpened(start, 0.0, h[start], f_start, None)

    expanded = 0
    status = SearchStatus.NO_PATH
    while True:
        if max_expansions is not None and expanded >= max_expansions:
            status = SearchStatus.STOPPED
            break
        if should_stop is not None and should_stop():
            status = SearchStatus.STOPPED
            break
        if open_size == 0:  # §3.5 step 8: no node left to select
            status = SearchStatus.NO_PATH
            break
        f, _, _, cell = heapq.heappop(heap)
        while cell in closed:  # a stale entry: the cell was improved, then closed
            f, _, _, cell = heapq.heappop(heap)
        # §3.5 step 7: the node with the smallest f becomes the current node.
        closed.add(cell)
        open_size -= 1
        yield NodeExpanded(cell, g[cell], h[cell], f, parent[cell], expanded, open_size)
        expanded += 1
        if cell == goal:  # §3.5 step 3
            status = SearchStatus.FOUND
            break
        # §3.5 steps 4–6: generate the children and evaluate them.
        # IA* change 2 (§3.3, Fig. 7): without corner cutting, an obstacle beside a
        # diagonal removes that diagonal child.
        g_cell = g[cell]
        p = parent[cell] if any_angle else None
        for child, move in children(is_free, cell, corner_cutting):
            if child in closed:
                continue  # closed cells are never reopened
            new_g = g_cell + move.cost * resolution  # Eq. 7
            new_parent = cell
            old_g = g.get(child)
            if p is not None:
                # Theta* modification (path 2): the expanded cell's parent p may see the
                # child; then the child hangs off p by a straight segment.
                path2_g = g[p] + euclidean(p, child, resolution)
                if old_g is not None and not path2_g < old_g and not new_g < old_g:
                    # Neither path can improve the child, so what p sees does not matter:
                    # skip the line-of-sight walk, the costliest step of Theta*.
                    continue
                visible = line_of_sight(blocked, p, child)
                if visible and checker is not None:  # the line of sight with clearance
                    visible = checker.clearance(
                        grid.cell_center(p), grid.cell_center(child), clearance
                    )[0]
                yield LineOfSightChecked(p, child, visible)
                if visible:
                    new_g = path2_g
                    new_parent = p
            if old_g is None:
                h_child = heuristic(child, goal, resolution)
                h[child] = h_child
                g[child] = new_g
                parent[child] = new_parent
                f_child = new_g + weight_at(child) * h_child  # Eq. 9
                heapq.heappush(heap, (f_child, -new_g, seq, child))
                seq += 1
                open_size += 1
                yield NodeOpened(child, new_g, h_child, f_child, new_parent)
            elif new_g < old_g:
                g[child] = new_g
                parent[child] = new_parent
                f_child = new_g + weight_at(child) * h[child]
                heapq.heappush(heap, (f_child, -new_g, seq, child))
                seq += 1
                yield NodeImproved(child, new_g, h[child], f_child, new_parent, old_g)

    raw_path = rebuild_path(parent, goal) if status is SearchStatus.FOUND else ()
    yield SearchFinished(status, raw_path, expanded, len(g))


def setup_events(
    setup: BestFirstSetup,
    grid: GridMap,
    start: Cell,
    goal: Cell,
    *,
    algorithm: str,
    max_expansions: int | None = None,
    should_stop: Callable[[], bool] | None = None,
) -> Iterator[Event]:
    """:func:`best_first_events` run from an algorithm's :class:`BestFirstSetup`."""
    return best_first_events(
        grid,
        start,
        goal,
        algorithm=algorithm,
        heuristic=resolve_heuristic(setup.heuristic),
        weight=setup.weight,
        corner_cutting=setup.corner_cutting,
        obstacle_rate=setup.obstacle_rate,
        reported_weight=setup.reported_weight,
        max_expansions=max_expansions,
        should_stop=should_stop,
    )


def rebuild_path(parent: dict[Cell, Cell | None], goal: Cell) -> tuple[Cell, ...]:
    """The cells from S to ``goal`` by following parent links back (§3.5 step 9).

    Examples
    --------
    >>> rebuild_path({(0, 0): None, (1, 0): (0, 0), (2, 1): (1, 0)}, (2, 1))
    ((0, 0), (1, 0), (2, 1))
    """
    path = [goal]
    node = parent[goal]
    while node is not None:
        path.append(node)
        node = parent[node]
    path.reverse()
    return tuple(path)
