"""Route repair (``route="repair"``): after IA*'s weighted search, a bounded re-search, w = 1.

An option beyond the paper; ``route="paper"`` (the default) keeps the paper's
search untouched. The weighted search (Eq. 9, ``w = 1 − ln P > 1``) expands
few nodes but sometimes goes the long way round an obstacle, which no
smoothing can undo. Repair keeps most of the search-space gain by searching
again only near the route it found:

1. The *corridor*: the free cells within :data:`REPAIR_CORRIDOR_CELLS` cells
   (Chebyshev distance) of the weighted search's raw path.
2. A* with ``w = 1``, the same heuristic and the same corner rule, from S to G
   over the corridor's cells only. Its path is the shortest grid path inside
   the corridor (A* with a consistent heuristic, closed cells never reopened),
   so it is never longer than the weighted path, which lies in the corridor.
3. The plan goes on (smoothing, ``PlanFinished``) from the repaired path.

The re-search works on a crop of the map to the corridor's bounding box, so
its cost grows with the route's neighbourhood, not with the map.

Events: the weighted search's events up to (not including) its
``SearchFinished``; then :class:`~planner.events.RouteRepairStarted`; the
re-search's ``NodeOpened`` / ``NodeImproved`` / ``NodeExpanded`` in map
coordinates (cells already expanded by the first search are expanded again:
these are re-expansions, and every one of them follows the marker), with
expansion indices continuing after the first search's; then one
``SearchFinished`` whose ``raw_path`` is the repaired path and whose counts are
the two searches' sums (the honest search space of the whole plan).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator
from typing import NamedTuple

import numpy as np

from planner.events import (
    Event,
    NodeExpanded,
    NodeImproved,
    NodeOpened,
    RouteRepairStarted,
    SearchFinished,
    SearchStatus,
)
from planner.grid import Cell, GridMap
from planner.params import ParamInfo
from planner.search import BestFirstSetup, setup_events

REPAIR_CORRIDOR_CELLS = 2
"""Half-width of the repair corridor in cells (Chebyshev distance to the weighted path)."""

ROUTES = ("paper", "repair")
"""The values of the ``route`` option."""

ROUTE_PARAM = ParamInfo(
    "route",
    "paper",
    "choice",
    choices=ROUTES,
    doc="paper: the weighted search's route as it is; repair: search again with w = 1 "
    "in a corridor around it (beyond the paper).",
)


class Corridor(NamedTuple):
    """The repair corridor as its own small map, placed at ``(x0, y0)`` of the whole map."""

    grid: GridMap
    """The corridor's bounding box; cells outside the corridor are blocked."""
    x0: int
    y0: int

    def local(self, cell: Cell) -> Cell:
        """``cell`` of the whole map in the corridor's coordinates."""
        return (cell[0] - self.x0, cell[1] - self.y0)

    def on_map(self, cell: Cell) -> Cell:
        """``cell`` of the corridor in the whole map's coordinates."""
        return (cell[0] + self.x0, cell[1] + self.y0)

    def path_on_map(self, path: tuple[Cell, ...]) -> tuple[Cell, ...]:
        """A path of the corridor in the whole map's coordinates."""
        return tuple(self.on_map(cell) for cell in path)


def corridor_crop(grid: GridMap, raw_path: tuple[Cell, ...]) -> Corridor:
    """The corridor around ``raw_path`` as its own small map (step 1)."""
    cells = np.asarray(raw_path, dtype=np.int64).reshape(-1, 2)
    r = REPAIR_CORRIDOR_CELLS
    x0 = max(int(cells[:, 0].min()) - r, 0)
    y0 = max(int(cells[:, 1].min()) - r, 0)
    x1 = min(int(cells[:, 0].max()) + r, grid.width - 1)
    y1 = min(int(cells[:, 1].max()) + r, grid.height - 1)
    near = np.zeros((y1 - y0 + 1, x1 - x0 + 1), dtype=np.bool_)
    for dy in range(-r, r + 1):
        ys = np.clip(cells[:, 1] + dy - y0, 0, near.shape[0] - 1)
        for dx in range(-r, r + 1):
            xs = np.clip(cells[:, 0] + dx - x0, 0, near.shape[1] - 1)
            near[ys, xs] = True
    blocked = grid.blocked[y0 : y1 + 1, x0 : x1 + 1] | ~near
    return Corridor(GridMap(blocked, grid.resolution), x0, y0)


def _on_map(event: Event, corridor: Corridor, expanded_before: int) -> Event:
    """A re-search event in the whole map's coordinates, its expansion index continued."""
    shift = corridor.on_map
    if isinstance(event, NodeImproved):
        return dataclasses.replace(event, cell=shift(event.cell), parent=shift(event.parent))
    if isinstance(event, NodeOpened | NodeExpanded):
        parent = None if event.parent is None else shift(event.parent)
        moved = dataclasses.replace(event, cell=shift(event.cell), parent=parent)
        if isinstance(moved, NodeExpanded):
            moved = dataclasses.replace(moved, index=expanded_before + moved.index)
        return moved
    return event


def repair_events(
    grid: GridMap,
    setup: BestFirstSetup,
    search: Iterator[Event],
    start: Cell,
    goal: Cell,
    *,
    algorithm: str,
) -> Iterator[Event]:
    """The weighted search's events, then the repair of its route (see the module docstring)."""
    finished: SearchFinished | None = None
    for event in search:
        if isinstance(event, SearchFinished):
            finished = event
            break
        yield event
    if finished is None:
        raise RuntimeError("the search ended without a SearchFinished event")
    if finished.status is not SearchStatus.FOUND:
        yield finished
        return
    corridor = corridor_crop(grid, finished.raw_path)
    yield RouteRepairStarted(finished.raw_path, REPAIR_CORRIDOR_CELLS, finished.expanded)
    unweighted = BestFirstSetup(
        heuristic=setup.heuristic, weight=1.0, corner_cutting=setup.corner_cutting
    )
    local = corridor.local
    repaired: SearchFinished | None = None
    for event in setup_events(
        unweighted, corridor.grid, local(start), local(goal), algorithm=algorithm
    ):
        if isinstance(event, SearchFinished):
            repaired = event
        elif isinstance(event, NodeOpened | NodeImproved | NodeExpanded):
            yield _on_map(event, corridor, finished.expanded)
    assert repaired is not None and repaired.status is SearchStatus.FOUND  # the route is inside
    yield SearchFinished(
        SearchStatus.FOUND,
        corridor.path_on_map(repaired.raw_path),
        expanded=finished.expanded + repaired.expanded,
        generated=finished.generated + repaired.generated,
    )
