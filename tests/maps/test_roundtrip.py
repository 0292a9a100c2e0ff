"""``load(save(g)) == g`` for every writable format (hypothesis property)."""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

import maps
from maps.model import LoadedMap, StartGoal
from planner.grid import GridMap

occupancies = st.tuples(st.integers(1, 9), st.integers(1, 9)).flatmap(
    lambda shape: arrays(np.bool_, shape)
)
# Resolutions as users write them (0.05 m ROS maps, 1 m paper maps, odd ones).
resolutions = st.sampled_from([1.0, 0.05, 0.1, 0.25, 2.0, 0.3])

# (suffix, format, keeps resolution, keeps pairs, options)
FORMATS = [
    ("txt", None, False, True),
    ("map", None, False, False),
    ("yaml", "ros", True, False),
    ("yaml", "description", True, True),
    ("json", None, True, True),
    ("png", None, False, False),
    ("pgm", None, False, False),
    ("bmp", None, False, False),
    ("npy", None, False, False),
]


def _pairs(grid: GridMap) -> tuple[StartGoal, ...]:
    free = np.argwhere(~grid.occupancy)
    if len(free) < 2:
        return ()
    (y0, x0), (y1, x1) = free[0], free[-1]
    return (StartGoal("default", (int(x0), int(y0)), (int(x1), int(y1))),)


@given(occupancies, resolutions, st.sampled_from(FORMATS))
def test_load_of_save_is_identity(
    occupancy: np.ndarray, resolution: float, case: tuple[str, str | None, bool, bool]
) -> None:
    suffix, fmt, keeps_resolution, keeps_pairs = case
    grid = GridMap(occupancy, resolution)
    loaded = LoadedMap(grid, "m", "", _pairs(grid))
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / f"m.{suffix}"
        maps.save(loaded, path, format=fmt)
        options = {} if keeps_resolution else {"resolution": resolution}
        back = maps.open_map(path, format=fmt, **options)
    assert back.grid == grid  # same cells, same resolution
    if keeps_pairs:
        assert back.pairs == loaded.pairs


@given(occupancies, st.sampled_from([0.5, 1.0, 1.5]))
def test_npy_round_trip_keeps_inflation(occupancy: np.ndarray, radius: float) -> None:
    grid = maps.inflate(GridMap(occupancy), radius)
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "m.npy"
        maps.save(grid, path)
        assert maps.load(path) == grid


def test_ros_round_trip_keeps_origin(tmp_path: Path) -> None:
    grid = GridMap(np.eye(4, dtype=bool), 0.05)
    maps.save(LoadedMap(grid, "m", origin=(-12.35, 7.1)), tmp_path / "m.yaml")
    back = maps.open_map(tmp_path / "m.yaml")
    assert back.grid == grid and back.origin == (-12.35, 7.1)


def test_inflation_is_dropped_unless_included(tmp_path: Path) -> None:
    grid = maps.inflate(maps.load("paper-exp1"), 1.0)
    assert grid.inflated is not None
    maps.save(grid, tmp_path / "plain.txt")
    assert maps.load(tmp_path / "plain.txt") == GridMap(grid.occupancy)
    maps.save(grid, tmp_path / "baked.txt", include_inflation=True)
    assert maps.load(tmp_path / "baked.txt") == GridMap(grid.blocked)
