"""planner: Dijkstra, A*, the improved A* (IA*), Theta* and ACO on occupancy grids.

The search is a generator of events (``search``); ``plan`` returns the finished
result. This package imports numpy (and numba for its kernel) and nothing of
viser or file formats.
"""

from planner.errors import (
    CellBlocked,
    GoalBlocked,
    GoalOutOfBounds,
    InvalidCell,
    InvalidGrid,
    InvalidParameter,
    OutOfBounds,
    PlannerError,
    StartBlocked,
    StartOutOfBounds,
    UnknownAlgorithm,
    UnknownOption,
)
from planner.events import SearchStatus
from planner.grid import Cell, GridMap, Point, as_cell
from planner.result import Metrics, PlanResult, SearchRecord

__all__ = [
    "Cell",
    "CellBlocked",
    "GoalBlocked",
    "GoalOutOfBounds",
    "GridMap",
    "InvalidCell",
    "InvalidGrid",
    "InvalidParameter",
    "Metrics",
    "OutOfBounds",
    "PlanResult",
    "PlannerError",
    "Point",
    "SearchRecord",
    "SearchStatus",
    "StartBlocked",
    "StartOutOfBounds",
    "UnknownAlgorithm",
    "UnknownOption",
    "as_cell",
]
