"""The compiled kernels agree with the reference generator, event for event.

The generator (``planner.search.best_first_events``) is the reference; the
kernel (``planner.fast`` over ``planner.kernel``) must produce the same event
log in the same order (``EventLog``, entry for entry), the same sparse record
(touched cells in the same order; expansion order, parents, state exactly;
g, h, f bit for bit, which is stronger than the 1e-9 the contract asks) and
the same raw path, on Hypothesis-generated grids of several sizes and
densities, under both corner rules, every heuristic, plain and IA* weights
(one number and the per-node array) and ``max_expansions`` cuts.

Independent oracles back the two up: SciPy's csgraph Dijkstra for the optimal
cost under each corner rule (so a bug shared by both engines still fails).
"""

from __future__ import annotations

import math
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from planner.events import Event, LineOfSightChecked, NodeImproved, SearchFinished, SearchStatus
from planner.fast import kernel_best_first, kernel_smooth, kernel_theta_star, warm_up
from planner.grid import Cell, GridMap
from planner.heuristics import HEURISTICS
from planner.line_of_sight import line_of_sight
from planner.log import LOGGED_EVENTS, EventLog
from planner.obstacle_rate import obstacle_rate, per_node_weights, weight_from_rate
from planner.record import SearchRecord
from planner.search import best_first_events
from planner.smoothing import segment_clearance, smooth_path
from planner.theta_star import theta_star_events

REPO = Path(__file__).resolve().parents[2]
JIT_DISABLED = os.environ.get("NUMBA_DISABLE_JIT", "0") not in ("", "0")
HEURISTIC_NAMES = ("zero", "euclidean", "manhattan", "chebyshev", "octile")


# -- helpers -----------------------------------------------------------------------------------
def generator_events(
    grid: GridMap,
    start: Cell,
    goal: Cell,
    heuristic: str,
    weight: float | npt.NDArray[np.float64],
    corner_cutting: bool,
    max_expansions: int | None,
) -> list[Event]:
    return list(
        best_first_events(
            grid,
            start,
            goal,
            algorithm="test",
            heuristic=HEURISTICS[heuristic],
            weight=weight,
            corner_cutting=corner_cutting,
            max_expansions=max_expansions,
        )
    )


def search_events(events: list[Event]) -> list[Event]:
    """The generator's events of the kinds an ``EventLog`` holds, in order."""
    return [e for e in events if isinstance(e, LOGGED_EVENTS)]


def assert_logs_equal(kernel: EventLog | None, events: list[Event]) -> None:
    """The kernel's log equals the generator's events, entry for entry and as objects."""
    assert kernel is not None
    reference = EventLog.from_events(events)
    # As objects first: a failure then names the first differing event.
    assert list(kernel.events()) == search_events(events)
    assert kernel.equals(reference)
    assert kernel.kind.dtype == np.int8 and kernel.cell.dtype == np.int32


def _outcome(search: Any) -> tuple[Any, ...]:
    """Status, raw path and counts of a kernel search or a ``SearchFinished`` event."""
    return (search.status, search.raw_path, search.expanded, search.generated)


def assert_records_equal(kernel: SearchRecord, reference: SearchRecord) -> None:
    assert len(kernel) == len(reference)
    np.testing.assert_array_equal(kernel.cell_array, reference.cell_array)
    np.testing.assert_array_equal(kernel.expansion_order, reference.expansion_order)
    np.testing.assert_array_equal(kernel.expansion_index, reference.expansion_index)
    np.testing.assert_array_equal(kernel.parent, reference.parent)
    np.testing.assert_array_equal(kernel.state, reference.state)
    np.testing.assert_array_equal(kernel.opened_at, reference.opened_at)
    # Bit-identical (the same float operations in the same order).
    np.testing.assert_array_equal(kernel.g, reference.g)
    np.testing.assert_array_equal(kernel.h, reference.h)
    np.testing.assert_array_equal(kernel.f, reference.f)
    assert kernel.equals(reference)
    assert kernel.g.dtype == np.float64 and kernel.parent.dtype == np.int32
    assert kernel.state.dtype == np.uint8 and kernel.expansion_order.dtype == np.int32
    assert list(kernel.cells()) == list(reference.cells())


def check_agreement(
    grid: GridMap,
    start: Cell,
    goal: Cell,
    heuristic: str,
    weight: float | npt.NDArray[np.float64],
    corner_cutting: bool,
    max_expansions: int | None,
) -> SearchFinished:
    """Run both engines on one query and assert they agree in every respect."""
    events = generator_events(grid, start, goal, heuristic, weight, corner_cutting, max_expansions)
    finished = events[-1]
    assert isinstance(finished, SearchFinished)
    options: dict[str, Any] = {
        "heuristic": heuristic,
        "weight": weight,
        "corner_cutting": corner_cutting,
        "max_expansions": max_expansions,
    }
    found = kernel_best_first(grid, start, goal, want_record=True, want_log=True, **options)
    assert_logs_equal(found.log, events)
    assert found.status is finished.status
    assert found.raw_path == finished.raw_path
    assert found.expanded == finished.expanded
    assert found.generated == finished.generated
    assert found.record is not None
    assert_records_equal(found.record, SearchRecord.from_events(grid.shape, events))
    lean = kernel_best_first(grid, start, goal, want_record=False, **options)
    assert lean.record is None and lean.log is None
    assert (lean.status, lean.raw_path, lean.expanded) == (
        found.status,
        found.raw_path,
        found.expanded,
    )
    return finished


def scipy_cost(grid: GridMap, start: Cell, goal: Cell, corner_cutting: bool) -> float:
    """Optimal cost S→G in metres by SciPy's Dijkstra on the 8-connected graph (the oracle)."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import dijkstra

    blocked = grid.blocked
    height, width = blocked.shape
    index = np.arange(height * width).reshape(height, width)
    rows, cols, costs = [], [], []
    for dx in (-1, 0, 1):
        for dy in (-1, 0, 1):
            if dx == dy == 0:
                continue
            for y in range(height):
                for x in range(width):
                    nx, ny = x + dx, y + dy
                    if not (0 <= nx < width and 0 <= ny < height):
                        continue
                    if blocked[y, x] or blocked[ny, nx]:
                        continue
                    diagonal = dx != 0 and dy != 0
                    if diagonal and not corner_cutting and (blocked[y, nx] or blocked[ny, x]):
                        continue
                    rows.append(index[y, x])
                    cols.append(index[ny, nx])
                    costs.append(grid.resolution * (np.sqrt(2.0) if diagonal else 1.0))
    graph = coo_matrix((costs, (rows, cols)), shape=(height * width,) * 2).tocsr()
    dist = dijkstra(graph, indices=index[start[1], start[0]])
    return float(dist[index[goal[1], goal[0]]])


# -- strategies ---------------------------------------------------------------------------------
@st.composite
def queries(draw: st.DrawFn, max_side: int = 14) -> tuple[GridMap, Cell, Cell]:
    width = draw(st.integers(1, max_side))
    height = draw(st.integers(1, max_side))
    density = draw(st.sampled_from([0.0, 0.1, 0.25, 0.4, 0.55]))
    seed = draw(st.integers(0, 2**32 - 1))
    resolution = draw(st.sampled_from([1.0, 0.5, 0.3, 2.5]))
    occupancy = np.random.default_rng(seed).random((height, width)) < density
    free = np.argwhere(~occupancy)
    if len(free) == 0:
        occupancy[0, 0] = False
        free = np.argwhere(~occupancy)
    sy, sx = free[draw(st.integers(0, len(free) - 1))]
    gy, gx = free[draw(st.integers(0, len(free) - 1))]
    return GridMap(occupancy, resolution), (int(sx), int(sy)), (int(gx), int(gy))


def weight_for(
    kind: str, grid: GridMap, start: Cell, goal: Cell, factor: float
) -> float | npt.NDArray[np.float64]:
    if kind == "one":
        return 1.0
    if kind == "factor":
        return factor
    if kind == "ia-star":
        return weight_from_rate(obstacle_rate(grid, start, goal))
    return per_node_weights(grid, goal)


# -- the agreement tests ------------------------------------------------------------------------
@settings(max_examples=400)
@given(
    query=queries(),
    heuristic=st.sampled_from(HEURISTIC_NAMES),
    weight_kind=st.sampled_from(["one", "factor", "ia-star", "per-node"]),
    factor=st.floats(1.0, 6.0),
    corner_cutting=st.booleans(),
    max_expansions=st.one_of(st.none(), st.integers(0, 40)),
)
def test_kernel_matches_generator_event_for_event(
    query: tuple[GridMap, Cell, Cell],
    heuristic: str,
    weight_kind: str,
    factor: float,
    corner_cutting: bool,
    max_expansions: int | None,
) -> None:
    grid, start, goal = query
    weight = weight_for(weight_kind, grid, start, goal, factor)
    check_agreement(grid, start, goal, heuristic, weight, corner_cutting, max_expansions)


@settings(max_examples=60)
@given(
    query=queries(max_side=60),
    heuristic=st.sampled_from(HEURISTIC_NAMES),
    corner_cutting=st.booleans(),
    per_node=st.booleans(),
)
def test_kernel_matches_generator_on_larger_grids(
    query: tuple[GridMap, Cell, Cell], heuristic: str, corner_cutting: bool, per_node: bool
) -> None:
    grid, start, goal = query
    weight = per_node_weights(grid, goal) if per_node else 1.0
    check_agreement(grid, start, goal, heuristic, weight, corner_cutting, None)


@settings(max_examples=40)
@given(
    query=queries(max_side=16),
    heuristic=st.sampled_from(["zero", "euclidean", "octile", "chebyshev"]),
    corner_cutting=st.booleans(),
)
def test_admissible_search_cost_equals_scipy_dijkstra(
    query: tuple[GridMap, Cell, Cell], heuristic: str, corner_cutting: bool
) -> None:
    """With w = 1 and a consistent heuristic the kernel's path is optimal (SciPy oracle)."""
    grid, start, goal = query
    found = kernel_best_first(
        grid,
        start,
        goal,
        heuristic=heuristic,
        weight=1.0,
        corner_cutting=corner_cutting,
        max_expansions=None,
        want_record=True,
    )
    optimum = scipy_cost(grid, start, goal, corner_cutting)
    if np.isinf(optimum):
        assert found.status is SearchStatus.NO_PATH and found.raw_path == ()
        return
    assert found.status is SearchStatus.FOUND
    assert found.record is not None
    at_goal = found.record.at(goal)
    assert at_goal is not None and at_goal.g == pytest.approx(optimum, abs=1e-9)
    # The raw path is a chain of legal moves whose length is that cost.
    length = 0.0
    for (ax, ay), (bx, by) in zip(found.raw_path, found.raw_path[1:], strict=False):
        dx, dy = bx - ax, by - ay
        assert max(abs(dx), abs(dy)) == 1
        assert grid.is_free((bx, by))
        if dx and dy and not corner_cutting:
            assert grid.is_free((ax + dx, ay)) and grid.is_free((ax, ay + dy))
        length += grid.resolution * (np.sqrt(2.0) if dx and dy else 1.0)
    assert length == pytest.approx(optimum, abs=1e-9)


# -- Theta* -----------------------------------------------------------------------------------
def check_theta_agreement(
    grid: GridMap,
    start: Cell,
    goal: Cell,
    heuristic: str = "euclidean",
    max_expansions: int | None = None,
    clearance: float = 0.0,
) -> EventLog:
    """Run Theta* on both engines and assert they agree in every respect; the kernel's log."""
    events = list(
        theta_star_events(
            grid,
            start,
            goal,
            heuristic=heuristic,
            max_expansions=max_expansions,
            clearance=clearance,
        )
    )
    finished = events[-1]
    assert isinstance(finished, SearchFinished)
    options: dict[str, Any] = {
        "heuristic": heuristic,
        "max_expansions": max_expansions,
        "clearance": clearance,
    }
    found = kernel_theta_star(grid, start, goal, want_record=True, want_log=True, **options)
    assert_logs_equal(found.log, events)
    assert _outcome(found) == _outcome(finished)
    assert found.record is not None
    assert_records_equal(found.record, SearchRecord.from_events(grid.shape, events))
    lean = kernel_theta_star(grid, start, goal, want_record=False, **options)
    assert _outcome(lean) == _outcome(found)
    assert found.log is not None
    return found.log


@settings(max_examples=200)
@given(
    query=queries(max_side=24),
    heuristic=st.sampled_from(["euclidean", "manhattan", "chebyshev", "octile"]),
    max_expansions=st.one_of(st.none(), st.integers(0, 40)),
)
def test_theta_star_kernel_matches_generator_event_for_event(
    query: tuple[GridMap, Cell, Cell], heuristic: str, max_expansions: int | None
) -> None:
    """Theta*: the same events, line-of-sight tests included, and the same record and path."""
    check_theta_agreement(*query, heuristic, max_expansions)


# Clearances in cells: below r = 1/√2, at it, just above, at exactly one cell (a segment
# one cell from an obstacle centre is then *not* clear: the rule is "> clearance"), between
# cells, and wide.
CLEARANCE_CELLS = (0.3, math.sqrt(0.5), 0.71, 0.8, 1.0, 1.3, math.sqrt(2.0), 2.0, 2.6)


@settings(max_examples=200)
@given(
    query=queries(max_side=24),
    heuristic=st.sampled_from(["euclidean", "manhattan", "chebyshev", "octile"]),
    max_expansions=st.one_of(st.none(), st.integers(0, 40)),
    cells=st.sampled_from(CLEARANCE_CELLS),
)
def test_theta_star_clearance_kernel_matches_generator_event_for_event(
    query: tuple[GridMap, Cell, Cell], heuristic: str, max_expansions: int | None, cells: float
) -> None:
    """Theta* with clearance: the same events (each line of sight's answer with the clearance
    test), record, path and counts, at every resolution (the clearance is in metres)."""
    grid = query[0]
    check_theta_agreement(*query, heuristic, max_expansions, cells * grid.resolution)


# -- smoothing --------------------------------------------------------------------------------
@settings(max_examples=300)
@given(
    query=queries(max_side=32),
    corner_cutting=st.booleans(),
    k=st.sampled_from([1.0, 0.5, 0.3, 0.7, 2.0, 3.5]),
    d_over_res=st.sampled_from([None, 0.71, 0.8, 1.0, 1.5, 2.6]),
)
def test_kernel_smooth_equals_reference_smoothing(
    query: tuple[GridMap, Cell, Cell], corner_cutting: bool, k: float, d_over_res: float | None
) -> None:
    """The same smoothed path, point for point (corner-cutting paths exercise the fallback)."""
    grid, start, goal = query
    found = kernel_best_first(
        grid,
        start,
        goal,
        heuristic="euclidean",
        weight=1.0,
        corner_cutting=corner_cutting,
        max_expansions=None,
        want_record=False,
    )
    if found.status is not SearchStatus.FOUND:
        return
    D = None if d_over_res is None else d_over_res * grid.resolution
    path = kernel_smooth(grid, found.raw_path, k, D)
    assert path == smooth_path(grid, found.raw_path, k=k, D=D)
    assert path[0] == grid.cell_center(start) and path[-1] == grid.cell_center(goal)


def brute_force_safe(
    grid: GridMap, a: tuple[float, float], b: tuple[float, float], D: float
) -> bool:
    """Safety by measuring *every* obstacle centre and the whole outer ring (no window)."""
    padded = np.ones((grid.height + 2, grid.width + 2), dtype=bool)
    padded[1:-1, 1:-1] = grid.blocked
    ys, xs = np.nonzero(padded)
    cx = (xs - 1 + 0.5) * grid.resolution
    cy = (ys - 1 + 0.5) * grid.resolution
    ax, ay = a
    abx, aby = b[0] - ax, b[1] - ay
    length2 = abx * abx + aby * aby
    t = (
        np.zeros_like(cx)
        if length2 == 0
        else np.clip(((cx - ax) * abx + (cy - ay) * aby) / length2, 0, 1)
    )
    d = np.sqrt((cx - ax - t * abx) ** 2 + (cy - ay - t * aby) ** 2)
    return bool((d > D).all())


@settings(max_examples=300)
@given(
    query=queries(max_side=24),
    ends=st.tuples(*[st.floats(-1.0, 1.0)] * 4),
    d_over_res=st.floats(0.71, 3.0),
)
def test_segment_safety_window_misses_no_cell(
    query: tuple[GridMap, Cell, Cell], ends: tuple[float, ...], d_over_res: float
) -> None:
    """The kernel's per-row window decides like a check of every obstacle (and the reference)."""
    from planner import kernel

    grid, start, goal = query
    res = grid.resolution
    # Segment ends near the two cells' centres (any angle, any length, off the centres too).
    a = ((start[0] + 0.5 + ends[0]) * res, (start[1] + 0.5 + ends[1]) * res)
    b = ((goal[0] + 0.5 + ends[2]) * res, (goal[1] + 0.5 + ends[3]) * res)
    D = d_over_res * res
    blocked = np.ascontiguousarray(grid.blocked)
    safe = kernel.segment_safe(blocked, res, a[0], a[1], b[0], b[1], D)
    assert safe == brute_force_safe(grid, a, b, D)
    assert safe == segment_clearance(grid, a, b, D)[0]


# -- fixed cases (also run with NUMBA_DISABLE_JIT=1 below) ---------------------------------------
TIE_GRID = GridMap(np.zeros((5, 6), dtype=bool))
WALL_GRID = GridMap(
    np.array(
        [
            [0, 0, 0, 0, 0, 0],
            [0, 1, 1, 1, 1, 0],
            [0, 0, 0, 0, 1, 0],
            [1, 1, 1, 0, 1, 0],
            [0, 0, 0, 0, 0, 0],
        ],
        dtype=bool,
    )
)
FIXED_CASES: list[tuple[Any, ...]] = [
    # An empty grid: many equal f values, so only the (f, -g, seq) tie-break fixes the order.
    (TIE_GRID, (0, 0), (5, 4), "zero", 1.0, False, None),
    (TIE_GRID, (0, 2), (5, 2), "manhattan", 1.0, True, None),
    # Euclidean on the empty grid reaches some cells cheaper later (NodeImproved).
    (TIE_GRID, (0, 0), (5, 4), "euclidean", 1.0, False, None),
    # A wall forces improvements (NodeImproved) and, with corner cutting, a different path.
    (WALL_GRID, (0, 0), (5, 4), "euclidean", 1.0, False, None),
    (WALL_GRID, (0, 0), (5, 4), "octile", 2.0, True, 7),
    (WALL_GRID, (0, 4), (5, 0), "chebyshev", per_node_weights(WALL_GRID, (5, 0)), False, None),
    # Unreachable goal: NO_PATH after exhausting the component.
    (GridMap(np.array([[0, 1, 0]], dtype=bool)), (0, 0), (2, 0), "euclidean", 1.0, True, None),
    # Start == goal: one expansion, path of one cell.
    (TIE_GRID, (3, 3), (3, 3), "euclidean", 1.0, False, None),
    # max_expansions = 0: STOPPED before any expansion.
    (TIE_GRID, (0, 0), (5, 4), "euclidean", 1.0, False, 0),
]


@pytest.mark.parametrize("case", FIXED_CASES, ids=lambda case: f"{case[1]}->{case[2]}-{case[3]}")
def test_fixed_cases_agree(case: tuple[Any, ...]) -> None:
    finished = check_agreement(*case)
    grid, start, goal = case[:3]
    if case[-1] == 0:
        assert finished.status is SearchStatus.STOPPED and finished.expanded == 0
    elif start == goal:
        assert finished.raw_path == (start,) and finished.expanded == 1
    elif grid.width == 3:
        assert finished.status is SearchStatus.NO_PATH and finished.generated == 1


FIXED_ANY_ANGLE = [
    (WALL_GRID, (0, 0), (5, 4)),
    (WALL_GRID, (0, 4), (5, 0)),
    (TIE_GRID, (0, 0), (5, 3)),
]


@pytest.mark.parametrize("case", FIXED_ANY_ANGLE, ids=lambda case: f"{case[1]}->{case[2]}")
def test_fixed_theta_and_smoothing_cases_agree(case: tuple[Any, ...]) -> None:
    grid, start, goal = case
    events = list(theta_star_events(grid, start, goal))
    theta = kernel_theta_star(
        grid,
        start,
        goal,
        heuristic="euclidean",
        max_expansions=None,
        want_record=False,
        want_log=True,
    )
    assert_logs_equal(theta.log, events)
    found = kernel_best_first(
        grid,
        start,
        goal,
        heuristic="euclidean",
        weight=1.0,
        corner_cutting=True,
        max_expansions=None,
        want_record=False,
    )
    for k, D in ((1.0, None), (0.5, 0.75), (2.0, 1.2)):
        assert kernel_smooth(grid, found.raw_path, k, D) == smooth_path(
            grid, found.raw_path, k=k, D=D
        )


ONE_OBSTACLE = GridMap(np.arange(35).reshape(5, 7) == 2 * 7 + 3)  # 7×5, cell (3, 2) blocked
FIXED_CLEARANCE = [
    # One obstacle cell between S and G: the clearance moves the path away from it.
    (ONE_OBSTACLE, (0, 0), (6, 4), 0.8),
    (ONE_OBSTACLE, (0, 0), (6, 4), 1.2),
    # The wall: 1.0 m is exactly one cell, so a segment one cell from a centre is not clear.
    (WALL_GRID, (0, 0), (5, 4), 0.8),
    (WALL_GRID, (0, 0), (5, 4), 1.0),
    (WALL_GRID, (0, 4), (5, 0), 1.5),
    # Half-metre cells: the clearance is in metres (0.4 m = 0.8 cells).
    (GridMap(WALL_GRID.occupancy, 0.5), (0, 0), (5, 4), 0.4),
]


@pytest.mark.parametrize(
    "case", FIXED_CLEARANCE, ids=lambda case: f"{case[1]}->{case[2]}-clearance-{case[3]}"
)
def test_fixed_theta_clearance_cases_agree(case: tuple[Any, ...]) -> None:
    grid, start, goal, clearance = case
    check_theta_agreement(grid, start, goal, clearance=clearance)


def test_clearance_rejections_are_exercised() -> None:
    """The fixed cases hold lines of sight that are free but not clear, so that branch is
    compared (a kernel that skipped the clearance test would see them)."""
    rejected = 0
    for grid, start, goal, clearance in FIXED_CLEARANCE:
        log = check_theta_agreement(grid, start, goal, clearance=clearance)
        for event in log.events():
            if isinstance(event, LineOfSightChecked) and not event.visible:
                rejected += line_of_sight(grid.blocked, event.a, event.b)
    assert rejected > 0


def test_improvements_are_exercised() -> None:
    """At least one fixed case yields NodeImproved, so the improved branch is compared."""
    kinds: set[str] = set()
    for case in FIXED_CASES:
        found = kernel_best_first(
            *case[:3],
            heuristic=case[3],
            weight=case[4],
            corner_cutting=case[5],
            max_expansions=case[6],
            want_record=False,
            want_log=True,
        )
        assert found.log is not None
        kinds |= {type(event).__name__ for event in found.log.events()}
    assert kinds == {"NodeOpened", "NodeImproved", "NodeExpanded"}
    assert NodeImproved.__name__ in kinds


def test_warm_up_reports_seconds() -> None:
    seconds = warm_up()
    assert 0.0 <= seconds < 120.0


@pytest.mark.skipif(JIT_DISABLED, reason="this is the parent run that starts the no-JIT run")
def test_kernel_bodies_run_as_python_without_jit() -> None:
    """Re-run the fixed cases with NUMBA_DISABLE_JIT=1: the kernels' bodies run as Python."""
    env = {**os.environ, "NUMBA_DISABLE_JIT": "1"}
    command = [
        sys.executable,
        "-m",
        "pytest",
        "-q",
        "-p",
        "no:cacheprovider",
        str(Path(__file__)),
        "-k",
        "fixed or no_jit_really",
    ]
    done = subprocess.run(command, cwd=REPO, env=env, capture_output=True, text=True, timeout=240)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    expected = len(FIXED_CASES) + len(FIXED_ANY_ANGLE) + len(FIXED_CLEARANCE) + 1
    assert f"{expected} passed" in done.stdout, done.stdout[-2000:]


@pytest.mark.skipif(not JIT_DISABLED, reason="only meaningful under NUMBA_DISABLE_JIT=1")
def test_no_jit_really() -> None:
    """Under NUMBA_DISABLE_JIT the kernel is the plain Python function, not a dispatcher."""
    from planner import kernel

    assert not hasattr(kernel.best_first, "py_func")
