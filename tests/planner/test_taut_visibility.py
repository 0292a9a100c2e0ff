"""The taut chain search's visibility index against brute force (tests/planner/taut_oracle.py)."""

from __future__ import annotations

import math

import numpy as np
from grid_queries import Query, queries
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from numba import njit
from taut_oracle import brute_chain, brute_safe_points

import planner
from planner import taut, taut_kernel
from planner.grid import GridMap
from planner.kernel import segment_safe
from planner.smoothing import SegmentChecker, returned_value, smooth_path
from planner.taut_visibility import candidate_index, visible_candidates

# The safety distances drawn: just above r = res/√2 (the tightest the smoothing allows), the
# paper's 0.8·res, and wider ones. The shadow rule must hold for every D > r.
D_FACTORS = (1.0 / math.sqrt(2.0) * (1.0 + 1e-12), 0.8, 1.05, 1.5, 2.6)


@njit(cache=True)
def _safe_from(
    blocked: np.ndarray, res: float, px: np.ndarray, py: np.ndarray, D: float
) -> np.ndarray:
    """``safe[p, q]``: whether segment pq is D-safe, for every pair of candidates."""
    n = px.shape[0]
    safe = np.zeros((n, n), dtype=np.bool_)
    for p in range(n):
        for q in range(n):
            if p != q:
                safe[p, q] = segment_safe(blocked, res, px[p], py[p], px[q], py[q], D)
    return safe


def _found(
    query: Query, algorithm: str, factor: float
) -> tuple[GridMap, taut.Candidates, float] | None:
    grid, start, goal = query
    searched = planner.plan(grid, start, goal, algorithm, smoothing="off", record=False)
    if not searched.success or len(searched.raw_path) < 2:
        return None
    D = factor * grid.resolution
    paper = smooth_path(grid, searched.raw_path, k=1.0, D=D)
    return grid, taut._candidates(grid, searched.raw_path, paper, D), D


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    query=queries(max_side=28, max_density=0.4, resolutions=(1.0, 0.5, 0.3)),
    algorithm=st.sampled_from(["ia-star", "theta-star", "astar"]),
    factor=st.sampled_from(D_FACTORS),
)
def test_every_d_safe_edge_is_listed(query: Query, algorithm: str, factor: float) -> None:
    """From every candidate, the sweep lists each candidate it has a D-safe segment to.

    The generator runs the sweep as Python and the kernel compiles it: both list the same.
    """
    made = _found(query, algorithm, factor)
    if made is None:
        return
    grid, found, D = made
    pts = np.asarray(found.points, dtype=np.float64)
    px, py = np.ascontiguousarray(pts[:, 0]), np.ascontiguousarray(pts[:, 1])
    blocked = np.ascontiguousarray(grid.blocked)
    res = grid.resolution
    safe = _safe_from(blocked, res, px, py, D)
    index = candidate_index(px, py, blocked, res)
    n = px.size
    stamp, compiled_stamp = np.full(n, -1, dtype=np.int64), np.full(n, -1, dtype=np.int64)
    out, compiled_out = np.empty(n, dtype=np.int64), np.empty(n, dtype=np.int64)
    for node in range(n):
        listed = out[: visible_candidates(node, px, py, res, index, stamp, out)]
        compiled = compiled_out[
            : taut_kernel._visible(node, px, py, res, index, compiled_stamp, compiled_out)
        ]
        assert len(set(listed.tolist())) == listed.size and node not in listed
        assert sorted(listed.tolist()) == sorted(compiled.tolist())
        missing = set(np.flatnonzero(safe[node]).tolist()) - set(listed.tolist())
        assert not missing, f"from {found.points[node]}: D-safe edges to {missing} not listed"


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    query=queries(max_side=28, max_density=0.4, resolutions=(1.0, 0.5)),
    algorithm=st.sampled_from(["ia-star", "theta-star", "astar"]),
    factor=st.sampled_from(D_FACTORS),
)
def test_indexed_chain_equals_the_brute_force_scan(
    query: Query, algorithm: str, factor: float
) -> None:
    """The same chain, vertex for vertex, from the generator, the kernel and the full scan."""
    made = _found(query, algorithm, factor)
    if made is None:
        return
    grid, found, D = made
    oracle = brute_chain(grid.blocked, grid.resolution, found, D)
    generated = returned_value(taut._shortest_chain(SegmentChecker(grid), grid.blocked, found, D))
    graph = taut_kernel.chain_graph(found)
    blocked = np.ascontiguousarray(grid.blocked)
    outcome, parent = taut_kernel._chain(
        blocked,
        grid.resolution,
        graph,
        D,
        math.sin(taut.TANGENT_SLACK_RAD),
        candidate_index(graph.px, graph.py, blocked, grid.resolution),
        np.zeros(1, dtype=np.uint8),
    )
    assert (generated or []) == oracle
    assert outcome == (taut_kernel.CHAIN_FOUND if oracle else taut_kernel.CHAIN_NONE)
    assert (taut.chain_to_goal(parent) if oracle else []) == oracle


@settings(max_examples=60, deadline=None)
@given(
    query=queries(max_side=30, max_density=0.5, resolutions=(1.0, 0.4)),
    factor=st.sampled_from(D_FACTORS),
    seed=st.integers(0, 2**32 - 1),
)
def test_safe_points_equals_measuring_every_obstacle(
    query: Query, factor: float, seed: int
) -> None:
    grid = query[0]
    rng = np.random.default_rng(seed)
    px = rng.uniform(0.0, grid.width * grid.resolution, 200)
    py = rng.uniform(0.0, grid.height * grid.resolution, 200)
    # Points at exactly D from a centre, where the rounding decides.
    D = factor * grid.resolution
    px[:8] = (0.5 + np.arange(8) % grid.width) * grid.resolution + D
    py[:8] = (0.5 + np.arange(8) % grid.height) * grid.resolution
    px = np.minimum(px, np.nextafter(grid.width * grid.resolution, 0.0))
    np.testing.assert_array_equal(
        taut.safe_points(grid, px, py, D), brute_safe_points(grid, px, py, D)
    )
