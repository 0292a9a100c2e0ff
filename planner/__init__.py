"""planner: Dijkstra, A*, the improved A* (IA*), Theta* and ACO on occupancy grids.

The search is a generator of events (``search``); ``plan`` returns the finished
result. This package imports numpy (and numba for its kernel) and nothing of
viser or file formats.

Where each part of the paper lives:

- the map and its coordinates (§2.1): :mod:`planner.grid`;
- the moves and the child-node rules (§3.3, Fig. 7): :mod:`planner.moves`;
- the heuristics (Eq. 3–5, 8): :mod:`planner.heuristics`;
- the obstacle rate and the weight (Eq. 6, 9): :mod:`planner.obstacle_rate`;
- the best-first loop (§2.2, §3.5 steps 2–9): :mod:`planner.search`;
- the smoothing (§3.4, Eq. 10–13): :mod:`planner.smoothing`;
- IA* put together (§3.5 steps 1–11): :mod:`planner.improved_astar`;
- the measures (Tables 1–6): :mod:`planner.measures`, and each path's clearance:
  :mod:`planner.clearance`;
- beyond the paper: the taut smoothing (:mod:`planner.taut`, compiled in
  :mod:`planner.taut_kernel`) and IA*'s route repair (:mod:`planner.route_repair`);
  :mod:`planner.final_path` runs whichever smoothing a plan asks for;
- the registry, ``search`` and ``plan``: :mod:`planner.algorithms`, :mod:`planner.plan`;
- the checked query: :mod:`planner.query`; stopping a plan from another thread:
  :mod:`planner.cancel`;
- what a plan keeps: :mod:`planner.record` (the touched cells), :mod:`planner.log`
  (the ordered events), :mod:`planner.result`; stepping through it:
  :mod:`planner.replay`;
- algorithms from outside (``register``, entry points): :mod:`planner.registry`, whose
  streams :mod:`planner.protocol` checks against docs/EVENTS.md;
- trace files (``save_trace``, ``load_trace``): :mod:`planner.trace`.

``planner.search``, ``planner.plan`` and ``planner.obstacle_rate`` are the
*functions* (docs/ARCHITECTURE.md names them so); their modules share the names, so
reach into a module with ``from planner.search import best_first_events``,
not with ``import planner.search``.

Examples
--------
>>> import planner
>>> grid = planner.GridMap([[False] * 6] * 6)
>>> result = planner.plan(grid, (0, 0), (5, 3), "ia-star", engine="reference")
>>> result.success, result.path.tolist()
(True, [[0.5, 0.5], [5.5, 3.5]])

References
----------
Processes 2024, 12(5), 855. DOI: 10.3390/pr12050855
"""

from planner.algorithms import ALGORITHMS, AlgorithmSpec
from planner.cancel import CancelFlag, PlanCancelled
from planner.errors import (
    CellBlocked,
    GoalBlocked,
    GoalOutOfBounds,
    InvalidCell,
    InvalidGrid,
    InvalidParameter,
    OutOfBounds,
    PlannerError,
    PluginError,
    StartBlocked,
    StartOutOfBounds,
    TraceError,
    UnknownAlgorithm,
    UnknownOption,
)
from planner.events import EVENTS_VERSION, SearchStatus
from planner.grid import Cell, GridMap, Point, as_cell
from planner.heuristics import HEURISTICS
from planner.log import EventLog
from planner.measures import compute_metrics, count_turns, path_length, turn_angle_deg
from planner.moves import MOVES, SQRT2, Move
from planner.obstacle_rate import obstacle_rate, per_node_weights, weight_from_rate
from planner.params import ParamInfo, resolve_options
from planner.plan import ENGINES, plan, search, warm_up
from planner.query import Query, check_query
from planner.record import CellRecord, DenseRecord, SearchRecord
from planner.registry import register  # also gives ALGORITHMS its entry-point scan
from planner.replay import Replay, ReplayState, SmoothingState
from planner.result import Metrics, PlanResult
from planner.smoothing import segment_clearance, smooth_path
from planner.trace import Trace, load_trace, save_trace

__all__ = [
    "ALGORITHMS",
    "ENGINES",
    "EVENTS_VERSION",
    "HEURISTICS",
    "MOVES",
    "SQRT2",
    "AlgorithmSpec",
    "CancelFlag",
    "Cell",
    "CellBlocked",
    "CellRecord",
    "DenseRecord",
    "EventLog",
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
    "PlanCancelled",
    "PlanResult",
    "PlannerError",
    "PluginError",
    "Point",
    "Query",
    "Replay",
    "ReplayState",
    "SearchRecord",
    "SearchStatus",
    "SmoothingState",
    "StartBlocked",
    "StartOutOfBounds",
    "Trace",
    "TraceError",
    "UnknownAlgorithm",
    "UnknownOption",
    "as_cell",
    "check_query",
    "compute_metrics",
    "count_turns",
    "load_trace",
    "obstacle_rate",
    "path_length",
    "per_node_weights",
    "plan",
    "register",
    "resolve_options",
    "save_trace",
    "search",
    "segment_clearance",
    "smooth_path",
    "turn_angle_deg",
    "warm_up",
    "weight_from_rate",
]
