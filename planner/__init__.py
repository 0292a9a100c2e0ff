"""planner: Dijkstra, A*, the improved A* (IA*), Theta* and ACO on occupancy grids.

The search is a generator of events (``search``); ``plan`` returns the finished
result. This package imports numpy (and numba for its kernel) and nothing of
viser or file formats.
"""

from planner.algorithms import ALGORITHMS, AlgorithmSpec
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
from planner.heuristics import HEURISTICS
from planner.measures import compute_metrics, count_turns, path_length, turn_angle_deg
from planner.moves import MOVES, SQRT2, Move
from planner.obstacle_rate import obstacle_rate, per_node_weights, weight_from_rate
from planner.params import ParamInfo, resolve_options
from planner.plan import ENGINES, plan, search
from planner.result import Metrics, PlanResult, SearchRecord
from planner.smoothing import segment_clearance, smooth_path

__all__ = [
    "ALGORITHMS",
    "ENGINES",
    "HEURISTICS",
    "MOVES",
    "SQRT2",
    "AlgorithmSpec",
    "Cell",
    "CellBlocked",
    "GoalBlocked",
    "GoalOutOfBounds",
    "GridMap",
    "InvalidCell",
    "InvalidGrid",
    "InvalidParameter",
    "Metrics",
    "Move",
    "OutOfBounds",
    "ParamInfo",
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
    "compute_metrics",
    "count_turns",
    "obstacle_rate",
    "path_length",
    "per_node_weights",
    "plan",
    "resolve_options",
    "search",
    "segment_clearance",
    "smooth_path",
    "turn_angle_deg",
    "weight_from_rate",
]
