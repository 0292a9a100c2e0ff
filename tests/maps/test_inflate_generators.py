"""Inflation against a brute-force oracle; generators: seeds, parameters, reachability."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from maps_oracles import brute_inflation, reachable

import maps
from maps.generators import COMPLEXITY, regions
from planner.grid import GridMap

small_grids = st.tuples(st.integers(1, 8), st.integers(1, 8)).flatmap(
    lambda shape: arrays(np.bool_, shape, elements=st.booleans())
)


@given(small_grids, st.sampled_from([0.5, 1.0]), st.floats(0, 4, allow_nan=False))
def test_inflation_matches_brute_force(occupancy: np.ndarray, res: float, radius: float) -> None:
    grid = maps.inflate(GridMap(occupancy, res), radius)
    expected = brute_inflation(occupancy, res, radius)
    got = np.zeros(occupancy.shape, bool) if grid.inflated is None else grid.inflated
    # Distances exactly on the radius may round either way: compare away from ties.
    assert np.array_equal(got, expected) or _only_ties(occupancy, res, radius, got, expected)
    assert np.array_equal(grid.occupancy, occupancy)  # real obstacles untouched
    assert not (got & occupancy).any()  # inflated cells are distinct from obstacles


def _only_ties(
    occupancy: np.ndarray, res: float, radius: float, got: np.ndarray, expected: np.ndarray
) -> bool:
    ys, xs = np.nonzero(occupancy)
    for y, x in np.argwhere(got != expected):
        nearest = np.min(np.hypot((xs - x) * res, (ys - y) * res))
        if abs(nearest - radius) > 1e-9:
            return False
    return True


def test_inflation_is_idempotent_and_zero_removes_it() -> None:
    grid = maps.load("paper-exp1")
    once = maps.inflate(grid, 1.5)
    assert maps.inflate(once, 1.5) == once
    assert maps.inflate(once, 0) == grid
    assert once.inflated is not None and once.blocked.sum() > grid.occupancy.sum()


def test_border_option_inflates_the_map_edge() -> None:
    grid = GridMap(np.zeros((5, 5), bool))
    assert maps.inflate(grid, 1.0).inflated is None
    ring = maps.inflate(grid, 1.0, border=True).inflated
    assert ring is not None and ring.sum() == 16 and not ring[2, 2]


@pytest.mark.parametrize("radius", [-1.0, float("nan"), float("inf")])
def test_bad_radius(radius: float) -> None:
    with pytest.raises(ValueError, match="radius_m"):
        maps.inflate(GridMap(np.array([[False]])), radius)


@pytest.mark.parametrize(
    ("kind", "params"),
    [
        ("random", {"density": 0.3}),
        ("rooms", {"room_size": 5, "door_width": 2}),
        ("maze", {"corridor_width": 2}),
        ("clutter", {"complexity": "low"}),
    ],
)
def test_same_seed_same_map_other_seed_other_map(kind: str, params: dict[str, Any]) -> None:
    first = maps.generate(kind, 25, 19, seed=5, **params)
    assert first == maps.generate(kind, 25, 19, seed=5, **params)
    assert first != maps.generate(kind, 25, 19, seed=6, **params)
    assert first.shape == (19, 25)


def test_rooms_are_all_connected() -> None:
    grid = maps.generate("rooms", 40, 30, seed=2, room_size=6, door_width=1)
    labels = regions(grid)
    assert len(np.unique(labels[labels > 0])) == 1


def test_a_width_one_maze_is_a_tree() -> None:
    # A perfect maze: free cells are connected and have no cycles (edges = cells - 1).
    grid = maps.generate("maze", 21, 15, seed=3)
    free = ~grid.occupancy
    edges = int((free[:, 1:] & free[:, :-1]).sum() + (free[1:, :] & free[:-1, :]).sum())
    assert edges == int(free.sum()) - 1
    labels = regions(grid)
    assert len(np.unique(labels[labels > 0])) == 1


@pytest.mark.parametrize("complexity", sorted(COMPLEXITY))
def test_clutter_reaches_its_density(complexity: str) -> None:
    grid = maps.generate("clutter", 40, 40, seed=1, complexity=complexity)
    density = float(grid.occupancy.mean())
    assert COMPLEXITY[complexity] <= density < COMPLEXITY[complexity] + 0.05


@pytest.mark.parametrize(
    ("kind", "params", "match"),
    [
        ("blobs", {}, "unknown generator"),
        ("random", {"density": 1.5}, "density"),
        ("random", {"room_size": 3}, "takes density"),
        ("rooms", {"door_width": 9, "room_size": 4}, "door_width"),
        ("clutter", {"complexity": "extreme"}, "complexity"),
        ("maze", {"corridor_width": 0}, "corridor_width"),
    ],
)
def test_bad_generator_parameters(kind: str, params: dict[str, Any], match: str) -> None:
    with pytest.raises(ValueError, match=match):
        maps.generate(kind, 20, 20, **params)


@given(st.integers(0, 10_000), st.sampled_from(["random", "clutter", "maze", "rooms"]))
def test_picked_pairs_are_free_and_reachable(seed: int, kind: str) -> None:
    grid = maps.generate(kind, 17, 13, seed=seed)
    pair = maps.pick_start_goal(grid, seed=seed)
    assert grid.is_free(pair.start) and grid.is_free(pair.goal)
    assert pair.start != pair.goal
    assert reachable(grid.blocked, pair.start, pair.goal)
    assert pair == maps.pick_start_goal(grid, seed=seed)


def test_pick_respects_min_distance_and_refuses_full_maps() -> None:
    grid = GridMap(np.zeros((10, 30), bool))
    pair = maps.pick_start_goal(grid, seed=1, min_distance=20)
    assert np.hypot(pair.goal[0] - pair.start[0], pair.goal[1] - pair.start[1]) >= 20
    with pytest.raises(ValueError, match="no two connected free cells"):
        maps.pick_start_goal(GridMap(np.ones((3, 3), bool)))


def test_connected_uses_the_no_corner_cutting_rule() -> None:
    grid = GridMap(np.array([[False, True], [True, False]]))
    assert not maps.connected(grid, (0, 0), (1, 1))
    assert maps.connected(GridMap(np.array([[False, False], [True, False]])), (0, 0), (1, 1))
