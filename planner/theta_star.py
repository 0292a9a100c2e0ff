"""Theta*: any-angle best-first search on the grid (Nash, Daniel, Koenig, Felner, AAAI 2007).

Theta* is A*'s loop with one change, marked "Theta* modification" below: when
the expanded cell ``s`` generates a child ``c``, the child may take ``s``'s own
parent as its parent if that parent sees ``c`` (path 2), instead of ``s``
(path 1). Paths are then chains of straight segments between cell centres
that need not follow the eight grid directions.

The change lives in the shared best-first loop itself
(:func:`planner.search.best_first_events` with ``any_angle=True``); everything
else is that loop, as ``docs/ARCHITECTURE.md`` describes it
("Search semantics"): the same heap key ``(f, -g, seq)``, move order, stale
entries, closed cells never reopened and the same STOPPED / NO_PATH / FOUND
rules; moves never cut corners.

References
----------
A. Nash, K. Daniel, S. Koenig, A. Felner, "Theta*: Any-Angle Path Planning on
Grids", Proc. AAAI 2007, pp. 1177–1183 (Fig. 2: ``UpdateVertex`` with path 1
and path 2).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator

from planner.events import Event
from planner.grid import Cell, GridMap
from planner.heuristics import HEURISTIC_CHOICES, Heuristic, resolve_heuristic
from planner.params import ParamInfo
from planner.search import best_first_events

__all__ = ["ALGORITHM", "CLEARANCE_PARAM", "PARAMS", "theta_star_events"]

ALGORITHM = "theta-star"
"""The registered name."""

CLEARANCE_PARAM = ParamInfo(
    name="clearance",
    default=0.0,
    kind="float",
    minimum=0.0,
    maximum=10.0,
    step=0.05,
    unit="m",
    doc=(
        "Line of sight also demands this distance from every obstacle centre (and the "
        "ring outside the map), the smoothing's rule of Eq. 10–13; 0 = plain visibility."
    ),
)
"""Theta*'s ``clearance`` (the compiled engine checks it with this too)."""

PARAMS: tuple[ParamInfo, ...] = (
    ParamInfo(
        name="heuristic",
        default="euclidean",
        kind="choice",
        choices=HEURISTIC_CHOICES,
        doc=(
            "Estimate of the distance to the goal; Euclidean (the default) keeps Theta* "
            "paths no longer than the 8-connected optimum, Manhattan may not."
        ),
    ),
    CLEARANCE_PARAM,
)
"""Theta*'s options (besides ``max_expansions`` and ``should_stop``)."""


def theta_star_events(
    grid: GridMap,
    start: Cell,
    goal: Cell,
    *,
    heuristic: str | Heuristic = "euclidean",
    clearance: float = 0.0,
    max_expansions: int | None = None,
    should_stop: Callable[[], bool] | None = None,
) -> Iterator[Event]:
    """Run Theta* from ``start`` to ``goal``, yielding every step as an event.

    The query is checked by ``planner.search`` (:mod:`planner.query`); this
    runs it.

    Parameters
    ----------
    grid : GridMap
        The map; ``grid.blocked`` cells cannot be entered.
    start, goal : Cell
        ``(x, y)`` cells on the map and free.
    heuristic : str or callable, optional
        ``"euclidean"`` (default), ``"octile"``, ``"chebyshev"``, ``"manhattan"``,
        or a callable ``(cell, goal, resolution) -> metres``.
    clearance : float, optional
        Metres (default 0). When > 0, ``p`` sees ``c`` only if the segment
        between their centres also keeps more than ``clearance`` from every
        obstacle cell centre and every centre of the ring outside the map
        (:class:`planner.smoothing.SegmentChecker`, the smoothing's rule), so
        path 2 never brings the path closer than that. Path 1 (a grid step
        without corner cutting) is not checked: it keeps at least one cell
        from every centre, so a clearance of a cell or more can still be
        missed there, and ``PlanResult.path_is_safe`` then says False.
    max_expansions : int or None, optional
        Stop (status STOPPED) once this many cells have been expanded.
    should_stop : callable or None, optional
        Polled before every expansion; True stops the search (status STOPPED).

    Returns
    -------
    Iterator[Event]
        ``SearchStarted`` (``obstacle_rate=None``, ``weight=1.0``); then
        ``NodeOpened`` for S; then per expansion ``NodeExpanded`` followed, for
        each child, by ``LineOfSightChecked`` (when the expanded cell has a
        parent) and ``NodeOpened`` or ``NodeImproved`` (when it changes); last
        ``SearchFinished`` whose ``raw_path`` is the any-angle path as its
        vertex cells S..G (consecutive vertices need not be neighbours).

    Notes
    -----
    The exact semantics (a kernel must reproduce them bit for bit):

    1. ``h(c)`` is the chosen heuristic in metres, ``f = g + 1.0 * h``.
       OPEN is a binary heap of ``(f, -g, seq, cell)``; ``seq`` counts pushes.
    2. Open S: ``g = 0``, parent None, push, ``NodeOpened``.
    3. Loop: if ``max_expansions`` expansions are done, or ``should_stop()``
       returns True: STOPPED. If no cell is in OPEN: NO_PATH. Pop, skipping
       stale entries (cell already closed) without polling again. Close the cell ``s`` and yield
       ``NodeExpanded`` (``index`` = expansions before it, ``open_size`` =
       distinct cells still in OPEN). If ``s`` is G: FOUND.
    4. For each child ``c`` of ``s`` in the move order 1..8 that is on the
       map, free, not closed and allowed by the no-corner-cutting rule:

       * **Theta* modification.** If ``s`` has a parent ``p``: when ``c`` is
         already in OPEN and neither candidate below (path 2 ``g(p) + d(p, c)``,
         path 1 ``g(s) + step``) is ``< g(c)``, skip ``c`` without a line-of-sight
         test (whatever ``p`` sees, nothing would change); otherwise test
         ``line_of_sight(blocked, p, c)`` and yield ``LineOfSightChecked(p, c)``.
         If visible, the candidate is path 2: ``new_g = g(p) + d(p, c)``,
         parent ``p``, where ``d(p, c) = res * math.sqrt(dx*dx + dy*dy)`` for
         the integer offsets ``dx, dy`` (the Euclidean heuristic's formula).
       * Otherwise (or for S's children) path 1: ``new_g = g(s) + res`` for a
         cardinal move, ``g(s) + res * SQRT2`` for a diagonal, parent ``s``.
       * If ``c`` was never opened: push, ``NodeOpened``. If it is in OPEN and
         ``new_g < g(c)``: push, ``NodeImproved``. Else nothing.

    A parent is always a closed cell, so the line of sight is tested from a
    fixed vertex. With the Euclidean, octile or Chebyshev heuristic the path
    found is never longer than the shortest 8-connected path without corner
    cutting (path 2 is never worse than path 1, by the triangle inequality),
    and never shorter than the straight line S–G; it is not always the
    shortest any-angle path.

    ``expanded`` counts closed cells and ``generated`` the distinct cells ever
    opened (S included).

    Examples
    --------
    >>> grid = GridMap([[False] * 6] * 4)
    >>> events = list(theta_star_events(grid, (0, 0), (5, 3)))
    >>> events[-1].raw_path  # open map: one straight segment
    ((0, 0), (5, 3))
    """
    return best_first_events(
        grid,
        start,
        goal,
        algorithm=ALGORITHM,
        heuristic=resolve_heuristic(heuristic),
        weight=1.0,
        corner_cutting=False,
        reported_weight=1.0,
        max_expansions=max_expansions,
        should_stop=should_stop,
        any_angle=True,
        clearance=clearance,
    )
