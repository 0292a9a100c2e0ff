"""``min_clearance_m`` / ``path_is_safe`` of every plan, and Theta*'s ``clearance`` option.

The oracle for the clearance is brute force: every blocked cell centre and every
centre of the ring just outside the map, measured against every segment of the
path with the smoothing's distance expression (one point is the segment from it
to itself). The compiled scan evaluates the same expression on the same
segments, so the two agree bit for bit.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from grid_queries import Query, queries
from hypothesis import given, settings
from hypothesis import strategies as st

import planner
from planner.clearance import applicable_safety_distance, min_clearance
from planner.errors import InvalidParameter
from planner.events import LineOfSightChecked, SearchFinished
from planner.grid import GridMap
from planner.smoothing import point_segment_distances, segment_clearance
from planner.theta_star import theta_star_events


def brute_clearance(grid: GridMap, path: np.ndarray) -> float:
    """Smallest distance from every segment to every obstacle centre and ring centre."""
    padded = np.ones((grid.height + 2, grid.width + 2), dtype=bool)
    padded[1:-1, 1:-1] = grid.blocked
    rows, cols = np.nonzero(padded)
    cx = (cols - 1 + 0.5) * grid.resolution
    cy = (rows - 1 + 0.5) * grid.resolution
    points = np.asarray(path, dtype=float).reshape(-1, 2)
    if len(points) == 1:
        points = np.concatenate([points, points])
    return min(
        float(point_segment_distances(cx, cy, tuple(a), tuple(b)).min())
        for a, b in itertools.pairwise(points)
    )


@settings(max_examples=150, deadline=None)
@given(
    query=queries(max_side=30, resolutions=(1.0, 0.5, 2.0)),
    n_points=st.integers(1, 6),
    seed=st.integers(0, 2**32 - 1),
)
def test_min_clearance_equals_brute_force(query: Query, n_points: int, seed: int) -> None:
    grid, _, _ = query
    rng = np.random.default_rng(seed)
    size = np.array([grid.width, grid.height]) * grid.resolution
    path = rng.random((n_points, 2)) * size
    got = min_clearance(grid, path)
    assert got is not None
    assert got == brute_clearance(grid, path)


@st.composite
def polylines(draw: st.DrawFn, grid: GridMap) -> np.ndarray:
    """1..8 points: anywhere, on cell centres or corners, on (or a hair outside) the border,
    or a repeat of the previous point (a zero-length segment)."""
    width, height = grid.width * grid.resolution, grid.height * grid.resolution
    points: list[tuple[float, float]] = []
    for _ in range(draw(st.integers(1, 8))):
        kind = draw(st.sampled_from(["any", "centre", "corner", "border", "repeat"]))
        u = draw(st.floats(0.0, 1.0))
        v = draw(st.floats(0.0, 1.0))
        if kind == "repeat" and points:
            points.append(points[-1])
        elif kind in ("centre", "corner"):
            half = 0.5 if kind == "centre" else 0.0
            points.append(
                (
                    (math.floor(u * grid.width) + half) * grid.resolution,
                    (math.floor(v * grid.height) + half) * grid.resolution,
                )
            )
        elif kind == "border":
            hair = draw(st.sampled_from([0.0, 1e-9, -1e-9]))
            side = draw(st.integers(0, 3))
            along = (u * width, v * height)
            points.append(
                [
                    (-hair, along[1]),
                    (width + hair, along[1]),
                    (along[0], -hair),
                    (along[0], height + hair),
                ][side]
            )
        else:
            points.append((u * width, v * height))
    return np.array(points, dtype=np.float64)


@settings(max_examples=300, deadline=None)
@given(
    query=queries(max_side=40, max_density=0.5, resolutions=(1.0, 0.5, 2.0, 0.3, 0.05)),
    inflate=st.booleans(),
    data=st.data(),
)
def test_compiled_clearance_is_the_brute_force_minimum_bit_for_bit(
    query: Query, inflate: bool, data: st.DataObject
) -> None:
    """Random grids (inflation too), resolutions and polylines with single points,
    zero-length segments and points on the border: the same float as the oracle."""
    grid, _, _ = query
    if inflate:
        grid = GridMap(grid.occupancy, grid.resolution, inflated=np.roll(grid.occupancy, 1, 0))
    path = data.draw(polylines(grid))
    assert min_clearance(grid, path) == brute_clearance(grid, path)


def test_min_clearance_rejects_points_that_are_not_finite() -> None:
    grid = GridMap(np.zeros((4, 4), dtype=bool))
    with pytest.raises(InvalidParameter, match="finite"):
        min_clearance(grid, [(0.5, 0.5), (math.nan, 1.0)])


def test_min_clearance_far_from_everything_grows_its_window() -> None:
    """An empty 60×60 map: the nearest centres are the ring's, (29.5 or 30.5, 60.5)."""
    grid = GridMap(np.zeros((60, 60), dtype=bool))
    assert min_clearance(grid, [(30.0, 30.0), (30.0, 30.5)]) == pytest.approx(
        math.hypot(0.5, 30.0), abs=1e-12
    )
    assert min_clearance(grid, []) is None


def test_applicable_distance_rule() -> None:
    assert applicable_safety_distance({"smoothing": "taut", "D": 0.9}) == 0.9
    assert applicable_safety_distance({"smoothing": True, "D": 0.9}) == 0.9
    assert applicable_safety_distance({"smoothing": False, "D": None}) is None
    assert applicable_safety_distance({"clearance": 0.0}) is None


@settings(max_examples=60, deadline=None)
@given(query=queries(max_side=24, max_density=0.35))
def test_every_plan_reports_its_clearance(query: Query) -> None:
    grid, start, goal = query
    for algorithm, options in (
        ("ia-star", {}),
        ("astar", {"smoothing": True}),
        ("astar", {}),
        ("theta-star", {"clearance": 0.8}),
    ):
        result = planner.plan(grid, start, goal, algorithm, **options)
        if not result.success:
            assert result.min_clearance_m is None and result.path_is_safe is None
            continue
        assert result.min_clearance_m == brute_clearance(grid, result.path)
        D = applicable_safety_distance(result.options)
        if D is None:
            assert result.path_is_safe is None
        else:
            assert result.path_is_safe is (result.min_clearance_m > D)
        summary = result.as_dict()
        assert summary["min_clearance_m"] == result.min_clearance_m
        assert summary["path_is_safe"] == result.path_is_safe


def test_corner_cut_smoothing_is_reported_unsafe() -> None:
    """A* with corner cutting squeezes between two diagonal obstacles; the smoothing's
    fallback keeps that step, 0.707 m from both centres, and the result says so."""
    occupancy = np.zeros((3, 3), dtype=bool)
    occupancy[1, 0] = True  # cell (0, 1)
    occupancy[0, 1] = True  # cell (1, 0)
    grid = GridMap(occupancy)
    result = planner.plan(grid, (0, 0), (2, 2), "astar", smoothing=True)
    assert result.success
    assert result.min_clearance_m == pytest.approx(math.sqrt(0.5), abs=1e-12)
    assert result.path_is_safe is False
    plain = planner.plan(grid, (0, 0), (2, 2), "astar")
    assert plain.path_is_safe is None  # no D applies


# -- Theta* with clearance ---------------------------------------------------------------------
@settings(max_examples=120, deadline=None)
@given(
    query=queries(max_side=22, max_density=0.35),
    clearance=st.sampled_from([0.5, 0.8, 1.0, 1.3, 2.1]),
)
def test_theta_clearance_line_of_sight_keeps_the_distance(query: Query, clearance: float) -> None:
    grid, start, goal = query
    events = list(theta_star_events(grid, start, goal, clearance=clearance))
    assert isinstance(events[-1], SearchFinished)
    # Every visible line of sight keeps the clearance, under the smoothing's own check.
    for event in events:
        if isinstance(event, LineOfSightChecked) and event.visible:
            safe, _, _ = segment_clearance(
                grid, grid.cell_center(event.a), grid.cell_center(event.b), clearance
            )
            assert safe


@settings(max_examples=60, deadline=None)
@given(
    query=queries(max_side=22, max_density=0.35, resolutions=(1.0, 0.5)),
    clearance=st.sampled_from([0.5, 0.8, 1.0, 1.3, 2.1]),
    record=st.booleans(),
)
def test_theta_clearance_runs_on_the_kernel_with_the_generators_result(
    query: Query, clearance: float, record: bool
) -> None:
    """``auto`` takes the kernel for ``clearance > 0``; its plan is the reference's."""
    grid, start, goal = query
    auto = planner.plan(grid, start, goal, "theta-star", clearance=clearance, record=record)
    reference = planner.plan(
        grid, start, goal, "theta-star", engine="reference", clearance=clearance, record=record
    )
    assert auto.engine == "kernel"
    assert (auto.status, auto.raw_path) == (reference.status, reference.raw_path)
    np.testing.assert_array_equal(auto.path, reference.path)
    assert (auto.metrics.expanded, auto.metrics.generated) == (
        reference.metrics.expanded,
        reference.metrics.generated,
    )
    assert (auto.min_clearance_m, auto.path_is_safe) == (
        reference.min_clearance_m,
        reference.path_is_safe,
    )


@settings(max_examples=60, deadline=None)
@given(query=queries(max_side=22, max_density=0.35))
def test_theta_clearance_below_one_cell_gives_a_safe_path(query: Query) -> None:
    """Grid steps keep ≥ 1 cell from every centre, path-2 segments > D: the path is safe."""
    grid, start, goal = query
    result = planner.plan(grid, start, goal, "theta-star", clearance=0.8)
    if result.success and len(result.path) > 1:
        assert result.path_is_safe is True
        assert result.min_clearance_m is not None and result.min_clearance_m > 0.8


def test_theta_clearance_changes_the_path_near_a_wall() -> None:
    occupancy = np.zeros((7, 9), dtype=bool)
    occupancy[3, 4] = True  # one obstacle in the middle
    grid = GridMap(occupancy)
    plain = planner.plan(grid, (0, 3), (8, 3), "theta-star")
    wide = planner.plan(grid, (0, 3), (8, 3), "theta-star", clearance=1.5)
    assert wide.metrics.length_m > plain.metrics.length_m
    # Its any-angle segments keep 1.5 m; its grid steps (path 1) keep one cell, and the
    # result says the path as a whole does not keep 1.5 m.
    for a, b in zip(wide.raw_path[:-1], wide.raw_path[1:], strict=True):
        if max(abs(a[0] - b[0]), abs(a[1] - b[1])) > 1:
            assert segment_clearance(grid, grid.cell_center(a), grid.cell_center(b), 1.5)[0]
    assert wide.min_clearance_m == pytest.approx(1.0) and wide.path_is_safe is False
    assert plain.min_clearance_m is not None and plain.min_clearance_m < 1.0


def test_theta_clearance_is_declared_with_bounds() -> None:
    param = planner.ALGORITHMS["theta-star"].param("clearance")
    assert (param.default, param.minimum, param.unit) == (0.0, 0.0, "m")
    with pytest.raises(InvalidParameter, match="clearance"):
        planner.plan(GridMap([[False, False]]), (0, 0), (1, 0), "theta-star", clearance=-0.1)
