"""The best-first generator (Dijkstra, A*, IA*) against independent oracles and its own contract.

Oracles: SciPy's csgraph Dijkstra on the grid graph built in ``tests/oracles.py``
(optimal costs, reachability), a move check written here from the occupancy
array alone, and a linear-scan replay of OPEN (the tie rule ``(f, −g, seq)``
without a heap).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence

import numpy as np
import pytest
from grid_queries import Query, queries
from hypothesis import given
from hypothesis import strategies as st
from oracles import shortest_cost, shortest_costs

import planner
from planner.events import (
    Event,
    NodeExpanded,
    NodeImproved,
    NodeOpened,
    PlanFinished,
    SearchFinished,
    SearchStarted,
    SearchStatus,
)
from planner.grid import Cell, GridMap
from planner.measures import path_length


def events_of(query: Query, algorithm: str, **options: object) -> list[Event]:
    grid, start, goal = query
    return list(planner.search(grid, start, goal, algorithm, **options))


def finished_of(events: Sequence[Event]) -> SearchFinished:
    found = [event for event in events if isinstance(event, SearchFinished)]
    assert len(found) == 1
    return found[0]


def legal_step(blocked: np.ndarray, a: Cell, b: Cell, corner_cutting: bool) -> bool:
    """One 8-connected move, checked from the occupancy array alone (not planner.moves)."""
    height, width = blocked.shape

    def free(x: int, y: int) -> bool:
        return 0 <= x < width and 0 <= y < height and not blocked[y, x]

    dx, dy = b[0] - a[0], b[1] - a[1]
    if max(abs(dx), abs(dy)) != 1 or not free(*a) or not free(*b):
        return False
    if dx != 0 and dy != 0 and not corner_cutting:
        return free(a[0] + dx, a[1]) and free(a[0], a[1] + dy)
    return True


def raw_cost(path: Sequence[Cell], resolution: float) -> float:
    return path_length([(x * resolution, y * resolution) for x, y in path])


# -- optimality -------------------------------------------------------------------------------
@given(
    queries(resolutions=(1.0, 0.5)),
    st.booleans(),
    st.sampled_from(["dijkstra", "astar-euclidean", "astar-octile", "astar-chebyshev"]),
)
def test_optimal_cost_equals_csgraph_dijkstra(
    query: Query, corner_cutting: bool, which: str
) -> None:
    grid, start, goal = query
    if which == "dijkstra":
        events = events_of(query, "dijkstra", corner_cutting=corner_cutting)
    else:
        heuristic = which.split("-")[1]
        events = events_of(query, "astar", corner_cutting=corner_cutting, heuristic=heuristic)
    finished = finished_of(events)
    optimal = shortest_cost(grid.blocked, start, goal, corner_cutting, grid.resolution)
    if math.isinf(optimal):
        assert finished.status is SearchStatus.NO_PATH
        assert finished.raw_path == ()
        assert isinstance(events[-1], PlanFinished) and events[-1].path == ()
        return
    assert finished.status is SearchStatus.FOUND
    path = finished.raw_path
    assert path[0] == start and path[-1] == goal
    assert all(legal_step(grid.blocked, a, b, corner_cutting) for a, b in itertools.pairwise(path))
    assert raw_cost(path, grid.resolution) == pytest.approx(optimal, abs=1e-9)
    # The goal's g (closed last) is the cost of that same path.
    goal_expansion = [e for e in events if isinstance(e, NodeExpanded)][-1]
    assert goal_expansion.cell == goal
    assert goal_expansion.g == pytest.approx(optimal, abs=1e-9)


@given(queries(max_side=15), st.booleans())
def test_dijkstra_closes_exactly_the_reachable_cells_when_the_goal_is_cut_off(
    query: Query, corner_cutting: bool
) -> None:
    grid, start, _ = query
    # Wall off a goal in a fresh column to the right: unreachable by construction.
    occupancy = np.zeros((grid.height, grid.width + 2), dtype=bool)
    occupancy[:, : grid.width] = grid.occupancy
    occupancy[:, grid.width] = True
    walled = GridMap(occupancy, grid.resolution)
    goal = (grid.width + 1, 0)
    finished = finished_of(
        list(planner.search(walled, start, goal, "dijkstra", corner_cutting=corner_cutting))
    )
    reachable = np.isfinite(shortest_costs(walled.blocked, start, corner_cutting)).sum()
    assert finished.status is SearchStatus.NO_PATH
    assert finished.expanded == reachable
    assert finished.generated == reachable


# -- the loop's contract ----------------------------------------------------------------------
def replay_open_list(events: Sequence[Event]) -> None:
    """Check every expansion against a linear scan of OPEN keyed (f, −g, seq)."""
    entries: dict[Cell, tuple[float, float, int]] = {}
    closed: set[Cell] = set()
    seq = 0
    expansions = 0
    for event in events:
        if isinstance(event, NodeOpened):
            assert event.cell not in entries and event.cell not in closed
            entries[event.cell] = (event.f, -event.g, seq)
            seq += 1
        elif isinstance(event, NodeImproved):
            assert event.cell in entries, "only a cell in OPEN can improve"
            assert event.g < event.old_g
            entries[event.cell] = (event.f, -event.g, seq)
            seq += 1
        elif isinstance(event, NodeExpanded):
            best = min(entries, key=lambda cell: entries[cell])
            assert event.cell == best, f"expanded {event.cell}, but {best} had the smallest key"
            assert event.f == entries[best][0] and event.g == -entries[best][1]
            assert event.index == expansions
            del entries[best]
            closed.add(best)
            expansions += 1
            assert event.open_size == len(entries)


@given(
    queries(max_side=14),
    st.booleans(),
    st.sampled_from(["dijkstra", "astar", "ia-star"]),
    st.sampled_from(["euclidean", "manhattan", "chebyshev", "octile"]),
)
def test_expansions_follow_the_tie_rule_and_counts_match(
    query: Query, corner_cutting: bool, algorithm: str, heuristic: str
) -> None:
    options: dict[str, object] = {}
    if algorithm == "astar":
        options = {"corner_cutting": corner_cutting, "heuristic": heuristic, "weight": 1.5}
    elif algorithm == "dijkstra":
        options = {"corner_cutting": corner_cutting}
    else:
        options = {"child_rules": corner_cutting, "heuristic": heuristic, "smoothing": False}
    events = events_of(query, algorithm, **options)
    replay_open_list(events)
    finished = finished_of(events)
    opened = {e.cell for e in events if isinstance(e, NodeOpened)}
    expanded = [e.cell for e in events if isinstance(e, NodeExpanded)]
    assert len(expanded) == len(set(expanded)), "a closed cell was reopened"
    assert finished.expanded == len(expanded)
    assert finished.generated == len(opened)


def test_children_are_opened_in_the_papers_order_and_ties_go_to_the_earlier_push() -> None:
    grid = GridMap(np.zeros((3, 3), dtype=bool))
    events = list(planner.search(grid, (1, 1), (0, 0), "dijkstra"))
    opened = [e.cell for e in events if isinstance(e, NodeOpened)]
    # S, then positions 1..8: upper-left, up, upper-right, right, lower-right, down, ...
    assert opened == [(1, 1), (0, 2), (1, 2), (2, 2), (2, 1), (2, 0), (1, 0), (0, 0), (0, 1)]
    expanded = [e.cell for e in events if isinstance(e, NodeExpanded)]
    # f = g: the four cardinals (g = 1) in push order, then the diagonals in push order.
    assert expanded == [(1, 1), (1, 2), (2, 1), (1, 0), (0, 1), (0, 2), (2, 2), (2, 0), (0, 0)]


def test_equal_f_prefers_the_larger_g() -> None:
    # Octile is exact on an empty grid, so from S=(0,0) to G=(2,1) the children
    # (1,0) (g=1) and (1,1) (g=√2) tie at f = 1+√2; the deeper (1,1) goes first,
    # and then G (g = √2+1) before (1,0).
    grid = GridMap(np.zeros((2, 3), dtype=bool))
    events = list(planner.search(grid, (0, 0), (2, 1), "astar", heuristic="octile"))
    replay_open_list(events)
    opened = {e.cell: (e.f, e.g) for e in events if isinstance(e, NodeOpened)}
    assert opened[(1, 0)][0] == opened[(1, 1)][0] and opened[(1, 0)][1] < opened[(1, 1)][1]
    expanded = [e.cell for e in events if isinstance(e, NodeExpanded)]
    assert expanded == [(0, 0), (1, 1), (2, 1)]


@given(queries(max_side=12), st.sampled_from(["dijkstra", "astar", "ia-star"]))
def test_search_is_deterministic(query: Query, algorithm: str) -> None:
    assert events_of(query, algorithm) == events_of(query, algorithm)


def test_start_equal_to_goal_is_a_one_cell_path() -> None:
    grid = GridMap(np.zeros((3, 3), dtype=bool))
    for algorithm in ("dijkstra", "astar", "ia-star"):
        events = list(planner.search(grid, (1, 2), (1, 2), algorithm))
        finished = finished_of(events)
        assert finished.status is SearchStatus.FOUND
        assert finished.raw_path == ((1, 2),)
        assert (finished.expanded, finished.generated) == (1, 1)
        assert isinstance(events[-1], PlanFinished) and events[-1].path == ((1.5, 2.5),)
        result = planner.plan(grid, (1, 2), (1, 2), algorithm, engine="reference")
        assert result.metrics.length_m == 0.0 and result.metrics.turns == 0


def test_max_expansions_stops_after_exactly_that_many() -> None:
    grid = GridMap(np.zeros((10, 10), dtype=bool))
    for limit in (0, 1, 5):
        finished = finished_of(
            list(planner.search(grid, (0, 0), (9, 9), "dijkstra", max_expansions=limit))
        )
        assert finished.status is SearchStatus.STOPPED
        assert finished.expanded == limit
        assert finished.raw_path == ()
    # A limit the search does not reach changes nothing.
    unlimited = finished_of(list(planner.search(grid, (0, 0), (9, 9), "astar")))
    limited = finished_of(list(planner.search(grid, (0, 0), (9, 9), "astar", max_expansions=10**6)))
    assert limited == unlimited


def test_should_stop_is_asked_before_each_expansion() -> None:
    grid = GridMap(np.zeros((10, 10), dtype=bool))
    calls: list[int] = []

    def stop() -> bool:
        calls.append(1)
        return len(calls) > 3

    events = list(planner.search(grid, (0, 0), (9, 9), "dijkstra", should_stop=stop))
    finished = finished_of(events)
    assert finished.status is SearchStatus.STOPPED
    assert finished.expanded == 3
    assert isinstance(events[-1], PlanFinished) and events[-1].status is SearchStatus.STOPPED


@given(queries(max_side=14), st.sampled_from(["dijkstra", "astar", "ia-star"]))
def test_event_order_follows_the_events_module(query: Query, algorithm: str) -> None:
    events = events_of(query, algorithm)
    assert isinstance(events[0], SearchStarted)
    assert isinstance(events[-1], PlanFinished)
    kinds = [type(e).__name__ for e in events]
    assert kinds.count("SearchStarted") == 1 and kinds.count("PlanFinished") == 1
    end = kinds.index("SearchFinished")
    assert set(kinds[1:end]) <= {"NodeOpened", "NodeImproved", "NodeExpanded"}
    assert kinds[1] == "NodeOpened" and events[1].parent is None  # S is opened first
    tail = kinds[end + 1 : -1]
    if tail:
        assert algorithm == "ia-star" and finished_of(events).status is SearchStatus.FOUND
        assert tail[0] == "SmoothingStarted" and tail[-1] == "SmoothingFinished"
        assert set(tail[1:-1]) <= {"SegmentChecked", "PathNodeKept"}


@given(queries(max_side=16), st.sampled_from([1.5, 2.0, 4.0]), st.booleans())
def test_weighted_astar_is_at_most_w_times_optimal(
    query: Query, weight: float, corner_cutting: bool
) -> None:
    grid, start, goal = query
    finished = finished_of(events_of(query, "astar", weight=weight, corner_cutting=corner_cutting))
    optimal = shortest_cost(grid.blocked, start, goal, corner_cutting, grid.resolution)
    if math.isinf(optimal):
        assert finished.status is SearchStatus.NO_PATH
        return
    assert raw_cost(finished.raw_path, grid.resolution) <= weight * optimal + 1e-9
